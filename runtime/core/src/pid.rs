//! The baseline of §11.1.2: "a conventional PID controller used in most of the commercially
//! available UAV flight controllers ... a PID controller is designed for each of these DOFs
//! independently". It tracks the Scenario I references (altitude, Euler angles, joints) and
//! outputs the base wrench F_B0 = [0, 0, F_z, M_x, M_y, M_z] ([`Actuation::BaseWrench`]) and
//! the joint torques.
//!
//! Per DOF, with e = reference − measurement and ė from the rates:
//!
//! ```text
//! u = kp·e + ki·∫e + kd·ė
//! F_z = m·(g + u_z)/(cos Φ·cos Θ)     (gravity feed-forward from the model's total mass,
//!                                       tilt compensation as commercial flight controllers do)
//! M_x, M_y, M_z = u_Φ, u_Θ, u_Ψ        (Euler-angle errors, ė = Ė_d − G⁻¹·ω (3.16))
//! τ_m,i = u_i                          (no gravity compensation: plain per-joint PID)
//! ```
//!
//! The yaw error is wrapped to (−π, π]. Anti-windup: the integral is clamped to ±`i_limit`
//! and is not advanced while the output is saturated in the direction of the error.
//!
//! # Gains ([`PidLoopGains::from_model`])
//!
//! Not in the thesis; chosen per DOF from the inertia the loop sees, the generalized mass
//! matrix diagonal 𝓜_ii at the home configuration (base angular entries include the arm and
//! the rotors; joint entries the links outboard), as a second-order loop of natural frequency
//! ω_n and damping ζ: `kp = I·ω_n²`, `kd = 2ζ·ω_n·I`, `ki = kp·ω_n/5`. For the altitude the
//! "inertia" is 1 (the loop output is an acceleration). Defaults:
//!
//! | loop | ω_n (rad/s) | ζ | on thesis_sim_octo_arm2 (𝓜_ii at home) |
//! |---|---|---|---|
//! | altitude | 4 | 1.0 | kp 16 s⁻², kd 8 s⁻¹, ki 12.8 s⁻³ |
//! | roll, pitch | 12 | 0.85 | I 0.361, 0.354 kg·m²: kp 52, 51 N·m/rad, kd 7.4, 7.2 N·m·s/rad |
//! | yaw | 4 | 0.9 | I 0.421 kg·m²: kp 6.7 N·m/rad, kd 3.0 N·m·s/rad |
//! | joints | 30 | 0.9 | I 0.059, 0.0074 kg·m²: kp 53, 6.7 N·m/rad, kd 3.2, 0.40 N·m·s/rad |
//!
//! Integral bounds: 0.5 m·s (altitude), 1 rad·s (others); outputs: 2g of vertical
//! acceleration, ±10 N·m moments, the URDF effort limits (10 N·m) for the joints.
//!
//! # Estimated feedback ([`PidLoopGains::for_estimated_feedback`])
//!
//! The arm has a light coupled mode: with the other joint free, joint i sees only
//! `1/(𝓜_arm⁻¹)_ii` (0.0136 and 0.0017 kg·m² on thesis_sim_octo_arm2, against 0.059 and
//! 0.0074 on the diagonal), so the joint loops above close at 60+ rad/s there. Joint rates
//! differentiated from 200 Hz encoders and filtered (`crate::estimator`, ≈ 20 ms of lag
//! with the default 15 Hz Butterworth) cannot damp that, and the arm goes unstable. For
//! sensor feedback the joint loops are designed on that effective inertia with ω_n = 12 rad/s
//! (kp 2.0 and 0.24 N·m/rad); the base loops are unchanged. The arm then sags under its load
//! (joint 2 by up to ≈ 1 rad when the ball is grasped) — a plain PID's limitation.
//!
//! The roll/pitch loops are as stiff as the 63 ms rotor-speed response of the default motor
//! and propeller ([`crate::motor`]) allows with margin; stiffer loops hold the attitude better
//! against the arm's and the ball's moments, which is what makes the base drift (on the
//! §11.1 mission: 5 cm in 4–6 s, as the thesis' PID and VDC-I drifted 4 cm in Fig. 11.6).

use crate::control::{
    Actuation, Command, ControlError, Controller, Desired, Dims, Measured, MAX_ARM,
};
use crate::error::SimError;
use crate::euler::euler_rate_matrix_inverse;
use aerovdc_model::{rotation_zyx, Model, GRAVITY};
use core::f64::consts::PI;
use nalgebra::{DMatrix, Vector3};
#[cfg(not(feature = "std"))]
use num_traits::Float;

/// Gains and limits of one PID loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Bound of |∫e| (error·s).
    pub i_limit: f64,
    /// Bound of |u| (the loop's output unit).
    pub output_limit: f64,
}

