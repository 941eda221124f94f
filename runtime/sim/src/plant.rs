//! The multibody plant: the floating base, the arm and the rotors as spinning bodies, so the
//! gyroscopic coupling of the rotors is part of the dynamics (thesis §3.2, (3.36)–(3.37)).
//!
//! # State and kinematics
//!
//! ξ = (ᴵP_B0, E, q) and 𝒱 = [v_B0; ω_B0 (both in B0); q̇_m; q̇_p] (3.1), (3.10), plus the charge
//! drawn from the battery. The configuration rates are
//!
//! ```text
//! ᴵṖ_B0 = R_I_B0·v_B0,     Ė = G(E)⁻¹·ω_B0 (3.16),     q̇ = 𝒱[6..]
//! ```
//!
//! # Dynamics
//!
//! `𝓜·𝒱̇ + 𝒞·𝒱 + 𝒢 = Q + Q_aero` (3.36), with the generalized force
//! `Q = [F_drag + F_ground; τ_m; τ_p]`:
//! - τ_m: the arm joint torques of the input;
//! - τ_p: the motor torques on the rotor joints, given directly ([`RotorDrive::Torque`]) or by
//!   the ESC, motor and battery models from PWM pulses ([`RotorDrive::Pwm`], [`aerovdc_core::motor`],
//!   [`crate::battery`]);
//! - Q_aero: thrust `kT·q̇²` and drag torque `−kQ·sgn(q̇)·q̇²` of every rotor (3.28), through the
//!   robot's `rotor_aero_forces` (the `aero = true` part of `Robot::forward_dynamics`);
//! - F_ground: the ground contact at the landing gear, when there is a ground
//!   ([`crate::ground`]; off by default);
//! - F_drag: an optional aerodynamic drag on the base, `f_i = −(c1_i·v_i + c2_i·|v_i|·v_i)`,
//!   `m_i = −c_ω,i·ω_i` in B0 (not in the thesis, which notes drag only qualitatively in the
//!   §9 remark; off by default).
//!
//! Gravity can be switched off for tests: 𝒢 = bias at 𝒱 = 0 is then added back to Q.
//!
//! # Held object (§11.1.1: a 0.5 kg ball grasped at 6 s)
//!
//! A solid ball of mass m and radius r centred at the origin of B(n+1) (r = 0: a point mass),
//! exactly: with `J_v` the translational Jacobian of that point in I (`ᴵṖ_ee = J_v·𝒱`, from 𝒥_e
//! of (3.14) rotated by R_I_B(n+1)), `J_ω` the angular one in B(n+1) and `i = 2/5·m·r²` the
//! ball's moment of inertia (the same about every axis, so `ω × i·ω = 0`),
//!
//! ```text
//! 𝓜' = 𝓜 + m·J_vᵀ·J_v + i·J_ωᵀ·J_ω,
//! bias' = bias + m·J_vᵀ·(J̇_v·𝒱 − g) + i·J_ωᵀ·J̇_ω·𝒱,    g = [0, 0, −9.81]
//! ```
//!
//! and `J̇_v·𝒱 = R_I_ee·(ω_ee × v_ee + 𝒥̇_lin·𝒱)`. The grasp is an inelastic impact of a ball at
//! rest: `𝒱⁺ = 𝓜'⁻¹·𝓜·𝒱⁻` ([`Plant::grasp`]). On a generated robot J_v and J̇_v·𝒱 come from its
//! `end_effector` kernel ([`Robot::end_effector_jacobians`]) and 𝓜'⁻¹ by its
//! `forward_dynamics_held` kernel ([`Robot::solve_mass_held`]: m·J_vᵀ·J_v + i·J_ωᵀ·J_ω has no
//! rotor columns, so it adds to 𝓜's base-and-arm block and the sparse LᵀDL keeps its pattern);
//! otherwise (the interpreted [`crate::ReferenceRobot`], or
//! `PlantConfig::dense_mass_solve`) they use the interpreted kinematics of [`crate::reference`]
//! (they allocate; only while an object is held) and the dense Cholesky of 𝓜'.
//!
//! Without an object, 𝒱̇ = [`Robot::solve_mass`] of the right-hand side: for a generated robot
//! its `forward_dynamics` kernel (CRBA and the sparse LᵀDL of 𝓜), no dense factorization.
//!
//! Every failure is an error: a non-finite state or input, a mass matrix that is not positive
//! definite, the Euler singularity of G (|cos Θ| ≈ 0).

