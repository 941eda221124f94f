//! Criterion benchmarks: every generated kernel beside its interpreted twin, per robot, in one
//! run (`cargo bench --bench kernels`; `-- inverse_dynamics` to filter). The same measurement
//! is available to users as `aerovdc bench`. `batched` times the batched plant kernels
//! (`NAME_x4`) against 4 scalar calls (`-- batched`); `controllers` times whole VDC steps
//! (`-- vdc_step_II_rotors`).

use aerovdc::robots::ROBOTS;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::SeedableRng;
use std::hint::black_box;

fn kernels(c: &mut Criterion) {
    for robot in ROBOTS {
        let model = robot.model().expect("a compiled-in robot's URDF is valid");
        for (kernel, _, out_lens) in robot.signatures {
            let generated = (robot.kernel_fn)(kernel).expect("listed kernel");
            let twin = aerovdc_sim::twins::reference_kernel(&model, kernel)
                .expect("every kernel has a twin");
            let mut rng = rand::rngs::StdRng::seed_from_u64(1);
            let sets: Vec<Vec<Vec<f64>>> = (0..64)
                .map(|_| aerovdc_sim::twins::random_inputs(&model, kernel, &mut rng))
                .collect();
            let views: Vec<Vec<&[f64]>> = sets
                .iter()
                .map(|s| s.iter().map(Vec::as_slice).collect())
                .collect();
            let mut outputs: Vec<Vec<f64>> = out_lens.iter().map(|&n| vec![0.0; n]).collect();
            let mut outs: Vec<&mut [f64]> = outputs.iter_mut().map(Vec::as_mut_slice).collect();
            let mut group = c.benchmark_group(format!("{}/{kernel}", robot.module));
            let mut i = 0usize;
            group.bench_function(BenchmarkId::new("generated", kernel), |b| {
                b.iter(|| {
                    i = (i + 1) % views.len();
                    generated(black_box(&views[i]), black_box(&mut outs))
                })
            });
            group.bench_function(BenchmarkId::new("reference", kernel), |b| {
                b.iter(|| {
                    i = (i + 1) % views.len();
                    twin(black_box(&views[i]), black_box(&mut outs))
                })
            });
            group.finish();
        }
    }
}

/// The batched kernels (`NAME_x4`, 4 states per call, one per SIMD lane) beside 4 calls of
/// the scalar kernel on the same 4 states, per robot (`-- batched`): `single-x4` and `batched`
/// each do 4 states per iteration, so their ratio is the per-state throughput gain. Inputs are
/// already in each layout (the transposition is the caller's).
fn batched(c: &mut Criterion) {
    for robot in ROBOTS {
        let model = robot.model().expect("a compiled-in robot's URDF is valid");
        for &kernel in robot.batched {
            let scalar = (robot.kernel_fn)(kernel).expect("listed kernel");
            let batch = (robot.batch_fn)(kernel).expect("listed batched kernel");
            let (_, _, out_lens) = *robot.signatures.iter().find(|s| s.0 == kernel).unwrap();
            let mut rng = rand::rngs::StdRng::seed_from_u64(1);
            // 16 groups of 4 states, each in both layouts.
            let sets: Vec<Vec<Vec<Vec<f64>>>> = (0..16)
                .map(|_| {
                    (0..4)
                        .map(|_| aerovdc_sim::twins::random_inputs(&model, kernel, &mut rng))
                        .collect()
                })
                .collect();
            let views: Vec<Vec<Vec<&[f64]>>> = sets
                .iter()
                .map(|g| {
                    g.iter()
                        .map(|s| s.iter().map(Vec::as_slice).collect())
                        .collect()
                })
                .collect();
            let lanes: Vec<Vec<Vec<[f64; 4]>>> = sets
                .iter()
                .map(|g| aerovdc_sim::twins::interleave(g.as_slice().try_into().expect("4 states")))
                .collect();
            let lane_views: Vec<Vec<&[[f64; 4]]>> = lanes
                .iter()
                .map(|g| g.iter().map(Vec::as_slice).collect())
                .collect();
            let mut outputs: Vec<Vec<f64>> = out_lens.iter().map(|&n| vec![0.0; n]).collect();
            let mut outs: Vec<&mut [f64]> = outputs.iter_mut().map(Vec::as_mut_slice).collect();
            let mut lane_outputs: Vec<Vec<[f64; 4]>> =
                out_lens.iter().map(|&n| vec![[0.0; 4]; n]).collect();
            let mut lane_outs: Vec<&mut [[f64; 4]]> =
                lane_outputs.iter_mut().map(Vec::as_mut_slice).collect();
            let mut group = c.benchmark_group(format!("{}/{kernel}/batched", robot.module));
            let mut i = 0usize;
            group.bench_function(BenchmarkId::new("single-x4", kernel), |b| {
                b.iter(|| {
                    i = (i + 1) % views.len();
                    let mut ok = true;
                    for state in &views[i] {
                        ok &= scalar(black_box(state), black_box(&mut outs));
                    }
                    ok
                })
            });
            group.bench_function(BenchmarkId::new("batched", kernel), |b| {
                b.iter(|| {
                    i = (i + 1) % lane_views.len();
                    batch(black_box(&lane_views[i]), black_box(&mut lane_outs))
                })
            });
            group.finish();
        }
    }
}

/// A whole controller step (`reset` from a hover measurement, then `step`) of every scenario and
/// form, generated beside reference, on the two thesis robots (`vdc_step_<scenario>[_rotors]`).
fn controllers(c: &mut Criterion) {
    use aerovdc_core::control::Controller;
    for module in ["thesis_sim_octo_arm2", "thesis_octo_arm3"] {
        let info = aerovdc::robots::robot(module).expect("built in");
        let model = info.model().expect("valid URDF");
        let cycles = aerovdc::bench::hover_cycles(info, &model, 64);
        for name in aerovdc::bench::controller_step_names() {
            let (sc, rotors) = aerovdc::bench::parse_controller_step(&name).expect("a step name");
            let mut generated =
                aerovdc::controllers::generated(info, &model, Some(sc), Some(rotors)).unwrap();
            let mut reference =
                aerovdc::controllers::reference(info, &model, Some(sc), Some(rotors)).unwrap();
            let mut group = c.benchmark_group(format!("{module}/{name}"));
            let mut i = 0usize;
            let mut run = |ctl: &mut dyn Controller| {
                i = (i + 1) % cycles.len();
                let (x, d) = &cycles[i];
                ctl.reset(x);
                black_box(ctl.step(0.0, 1e-3, black_box(x), d)).is_ok()
            };
            group.bench_function(BenchmarkId::new("generated", &name), |b| {
                b.iter(|| run(&mut generated))
            });
            group.bench_function(BenchmarkId::new("reference", &name), |b| {
                b.iter(|| run(&mut reference))
            });
            // Steady state: consecutive cycles on one state, the integrators and the rotor-speed
            // guess warm (what every cycle after the first costs in flight).
            let (x, d) = &cycles[0];
            generated.reset(x);
            group.bench_function(BenchmarkId::new("generated-steady", &name), |b| {
                b.iter(|| black_box(generated.step(0.0, 1e-3, black_box(x), d)).is_ok())
            });
            group.finish();
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1))
        .sample_size(30);
    targets = kernels, batched, controllers
}
criterion_main!(benches);