impl PidGains {
    /// `kp = I·ω²`, `kd = 2ζ·ω·I`, `ki = kp·ω/5`.
    pub fn second_order(inertia: f64, omega: f64, zeta: f64, output_limit: f64) -> Self {
        let kp = inertia * omega * omega;
        PidGains {
            kp,
            ki: kp * omega / 5.0,
            kd: 2.0 * zeta * omega * inertia,
            i_limit: 1.0,
            output_limit,
        }
    }

    fn is_valid(&self) -> bool {
        [self.kp, self.ki, self.kd, self.i_limit, self.output_limit]
            .iter()
            .all(|x| x.is_finite() && *x >= 0.0)
    }
}

/// Gains of every loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidLoopGains {
    /// Output: vertical acceleration (m/s²).
    pub altitude: PidGains,
    /// Outputs: moments (N·m) about x, y, z of B0.
    pub roll: PidGains,
    pub pitch: PidGains,
    pub yaw: PidGains,
    /// Outputs: joint torques (N·m), first n entries.
    pub joints: [PidGains; MAX_ARM],
}

impl PidLoopGains {
    /// The defaults of the module doc for `model`, for the true state (the thesis' simulation).
    /// `mass_matrix` is 𝓜 (3.37) at q = 0, N_d × N_d (the generated `mass_matrix` kernel or
    /// the reference's).
    pub fn from_model(model: &Model, mass_matrix: &DMatrix<f64>) -> Result<Self, SimError> {
        PidLoopGains::design(model, mass_matrix, false)
    }

    /// Softer joint loops for estimated feedback (module doc, "Estimated feedback").
    pub fn for_estimated_feedback(
        model: &Model,
        mass_matrix: &DMatrix<f64>,
    ) -> Result<Self, SimError> {
        PidLoopGains::design(model, mass_matrix, true)
    }

    fn design(model: &Model, m: &DMatrix<f64>, estimated: bool) -> Result<Self, SimError> {
        let n = model.n_arm();
        if m.nrows() != model.n_dof() || m.ncols() != model.n_dof() {
            return Err(SimError::DimensionMismatch {
                what: "the PID design's mass matrix size",
                expected: model.n_dof(),
                got: m.nrows(),
            });
        }
        // 1/(𝓜_arm⁻¹)_ii: the inertia joint i sees when the other joints are free.
        let arm_inverse = m.view((6, 6), (n, n)).into_owned().try_inverse();
        let limit_moment = 10.0;
        let mut joints = [PidGains::second_order(0.0, 30.0, 0.9, 0.0); MAX_ARM];
        for (i, g) in joints.iter_mut().enumerate().take(n) {
            let effort = model.arm[i].joint.effort_limit.unwrap_or(20.0);
            *g = match (&arm_inverse, estimated) {
                (Some(inv), true) if inv[(i, i)] > 0.0 => {
                    PidGains::second_order(1.0 / inv[(i, i)], 12.0, 0.9, effort)
                }
                _ => PidGains::second_order(m[(6 + i, 6 + i)], 30.0, 0.9, effort),
            };
        }
        let mut altitude = PidGains::second_order(1.0, 4.0, 1.0, 2.0 * GRAVITY);
        altitude.i_limit = 0.5;
        Ok(PidLoopGains {
            altitude,
            roll: PidGains::second_order(m[(3, 3)], 12.0, 0.85, limit_moment),
            pitch: PidGains::second_order(m[(4, 4)], 12.0, 0.85, limit_moment),
            yaw: PidGains::second_order(m[(5, 5)], 4.0, 0.9, limit_moment),
            joints,
        })
    }
}

/// One loop's integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Integrator {
    value: f64,
}

impl Integrator {
    /// u = kp·e + ki·∫e + kd·ė with clamping and conditional integration.
    fn step(&mut self, g: &PidGains, e: f64, e_dot: f64, dt: f64) -> f64 {
        let candidate = (self.value + e * dt).clamp(-g.i_limit, g.i_limit);
        let u = g.kp * e + g.ki * candidate + g.kd * e_dot;
        let saturated = u.abs() > g.output_limit && u.signum() == e.signum();
        if !saturated {
            self.value = candidate;
        }
        (g.kp * e + g.ki * self.value + g.kd * e_dot).clamp(-g.output_limit, g.output_limit)
    }
}

/// The per-DOF PID baseline.
#[derive(Clone, Debug)]
pub struct PidController {
    dims: Dims,
    mass: f64,
    /// Largest total thrust (N).
    max_thrust: f64,
    gains: PidLoopGains,
    /// altitude, roll, pitch, yaw, then joints.
    integrators: [Integrator; 4 + MAX_ARM],
}

fn wrap_pi(x: f64) -> f64 {
    // (x + π) mod 2π in [0, 2π), as f64::rem_euclid computes it (std-only).
    let r = (x + PI) % (2.0 * PI);
    let y = if r < 0.0 { r + 2.0 * PI } else { r } - PI;
    if y == -PI {
        PI
    } else {
        y
    }
}

