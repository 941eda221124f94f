//! Four plants stepped in lockstep: one RK4 step of 4 (plant, state, input, step) at once,
//! each of the 4 stages calling the robot's batched kernels once for the 4 states
//! (`bias_forces_x4`, `rotor_aero_forces_x4`, `forward_dynamics_x4`: one state per SIMD lane)
//! instead of 4 times each kernel.
//!
//! Each lane's result is [`Plant::rk4_step`]'s for its plant, state, input and step **to the
//! bit**: every lane of a batched kernel is the scalar kernel to the bit (`aerovdc_math::lanes`),
//! and everything else (checks, electrical model, generalized force, the state update) is the
//! same scalar code per lane. The lanes are independent:
//!
//! - a lane whose plant holds an object, or asks for the dense solve, or whose robot has no
//!   batched kernels ([`Robot::batched`]), runs the scalar path inside the same call;
//! - a lane that fails (a non-finite state or input, a bad step, the Euler singularity, …)
//!   gets its error at the stage where [`Plant::rk4_step`] would have failed, and is left out
//!   of the later stages: the kernels' lane it occupied computes another lane's state, whose
//!   result is thrown away. The other lanes never see it.
//!
//! The 4 plants must be of one robot: the batched kernels are called through the first
//! batched lane's robot (for generated robots the type is the robot).
//!
//! Not faster yet (README, "Batched forms"): the three kernels are under half of an RK4 stage's
//! work, the rest stays scalar per lane, and the per-lane arrays this step moves around cost
//! more than the batched kernels save (callgrind at hover: 25.5k instructions per state and step
//! against 21.9k for [`Plant::rk4_step`]). `cargo bench --bench sim_speed -- plant_x4` measures
//! it; the simulator and the campaigns step each plant on its own.

use crate::plant::{Forces, Plant, PlantInput, PlantState};
use crate::robot::{Generalized, Robot};
use aerovdc_core::error::SimError;

