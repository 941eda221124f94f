//! The Virtual Decomposition Controller of thesis Ch. 6–8: one type for the four scenarios of
//! §5.3, each with the rotors lumped into the base (Ch. 6–7) or as bodies (Ch. 8), written once
//! over [`VdcKernels`] so it runs on the generated kernels and on their reference twins.
//!
//! One step ([`Vdc::step`]), following §6.4 / §7.3 / §8.1.3 / §8.2.3:
//!
//! 1. **Independent required velocities** ([`super::task`]): the rows `L·𝒱^(r) = y` of the
//!    scenario and their time derivatives.
//! 2. **Dependent motion.** `𝒱^(r)` is split into the dependent pair `𝒱_u` (v_x, v_y of the base
//!    for I and IV; ω_x, ω_y for II and III) and the independent rest `𝒱_v`. `𝒱_u` comes from the
//!    integrator, initialised at the measurement ([`Vdc::reset`]). Then (7.12)
//!    `𝒱_v = L_v†·(y − L_u·𝒱_u)` with the right pseudo-inverse `L_v† = L_vᵀ(L_vL_vᵀ)⁻¹` (the plain
//!    inverse when L_v is square, as in I and III), and its exact time derivative
//!    `d(L_v†)/dt = L̇_vᵀS⁻¹ − L_v†(L̇_vL_vᵀ + L_vL̇_vᵀ)S⁻¹`, `S = L_vL_vᵀ`, from 𝒥̇ and Q̇: no numerical
//!    differentiation. With `𝒱̇_v = w − L_v†L_u·𝒱̇_u` (w collects the known terms), the rows fx, fy
//!    of the constraint `𝒜·𝒱̇^(r) = ℬ` (6.25)/(8.10) become the 2 × 2 system (7.13)–(7.14)
//!    `(𝒜_u − 𝒜_v·L_v†L_u)·𝒱̇_u = ℬ − 𝒜_v·w`; for Scenario I this is (6.24) together with the time
//!    derivative of (6.11), since the altitude row is part of L.
//! 3. **Rotor speeds (Ch. 8).** With rotor bodies, (8.6) asks for `F_B0^(r) = 0` in all six
//!    directions. Rows fx, fy do not involve the rotors (their thrust is along z_B0) and are
//!    solved as above. In the other four rows (fz, mx, my, mz) the rotors act through their
//!    aerodynamic wrench (3.28), a function of the required rotor speeds `q̇_p^(r)`, and through
//!    `q̈_p^(r)`. The integration of `q̈_p^(r)` is implicit Euler, `q̈_p^(r) = (q̇_p^(r) −
//!    q̇_p^(r),prev)/dt`, and the four rows are solved for the new `q̇_p^(r)` by Newton iterations
//!    with the minimum-norm step when m > 4 (§8.1.2: "minimum actuation-norm"). The residual of the
//!    whole `F_B0^(r)` is evaluated by the very recursion that produces the command, so what is
//!    reported is what is sent. (The thesis states that q̈_p appears in these rows of 𝒜; it
//!    appears in mz only, through the rotor spin inertia, so the constraint is enforced through
//!    the thrust instead: documented in docs/controllers.md.)
//! 4. **Forward propagation, local control, backward recursion**: `required_motion`,
//!    `F*_α = Y_α·θ̂_α + K_α·(V_α^(r) − V_α)` (4.1) from `regressor_products`, `required_wrench`
//!    → `F_B0^(r)`, `τ_m` (6.19) / `τ_p` (8.5).
//! 5. **Adaptation** (4.3) with Zhu's projection, per body and per parameter; then the dependent
//!    velocities are integrated for the next cycle.
//!
//! Every cycle also fills [`Diagnostics`]: the required wrench in the unactuated directions
//! ((6.20): fx, fy; (8.6): all six), the virtual-power sum of Lemma 2 and the Lyapunov function
//! (9.7).
//!
//! The step allocates nothing: all buffers are sized at construction.

// Index loops over several parallel per-body arrays read more clearly than zips here.
#![allow(clippy::needless_range_loop)]

use super::adaptation::Adaptation;
use super::config::{Controller as Config, EeFrame, Scenario};
use super::dense;
use super::kernels::{KernelId, VdcKernels};
use super::split::{Split, SplitState};
use super::task::{self, EeInputs, EeSelection, TaskGains, TaskInputs};
use crate::control::{
    Actuation, Command, ControlError, Controller, Desired, Dims, Internals, Measured, MAX_ARM,
    MAX_ROTORS,
};
use crate::prelude::*;
use aerovdc_model::{Model, N_THETA};

/// Why a controller could not be built.
#[derive(Debug, thiserror::Error)]
pub enum VdcError {
    #[error(
        "the kernels are for n = {kernels_n}, m = {kernels_m}; the model has n = {n}, m = {m}"
    )]
    Dims {
        kernels_n: usize,
        kernels_m: usize,
        n: usize,
        m: usize,
    },
    #[error("{0} arm joints or {1} rotors exceed the capacity ({MAX_ARM}, {MAX_ROTORS})")]
    Capacity(usize, usize),
    #[error("the configuration has {got} bodies, the {form} controller needs {expected}")]
    Bodies {
        got: usize,
        expected: usize,
        form: &'static str,
    },
}

/// What one cycle reports besides the command (thesis Ch. 6, 8, 9).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// Largest |F_B0^(r)| entry in the unactuated directions: fx, fy (6.20) without rotor
    /// dynamics, all six (8.6) with them (N or N·m). Zero up to rounding when the constraints
    /// are met.
    pub unactuated_wrench: f64,
    /// The size it is measured against: the largest |entry| of the required base wrench of the
    /// lumped form, or of the rotor wrench sum (N or N·m).
    pub wrench_scale: f64,
    /// Lemma 2: `Σ_α Ṽ_αᵀ·F*_α^(r) − Σ q̃̇·τ − Σ Ṽ_Piᵀ·F_Pi^aero − Ṽ_B0ᵀ·F_B0` with F_B0 the
    /// actuated base wrench: zero when no force is requested in unactuated directions (W).
    pub virtual_power: f64,
    /// The scale of the terms of that sum (W).
    pub virtual_power_scale: f64,
    /// Ch. 8 forms: `Σ Ṽ_Piᵀ·(F_Pi^aero(q̇_p) − F_Pi^aero(q̇_p^(r)))`, what Lemma 2's sum gains
    /// when the aerodynamic wrench (3.28) of the actual recursion (at the measured rotor speeds)
    /// replaces the one of the required recursion (at the required speeds) (W; 0 lumped). The
    /// proof of Ch. 9 needs `F̃*_Pi = F̃_Pi`, i.e. this term zero; it is not sign-definite.
    pub aero_mismatch_power: f64,
    /// The thrust part of that term, `Σ Ṽ_Pi,linᵀ·a_i·k_T·(q̇_p² − q̇_p^(r)²)` (W), the part of
    /// indefinite sign; the drag part `Σ Ṽ_Pi,angᵀ·a_i·k_Q·(…)` is ≥ 0 while the rotor-spin error
    /// dominates the angular one (docs/controllers.md, "Chapter 8 as built").
    pub aero_mismatch_thrust_power: f64,
    /// Lyapunov function (9.7): `Σ_α ½Ṽ_αᵀM_αṼ_α + ½θ̃_αᵀΓ_αθ̃_α` over adapting entries, with the
    /// true parameters if given ([`Vdc::set_true_parameters`]), else the URDF ones.
    pub lyapunov: f64,
    /// The pseudo-inverse of (7.12) was damped this cycle (near a singular pose,
    /// [`super::split`]).
    pub damped: bool,
    /// μ² of that damping (0 when undamped).
    pub damping: f64,
    /// λ_min(L_v·L_vᵀ) relative to its largest diagonal entry: how far the independent rows of
    /// (7.12) are from singular (1 = well conditioned, 0 = singular).
    pub conditioning: f64,
    /// Newton iterations of the rotor-speed solve (Ch. 8 forms; 0 otherwise).
    pub newton_iterations: u32,
    /// Parameter entries held at a bound by the projection this cycle.
    pub projected: u32,
    /// The dependent required velocities 𝒱_u (v_x, v_y or ω_x, ω_y).
    pub dependent: [f64; 2],
}