impl PidController {
    /// A controller for `model` with `gains`. The total thrust is bounded by
    /// Σ kT·max_speed² (rotors without max_speed count 2× hover thrust).
    pub fn new(model: &Model, gains: PidLoopGains) -> Result<Self, ControlError> {
        let n = model.n_arm();
        if n > MAX_ARM || model.n_rotors() > crate::control::MAX_ROTORS {
            return Err(ControlError::Singular(
                "robot exceeds the controller capacities",
            ));
        }
        let all = [gains.altitude, gains.roll, gains.pitch, gains.yaw]
            .into_iter()
            .chain(gains.joints.into_iter().take(n));
        if !all.into_iter().all(|g| g.is_valid()) {
            return Err(ControlError::NonFinite("PID gains must be finite and ≥ 0"));
        }
        let hover = model.hover_thrust_per_rotor();
        let max_thrust = model
            .rotors
            .iter()
            .map(|r| match r.max_speed {
                Some(w) => r.k_thrust * w * w,
                None => 2.0 * hover,
            })
            .sum();
        Ok(PidController {
            dims: Dims {
                n_arm: n,
                n_rotors: model.n_rotors(),
            },
            mass: model.total_mass(),
            max_thrust,
            gains,
            integrators: [Integrator::default(); 4 + MAX_ARM],
        })
    }

    pub fn gains(&self) -> &PidLoopGains {
        &self.gains
    }
}

impl Controller for PidController {
    fn name(&self) -> &str {
        "pid"
    }

    fn dims(&self) -> Dims {
        self.dims
    }

    fn actuation(&self) -> Actuation {
        Actuation::BaseWrench
    }

    fn reset(&mut self, _measured: &Measured) {
        self.integrators = [Integrator::default(); 4 + MAX_ARM];
    }

    fn step(
        &mut self,
        _t: f64,
        dt: f64,
        measured: &Measured,
        desired: &Desired,
    ) -> Result<Command, ControlError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ControlError::BadDt(dt));
        }
        let n = self.dims.n_arm;
        let meas = measured
            .position
            .iter()
            .chain(&measured.euler)
            .chain(&measured.joints[..n])
            .chain(&measured.velocity[..6 + n]);
        if !meas.into_iter().all(|x| x.is_finite()) {
            return Err(ControlError::BadMeasurement("PID input"));
        }
        let des = desired
            .base_position
            .value
            .iter()
            .chain(&desired.base_position.rate)
            .chain(&desired.base_euler.value)
            .chain(&desired.base_euler.rate)
            .chain(&desired.joints[..n])
            .chain(&desired.joint_rates[..n]);
        if !des.into_iter().all(|x| x.is_finite()) {
            return Err(ControlError::BadDesired("PID reference"));
        }
        let e = Vector3::from(measured.euler);
        let g_inv = euler_rate_matrix_inverse(&e)
            .ok_or(ControlError::Singular("pitch at the Euler singularity"))?;
        let w = Vector3::new(
            measured.velocity[3],
            measured.velocity[4],
            measured.velocity[5],
        );
        let e_dot = g_inv * w;
        let r = rotation_zyx(e.x, e.y, e.z);
        let p_dot = r * Vector3::new(
            measured.velocity[0],
            measured.velocity[1],
            measured.velocity[2],
        );

        let gains = self.gains;
        let mut cmd = Command::zero(Actuation::BaseWrench);
        let ez = desired.base_position.value[2] - measured.position[2];
        let ez_dot = desired.base_position.rate[2] - p_dot.z;
        let az = self.integrators[0].step(&gains.altitude, ez, ez_dot, dt);
        let tilt = (e.x.cos() * e.y.cos()).max(0.5);
        cmd.base_wrench[2] = (self.mass * (GRAVITY + az) / tilt).clamp(0.0, self.max_thrust);

        let axes = [gains.roll, gains.pitch, gains.yaw];
        for k in 0..3 {
            let mut err = desired.base_euler.value[k] - measured.euler[k];
            if k == 2 {
                err = wrap_pi(err);
            }
            let err_dot = desired.base_euler.rate[k] - e_dot[k];
            cmd.base_wrench[3 + k] = self.integrators[1 + k].step(&axes[k], err, err_dot, dt);
        }
        for i in 0..n {
            let err = desired.joints[i] - measured.joints[i];
            let err_dot = desired.joint_rates[i] - measured.velocity[6 + i];
            cmd.joint_torques[i] = self.integrators[4 + i].step(&gains.joints[i], err, err_dot, dt);
        }
        if !cmd.is_finite() {
            return Err(ControlError::NonFinite("PID command"));
        }
        Ok(cmd)
    }
}
