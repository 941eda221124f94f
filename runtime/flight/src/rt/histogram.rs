//! A fixed-bucket latency histogram: allocation-free recording, percentiles, CSV.
//!
//! Buckets are log-spaced in the manner of HdrHistogram: values below 16 ns have one bucket
//! each; above, every octave `[2^e, 2^(e+1))` ns is cut into 8 equal buckets, so a bucket is at
//! most 12.5 % of its value wide. The octaves run up to 2^27 ns (134 ms), which covers the
//! 1 µs .. 100 ms of loop timing; anything longer lands in one overflow bucket (the exact
//! maximum is kept separately). 201 `u64` counters, recorded with a few integer operations.
//!
//! A percentile is reported as the upper end of the bucket that holds it, capped at the
//! recorded maximum: an upper bound on the true value, at most one bucket width above it.

use std::fmt;
use std::io::{self, Write};
use std::path::Path;

/// Sub-buckets per octave, as a power of two.
const SUB_BITS: u32 = 3;
/// Values below this have exact (1 ns) buckets.
const LINEAR: u64 = 2 << SUB_BITS;
/// The last octave with its own buckets: `[2^26, 2^27)` ns.
const MAX_EXP: u32 = 26;
/// Linear buckets, 8 per octave for octaves 4..=26, and the overflow bucket.
const N_BUCKETS: usize = LINEAR as usize + ((MAX_EXP - SUB_BITS) as usize) * 8 + 1;
const OVERFLOW: usize = N_BUCKETS - 1;

/// Latency percentiles (ns).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LatencySummary {
    pub count: u64,
    pub min_ns: u64,
    pub mean_ns: f64,
    pub p50_ns: u64,
    pub p90_ns: u64,
    pub p99_ns: u64,
    pub p999_ns: u64,
    pub max_ns: u64,
}

impl fmt::Display for LatencySummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let us = |ns: u64| ns as f64 / 1e3;
        write!(
            f,
            "n {} | p50 {:.1} µs | p90 {:.1} µs | p99 {:.1} µs | p99.9 {:.1} µs | max {:.1} µs",
            self.count,
            us(self.p50_ns),
            us(self.p90_ns),
            us(self.p99_ns),
            us(self.p999_ns),
            us(self.max_ns)
        )
    }
}

/// The histogram (see the module doc). `Clone` copies the counters; recording never allocates.
#[derive(Clone, Debug, PartialEq)]
pub struct LatencyHistogram {
    counts: [u64; N_BUCKETS],
    total: u64,
    sum_ns: u128,
    min_ns: u64,
    max_ns: u64,
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        Self::new()
    }
}

/// The bucket of a value (ns).
fn bucket_of(value_ns: u64) -> usize {
    if value_ns < LINEAR {
        return value_ns as usize;
    }
    let exp = 63 - value_ns.leading_zeros();
    if exp > MAX_EXP {
        return OVERFLOW;
    }
    let sub = (value_ns >> (exp - SUB_BITS)) & ((1 << SUB_BITS) - 1);
    LINEAR as usize + ((exp - SUB_BITS - 1) as usize) * 8 + sub as usize
}

/// `[lower, upper)` of a bucket (ns); the overflow bucket ends at `u64::MAX`.
fn bucket_bounds(index: usize) -> (u64, u64) {
    if index < LINEAR as usize {
        return (index as u64, index as u64 + 1);
    }
    if index >= OVERFLOW {
        return (1 << (MAX_EXP + 1), u64::MAX);
    }
    let k = index - LINEAR as usize;
    let exp = (k / 8) as u32 + SUB_BITS + 1;
    let sub = (k % 8) as u64;
    let width = 1u64 << (exp - SUB_BITS);
    let lower = ((1 << SUB_BITS) + sub) * width;
    (lower, lower + width)
}

impl LatencyHistogram {
    pub fn new() -> Self {
        LatencyHistogram {
            counts: [0; N_BUCKETS],
            total: 0,
            sum_ns: 0,
            min_ns: u64::MAX,
            max_ns: 0,
        }
    }

    /// Records one latency (ns). Allocation-free.
    pub fn record(&mut self, value_ns: u64) {
        self.counts[bucket_of(value_ns)] += 1;
        self.total += 1;
        self.sum_ns += value_ns as u128;
        self.min_ns = self.min_ns.min(value_ns);
        self.max_ns = self.max_ns.max(value_ns);
    }