/// Relative tolerance of the rotor-speed Newton iterations on the unactuated wrench.
const NEWTON_TOL: f64 = 1e-11;
const NEWTON_MAX: u32 = 8;
/// Time constant (s) of the pull of redundant rotor speeds towards the minimum speed norm.
const NULL_SPACE_TIME: f64 = 0.2;

struct RotorConst {
    /// Thrust axis t in B0, rotor position p in B0, axis in the rotor frame.
    t: [f64; 3],
    p: [f64; 3],
    axis: [f64; 3],
    kt: f64,
    kq: f64,
}

/// Flat work buffers of one step (sized at construction).
struct Work {
    poses: Vec<f64>,
    v_body: Vec<f64>,
    vr_body: Vec<f64>,
    ar_body: Vec<f64>,
    y_theta: Vec<f64>,
    yt_s: Vec<f64>,
    f_star: Vec<f64>,
    tau: Vec<f64>,
    a_con: Vec<f64>,
    b_con: Vec<f64>,
    b_speed: Vec<f64>,
    jac: Vec<f64>,
    jac_dot: Vec<f64>,
    vr: Vec<f64>,
    dvr: Vec<f64>,
    v: Vec<f64>,
    q: Vec<f64>,
}

/// The VDC controller (module doc).
pub struct Vdc<K: VdcKernels> {
    kernels: K,
    name: String,
    dims: Dims,
    scenario: Scenario,
    rotors: bool,
    ee: EeSelection,
    locked: [bool; MAX_ARM],
    gains: TaskGains,
    /// Per body: K_α diagonal and the adaptation law; θ̂ flat, 13 per body.
    k: Vec<f64>,
    adaptation: Vec<Adaptation>,
    theta: Vec<f64>,
    theta_true: Vec<f64>,
    rotor_const: Vec<RotorConst>,
    /// The dependent velocity integrator 𝒱_u and the last 𝒱̇_u.
    vu: [f64; 2],
    dvu: [f64; 2],
    /// The eigenvector estimate of the singularity-robust inverse.
    split_state: SplitState,
    /// Required rotor speeds q̇_p^(r) and the last q̈_p^(r).
    wr: [f64; MAX_ROTORS],
    dwr: [f64; MAX_ROTORS],
    initialised: bool,
    work: Work,
    diagnostics: Diagnostics,
    /// [`Controller::set_diagnostics`]: whether step computes (9.7) and (9.4).
    energy_diagnostics: bool,
}

/// R_I^B0 = Rz·Ry·Rx of Euler angles, row-major.
fn rotation_row_major(e: &[f64; 3]) -> [f64; 9] {
    let r = aerovdc_model::rotation_zyx(e[0], e[1], e[2]);
    core::array::from_fn(|k| r[(k / 3, k % 3)])
}

/// Below this |cos(pitch)|, G⁻¹ (3.16) is treated as singular.
const MIN_COS_PITCH: f64 = 1e-3;

impl<K: VdcKernels> Vdc<K> {
    /// A controller for `model` with the validated configuration `config`.
    pub fn new(kernels: K, model: &Model, config: &Config) -> Result<Self, VdcError> {
        let dims = kernels.dims();
        let (n, m) = (model.n_arm(), model.n_rotors());
        if dims.n_arm != n || dims.n_rotors != m {
            return Err(VdcError::Dims {
                kernels_n: dims.n_arm,
                kernels_m: dims.n_rotors,
                n,
                m,
            });
        }
        if n > MAX_ARM || m > MAX_ROTORS {
            return Err(VdcError::Capacity(n, m));
        }
        let rotors = config.config.rotor_dynamics;
        let nb = n + 2 + if rotors { m } else { 0 };
        if config.bodies.len() != nb {
            return Err(VdcError::Bodies {
                got: config.bodies.len(),
                expected: nb,
                form: if rotors { "rotor-dynamics" } else { "lumped" },
            });
        }
        let nd = if rotors {
            dims.n_dof()
        } else {
            dims.n_lumped()
        };
        let g = &config.config.gains;
        let mut gains = TaskGains::default();
        let copy = |dst: &mut [f64], src: &Option<Vec<f64>>| {
            if let Some(v) = src {
                for (d, s) in dst.iter_mut().zip(v) {
                    *d = *s;
                }
            }
        };
        copy(&mut gains.lambda_qm, &g.lambda_qm);
        copy(&mut gains.lambda_e, &g.lambda_e);
        copy(&mut gains.lambda_p_b0, &g.lambda_p_b0);
        copy(&mut gains.lambda_p_ee, &g.lambda_p_ee);
        copy(&mut gains.lambda_e_ee, &g.lambda_e_ee);
        gains.lambda_z = g.lambda_z.unwrap_or(0.0);
        gains.lambda_psi = g.lambda_psi.unwrap_or(0.0);
        gains.pitch_to_ee_z = g.pitch_to_ee_z.unwrap_or(0.0);
        let rotor_const = model
            .rotors
            .iter()
            .map(|r| {
                let t = r.thrust_axis_in_base();
                let p = r.joint.origin.translation;
                RotorConst {
                    t: [t.x, t.y, t.z],
                    p: [p.x, p.y, p.z],
                    axis: [r.joint.axis.x, r.joint.axis.y, r.joint.axis.z],
                    kt: r.k_thrust,
                    kq: r.k_drag,
                }
            })
            .collect();
        let work = Work {
            poses: vec![0.0; 12 * (n + 1 + m)],
            v_body: vec![0.0; 6 * nb],
            vr_body: vec![0.0; 6 * nb],
            ar_body: vec![0.0; 6 * nb],
            y_theta: vec![0.0; 6 * nb],
            yt_s: vec![0.0; N_THETA * nb],
            f_star: vec![0.0; 6 * nb],
            tau: vec![0.0; nd],
            a_con: vec![0.0; if rotors { 6 } else { 2 } * nd],
            b_con: vec![0.0; if rotors { 6 } else { 2 }],
            b_speed: vec![0.0; 6 * m],
            jac: vec![0.0; 6 * (6 + n)],
            jac_dot: vec![0.0; 6 * (6 + n)],
            vr: vec![0.0; nd],
            dvr: vec![0.0; nd],
            v: vec![0.0; nd],
            q: vec![0.0; n + m],
        };
        let theta: Vec<f64> = config.bodies.iter().flat_map(|b| b.theta0).collect();
        Ok(Vdc {
            kernels,
            name: format!(
                "vdc-{:?}{}",
                config.config.scenario,
                if rotors { "-rotors" } else { "" }
            ),
            dims,
            scenario: config.config.scenario,
            rotors,
            ee: EeSelection {
                mask: config.ee_mask,
                heading: config.config.end_effector.frame == EeFrame::Heading,
            },
            locked: core::array::from_fn(|j| config.locked.get(j).copied().unwrap_or(false)),
            gains,
            k: config.bodies.iter().flat_map(|b| b.k).collect(),
            adaptation: config.bodies.iter().map(|b| b.adaptation).collect(),
            theta_true: theta.clone(),
            theta,
            rotor_const,
            vu: [0.0; 2],
            dvu: [0.0; 2],
            split_state: SplitState::default(),
            wr: [0.0; MAX_ROTORS],
            dwr: [0.0; MAX_ROTORS],
            initialised: false,
            work,
            diagnostics: Diagnostics::default(),
            energy_diagnostics: true,
        })
    }

