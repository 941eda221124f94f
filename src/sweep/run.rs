//! Running a campaign's runs on every core (rayon; `--jobs N` or `RAYON_NUM_THREADS`), each an
//! `aerovdc sim` run ([`crate::sim::run_varied`]) that keeps only its [`crate::sim::Summary`].
//! A run that fails or panics is a row with `diverged = true` and its failure, never the end
//! of the campaign.

use super::params::{sim_run, Param, Value};
use super::shard::Shard;
use super::spec::Spec;
use super::table::{Row, Template};
use crate::sim::SimRobot;
use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub shard: Shard,
    /// Threads (default: rayon's, `RAYON_NUM_THREADS` or one per core).
    pub jobs: Option<usize>,
    pub progress: bool,
    /// Also write each run's `aerovdc sim` outputs (log, plots, summary.json) into this
    /// directory's `runs/ID/`.
    pub keep_runs: Option<PathBuf>,
}

/// The robots and missions of a campaign, checked before anything flies.
pub struct Prepared {
    targets: BTreeMap<String, SimRobot>,
    /// One per (robot, mission), in the order the runs first meet them.
    pub templates: Vec<Template>,
}

fn robot_of(spec: &Spec, name: &str) -> Result<SimRobot> {
    if name.ends_with(".urdf") {
        return SimRobot::from_urdf(&spec.dir.join(name)).with_context(|| format!("robot {name}"));
    }
    match crate::robots::robot(name) {
        Some(info) => Ok(SimRobot::Compiled(info)),
        None => bail!(
            "robot `{name}` is not compiled in (built in: {}); a URDF is given by its path, \
             ending in .urdf",
            crate::robots::ROBOTS
                .iter()
                .map(|r| r.module)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn text<'a>(values: &'a [(Param, Value)], p: &Param) -> &'a str {
    match values.iter().find(|(q, _)| q == p) {
        Some((_, Value::Str(s))) => s,
        _ => "",
    }
}

/// Loads every robot and mission of `spec` (an unknown robot or mission, or a payload on a
/// mission that grasps nothing, is an error here, not a failed row).
pub fn prepare(spec: &Spec) -> Result<Prepared> {
    if let Some(c) = &spec.config {
        if !c.is_file() {
            bail!("config = {}: no such file", c.display());
        }
    }
    let mut targets = BTreeMap::new();
    let mut templates: Vec<Template> = Vec::new();
    let mut seen = Vec::new();
    for run in &spec.runs {
        let robot = text(&run.values, &Param::Robot).to_string();
        if !targets.contains_key(&robot) {
            targets.insert(robot.clone(), robot_of(spec, &robot)?);
        }
        let target = targets[&robot];
        let (_, opts, var) = sim_run(&run.values, None, &spec.dir, PathBuf::new());
        let mission_name = opts.mission.clone().unwrap_or_default();
        let key = (
            robot.clone(),
            mission_name.clone(),
            var.payload_kg.is_some() || var.payload_radius_m.is_some(),
        );
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        let model = target.model()?;
        let mission = aerovdc_sim::mission(&mission_name, &model, [0.0; 3])
            .map_err(|e| anyhow!("run {}: mission {mission_name} on {robot}: {e}", run.id))?;
        if (var.payload_kg.is_some() || var.payload_radius_m.is_some())
            && mission.grasp_time().is_none()
        {
            bail!(
                "run {}: a payload is set but mission {mission_name} grasps no object \
                 (a mission file needs a [grasp] table)",
                run.id
            );
        }
        let t = Template {
            robot: target.module(),
            n_arm: model.n_arm(),
            mission: mission.name().to_string(),
            duration: mission.duration(),
            ground: mission.ground_phases().is_some(),
        };
        if !templates
            .iter()
            .any(|u| u.robot == t.robot && u.mission == t.mission)
        {
            templates.push(t);
        }
    }
    Ok(Prepared { targets, templates })
}

/// What [`run`] measured.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Timing {
    pub runs: usize,
    pub threads: usize,
    pub wall_s: f64,
    /// Σ of every run's own wall time.
    pub run_s: f64,
    /// Σ of every run's CPU time (its thread's; a run flies on one thread).
    pub cpu_s: f64,
    /// Runs per second of one core: runs / Σ CPU time (unlike the wall times, not lowered by
    /// other work on the machine).
    pub sims_per_s_per_core: f64,
    /// runs / (wall time × threads): what the campaign got per core on this machine as loaded.
    pub sims_per_s_per_core_wall: f64,
    /// Simulated seconds per CPU second.
    pub simulated_s_per_s_per_core: f64,
    pub diverged: usize,
}

