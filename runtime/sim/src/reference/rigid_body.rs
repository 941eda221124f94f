//! One rigid body in a frame α that is not at its centre of mass (thesis §3.2.2–3.2.3, the
//! forms of `docs/conventions.md`): `M_α·V̇ + C_α(ω)·V + G_α = F*_α` (3.21) and its
//! linear-in-parameter form `M_α·V̇_r + C_α(ω)·V_r + G_α = Y_α·θ_α` (3.22).

use aerovdc_model::{skew, Inertia, N_THETA};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};

/// The 6×13 regressor type of (3.22).
pub type Regressor = SMatrix<f64, 6, N_THETA>;

fn lin(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(0).into_owned()
}

fn ang(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(3).into_owned()
}

/// `M = [[m·I3, −m·S(r)], [m·S(r), Ic − m·S(r)·S(r)]]`: constant, symmetric, positive definite
/// for a physical body.
pub fn mass_matrix(inertia: &Inertia) -> Matrix6<f64> {
    let m = inertia.mass;
    let sr = skew(&inertia.com);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * sr));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * sr));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia.inertia_com - m * sr * sr));
    out
}

/// `C(ω) = [[m·S(ω), −m·S(ω)·S(r)], [m·S(r)·S(ω), S(ω)·Ic + Ic·S(ω) − m·S(r)·S(ω)·S(r)]]`:
/// depends on ω only and is skew-symmetric (C + Cᵀ = 0).
pub fn coriolis_matrix(inertia: &Inertia, omega: &Vector3<f64>) -> Matrix6<f64> {
    let m = inertia.mass;
    let sr = skew(&inertia.com);
    let sw = skew(omega);
    let ic = inertia.inertia_com;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(m * sw));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * sw * sr));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * sr * sw));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(sw * ic + ic * sw - m * sr * sw * sr));
    out
}

/// `G = M·[g_α; 0]` with `g_α = R_α_I·[0, 0, +9.81]` (pointing up): the gravity term on the
/// left of (3.21), `[m·g_α; m·r × g_α]`.
pub fn gravity_wrench(inertia: &Inertia, g_alpha: &Vector3<f64>) -> Vector6<f64> {
    let mut g6 = Vector6::zeros();
    g6.fixed_rows_mut::<3>(0).copy_from(g_alpha);
    mass_matrix(inertia) * g6
}

/// The net wrench of (3.21): `F* = M·V̇ + C(ω)·V + G`, with ω the angular part of V.
pub fn net_wrench(
    inertia: &Inertia,
    twist: &Vector6<f64>,
    twist_rate: &Vector6<f64>,
    g_alpha: &Vector3<f64>,
) -> Vector6<f64> {
    mass_matrix(inertia) * twist_rate
        + coriolis_matrix(inertia, &ang(twist)) * twist
        + gravity_wrench(inertia, g_alpha)
}

/// Zhu's parameter vector θ (13 entries, conventions order) as an nalgebra vector.
pub fn theta(inertia: &Inertia) -> SMatrix<f64, N_THETA, 1> {
    SMatrix::<f64, N_THETA, 1>::from_column_slice(&inertia.theta())
}