    /// The parameter estimates θ̂, 13 per body in the order of (3.12).
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }

    /// Replace θ̂ (same layout as [`Vdc::theta`]); adapting entries are projected into their
    /// bounds. Wrong length: ignored, returns false.
    pub fn set_theta(&mut self, theta: &[f64]) -> bool {
        if theta.len() != self.theta.len() {
            return false;
        }
        self.theta.copy_from_slice(theta);
        for (b, a) in self.adaptation.iter().enumerate() {
            let mut t: [f64; N_THETA] = self.theta[N_THETA * b..N_THETA * (b + 1)]
                .try_into()
                .expect("13 entries");
            a.clamp(&mut t);
            self.theta[N_THETA * b..N_THETA * (b + 1)].copy_from_slice(&t);
        }
        true
    }

    /// The true parameters for the Lyapunov function (9.7) (default: the URDF's).
    pub fn set_true_parameters(&mut self, theta: &[f64]) -> bool {
        if theta.len() != self.theta_true.len() {
            return false;
        }
        self.theta_true.copy_from_slice(theta);
        true
    }

    /// The diagnostics of the last successful step.
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// Required generalized velocity 𝒱^(r) and its rate of the last step (chain layout).
    pub fn required_velocity(&self) -> (&[f64], &[f64]) {
        (&self.work.vr, &self.work.dvr)
    }

    fn n_dof(&self) -> usize {
        if self.rotors {
            self.dims.n_dof()
        } else {
            self.dims.n_lumped()
        }
    }

    fn n_bodies(&self) -> usize {
        self.dims.n_arm + 2 + if self.rotors { self.dims.n_rotors } else { 0 }
    }

    /// Columns of 𝒱 that are the dependent pair 𝒱_u (module doc).
    fn dependent_columns(&self) -> [usize; 2] {
        match self.scenario {
            Scenario::I | Scenario::IV => [0, 1],
            Scenario::II | Scenario::III => [3, 4],
        }
    }
}
/// The derivative of the rotors' aerodynamic base wrench `Σ U_Pi^B0·F_Pi^aero` (3.28) with
/// respect to rotor speed i, all six rows.
/// The aerodynamic wrench (3.28) of one rotor at B0: thrust `kT·q̇²` along t at p and the drag
/// torque `−kQ·q̇·|q̇|` about t.
fn aero_wrench(r: &RotorConst, speed: f64) -> [f64; 6] {
    let thrust = r.kt * speed * speed;
    let drag = -r.kq * speed * speed.abs();
    let f = [thrust * r.t[0], thrust * r.t[1], thrust * r.t[2]];
    [
        f[0],
        f[1],
        f[2],
        r.p[1] * f[2] - r.p[2] * f[1] + drag * r.t[0],
        r.p[2] * f[0] - r.p[0] * f[2] + drag * r.t[1],
        r.p[0] * f[1] - r.p[1] * f[0] + drag * r.t[2],
    ]
}

fn aero_column(r: &RotorConst, speed: f64) -> [f64; 6] {
    let dt = 2.0 * r.kt * speed;
    let dq = 2.0 * r.kq * speed.abs();
    let pxt = [
        r.p[1] * r.t[2] - r.p[2] * r.t[1],
        r.p[2] * r.t[0] - r.p[0] * r.t[2],
        r.p[0] * r.t[1] - r.p[1] * r.t[0],
    ];
    [
        dt * r.t[0],
        dt * r.t[1],
        dt * r.t[2],
        dt * pxt[0] - dq * r.t[0],
        dt * pxt[1] - dq * r.t[1],
        dt * pxt[2] - dq * r.t[2],
    ]
}
/// The scale of the rotors' base wrench: their total thrust and its moment arm.
fn rotor_wrench_scale(rotors: &[RotorConst], wr: &[f64]) -> f64 {
    rotors
        .iter()
        .zip(wr)
        .map(|(r, w)| r.kt * w * w * (1.0 + r.p.iter().fold(0.0f64, |s, x| s.max(x.abs()))))
        .sum::<f64>()
        .max(1e-9)
}

fn call<K: VdcKernels>(
    kernels: &K,
    id: KernelId,
    inputs: &[&[f64]],
    outputs: &mut [&mut [f64]],
) -> Result<(), ControlError> {
    if kernels.call(id, inputs, outputs) {
        Ok(())
    } else {
        Err(ControlError::KernelSize(id.name()))
    }
}

/// What the recursion reads besides the work buffers.
struct Params<'a> {
    rotors: bool,
    n_arm: usize,
    theta: &'a [f64],
    k: &'a [f64],
    wr: &'a [f64],
}

