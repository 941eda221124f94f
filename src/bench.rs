//! `aerovdc bench`: per-call latency of every generated kernel and of its interpreted twin,
//! measured side by side in one run.
//!
//! Each kernel runs over a ring of pre-drawn inputs (realistic states from
//! [`aerovdc_sim::twins::random_inputs`]). Generated kernels are timed in batches of calls (a clock
//! read costs about as much as a small kernel) and the per-call time of each batch is one
//! sample; the reference is timed call by call. Reported: the median and 99th percentile of
//! the samples.

use crate::robots::RobotInfo;
use aerovdc_core::control::{Controller, Desired, Measured};
use aerovdc_core::vdc::config::Scenario;
use aerovdc_model::Model;
use rand::SeedableRng;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Timing of one kernel.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct KernelTiming {
    pub generated_ns: f64,
    pub generated_p99_ns: f64,
    pub reference_ns: f64,
    pub reference_p99_ns: f64,
    /// Operation count of the generated code (the DAG's).
    pub ops: usize,
    /// reference_ns / generated_ns.
    pub speedup: f64,
    /// Whole controller steps only: the median of consecutive steps on one state, the
    /// integrators and the rotor-speed guess warm, as every cycle after the first in flight
    /// (`generated_ns` times `reset` + `step` on changing states).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub generated_steady_ns: Option<f64>,
}

/// How long to measure.
#[derive(Clone, Copy, Debug)]
pub struct BenchOptions {
    /// Measuring time per kernel and implementation.
    pub budget: Duration,
    /// Distinct input sets cycled through.
    pub inputs: usize,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            budget: Duration::from_millis(300),
            inputs: 64,
        }
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

/// Per-call samples (ns) of `call`, over the input ring, for `budget`.
fn sample(batch: usize, budget: Duration, mut call: impl FnMut(usize)) -> Vec<f64> {
    // Warm-up: caches, branch predictors, frequency.
    let warm = Instant::now();
    let mut i = 0;
    while warm.elapsed() < budget / 10 {
        call(i);
        i += 1;
    }
    let mut samples = Vec::new();
    let start = Instant::now();
    while start.elapsed() < budget || samples.len() < 10 {
        let t = Instant::now();
        for _ in 0..batch {
            call(i);
            i += 1;
        }
        samples.push(t.elapsed().as_nanos() as f64 / batch as f64);
    }
    samples.sort_by(f64::total_cmp);
    samples
}

/// A generated kernel with pre-drawn inputs and output buffers.
struct Prepared {
    generated: crate::robots::KernelFn,
    inputs: Vec<Vec<Vec<f64>>>,
    outputs: Vec<Vec<f64>>,
}

impl Prepared {
    fn new(robot: &RobotInfo, model: &Model, kernel: &str, sets: usize) -> Result<Self, String> {
        let (_, _, out_lens) = robot
            .signatures
            .iter()
            .find(|(name, _, _)| *name == kernel)
            .ok_or_else(|| format!("robot '{}' has no kernel '{kernel}'", robot.module))?;
        let generated = (robot.kernel_fn)(kernel).ok_or_else(|| format!("no kernel '{kernel}'"))?;
        let mut rng = rand::rngs::StdRng::seed_from_u64(0xbe7c);
        let inputs = (0..sets.max(1))
            .map(|_| aerovdc_sim::twins::random_inputs(model, kernel, &mut rng))
            .collect();
        let outputs = out_lens.iter().map(|&len| vec![0.0; len]).collect();
        Ok(Prepared {
            generated,
            inputs,
            outputs,
        })
    }

    /// Input views per set, and output views built once, so nothing is allocated in loops.
    fn views(&mut self) -> (Vec<Vec<&[f64]>>, Vec<&mut [f64]>) {
        let ins = self
            .inputs
            .iter()
            .map(|set| set.iter().map(Vec::as_slice).collect())
            .collect();
        let outs = self.outputs.iter_mut().map(Vec::as_mut_slice).collect();
        (ins, outs)
    }
}

/// Times kernel `kernel` of `robot`, generated and reference (`model` is its URDF's model).
pub fn time_kernel(
    robot: &RobotInfo,
    model: &Model,
    kernel: &str,
    options: BenchOptions,
) -> Result<KernelTiming, String> {
    let twin = aerovdc_sim::twins::reference_kernel(model, kernel)
        .ok_or_else(|| format!("no reference twin for kernel '{kernel}'"))?;
    let mut prepared = Prepared::new(robot, model, kernel, options.inputs)?;
    let generated = prepared.generated;
    let (views, mut outs) = prepared.views();
    let mut check = true;
    let gen_samples = sample(32, options.budget, |i| {
        check &= generated(black_box(&views[i % views.len()]), black_box(&mut outs));
    });
    let ref_samples = sample(1, options.budget, |i| {
        check &= twin(black_box(&views[i % views.len()]), black_box(&mut outs));
    });
    if !check {
        return Err(format!(
            "kernel '{kernel}': input or output sizes do not match"
        ));
    }
    let ops = robot
        .kernels
        .iter()
        .find(|(name, _)| *name == kernel)
        .map_or(0, |(_, ops)| *ops);
    let generated_ns = percentile(&gen_samples, 0.5);
    let reference_ns = percentile(&ref_samples, 0.5);
    Ok(KernelTiming {
        generated_ns,
        generated_p99_ns: percentile(&gen_samples, 0.99),
        reference_ns,
        reference_p99_ns: percentile(&ref_samples, 0.99),
        ops,
        speedup: reference_ns / generated_ns,
        generated_steady_ns: None,
    })
}

