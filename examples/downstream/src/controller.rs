//! A controller of this crate's own, written against aerovdc's public controller interface
//! ([`aerovdc_core::control::Controller`]) and this robot's generated kernels: a geometric
//! SO(3) attitude controller on the base (Lee, Leok, McClamroch, "Geometric tracking control of
//! a quadrotor UAV on SE(3)", CDC 2010), altitude control for the thrust, and computed-torque
//! control of the arm on the generated `mass_matrix` and `bias_forces`.
//!
//! With R = R_I,B0(E) (`Rz·Ry·Rx`), R_d = R(E_d), ω the body angular velocity (𝒱[3..6]),
//! ω_d = G(E_d)·Ė_d and ω̇_d = G(E_d)·Ë_d + Ġ(E_d, Ė_d)·Ė_d (3.15)–(3.16):
//!
//! ```text
//! e_R = ½ vee(R_dᵀR − RᵀR_d),   e_ω = ω − RᵀR_d ω_d
//! α   = −(k_R e_R + k_ω e_ω + k_I ∫e_R)/J − (ω̂ RᵀR_d ω_d − RᵀR_d ω̇_d)   (Lee et al. (11): M = Jα + ω×Jω)
//! F_z = m (g + z̈_d + k_vz ė_z + k_pz e_z + k_iz ∫e_z) / (R₃₃ clamped ≥ 0.5)   (e_z = z_d − z)
//! q̈_a^cmd = q̈_d + K_d ė + K_p e                                                   (e = q_d − q)
//! v̇   = 𝓜_vv⁻¹ (F_z e₃ − bias_v − 𝓜_vω α − 𝓜_va q̈_a^cmd)   (the linear acceleration the thrust gives)
//! M   = 𝓜_ωv v̇ + 𝓜_ωω α + 𝓜_ωa q̈_a^cmd + bias_ω
//! τ_a = 𝓜_aa q̈_a^cmd + 𝓜_av v̇ + 𝓜_aω α + bias_a
//! ```
//!
//! 𝓜 is the generated `mass_matrix` at the measured q and bias the generated `bias_forces`
//! (𝒞·𝒱 + 𝒢) at the measured state, split into base linear (v), base angular (ω) and arm (a)
//! rows and columns (rotor accelerations neglected). 𝓜_ωω = J is the base's rotational
//! inertia about B0 with the arm and rotors, m = 𝓜[0, 0] the total mass. With the centre of
//! mass at B0 and the arm still, M reduces to Lee's Jα + ω×Jω (bias_ω); the other terms are the
//! arm's gravity, Coriolis and reaction moments on the base, and τ_a is the computed torque of
//! the arm on the arm rows of the full mass matrix. The integrals (bounded at ±0.5) take out
//! what the model leaves (the rotor aerodynamics and base drag of the plant).
//!
//! # Gains: one rule from the model
//!
//! Every loop is a critically damped (ζ = 1) second-order loop whose "inertia" is the model's,
//! so the same rule fits any robot: the attitude bandwidth ω_R = 1/(5 τ_s), a fifth of the
//! rotor speed loop's bandwidth (τ_s = [`SPEED_LOOP_TIME`], 10 ms: 20 rad/s), the altitude
//! ω_z = ω_R/4 and the arm ω_a = ω_R/2 (slower than the base, which absorbs the arm's
//! reaction). Then k_R = ω_R² J, k_ω = 2ζ ω_R J, k_I = ω_R³/5 J (matrix gains scaled by the
//! inertia, so every axis has the same closed-loop poles; the integral a fifth of the
//! bandwidth, as `aerovdc_core::pid`'s rule), k_pz = ω_z², k_vz = 2ζ ω_z, k_iz = ω_z³/5 (the
//! altitude loop's output is an acceleration, scaled by m), K_p = ω_a², K_d = 2ζ ω_a (per
//! joint, scaled by 𝓜_aa). No number here is tuned for `quad_pick`.

