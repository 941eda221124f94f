//! Criterion benchmarks: every generated kernel beside its interpreted twin, per robot, in one
//! run (`cargo bench --bench kernels`; `-- inverse_dynamics` to filter). The same measurement
//! is available to users as `aerovdc bench`. `controllers` times whole VDC steps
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
    targets = kernels, controllers
}
criterion_main!(benches);
