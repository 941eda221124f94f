//! The batched kernels (`NAME_x4`, 4 states per call, one per SIMD lane) against the scalar
//! kernels they batch: every robot of `aerovdc::robots::ROBOTS`, every kernel of its `BATCHED`,
//! `SETS` batches of 4 random realistic input sets (`twins::random_inputs`). Each lane must
//! equal the scalar kernel on its state **to the bit** (the same IEEE operations in the same
//! order, module doc of `aerovdc_math::lanes`), on both dispatch entries: the one
//! `math::dispatch` picks on this CPU (AVX2 + FMA on an x86-64-v3 machine: `Avx4` against the
//! fused scalar body), then the baseline one (`Sse4` against `a * b + c`), forced by
//! `dispatch::force_baseline`. One test, as the choice is global to the process.
//!
//! Lanes are independent: one batch per kernel has a non-finite input in lane 0 and an angle
//! beyond the branch-free sin/cos range (libm's reduction) in lane 2, and the other lanes must
//! still equal their scalar results.

use aerovdc::robots::math::dispatch;
use aerovdc::robots::{RobotInfo, ROBOTS};
use aerovdc_sim::twins::{interleave, random_inputs};
use rand::SeedableRng;

const SETS: usize = 300;

/// Bitwise equality, any NaN equal to any NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Outputs of a batched call (`[output][i][lane]`).
type LaneOutputs = Vec<Vec<[f64; 4]>>;
/// Outputs of 4 scalar calls (`[lane][output][i]`).
type ScalarOutputs = [Vec<Vec<f64>>; 4];

/// The batched kernel's outputs on `sets` and the scalar kernel's on each lane.
fn run(info: &RobotInfo, kernel: &str, sets: &[Vec<Vec<f64>>; 4]) -> (LaneOutputs, ScalarOutputs) {
    let (_, _, out_lens) = *info
        .signatures
        .iter()
        .find(|s| s.0 == kernel)
        .expect("a batched kernel is a kernel");
    let scalar = (info.kernel_fn)(kernel).expect("listed");
    let batched = (info.batch_fn)(kernel).expect("BATCHED lists it");
    let lanes = interleave(sets);
    let ins: Vec<&[[f64; 4]]> = lanes.iter().map(Vec::as_slice).collect();
    let mut got: Vec<Vec<[f64; 4]>> = out_lens.iter().map(|&n| vec![[0.0; 4]; n]).collect();
    let mut outs: Vec<&mut [[f64; 4]]> = got.iter_mut().map(Vec::as_mut_slice).collect();
    assert!(batched(&ins, &mut outs), "{kernel}_x4 refused its inputs");
    let want = std::array::from_fn(|l| {
        let ins: Vec<&[f64]> = sets[l].iter().map(Vec::as_slice).collect();
        let mut bufs: Vec<Vec<f64>> = out_lens.iter().map(|&n| vec![0.0; n]).collect();
        let mut outs: Vec<&mut [f64]> = bufs.iter_mut().map(Vec::as_mut_slice).collect();
        assert!(scalar(&ins, &mut outs));
        bufs
    });
    (got, want)
}

/// The lanes of `got` that differ from `want`, as messages.
fn mismatches(
    what: &str,
    got: &[Vec<[f64; 4]>],
    want: &[Vec<Vec<f64>>; 4],
    lanes: std::ops::Range<usize>,
) -> Vec<String> {
    let mut out = Vec::new();
    for l in lanes {
        for (o, g) in got.iter().enumerate() {
            for (i, x) in g.iter().enumerate() {
                if !same(x[l], want[l][o][i]) {
                    out.push(format!(
                        "{what}: output {o}[{i}] lane {l}: batched {:e}, scalar {:e}",
                        x[l], want[l][o][i]
                    ));
                }
            }
        }
    }
    out
}

