//! The Rust side of the MuJoCo open-loop cross-check (`tests/oracle/mujoco_openloop.py`):
//! the §11.1 robot under a fixed open-loop input for 2 s, with gravity and rotor aerodynamics
//! (3.28), integrated by the plant's RK4 at 2 kHz, written as CSV for the script to replay in
//! MuJoCo. Ignored by default (it only writes a file):
//!
//! ```text
//! AEROVDC_MUJOCO_OUT=/tmp/ours.csv cargo test -p aerovdc-runtime --release --test sim_mujoco -- --ignored
//! ```
//!
//! CSV: `#` header lines `urdf=`, `dt=`, `joints=` (arm then rotors, the order of the
//! columns), `tau=` (constant joint efforts, same order), `rotors=name:kT:kQ,…`; then columns
//! `t, x, y, z, roll, pitch, yaw, q…, v…` (𝒱 = [v_B0; ω_B0 in B0; q̇]), every 5 ms.

use aerovdc_sim::ReferenceRobot;
use aerovdc_sim::{Plant, PlantConfig, PlantInput, Simulator};
use std::fmt::Write as _;

const NJ: usize = 10;
const ND: usize = 16;
const DT: f64 = 0.0005;

#[test]
#[ignore = "writes the trajectory for tests/oracle/mujoco_openloop.py (set AEROVDC_MUJOCO_OUT)"]
fn mujoco_openloop_trajectory() {
    let Some(out) = std::env::var_os("AEROVDC_MUJOCO_OUT") else {
        println!("AEROVDC_MUJOCO_OUT is not set: nothing written");
        return;
    };
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/thesis_sim_octo_arm2.urdf")
        .canonicalize()
        .expect("robot file");
    let model = aerovdc_model::load_model(&urdf).expect("robot loads");
    let robot = ReferenceRobot::<NJ, ND>::new(model.clone()).unwrap();
    let plant = Plant::new(robot, model.clone(), PlantConfig::default()).unwrap();

    // Near hover: rotors ±0.2 % around the hover speed, a small initial twist, the arm moving.
    let mut s = plant.hover_state([0.1, -0.2, 1.0]);
    s.euler = [0.05, -0.03, 0.2];
    s.joints[0] = 0.1;
    s.joints[1] = -0.2;
    s.velocity[..6].copy_from_slice(&[0.1, -0.05, 0.02, 0.02, -0.01, 0.03]);
    s.velocity[6] = 0.2;
    s.velocity[7] = -0.1;
    let hover = s.velocity[8].abs();
    let mut tau = [0.0; NJ];
    tau[0] = 0.05;
    tau[1] = -0.02;
    for j in 0..8 {
        s.joints[2 + j] = 0.3 * j as f64;
        s.velocity[8 + j] *= 1.0 + 0.002 * (j as f64 - 3.5) / 3.5;
        let r = &model.rotors[j];
        tau[2 + j] = plant.spin(j) * r.k_drag * hover * hover;
    }
    let input = PlantInput::torques(&tau[2..], &tau[..2]);
    let mut sim = Simulator::new(plant, s).unwrap().with_max_step(DT).unwrap();

    let names: Vec<&str> = model.joint_names().collect();
    let mut csv = String::new();
    writeln!(csv, "# urdf={}", urdf.display()).unwrap();
    writeln!(csv, "# dt={DT}").unwrap();
    writeln!(csv, "# joints={}", names.join(",")).unwrap();
    let taus: Vec<String> = tau.iter().map(|x| format!("{x:e}")).collect();
    writeln!(csv, "# tau={}", taus.join(",")).unwrap();
    let rotors: Vec<String> = model
        .rotors
        .iter()
        .map(|r| format!("{}:{:e}:{:e}", r.joint.name, r.k_thrust, r.k_drag))
        .collect();
    writeln!(csv, "# rotors={}", rotors.join(",")).unwrap();
    let mut cols = vec!["t", "x", "y", "z", "roll", "pitch", "yaw"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    cols.extend(names.iter().map(|n| format!("q_{n}")));
    cols.extend(["vx", "vy", "vz", "wx", "wy", "wz"].map(String::from));
    cols.extend(names.iter().map(|n| format!("qd_{n}")));
    writeln!(csv, "{}", cols.join(",")).unwrap();
    let mut row = |t: f64, s: &aerovdc_sim::PlantState<NJ, ND>| {
        let vals: Vec<String> = [t]
            .iter()
            .chain(&s.position)
            .chain(&s.euler)
            .chain(&s.joints)
            .chain(&s.velocity)
            .map(|x| format!("{x:.17e}"))
            .collect();
        writeln!(csv, "{}", vals.join(",")).unwrap();
    };
    row(0.0, sim.state());
    for _ in 0..400 {
        sim.advance(&input, 10.0 * DT, |_, _| {}).unwrap();
        row(sim.time(), sim.state());
    }
    std::fs::write(&out, csv).expect("write the CSV");
    println!("wrote {}", std::path::Path::new(&out).display());
}