use crate::quad_pick::{self, N_ARM, N_DOF, N_JOINTS, N_ROTORS};
use aerovdc_core::actuation::SPEED_LOOP_TIME;
use aerovdc_core::control::{
    Actuation, Command, ControlError, Controller, Desired, Dims, Measured,
};
use aerovdc_core::euler::{euler_rate_matrix, euler_rate_matrix_dot};
use aerovdc_model::{rotation_zyx, GRAVITY};
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Damping ratio of every loop.
const ZETA: f64 = 1.0;
/// Bound of the integrals (rad·s, m·s).
const I_LIMIT: f64 = 0.5;

/// The natural frequencies of the loops (rad/s), module doc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bandwidths {
    pub attitude: f64,
    pub altitude: f64,
    pub arm: f64,
}

impl Bandwidths {
    /// The rule of the module doc: from the rotor speed loop's time constant.
    pub fn from_rotor_speed_loop(tau_s: f64) -> Self {
        let attitude = 1.0 / (5.0 * tau_s);
        Bandwidths {
            attitude,
            altitude: attitude / 4.0,
            arm: attitude / 2.0,
        }
    }
}

/// The controller of the module doc for this crate's generated robot.
#[derive(Clone, Debug)]
pub struct GeometricComputedTorque {
    pub bandwidths: Bandwidths,
    /// Largest total thrust (N): Σ kT·max_speed² of the rotors.
    max_thrust: f64,
    /// Joint effort limits (N·m or N) of the URDF.
    effort: [f64; N_ARM],
    /// ∫e_R dt (rad·s) and ∫e_z dt (m·s).
    int_r: Vector3<f64>,
    int_z: f64,
}

fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}

impl GeometricComputedTorque {
    /// The controller for `model` (the URDF the kernels were generated from), gains by the rule
    /// of the module doc.
    pub fn new(model: &aerovdc_model::Model) -> Self {
        let max_thrust = model
            .rotors
            .iter()
            .map(|r| {
                r.max_speed
                    .map_or(2.0 * model.hover_thrust_per_rotor(), |w| r.k_thrust * w * w)
            })
            .sum();
        let effort = std::array::from_fn(|i| {
            model
                .arm
                .get(i)
                .and_then(|l| l.joint.effort_limit)
                .unwrap_or(f64::INFINITY)
        });
        GeometricComputedTorque {
            bandwidths: Bandwidths::from_rotor_speed_loop(SPEED_LOOP_TIME),
            max_thrust,
            effort,
            int_r: Vector3::zeros(),
            int_z: 0.0,
        }
    }
}

impl Controller for GeometricComputedTorque {
    fn name(&self) -> &str {
        "geometric-computed-torque"
    }

    fn dims(&self) -> Dims {
        Dims {
            n_arm: N_ARM,
            n_rotors: N_ROTORS,
        }
    }

    fn actuation(&self) -> Actuation {
        Actuation::BaseWrench
    }

