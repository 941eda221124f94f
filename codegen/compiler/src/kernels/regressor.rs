//! The per-body regressor of VDC: `Y_α(ω, V_r, V̇_r, g_α)·θ_α = M_α·V̇_r + C_α(ω)·V_r + G_α`
//! (3.22), (4.2), and the two products every control cycle needs, `Y_α·θ̂_α` of the local control
//! law (4.1), (6.16) and `Y_αᵀ·s_α` with `s_α = V_α^(r) − V_α` of the adaptation law (4.3), (6.17).
//!
//! Y is not typed in. The right-hand side is written with the conventions' M and C as a
//! function that is *linear in θ* (below), and Y is its Jacobian with respect to θ, obtained by
//! [`crate::sym::partials`]; the DAG folds the zero entries of Y.
//!
//! ## M and C written in θ
//!
//! With `c = m·r = (θ2, θ3, θ4)`, `P = m·r·rᵀ` (so `tr P = θ5 + θ6 + θ7`) and the inertia about
//! the frame origin `I_o = Ic − m·S(r)S(r) = Ic + tr(P)·I − P`:
//!
//! ```text
//! I_o(θ) = [[θ11 + θ6 + θ7, −θ8,           −θ9          ],
//!           [−θ8,           θ12 + θ5 + θ7, −θ10         ],
//!           [−θ9,           −θ10,          θ13 + θ5 + θ6]]
//! M(θ)    = [[θ1·I, −S(c)], [S(c), I_o(θ)]]
//! ```
//!
//! For C, the identity `m·S(r)S(ω)S(r) = S(ω)P + P·S(ω) − tr(P)·S(ω)` (P = m·r·rᵀ) turns the
//! lower-right block `S(ω)Ic + Ic·S(ω) − m·S(r)S(ω)S(r)` into `S(ω)·I_o + I_o·S(ω) − tr(P)·S(ω)`:
//!
//! ```text
//! C(θ, ω) = [[θ1·S(ω),  −S(ω)S(c)                            ],
//!            [S(c)S(ω),  S(ω)·I_o + I_o·S(ω) − tr(P)·S(ω)     ]]
//! ```
//!
//! which is linear in θ and still skew-symmetric. Off-diagonal inertia enters only through
//! `m·ri·rj − Ic_ij` (θ8..θ10), as the conventions' parameter vector requires. With
//! `a = V̇_r + [g_α; 0]`, `u = V_r = [u_v; w]`, `h = a_v + ω × u_v`, `z = ω × w`:
//!
//! ```text
//! f = θ1·h + a_ω × c + ω × (w × c)
//! n = c × h + I_o·(a_ω + z) + ω × (I_o·w) − tr(P)·z
//! ```
//!
//! The test `dag_parity_vdc` checks `Y·θ` against the hand-typed regressor of the reference.
//!
//! ## Gravity comes with the rates
//!
//! The kernels read `a` directly: the `required_motion` kernels add `[g_B0; 0]` to the base's
//! required rate, and since `Uᵀ·[g; 0] = [Rᵀ·g; 0]` (3.8) while the joint and crm terms of the
//! rate propagation do not involve it, every body's propagated rate is `V̇_α^(r) + [g_α; 0]`
//! (the trick of [`super::inverse_dynamics`]). No joint or attitude trigonometry is left here:
//! it is computed once per cycle by `required_motion`.

use super::chain::{bodies, ChainBody};
use super::spatial::{add, cross, scale, Spatial, M3, V3};
use crate::kernel::Kernel;
use crate::model::{Model, N_THETA};
use crate::sym::{constant, partials, section, sum, var, Expr};

/// Input and output names of the regressor-product kernels.
pub mod names {
    /// Measured twists `V_α` of the kernel's bodies, 6 per body (`[v; ω]` in α).
    pub const TWISTS: &str = "v_body";
    /// Required twists `V_α^(r)`, 6 per body.
    pub const REQUIRED_TWISTS: &str = "vr_body";
    /// Required twist rates with gravity, `V̇_α^(r) + [g_α; 0]`, 6 per body (the output of the
    /// `required_motion` kernels).
    pub const REQUIRED_RATES: &str = "ar_body";
    /// Parameter estimates `θ̂_α`, 13 per body, conventions' order.
    pub const THETA: &str = "theta";
    /// Output `Y_α·θ̂_α`, 6 per body.
    pub const Y_THETA: &str = "y_theta";
    /// Output `Y_αᵀ·(V_α^(r) − V_α)`, 13 per body.
    pub const YT_S: &str = "yt_s";
}

/// The 13 entries of θ (or θ̂) of one body as expressions.
pub type Theta = [Expr; N_THETA];

