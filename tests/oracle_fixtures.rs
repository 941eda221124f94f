//! The interpreted reference against Pinocchio (`tests/oracle/pinocchio_fixtures.py`): inverse
//! dynamics (rnea), forward dynamics (aba) and the mass matrix (crba) for every robot in
//! `robots/`, on randomized states with rotors at hundreds of rad/s; and the generated
//! `inverse_dynamics` and `mass_matrix` kernels (CRBA, split rotors) against the same numbers.
//!
//! Fixtures come from `tests/fixtures/` (committed) or, when `AEROVDC_FIXTURES` names a
//! directory, from there (`.ci/run` regenerates them live and points this test at them).
//! Metric: |ours − pinocchio| / max(1, |pinocchio|) per entry, at most 1e-9.

use aerovdc::eval::{eval_reference, StateJson, StatesJson};
use aerovdc_model::{load_model, Model};
use aerovdc_sim::reference::{forward_dynamics, generalized_mass_matrix};
use nalgebra::DVector;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const TOLERANCE: f64 = 1e-9;

#[derive(Deserialize)]
struct Wrenches {
    base_wrench: [f64; 6],
    joint_effort: BTreeMap<String, f64>,
}

#[derive(Deserialize)]
struct Inverse {
    results: Vec<Wrenches>,
}

#[derive(Deserialize)]
struct Forward {
    generalized_force: Wrenches,
    base_twist_dot: [f64; 6],
    joint_qdd: BTreeMap<String, f64>,
}