/// Forward propagation, local control laws (4.1) and backward recursion (steps iii–v of §6.4)
/// for `w.vr`, `w.dvr` and the rotor speeds `p.wr`: fills the body motion, `F*` and `w.tau`.
fn recursion<K: VdcKernels>(
    kernels: &K,
    p: &Params,
    w: &mut Work,
    euler: &[f64; 3],
) -> Result<(), ControlError> {
    let nbl = p.n_arm + 2;
    let motion = if p.rotors {
        KernelId::RequiredMotionRotors
    } else {
        KernelId::RequiredMotion
    };
    call(
        kernels,
        motion,
        &[euler, &w.q, &w.v, &w.vr, &w.dvr],
        &mut [&mut w.v_body, &mut w.vr_body, &mut w.ar_body],
    )?;
    call(
        kernels,
        KernelId::RegressorProducts,
        &[
            &w.v_body[..6 * nbl],
            &w.vr_body[..6 * nbl],
            &w.ar_body[..6 * nbl],
            &p.theta[..N_THETA * nbl],
        ],
        &mut [&mut w.y_theta[..6 * nbl], &mut w.yt_s[..N_THETA * nbl]],
    )?;
    if p.rotors {
        call(
            kernels,
            KernelId::RegressorProductsRotors,
            &[
                &w.v_body[6 * nbl..],
                &w.vr_body[6 * nbl..],
                &w.ar_body[6 * nbl..],
                &p.theta[N_THETA * nbl..],
            ],
            &mut [&mut w.y_theta[6 * nbl..], &mut w.yt_s[N_THETA * nbl..]],
        )?;
    }
    for i in 0..w.f_star.len() {
        w.f_star[i] = w.y_theta[i] + p.k[i] * (w.vr_body[i] - w.v_body[i]);
    }
    if p.rotors {
        call(
            kernels,
            KernelId::RequiredWrenchRotors,
            &[&w.poses, &w.f_star, p.wr],
            &mut [&mut w.tau],
        )
    } else {
        call(
            kernels,
            KernelId::RequiredWrench,
            &[&w.poses, &w.f_star],
            &mut [&mut w.tau],
        )
    }
}

fn check_finite(x: &[f64], what: &'static str) -> Result<(), ControlError> {
    if x.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::BadMeasurement(what))
    }
}

impl<K: VdcKernels> Controller for Vdc<K> {
    fn name(&self) -> &str {
        &self.name
    }

    fn dims(&self) -> Dims {
        self.dims
    }

    fn actuation(&self) -> Actuation {
        if self.rotors {
            Actuation::RotorTorques
        } else {
            Actuation::BaseWrench
        }
    }

    fn tracks_roll_pitch(&self) -> bool {
        matches!(self.scenario, Scenario::I | Scenario::IV)
    }

    fn controls_end_effector(&self) -> bool {
        matches!(self.scenario, Scenario::II | Scenario::IV)
    }

    fn set_diagnostics(&mut self, on: bool) {
        self.energy_diagnostics = on;
    }

    fn internals(&self, out: &mut Internals) {
        let d = &self.diagnostics;
        *out = Internals {
            lyapunov: d.lyapunov,
            lemma2: d.virtual_power,
            aero_mismatch: d.aero_mismatch_power,
            aero_mismatch_thrust: d.aero_mismatch_thrust_power,
            unactuated_wrench: d.unactuated_wrench,
            damping: d.damping,
            conditioning: d.conditioning,
            ..Internals::default()
        };
        for (row, th) in out.theta.iter_mut().zip(self.theta.chunks_exact(N_THETA)) {
            row.copy_from_slice(th);
        }
    }