use crate::battery::{Battery, BatteryParams};
use crate::ground::{Contact, Ground};
use crate::reference::{
    bodies, generalized_jacobian, generalized_jacobian_dot, object_index, poses_in_inertial,
};
use crate::robot::{Generalized, Robot};
use crate::State;
use aerovdc_core::control::{MAX_ARM, MAX_ROTORS};
use aerovdc_core::error::SimError;
use aerovdc_core::euler::base_rotation_and_rate_inverse;
use aerovdc_core::motor::{Esc, MotorParams};
use aerovdc_model::{rotation_zyx, Model, GRAVITY};
use nalgebra::{DVector, Matrix3, SMatrix, Vector3};

/// The plant state: configuration ξ, generalized velocity 𝒱 (3.10) and the battery charge drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState<const NJ: usize, const ND: usize> {
    /// ᴵP_B0 (m).
    pub position: [f64; 3],
    /// E = [roll, pitch, yaw] (rad), `R_I_B0 = Rz·Ry·Rx`.
    pub euler: [f64; 3],
    /// [q_m; q_p] (rad).
    pub joints: [f64; NJ],
    /// 𝒱 = [v_B0; ω_B0; q̇_m; q̇_p].
    pub velocity: [f64; ND],
    /// Charge drawn from the battery since t = 0 (C).
    pub charge_drawn: f64,
}

impl<const NJ: usize, const ND: usize> PlantState<NJ, ND> {
    /// At rest at `position`, level, every joint at zero.
    pub fn rest(position: [f64; 3]) -> Self {
        PlantState {
            position,
            euler: [0.0; 3],
            joints: [0.0; NJ],
            velocity: [0.0; ND],
            charge_drawn: 0.0,
        }
    }

    /// From a [`State`] of the right sizes.
    pub fn from_state(s: &State) -> Result<Self, SimError> {
        if s.joint_positions.len() != NJ {
            return Err(SimError::DimensionMismatch {
                what: "joint positions",
                expected: NJ,
                got: s.joint_positions.len(),
            });
        }
        if s.velocity.len() != ND {
            return Err(SimError::DimensionMismatch {
                what: "velocity",
                expected: ND,
                got: s.velocity.len(),
            });
        }
        let mut out = PlantState::rest(s.base_position.into());
        out.euler = s.base_euler.into();
        out.joints.copy_from_slice(s.joint_positions.as_slice());
        out.velocity.copy_from_slice(s.velocity.as_slice());
        Ok(out)
    }

    /// The same configuration and velocity as a [`State`].
    pub fn to_state(&self) -> State {
        State {
            base_position: Vector3::from(self.position),
            base_euler: Vector3::from(self.euler),
            joint_positions: DVector::from_column_slice(&self.joints),
            velocity: DVector::from_column_slice(&self.velocity),
        }
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        let finite = |x: &[f64]| x.iter().all(|x| x.is_finite());
        finite(&self.position)
            && finite(&self.euler)
            && finite(&self.joints)
            && finite(&self.velocity)
            && self.charge_drawn.is_finite()
    }

    /// The RK4 step from `self` by `h` with the stage rates `k`: `self + h/6·(k1 + 2k2 + 2k3 +
    /// k4)`, in that order; an error if the result is not finite.
    pub(crate) fn rk4_sum(&self, h: f64, k: [&Self; 4]) -> Result<Self, SimError> {
        let out = self
            .add_scaled(h / 6.0, k[0])
            .add_scaled(h / 3.0, k[1])
            .add_scaled(h / 3.0, k[2])
            .add_scaled(h / 6.0, k[3]);
        if !out.is_finite() {
            return Err(SimError::NonFinite("plant state after an RK4 step"));
        }
        Ok(out)
    }

    /// `self + h·rate`, entry by entry (the RK4 stages).
    pub(crate) fn add_scaled(&self, h: f64, rate: &Self) -> Self {
        // One plain loop per array (they vectorise; a chain of zips does not).
        fn axpy<const N: usize>(x: &mut [f64; N], h: f64, r: &[f64; N]) {
            for (x, r) in x.iter_mut().zip(r) {
                *x += h * r;
            }
        }
        let mut out = *self;
        axpy(&mut out.position, h, &rate.position);
        axpy(&mut out.euler, h, &rate.euler);
        axpy(&mut out.joints, h, &rate.joints);
        axpy(&mut out.velocity, h, &rate.velocity);
        out.charge_drawn += h * rate.charge_drawn;
        out
    }
}

