//! The compiled generated kernels (`aerovdc::robots::NAME`, through `kernel_fn`) against their
//! interpreted-reference twins (`aerovdc_sim::twins`) on random realistic inputs: every robot of
//! `aerovdc::robots::ALL`, every kernel of its `SIGNATURES`, `SETS` input sets each.
//!
//! Metric (`twins::worst_error`): `|got − want| / max(1, |want|, scale)` with `scale` from
//! `twins::error_scales`: 1 except where the entries are inherently small sums of large
//! cancelling terms from rotor speeds of hundreds of rad/s — Y·θ̂ and Yᵀ·s of
//! `regressor_products_rotors` (terms of size |ω|·|V^(r)|·|θ̂|, the scale `tests/dag_parity_vdc.rs`
//! uses for the DAG) and ℬ of `constraint_matrices_rotors` (rotor gyroscopic wrenches and thrusts
//! of tens of N against the rest). Tolerance 1e-12.
//!
//! Fails when a generated kernel has no twin or the twin expects other array lengths.
//!
//! Both entries of every kernel are checked: the one `math::dispatch` picks on this CPU (the
//! AVX2 + FMA one on an x86-64-v3 machine), then the baseline one (`a * b + c`, SSE2), forced
//! by `dispatch::force_baseline`. One test, as the choice is global to the process.

use aerovdc::robots::math::dispatch;
use aerovdc::robots::{robot, ALL};
use aerovdc_sim::twins::{self, call, random_inputs, reference_kernel, worst_error};
use rand::SeedableRng;

const SETS: usize = 1000;
/// Input sets per kernel on the second, baseline, pass.
const BASELINE_SETS: usize = 300;
const TOL: f64 = 1e-12;

/// A stable seed per robot and kernel (FNV-1a of the names).
fn seed(robot: &str, kernel: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in robot.bytes().chain([0]).chain(kernel.bytes()) {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

#[test]
fn generated_kernels_match_their_reference_twins() {
    assert!(!ALL.is_empty());
    dispatch::reset();
    let detected = dispatch::describe();
    println!("Kernel entry: {detected}");
    let mut failures = check(SETS, detected);
    dispatch::force_baseline();
    println!("Kernel entry: {}", dispatch::describe());
    failures.extend(check(BASELINE_SETS, dispatch::describe()));
    dispatch::reset();
    failures.extend(paths_differ_by_rounding_only());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every kernel of every robot against its twin on `sets` input sets; the failures, each
/// prefixed with `path` (the dispatch choice in effect).
fn check(sets: usize, path: &str) -> Vec<String> {
    let mut failures = Vec::new();
    for &name in ALL {
        let info = robot(name).expect("every ALL entry has a RobotInfo");
        let model = aerovdc::robots::model(name).expect("robots/NAME.urdf loads");
        let generated: Vec<&str> = info.signatures.iter().map(|s| s.0).collect();
        assert_eq!(
            generated,
            twins::KERNELS,
            "{name}: the generated kernels and twins::KERNELS differ"
        );
        println!("{name} ({sets} input sets per kernel; worst scaled relative error):");
        for &(kernel, in_lens, out_lens) in info.signatures {
            let Some(twin) = reference_kernel(&model, kernel) else {
                failures.push(format!("{name}::{kernel}: no reference twin"));
                continue;
            };
            let (tin, tout) = twins::signature(&model, kernel).expect("twin has a signature");
            if tin != in_lens || tout != out_lens {
                failures.push(format!(
                    "{name}::{kernel}: generated lengths {in_lens:?} → {out_lens:?}, twin \
                     {tin:?} → {tout:?}"
                ));
                continue;
            }
            let f = (info.kernel_fn)(kernel).expect("kernel_fn knows every SIGNATURES name");
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed(name, kernel));
            let (mut worst, mut at) = (0.0_f64, 0);
            // Per output: the largest |want| seen (guards against comparing zeros with zeros).
            let mut size = vec![0.0_f64; out_lens.len()];
            for set in 0..sets {
                let inputs = random_inputs(&model, kernel, &mut rng);
                let ins: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
                let got = call(&model, kernel, &f, &ins).expect("generated call refused");
                let want = call(&model, kernel, &twin, &ins).expect("twin call refused");
                for (o, w) in want.iter().enumerate() {
                    size[o] = w.iter().fold(size[o], |m, x| m.max(x.abs()));
                }
                let e = worst_error(&model, kernel, &ins, &got, &want);
                if e > worst {
                    (worst, at) = (e, set);
                }
            }
            let flag = if worst < TOL { "" } else { "  FAIL" };
            let sizes: Vec<String> = size.iter().map(|x| format!("{x:.1e}")).collect();
            println!(
                "  {kernel:<28} {worst:.2e}{flag}   (max |output|: {})",
                sizes.join(", ")
            );
            if let Some(o) = size.iter().position(|&x| x == 0.0) {
                failures.push(format!("{name}::{kernel}: output {o} is zero on every set"));
            }
            if worst >= TOL {
                failures.push(format!("{name}::{kernel}: {worst:e} on input set {at}"));
            }
        }
    }
    failures
        .into_iter()
        .map(|f| format!("[{path}] {f}"))
        .collect()
}

/// On a CPU with AVX2 and FMA: the two entries of `inverse_dynamics` agree to 1e-12 but not to
/// the bit (the fused one rounds `a·b + c` once, so it did run fused instructions). Elsewhere,
/// where both calls take the baseline entry, they agree to the bit.
fn paths_differ_by_rounding_only() -> Vec<String> {
    let mut failures = Vec::new();
    let kernel = "inverse_dynamics";
    for &name in ALL {
        let info = robot(name).expect("listed");
        let model = aerovdc::robots::model(name).expect("robots/NAME.urdf loads");
        let f = (info.kernel_fn)(kernel).expect("every robot has inverse dynamics");
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed(name, "paths"));
        let (mut differ, mut worst) = (false, 0.0_f64);
        for _ in 0..20 {
            let inputs = random_inputs(&model, kernel, &mut rng);
            let ins: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
            dispatch::reset();
            let detected = call(&model, kernel, &f, &ins).expect("generated call refused");
            dispatch::force_baseline();
            let baseline = call(&model, kernel, &f, &ins).expect("generated call refused");
            dispatch::reset();
            differ |= detected != baseline;
            worst = worst.max(worst_error(&model, kernel, &ins, &detected, &baseline));
        }
        if worst >= TOL {
            failures.push(format!("{name}: the two entries differ by {worst:e}"));
        }
        if differ != dispatch::fma() {
            failures.push(format!(
                "{name}: entries {} on a {} CPU",
                if differ { "differ" } else { "agree to the bit" },
                dispatch::describe()
            ));
        }
    }
    failures
}