    fn reset(&mut self, measured: &Measured) {
        let dep = self.dependent_columns();
        self.vu = [measured.velocity[dep[0]], measured.velocity[dep[1]]];
        self.dvu = [0.0; 2];
        self.split_state = SplitState::default();
        let (n, m) = (self.dims.n_arm, self.dims.n_rotors);
        for i in 0..m {
            self.wr[i] = measured.velocity[6 + n + i];
        }
        self.dwr = [0.0; MAX_ROTORS];
        self.initialised = true;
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
        let (n, m) = (self.dims.n_arm, self.dims.n_rotors);
        let nd = self.n_dof();
        let nl = 6 + n;
        check_finite(&measured.position, "position")?;
        check_finite(&measured.euler, "euler")?;
        check_finite(&measured.joints[..n + m], "joints")?;
        check_finite(&measured.velocity[..6 + n + m], "velocity")?;
        check_desired(desired, n)?;
        if !self.initialised {
            self.reset(measured);
        }
        let euler = measured.euler;
        if euler[1].cos().abs() < MIN_COS_PITCH {
            return Err(ControlError::Singular(
                "base pitch at ±90°: G(E) of (3.16) is singular",
            ));
        }
        let dep = self.dependent_columns();
        let kern = &self.kernels;
        let rotor_const = &self.rotor_const;
        let work = &mut self.work;
        work.q.copy_from_slice(&measured.joints[..n + m]);
        work.v.copy_from_slice(&measured.velocity[..nd]);

        // G, G⁻¹, Ġ of the base (3.16), Ė = G⁻¹·ω.
        let w_meas: [f64; 3] = measured.velocity[3..6].try_into().expect("3");
        let (g, g_inv, g_dot) = euler_matrices(kern, &euler, &w_meas)?;
        let r = rotation_row_major(&euler);

        // End-effector pose, 𝒥 and 𝒥̇ (7.4) for II and IV.
        let uses_ee = matches!(self.scenario, Scenario::II | Scenario::IV);
        let (mut p_ee, mut r_ee) = ([0.0; 3], [0.0; 9]);
        let (mut ge, mut ge_inv, mut ge_dot) = ([0.0; 9], [0.0; 9], [0.0; 9]);
        let mut ee_twist = [0.0; 6];
        let mut e_ee = [0.0; 3];
        if uses_ee {
            call(
                kern,
                KernelId::EndEffector,
                &[
                    &measured.position,
                    &euler,
                    &measured.joints[..n + m],
                    &measured.velocity[..nl],
                ],
                &mut [&mut p_ee, &mut r_ee, &mut work.jac, &mut work.jac_dot],
            )?;
            for (i, t) in ee_twist.iter_mut().enumerate() {
                *t = (0..nl)
                    .map(|c| work.jac[i * nl + c] * measured.velocity[c])
                    .sum();
            }
            // The Euler angles of B(n+1) and G of (7.2) only when an orientation is controlled
            // (an arm hanging down has the end-effector at pitch ±90°).
            if self.ee.mask[3..6].iter().any(|&b| b) {
                e_ee = crate::euler::euler_zyx(&nalgebra::Matrix3::from_row_slice(&r_ee));
                if e_ee[1].cos().abs() < MIN_COS_PITCH {
                    return Err(ControlError::Singular(
                        "end-effector pitch at ±90°: G(E) of (7.2) is singular",
                    ));
                }
                let we: [f64; 3] = ee_twist[3..6].try_into().expect("3");
                (ge, ge_inv, ge_dot) = euler_matrices(kern, &e_ee, &we)?;
            }
        }

        // 1. The rows L·𝒱^(r) = y of the scenario.
        let rows = task::task_rows(
            self.scenario,
            &self.ee,
            &self.locked,
            &self.gains,
            &TaskInputs {
                n_arm: n,
                position: &measured.position,
                euler: &euler,
                v: &measured.velocity[..nl],
                q: &measured.joints[..n],
                r: &r,
                g: &g,
                g_inv: &g_inv,
                g_dot: &g_dot,
                ee: uses_ee.then_some(EeInputs {
                    position: &p_ee,
                    rotation: &r_ee,
                    euler: e_ee,
                    jacobian: &work.jac,
                    jacobian_dot: &work.jac_dot,
                    g: &ge,
                    g_inv: &ge_inv,
                    g_dot: &ge_dot,
                    twist: ee_twist,
                }),
            },
            desired,
        );

        // 2. 𝒱_v = L_v†·(y − L_u·𝒱_u) (7.12) and its derivative.
        let split = Split::new(&rows, dep, &self.vu, &mut self.split_state)?;
        let ni = split.ni;
        let ind = split.ind;

        // Assemble 𝒱^(r) (rotor entries: the required speeds, extrapolated by the last rate).
        for (k, &c) in ind[..ni].iter().enumerate() {
            work.vr[c] = split.vv[k];
        }
        work.vr[dep[0]] = self.vu[0];
        work.vr[dep[1]] = self.vu[1];
        let mut w_old = [0.0; MAX_ROTORS];
        if self.rotors {
            for i in 0..m {
                w_old[i] = self.wr[i];
                self.wr[i] += dt * self.dwr[i];
                work.vr[nl + i] = self.wr[i];
            }
        }

        // Constraint matrices 𝒜, ℬ (6.26)/(8.11) at this 𝒱^(r).
        if self.rotors {
            call(
                kern,
                KernelId::ConstraintMatricesRotors,
                &[
                    &euler,
                    &work.q,
                    &work.v,
                    &work.vr,
                    &self.theta,
                    &self.k,
                    &self.wr[..m],
                ],
                &mut [&mut work.a_con, &mut work.b_con, &mut work.b_speed],
            )?;
        } else {
            call(
                kern,
                KernelId::ConstraintMatrices,
                &[&euler, &work.q, &work.v, &work.vr, &self.theta, &self.k],
                &mut [&mut work.a_con, &mut work.b_con],
            )?;
        }
        // Every row of 𝒜·𝒱̇ in the unknowns: au·𝒱̇_u + ap·q̈_p + known (with 𝒱̇_v = w − M·𝒱̇_u).
        let n_rows = if self.rotors { 6 } else { 2 };
        let mut au = [[0.0; 2]; 6];
        let mut ap = [[0.0; MAX_ROTORS]; 6];
        let mut known = [0.0; 6];
        let mut b = [0.0; 6];
        for row in 0..n_rows {
            let ar = &work.a_con[row * nd..(row + 1) * nd];
            for k in 0..2 {
                let mut x = ar[dep[k]];
                for (j, &c) in ind[..ni].iter().enumerate() {
                    x -= ar[c] * split.m[2 * j + k];
                }
                au[row][k] = x;
            }
            known[row] = (0..ni).map(|j| ar[ind[j]] * split.wv[j]).sum();
            if self.rotors {
                ap[row][..m].copy_from_slice(&ar[nl..nl + m]);
            }
            b[row] = work.b_con[row];
        }
        let mut dwr = [0.0; MAX_ROTORS];
        for i in 0..m {
            dwr[i] = (self.wr[i] - w_old[i]) / dt;
        }
        let rotor_term =
            |row: usize, dw: &[f64; MAX_ROTORS]| (0..m).map(|i| ap[row][i] * dw[i]).sum::<f64>();
        // Rows fx, fy: (𝒜_u − 𝒜_v·M)·𝒱̇_u = ℬ − 𝒜_v·w − 𝒜_p·q̈_p (7.13)–(7.14).
        let rhs = |row: usize| b[row] - known[row] - rotor_term(row, &dwr);
        let mut dvu = dense::solve2([au[0], au[1]], [rhs(0), rhs(1)], 1e-12).ok_or(
            ControlError::Singular(
                "the constraint rows (7.13) are singular for the dependent pair",
            ),
        )?;

        // Transforms for the backward recursion.
        call(
            kern,
            KernelId::Transforms,
            &[&work.q],
            &mut [&mut work.poses],
        )?;

        let mut iterations = 0;
        let set_dvr = |work: &mut Work, dvu: &[f64; 2], dwr: &[f64; MAX_ROTORS], rotors: bool| {
            for (k, &c) in ind[..ni].iter().enumerate() {
                work.dvr[c] = split.wv[k] - split.m[2 * k] * dvu[0] - split.m[2 * k + 1] * dvu[1];
            }
            work.dvr[dep[0]] = dvu[0];
            work.dvr[dep[1]] = dvu[1];
            if rotors {
                work.dvr[nl..nl + m].copy_from_slice(&dwr[..m]);
            }
        };
        if self.rotors {
            // 3. Rotor speeds: Newton on F_B0^(r) = 0 (8.6), all six rows, in the unknowns
            // 𝒱̇_u and the new q̇_p^(r) (q̈_p^(r) = (q̇_p^(r) − q̇_p,prev^(r))/dt). ℬ is affine in
            // q̇_p^(r) (slope ∂ℬ/∂q̇_p^(r) from the kernel) plus the rotors' aerodynamic wrench,
            // which is quadratic and known: the iteration needs no kernel call.
            let w0 = self.wr;
            let aero_at = |w: &[f64; MAX_ROTORS]| {
                let mut f = [0.0; 6];
                for i in 0..m {
                    let a = aero_wrench(&rotor_const[i], w[i]);
                    for r in 0..6 {
                        f[r] += a[r];
                    }
                }
                f
            };
            let aero0 = aero_at(&w0);
            let bs = &work.b_speed;
            let residual = |dvu: &[f64; 2], w: &[f64; MAX_ROTORS]| {
                let aero = aero_at(w);
                let mut f = [0.0; 6];
                for r in 0..6 {
                    let mut x = known[r] + au[r][0] * dvu[0] + au[r][1] * dvu[1]
                        - b[r]
                        - (aero[r] - aero0[r]);
                    for i in 0..m {
                        x += ap[r][i] * (w[i] - w_old[i]) / dt - bs[r * m + i] * (w[i] - w0[i]);
                    }
                    f[r] = x;
                }
                f
            };
            let scale = rotor_wrench_scale(rotor_const, &self.wr);
            let au_inv = {
                let c0 = dense::solve2([au[0], au[1]], [1.0, 0.0], 1e-12);
                let c1 = dense::solve2([au[0], au[1]], [0.0, 1.0], 1e-12);
                match (c0, c1) {
                    (Some(c0), Some(c1)) => [[c0[0], c1[0]], [c0[1], c1[1]]],
                    _ => {
                        return Err(ControlError::Singular(
                            "the constraint rows (8.12) are singular for the dependent pair",
                        ))
                    }
                }
            };
            let mut w = self.wr;
            let mut f = residual(&dvu, &w);
            while iterations == 0
                || (iterations < NEWTON_MAX
                    && f.iter().fold(0.0f64, |s, x| s.max(x.abs())) > NEWTON_TOL * scale)
            {
                // Jacobian columns of the speeds, 6 rows each.
                let mut jw = [[0.0; MAX_ROTORS]; 6];
                for i in 0..m {
                    let da = aero_column(&rotor_const[i], w[i]);
                    for r in 0..6 {
                        jw[r][i] = ap[r][i] / dt - bs[r * m + i] - da[r];
                    }
                }
                // Rows fx, fy give δ𝒱̇_u = au₀₁⁻¹·(−F₀₁ − Jw₀₁·δw); the other four rows then read
                // (Jw − au·au₀₁⁻¹·Jw₀₁)·δw = −F + au·au₀₁⁻¹·F₀₁, solved with minimum norm.
                let inv = |x: [f64; 2]| {
                    [
                        au_inv[0][0] * x[0] + au_inv[0][1] * x[1],
                        au_inv[1][0] * x[0] + au_inv[1][1] * x[1],
                    ]
                };
                let g = inv([f[0], f[1]]);
                let mut red = [[0.0; MAX_ROTORS]; 4];
                let mut h = [[0.0; 2]; MAX_ROTORS];
                for i in 0..m {
                    h[i] = inv([jw[0][i], jw[1][i]]);
                    for r in 0..4 {
                        red[r][i] = jw[r + 2][i] - au[r + 2][0] * h[i][0] - au[r + 2][1] * h[i][1];
                    }
                }
                let mut rhs4 = [0.0; 4];
                for r in 0..4 {
                    rhs4[r] = -f[r + 2] + au[r + 2][0] * g[0] + au[r + 2][1] * g[1];
                }
                let mut jj = [0.0; 16];
                for a_ in 0..4 {
                    for b_ in 0..4 {
                        jj[a_ * 4 + b_] = (0..m).map(|k| red[a_][k] * red[b_][k]).sum();
                    }
                }
                dense::cholesky_damped(&mut jj, 4, 1e-14, 1e-9).ok_or(ControlError::Singular(
                    "the rotors cannot produce fz, mx, my, mz (rank < 4)",
                ))?;
                // With more than four rotors the speeds have a null space that the constraint
                // does not fix. The first step also descends, at the rate 1/NULL_SPACE_TIME,
                // the sum of squared thrusts Σ(kT·q̇²)² (the "minimum actuation-norm" of §8.1.2;
                // Σq̇² itself is the total thrust, fixed by the fz row), so the speeds do not
                // wander in it: δw = y + J†·(rhs − J·y), y = −α·q̇³/mean(q̇²), α = dt/τ.
                let alpha = if iterations == 0 {
                    (dt / NULL_SPACE_TIME).min(0.5)
                } else {
                    0.0
                };
                let mean_sq = (0..m).map(|i| w[i] * w[i]).sum::<f64>() / m as f64;
                let mut y = [0.0; MAX_ROTORS];
                if mean_sq > 0.0 {
                    for i in 0..m {
                        y[i] = -alpha * w[i] * w[i] * w[i] / mean_sq;
                    }
                }
                for r in 0..4 {
                    rhs4[r] -= (0..m).map(|i| red[r][i] * y[i]).sum::<f64>();
                }
                dense::cholesky_solve(&jj, 4, &mut rhs4);
                let mut dw = [0.0; MAX_ROTORS];
                for i in 0..m {
                    dw[i] = y[i] + (0..4).map(|r| red[r][i] * rhs4[r]).sum::<f64>();
                    w[i] += dw[i];
                }
                let (mut c0, mut c1) = (-g[0], -g[1]);
                for i in 0..m {
                    c0 -= h[i][0] * dw[i];
                    c1 -= h[i][1] * dw[i];
                }
                dvu[0] += c0;
                dvu[1] += c1;
                f = residual(&dvu, &w);
                iterations += 1;
            }
            self.wr = w;
            for i in 0..m {
                dwr[i] = (w[i] - w_old[i]) / dt;
                work.vr[nl + i] = w[i];
            }
            set_dvr(work, &dvu, &dwr, true);
            let p = Params {
                rotors: true,
                n_arm: n,
                theta: &self.theta,
                k: &self.k,
                wr: &self.wr[..m],
            };
            recursion(kern, &p, work, &euler)?;
            self.dwr[..m].copy_from_slice(&dwr[..m]);
        } else {
            set_dvr(work, &dvu, &dwr, false);
            let p = Params {
                rotors: false,
                n_arm: n,
                theta: &self.theta,
                k: &self.k,
                wr: &[],
            };
            recursion(kern, &p, work, &euler)?;
        }
        self.dvu = dvu;

        // 5. Command, diagnostics, adaptation (4.3), integration of 𝒱_u.
        let tau = &self.work.tau;
        let mut cmd = Command::zero(self.actuation());
        let (unact, scale) = if self.rotors {
            (
                tau[..6].iter().fold(0.0f64, |s, x| s.max(x.abs())),
                rotor_wrench_scale(&self.rotor_const, &self.wr),
            )
        } else {
            cmd.base_wrench[2..6].copy_from_slice(&tau[2..6]);
            (
                tau[0].abs().max(tau[1].abs()),
                tau[..6].iter().fold(0.0f64, |s, x| s.max(x.abs())),
            )
        };
        cmd.joint_torques[..n].copy_from_slice(&tau[6..6 + n]);
        if self.rotors {
            cmd.rotor_torques[..m].copy_from_slice(&tau[6 + n..6 + n + m]);
            cmd.rotor_speeds[..m].copy_from_slice(&self.wr[..m]);
        }
        if !cmd.is_finite() {
            return Err(ControlError::NonFinite("command"));
        }
        let (power, lyapunov) = if self.energy_diagnostics {
            (self.virtual_power(&cmd), self.lyapunov())
        } else {
            (VirtualPower::NAN, f64::NAN)
        };
        let mut projected = 0;
        for (bi, ad) in self.adaptation.iter().enumerate() {
            if ad.is_off() {
                continue;
            }
            let range = N_THETA * bi..N_THETA * (bi + 1);
            let mut th: [f64; N_THETA] = self.theta[range.clone()].try_into().expect("13");
            let s: [f64; N_THETA] = self.work.yt_s[range.clone()].try_into().expect("13");
            let rep = ad
                .step(&mut th, &s, dt)
                .map_err(|_| ControlError::NonFinite("adaptation (4.3)"))?;
            projected += rep.projected.count_ones();
            self.theta[range].copy_from_slice(&th);
        }
        self.diagnostics = Diagnostics {
            unactuated_wrench: unact,
            wrench_scale: scale,
            virtual_power: power.sum,
            virtual_power_scale: power.scale,
            aero_mismatch_power: power.aero_mismatch_thrust + power.aero_mismatch_drag,
            aero_mismatch_thrust_power: power.aero_mismatch_thrust,
            lyapunov,
            damped: split.mu2 > 0.0,
            damping: split.mu2,
            conditioning: split.conditioning,
            newton_iterations: iterations,
            projected,
            dependent: self.vu,
        };
        self.vu[0] += dt * self.dvu[0];
        self.vu[1] += dt * self.dvu[1];
        Ok(cmd)
    }
}

