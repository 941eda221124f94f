//! Criterion benchmarks: every generated kernel beside its interpreted twin, per robot, in one
//! run (`cargo bench --bench kernels`; `-- inverse_dynamics` to filter). The same measurement
//! is available to users as `aerovdc bench`.

use aerovdc::robots::ROBOTS;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::SeedableRng;
use std::hint::black_box;

fn kernels(c: &mut Criterion) {
    for robot in ROBOTS {
        let model = robot.model().expect("a compiled-in robot's URDF is valid");
        for (kernel, _, out_lens) in robot.signatures {
            let generated = (robot.kernel_fn)(kernel).expect("listed kernel");
            let twin =
                aerovdc::twins::reference_kernel(&model, kernel).expect("every kernel has a twin");
            let mut rng = rand::rngs::StdRng::seed_from_u64(1);
            let sets: Vec<Vec<Vec<f64>>> = (0..64)
                .map(|_| aerovdc::twins::random_inputs(&model, kernel, &mut rng))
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

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1))
        .sample_size(30);
    targets = kernels
}
criterion_main!(benches);
