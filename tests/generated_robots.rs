//! The code `build.rs` generated for every `robots/*.urdf` (`aerovdc::robots`), against the DAG
//! interpreter on the very kernels it was emitted from: this checks the emitter (operands,
//! subtractions, literals, libm calls, output order), while `dag_parity` checks the kernels.

use aerovdc::codegen::emit::{emit_robot, kernel_counts};
use aerovdc::codegen::kernels::build_kernels;
use aerovdc::codegen::sym::{eval, Var};
use aerovdc::robots;
use aerovdc_model::load_model;
use rand::{Rng, SeedableRng};
use std::path::Path;

fn urdf(name: &str) -> String {
    format!("robots/{name}.urdf")
}

#[test]
fn every_robot_is_generated() {
    let mut stems: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/robots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    stems.sort();
    assert_eq!(robots::ALL, stems.as_slice());
}

#[test]
fn constants_describe_the_model() {
    let m = load_model(Path::new(env!("CARGO_MANIFEST_DIR")).join(urdf("thesis_sim_octo_arm2")))
        .unwrap();
    use robots::thesis_sim_octo_arm2 as r;
    assert_eq!(r::NAME, m.name);
    assert_eq!(r::SOURCE, "robots/thesis_sim_octo_arm2.urdf");
    assert_eq!((r::N_ARM, r::N_ROTORS, r::N_DOF), (2, 8, 16));
    assert_eq!(r::N_JOINTS, 10);
    assert!(r::JOINT_NAMES.iter().copied().eq(m.joint_names()));
    let kernels = build_kernels(&m);
    assert_eq!(r::KERNELS.len(), kernels.len());
    for (&(name, ops), k) in r::KERNELS.iter().zip(&kernels) {
        assert_eq!((name, ops), (k.name.as_str(), kernel_counts(k).total()));
    }
}

/// `aerovdc gen` prints what `build.rs` compiled (same front-end, same kernels, same emitter):
/// the constants of the compiled module appear in a fresh emission (tests run in the package
/// root, as build.rs does).
#[test]
fn fresh_emission_matches_the_compiled_module() {
    for name in robots::ALL {
        let m = load_model(Path::new(&urdf(name))).unwrap();
        let src = emit_robot(&m, &build_kernels(&m)).unwrap();
        assert!(src.contains(&format!("pub const SOURCE: &str = \"robots/{name}.urdf\";")));
    }
}

/// Every kernel of every robot: generated code = DAG interpreter on random inputs. The only
/// difference allowed is libm's sin/cos against std's (at most an ulp each).
#[test]
fn generated_code_matches_the_dag() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(2024);
    for name in robots::ALL {
        let m = load_model(Path::new(env!("CARGO_MANIFEST_DIR")).join(urdf(name))).unwrap();
        for k in build_kernels(&m) {
            // A loop-form kernel's DAG is one slot: slot r reads its inputs at offset r·len and
            // writes its outputs at r·len of each array.
            let r = k.repeat;
            for _ in 0..5 {
                let inputs: Vec<Vec<f64>> = k
                    .inputs
                    .iter()
                    .map(|i| {
                        (0..i.len * r)
                            .map(|_| rng.random_range(-2.0..2.0))
                            .collect()
                    })
                    .collect();
                let per_slot: Vec<Vec<f64>> = (0..r)
                    .map(|slot| {
                        let value = |v: &Var| {
                            let i = k.inputs.iter().position(|i| i.name == v.group).unwrap();
                            inputs[i][slot * k.inputs[i].len + v.index]
                        };
                        k.with_graph(|| eval(&k.all_outputs(), &value))
                    })
                    .collect();
                let mut want = Vec::new();
                let mut start = 0;
                for o in &k.outputs {
                    for slot in &per_slot {
                        want.extend_from_slice(&slot[start..start + o.exprs.len()]);
                    }
                    start += o.exprs.len();
                }
                let mut outputs: Vec<Vec<f64>> = k
                    .outputs
                    .iter()
                    .map(|o| vec![f64::NAN; o.exprs.len() * r])
                    .collect();
                let ins: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
                let mut outs: Vec<&mut [f64]> = outputs.iter_mut().map(Vec::as_mut_slice).collect();
                assert!(
                    robots::run_kernel(name, &k.name, &ins, &mut outs),
                    "{name}::{}",
                    k.name
                );
                let got: Vec<f64> = outputs.concat();
                assert_eq!(got.len(), want.len());
                let scale = want.iter().fold(1.0f64, |s, w| s.max(w.abs()));
                for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                    assert!(
                        (g - w).abs() <= 1e-12 * scale,
                        "{name}::{} output {i}: generated {g}, DAG {w}",
                        k.name
                    );
                }
            }
        }
    }
    assert!(!robots::run_kernel("no_such_robot", "x", &[], &mut []));
    assert!(!robots::run_kernel(
        robots::ALL[0],
        "no_such_kernel",
        &[],
        &mut []
    ));
}