/// G, G⁻¹ and Ġ, row-major.
type EulerMatrices = ([f64; 9], [f64; 9], [f64; 9]);

/// G, G⁻¹ and Ġ (3.16) at Euler angles `e` for the body angular velocity `w` (Ė = G⁻¹·ω).
fn euler_matrices<K: VdcKernels>(
    kern: &K,
    e: &[f64; 3],
    w: &[f64; 3],
) -> Result<EulerMatrices, ControlError> {
    let (mut g, mut g_inv, mut g_dot) = ([0.0; 9], [0.0; 9], [0.0; 9]);
    call(
        kern,
        KernelId::EulerRates,
        &[e, &[0.0; 3]],
        &mut [&mut g, &mut g_inv, &mut g_dot],
    )?;
    let e_dot: [f64; 3] = core::array::from_fn(|i| {
        g_inv[3 * i] * w[0] + g_inv[3 * i + 1] * w[1] + g_inv[3 * i + 2] * w[2]
    });
    call(
        kern,
        KernelId::EulerRates,
        &[e, &e_dot],
        &mut [&mut g, &mut g_inv, &mut g_dot],
    )?;
    Ok((g, g_inv, g_dot))
}

fn check_desired(d: &Desired, n: usize) -> Result<(), ControlError> {
    let r3 = |r: &crate::control::Ref3| {
        r.value
            .iter()
            .chain(&r.rate)
            .chain(&r.accel)
            .all(|x| x.is_finite())
    };
    if !(r3(&d.base_position) && r3(&d.base_euler) && r3(&d.ee_position) && r3(&d.ee_euler)) {
        return Err(ControlError::BadDesired("base or end-effector reference"));
    }
    if !d.joints[..n]
        .iter()
        .chain(&d.joint_rates[..n])
        .chain(&d.joint_accels[..n])
        .all(|x| x.is_finite())
    {
        return Err(ControlError::BadDesired("joint reference"));
    }
    Ok(())
}