/// Aerodynamic drag on the base, per B0 axis (module doc). All zero by default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseDrag {
    /// c1 (N·s/m).
    pub linear: [f64; 3],
    /// c2 (N·s²/m²).
    pub quadratic: [f64; 3],
    /// c_ω (N·m·s/rad).
    pub angular: [f64; 3],
}

impl BaseDrag {
    fn validate(&self) -> Result<(), SimError> {
        if self
            .linear
            .iter()
            .chain(&self.quadratic)
            .chain(&self.angular)
            .all(|c| c.is_finite() && *c >= 0.0)
        {
            Ok(())
        } else {
            Err(SimError::BadConfig(format!(
                "base drag coefficients {self:?} must be finite and ≥ 0"
            )))
        }
    }

    /// The drag wrench at B0 in B0 for the base twist [v; ω].
    pub fn wrench(&self, v: &[f64]) -> [f64; 6] {
        let mut f = [0.0; 6];
        for i in 0..3 {
            f[i] = -(self.linear[i] * v[i] + self.quadratic[i] * v[i].abs() * v[i]);
            f[3 + i] = -self.angular[i] * v[3 + i];
        }
        f
    }
}

/// What the plant is built with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantConfig {
    /// Gravity on (default) or off (tests).
    pub gravity: bool,
    /// Rotor aerodynamics (3.28) on (default) or off.
    pub rotor_aero: bool,
    pub base_drag: BaseDrag,
    pub motor: MotorParams,
    pub esc: Esc,
    pub battery: BatteryParams,
    /// The ground and landing gear ([`crate::ground`]); `None` (default): free flight, as in
    /// the thesis.
    pub ground: Option<Ground>,
    /// Solve (3.36) by nalgebra's dense Cholesky of [`Robot::mass_matrix`] instead of
    /// [`Robot::solve_mass`] (a generated robot's `forward_dynamics` kernel). Off (default);
    /// it also computes the held object's Jacobians with the interpreted reference: the plant as
    /// it was, to compare (`benches/sim_speed.rs`, `AEROVDC_DENSE_FD=1 aerovdc sim`).
    pub dense_mass_solve: bool,
}

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig {
            gravity: true,
            rotor_aero: true,
            base_drag: BaseDrag::default(),
            motor: MotorParams::default(),
            esc: Esc::default(),
            battery: BatteryParams::default(),
            ground: None,
            dense_mass_solve: false,
        }
    }
}

/// How the rotors are driven during one hold interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RotorDrive {
    /// ESC pulse widths (µs), first m entries, through ESC, motor and battery.
    Pwm([f64; MAX_ROTORS]),
    /// Motor torques τ_p on the rotor joints (N·m, joint sense), first m entries: ideal motors.
    Torque([f64; MAX_ROTORS]),
}

/// The plant input, held constant between control updates (zero-order hold).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantInput {
    pub rotors: RotorDrive,
    /// τ_m (N·m), first n entries.
    pub joint_torques: [f64; MAX_ARM],
}

impl PlantInput {
    /// Ideal rotor torques and arm torques (extra entries ignored, missing ones zero).
    pub fn torques(rotor: &[f64], arm: &[f64]) -> Self {
        let mut r = [0.0; MAX_ROTORS];
        let mut a = [0.0; MAX_ARM];
        r.iter_mut().zip(rotor).for_each(|(d, s)| *d = *s);
        a.iter_mut().zip(arm).for_each(|(d, s)| *d = *s);
        PlantInput {
            rotors: RotorDrive::Torque(r),
            joint_torques: a,
        }
    }

    /// ESC pulses and arm torques.
    pub fn pwm(pulses: &[f64], arm: &[f64]) -> Self {
        let mut p = PlantInput::torques(&[], arm);
        let mut r = [0.0; MAX_ROTORS];
        r.iter_mut().zip(pulses).for_each(|(d, s)| *d = *s);
        p.rotors = RotorDrive::Pwm(r);
        p
    }
}

