//! The interface between a controller and whatever runs it (the simulator of `sim`, the flight
//! loop): what the controller is asked to track ([`Desired`]), what it measures ([`Measured`]),
//! and what it commands ([`Command`]). Every controller — the eight VDC variants of Ch. 6–8 and
//! the PID baseline of §11.1.2 — implements [`Controller`].
//!
//! All buffers are fixed capacity (`MAX_*`), so a control step moves no heap memory; the robot's
//! actual sizes are in the controller's [`Dims`].

/// Largest number of arm joints n a controller supports.
pub const MAX_ARM: usize = 8;
/// Largest number of rotors m.
pub const MAX_ROTORS: usize = 12;
/// Largest N_d = 6 + n + m.
pub const MAX_DOF: usize = 6 + MAX_ARM + MAX_ROTORS;
/// Largest N_b = n + m + 2 (base, arm links, held object, rotors; §3.1.2).
pub const MAX_BODIES: usize = MAX_ARM + MAX_ROTORS + 2;
/// Entries of one body's parameter vector θ (3.22).
pub const N_THETA: usize = aerovdc_model::N_THETA;

/// Sizes of one robot: n arm joints and m rotors (thesis §3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    pub n_arm: usize,
    pub n_rotors: usize,
}

impl Dims {
    /// N_d = 6 + n + m (3.10).
    pub fn n_dof(self) -> usize {
        6 + self.n_arm + self.n_rotors
    }
    /// 6 + n, the generalized velocity with the rotors lumped into the base (6.1).
    pub fn n_lumped(self) -> usize {
        6 + self.n_arm
    }
}

/// A desired trajectory of three coordinates with its first and second time derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ref3 {
    pub value: [f64; 3],
    pub rate: [f64; 3],
    pub accel: [f64; 3],
}

/// Desired trajectories at one instant (thesis §5.3). A scenario reads only what it controls:
/// I altitude (`base_position.value[2]`), base Euler angles, joints; II base position, yaw,
/// end-effector pose; III base position, yaw, joints; IV altitude, base Euler angles,
/// end-effector pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Desired {
    /// ᴵP_B0^(d) (m) and derivatives.
    pub base_position: Ref3,
    /// E_I,B0^(d) = [roll, pitch, yaw] (rad) and derivatives.
    pub base_euler: Ref3,
    /// q_m^(d), q̇_m^(d), q̈_m^(d): first n entries used.
    pub joints: [f64; MAX_ARM],
    pub joint_rates: [f64; MAX_ARM],
    pub joint_accels: [f64; MAX_ARM],
    /// ᴵP_B(n+1)^(d) of the end-effector frame (m) and derivatives.
    pub ee_position: Ref3,
    /// E_I,B(n+1)^(d) (rad) and derivatives.
    pub ee_euler: Ref3,
}

/// What the controller measures (or estimates) at one instant, in the thesis' coordinates
/// (`aerovdc_sim::State`): base position in I, Euler angles, joint positions [q_m; q_p] and the
/// generalized velocity 𝒱 = [v_B0; ω_B0 (both in B0); q̇_m; q̇_p] (3.10). Only the first
/// n + m joint and 6 + n + m velocity entries are used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    pub position: [f64; 3],
    pub euler: [f64; 3],
    pub joints: [f64; MAX_ARM + MAX_ROTORS],
    pub velocity: [f64; MAX_DOF],
}

impl Default for Measured {
    fn default() -> Self {
        Measured {
            position: [0.0; 3],
            euler: [0.0; 3],
            joints: [0.0; MAX_ARM + MAX_ROTORS],
            velocity: [0.0; MAX_DOF],
        }
    }
}

/// How the command actuates the rotors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuation {
    /// `base_wrench` = F_B0 = [0, 0, F_z, M_x, M_y, M_z] at B0 in B0 (6.19): rotors lumped into
    /// the base; the caller allocates it to rotor thrusts.
    BaseWrench,
    /// `rotor_torques` = τ_p, the motor torques of the rotors (8.5).
    RotorTorques,
}

/// A controller's output for one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    pub actuation: Actuation,
    /// F_B0 (6.19) in B0, [f; m]; meaningful for [`Actuation::BaseWrench`].
    pub base_wrench: [f64; 6],
    /// τ_m, first n entries (6.19), (8.5).
    pub joint_torques: [f64; MAX_ARM],
    /// τ_p, first m entries (8.5); meaningful for [`Actuation::RotorTorques`].
    pub rotor_torques: [f64; MAX_ROTORS],
    /// The required rotor speeds q̇_p^(r) the rotor-dynamics controllers integrate (rad/s),
    /// first m entries; zero otherwise.
    pub rotor_speeds: [f64; MAX_ROTORS],
}

impl Command {
    /// A zero command of the given kind.
    pub fn zero(actuation: Actuation) -> Self {
        Command {
            actuation,
            base_wrench: [0.0; 6],
            joint_torques: [0.0; MAX_ARM],
            rotor_torques: [0.0; MAX_ROTORS],
            rotor_speeds: [0.0; MAX_ROTORS],
        }
    }