/// The regressor Y(ω, V_r, V̇_r, g_α) of (3.22), typed in by hand, with
/// `Y·θ = M·V̇_r + C(ω)·V_r + G` for θ = [m, m·r, m·rx², m·ry², m·rz², m·rx·ry − Ic12,
/// m·rx·rz − Ic13, m·ry·rz − Ic23, Ic11, Ic22, Ic33].
///
/// Derivation. Write `a = [a_v; α] = V̇_r`, `u = [u_v; w] = V_r`, `c = m·r`,
/// `h = a_v + ω × u_v + g_α`, `z = ω × w`. Expanding the conventions' M, C and G:
///
/// - force: `f = m·h + (S(α) + S(ω)·S(w))·c` (from `−m·S(r)·α = α × c` and
///   `−m·S(ω)·S(r)·w = ω × (w × c)`);
/// - moment: `n = c × h + (Ic − m·S(r)S(r))·α + S(ω)·Ic·w + Ic·S(ω)·w − m·S(r)S(ω)S(r)·w`.
///
/// With `P = m·r·rᵀ`, `−m·S(r)S(r) = tr(P)·I − P` and (identity for any symmetric P)
/// `m·S(r)S(ω)S(r) ↦ S(ω)·P + P·S(ω) − tr(P)·S(ω)`. For an off-diagonal symmetric E, moving E
/// from Ic to P changes n by `(S(ω)E + E·S(ω)) w − (S(ω)E + E·S(ω)) w = 0`, so off-diagonal
/// inertia enters only as `m·ri·rj − Ic_ij` (θ8..θ10). Setting P to its diagonal and
/// `Ic′ = diag(θ11, θ12, θ13) − offdiag(θ8, θ9, θ10)` the moment becomes
/// `n = c × h + (Ic′ + diag(θ6+θ7, θ5+θ7, θ5+θ6))·α + Ic′·z + ω × (Ic′·w)
///      + Σ_i θ_(4+i)·ω_i·(e_i × w)`,
/// and the columns below are its partial derivatives.
pub fn regressor(
    omega: &Vector3<f64>,
    v_r: &Vector6<f64>,
    v_r_dot: &Vector6<f64>,
    g_alpha: &Vector3<f64>,
) -> Regressor {
    let (ox, oy, oz) = (omega.x, omega.y, omega.z);
    let u = lin(v_r);
    let w = ang(v_r);
    let (wx, wy, wz) = (w.x, w.y, w.z);
    let av = lin(v_r_dot);
    let al = ang(v_r_dot);
    let (ax, ay, az) = (al.x, al.y, al.z);
    // h = a_v + ω × u + g
    let h = Vector3::new(
        av.x + oy * u.z - oz * u.y + g_alpha.x,
        av.y + oz * u.x - ox * u.z + g_alpha.y,
        av.z + ox * u.y - oy * u.x + g_alpha.z,
    );
    // z = ω × w; b = α + z
    let z = Vector3::new(oy * wz - oz * wy, oz * wx - ox * wz, ox * wy - oy * wx);
    let (bx, by, bz) = (ax + z.x, ay + z.y, az + z.z);

    // Force block for c: S(α) + S(ω)·S(w) = S(α) + w·ωᵀ − (ω·w)·I.
    let ow = ox * wx + oy * wy + oz * wz;
    let fc = Matrix3::new(
        wx * ox - ow,
        -az + wx * oy,
        ay + wx * oz,
        az + wy * ox,
        wy * oy - ow,
        -ax + wy * oz,
        -ay + wz * ox,
        ax + wz * oy,
        wz * oz - ow,
    );

    let mut y = Regressor::zeros();
    let mut set = |col: usize, f: [f64; 3], n: [f64; 3]| {
        for k in 0..3 {
            y[(k, col)] = f[k];
            y[(3 + k, col)] = n[k];
        }
    };
    // θ1 = m
    set(0, [h.x, h.y, h.z], [0.0; 3]);
    // θ2..θ4 = m·rx, m·ry, m·rz: f = fc·e_j, n = e_j × h
    set(1, [fc[(0, 0)], fc[(1, 0)], fc[(2, 0)]], [0.0, -h.z, h.y]);
    set(2, [fc[(0, 1)], fc[(1, 1)], fc[(2, 1)]], [h.z, 0.0, -h.x]);
    set(3, [fc[(0, 2)], fc[(1, 2)], fc[(2, 2)]], [-h.y, h.x, 0.0]);
    // θ5 = m·rx²: (0, αy, αz) + ωx·(e_x × w)
    set(4, [0.0; 3], [0.0, ay - ox * wz, az + ox * wy]);
    // θ6 = m·ry²: (αx, 0, αz) + ωy·(e_y × w)
    set(5, [0.0; 3], [ax + oy * wz, 0.0, az - oy * wx]);
    // θ7 = m·rz²: (αx, αy, 0) + ωz·(e_z × w)
    set(6, [0.0; 3], [ax - oz * wy, ay + oz * wx, 0.0]);
    // θ8 = m·rx·ry − Ic12: B = −(E12 + E21); n = B·b + ω × (B·w)
    set(
        7,
        [0.0; 3],
        [-(by - oz * wx), -(bx + oz * wy), -(ox * wx - oy * wy)],
    );
    // θ9 = m·rx·rz − Ic13: B = −(E13 + E31)
    set(
        8,
        [0.0; 3],
        [-(bz + oy * wx), -(oz * wz - ox * wx), -(bx - oy * wz)],
    );
    // θ10 = m·ry·rz − Ic23: B = −(E23 + E32)
    set(
        9,
        [0.0; 3],
        [-(oy * wy - oz * wz), -(bz - ox * wy), -(by + ox * wz)],
    );
    // θ11 = Ic11: B = E11
    set(10, [0.0; 3], [bx, oz * wx, -oy * wx]);
    // θ12 = Ic22: B = E22
    set(11, [0.0; 3], [-oz * wy, by, ox * wy]);
    // θ13 = Ic33: B = E33
    set(12, [0.0; 3], [oy * wz, -ox * wz, bz]);
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body() -> Inertia {
        Inertia {
            mass: 1.7,
            com: Vector3::new(0.12, -0.31, 0.07),
            inertia_com: Matrix3::new(0.05, 0.004, -0.002, 0.004, 0.07, 0.003, -0.002, 0.003, 0.09),
        }
    }

    #[test]
    fn regressor_times_theta_is_the_dynamics() {
        let b = body();
        let omega = Vector3::new(0.8, -1.3, 0.4);
        let vr = Vector6::new(0.2, -0.5, 1.1, -0.7, 0.3, 0.9);
        let vrd = Vector6::new(1.4, 0.2, -0.6, 0.5, -2.0, 0.1);
        let g = Vector3::new(0.5, -2.0, 9.5);
        let lhs = regressor(&omega, &vr, &vrd, &g) * theta(&b);
        let rhs = mass_matrix(&b) * vrd + coriolis_matrix(&b, &omega) * vr + gravity_wrench(&b, &g);
        assert!((lhs - rhs).norm() < 1e-12 * rhs.norm());
    }
}