/// What the rates of one state need besides the robot's kernels ([`Plant::forces`]).
pub(crate) struct Forces<const ND: usize> {
    /// G(E)⁻¹ of (3.16).
    g_inv: Matrix3<f64>,
    /// R_I_B0.
    rot: Matrix3<f64>,
    elec: Electrical,
    /// Q = [F_drag + F_ground; τ_m; τ_p] (and 𝒢 without gravity).
    pub(crate) q_force: Generalized<ND>,
}

/// The electrical operating point of the rotors (telemetry, logs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Electrical {
    /// Battery terminal voltage (V); the open-circuit voltage for ideal torque drive.
    pub battery_voltage: f64,
    /// Battery current (A).
    pub battery_current: f64,
    pub duties: [f64; MAX_ROTORS],
    pub motor_currents: [f64; MAX_ROTORS],
    /// τ_p on the rotor joints (N·m, joint sense).
    pub rotor_torques: [f64; MAX_ROTORS],
}

/// A solid ball held with its centre at the origin of B(n+1) (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeldObject {
    /// (kg).
    pub mass: f64,
    /// (m); 0: a point mass.
    pub radius: f64,
}

impl HeldObject {
    /// A point mass of `mass` kg.
    pub fn point(mass: f64) -> Self {
        HeldObject { mass, radius: 0.0 }
    }

    /// Its moment of inertia about any axis through its centre, `2/5·m·r²` (kg·m²).
    pub fn inertia(&self) -> f64 {
        0.4 * self.mass * self.radius * self.radius
    }
}

/// [`Plant::object_terms`]: `ᴵṖ_obj = J_lin·𝒱`, `ᴵP̈_obj = J_lin·𝒱̇ + lin_bias`; the ball's
/// angular velocity in B(n+1) `ω = J_ang·𝒱`, `ω̇ = J_ang·𝒱̇ + ang_bias`.
struct ObjectTerms<const ND: usize> {
    j_lin: SMatrix<f64, 3, ND>,
    lin_bias: Vector3<f64>,
    j_ang: SMatrix<f64, 3, ND>,
    ang_bias: Vector3<f64>,
    /// Whether they came from the robot's kernels (then [`Robot::solve_mass`] is a generated
    /// robot's, and the held object's update goes through it).
    generated: bool,
    /// 6 + n: the columns past it (the rotors') are zero.
    nl: usize,
}

/// Mechanical energy (J).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    /// ½·𝒱ᵀ·𝓜'·𝒱.
    pub kinetic: f64,
    /// Σ m·g·z of every centre of mass (held object included).
    pub potential: f64,
}

/// The plant over any [`Robot`] (generated or [`crate::ReferenceRobot`]) and its [`Model`].
#[derive(Clone, Debug)]
pub struct Plant<R, const NJ: usize, const ND: usize> {
    robot: R,
    model: Model,
    config: PlantConfig,
    battery: Battery,
    held: Option<HeldObject>,
    n_arm: usize,
    n_rotors: usize,
    /// Spin sign s of every rotor (ccw +1, cw −1).
    spin: [f64; MAX_ROTORS],
}

