//! Criterion benchmarks of the simulator's speed (`cargo bench --bench sim_speed`;
//! `benches/sim_speed.sh` prints them beside MuJoCo stepping the same model).
//!
//! - `sim/<mission>/<path>`: one whole closed-loop mission as `aerovdc sim` flies it (the
//!   robot's controller and configuration, default — perfect — sensors, speed-loop ESCs,
//!   battery), without its files (`sim::run_varied` with `artifacts = false`: no log, no
//!   plots), for `thesis-11.2-I` on thesis_octo_arm3 and `thesis-11.1` on
//!   thesis_sim_octo_arm2. `path` is `kernel` (the plant solves (3.36) with the generated
//!   `forward_dynamics`: CRBA and sparse LᵀDL; the held object and the end-effector references
//!   by the generated `end_effector`) or `dense` (the simulator as it was, `AEROVDC_DENSE_FD=1`:
//!   the generated `mass_matrix` and nalgebra's dense Cholesky, the held object and the
//!   references by the interpreted kinematics). The throughput is simulated
//!   milliseconds, so criterion's `elem/s` ÷ 1000 is the factor over real time.
//! - `plant/<robot>/<path>`: the plant alone, one simulated second of RK4 substeps at the
//!   mission's substep (1/2040 s and 1/2000 s) from hover, no controller: what MuJoCo's
//!   `mj_step` does in `benches/mujoco_step.py`.
//! - `solve/<robot>/<path>`: one solve of (3.36) on random q, the two paths.
//! - `plant_x4/<robot>/<path>`: 4 plants (4 hover states, different arm poses), one simulated
//!   second each: `4-single` steps each with `rk4_step`, `lockstep` all 4 with
//!   `Plant::rk4_step_x4` (each RK4 stage's kernels batched, one state per SIMD lane; the same
//!   states to the bit). Throughput: 4000 simulated ms.

use aerovdc::robots::robot;
use aerovdc::sim::{run_varied, SimOptions};
use aerovdc::sim_robot::SimRobot;
use aerovdc::variation::Variation;
use aerovdc_sim::{Plant, PlantConfig, PlantInput, Robot};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

/// (robot, mission, RK4 substeps per simulated second).
const CASES: &[(&str, &str, f64)] = &[
    ("thesis_octo_arm3", "thesis-11.2-I", 2040.0),
    ("thesis_sim_octo_arm2", "thesis-11.1", 2000.0),
];

const PATHS: &[(&str, bool)] = &[("kernel", false), ("dense", true)];

fn set_dense(dense: bool) {
    // The simulator reads it once per run (src/sim.rs); a bench is one process, one thread.
    std::env::set_var("AEROVDC_DENSE_FD", if dense { "1" } else { "0" });
}

fn missions(c: &mut Criterion) {
    let out = std::env::temp_dir().join("aerovdc-bench-sim");
    for &(module, mission, _) in CASES {
        let info = robot(module).expect("built in");
        let opts = SimOptions {
            mission: Some(mission.to_string()),
            ..SimOptions::new(module, &out)
        };
        let fly = || {
            run_varied(
                SimRobot::Compiled(info),
                &opts,
                &Variation::default(),
                false,
            )
            .expect("the mission flies")
        };
        set_dense(false);
        let summary = fly();
        assert!(
            !summary.diverged,
            "{module} {mission}: {:?}",
            summary.failure
        );
        let mut group = c.benchmark_group(format!("sim/{mission}"));
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(20))
            .throughput(Throughput::Elements(
                (summary.flown_s * 1000.0).round() as u64
            ));
        for &(path, dense) in PATHS {
            set_dense(dense);
            group.bench_function(BenchmarkId::new(module, path), |b| {
                b.iter(|| black_box(fly()))
            });
        }
        set_dense(false);
        group.finish();
    }
}

/// One simulated second of the plant alone from hover under constant inputs.
fn plant_second<R: Robot<NJ, ND> + Default, const NJ: usize, const ND: usize>(
    c: &mut Criterion,
    module: &str,
    substeps: f64,
) {
    let model = aerovdc::robots::model(module).expect("robots/NAME.urdf loads");
    let mut group = c.benchmark_group(format!("plant/{module}"));
    group.sample_size(20).throughput(Throughput::Elements(1000));
    for &(path, dense) in PATHS {
        let cfg = PlantConfig {
            dense_mass_solve: dense,
            ..PlantConfig::default()
        };
        let plant = Plant::new(R::default(), model.clone(), cfg).expect("a valid plant");
        let s0 = plant.hover_state([0.0; 3]);
        let input = PlantInput::torques(&[], &[]);
        let h = 1.0 / substeps;
        let steps = substeps.round() as usize;
        group.bench_function(BenchmarkId::new("1s", path), |b| {
            b.iter(|| {
                let mut s = s0;
                for _ in 0..steps {
                    s = plant.rk4_step(&s, &input, h).expect("a finite step");
                }
                black_box(s)
            })
        });
    }
    group.finish();
}