/// What [`Vdc::virtual_power`] sums in one pass (W).
struct VirtualPower {
    sum: f64,
    scale: f64,
    aero_mismatch_thrust: f64,
    aero_mismatch_drag: f64,
}

impl VirtualPower {
    /// Not computed ([`Controller::set_diagnostics`] off).
    const NAN: Self = VirtualPower {
        sum: f64::NAN,
        scale: f64::NAN,
        aero_mismatch_thrust: f64::NAN,
        aero_mismatch_drag: f64::NAN,
    };
}

impl<K: VdcKernels> Vdc<K> {
    /// Lemma 2's sum (module doc of [`Diagnostics::virtual_power`]), the size of its terms and,
    /// in the same pass over the rotors, [`Diagnostics::aero_mismatch_power`]'s two parts.
    fn virtual_power(&self, cmd: &Command) -> VirtualPower {
        let (n, m) = (self.dims.n_arm, self.dims.n_rotors);
        let nb = self.n_bodies();
        let w = &self.work;
        let mut sum = 0.0;
        let mut scale = 0.0f64;
        let (mut thrust_mismatch, mut drag_mismatch) = (0.0, 0.0);
        let mut add = |x: f64| {
            sum += x;
            scale = scale.max(x.abs());
        };
        for i in 0..6 * nb {
            add((w.vr_body[i] - w.v_body[i]) * w.f_star[i]);
        }
        for j in 0..n {
            add(-(w.vr[6 + j] - w.v[6 + j]) * cmd.joint_torques[j]);
        }
        if self.rotors {
            for i in 0..m {
                add(-(w.vr[6 + n + i] - w.v[6 + n + i]) * cmd.rotor_torques[i]);
                let r = &self.rotor_const[i];
                // (3.28) at the required speed (the required recursion's) and at the measured.
                let (s, a) = (self.wr[i], w.v[6 + n + i]);
                let thrust = r.kt * s * s;
                let drag = -r.kq * s * s.abs();
                let thrust_change = r.kt * a * a - thrust;
                let drag_change = -r.kq * a * a.abs() - drag;
                let b = 6 * (n + 2 + i);
                for k in 0..3 {
                    let dv = w.vr_body[b + k] - w.v_body[b + k];
                    let dw = w.vr_body[b + 3 + k] - w.v_body[b + 3 + k];
                    add(-(dv * r.axis[k] * thrust + dw * r.axis[k] * drag));
                    thrust_mismatch += dv * r.axis[k] * thrust_change;
                    drag_mismatch += dw * r.axis[k] * drag_change;
                }
            }
        } else {
            for k in 2..6 {
                add(-(w.vr[k] - w.v[k]) * cmd.base_wrench[k]);
            }
        }
        VirtualPower {
            sum,
            scale,
            aero_mismatch_thrust: thrust_mismatch,
            aero_mismatch_drag: drag_mismatch,
        }
    }

    /// (9.7): `Σ ½Ṽᵀ·M(θ)·Ṽ` with the true θ plus `½θ̃ᵀΓθ̃` over adapting entries (Γ_ii = 1/ρ_i).
    fn lyapunov(&self) -> f64 {
        let w = &self.work;
        let mut total = 0.0;
        for b in 0..self.n_bodies() {
            let th = &self.theta_true[N_THETA * b..N_THETA * (b + 1)];
            let v: [f64; 6] = core::array::from_fn(|i| w.vr_body[6 * b + i] - w.v_body[6 * b + i]);
            total += 0.5 * kinetic_form(th, &v);
            let ad = &self.adaptation[b];
            for i in 0..N_THETA {
                let rho = ad.rho()[i];
                if rho > 0.0 {
                    let e = self.theta[N_THETA * b + i] - th[i];
                    total += 0.5 * e * e / rho;
                }
            }
        }
        total
    }
}