/// A human-readable table of timings.
pub fn table(robot: &str, timings: &[(String, KernelTiming)]) -> String {
    use std::fmt::Write;
    let mut s = format!(
        "robot '{robot}' (kernel entry: {})\n{:<28} {:>7} {:>12} {:>12} {:>14} {:>9}\n",
        crate::robots::math::dispatch::describe(),
        "kernel",
        "ops",
        "generated",
        "gen p99",
        "reference",
        "speedup"
    );
    for (name, t) in timings {
        let _ = write!(
            s,
            "{name:<28} {:>7} {:>9.1} ns {:>9.1} ns {:>11.1} ns {:>8.1}x",
            t.ops, t.generated_ns, t.generated_p99_ns, t.reference_ns, t.speedup
        );
        if let Some(steady) = t.generated_steady_ns {
            let _ = write!(s, "   steady {steady:.1} ns");
        }
        s.push('\n');
    }
    if timings.iter().any(|(_, t)| t.generated_steady_ns.is_some()) {
        s.push_str(
            "(vdc_step_*: `generated` is reset + step on changing states; `steady` is consecutive\n\
             steps on one state, as every cycle after the first in flight)\n",
        );
    }
    s
}

/// Calls the generated kernel `calls` times over pre-drawn inputs and returns a checksum of its
/// outputs: the workload `benches/callgrind.sh` counts instructions of (two call counts, so
/// that start-up cancels out).
pub fn run_calls(
    robot: &RobotInfo,
    model: &Model,
    kernel: &str,
    calls: u64,
) -> Result<f64, String> {
    let mut prepared = Prepared::new(robot, model, kernel, 16)?;
    let generated = prepared.generated;
    let (views, mut outs) = prepared.views();
    let mut sum = 0.0;
    for i in 0..calls as usize {
        generated(black_box(&views[i % views.len()]), black_box(&mut outs));
        sum += outs.first().and_then(|o| o.first()).copied().unwrap_or(0.0);
    }
    Ok(sum)
}

/// [`run_calls`] of the kernel's batched form `NAME_x4`: `calls` calls, each on 4 of the
/// pre-drawn input sets (one per lane); the checksum of lane 0's first output.
/// `benches/callgrind.sh` with `BATCHED=1` counts its instructions per state.
pub fn run_batched_calls(
    robot: &RobotInfo,
    model: &Model,
    kernel: &str,
    calls: u64,
) -> Result<f64, String> {
    let prepared = Prepared::new(robot, model, kernel, 16)?;
    let batch = (robot.batch_fn)(kernel).ok_or_else(|| {
        format!(
            "kernel '{kernel}' has no batched form (those: {:?})",
            robot.batched
        )
    })?;
    // 4 groups of 4 input sets, each in the lane layout: lanes[g][arg][i][l].
    let lanes: Vec<Vec<Vec<[f64; 4]>>> = prepared
        .inputs
        .chunks_exact(4)
        .map(|g| aerovdc_sim::twins::interleave(g.try_into().expect("chunks of 4")))
        .collect();
    let views: Vec<Vec<&[[f64; 4]]>> = lanes
        .iter()
        .map(|g| g.iter().map(Vec::as_slice).collect())
        .collect();
    let mut bufs: Vec<Vec<[f64; 4]>> = prepared
        .outputs
        .iter()
        .map(|o| vec![[0.0; 4]; o.len()])
        .collect();
    let mut outs: Vec<&mut [[f64; 4]]> = bufs.iter_mut().map(Vec::as_mut_slice).collect();
    let mut sum = 0.0;
    for i in 0..calls as usize {
        batch(black_box(&views[i % views.len()]), black_box(&mut outs));
        sum += outs.first().and_then(|o| o.first()).map_or(0.0, |x| x[0]);
    }
    Ok(sum)
}

/// The name of a whole controller step in the bench output: `vdc_step_<scenario>[_rotors]`.
pub fn controller_step_name(scenario: Scenario, rotors: bool) -> String {
    format!(
        "vdc_step_{scenario:?}{}",
        if rotors { "_rotors" } else { "" }
    )
}

/// The scenario and form of a `vdc_step_*` name.
pub fn parse_controller_step(name: &str) -> Option<(Scenario, bool)> {
    let rest = name.strip_prefix("vdc_step_")?;
    let (sc, rotors) = match rest.strip_suffix("_rotors") {
        Some(sc) => (sc, true),
        None => (rest, false),
    };
    let sc = match sc {
        "I" => Scenario::I,
        "II" => Scenario::II,
        "III" => Scenario::III,
        "IV" => Scenario::IV,
        _ => return None,
    };
    Some((sc, rotors))
}

