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
//! Not faster than 4 × [`Plant::rk4_step`] (README, "Batched forms"): the three kernels are
//! under half of an RK4 stage's work, the rest stays scalar per lane, and the per-lane arrays
//! and transpositions cost about what the batched kernels save (callgrind at hover: 20.0k
//! instructions per state and step against 18.6k). `cargo bench --bench sim_speed -- plant_x4`
//! measures it; the simulator and the campaigns step each plant on its own.

use crate::plant::{Forces, Plant, PlantInput, PlantState};
use crate::robot::{Generalized, Robot};
use aerovdc_core::error::SimError;

/// One lane of a lockstep step: a plant, its state and its input.
pub type Lane<'a, R, const NJ: usize, const ND: usize> =
    (&'a Plant<R, NJ, ND>, &'a PlantState<NJ, ND>, &'a PlantInput);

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
        let s = |l: usize| lanes[l].1;
        // The stages: k1 at s, k2 at s + h/2·k1, k3 at s + h/2·k2, k4 at s + h·k3.
        let mut k = [[PlantState::rest([0.0; 3]); 4]; 4];
        let mut at = [PlantState::rest([0.0; 3]); 4];
        for stage in 0..4 {
            let (done, rest) = k.split_at_mut(stage);
            for l in 0..4 {
                at[l] = match stage {
                    0 => *s(l),
                    3 => s(l).add_scaled(h[l], &done[2][l]),
                    _ => s(l).add_scaled(0.5 * h[l], &done[stage - 1][l]),
                };
            }
            let stage_lanes = core::array::from_fn(|l| (lanes[l].0, &at[l], lanes[l].2));
            rates_x4(stage_lanes, &mut rest[0], &mut failed);
        }
        core::array::from_fn(|l| {
            if let Some(e) = failed[l].take() {
                return Err(e);
            }
            s(l).rk4_sum(h[l], [&k[0][l], &k[1][l], &k[2][l], &k[3][l]])
        })
    }
}

/// The rates (d/dt state) of the lanes that have not `failed` into `out`, or their error into
/// `failed`: [`Plant::forces`] per lane, the robot's batched kernels for the lanes whose solve
/// is the robot's alone (if there are at least two), the scalar path for the rest,
/// [`Plant::finish`] per lane.
fn rates_x4<R: Robot<NJ, ND>, const NJ: usize, const ND: usize>(
    lanes: [Lane<'_, R, NJ, ND>; 4],
    out: &mut [PlantState<NJ, ND>; 4],
    failed: &mut [Option<SimError>; 4],
) {
    let mut forces: [Option<Forces<ND>>; 4] = [None, None, None, None];
    for (l, &(plant, s, input)) in lanes.iter().enumerate() {
        if failed[l].is_none() {
            match plant.forces(s, input) {
                Ok(f) => forces[l] = Some(f),
                Err(e) => failed[l] = Some(e),
            }
        }
    }
    let mut batched: [bool; 4] = core::array::from_fn(|l| {
        forces[l].is_some() && lanes[l].0.plain_solve() && lanes[l].0.robot().batched()
    });
    if batched.iter().filter(|&&b| b).count() < 2 {
        batched = [false; 4];
    }
    // The scalar lanes.
    for (l, &(plant, s, _)) in lanes.iter().enumerate() {
        if let (false, Some(f)) = (batched[l], &forces[l]) {
            match plant.rates_with(s, f) {
                Ok((_, rate)) => out[l] = rate,
                Err(e) => failed[l] = Some(e),
            }
        }
    }
    let Some(first) = batched.iter().position(|&b| b) else {
        return;
    };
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
    // As Plant::rates_with: Q − bias, then + Q_aero; and as Plant::solve without an object, a
    // non-finite rhs fails before the solve (its kernel lane solves zeros instead).
    let mut rhs = [Generalized::<ND>::zeros(); 4];
    let mut finite = [false; 4];
    for l in 0..4 {
        let (true, Some(f)) = (batched[l], &forces[l]) else {
            continue;
        };
        let mut r = f.q_force - bias[l];
        if let (true, Some(a)) = (with_aero(l), &aero) {
            r += a[l];
        }
        finite[l] = r.iter().all(|x| x.is_finite());
        if finite[l] {
            rhs[l] = r;
        } else {
            failed[l] = Some(SimError::NonFinite("mass matrix or generalized force"));
        }
    }
    let accel = robot.solve_mass_x4(&q, &rhs);
    for (l, &(plant, s, _)) in lanes.iter().enumerate() {
        let (true, true, Some(f)) = (batched[l], finite[l], &forces[l]) else {
            continue;
        };
        match accel[l]
            .ok_or(SimError::SingularMassMatrix)
            .and_then(|a| plant.finish(s, f, a))
        {
            Ok((_, rate)) => out[l] = rate,
            Err(e) => failed[l] = Some(e),
        }
    }
}