/// Every batched kernel of every robot on `sets` batches; the failures.
fn check(sets: usize) -> Vec<String> {
    let path = dispatch::describe();
    let mut failures = Vec::new();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for info in ROBOTS {
        let model = info.model().expect("robots/NAME.urdf loads");
        assert!(
            ["forward_dynamics", "bias_forces", "rotor_aero_forces"]
                .iter()
                .all(|k| info.batched.contains(k)),
            "{}: the plant's kernels have batched forms",
            info.module
        );
        for &kernel in info.batched {
            let what = format!("[{path}] {}::{kernel}_x4", info.module);
            let mut bits_differ_between_lanes = false;
            for _ in 0..sets {
                let s: [Vec<Vec<f64>>; 4] =
                    std::array::from_fn(|_| random_inputs(&model, kernel, &mut rng));
                let (got, want) = run(info, kernel, &s);
                bits_differ_between_lanes |= want[0] != want[1];
                failures.extend(mismatches(&what, &got, &want, 0..4).into_iter().take(3));
            }
            if !bits_differ_between_lanes {
                failures.push(format!("{what}: every lane had the same result"));
            }
            // Lane 0 non-finite, lane 2 with an angle for libm (the last input for
            // forward_dynamics' q, the first otherwise): lanes 1..3 unaffected.
            let mut s: [Vec<Vec<f64>>; 4] =
                std::array::from_fn(|_| random_inputs(&model, kernel, &mut rng));
            s[0][0][0] = f64::NAN;
            s[0][1][0] = f64::INFINITY;
            s[2][0][0] += 1.0e7;
            let (got, want) = run(info, kernel, &s);
            failures.extend(mismatches(&what, &got, &want, 1..4).into_iter().take(3));
        }
    }
    failures
}

#[test]
fn batched_kernels_match_the_scalar_kernels_lane_by_lane_to_the_bit() {
    assert!(!ROBOTS.is_empty());
    dispatch::reset();
    println!("Kernel entry: {}", dispatch::describe());
    let mut failures = check(SETS);
    let fused = dispatch::fma();
    dispatch::force_baseline();
    println!("Kernel entry: {}", dispatch::describe());
    failures.extend(check(SETS / 3));
    dispatch::reset();
    failures.extend(entries_differ_by_rounding_only(fused));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// On a CPU with AVX2 and FMA the two entries of `forward_dynamics_x4` differ in the last bits
/// (the AVX2 one ran fused multiply-adds); elsewhere both are the baseline and agree.
fn entries_differ_by_rounding_only(fused: bool) -> Vec<String> {
    let mut failures = Vec::new();
    let mut rng = rand::rngs::StdRng::seed_from_u64(8);
    for info in ROBOTS {
        let model = info.model().unwrap();
        let s: [Vec<Vec<f64>>; 4] =
            std::array::from_fn(|_| random_inputs(&model, "forward_dynamics", &mut rng));
        dispatch::reset();
        let (detected, _) = run(info, "forward_dynamics", &s);
        dispatch::force_baseline();
        let (baseline, _) = run(info, "forward_dynamics", &s);
        dispatch::reset();
        let mut worst = 0.0_f64;
        for (a, b) in detected.iter().flatten().zip(baseline.iter().flatten()) {
            for l in 0..4 {
                worst = worst.max((a[l] - b[l]).abs() / b[l].abs().max(1.0));
            }
        }
        if worst >= 1e-12 || (detected != baseline) != fused {
            failures.push(format!(
                "{}: entries differ by {worst:e} (fused entry: {fused})",
                info.module
            ));
        }
    }
    failures
}

/// The slice interface refuses wrong counts and lengths, like `kernel_fn`'s.
#[test]
fn batch_fn_refuses_mismatched_slices() {
    let info = &ROBOTS[0];
    let f = (info.batch_fn)("forward_dynamics").unwrap();
    let (q, rhs) = (
        vec![[0.0; 4]; info.n_arm + info.n_rotors],
        vec![[0.0; 4]; info.n_dof],
    );
    let mut out = vec![[0.0; 4]; info.n_dof];
    assert!(f(&[&q, &rhs], &mut [&mut out]));
    assert!(!f(&[&q], &mut [&mut out]));
    assert!(!f(&[&q, &rhs[1..]], &mut [&mut out]));
    assert!((info.batch_fn)("mass_matrix").is_none());
}