/// The CPU time of the calling thread (s).
fn thread_cpu_s() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes the timespec it is given.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0;
    if ok {
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    } else {
        0.0
    }
}

/// Flies the runs of `spec` that are `opts.shard`'s.
pub fn run(spec: &Spec, prepared: &Prepared, opts: &RunOptions) -> Result<(Vec<Row>, Timing)> {
    let runs: Vec<_> = spec
        .runs
        .iter()
        .filter(|r| opts.shard.takes(r.id))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.unwrap_or(0))
        .build()
        .map_err(|e| anyhow!("thread pool: {e}"))?;
    let threads = pool.current_num_threads();
    let bar = if opts.progress {
        indicatif::ProgressBar::new(runs.len() as u64).with_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {msg} [{bar:30}] {pos}/{len} runs ({elapsed} elapsed, eta {eta})",
            )
            .expect("a valid template"),
        )
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_message(format!("{} on {threads} threads", spec.name));
    let start = Instant::now();
    let results: Vec<(Row, f64, f64, f64)> = pool.install(|| {
        runs.par_iter()
            .map(|run| {
                let (t0, c0) = (Instant::now(), thread_cpu_s());
                let row = fly(spec, prepared, run, opts.keep_runs.as_deref());
                let flown = row.outcome.as_ref().map_or(0.0, |s| s.flown_s);
                bar.inc(1);
                let (wall, cpu) = (t0.elapsed().as_secs_f64(), thread_cpu_s() - c0);
                (row, wall, cpu, flown)
            })
            .collect()
    });
    bar.finish_and_clear();
    let wall_s = start.elapsed().as_secs_f64();
    let run_s: f64 = results.iter().map(|r| r.1).sum();
    let cpu_s: f64 = results.iter().map(|r| r.2).sum();
    let simulated: f64 = results.iter().map(|r| r.3).sum();
    let rows: Vec<Row> = results.into_iter().map(|r| r.0).collect();
    let diverged = rows
        .iter()
        .filter(|r| r.outcome.as_ref().map_or(true, |s| s.diverged))
        .count();
    let per = |x: f64, s: f64| if s > 0.0 { x / s } else { 0.0 };
    let timing = Timing {
        runs: rows.len(),
        threads,
        wall_s,
        run_s,
        cpu_s,
        sims_per_s_per_core: per(rows.len() as f64, cpu_s),
        sims_per_s_per_core_wall: per(rows.len() as f64, wall_s * threads as f64),
        simulated_s_per_s_per_core: per(simulated, cpu_s),
        diverged,
    };
    Ok((rows, timing))
}

/// One run; its failure (an error or a panic) becomes its row.
fn fly(spec: &Spec, prepared: &Prepared, run: &super::spec::Run, keep: Option<&Path>) -> Row {
    let out = keep.map_or_else(PathBuf::new, |d| d.join("runs").join(run.id.to_string()));
    let (robot, opts, var) = sim_run(&run.values, spec.config.as_deref(), &spec.dir, out);
    let params = spec
        .params
        .iter()
        .map(|p| run.get(p).map_or_else(String::new, Value::to_string))
        .collect();
    let target = prepared.targets[&robot];
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        crate::sim::run_varied(target, &opts, &var, keep.is_some())
    }));
    let outcome = match outcome {
        Ok(Ok(summary)) => Ok(summary),
        Ok(Err(e)) => Err(format!("{e:#}")),
        Err(panic) => Err(format!(
            "panicked: {}",
            panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)")
        )),
    };
    Row {
        id: run.id,
        params,
        outcome,
    }
}
