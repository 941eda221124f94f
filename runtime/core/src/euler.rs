//! Euler-angle kinematics of the base: `ω_B0 = G(E)·Ė` (3.15)–(3.16), with
//! `E = [roll Φx, pitch Θy, yaw Ψz]` and `R_I_B0 = Rz(Ψ)·Ry(Θ)·Rx(Φ)` (Appendix A.1).

use nalgebra::{Matrix3, Vector3};
#[cfg(not(feature = "std"))]
use num_traits::Float;

/// The Z-Y-X Euler angles `[roll, pitch, yaw]` of a rotation `R = Rz(Ψ)·Ry(Θ)·Rx(Φ)` (pitch in
/// [−π/2, π/2]).
pub fn euler_zyx(r: &Matrix3<f64>) -> [f64; 3] {
    [
        r[(2, 1)].atan2(r[(2, 2)]),
        (-r[(2, 0)]).clamp(-1.0, 1.0).asin(),
        r[(1, 0)].atan2(r[(0, 0)]),
    ]
}

/// G(E) of (3.16): maps Euler-angle rates Ė to the body-frame angular velocity ω_B0.
pub fn euler_rate_matrix(e: &Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = e.x.sin_cos();
    let (sp, cp) = e.y.sin_cos();
    Matrix3::new(1.0, 0.0, -sp, 0.0, cr, cp * sr, 0.0, -sr, cr * cp)
}

/// G(E)⁻¹, so that `Ė = G(E)⁻¹·ω_B0`. `None` at the gimbal-lock singularity `cos Θ ≈ 0`
/// (|cos Θ| < 1e-12).
pub fn euler_rate_matrix_inverse(e: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let (sr, cr) = e.x.sin_cos();
    let (sp, cp) = e.y.sin_cos();
    rate_inverse_from(sr, cr, sp, cp)
}

/// G(E)⁻¹ from the sines and cosines of roll and pitch; `None` at gimbal lock.
fn rate_inverse_from(sr: f64, cr: f64, sp: f64, cp: f64) -> Option<Matrix3<f64>> {
    if cp.abs() < 1e-12 || !cp.is_finite() {
        return None;
    }
    let tp = sp / cp;
    Some(Matrix3::new(
        1.0,
        sr * tp,
        cr * tp,
        0.0,
        cr,
        -sr,
        0.0,
        sr / cp,
        cr / cp,
    ))
}

/// `(R_I_B0, G(E)⁻¹)` from one sine and cosine per angle: the rotation of Appendix A.1 (the
/// same products as nalgebra's `Rotation3::from_euler_angles`, so the same bits) and
/// [`euler_rate_matrix_inverse`]. `None` at gimbal lock, as there.
pub fn base_rotation_and_rate_inverse(e: &[f64; 3]) -> Option<(Matrix3<f64>, Matrix3<f64>)> {
    let (sr, cr) = e[0].sin_cos();
    let (sp, cp) = e[1].sin_cos();
    let (sy, cy) = e[2].sin_cos();
    let g_inv = rate_inverse_from(sr, cr, sp, cp)?;
    let rot = Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    );
    Some((rot, g_inv))
}

/// Ġ(E, Ė): the time derivative of G(E) of (3.16), entry by entry.
pub fn euler_rate_matrix_dot(e: &Vector3<f64>, e_dot: &Vector3<f64>) -> Matrix3<f64> {
    let (sr, cr) = e.x.sin_cos();
    let (sp, cp) = e.y.sin_cos();
    let (dr, dp) = (e_dot.x, e_dot.y);
    Matrix3::new(
        0.0,
        0.0,
        -cp * dp,
        0.0,
        -sr * dr,
        -sp * dp * sr + cp * cr * dr,
        0.0,
        -cr * dr,
        -sr * dr * cp - cr * sp * dp,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerovdc_model::rotation_zyx;

    fn rot(e: &Vector3<f64>) -> Matrix3<f64> {
        rotation_zyx(e.x, e.y, e.z)
    }

    #[test]
    fn shared_sines_give_rotation_zyx_and_g_inverse_to_the_bit() {
        for k in 0..200 {
            let t = k as f64;
            let e = [
                (0.37 * t).sin() * 3.0,
                (0.91 * t + 1.0).sin() * 1.5,
                (1.73 * t + 2.0).sin() * 3.1,
            ];
            let (r, gi) = base_rotation_and_rate_inverse(&e).expect("off gimbal lock");
            assert_eq!(r, rotation_zyx(e[0], e[1], e[2]));
            assert_eq!(Some(gi), euler_rate_matrix_inverse(&Vector3::from(e)));
        }
        assert!(
            base_rotation_and_rate_inverse(&[0.1, core::f64::consts::FRAC_PI_2, 0.0]).is_none()
        );
        assert!(base_rotation_and_rate_inverse(&[0.1, f64::NAN, 0.0]).is_none());
    }

    #[test]
    fn g_maps_euler_rates_to_body_angular_velocity() {
        let e = Vector3::new(0.4, -0.7, 2.1);
        let ed = Vector3::new(0.3, -1.1, 0.8);
        let h = 1e-6;
        let rdot = (rot(&(e + ed * h)) - rot(&(e - ed * h))) / (2.0 * h);
        let s = rot(&e).transpose() * rdot; // S(ω_B0) = Rᵀ·Ṙ
        let w = Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)]);
        assert!((w - euler_rate_matrix(&e) * ed).norm() < 1e-8);
    }

    #[test]
    fn inverse_and_derivative() {
        let e = Vector3::new(-1.0, 0.5, 0.3);
        let ed = Vector3::new(0.7, 0.2, -0.4);
        let g = euler_rate_matrix(&e);
        let gi = euler_rate_matrix_inverse(&e).unwrap();
        assert!((g * gi - Matrix3::identity()).norm() < 1e-14);
        let h = 1e-6;
        let fd = (euler_rate_matrix(&(e + ed * h)) - euler_rate_matrix(&(e - ed * h))) / (2.0 * h);
        assert!((fd - euler_rate_matrix_dot(&e, &ed)).norm() < 1e-8);
        assert!(
            euler_rate_matrix_inverse(&Vector3::new(0.1, core::f64::consts::FRAC_PI_2, 0.0))
                .is_none()
        );
    }
}