impl<R: Robot<NJ, ND>, const NJ: usize, const ND: usize> Plant<R, NJ, ND> {
    /// Checks the sizes (NJ = n + m, ND = 6 + n + m, within the capacities of `control`) and
    /// the configuration.
    pub fn new(robot: R, model: Model, config: PlantConfig) -> Result<Self, SimError> {
        let (n_arm, n_rotors) = (model.n_arm(), model.n_rotors());
        let checks = [
            ("joints (NJ)", n_arm + n_rotors, NJ),
            ("generalized velocities (ND)", model.n_dof(), ND),
        ];
        for (what, expected, got) in checks {
            if expected != got {
                return Err(SimError::DimensionMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        if n_arm > MAX_ARM || n_rotors > MAX_ROTORS {
            return Err(SimError::BadConfig(format!(
                "{n_arm} arm joints and {n_rotors} rotors exceed the capacities {MAX_ARM}, {MAX_ROTORS}"
            )));
        }
        config.motor.validate()?;
        config.esc.validate()?;
        config.base_drag.validate()?;
        if let Some(g) = &config.ground {
            g.validate()?;
        }
        let battery = Battery::new(config.battery)?;
        let mut spin = [0.0; MAX_ROTORS];
        for (s, r) in spin.iter_mut().zip(&model.rotors) {
            *s = r.direction.sign();
        }
        Ok(Plant {
            robot,
            model,
            config,
            battery,
            held: None,
            n_arm,
            n_rotors,
            spin,
        })
    }

    pub fn robot(&self) -> &R {
        &self.robot
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn config(&self) -> &PlantConfig {
        &self.config
    }

    pub fn battery(&self) -> &Battery {
        &self.battery
    }

    /// The object held now, if any.
    pub fn held(&self) -> Option<HeldObject> {
        self.held
    }

    /// Spin sign s of rotor j (ccw +1, cw −1).
    pub fn spin(&self, j: usize) -> f64 {
        self.spin.get(j).copied().unwrap_or(0.0)
    }

    /// The state hovering at `position`: level, joints at zero, every rotor spinning at the
    /// speed whose thrust `kT·q̇²` carries the model's weight (in its spin sense).
    pub fn hover_state(&self, position: [f64; 3]) -> PlantState<NJ, ND> {
        let mut s = PlantState::rest(position);
        let thrust = self.model.hover_thrust_per_rotor();
        for (j, r) in self.model.rotors.iter().enumerate() {
            s.velocity[6 + self.n_arm + j] = self.spin[j] * (thrust / r.k_thrust).sqrt();
        }
        s
    }

    /// The rotors' electrical operating point and motor torques for `input` in state `s`.
    pub fn electrical(
        &self,
        s: &PlantState<NJ, ND>,
        input: &PlantInput,
    ) -> Result<Electrical, SimError> {
        let m = self.n_rotors;
        let mut e = Electrical {
            battery_voltage: 0.0,
            battery_current: 0.0,
            duties: [0.0; MAX_ROTORS],
            motor_currents: [0.0; MAX_ROTORS],
            rotor_torques: [0.0; MAX_ROTORS],
        };
        match &input.rotors {
            RotorDrive::Torque(t) => {
                if !t[..m].iter().all(|x| x.is_finite()) {
                    return Err(SimError::NonFinite("rotor torque input"));
                }
                e.rotor_torques[..m].copy_from_slice(&t[..m]);
                e.battery_voltage = self
                    .battery
                    .open_circuit_voltage(self.battery.soc(s.charge_drawn));
            }
            RotorDrive::Pwm(p) => {
                let mut omega = [0.0; MAX_ROTORS];
                for j in 0..m {
                    e.duties[j] = self.config.esc.duty(p[j])?;
                    omega[j] = self.spin[j] * s.velocity[6 + self.n_arm + j];
                }
                let bus = self.battery.bus(
                    s.charge_drawn,
                    &self.config.motor,
                    &e.duties[..m],
                    &omega[..m],
                );
                e.battery_voltage = bus.voltage;
                e.battery_current = bus.current;
                e.motor_currents = bus.motor_currents;
                for j in 0..m {
                    e.rotor_torques[j] =
                        self.spin[j] * self.config.motor.torque(bus.motor_currents[j]);
                }
            }
        }
        Ok(e)
    }

    /// 𝒱̇ of (3.36) in state `s` under `input` (object terms included while one is held).
    pub fn accelerations(
        &self,
        s: &PlantState<NJ, ND>,
        input: &PlantInput,
    ) -> Result<Generalized<ND>, SimError> {
        Ok(self.rates(s, input)?.0)
    }

    /// The time derivative of the whole state: `(𝒱̇, d/dt state)`.
    fn rates(
        &self,
        s: &PlantState<NJ, ND>,
        input: &PlantInput,
    ) -> Result<(Generalized<ND>, PlantState<NJ, ND>), SimError> {
        let f = self.forces(s, input)?;
        self.rates_with(s, &f)
    }

    /// [`Plant::rates`] after [`Plant::forces`]: the robot's kernels, the solve, the rates.
    #[inline(always)]
    pub(crate) fn rates_with(
        &self,
        s: &PlantState<NJ, ND>,
        f: &Forces<ND>,
    ) -> Result<(Generalized<ND>, PlantState<NJ, ND>), SimError> {
        let mut rhs = f.q_force - self.robot.bias_forces(&s.euler, &s.joints, &s.velocity);
        if self.config.rotor_aero {
            rhs += self.robot.rotor_aero_forces(&s.joints, &s.velocity);
        }
        let accel = self.solve(s, rhs)?;
        self.finish(s, f, accel)
    }

    /// What [`Plant::rates`] computes before the robot's kernels: the checks of `s` and
    /// `input`, G⁻¹ and R_I_B0, the electrical operating point and the generalized force Q.
    #[inline(always)]
    pub(crate) fn forces(
        &self,
        s: &PlantState<NJ, ND>,
        input: &PlantInput,
    ) -> Result<Forces<ND>, SimError> {
        if !s.is_finite() {
            return Err(SimError::NonFinite("plant state"));
        }
        if !input.joint_torques[..self.n_arm]
            .iter()
            .all(|x| x.is_finite())
        {
            return Err(SimError::NonFinite("joint torque input"));
        }
        let (rot, g_inv) =
            base_rotation_and_rate_inverse(&s.euler).ok_or(SimError::GimbalLock(s.euler[1]))?;
        let elec = self.electrical(s, input)?;

        // Generalized force Q = [F_drag; τ_m; τ_p].
        let mut q_force = Generalized::<ND>::zeros();
        let drag = self.config.base_drag.wrench(&s.velocity[..6]);
        for (i, f) in drag.iter().enumerate() {
            q_force[i] = *f;
        }
        if let Some(g) = &self.config.ground {
            let c = g.contact(&s.position, &rot, &s.velocity[..6]);
            for (i, f) in c.wrench.iter().enumerate() {
                q_force[i] += *f;
            }
        }
        for i in 0..self.n_arm {
            q_force[6 + i] = input.joint_torques[i];
        }
        for j in 0..self.n_rotors {
            q_force[6 + self.n_arm + j] = elec.rotor_torques[j];
        }
        if !self.config.gravity {
            q_force += self.robot.bias_forces(&s.euler, &s.joints, &[0.0; ND]);
        }
        Ok(Forces {
            g_inv,
            rot,
            elec,
            q_force,
        })
    }

    /// Whether [`Plant::solve`] is [`Robot::solve_mass`] alone (no held object, not the dense
    /// path), so that 4 plants can share one batched solve ([`Plant::rk4_step_x4`]).
    pub(crate) fn plain_solve(&self) -> bool {
        self.held.is_none() && !self.config.dense_mass_solve
    }

    /// 𝒱̇ from the right-hand side `rhs` = Q + Q_aero − bias of (3.36), with the held object's
    /// terms while one is held.
    #[inline(always)]
    fn solve(
        &self,
        s: &PlantState<NJ, ND>,
        mut rhs: Generalized<ND>,
    ) -> Result<Generalized<ND>, SimError> {
        Ok(match self.held {
            // (3.36) solved by the robot: for a generated one, its `forward_dynamics` kernel
            // (CRBA and the sparse LᵀDL of 𝓜, no dense matrix).
            None => {
                if !rhs.iter().all(|x| x.is_finite()) {
                    return Err(SimError::NonFinite("mass matrix or generalized force"));
                }
                if self.config.dense_mass_solve {
                    crate::robot::dense_solve_mass(&self.robot, &s.joints, &rhs)
                } else {
                    self.robot.solve_mass(&s.joints, &rhs)
                }
                .ok_or(SimError::SingularMassMatrix)?
            }
            // With a held object, 𝓜' = 𝓜 + m·J_vᵀ·J_v + i·J_ωᵀ·J_ω (module doc).
            Some(obj) => {
                let t = self.object_terms(s);
                let mut acc = t.lin_bias;
                if self.config.gravity {
                    acc.z += GRAVITY;
                }
                // rhs −= m·J_vᵀ·acc + i·J_ωᵀ·ω̇-bias, and U = [√m·J_v; √i·J_ω] so that
                // 𝓜' = 𝓜 + UᵀU: on a generated robot its `forward_dynamics_held` kernel (one
                // sparse LᵀDL), else the dense Cholesky. Columns past `nl` are zero.
                let (m, i) = (obj.mass, obj.inertia());
                let (sm, si) = (m.sqrt(), i.sqrt());
                let mut u = SMatrix::<f64, 6, ND>::zeros();
                for c in 0..t.nl {
                    let (jl, ja) = (t.j_lin.column(c), t.j_ang.column(c));
                    rhs[c] -= m * jl.dot(&acc) + i * ja.dot(&t.ang_bias);
                    for r in 0..3 {
                        u[(r, c)] = sm * jl[r];
                        u[(3 + r, c)] = si * ja[r];
                    }
                }
                if !rhs.iter().all(|x| x.is_finite()) {
                    return Err(SimError::NonFinite("mass matrix or generalized force"));
                }
                if t.generated {
                    self.robot.solve_mass_held(&s.joints, &u, &rhs)
                } else {
                    crate::robot::dense_solve_mass_held(&self.robot, &s.joints, &u, &rhs)
                }
                .ok_or(SimError::SingularMassMatrix)?
            }
        })
    }

    /// `(𝒱̇, d/dt state)` from 𝒱̇ and what [`Plant::forces`] found.
    #[inline(always)]
    pub(crate) fn finish(
        &self,
        s: &PlantState<NJ, ND>,
        f: &Forces<ND>,
        accel: Generalized<ND>,
    ) -> Result<(Generalized<ND>, PlantState<NJ, ND>), SimError> {
        if !accel.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite("accelerations"));
        }
        let Forces {
            g_inv, rot, elec, ..
        } = f;
        let v = Vector3::new(s.velocity[0], s.velocity[1], s.velocity[2]);
        let w = Vector3::new(s.velocity[3], s.velocity[4], s.velocity[5]);
        let p_dot = rot * v;
        let e_dot = g_inv * w;
        let mut rate = PlantState::rest(p_dot.into());
        rate.euler = e_dot.into();
        rate.joints.copy_from_slice(&s.velocity[6..]);
        rate.velocity.copy_from_slice(accel.as_slice());
        rate.charge_drawn = elec.battery_current;
        Ok((accel, rate))
    }

    /// The Jacobians of the held object's centre and their bias accelerations (module doc):
    /// R_I_B(n+1) and the rows of B(n+1) of 𝒥 and 𝒥̇ from the robot's kernels (generated
    /// robots, unless `dense_mass_solve` asks for the plant as it was), else the interpreted
    /// reference.
    fn object_terms(&self, s: &PlantState<NJ, ND>) -> ObjectTerms<ND> {
        let kernels = if self.config.dense_mass_solve {
            None
        } else {
            self.robot
                .end_effector_jacobians(&s.euler, &s.joints, &s.velocity)
        };
        let generated = kernels.is_some();
        let (r_ee, j, jd) = kernels.unwrap_or_else(|| {
            let st = s.to_state();
            let k = object_index(&self.model);
            let r_ee = poses_in_inertial(&self.model, &st)[k].rotation;
            let j = generalized_jacobian(&self.model, &st.joint_positions);
            let jd = generalized_jacobian_dot(&self.model, &st.joint_positions, &st.velocity);
            (
                r_ee,
                SMatrix::<f64, 6, ND>::from_fn(|r, c| j[(6 * k + r, c)]),
                SMatrix::<f64, 6, ND>::from_fn(|r, c| jd[(6 * k + r, c)]),
            )
        });
        // Only the base's and the arm's columns can be nonzero (a rotor's spin does not move
        // B(n+1)): the products run over those 6 + n (column-major storage, contiguous).
        let nl = 6 + self.n_arm;
        let (js, jds) = (j.as_slice(), jd.as_slice());
        let (mut twist, mut jd_vel) = ([0.0; 6], [0.0; 6]);
        for c in 0..nl {
            let vc = s.velocity[c];
            for r in 0..6 {
                twist[r] += js[6 * c + r] * vc;
                jd_vel[r] += jds[6 * c + r] * vc;
            }
        }
        let (v_ee, w_ee) = (
            Vector3::new(twist[0], twist[1], twist[2]),
            Vector3::new(twist[3], twist[4], twist[5]),
        );
        let jd_lin_vel = Vector3::new(jd_vel[0], jd_vel[1], jd_vel[2]);
        let mut j_lin = SMatrix::<f64, 3, ND>::zeros();
        let mut j_ang = SMatrix::<f64, 3, ND>::zeros();
        for c in 0..nl {
            let col = Vector3::new(js[6 * c], js[6 * c + 1], js[6 * c + 2]);
            j_lin.set_column(c, &(r_ee * col));
            j_ang.set_column(
                c,
                &Vector3::new(js[6 * c + 3], js[6 * c + 4], js[6 * c + 5]),
            );
        }
        ObjectTerms {
            j_lin,
            lin_bias: r_ee * (w_ee.cross(&v_ee) + jd_lin_vel),
            j_ang,
            ang_bias: Vector3::new(jd_vel[3], jd_vel[4], jd_vel[5]),
            generated,
            nl,
        }
    }

    /// The generalized mass matrix with the held object, 𝓜' (module doc).
    pub fn mass_matrix(&self, s: &PlantState<NJ, ND>) -> SMatrix<f64, ND, ND> {
        let mut mass = self.robot.mass_matrix(&s.joints);
        if let Some(obj) = self.held {
            let t = self.object_terms(s);
            mass += obj.mass * t.j_lin.transpose() * t.j_lin;
            mass += obj.inertia() * t.j_ang.transpose() * t.j_ang;
        }
        mass
    }

    /// The time derivative of the state (for custom integrators).
    pub fn derivative(
        &self,
        s: &PlantState<NJ, ND>,
        input: &PlantInput,
    ) -> Result<PlantState<NJ, ND>, SimError> {
        Ok(self.rates(s, input)?.1)
    }

    /// One classical fourth-order Runge–Kutta step of length `h` with `input` held.
    pub fn rk4_step(
        &self,
        s: &PlantState<NJ, ND>,
        input: &PlantInput,
        h: f64,
    ) -> Result<PlantState<NJ, ND>, SimError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(SimError::BadStep(h));
        }
        let k1 = self.derivative(s, input)?;
        let k2 = self.derivative(&s.add_scaled(0.5 * h, &k1), input)?;
        let k3 = self.derivative(&s.add_scaled(0.5 * h, &k2), input)?;
        let k4 = self.derivative(&s.add_scaled(h, &k3), input)?;
        s.rk4_sum(h, [&k1, &k2, &k3, &k4])
    }