/// `Vᵀ·M(θ)·V` with M of θ as in `codegen::kernels::regressor` (c = m·r, I_o about the origin).
fn kinetic_form(th: &[f64], x: &[f64; 6]) -> f64 {
    let (v, w) = (&x[0..3], &x[3..6]);
    let c = [th[1], th[2], th[3]];
    let io = [
        [th[10] + th[5] + th[6], -th[7], -th[8]],
        [-th[7], th[11] + th[4] + th[6], -th[9]],
        [-th[8], -th[9], th[12] + th[4] + th[5]],
    ];
    let cross = |a: &[f64], b: &[f64]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let wc = cross(w, &c); // ω × c = −c × ω
    let cv = cross(&c, v);
    let mut total = 0.0;
    for i in 0..3 {
        // f = θ1·v − c × ω = θ1·v + ω × c; n = c × v + I_o·ω.
        let f = th[0] * v[i] + wc[i];
        let nn = cv[i] + (0..3).map(|k| io[i][k] * w[k]).sum::<f64>();
        total += v[i] * f + w[i] * nn;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    fn rotor(p: [f64; 3], t: [f64; 3]) -> RotorConst {
        RotorConst {
            t,
            p,
            axis: [0.0, 0.0, 1.0],
            kt: 8.5e-6,
            kq: 1.4e-7,
        }
    }

    /// R = Rz(ψ)·Ry(θ)·Rx(φ), row-major.
    #[test]
    fn rotation_row_major_is_rz_ry_rx() {
        let (ph, th, ps) = (0.3_f64, -0.4_f64, 1.1_f64);
        let rz = [
            ps.cos(),
            -ps.sin(),
            0.0,
            ps.sin(),
            ps.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        ];
        let ry = [
            th.cos(),
            0.0,
            th.sin(),
            0.0,
            1.0,
            0.0,
            -th.sin(),
            0.0,
            th.cos(),
        ];
        let rx = [
            1.0,
            0.0,
            0.0,
            0.0,
            ph.cos(),
            -ph.sin(),
            0.0,
            ph.sin(),
            ph.cos(),
        ];
        let mm = |a: &[f64; 9], b: &[f64; 9]| -> [f64; 9] {
            core::array::from_fn(|k| (0..3).map(|j| a[3 * (k / 3) + j] * b[3 * j + k % 3]).sum())
        };
        let want = mm(&mm(&rz, &ry), &rx);
        let got = rotation_row_major(&[ph, th, ps]);
        for k in 0..9 {
            assert!((got[k] - want[k]).abs() < 1e-15, "{k}: {got:?} vs {want:?}");
        }
    }

    /// (3.28) at B0: thrust kT·q̇² along t at p, so the moment p × f, plus the drag torque
    /// −kQ·q̇·|q̇| about t; the sign of q̇ turns the drag torque only.
    #[test]
    fn aero_wrench_is_thrust_at_the_rotor_and_drag_about_its_axis() {
        let r = rotor([0.2, -0.15, 0.05], [0.0, 0.6, 0.8]);
        for speed in [700.0, -700.0] {
            let w = aero_wrench(&r, speed);
            let thrust = r.kt * 700.0 * 700.0;
            let f = r.t.map(|x| thrust * x);
            let drag = -r.kq * speed * 700.0;
            let m = cross(r.p, f);
            let want = [
                f[0],
                f[1],
                f[2],
                m[0] + drag * r.t[0],
                m[1] + drag * r.t[1],
                m[2] + drag * r.t[2],
            ];
            for i in 0..6 {
                assert!(
                    (w[i] - want[i]).abs() < 1e-12,
                    "{speed}, {i}: {w:?} vs {want:?}"
                );
            }
        }
    }

    /// `aero_column` is ∂ aero_wrench / ∂q̇ (central differences), for either sign of q̇.
    #[test]
    fn aero_column_is_the_derivative_of_aero_wrench() {
        let r = rotor([-0.1, 0.25, 0.03], [0.28, 0.0, 0.96]);
        let h = 1e-3;
        for speed in [450.0, -450.0] {
            let col = aero_column(&r, speed);
            let (a, b) = (aero_wrench(&r, speed + h), aero_wrench(&r, speed - h));
            for i in 0..6 {
                let fd = (a[i] - b[i]) / (2.0 * h);
                assert!(
                    (col[i] - fd).abs() < 1e-9,
                    "{speed}, {i}: {} vs {fd}",
                    col[i]
                );
            }
        }
    }

    /// Total thrust times (1 + the largest rotor coordinate), floored at 10⁻⁹.
    #[test]
    fn rotor_wrench_scale_is_thrust_times_its_arm() {
        let rotors = [
            rotor([0.3, -0.1, 0.0], [0.0, 0.0, 1.0]),
            rotor([-0.2, 0.4, 0.05], [0.0, 0.0, 1.0]),
        ];
        let want = rotors[0].kt * 500.0 * 500.0 * 1.3 + rotors[1].kt * 600.0 * 600.0 * 1.4;
        let got = rotor_wrench_scale(&rotors, &[500.0, 600.0]);
        assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
        assert_eq!(rotor_wrench_scale(&rotors, &[0.0, 0.0]), 1e-9);
    }

    /// Vᵀ·M(θ)·V is twice the kinetic energy, m·|v + ω × r|² + ωᵀ·Ic·ω, for θ of a body of mass
    /// m, centre of mass r and inertia Ic about it (θ as in `codegen::kernels::regressor`).
    #[test]
    fn kinetic_form_is_twice_the_kinetic_energy() {
        let (m, r) = (1.7, [0.12, -0.05, 0.2]);
        let ic = [
            [0.031, 0.002, -0.004],
            [0.002, 0.027, 0.003],
            [-0.004, 0.003, 0.045],
        ];
        let th = [
            m,
            m * r[0],
            m * r[1],
            m * r[2],
            m * r[0] * r[0],
            m * r[1] * r[1],
            m * r[2] * r[2],
            m * r[0] * r[1] - ic[0][1],
            m * r[0] * r[2] - ic[0][2],
            m * r[1] * r[2] - ic[1][2],
            ic[0][0],
            ic[1][1],
            ic[2][2],
        ];
        assert_eq!(th.len(), N_THETA);
        for x in [
            [0.4, -1.2, 0.7, 0.9, 0.3, -1.5],
            [0.0, 0.0, 0.0, 2.0, -0.5, 0.1],
            [1.0, 0.5, -0.3, 0.0, 0.0, 0.0],
        ] {
            let (v, w) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
            let wr = cross(w, r);
            let vc = [v[0] + wr[0], v[1] + wr[1], v[2] + wr[2]];
            let icw: [f64; 3] = core::array::from_fn(|i| dot(ic[i], w));
            let want = m * dot(vc, vc) + dot(w, icw);
            let got = kinetic_form(&th, &x);
            assert!((got - want).abs() < 1e-13, "{x:?}: {got} vs {want}");
        }
    }

    /// A finite reference passes; a NaN or infinity in any position or Euler reference, or in
    /// the first n joint entries, is `BadDesired`; joint entries beyond n are not read.
    #[test]
    fn check_desired_refuses_a_non_finite_reference_it_reads() {
        let n = 2;
        assert_eq!(check_desired(&Desired::default(), n), Ok(()));
        let reference = Err(ControlError::BadDesired("base or end-effector reference"));
        let joint = Err(ControlError::BadDesired("joint reference"));
        for bad in [f64::NAN, f64::INFINITY] {
            for k in 0..4 * 9 {
                let mut d = Desired::default();
                let r = match k / 9 {
                    0 => &mut d.base_position,
                    1 => &mut d.base_euler,
                    2 => &mut d.ee_position,
                    _ => &mut d.ee_euler,
                };
                let v = match k % 9 / 3 {
                    0 => &mut r.value,
                    1 => &mut r.rate,
                    _ => &mut r.accel,
                };
                v[k % 3] = bad;
                assert_eq!(check_desired(&d, n), reference, "{k}");
            }
            for j in 0..MAX_ARM {
                for which in 0..3 {
                    let mut d = Desired::default();
                    let v = match which {
                        0 => &mut d.joints,
                        1 => &mut d.joint_rates,
                        _ => &mut d.joint_accels,
                    };
                    v[j] = bad;
                    let want = if j < n { joint } else { Ok(()) };
                    assert_eq!(check_desired(&d, n), want, "{j}, {which}");
                }
            }
        }
    }
}