/// Y as 6 rows of 13 entries.
pub type RegressorRows = [[Expr; N_THETA]; 6];

/// θ̂ of body `body` in a flat input `group` (13 per body).
pub fn theta_vars(group: &str, body: usize) -> Theta {
    std::array::from_fn(|i| var(group, N_THETA * body + i))
}

/// `I_o(θ)`, the rotational inertia about the frame origin, linear in θ (module doc).
pub fn inertia_about_origin(t: &Theta) -> M3 {
    [
        [t[10] + t[5] + t[6], -t[7], -t[8]],
        [-t[7], t[11] + t[4] + t[6], -t[9]],
        [-t[8], -t[9], t[12] + t[4] + t[5]],
    ]
}

fn mat_vec(m: &M3, v: &V3) -> V3 {
    super::spatial::mat_vec(m, v)
}

/// `M(θ)·(V̇_r + [g_α; 0]) + C(θ, ω)·V_r` (= `Y·θ`, (3.22)), linear in θ. `rate_with_gravity`
/// is `V̇_r` with `g_α` added to its linear part; `omega` is the measured angular velocity.
pub fn dynamics(t: &Theta, omega: &V3, required: &Spatial, rate_with_gravity: &Spatial) -> Spatial {
    let c = [t[1], t[2], t[3]];
    let trace_p = t[4] + t[5] + t[6];
    let i_o = inertia_about_origin(t);
    let (a_v, a_w) = (&rate_with_gravity.lin, &rate_with_gravity.ang);
    let (u_v, w) = (&required.lin, &required.ang);
    let h = add(a_v, &cross(omega, u_v));
    let z = cross(omega, w);
    let lin = add(
        &add(&scale(t[0], &h), &cross(a_w, &c)),
        &cross(omega, &cross(w, &c)),
    );
    let ang = add(
        &add(&cross(&c, &h), &mat_vec(&i_o, &add(a_w, &z))),
        &add(&cross(omega, &mat_vec(&i_o, w)), &scale(-trace_p, &z)),
    );
    Spatial { lin, ang }
}

/// `Y = ∂(Y·θ)/∂θ` of an expression `y_theta` linear in the variables `theta`.
pub fn regressor_of(y_theta: &Spatial, theta: &Theta) -> RegressorRows {
    let rows = y_theta.to_vec();
    let mut y = [[constant(0.0); N_THETA]; 6];
    for (k, &t) in theta.iter().enumerate() {
        for (i, d) in partials(&rows, t).into_iter().enumerate() {
            y[i][k] = d;
        }
    }
    y
}

/// `Y·θ̂`, 6 entries, summing only the non-zero entries of Y (zeros are folded).
pub fn times(y: &RegressorRows, theta: &Theta) -> Spatial {
    let rows: Vec<Expr> = (0..6)
        .map(|i| sum((0..N_THETA).map(|k| y[i][k] * theta[k])))
        .collect();
    Spatial::from_slice(&rows)
}

/// `Yᵀ·s`, 13 entries, summing only the non-zero entries of Y (zeros are folded).
pub fn transpose_times(y: &RegressorRows, s: &Spatial) -> [Expr; N_THETA] {
    let s = s.to_vec();
    std::array::from_fn(|k| sum((0..6).map(|i| y[i][k] * s[i])))
}

/// `(Y_α·θ̂_α, Y_αᵀ·s_α)` of one body from its measured twist, required twist and required
/// rate (gravity already added to the rate's linear part). Both products are sums over the 42
/// structurally non-zero entries of Y, which they share: about 210 operations per body, against
/// about 240 when `Y·θ̂` is evaluated as [`dynamics`] directly.
pub fn products(
    theta: &Theta,
    twist: &Spatial,
    required: &Spatial,
    rate_with_gravity: &Spatial,
) -> (Spatial, [Expr; N_THETA]) {
    let y = regressor_of(
        &dynamics(theta, &twist.ang, required, rate_with_gravity),
        theta,
    );
    let s = Spatial {
        lin: super::spatial::sub(&required.lin, &twist.lin),
        ang: super::spatial::sub(&required.ang, &twist.ang),
    };
    (times(&y, theta), transpose_times(&y, &s))
}

fn spatial_input(group: &str, slot: usize) -> Spatial {
    Spatial::from_slice(&(0..6).map(|i| var(group, 6 * slot + i)).collect::<Vec<_>>())
}