#[derive(Deserialize)]
struct MassMatrix {
    state_index: usize,
    joint_order: Vec<String>,
    rows: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct Fixture {
    robot: String,
    urdf: String,
    states: Vec<StateJson>,
    inverse: Inverse,
    forward: Vec<Forward>,
    mass_matrix: MassMatrix,
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn fixture_files() -> Vec<PathBuf> {
    let dir = std::env::var_os("AEROVDC_FIXTURES")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("tests/fixtures"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

fn err(ours: f64, theirs: f64) -> f64 {
    (ours - theirs).abs() / theirs.abs().max(1.0)
}

/// Generalized vector in model order from a base part and a by-name joint part.
fn generalized(model: &Model, base: &[f64; 6], joints: &BTreeMap<String, f64>) -> DVector<f64> {
    let mut v = DVector::zeros(model.n_dof());
    v.as_mut_slice()[..6].copy_from_slice(base);
    for (j, name) in model.joint_names().enumerate() {
        v[6 + j] = *joints
            .get(name)
            .unwrap_or_else(|| panic!("fixture lacks joint '{name}'"));
    }
    v
}

#[test]
fn every_robot_has_a_fixture() {
    let files = fixture_files();
    for entry in std::fs::read_dir(repo().join("robots")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "urdf") {
            // Fixtures are keyed by the file stem, the NAME of `robots/NAME.urdf`.
            let stem = path.file_stem().unwrap();
            assert!(
                files.iter().any(|f| f.file_stem().unwrap() == stem),
                "no fixture for {}",
                path.display()
            );
        }
    }
}

#[test]
fn reference_matches_pinocchio() {
    let files = fixture_files();
    assert!(!files.is_empty(), "no fixtures found");
    for file in files {
        let fx: Fixture = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let model = load_model(repo().join(&fx.urdf)).unwrap();
        assert_eq!(Path::new(&fx.urdf).file_stem().unwrap(), fx.robot.as_str());
        assert!(fx.states.len() >= 16, "{}: too few states", file.display());

        // Inverse dynamics through the eval interface.
        let input = StatesJson {
            states: fx.states.clone(),
        };
        let ours = eval_reference(&model, &input, false).unwrap();
        let mut worst_inverse: f64 = 0.0;
        for (o, t) in ours.results.iter().zip(&fx.inverse.results) {
            for k in 0..6 {
                worst_inverse = worst_inverse.max(err(o.base_wrench[k], t.base_wrench[k]));
            }
            for (name, theirs) in &t.joint_effort {
                let mine = o.joint_effort[name].as_f64().unwrap();
                worst_inverse = worst_inverse.max(err(mine, *theirs));
            }
            assert_eq!(o.joint_effort.len(), t.joint_effort.len());
        }

        // Forward dynamics.
        let mut worst_forward: f64 = 0.0;
        for (i, (s, f)) in fx.states.iter().zip(&fx.forward).enumerate() {
            let (state, _) = s.to_state(&model, i).unwrap();
            let force = generalized(
                &model,
                &f.generalized_force.base_wrench,
                &f.generalized_force.joint_effort,
            );
            let expected = generalized(&model, &f.base_twist_dot, &f.joint_qdd);
            let accel = forward_dynamics(&model, &state, &force, false).unwrap();
            for k in 0..model.n_dof() {
                worst_forward = worst_forward.max(err(accel[k], expected[k]));
            }
        }

        // Mass matrix, reordered by name.
        let mm = &fx.mass_matrix;
        let (state, _) = fx.states[mm.state_index].to_state(&model, 0).unwrap();
        let ours = generalized_mass_matrix(&model, &state.joint_positions);
        let names: Vec<&str> = model.joint_names().collect();
        let index = |k: usize| -> usize {
            if k < 6 {
                k
            } else {
                6 + names
                    .iter()
                    .position(|n| *n == mm.joint_order[k - 6])
                    .unwrap()
            }
        };
        let mut worst_mass: f64 = 0.0;
        for (r, row) in mm.rows.iter().enumerate() {
            for (c, theirs) in row.iter().enumerate() {
                worst_mass = worst_mass.max(err(ours[(index(r), index(c))], *theirs));
            }
        }
        println!(
            "{}: {} states, max error inverse {worst_inverse:.2e}, forward {worst_forward:.2e}, mass matrix {worst_mass:.2e}",
            fx.robot,
            fx.states.len()
        );
        assert!(
            worst_inverse < TOLERANCE,
            "{}: inverse dynamics error {worst_inverse:e}",
            fx.robot
        );
        assert!(
            worst_forward < TOLERANCE,
            "{}: forward dynamics error {worst_forward:e}",
            fx.robot
        );
        assert!(
            worst_mass < TOLERANCE,
            "{}: mass matrix error {worst_mass:e}",
            fx.robot
        );
    }
}

/// The generated kernels of the compiled-in robot against Pinocchio: `inverse_dynamics` on every
/// fixture state, `mass_matrix` on the fixture's mass-matrix state.
#[test]
fn generated_kernels_match_pinocchio() {
    for file in fixture_files() {
        let fx: Fixture = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let module = Path::new(&fx.urdf).file_stem().unwrap().to_str().unwrap();
        let info = aerovdc::robots::robot(module).unwrap_or_else(|| panic!("robot {module}"));
        let model = info.model().unwrap();
        let nd = model.n_dof();
        let names: Vec<&str> = model.joint_names().collect();
        let id = (info.kernel_fn)("inverse_dynamics").unwrap();
        let mut worst_inverse: f64 = 0.0;
        for (i, (s, t)) in fx.states.iter().zip(&fx.inverse.results).enumerate() {
            let (state, accel) = s.to_state(&model, i).unwrap();
            let euler: Vec<f64> = state.base_euler.iter().copied().collect();
            let mut tau = vec![0.0; nd];
            assert!(id(
                &[
                    &euler,
                    state.joint_positions.as_slice(),
                    state.velocity.as_slice(),
                    accel.as_slice()
                ],
                &mut [&mut tau]
            ));
            let want = generalized(&model, &t.base_wrench, &t.joint_effort);
            for k in 0..nd {
                worst_inverse = worst_inverse.max(err(tau[k], want[k]));
            }
        }
        let mm = &fx.mass_matrix;
        let (state, _) = fx.states[mm.state_index].to_state(&model, 0).unwrap();
        let mut m = vec![0.0; nd * nd];
        let f = (info.kernel_fn)("mass_matrix").unwrap();
        assert!(f(&[state.joint_positions.as_slice()], &mut [&mut m]));
        let index = |k: usize| -> usize {
            if k < 6 {
                k
            } else {
                6 + names
                    .iter()
                    .position(|n| *n == mm.joint_order[k - 6])
                    .unwrap()
            }
        };
        let mut worst_mass: f64 = 0.0;
        for (r, row) in mm.rows.iter().enumerate() {
            for (c, theirs) in row.iter().enumerate() {
                worst_mass = worst_mass.max(err(m[index(r) * nd + index(c)], *theirs));
            }
        }
        println!(
            "{} generated: inverse dynamics {worst_inverse:.2e}, mass matrix {worst_mass:.2e}",
            fx.robot
        );
        assert!(worst_inverse < TOLERANCE, "{}: {worst_inverse:e}", fx.robot);
        assert!(worst_mass < TOLERANCE, "{}: {worst_mass:e}", fx.robot);
    }
}

/// The generated forward dynamics against Pinocchio's `aba` on every fixture state: `rhs` =
/// the fixture's generalized force − the generated `bias_forces` (𝒞·𝒱 + 𝒢 of (3.36)), then the
/// generated `forward_dynamics` (CRBA and the sparse LᵀDL of 𝓜). Tolerance 1e-10.
#[test]
fn generated_forward_dynamics_matches_pinocchio_aba() {
    const ABA_TOLERANCE: f64 = 1e-10;
    for file in fixture_files() {
        let fx: Fixture = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let module = Path::new(&fx.urdf).file_stem().unwrap().to_str().unwrap();
        let info = aerovdc::robots::robot(module).unwrap_or_else(|| panic!("robot {module}"));
        let model = info.model().unwrap();
        let nd = model.n_dof();
        let bias_forces = (info.kernel_fn)("bias_forces").unwrap();
        let forward_dynamics = (info.kernel_fn)("forward_dynamics").unwrap();
        let mut worst: f64 = 0.0;
        for (i, (s, f)) in fx.states.iter().zip(&fx.forward).enumerate() {
            let (state, _) = s.to_state(&model, i).unwrap();
            let euler: Vec<f64> = state.base_euler.iter().copied().collect();
            let (q, v) = (state.joint_positions.as_slice(), state.velocity.as_slice());
            let mut bias = vec![0.0; nd];
            assert!(bias_forces(&[&euler, q, v], &mut [&mut bias]));
            let force = generalized(
                &model,
                &f.generalized_force.base_wrench,
                &f.generalized_force.joint_effort,
            );
            let rhs: Vec<f64> = (0..nd).map(|k| force[k] - bias[k]).collect();
            let mut accel = vec![0.0; nd];
            assert!(forward_dynamics(&[q, &rhs], &mut [&mut accel]));
            let want = generalized(&model, &f.base_twist_dot, &f.joint_qdd);
            for k in 0..nd {
                worst = worst.max(err(accel[k], want[k]));
            }
        }
        println!(
            "{} generated forward dynamics vs pin.aba: {} states, worst {worst:.2e}",
            fx.robot,
            fx.forward.len()
        );
        assert!(worst < ABA_TOLERANCE, "{}: {worst:e}", fx.robot);
    }
}
