//! The independently designed required velocities of each scenario as linear rows on the lumped
//! generalized required velocity `𝒱^(r) = [v_B0; ω_B0; q̇_m]` (6.7): `L·𝒱^(r) = y`, with the time
//! derivatives `L̇` (along the measured motion) and `ẏ` that the dependent-motion solve needs.
//!
//! | scenario | rows | y |
//! |---|---|---|
//! | I (Ch. 6) | altitude `e₃ᵀR·v` (6.11); `ω` (3); `q̇_m` (n) | Ż^(r) (6.10); ω^(r) (6.9); q̇_m^(r) (6.8) |
//! | II (Ch. 7) | selected rows of the end-effector map; `R·v` (3); `e₃ᵀG⁻¹·ω` (7.10) | (7.1)–(7.2); ᴵṖ^(r) (7.7); Ψ̇^(r) (7.8) |
//! | III (§6.4 remark) | `R·v` (3); `e₃ᵀG⁻¹·ω`; `q̇_m` (n) | (7.7); (7.8); (6.8) |
//! | IV (§7.3 remark) | selected end-effector rows; altitude; `ω` (3) | (7.1)–(7.2); (6.10); (6.9) |
//!
//! In II and IV a locked joint (`end_effector.lock`, §11.2.3) adds its row `q̇_m,j` = (6.8).
//!
//! The end-effector rows: the position rows are taken in the inertial frame, or in the heading
//! frame H = I turned by the desired base yaw ψ^(d) ([`EeSelection::heading`]),
//! `Hᵀ·R_ee·𝒥_v·𝒱^(r) = Hᵀ·ᴵṖ^(d) + Λ_P·Hᵀ·(ᴵP^(d) − ᴵP)`, which is (7.1) multiplied by the
//! invertible Hᵀ·R_ee when all three are selected and lets §11.2.3 select the inertial X and Z
//! (H = I) or a planar arm select its reach while the base yaws; `Ḣᵀ = ψ̇^(d)·dRz(ψ)ᵀ/dψ`: the
//! frame is a known function of time, not of the state. The orientation rows are (7.2) in the
//! end-effector frame, `𝒥_ω·𝒱^(r) = G(E_ee)·[Ė^(d) + Λ_E·(E^(d) − E_ee)]`.
//!
//! **Damping II's internal dynamics** (NOT in the thesis). With the base position, the yaw and
//! the end-effector held, what is left to a planar arm is the base's roll and pitch, an undamped
//! oscillator at best (docs/controllers.md) that any actuator lag destabilises. `gains.
//! pitch_to_ee_z` = c adds `c·θ` (θ the base pitch, the tilt in the plane a planar arm reaches
//! in) to the end-effector z row's `y` and `c·θ̇` to `ẏ`. The dependent solve then sees a
//! tip-height rate that follows the tilt, so the pitch acceleration it returns gains a term
//! `b·c·θ̇`, b the coupling of the tip's vertical motion into the pitch under the constraints:
//! damping when `b·c < 0`. b's sign depends on the arm's geometry, so c's sign is chosen per
//! robot (−4 for `thesis_sim_octo_arm2`, +4 for `thesis_octo_arm3`, both found in simulation). The
//! tip then gives way vertically by a few mm while the base tilts.
//!
//! Derivatives use the measured rates, as the thesis' time derivatives of (6.8)–(6.10), (7.1),
//! (7.2), (7.7), (7.8) do: `Ṙ = R·S(ω)`, `d(G⁻¹)/dt = −G⁻¹·Ġ·G⁻¹`, `Ė = G⁻¹·ω`, and 𝒥̇ from the
//! generated end-effector kernel.

use super::config::Scenario;
use crate::control::{Desired, MAX_ARM};
#[cfg(not(feature = "std"))]
use num_traits::Float;

/// Largest number of task rows: 6 end-effector + 4 base rows, or 4 + n for I/III.
pub const MAX_ROWS: usize = 4 + MAX_ARM + 2;
/// Largest lumped generalized velocity 6 + n.
pub const MAX_COLS: usize = 6 + MAX_ARM;

/// Measured quantities the rows are built from.
pub struct TaskInputs<'a> {
    pub n_arm: usize,
    /// Base position ᴵP_B0 and Euler angles E.
    pub position: &'a [f64; 3],
    pub euler: &'a [f64; 3],
    /// Measured [v; ω; q̇_m] (6 + n), v and ω in B0.
    pub v: &'a [f64],
    /// Joint positions q_m (n).
    pub q: &'a [f64],
    /// R_I^B0 row-major, G, G⁻¹, Ġ of the base (3.16), row-major.
    pub r: &'a [f64; 9],
    pub g: &'a [f64; 9],
    pub g_inv: &'a [f64; 9],
    pub g_dot: &'a [f64; 9],
    pub ee: Option<EeInputs<'a>>,
}

