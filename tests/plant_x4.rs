//! `Plant::rk4_step_x4`: 4 plants of one generated robot stepped in lockstep, the kernels of
//! each RK4 stage batched (one state per SIMD lane), against each plant's own `rk4_step`:
//! identical states to the bit after every step, on both kernel entries.
//!
//! The 4 plants differ (rotor aerodynamics off in one, base drag in one, ideal torques or PWM
//! through ESC, motor and battery, one holding a ball from step 100, so that lane takes the
//! scalar path from then on) and so do their inputs and step lengths. At step 150 lane 2's input
//! turns non-finite: it fails with the error `rk4_step` gives, and the other lanes go on
//! unchanged to the end.

use aerovdc::robots::math::dispatch;
use aerovdc::robots::thesis_sim_octo_arm2 as r;
use aerovdc_sim::plant::{BaseDrag, RotorDrive};
use aerovdc_sim::{HeldObject, Plant, PlantConfig, PlantInput, PlantState, ReferenceRobot, Robot};
use rand::{Rng, SeedableRng};

const NJ: usize = r::N_JOINTS;
const ND: usize = r::N_DOF;
const STEPS: usize = 300;

fn plants() -> [Plant<r::Robot, NJ, ND>; 4] {
    let model = aerovdc::robots::model("thesis_sim_octo_arm2").unwrap();
    let configs = [
        PlantConfig::default(),
        PlantConfig {
            rotor_aero: false,
            ..PlantConfig::default()
        },
        PlantConfig {
            base_drag: BaseDrag {
                linear: [0.3; 3],
                quadratic: [0.1; 3],
                angular: [0.02; 3],
            },
            ..PlantConfig::default()
        },
        PlantConfig::default(),
    ];
    configs.map(|c| Plant::new(r::Robot, model.clone(), c).unwrap())
}

/// Lane l's input at step k: torques near hover with a small wobble (PWM for lane 1).
fn input(l: usize, k: usize, rng: &mut impl Rng, plant: &Plant<r::Robot, NJ, ND>) -> PlantInput {
    let m = plant.model().n_rotors();
    let n = plant.model().n_arm();
    let arm: Vec<f64> = (0..n).map(|_| rng.random_range(-0.2..0.2)).collect();
    let mut i = if l == 1 {
        let mut p = PlantInput::torques(&[], &arm);
        let mut pwm = [0.0; aerovdc_core::control::MAX_ROTORS];
        for v in pwm.iter_mut().take(m) {
            *v = rng.random_range(1450.0..1550.0);
        }
        p.rotors = RotorDrive::Pwm(pwm);
        p
    } else {
        let t: Vec<f64> = (0..m)
            .map(|j| plant.spin(j) * rng.random_range(0.01..0.03))
            .collect();
        PlantInput::torques(&t, &arm)
    };
    if l == 2 && k == 150 {
        i.joint_torques[0] = f64::NAN;
    }
    i
}

fn bits(s: &PlantState<NJ, ND>) -> Vec<u64> {
    s.position
        .iter()
        .chain(&s.euler)
        .chain(&s.joints)
        .chain(&s.velocity)
        .chain([&s.charge_drawn])
        .map(|x| x.to_bits())
        .collect()
}

fn lockstep_equals_scalar_steps() {
    let mut batched = plants();
    let mut single = plants();
    let mut sb: [PlantState<NJ, ND>; 4] = core::array::from_fn(|l| {
        let mut s = batched[l].hover_state([0.0, 0.0, 1.0]);
        s.euler = [0.05 * l as f64, -0.03, 0.2];
        s.joints[0] = 0.3 - 0.1 * l as f64;
        s
    });
    let mut ss = sb;
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let mut alive = [true; 4];
    let mut failed_at = [None; 4];
    for k in 0..STEPS {
        if k == 100 {
            let ball = HeldObject {
                mass: 0.4,
                radius: 0.05,
            };
            batched[3].grasp(&mut sb[3], ball).unwrap();
            single[3].grasp(&mut ss[3], ball).unwrap();
        }
        let inputs: [PlantInput; 4] = core::array::from_fn(|l| input(l, k, &mut rng, &batched[l]));
        let h = [5e-4, 5e-4, 4e-4, 1e-3];
        let got = Plant::rk4_step_x4(
            core::array::from_fn(|l| (&batched[l], &sb[l], &inputs[l])),
            h,
        );
        for (l, g) in got.into_iter().enumerate() {
            if !alive[l] {
                continue;
            }
            let want = single[l].rk4_step(&ss[l], &inputs[l], h[l]);
            assert_eq!(g, want, "lane {l}, step {k} ({})", dispatch::describe());
            match want {
                Ok(s) => {
                    assert_eq!(bits(&g.unwrap()), bits(&s), "lane {l}, step {k}");
                    (sb[l], ss[l]) = (s, s);
                }
                Err(_) => {
                    alive[l] = false;
                    failed_at[l] = Some(k);
                }
            }
        }
    }
    assert_eq!(failed_at, [None, None, Some(150), None]);
    for l in [0, 1, 3] {
        assert!(sb[l].is_finite() && sb[l].velocity.iter().any(|&x| x != 0.0));
    }
    assert!(batched[3].held().is_some());
}

/// One test: the dispatch choice is global to the process.
#[test]
fn lockstep_rk4_steps_equal_each_plants_own_steps_to_the_bit() {
    dispatch::reset();
    lockstep_equals_scalar_steps();
    dispatch::force_baseline();
    lockstep_equals_scalar_steps();
    dispatch::reset();
}

/// A bad step length fails its lane alone; a robot without batched kernels (the interpreted
/// reference) takes the scalar path on every lane, with the same results.
#[test]
fn bad_steps_and_unbatched_robots() {
    let model = aerovdc::robots::model("thesis_sim_octo_arm2").unwrap();
    let p = Plant::new(r::Robot, model.clone(), PlantConfig::default()).unwrap();
    let s = p.hover_state([0.0; 3]);
    let i = PlantInput::torques(&[0.02; 8], &[0.1, -0.1]);
    let got = Plant::rk4_step_x4([(&p, &s, &i); 4], [1e-3, 0.0, f64::NAN, 1e-3]);
    let want = p.rk4_step(&s, &i, 1e-3);
    assert_eq!(got[0], want);
    assert_eq!(got[3], want);
    assert!(matches!(
        got[1],
        Err(aerovdc_core::error::SimError::BadStep(_))
    ));
    assert!(matches!(
        got[2],
        Err(aerovdc_core::error::SimError::BadStep(_))
    ));

    let reference = ReferenceRobot::<NJ, ND>::new(model.clone()).unwrap();
    assert!(!reference.batched() && r::Robot.batched());
    let q = Plant::new(reference, model, PlantConfig::default()).unwrap();
    let got = Plant::rk4_step_x4([(&q, &s, &i); 4], [1e-3; 4]);
    let want = q.rk4_step(&s, &i, 1e-3);
    assert!(got.iter().all(|g| *g == want));
}