    /// Adds another histogram's counts (one per thread, merged at exit).
    pub fn merge(&mut self, other: &LatencyHistogram) {
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.total += other.total;
        self.sum_ns += other.sum_ns;
        self.min_ns = self.min_ns.min(other.min_ns);
        self.max_ns = self.max_ns.max(other.max_ns);
    }

    pub fn clear(&mut self) {
        *self = Self::new();
    }

    /// Number of recorded values.
    pub fn count(&self) -> u64 {
        self.total
    }

    /// Largest recorded value (ns), exact; 0 when empty.
    pub fn max_ns(&self) -> u64 {
        self.max_ns
    }

    /// Smallest recorded value (ns), exact; 0 when empty.
    pub fn min_ns(&self) -> u64 {
        if self.total == 0 {
            0
        } else {
            self.min_ns
        }
    }

    /// Mean (ns), exact; 0 when empty.
    pub fn mean_ns(&self) -> f64 {
        if self.total == 0 {
            0.0
        } else {
            self.sum_ns as f64 / self.total as f64
        }
    }

    /// The q-quantile (q in [0, 1], e.g. 0.999) as the upper end of its bucket, capped at the
    /// maximum (ns); 0 when empty. A q outside [0, 1] (or NaN) is clamped into it.
    pub fn percentile_ns(&self, q: f64) -> u64 {
        if self.total == 0 {
            return 0;
        }
        let q = if q.is_nan() { 1.0 } else { q.clamp(0.0, 1.0) };
        let rank = ((q * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0;
        for (index, &count) in self.counts.iter().enumerate() {
            seen += count;
            if seen >= rank {
                let (_, upper) = bucket_bounds(index);
                return (upper - 1).clamp(self.min_ns, self.max_ns);
            }
        }
        self.max_ns
    }

    /// count, min, mean, p50, p90, p99, p99.9 and max.
    pub fn summary(&self) -> LatencySummary {
        LatencySummary {
            count: self.total,
            min_ns: self.min_ns(),
            mean_ns: self.mean_ns(),
            p50_ns: self.percentile_ns(0.50),
            p90_ns: self.percentile_ns(0.90),
            p99_ns: self.percentile_ns(0.99),
            p999_ns: self.percentile_ns(0.999),
            max_ns: self.max_ns,
        }
    }

    /// The non-empty buckets as `(lower_ns, upper_ns, count)`, in increasing order.
    pub fn buckets(&self) -> impl Iterator<Item = (u64, u64, u64)> + '_ {
        self.counts
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(i, &c)| {
                let (lo, hi) = bucket_bounds(i);
                (lo, hi, c)
            })
    }

    /// CSV with a header `lower_ns,upper_ns,count`, one line per non-empty bucket, after
    /// `#` comment lines holding the summary.
    pub fn write_csv_to(&self, mut out: impl Write) -> io::Result<()> {
        let s = self.summary();
        writeln!(
            out,
            "# count={} min_ns={} mean_ns={:.1} p50_ns={} p90_ns={} p99_ns={} p999_ns={} max_ns={}",
            s.count, s.min_ns, s.mean_ns, s.p50_ns, s.p90_ns, s.p99_ns, s.p999_ns, s.max_ns
        )?;
        writeln!(out, "lower_ns,upper_ns,count")?;
        for (lo, hi, c) in self.buckets() {
            writeln!(out, "{lo},{hi},{c}")?;
        }
        Ok(())
    }

    /// [`LatencyHistogram::write_csv_to`] into a file (at exit, not in the loop).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> io::Result<()> {
        let file = std::fs::File::create(path)?;
        let mut out = io::BufWriter::new(file);
        self.write_csv_to(&mut out)?;
        out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_tile_the_range() {
        let mut expected_lower = 0;
        for i in 0..OVERFLOW {
            let (lo, hi) = bucket_bounds(i);
            assert_eq!(lo, expected_lower, "bucket {i}");
            assert!(hi > lo);
            assert_eq!(bucket_of(lo), i);
            assert_eq!(bucket_of(hi - 1), i);
            if lo >= LINEAR {
                assert!((hi - lo) * 8 <= lo, "bucket {i} wider than 12.5 %");
            }
            expected_lower = hi;
        }
        assert_eq!(expected_lower, 1 << (MAX_EXP + 1));
        assert_eq!(bucket_of(expected_lower), OVERFLOW);
        assert_eq!(bucket_of(u64::MAX), OVERFLOW);
    }
}