    /// True when every entry is finite (the NaN/inf guard of the callers).
    pub fn is_finite(&self) -> bool {
        self.base_wrench
            .iter()
            .chain(&self.joint_torques)
            .chain(&self.rotor_torques)
            .chain(&self.rotor_speeds)
            .all(|x| x.is_finite())
    }
}

/// Why a control step produced no command.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("measurement is not finite ({0})")]
    BadMeasurement(&'static str),
    #[error("desired trajectory is not finite ({0})")]
    BadDesired(&'static str),
    #[error("singular configuration: {0}")]
    Singular(&'static str),
    #[error("the control law produced a non-finite value ({0})")]
    NonFinite(&'static str),
    #[error("time step dt = {0} must be finite and > 0")]
    BadDt(f64),
    /// A kernel refused its arguments: their count or lengths do not match the robot it was
    /// generated for (a controller built for another robot's kernels).
    #[error("kernel {0} refused its arguments: their sizes do not match its robot")]
    KernelSize(&'static str),
}

/// What a controller computes besides its command, for the logs (`docs/logs.md`): fixed size,
/// filled without allocating. NaN where a controller has no such quantity (the PID has none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Internals {
    /// θ̂_α per body in the order B0, B1..Bn, B(n+1), P1..Pm (3.22); first N_b rows used. The
    /// lumped forms (Ch. 6–7) adapt no rotor body: its rows stay NaN.
    pub theta: [[f64; N_THETA]; MAX_BODIES],
    /// The Lyapunov function V of (9.7).
    pub lyapunov: f64,
    /// The virtual-power sum of Lemma 2 (9.4) (W).
    pub lemma2: f64,
    /// Ch. 8 forms: `Σ Ṽ_Piᵀ·(F_Pi^aero(q̇_p) − F_Pi^aero(q̇_p^(r)))` (W), so that Lemma 2's sum
    /// with the actual recursion's aerodynamic wrench is `lemma2 − aero_mismatch`; 0 lumped.
    pub aero_mismatch: f64,
    /// The thrust part of `aero_mismatch`, the part of indefinite sign (W).
    pub aero_mismatch_thrust: f64,
    /// Largest |F_B0^(r)| entry in the unactuated directions, (6.20) or (8.6) (N or N·m).
    pub unactuated_wrench: f64,
    /// μ², the damping added to L_v·L_vᵀ by the pseudo-inverse of (7.12) (0 away from a
    /// singular pose).
    pub damping: f64,
    /// λ_min(L_v·L_vᵀ) relative to its largest diagonal entry (1 well conditioned, 0 singular).
    pub conditioning: f64,
}

impl Default for Internals {
    fn default() -> Self {
        Internals {
            theta: [[f64::NAN; N_THETA]; MAX_BODIES],
            lyapunov: f64::NAN,
            lemma2: f64::NAN,
            aero_mismatch: f64::NAN,
            aero_mismatch_thrust: f64::NAN,
            unactuated_wrench: f64::NAN,
            damping: f64::NAN,
            conditioning: f64::NAN,
        }
    }
}

/// A controller run at a fixed rate: `step` is called once per cycle with the cycle time dt.
pub trait Controller {
    /// Short name for logs, e.g. `vdc-I-rotors` or `pid`.
    fn name(&self) -> &str;
    fn dims(&self) -> Dims;
    fn actuation(&self) -> Actuation;
    /// Whether the base roll and pitch references are tracked. False for controllers to which
    /// they are dependent motion (VDC Scenarios II and III): missions then build end-effector
    /// references from a level base.
    fn tracks_roll_pitch(&self) -> bool {
        true
    }
    /// Whether the controller has end-effector rows (VDC Scenarios II and IV, (7.2)): only then
    /// does it track a mission file's `[end_effector]` waypoints (§11.2.3).
    fn controls_end_effector(&self) -> bool {
        false
    }
    /// (Re)initialise the internal integrators from a measurement (thesis §6.4 ii: "initialized
    /// at the real ... velocity obtained from measurements").
    fn reset(&mut self, measured: &Measured);
    /// One control cycle at time t (s), dt (s) since the previous one.
    fn step(
        &mut self,
        t: f64,
        dt: f64,
        measured: &Measured,
        desired: &Desired,
    ) -> Result<Command, ControlError>;
    /// The internals of the last step, for the logs; the default reports none (NaN).
    fn internals(&self, out: &mut Internals) {
        *out = Internals::default();
    }
    /// Whether the next steps compute the diagnostics of [`Internals`] that the control law
    /// does not need (VDC: the Lyapunov function (9.7) and Lemma 2's sum (9.4), which then read
    /// NaN). On by default; a run that keeps no log (a campaign, a benchmark) turns them off.
    /// The command does not depend on it.
    fn set_diagnostics(&mut self, _on: bool) {}
}