/// Every controller step name, I–IV, lumped then with rotors.
pub fn controller_step_names() -> Vec<String> {
    [false, true]
        .iter()
        .flat_map(|&r| {
            [Scenario::I, Scenario::II, Scenario::III, Scenario::IV]
                .into_iter()
                .map(move |s| controller_step_name(s, r))
        })
        .collect()
}

/// Control cycles near hover, as a flying controller sees them: measurements with position within
/// ±2 cm, attitude within ±0.05 rad, small rates, arm within ±0.5 rad, rotors at hover speed
/// ±2 %, and references a few millimetres and milliradians away (the end-effector's from its
/// forward kinematics). (References far from the state time the first cycles of a recovery
/// instead.)
pub fn hover_cycles(robot: &RobotInfo, model: &Model, sets: usize) -> Vec<(Measured, Desired)> {
    use rand::Rng;
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x57e9);
    let n = model.n_arm();
    let hover = (model.hover_thrust_per_rotor() / model.rotors[0].k_thrust).sqrt();
    let ee = (robot.kernel_fn)("end_effector").expect("every robot has end_effector");
    (0..sets.max(1))
        .map(|_| {
            let mut x = Measured::default();
            let mut d = Desired::default();
            for i in 0..3 {
                x.position[i] = rng.random_range(-0.02..0.02);
                x.euler[i] = rng.random_range(-0.05..0.05);
                x.velocity[i] = rng.random_range(-0.05..0.05);
                x.velocity[3 + i] = rng.random_range(-0.05..0.05);
                d.base_position.value[i] = x.position[i] + rng.random_range(-0.005..0.005);
                d.base_euler.value[i] = x.euler[i] + rng.random_range(-0.005..0.005);
            }
            for j in 0..n {
                x.joints[j] = rng.random_range(-0.5..0.5);
                x.velocity[6 + j] = rng.random_range(-0.05..0.05);
                d.joints[j] = x.joints[j] + rng.random_range(-0.005..0.005);
            }
            for (i, r) in model.rotors.iter().enumerate() {
                x.joints[n + i] = rng.random_range(-3.0..3.0);
                x.velocity[6 + n + i] = r.direction.sign() * hover * rng.random_range(0.98..1.02);
            }
            let (mut r, mut j, mut jd) = ([0.0; 9], vec![0.0; 6 * (6 + n)], vec![0.0; 6 * (6 + n)]);
            let ok = ee(
                &[
                    &x.position,
                    &x.euler,
                    &x.joints[..n + model.n_rotors()],
                    &x.velocity[..6 + n],
                ],
                &mut [&mut d.ee_position.value, &mut r, &mut j, &mut jd],
            );
            debug_assert!(ok);
            for i in 0..3 {
                d.ee_position.value[i] += rng.random_range(-0.005..0.005);
            }
            (x, d)
        })
        .collect()
}

/// Times one whole controller step (`reset` from the measurement, then `step`), generated and
/// reference, side by side.
pub fn time_controller(
    robot: &RobotInfo,
    model: &Model,
    scenario: Scenario,
    rotors: bool,
    options: BenchOptions,
) -> Result<KernelTiming, String> {
    let err = |e: anyhow::Error| format!("{e:#}");
    let mut generated =
        crate::controllers::generated(robot, model, Some(scenario), Some(rotors)).map_err(err)?;
    let mut reference =
        crate::controllers::reference(robot, model, Some(scenario), Some(rotors)).map_err(err)?;
    let cycles = hover_cycles(robot, model, options.inputs);
    let mut failures = 0usize;
    let mut run = |c: &mut dyn Controller, i: usize| {
        let (x, desired) = &cycles[i % cycles.len()];
        c.reset(x);
        if c.step(0.0, 1e-3, black_box(x), black_box(desired)).is_err() {
            failures += 1;
        }
    };
    let gen_samples = sample(8, options.budget, |i| run(&mut generated, i));
    let ref_samples = sample(1, options.budget, |i| run(&mut reference, i));
    let (x, desired) = &cycles[0];
    generated.reset(x);
    let steady_samples = sample(8, options.budget, |_| {
        if generated
            .step(0.0, 1e-3, black_box(x), black_box(desired))
            .is_err()
        {
            failures += 1;
        }
    });
    if failures > 0 {
        return Err(format!(
            "{}: {failures} controller steps failed on hover states",
            controller_step_name(scenario, rotors)
        ));
    }
    let generated_ns = percentile(&gen_samples, 0.5);
    let reference_ns = percentile(&ref_samples, 0.5);
    Ok(KernelTiming {
        generated_ns,
        generated_p99_ns: percentile(&gen_samples, 0.99),
        reference_ns,
        reference_p99_ns: percentile(&ref_samples, 0.99),
        ops: 0,
        speedup: reference_ns / generated_ns,
        generated_steady_ns: Some(percentile(&steady_samples, 0.5)),
    })
}
