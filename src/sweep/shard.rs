//! `--shard i/N`: a deterministic share of a campaign's runs, for a cluster's job array
//! (`scripts/slurm/sweep.sbatch`, docs/campaigns.md). Shard `i` of `N` (0 ≤ i < N) takes the
//! runs whose id ≡ i (mod N): round robin, so that every shard gets its share of each grid
//! block (a block of slow runs is not one shard's alone). `sweep merge` joins the shards'
//! tables into the table of the unsharded campaign, byte for byte ([`super::table::merge`]).

use anyhow::{bail, Result};
use std::str::FromStr;

/// Shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether run `id` is this shard's.
    pub fn takes(&self, id: usize) -> bool {
        id % self.count == self.index
    }
}

impl FromStr for Shard {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> Result<Self> {
        let Some((i, n)) = s.split_once('/') else {
            bail!("--shard {s}: expected i/N, e.g. 0/4 (i from 0 to N − 1)");
        };
        let (Ok(index), Ok(count)) = (i.trim().parse::<usize>(), n.trim().parse::<usize>()) else {
            bail!("--shard {s}: i and N must be whole numbers");
        };
        if count == 0 || index >= count {
            bail!("--shard {s}: needs N ≥ 1 and 0 ≤ i < N");
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        let shards: Vec<Shard> = (0..3).map(|i| format!("{i}/3").parse().unwrap()).collect();
        for id in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.takes(id)).count(), 1);
        }
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert!(Shard::ALL.takes(7));
    }
}