/// One solve of (3.36), `𝓜⁻¹·rhs`: the generated `forward_dynamics` (`kernel`) against the
/// generated `mass_matrix` and nalgebra's dense Cholesky (`dense`), on 64 random states.
fn solve<R: Robot<NJ, ND> + Default, const NJ: usize, const ND: usize>(
    c: &mut Criterion,
    module: &str,
) {
    use rand::{Rng, SeedableRng};
    let robot = R::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let states: Vec<([f64; NJ], aerovdc_sim::robot::Generalized<ND>)> = (0..64)
        .map(|_| {
            let q: [f64; NJ] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            let rhs = aerovdc_sim::robot::Generalized::<ND>::from_fn(|_, _| {
                rng.random_range(-10.0..10.0)
            });
            (q, rhs)
        })
        .collect();
    let mut group = c.benchmark_group(format!("solve/{module}"));
    let mut i = 0usize;
    group.bench_function("kernel", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, rhs) = &states[i];
            black_box(robot.solve_mass(black_box(q), black_box(rhs)))
        })
    });
    group.bench_function("dense", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, rhs) = &states[i];
            black_box(aerovdc_sim::dense_solve_mass(
                &robot,
                black_box(q),
                black_box(rhs),
            ))
        })
    });
    group.finish();
}

/// 4 plants of one robot for one simulated second each: 4 × `rk4_step` against
/// `Plant::rk4_step_x4` (module doc).
fn plant_x4<R: Robot<NJ, ND> + Default, const NJ: usize, const ND: usize>(
    c: &mut Criterion,
    module: &str,
    substeps: f64,
) {
    let model = aerovdc::robots::model(module).expect("robots/NAME.urdf loads");
    let mut group = c.benchmark_group(format!("plant_x4/{module}"));
    group.sample_size(20).throughput(Throughput::Elements(4000));
    let plant = Plant::new(R::default(), model, PlantConfig::default()).expect("a valid plant");
    let s0: [_; 4] = std::array::from_fn(|l| {
        let mut s = plant.hover_state([0.0; 3]);
        s.joints[0] = 0.2 * l as f64;
        s
    });
    let input = PlantInput::torques(&[], &[]);
    let h = 1.0 / substeps;
    let steps = substeps.round() as usize;
    group.bench_function(BenchmarkId::new("1s", "4-single"), |b| {
        b.iter(|| {
            let mut s = s0;
            for s in &mut s {
                for _ in 0..steps {
                    *s = plant.rk4_step(s, &input, h).expect("a finite step");
                }
            }
            black_box(s)
        })
    });
    group.bench_function(BenchmarkId::new("1s", "lockstep"), |b| {
        b.iter(|| {
            let mut s = s0;
            for _ in 0..steps {
                let next =
                    Plant::rk4_step_x4(std::array::from_fn(|l| (&plant, &s[l], &input)), [h; 4]);
                s = next.map(|r| r.expect("a finite step"));
            }
            black_box(s)
        })
    });
    group.finish();
}

fn plants_x4(c: &mut Criterion) {
    use aerovdc::robots::{thesis_octo_arm3 as a3, thesis_sim_octo_arm2 as a2};
    plant_x4::<a3::Robot, { a3::N_JOINTS }, { a3::N_DOF }>(c, "thesis_octo_arm3", CASES[0].2);
    plant_x4::<a2::Robot, { a2::N_JOINTS }, { a2::N_DOF }>(c, "thesis_sim_octo_arm2", CASES[1].2);
}

fn solves(c: &mut Criterion) {
    use aerovdc::robots::{thesis_octo_arm3 as a3, thesis_sim_octo_arm2 as a2};
    solve::<a3::Robot, { a3::N_JOINTS }, { a3::N_DOF }>(c, "thesis_octo_arm3");
    solve::<a2::Robot, { a2::N_JOINTS }, { a2::N_DOF }>(c, "thesis_sim_octo_arm2");
}

fn plants(c: &mut Criterion) {
    use aerovdc::robots::{thesis_octo_arm3, thesis_sim_octo_arm2};
    plant_second::<
        thesis_octo_arm3::Robot,
        { thesis_octo_arm3::N_JOINTS },
        { thesis_octo_arm3::N_DOF },
    >(c, "thesis_octo_arm3", CASES[0].2);
    plant_second::<
        thesis_sim_octo_arm2::Robot,
        { thesis_sim_octo_arm2::N_JOINTS },
        { thesis_sim_octo_arm2::N_DOF },
    >(c, "thesis_sim_octo_arm2", CASES[1].2);
}

criterion_group!(benches, solves, missions, plants, plants_x4);
criterion_main!(benches);