/// One lane of a lockstep step: a plant, its state and its input.
pub type Lane<'a, R, const NJ: usize, const ND: usize> =
    (&'a Plant<R, NJ, ND>, &'a PlantState<NJ, ND>, &'a PlantInput);

/// `(𝒱̇, d/dt state)` of one lane.
type Rates<const NJ: usize, const ND: usize> =
    Result<(Generalized<ND>, PlantState<NJ, ND>), SimError>;

impl<R: Robot<NJ, ND>, const NJ: usize, const ND: usize> Plant<R, NJ, ND> {
    /// [`Plant::rk4_step`] of 4 lanes at once (module doc): lane `l` steps `lanes[l]` by
    /// `h[l]`. Each result equals `lanes[l].0.rk4_step(lanes[l].1, lanes[l].2, h[l])` to the bit.
    pub fn rk4_step_x4(
        lanes: [Lane<'_, R, NJ, ND>; 4],
        h: [f64; 4],
    ) -> [Result<PlantState<NJ, ND>, SimError>; 4] {
        let mut failed: [Option<SimError>; 4] = core::array::from_fn(|l| {
            (!(h[l].is_finite() && h[l] > 0.0)).then_some(SimError::BadStep(h[l]))
        });
        let s: [PlantState<NJ, ND>; 4] = core::array::from_fn(|l| *lanes[l].1);
        // The stages: k1 at s, k2 at s + h/2·k1, k3 at s + h/2·k2, k4 at s + h·k3.
        let mut k: [[PlantState<NJ, ND>; 4]; 4] = [s; 4];
        for stage in 0..4 {
            let at: [PlantState<NJ, ND>; 4] = core::array::from_fn(|l| match stage {
                0 => s[l],
                3 => s[l].add_scaled(h[l], &k[2][l]),
                _ => s[l].add_scaled(0.5 * h[l], &k[stage - 1][l]),
            });
            let active: [bool; 4] = core::array::from_fn(|l| failed[l].is_none());
            let rates = rates_x4(
                core::array::from_fn(|l| (lanes[l].0, &at[l], lanes[l].2)),
                active,
            );
            for (l, r) in rates.into_iter().enumerate() {
                match r {
                    Some(Ok((_, rate))) => k[stage][l] = rate,
                    Some(Err(e)) => failed[l] = Some(e),
                    None => {}
                }
            }
        }
        core::array::from_fn(|l| {
            if let Some(e) = failed[l].take() {
                return Err(e);
            }
            let out = s[l]
                .add_scaled(h[l] / 6.0, &k[0][l])
                .add_scaled(h[l] / 3.0, &k[1][l])
                .add_scaled(h[l] / 3.0, &k[2][l])
                .add_scaled(h[l] / 6.0, &k[3][l]);
            if !out.is_finite() {
                return Err(SimError::NonFinite("plant state after an RK4 step"));
            }
            Ok(out)
        })
    }
}

/// The rates of the `active` lanes (`None` for the others): [`Plant::forces`] per lane, the
/// robot's batched kernels for the lanes whose solve is the robot's alone, the scalar path for
/// the rest, [`Plant::finish`] per lane.
fn rates_x4<R: Robot<NJ, ND>, const NJ: usize, const ND: usize>(
    lanes: [Lane<'_, R, NJ, ND>; 4],
    active: [bool; 4],
) -> [Option<Rates<NJ, ND>>; 4] {
    let forces: [Option<Result<Forces<ND>, SimError>>; 4] =
        core::array::from_fn(|l| active[l].then(|| lanes[l].0.forces(lanes[l].1, lanes[l].2)));
    let batched: [bool; 4] = core::array::from_fn(|l| {
        matches!(forces[l], Some(Ok(_))) && lanes[l].0.plain_solve() && lanes[l].0.robot().batched()
    });
    let Some(first) = batched.iter().position(|&b| b) else {
        return core::array::from_fn(|l| scalar(lanes[l], &forces[l]));
    };
    if batched.iter().filter(|&&b| b).count() < 2 {
        return core::array::from_fn(|l| scalar(lanes[l], &forces[l]));
    }
    // The kernels' lanes: a batched lane's state, or the first batched lane's (result unused).
    let state = |l: usize| {
        if batched[l] {
            lanes[l].1
        } else {
            lanes[first].1
        }
    };
    let euler: [[f64; 3]; 4] = core::array::from_fn(|l| state(l).euler);
    let q: [[f64; NJ]; 4] = core::array::from_fn(|l| state(l).joints);
    let v: [[f64; ND]; 4] = core::array::from_fn(|l| state(l).velocity);
    let robot = lanes[first].0.robot();
    let bias = robot.bias_forces_x4(&euler, &q, &v);
    let with_aero = |l: usize| batched[l] && lanes[l].0.config().rotor_aero;
    let aero = (0..4)
        .any(with_aero)
        .then(|| robot.rotor_aero_forces_x4(&q, &v));
    let rhs: [Option<Generalized<ND>>; 4] = core::array::from_fn(|l| {
        let Some(Ok(f)) = forces[l].as_ref().filter(|_| batched[l]) else {
            return None;
        };
        // As Plant::rates_with: Q − bias, then + Q_aero.
        let mut rhs = f.q_force - bias[l];
        if let (true, Some(a)) = (with_aero(l), &aero) {
            rhs += a[l];
        }
        Some(rhs)
    });
    // As Plant::solve without an object: a non-finite rhs fails before the solve (its kernel
    // lane solves zeros instead).
    let finite = |l: usize| rhs[l].is_some_and(|r| r.iter().all(|x| x.is_finite()));
    let solve_rhs: [Generalized<ND>; 4] = core::array::from_fn(|l| {
        rhs[l]
            .filter(|_| finite(l))
            .unwrap_or_else(Generalized::zeros)
    });
    let accel = robot.solve_mass_x4(&q, &solve_rhs);
    core::array::from_fn(|l| {
        if !batched[l] {
            return scalar(lanes[l], &forces[l]);
        }
        let Some(Ok(f)) = &forces[l] else {
            unreachable!("a batched lane's forces are Ok")
        };
        if !finite(l) {
            return Some(Err(SimError::NonFinite("mass matrix or generalized force")));
        }
        Some(
            accel[l]
                .ok_or(SimError::SingularMassMatrix)
                .and_then(|a| lanes[l].0.finish(lanes[l].1, f, a)),
        )
    })
}

/// One lane on the scalar path, from its forces (`None`: the lane is not active).
fn scalar<R: Robot<NJ, ND>, const NJ: usize, const ND: usize>(
    lane: Lane<'_, R, NJ, ND>,
    forces: &Option<Result<Forces<ND>, SimError>>,
) -> Option<Rates<NJ, ND>> {
    forces.as_ref().map(|f| match f {
        Ok(f) => lane.0.rates_with(lane.1, f),
        Err(e) => Err(e.clone()),
    })
}