    /// Attaches `object` at rest to the origin of B(n+1): the inelastic impact
    /// `𝒱⁺ = 𝓜'⁻¹·𝓜·𝒱⁻` (module doc), then the object is part of the dynamics.
    pub fn grasp(
        &mut self,
        s: &mut PlantState<NJ, ND>,
        object: HeldObject,
    ) -> Result<(), SimError> {
        let HeldObject { mass, radius } = object;
        if !(mass.is_finite() && mass > 0.0 && radius.is_finite() && radius >= 0.0) {
            return Err(SimError::BadConfig(format!(
                "held object of {mass} kg, radius {radius} m: both must be finite, mass > 0, \
                 radius ≥ 0"
            )));
        }
        let before = self.mass_matrix(s);
        self.held = Some(object);
        let after = self.mass_matrix(s);
        let vel = SMatrix::<f64, ND, 1>::from_column_slice(&s.velocity);
        let new = after
            .cholesky()
            .ok_or(SimError::SingularMassMatrix)?
            .solve(&(before * vel));
        if !new.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite("velocity after the grasp"));
        }
        s.velocity.copy_from_slice(new.as_slice());
        Ok(())
    }

    /// Lets go of the held object (it keeps its own momentum; the robot's 𝒱 is unchanged).
    pub fn release(&mut self) {
        self.held = None;
    }

    /// The ground contact in state `s` (`None` without a ground).
    pub fn contact(&self, s: &PlantState<NJ, ND>) -> Option<Contact> {
        let rot = rotation_zyx(s.euler[0], s.euler[1], s.euler[2]);
        self.config
            .ground
            .as_ref()
            .map(|g| g.contact(&s.position, &rot, &s.velocity[..6]))
    }

    /// Kinetic and potential energy of state `s` (held object included).
    pub fn energy(&self, s: &PlantState<NJ, ND>) -> Result<Energy, SimError> {
        if !s.is_finite() {
            return Err(SimError::NonFinite("plant state"));
        }
        let vel = SMatrix::<f64, ND, 1>::from_column_slice(&s.velocity);
        let kinetic = 0.5 * (vel.transpose() * self.mass_matrix(s) * vel)[(0, 0)];
        let st = s.to_state();
        let poses = poses_in_inertial(&self.model, &st);
        let mut potential = 0.0;
        for (b, pose) in bodies(&self.model).iter().zip(&poses) {
            let com = pose.rotation * b.inertia.com + pose.translation;
            potential += b.inertia.mass * GRAVITY * com.z;
        }
        if let Some(obj) = self.held {
            potential += obj.mass * GRAVITY * poses[object_index(&self.model)].translation.z;
        }
        Ok(Energy { kinetic, potential })
    }
}