/// The end-effector frame B(n+1): pose, 𝒥 (7.4) and 𝒥̇, 6 × (6 + n) row-major (twist in
/// B(n+1)), and G, G⁻¹, Ġ at its Euler angles.
pub struct EeInputs<'a> {
    pub position: &'a [f64; 3],
    pub rotation: &'a [f64; 9],
    pub euler: [f64; 3],
    pub jacobian: &'a [f64],
    pub jacobian_dot: &'a [f64],
    pub g: &'a [f64; 9],
    pub g_inv: &'a [f64; 9],
    pub g_dot: &'a [f64; 9],
    /// Measured twist 𝒥·𝒱 of B(n+1).
    pub twist: [f64; 6],
}

/// The gains of (6.8)–(6.10), (7.1), (7.2), (7.7), (7.8), zero where unused.
#[derive(Clone, Copy, Debug, Default)]
pub struct TaskGains {
    pub lambda_qm: [f64; MAX_ARM],
    pub lambda_e: [f64; 3],
    pub lambda_z: f64,
    pub lambda_p_b0: [f64; 3],
    pub lambda_psi: f64,
    pub lambda_p_ee: [f64; 3],
    pub lambda_e_ee: [f64; 3],
    /// c of `gains.pitch_to_ee_z` (Scenario II, module doc).
    pub pitch_to_ee_z: f64,
}

/// Which end-effector directions II and IV control (`end_effector.select` and `.frame`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EeSelection {
    /// x y z roll pitch yaw.
    pub mask: [bool; 6],
    /// Position directions in the heading frame instead of I.
    pub heading: bool,
}

/// `L·𝒱^(r) = y` and its time derivative, `rows × (6 + n)` row-major.
#[derive(Clone, Copy, Debug)]
pub struct TaskRows {
    pub rows: usize,
    pub cols: usize,
    pub l: [f64; MAX_ROWS * MAX_COLS],
    pub l_dot: [f64; MAX_ROWS * MAX_COLS],
    pub y: [f64; MAX_ROWS],
    pub y_dot: [f64; MAX_ROWS],
}

fn mat3_vec(m: &[f64; 9], x: &[f64]) -> [f64; 3] {
    [
        m[0] * x[0] + m[1] * x[1] + m[2] * x[2],
        m[3] * x[0] + m[4] * x[1] + m[5] * x[2],
        m[6] * x[0] + m[7] * x[1] + m[8] * x[2],
    ]
}

fn mat3_mul(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut o = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            o[3 * i + j] = (0..3).map(|k| a[3 * i + k] * b[3 * k + j]).sum();
        }
    }
    o
}

/// `R·S(ω)`, the derivative of a rotation whose body angular velocity is ω.
pub fn rotation_rate(r: &[f64; 9], w: &[f64]) -> [f64; 9] {
    let s = [0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0];
    mat3_mul(r, &s)
}

/// Euler-angle reference: `G·[Ė_d + Λ·(E_d − E)]` (6.9)/(7.2) and its time derivative
/// `Ġ·[…] + G·[Ë_d + Λ·(Ė_d − Ė)]`.
#[allow(clippy::too_many_arguments)]
fn euler_reference(
    g: &[f64; 9],
    g_dot: &[f64; 9],
    e: &[f64; 3],
    e_dot: &[f64; 3],
    d: &crate::control::Ref3,
    lambda: &[f64; 3],
) -> ([f64; 3], [f64; 3]) {
    let mut a = [0.0; 3];
    let mut b = [0.0; 3];
    for i in 0..3 {
        a[i] = d.rate[i] + lambda[i] * wrap(d.value[i] - e[i]);
        b[i] = d.accel[i] + lambda[i] * (d.rate[i] - e_dot[i]);
    }
    let w = mat3_vec(g, &a);
    let gd = mat3_vec(g_dot, &a);
    let gb = mat3_vec(g, &b);
    (w, [gd[0] + gb[0], gd[1] + gb[1], gd[2] + gb[2]])
}

/// An angle difference wrapped to (−π, π], so a yaw reference near ±π does not spin the robot.
pub fn wrap(x: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let y = x - two_pi * (x / two_pi).round();
    if y <= -core::f64::consts::PI {
        y + two_pi
    } else {
        y
    }
}

struct Builder {
    t: TaskRows,
}

