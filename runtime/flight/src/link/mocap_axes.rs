//! Axis conventions of mocap poses (thesis §10.2.1, §10.3.1): from OptiTrack's frame to the
//! project's, and from a quaternion to the Euler angles of the controller.
//!
//! ## Frames
//!
//! The project's inertial frame `I` is **Z up** (`docs/conventions.md`; gravity along −Z) and
//! the base frame B0 is x forward, y left, z up. Motive streams **Y up** by default: its ground
//! plane is X–Z and a rigid body's local axes are the world axes at the moment it was created.
//! Motive can stream Z up instead (Streaming → Up Axis); then no conversion is needed.
//!
//! With the default Y-up stream, this code expects the rigid body to have been created with
//! the UAV level and its nose along Motive's +X. Rotating both frames by +90° about X,
//!
//! ```text
//! (x, y, z)_Zup = (x_Yup, −z_Yup, y_Yup)      C = Rx(+90°)
//! R_Zup = C · R_Yup · Cᵀ,  i.e. for q = (w, v):  q_Zup = (w, C·v)
//! ```
//!
//! maps Motive's world to `I` and the rigid body's frame to B0 (forward x, up z).
//!
//! ## Euler angles
//!
//! Quaternions here are `[w, x, y, z]` (NatNet sends `x, y, z, w`; see
//! [`super::natnet::RigidBody::quat_wxyz`]). [`quat_to_euler_zyx`] returns
//! `[roll Φ, pitch Θ, yaw Ψ]` with `R = Rz(Ψ)·Ry(Θ)·Rx(Φ)`, the thesis convention (§3.1.2,
//! Appendix A.1). The thesis takes yaw from the mocap because the magnetometer is useless
//! indoors (§10.2.1).

/// Position from Motive's Y-up world to the Z-up inertial frame: `(x, −z, y)`.
pub fn y_up_to_z_up_position(p: [f64; 3]) -> [f64; 3] {
    [p[0], -p[2], p[1]]
}

/// Orientation `[w, x, y, z]` from Motive's Y-up world and body frames to the Z-up ones:
/// the vector part is rotated like a position, `w` is unchanged.
pub fn y_up_to_z_up_quat(q: [f64; 4]) -> [f64; 4] {
    [q[0], q[1], -q[3], q[2]]
}

/// `[roll, pitch, yaw]` (rad) of the rotation `q = [w, x, y, z]`, with `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
/// `q` need not be normalised. Pitch is in [−π/2, π/2] (clamped at the gimbal-lock poles), roll
/// and yaw in (−π, π]. `None` if `q` is zero or not finite.
pub fn quat_to_euler_zyx(q: [f64; 4]) -> Option<[f64; 3]> {
    let norm2 = q.iter().map(|c| c * c).sum::<f64>();
    if !(norm2.is_finite() && norm2 > 0.0) {
        return None;
    }
    let inv = 1.0 / norm2.sqrt();
    let [w, x, y, z] = q.map(|c| c * inv);
    // R[2][1], R[2][2], R[2][0], R[1][0], R[0][0] of the rotation matrix.
    let r21 = 2.0 * (y * z + w * x);
    let r22 = 1.0 - 2.0 * (x * x + y * y);
    let r20 = 2.0 * (x * z - w * y);
    let r10 = 2.0 * (x * y + w * z);
    let r00 = 1.0 - 2.0 * (y * y + z * z);
    let roll = r21.atan2(r22);
    let pitch = (-r20).clamp(-1.0, 1.0).asin();
    let yaw = r10.atan2(r00);
    Some([roll, pitch, yaw])
}

/// The inverse of [`y_up_to_z_up_position`]: `(x, z, −y)`, for a sender that streams Y up.
pub fn z_up_to_y_up_position(p: [f64; 3]) -> [f64; 3] {
    [p[0], p[2], -p[1]]
}

/// The inverse of [`y_up_to_z_up_quat`].
pub fn z_up_to_y_up_quat(q: [f64; 4]) -> [f64; 4] {
    [q[0], q[1], q[3], -q[2]]
}