/// The kernel over `chain[range]`; body `k` of the range is slot `k − range.start` of the flat
/// per-body inputs.
fn products_kernel(
    chain: &[ChainBody],
    range: std::ops::Range<usize>,
    name: &str,
    doc: &str,
    slot_label: Option<&str>,
) -> Kernel {
    let count = range.len();
    let mut y_theta = Vec::with_capacity(6 * count);
    let mut yt_s = Vec::with_capacity(N_THETA * count);
    for (slot, k) in range.enumerate() {
        section(match slot_label {
            Some(l) => l.to_string(),
            None => chain[k].label("regressor (3.22), (4.1), (4.3)"),
        });
        let twist = spatial_input(names::TWISTS, slot);
        let required = spatial_input(names::REQUIRED_TWISTS, slot);
        let rate_with_gravity = spatial_input(names::REQUIRED_RATES, slot);
        let theta = theta_vars(names::THETA, slot);
        let (yt, ys) = products(&theta, &twist, &required, &rate_with_gravity);
        y_theta.extend(yt.to_vec());
        yt_s.extend(ys);
    }
    Kernel::new(name, doc)
        .input(
            names::TWISTS,
            6 * count,
            "measured twists V_α = [v; ω] in α, 6 per body",
        )
        .input(
            names::REQUIRED_TWISTS,
            6 * count,
            "required twists V_α^(r), 6 per body",
        )
        .input(
            names::REQUIRED_RATES,
            6 * count,
            "required twist rates with gravity dV_α^(r)/dt + [g_α; 0] (the required_motion \
             output), 6 per body",
        )
        .input(
            names::THETA,
            N_THETA * count,
            "parameter estimates θ̂_α, 13 per body, conventions' order",
        )
        .output(
            names::Y_THETA,
            y_theta,
            "Y_α·θ̂_α = M̂_α·dV_α^(r)/dt + Ĉ_α(ω_α)·V_α^(r) + Ĝ_α (4.2), 6 per body",
        )
        .output(
            names::YT_S,
            yt_s,
            "Y_αᵀ·(V_α^(r) − V_α), the adaptation driver of (4.3), 13 per body",
        )
}

/// The loop form of the products over `count` slots: one body's code, `NAME_slot`, looped
/// (`Kernel::repeated`). Y·θ̂ and Yᵀ·s read only per-body inputs (gravity arrives with the
/// rates), so every body is the same code.
fn loop_kernel(chain: &[ChainBody], count: usize, name: &str, doc: &str) -> Kernel {
    let label = "One body of the loop (regressor (3.22), (4.1), (4.3))";
    let mut k = products_kernel(chain, 0..1, name, doc, Some(label)).repeated(count);
    k.doc = format!("{doc} Loop form of `{}`.", name.trim_end_matches("_loop"));
    k
}

/// `regressor_products_loop`: [`kernel`] in loop form.
pub fn loop_form(model: &Model) -> Kernel {
    let chain = bodies(model, false);
    loop_kernel(
        &chain,
        chain.len(),
        "regressor_products_loop",
        "Per-body regressor products of the chain B0, B1..Bn, B(n+1), as `regressor_products`.",
    )
}

/// `regressor_products_rotors_loop`: [`rotor_kernel`] in loop form.
pub fn rotor_loop_form(model: &Model) -> Kernel {
    let all = bodies(model, true);
    let first = model.n_arm() + 2;
    loop_kernel(
        &all[first..],
        all.len() - first,
        "regressor_products_rotors_loop",
        "Per-body regressor products of the rotors P1..Pm, as `regressor_products_rotors`.",
    )
}

/// `regressor_products`: the chain bodies B0, B1..Bn, B(n+1) (slots 0..n+2). Y does not depend
/// on the inertia, so the same kernel serves the lumped base of chapters 6–7 and the bare base of
/// chapter 8: only θ̂_B0 differs.
pub fn kernel(model: &Model) -> Kernel {
    let chain = bodies(model, false);
    let n = chain.len();
    products_kernel(
        &chain,
        0..n,
        "regressor_products",
        "Per-body regressor products of the chain B0, B1..Bn, B(n+1): Y_α·θ̂_α of (4.1), (4.2), \
         (6.15)-(6.16) and Y_αᵀ·(V_α^(r) − V_α) of (4.3), (6.17); Y_α of (3.22) by symbolic \
         differentiation; gravity arrives with the required rates.",
        None,
    )
}

/// `regressor_products_rotors`: the rotors P1..Pm of chapter 8 (slots 0..m).
pub fn rotor_kernel(model: &Model) -> Kernel {
    let all = bodies(model, true);
    let first = model.n_arm() + 2;
    let n = all.len();
    products_kernel(
        &all,
        first..n,
        "regressor_products_rotors",
        "Per-body regressor products of the rotors P1..Pm (chapter 8, (8.2)-(8.5)): Y_α·θ̂_α of \
         (4.1), (4.2) and Y_αᵀ·(V_α^(r) − V_α) of (4.3); Y_α of (3.22) by symbolic \
         differentiation; gravity arrives with the required rates.",
        None,
    )
}