impl Builder {
    fn row(&mut self, l: &[(usize, f64)], l_dot: &[(usize, f64)], y: f64, y_dot: f64) {
        let (r, c) = (self.t.rows, self.t.cols);
        for &(j, x) in l {
            self.t.l[r * c + j] = x;
        }
        for &(j, x) in l_dot {
            self.t.l_dot[r * c + j] = x;
        }
        self.t.y[r] = y;
        self.t.y_dot[r] = y_dot;
        self.t.rows += 1;
    }
    fn dense_row(&mut self, l: &[f64], l_dot: &[f64], y: f64, y_dot: f64) {
        let (r, c) = (self.t.rows, self.t.cols);
        self.t.l[r * c..r * c + c].copy_from_slice(&l[..c]);
        self.t.l_dot[r * c..r * c + c].copy_from_slice(&l_dot[..c]);
        self.t.y[r] = y;
        self.t.y_dot[r] = y_dot;
        self.t.rows += 1;
    }
}

/// Build the rows of `scenario` (module table); `ee_sel` selects end-effector directions
/// for II and IV, and `locked` arm joints get a joint row (6.8) there
/// (§11.2.3).
pub fn task_rows(
    scenario: Scenario,
    ee_sel: &EeSelection,
    locked: &[bool; MAX_ARM],
    k: &TaskGains,
    x: &TaskInputs,
    d: &Desired,
) -> TaskRows {
    let n = x.n_arm;
    let cols = 6 + n;
    let mut b = Builder {
        t: TaskRows {
            rows: 0,
            cols,
            l: [0.0; MAX_ROWS * MAX_COLS],
            l_dot: [0.0; MAX_ROWS * MAX_COLS],
            y: [0.0; MAX_ROWS],
            y_dot: [0.0; MAX_ROWS],
        },
    };
    let (v, w) = (&x.v[0..3], &x.v[3..6]);
    let r_dot = rotation_rate(x.r, w);
    let e_dot = mat3_vec(x.g_inv, w);
    let p_dot = mat3_vec(x.r, v);

    let altitude = |b: &mut Builder| {
        let y = d.base_position.rate[2] + k.lambda_z * (d.base_position.value[2] - x.position[2]);
        let yd = d.base_position.accel[2] + k.lambda_z * (d.base_position.rate[2] - p_dot[2]);
        b.row(
            &[(0, x.r[6]), (1, x.r[7]), (2, x.r[8])],
            &[(0, r_dot[6]), (1, r_dot[7]), (2, r_dot[8])],
            y,
            yd,
        );
    };
    let attitude = |b: &mut Builder| {
        let (wr, wr_dot) =
            euler_reference(x.g, x.g_dot, x.euler, &e_dot, &d.base_euler, &k.lambda_e);
        for i in 0..3 {
            b.row(&[(3 + i, 1.0)], &[], wr[i], wr_dot[i]);
        }
    };
    let joints = |b: &mut Builder, only: Option<&[bool; MAX_ARM]>| {
        for j in 0..n {
            if only.is_some_and(|l| !l[j]) {
                continue;
            }
            let y = d.joint_rates[j] + k.lambda_qm[j] * (d.joints[j] - x.q[j]);
            let yd = d.joint_accels[j] + k.lambda_qm[j] * (d.joint_rates[j] - x.v[6 + j]);
            b.row(&[(6 + j, 1.0)], &[], y, yd);
        }
    };
    let position = |b: &mut Builder| {
        for i in 0..3 {
            let p = &d.base_position;
            let y = p.rate[i] + k.lambda_p_b0[i] * (p.value[i] - x.position[i]);
            let yd = p.accel[i] + k.lambda_p_b0[i] * (p.rate[i] - p_dot[i]);
            b.row(
                &[(0, x.r[3 * i]), (1, x.r[3 * i + 1]), (2, x.r[3 * i + 2])],
                &[
                    (0, r_dot[3 * i]),
                    (1, r_dot[3 * i + 1]),
                    (2, r_dot[3 * i + 2]),
                ],
                y,
                yd,
            );
        }
    };
    let yaw = |b: &mut Builder| {
        // d(G⁻¹)/dt = −G⁻¹·Ġ·G⁻¹, third row.
        let gdg = mat3_mul(&mat3_mul(x.g_inv, x.g_dot), x.g_inv);
        let y = d.base_euler.rate[2] + k.lambda_psi * wrap(d.base_euler.value[2] - x.euler[2]);
        let yd = d.base_euler.accel[2] + k.lambda_psi * (d.base_euler.rate[2] - e_dot[2]);
        b.row(
            &[(3, x.g_inv[6]), (4, x.g_inv[7]), (5, x.g_inv[8])],
            &[(3, -gdg[6]), (4, -gdg[7]), (5, -gdg[8])],
            y,
            yd,
        );
    };
    let end_effector = |b: &mut Builder| {
        let Some(ee) = &x.ee else { return };
        let j = ee.jacobian;
        let jd = ee.jacobian_dot;
        let r_ee = ee.rotation;
        let r_ee_dot = rotation_rate(r_ee, &ee.twist[3..6]);
        let p_ee_dot = mat3_vec(r_ee, &ee.twist[0..3]);
        // Hᵀ and Ḣᵀ (identity and zero in I).
        let (h, h_dot) = if ee_sel.heading {
            let (s, c) = d.base_euler.value[2].sin_cos();
            let psi_dot = d.base_euler.rate[2];
            (
                [c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0],
                [-s, c, 0.0, -c, -s, 0.0, 0.0, 0.0, 0.0].map(|a| a * psi_dot),
            )
        } else {
            ([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], [0.0; 9])
        };
        // M = Hᵀ·R_ee and Ṁ = Ḣᵀ·R_ee + Hᵀ·Ṙ_ee; rows M·𝒥_v, d/dt = Ṁ·𝒥_v + M·𝒥̇_v.
        let m = mat3_mul(&h, r_ee);
        let m_dot = {
            let (a, b) = (mat3_mul(&h_dot, r_ee), mat3_mul(&h, &r_ee_dot));
            core::array::from_fn::<f64, 9, _>(|i| a[i] + b[i])
        };
        let p = &d.ee_position;
        let err: [f64; 3] = core::array::from_fn(|i| p.value[i] - ee.position[i]);
        let err_dot: [f64; 3] = core::array::from_fn(|i| p.rate[i] - p_ee_dot[i]);
        let (h_rate, hd_rate) = (mat3_vec(&h, &p.rate), mat3_vec(&h_dot, &p.rate));
        let (h_err, hd_err) = (mat3_vec(&h, &err), mat3_vec(&h_dot, &err));
        let (h_accel, h_err_dot) = (mat3_vec(&h, &p.accel), mat3_vec(&h, &err_dot));
        for i in 0..3 {
            if !ee_sel.mask[i] {
                continue;
            }
            let mut l = [0.0; MAX_COLS];
            let mut ld = [0.0; MAX_COLS];
            for c in 0..cols {
                for kk in 0..3 {
                    l[c] += m[3 * i + kk] * j[kk * cols + c];
                    ld[c] +=
                        m_dot[3 * i + kk] * j[kk * cols + c] + m[3 * i + kk] * jd[kk * cols + c];
                }
            }
            let y = h_rate[i] + k.lambda_p_ee[i] * h_err[i];
            let yd = hd_rate[i] + h_accel[i] + k.lambda_p_ee[i] * (hd_err[i] + h_err_dot[i]);
            b.dense_row(&l, &ld, y, yd);
        }
        let e_ee_dot = mat3_vec(ee.g_inv, &ee.twist[3..6]);
        let (wr, wr_dot) = euler_reference(
            ee.g,
            ee.g_dot,
            &ee.euler,
            &e_ee_dot,
            &d.ee_euler,
            &k.lambda_e_ee,
        );
        for i in 0..3 {
            if !ee_sel.mask[3 + i] {
                continue;
            }
            let row = (3 + i) * cols;
            b.dense_row(&j[row..row + cols], &jd[row..row + cols], wr[i], wr_dot[i]);
        }
    };

    match scenario {
        Scenario::I => {
            altitude(&mut b);
            attitude(&mut b);
            joints(&mut b, None);
        }
        Scenario::II => {
            end_effector(&mut b);
            if k.pitch_to_ee_z != 0.0 && ee_sel.mask[2] {
                // The z row comes after the selected x and y rows.
                let z = ee_sel.mask[..2].iter().filter(|&&s| s).count();
                b.t.y[z] += k.pitch_to_ee_z * x.euler[1];
                b.t.y_dot[z] += k.pitch_to_ee_z * e_dot[1];
            }
            position(&mut b);
            yaw(&mut b);
            joints(&mut b, Some(locked));
        }
        Scenario::III => {
            position(&mut b);
            yaw(&mut b);
            joints(&mut b, None);
        }
        Scenario::IV => {
            end_effector(&mut b);
            altitude(&mut b);
            attitude(&mut b);
            joints(&mut b, Some(locked));
        }
    }
    b.t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_the_nearest_angle() {
        assert!(
            (wrap(3.0 * core::f64::consts::PI / 2.0) + core::f64::consts::PI / 2.0).abs() < 1e-15
        );
        assert!((wrap(0.1) - 0.1).abs() < 1e-15);
        assert!((wrap(-core::f64::consts::PI) - core::f64::consts::PI).abs() < 1e-15);
    }

    // A smooth motion whose inputs agree with the measured rates the rows differentiate with:
    // R(t) = R0·exp(S(ω)·t) (Ṙ = R·S(ω)), ᴵP(t) = P0 + u·t with v = Rᵀ·u, G⁻¹(t) = A + t·B so
    // that Ė = G⁻¹·ω integrates in closed form and Ġ = −G·B·G, 𝒥(t) = 𝒥0 + t·𝒥̇, desired
    // trajectories quadratic in t. Then L̇ and ẏ must be the time derivatives of L and y.
    // The helpers below do not use the module's own mat3 functions.

    use crate::control::Ref3;
    use core::array::from_fn;

    const N: usize = 2;
    const COLS: usize = 6 + N;

    fn mm(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
        from_fn(|k| (0..3).map(|j| a[3 * (k / 3) + j] * b[3 * j + k % 3]).sum())
    }

    fn mv(a: &[f64; 9], x: &[f64; 3]) -> [f64; 3] {
        from_fn(|i| (0..3).map(|j| a[3 * i + j] * x[j]).sum())
    }

    fn transpose(a: &[f64; 9]) -> [f64; 9] {
        from_fn(|k| a[3 * (k % 3) + k / 3])
    }

    fn inv3(a: &[f64; 9]) -> [f64; 9] {
        let c = |i: usize, j: usize| {
            let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
            let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
            a[3 * r0 + c0] * a[3 * r1 + c1] - a[3 * r0 + c1] * a[3 * r1 + c0]
        };
        let det: f64 = (0..3).map(|j| a[j] * c(0, j)).sum();
        from_fn(|k| c(k % 3, k / 3) / det)
    }

    /// exp(S(w)) by Rodrigues' formula.
    fn expm(w: [f64; 3]) -> [f64; 9] {
        let th = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let s = [0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0];
        let s2 = mm(&s, &s);
        let (a, b) = if th < 1e-8 {
            (1.0, 0.5)
        } else {
            (th.sin() / th, (1.0 - th.cos()) / (th * th))
        };
        from_fn(|k| f64::from(u8::from(k % 4 == 0)) + a * s[k] + b * s2[k])
    }

    /// Euler angles, G, G⁻¹ and Ġ at t for G⁻¹ = A + t·B and a constant ω.
    fn euler_set(
        e0: [f64; 3],
        a: &[f64; 9],
        b: &[f64; 9],
        w: &[f64; 3],
        t: f64,
    ) -> ([f64; 3], [f64; 9], [f64; 9], [f64; 9]) {
        let g_inv: [f64; 9] = from_fn(|i| a[i] + t * b[i]);
        let g = inv3(&g_inv);
        let g_dot = mm(&mm(&g, b), &g).map(|x| -x);
        let (aw, bw) = (mv(a, w), mv(b, w));
        let e = from_fn(|i| e0[i] + t * aw[i] + 0.5 * t * t * bw[i]);
        (e, g, g_inv, g_dot)
    }

    fn ref3(a: [f64; 3], b: [f64; 3], c: [f64; 3], t: f64) -> Ref3 {
        Ref3 {
            value: from_fn(|i| a[i] + b[i] * t + c[i] * t * t),
            rate: from_fn(|i| b[i] + 2.0 * c[i] * t),
            accel: from_fn(|i| 2.0 * c[i]),
        }
    }

    struct Sample {
        position: [f64; 3],
        euler: [f64; 3],
        v: [f64; COLS],
        q: [f64; N],
        r: [f64; 9],
        g: [f64; 9],
        g_inv: [f64; 9],
        g_dot: [f64; 9],
        ee_position: [f64; 3],
        ee_rotation: [f64; 9],
        ee_euler: [f64; 3],
        jacobian: [f64; 6 * COLS],
        jacobian_dot: [f64; 6 * COLS],
        ee_g: [f64; 9],
        ee_g_inv: [f64; 9],
        ee_g_dot: [f64; 9],
        ee_twist: [f64; 6],
        desired: Desired,
    }

    fn sample(t: f64) -> Sample {
        let w = [0.3, -0.2, 0.4];
        let u = [0.5, -0.3, 0.2];
        let r = mm(&expm([0.2, 0.1, -0.3]), &expm(w.map(|x| x * t)));
        let position = from_fn(|i| [1.0, 2.0, -1.5][i] + u[i] * t);
        let a = [1.0, 0.1, -0.2, 0.0, 0.9, 0.3, 0.1, -0.2, 1.1];
        let b = [0.05, -0.1, 0.0, 0.2, 0.0, 0.1, -0.1, 0.05, 0.15];
        let (euler, g, g_inv, g_dot) = euler_set([0.1, -0.2, 0.3], &a, &b, &w, t);
        let qd = [0.7, -0.4];
        let q = [0.3 + qd[0] * t, -0.5 + qd[1] * t];
        let vb = mv(&transpose(&r), &u);
        let v = [vb[0], vb[1], vb[2], w[0], w[1], w[2], qd[0], qd[1]];

        let w_ee = [-0.25, 0.35, 0.15];
        let u_ee = [0.1, 0.4, -0.6];
        let ee_rotation = mm(&expm([-0.4, 0.2, 0.6]), &expm(w_ee.map(|x| x * t)));
        let ee_position = from_fn(|i| [1.3, 2.2, -1.9][i] + u_ee[i] * t);
        let lin = mv(&transpose(&ee_rotation), &u_ee);
        let ee_twist = [lin[0], lin[1], lin[2], w_ee[0], w_ee[1], w_ee[2]];
        let jacobian_dot: [f64; 6 * COLS] = from_fn(|i| ((i * 7 % 11) as f64 - 5.0) * 0.1);
        let jacobian = from_fn(|i| ((i * 5 % 13) as f64 - 6.0) * 0.15 + t * jacobian_dot[i]);
        let ae = [0.95, -0.1, 0.2, 0.1, 1.05, 0.0, -0.3, 0.1, 0.9];
        let be = [-0.1, 0.05, 0.1, 0.0, 0.2, -0.15, 0.1, 0.0, -0.05];
        let (ee_euler, ee_g, ee_g_inv, ee_g_dot) = euler_set([-0.3, 0.25, 0.6], &ae, &be, &w_ee, t);

        let mut desired = Desired {
            base_position: ref3([1.1, 1.8, -1.2], [0.2, 0.3, -0.4], [0.5, -0.6, 0.7], t),
            base_euler: ref3([0.15, -0.1, 0.5], [0.3, 0.2, -0.6], [-0.4, 0.5, 0.8], t),
            ee_position: ref3([1.5, 2.0, -1.6], [-0.2, 0.5, 0.1], [0.3, 0.4, -0.9], t),
            ee_euler: ref3([-0.2, 0.3, 0.4], [0.6, -0.3, 0.2], [0.1, 0.7, -0.5], t),
            ..Desired::default()
        };
        for (j, (a, b, c)) in [(0.5, -0.2, 0.9), (-0.4, 0.6, -0.3)]
            .into_iter()
            .enumerate()
        {
            desired.joints[j] = a + b * t + c * t * t;
            desired.joint_rates[j] = b + 2.0 * c * t;
            desired.joint_accels[j] = 2.0 * c;
        }
        Sample {
            position,
            euler,
            v,
            q,
            r,
            g,
            g_inv,
            g_dot,
            ee_position,
            ee_rotation,
            ee_euler,
            jacobian,
            jacobian_dot,
            ee_g,
            ee_g_inv,
            ee_g_dot,
            ee_twist,
            desired,
        }
    }

    /// Distinct gains, none of them 1.
    fn gains(pitch_to_ee_z: f64) -> TaskGains {
        let mut lambda_qm = [0.0; MAX_ARM];
        lambda_qm[..N].copy_from_slice(&[1.7, 2.3]);
        TaskGains {
            lambda_qm,
            lambda_e: [2.1, 2.6, 3.1],
            lambda_z: 1.9,
            lambda_p_b0: [1.3, 1.6, 2.4],
            lambda_psi: 2.8,
            lambda_p_ee: [3.3, 1.4, 2.2],
            lambda_e_ee: [1.2, 2.7, 3.6],
            pitch_to_ee_z,
        }
    }

    struct Case {
        scenario: Scenario,
        sel: EeSelection,
        locked: [bool; MAX_ARM],
        pitch_to_ee_z: f64,
    }

    fn rows_at(c: &Case, s: &Sample) -> TaskRows {
        let x = TaskInputs {
            n_arm: N,
            position: &s.position,
            euler: &s.euler,
            v: &s.v,
            q: &s.q,
            r: &s.r,
            g: &s.g,
            g_inv: &s.g_inv,
            g_dot: &s.g_dot,
            ee: Some(EeInputs {
                position: &s.ee_position,
                rotation: &s.ee_rotation,
                euler: s.ee_euler,
                jacobian: &s.jacobian,
                jacobian_dot: &s.jacobian_dot,
                g: &s.ee_g,
                g_inv: &s.ee_g_inv,
                g_dot: &s.ee_g_dot,
                twist: s.ee_twist,
            }),
        };
        task_rows(
            c.scenario,
            &c.sel,
            &c.locked,
            &gains(c.pitch_to_ee_z),
            &x,
            &s.desired,
        )
    }

    fn locked(j: &[usize]) -> [bool; MAX_ARM] {
        from_fn(|i| j.contains(&i))
    }

    fn cases() -> [Case; 6] {
        let sel = |mask, heading| EeSelection { mask, heading };
        let all = [true; 6];
        [
            Case {
                scenario: Scenario::I,
                sel: sel(all, false),
                locked: locked(&[0]),
                pitch_to_ee_z: 0.8,
            },
            Case {
                scenario: Scenario::II,
                sel: sel([true, false, true, false, true, true], true),
                locked: locked(&[1]),
                pitch_to_ee_z: 0.8,
            },
            Case {
                scenario: Scenario::II,
                sel: sel(all, false),
                locked: locked(&[]),
                pitch_to_ee_z: -1.3,
            },
            Case {
                scenario: Scenario::III,
                sel: sel(all, true),
                locked: locked(&[1]),
                pitch_to_ee_z: 0.8,
            },
            Case {
                scenario: Scenario::IV,
                sel: sel([false, true, true, true, false, false], true),
                locked: locked(&[0]),
                pitch_to_ee_z: 0.8,
            },
            Case {
                scenario: Scenario::IV,
                sel: sel(all, false),
                locked: locked(&[0, 1]),
                pitch_to_ee_z: 0.0,
            },
        ]
    }

    /// L̇ and ẏ are the time derivatives of L and y along the motion (central differences),
    /// in every scenario, with and without the heading frame and the pitch term.
    #[test]
    fn l_dot_and_y_dot_are_the_time_derivatives_of_l_and_y() {
        let h = 1e-5;
        for (n, c) in cases().iter().enumerate() {
            let (m, z, p) = (
                rows_at(c, &sample(-h)),
                rows_at(c, &sample(0.0)),
                rows_at(c, &sample(h)),
            );
            assert_eq!((m.rows, p.rows, z.cols), (z.rows, z.rows, COLS), "case {n}");
            for r in 0..z.rows {
                for j in 0..COLS {
                    let k = r * COLS + j;
                    let fd = (p.l[k] - m.l[k]) / (2.0 * h);
                    assert!(
                        (fd - z.l_dot[k]).abs() < 1e-7,
                        "case {n}, L̇[{r}][{j}]: {} vs {fd}",
                        z.l_dot[k]
                    );
                }
                let fd = (p.y[r] - m.y[r]) / (2.0 * h);
                assert!(
                    (fd - z.y_dot[r]).abs() < 1e-7,
                    "case {n}, ẏ[{r}]: {} vs {fd}",
                    z.y_dot[r]
                );
            }
        }
    }

    /// Row `r` of `t.l` is `expected` in columns `at..` and zero elsewhere.
    fn assert_row(t: &TaskRows, r: usize, at: usize, expected: &[f64]) {
        for j in 0..COLS {
            let want = if (at..at + expected.len()).contains(&j) {
                expected[j - at]
            } else {
                0.0
            };
            let got = t.l[r * COLS + j];
            assert!(
                (got - want).abs() < 1e-14,
                "L[{r}][{j}] = {got}, not {want}"
            );
        }
    }

    fn assert_close(got: f64, want: f64, what: &str) {
        assert!((got - want).abs() < 1e-12, "{what}: {got}, not {want}");
    }

    /// The rows of each scenario, in the module table's order: which directions, which joints,
    /// with (6.8)–(6.10), (7.7), (7.8) for y.
    #[test]
    fn each_scenario_builds_its_rows_in_order() {
        let s = sample(0.0);
        let d = &s.desired;
        let k = gains(0.0);
        let [c1, mut c2, _, c3, c4, _] = cases();
        c2.pitch_to_ee_z = 0.0;
        let joint_y = |j: usize| d.joint_rates[j] + k.lambda_qm[j] * (d.joints[j] - s.q[j]);
        let e_ref: [f64; 3] = from_fn(|i| {
            d.base_euler.rate[i] + k.lambda_e[i] * (d.base_euler.value[i] - s.euler[i])
        });
        let w_ref = mv(&s.g, &e_ref);

        // I: altitude, ω, every joint (locked or not).
        let t = rows_at(&c1, &s);
        assert_eq!(t.rows, 4 + N);
        assert_row(&t, 0, 0, &s.r[6..9]);
        let z_ref =
            d.base_position.rate[2] + k.lambda_z * (d.base_position.value[2] - s.position[2]);
        assert_close(t.y[0], z_ref, "Ż^(r)");
        for (i, w) in w_ref.iter().enumerate() {
            assert_row(&t, 1 + i, 3 + i, &[1.0]);
            assert_close(t.y[1 + i], *w, "ω^(r)");
        }
        for j in 0..N {
            assert_row(&t, 4 + j, 6 + j, &[1.0]);
            assert_close(t.y[4 + j], joint_y(j), "q̇^(r)");
        }

        // III: R·v, the yaw row e₃ᵀG⁻¹·ω, every joint.
        let t = rows_at(&c3, &s);
        assert_eq!(t.rows, 4 + N);
        for i in 0..3 {
            assert_row(&t, i, 0, &s.r[3 * i..3 * i + 3]);
            let p = &d.base_position;
            let want = p.rate[i] + k.lambda_p_b0[i] * (p.value[i] - s.position[i]);
            assert_close(t.y[i], want, "ᴵṖ^(r)");
        }
        assert_row(&t, 3, 3, &s.g_inv[6..9]);
        let psi_ref = d.base_euler.rate[2] + k.lambda_psi * (d.base_euler.value[2] - s.euler[2]);
        assert_close(t.y[3], psi_ref, "Ψ̇^(r)");
        for j in 0..N {
            assert_row(&t, 4 + j, 6 + j, &[1.0]);
        }

        // II, x, z, pitch and yaw selected in the heading frame, joint 1 locked: the
        // end-effector rows, R·v, yaw, the locked joint.
        let t = rows_at(&c2, &s);
        assert_eq!(t.rows, 4 + 3 + 1 + 1);
        let (sn, cs) = d.base_euler.value[2].sin_cos();
        let ht = [cs, sn, 0.0, -sn, cs, 0.0, 0.0, 0.0, 1.0];
        let m = mm(&ht, &s.ee_rotation);
        let jv = |i: usize| -> [f64; COLS] {
            from_fn(|c| {
                (0..3)
                    .map(|kk| m[3 * i + kk] * s.jacobian[kk * COLS + c])
                    .sum()
            })
        };
        assert_row(&t, 0, 0, &jv(0));
        assert_row(&t, 1, 0, &jv(2));
        assert_row(&t, 2, 0, &s.jacobian[4 * COLS..5 * COLS]);
        assert_row(&t, 3, 0, &s.jacobian[5 * COLS..6 * COLS]);
        let p = &d.ee_position;
        let err: [f64; 3] = from_fn(|i| p.value[i] - s.ee_position[i]);
        let (h_rate, h_err) = (mv(&ht, &p.rate), mv(&ht, &err));
        assert_close(
            t.y[0],
            h_rate[0] + k.lambda_p_ee[0] * h_err[0],
            "Hᵀ·ᴵṖ_ee^(r) x",
        );
        assert_close(
            t.y[1],
            h_rate[2] + k.lambda_p_ee[2] * h_err[2],
            "Hᵀ·ᴵṖ_ee^(r) z",
        );
        for i in 0..3 {
            assert_row(&t, 4 + i, 0, &s.r[3 * i..3 * i + 3]);
        }
        assert_row(&t, 7, 3, &s.g_inv[6..9]);
        assert_row(&t, 8, 7, &[1.0]);
        assert_close(t.y[8], joint_y(1), "locked q̇^(r)");

        // IV, y, z and roll selected in the heading frame, joint 0 locked: the end-effector
        // rows, altitude, ω, the locked joint.
        let t = rows_at(&c4, &s);
        assert_eq!(t.rows, 3 + 1 + 3 + 1);
        assert_row(&t, 0, 0, &jv(1));
        assert_row(&t, 1, 0, &jv(2));
        assert_row(&t, 2, 0, &s.jacobian[3 * COLS..4 * COLS]);
        assert_row(&t, 3, 0, &s.r[6..9]);
        assert_close(t.y[3], z_ref, "Ż^(r)");
        for (i, w) in w_ref.iter().enumerate() {
            assert_row(&t, 4 + i, 3 + i, &[1.0]);
            assert_close(t.y[4 + i], *w, "ω^(r)");
        }
        assert_row(&t, 7, 6, &[1.0]);
        assert_close(t.y[7], joint_y(0), "locked q̇^(r)");
    }

    /// II's `pitch_to_ee_z`: c·θ on the end-effector z row's y and c·θ̇ on its ẏ, nothing
    /// else; nothing when z is not selected.
    #[test]
    fn pitch_to_ee_z_adds_c_theta_to_the_z_row_only() {
        let s = sample(0.0);
        let [_, mut c, ..] = cases();
        let theta_dot = mv(&s.g_inv, &[s.v[3], s.v[4], s.v[5]])[1];
        let with = rows_at(&c, &s);
        c.pitch_to_ee_z = 0.0;
        let without = rows_at(&c, &s);
        assert_eq!(with.l, without.l);
        for r in 0..with.rows {
            // x is selected, y not: z is the second row.
            let (dy, dyd) = if r == 1 {
                (0.8 * s.euler[1], 0.8 * theta_dot)
            } else {
                (0.0, 0.0)
            };
            assert_close(with.y[r] - without.y[r], dy, "y");
            assert_close(with.y_dot[r] - without.y_dot[r], dyd, "ẏ");
        }
        c.sel.mask[2] = false;
        let without = rows_at(&c, &s);
        c.pitch_to_ee_z = 0.8;
        let with = rows_at(&c, &s);
        assert_eq!((with.y, with.y_dot), (without.y, without.y_dot));
    }

    /// (−π, π] is half open: π stays π and −π becomes π.
    #[test]
    fn wrap_keeps_pi_and_turns_minus_pi_into_pi() {
        let pi = core::f64::consts::PI;
        assert_eq!(wrap(pi), pi);
        assert_eq!(wrap(-pi), pi);
        assert!((wrap(pi + 1e-9) + pi - 1e-9).abs() < 1e-12);
    }
}