    fn reset(&mut self, _measured: &Measured) {
        self.int_r = Vector3::zeros();
        self.int_z = 0.0;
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
        let q: [f64; N_JOINTS] = std::array::from_fn(|i| measured.joints[i]);
        let v: [f64; N_DOF] = std::array::from_fn(|i| measured.velocity[i]);
        if !(q
            .iter()
            .chain(&v)
            .chain(&measured.euler)
            .chain(&measured.position))
        .all(|x| x.is_finite())
        {
            return Err(ControlError::BadMeasurement("geometric controller state"));
        }
        // The generated kernels at the measured state.
        let mut mm = [0.0; N_DOF * N_DOF];
        quad_pick::mass_matrix(&q, &mut mm);
        let mm = SMatrix::<f64, N_DOF, N_DOF>::from_row_slice(&mm);
        let mut bias = [0.0; N_DOF];
        quad_pick::bias_forces(&measured.euler, &q, &v, &mut bias);

        let (wr, wz, wa) = (
            self.bandwidths.attitude,
            self.bandwidths.altitude,
            self.bandwidths.arm,
        );

        // Arm: computed torque on the arm rows of 𝓜.
        let mut cmd = Command::zero(Actuation::BaseWrench);
        let mut qdd = [0.0; N_ARM];
        for (i, a) in qdd.iter_mut().enumerate() {
            let e = desired.joints[i] - q[i];
            let e_dot = desired.joint_rates[i] - v[6 + i];
            *a = desired.joint_accels[i] + 2.0 * ZETA * wa * e_dot + wa * wa * e;
        }
        // Attitude: Lee et al. on SO(3).
        let [r0, p0, y0] = measured.euler;
        let r = rotation_zyx(r0, p0, y0);
        let ed = &desired.base_euler;
        let rd = rotation_zyx(ed.value[0], ed.value[1], ed.value[2]);
        let (e_d, e_d_dot, e_d_ddot) = (
            Vector3::from(ed.value),
            Vector3::from(ed.rate),
            Vector3::from(ed.accel),
        );
        let g_d = euler_rate_matrix(&e_d);
        let w_d = g_d * e_d_dot;
        let w_d_dot = g_d * e_d_ddot + euler_rate_matrix_dot(&e_d, &e_d_dot) * e_d_dot;
        let w = Vector3::new(v[3], v[4], v[5]);
        let rtrd = r.transpose() * rd;
        let e_r = 0.5 * vee(&(rd.transpose() * r - rtrd));
        let e_w = w - rtrd * w_d;
        // Lee's moment is J·α + ω×Jω with this angular acceleration (the gains are J-scaled).
        let alpha =
            -(wr * wr * e_r + 2.0 * ZETA * wr * e_w) - (w.cross(&(rtrd * w_d)) - rtrd * w_d_dot);

        // Altitude: ṗ = R·v_B0.
        let p_dot = r * Vector3::new(v[0], v[1], v[2]);
        let ez = desired.base_position.value[2] - measured.position[2];
        let ez_dot = desired.base_position.rate[2] - p_dot.z;
        self.int_z = (self.int_z + ez * dt).clamp(-I_LIMIT, I_LIMIT);
        let az = desired.base_position.accel[2]
            + 2.0 * ZETA * wz * ez_dot
            + wz * wz * ez
            + wz.powi(3) / 5.0 * self.int_z;
        let tilt = r[(2, 2)].max(0.5);
        let mass = mm[(0, 0)];
        let thrust = (mass * (GRAVITY + az) / tilt).clamp(0.0, self.max_thrust);
        cmd.base_wrench[2] = thrust;

        // The base rows of the generated dynamics, 𝓜_b·𝒱̇ + bias_b = F_B0, with ω̇ = α, the arm
        // at q̈_a^cmd and the linear acceleration the thrust will give (rotor accelerations
        // neglected): v̇ = 𝓜_vv⁻¹(F_z e₃ − bias_v − 𝓜_vω α − 𝓜_va q̈_a^cmd).
        let block =
            |r0: usize, c0: usize| -> Matrix3<f64> { mm.fixed_view::<3, 3>(r0, c0).into_owned() };
        let arm_col = |r0: usize| -> Vector3<f64> {
            (0..N_ARM).fold(Vector3::zeros(), |acc, k| {
                acc + Vector3::new(mm[(r0, 6 + k)], mm[(r0 + 1, 6 + k)], mm[(r0 + 2, 6 + k)])
                    * qdd[k]
            })
        };
        let bias_v = Vector3::new(bias[0], bias[1], bias[2]);
        let bias_w = Vector3::new(bias[3], bias[4], bias[5]);
        let v_dot = block(0, 0)
            .try_inverse()
            .ok_or(ControlError::Singular("translational mass block"))?
            * (Vector3::new(0.0, 0.0, thrust) - bias_v - block(0, 3) * alpha - arm_col(0));
        let moment = block(3, 0) * v_dot + block(3, 3) * alpha + arm_col(3) + bias_w;

        // The arm rows of the same equations: 𝓜_aa q̈_a^cmd + 𝓜_a,b [v̇; α] + bias_a.
        for i in 0..N_ARM {
            let row = 6 + i;
            let base: f64 = (0..3)
                .map(|k| mm[(row, k)] * v_dot[k] + mm[(row, 3 + k)] * alpha[k])
                .sum();
            let tau: f64 =
                (0..N_ARM).map(|k| mm[(row, 6 + k)] * qdd[k]).sum::<f64>() + base + bias[row];
            cmd.joint_torques[i] = tau.clamp(-self.effort[i], self.effort[i]);
        }
        cmd.base_wrench[3..6].copy_from_slice(moment.as_slice());
        if !cmd.is_finite() {
            return Err(ControlError::NonFinite("geometric computed-torque command"));
        }
        Ok(cmd)
    }
}
