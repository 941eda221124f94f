//! `aerovdc sweep SPEC.toml`: a campaign of simulations (docs/campaigns.md). The thesis claims
//! robustness to an unknown payload and to model error (§11.1: the octocopter's arm grabs an
//! unknown 0.5 kg ball; VDC against the PID of §11.1.2); a campaign checks such a claim over
//! grids or random draws of payload masses, model errors, sensor-noise seeds, battery states and
//! gains.
//!
//! - [`spec`]: the campaign file and its expansion into runs with stable ids;
//! - [`params`]: what can vary, and one run's values as an `aerovdc sim` run;
//! - [`run`]: the runs on every core, each a [`crate::sim::run_varied`];
//! - [`table`]: the results table (CSV, one row per run, the `summary.json` fields);
//! - [`shard`]: `--shard i/N`, a deterministic share of the runs, and `sweep merge`;
//! - [`plot`]: error against payload mass, and the spread across seeds.

pub mod params;
pub mod plot;
pub mod run;
pub mod shard;
pub mod spec;
pub mod table;

pub use run::RunOptions;
pub use shard::Shard;
pub use spec::Spec;

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// What [`sweep`] wrote.
pub struct Report {
    pub table: PathBuf,
    pub plots: Vec<PathBuf>,
    pub timing: run::Timing,
}

/// The table's file in `out`: `results.csv`, or `results-shard-I-of-N.csv` for a shard.
pub fn table_path(out: &Path, shard: Shard) -> PathBuf {
    if shard == Shard::ALL {
        out.join("results.csv")
    } else {
        out.join(format!(
            "results-shard-{}-of-{}.csv",
            shard.index, shard.count
        ))
    }
}

/// The table's header of `spec` ([`table::header`]).
fn header_of(spec: &Spec, prepared: &run::Prepared) -> Vec<String> {
    let names: Vec<String> = spec.params.iter().map(|p| p.name()).collect();
    table::header(&names, &prepared.templates)
}

/// The parameters averaged over in the plots: the seed and those drawn at random.
fn aggregated(spec: &Spec) -> Vec<String> {
    let mut a: Vec<String> = spec.random.iter().map(|p| p.name()).collect();
    a.push("seed".into());
    a
}

fn write_table(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Runs the campaign (or its shard) and writes its table, `timing.json` and, unsharded, its
/// figures into `out`.
pub fn sweep(spec: &Spec, out: &Path, opts: &RunOptions) -> Result<Report> {
    let prepared = run::prepare(spec)?;
    let header = header_of(spec, &prepared);
    let (rows, timing) = run::run(spec, &prepared, opts)?;
    let path = table_path(out, opts.shard);
    write_table(&path, &table::to_csv(&header, &rows))?;
    let timing_file = if opts.shard == Shard::ALL {
        out.join("timing.json")
    } else {
        out.join(format!(
            "timing-shard-{}-of-{}.json",
            opts.shard.index, opts.shard.count
        ))
    };
    std::fs::write(&timing_file, serde_json::to_string_pretty(&timing)? + "\n")
        .with_context(|| format!("writing {}", timing_file.display()))?;
    let plots = if opts.shard == Shard::ALL {
        plot::write(
            &table::Parsed::read(&path)?,
            &aggregated(spec),
            &spec.name,
            out,
        )?
    } else {
        vec![]
    };
    Ok(Report {
        table: path,
        plots,
        timing,
    })
}

/// `sweep merge`: joins the shards' tables of `spec` into `out/results.csv` (the unsharded
/// table, byte for byte) and draws the figures.
pub fn merge(spec: &Spec, out: &Path, tables: &[PathBuf]) -> Result<(PathBuf, Vec<PathBuf>)> {
    let prepared = run::prepare(spec)?;
    let header = header_of(spec, &prepared);
    let parsed = tables
        .iter()
        .map(|p| Ok((p.display().to_string(), table::Parsed::read(p)?)))
        .collect::<Result<Vec<_>>>()?;
    for (name, t) in &parsed {
        if t.header != header {
            bail!(
                "{name}: not a table of campaign {} (other columns)",
                spec.name
            );
        }
    }
    let merged = table::merge(&parsed)?;
    let rows = table::parse_csv(&merged)?.len() - 1;
    if rows != spec.runs.len() {
        bail!(
            "the tables hold {rows} of the campaign's {} runs: a shard is missing",
            spec.runs.len()
        );
    }
    let path = out.join("results.csv");
    write_table(&path, &merged)?;
    let plots = plot::write(
        &table::Parsed::read(&path)?,
        &aggregated(spec),
        &spec.name,
        out,
    )?;
    Ok((path, plots))
}
