//! The flight controller's frame → the project's B0 (`docs/conventions.md`: I is Z up, B0 the
//! URDF root link's frame, Euler angles ZYX with `R_I_B0 = Rz(ψ)·Ry(θ)·Rx(φ)`).
//!
//! MSP_ATTITUDE and MSP_RAW_IMU are in the *firmware's* conventions, not the project's. What
//! Betaflight sends (betaflight/betaflight at 301d01a, 2026-08, CalVer 2026.12.0-alpha, API
//! 1.49; read for facts, nothing copied):
//!
//! - Its body frame F is X forward, Y left, Z up, right-handed (`src/main/flight/imu.c`:
//!   `rMat` is "the body->earth rotation … with earth in NWU"; the accelerometer reads +1 g on
//!   Z when level; `src/main/fc/rc.c` negates the yaw stick, so a positive yaw rate is a turn
//!   to the left, counter-clockwise seen from above), after its own `board_align_roll/pitch/yaw`.
//! - MSP_ATTITUDE (`src/main/msp/msp.c`, `case MSP_ATTITUDE`): `attitude.values.roll` and
//!   `.pitch` in decidegrees, then `DECIDEGREES_TO_DEGREES(attitude.values.yaw)`, whole degrees.
//!   `imuUpdateEulerAngles` (imu.c) computes roll = atan2(R_UY, R_UZ), pitch = asin(−R_UX) and
//!   yaw = −atan2(R_WX, R_NX), +3600 when negative: the ZYX roll and pitch of F in NWU (pitch
//!   positive **nose down**, `src/test/unit/flight_imu_unittest.cc`: a rotation of +30° about
//!   +Y is "30deg pitch forward" and reads pitch +30°), and the heading **clockwise** from north,
//!   0..359° (the integer division truncates).
//! - MSP_RAW_IMU gyro (`case MSP_RAW_IMU`, `gyroRateDps`): F's axes, right-handed, in LSB
//!   (`gyro.gyroADCf / scale`, 16.4 LSB per °/s for a ±2000 °/s gyro).
//!
//! MultiWii 2.4 (multiwii/multiwii-firmware at e957a70, `Protocol.cpp`, `IMU.cpp`) sends the
//! same layout with the heading in −180..180° (`att.heading`); the wrap below takes either.
//!
//! The mapping, configurable ([`FcFrame`], the `[fc_frame]` table of the hardware file):
//!
//! ```text
//! φ_F = roll_sign·roll,  θ_F = pitch_sign·pitch,  ψ_F = s_h·(heading − heading_of_i_x)
//!     (s_h = −1 for a clockwise heading, +1 counter-clockwise)
//! R_I_F  = Rz(ψ_F)·Ry(θ_F)·Rx(φ_F)
//! R_B0_F = Rz(mount_yaw)·Ry(mount_pitch)·Rx(mount_roll)      (the board on the airframe)
//! R_I_B0 = R_I_F·R_B0_Fᵀ  → ZYX Euler
//! ω_F[k] = sign_k·raw[gyro_axes[k]] / lsb_per_dps (°/s → rad/s),   ω_B0 = R_B0_F·ω_F
//! ```
//!
//! `heading_of_i_x` is the heading the firmware reports when F's x axis points along I's x
//! axis (0 when I's x is north). With Betaflight's defaults and the board's arrow along B0's x
//! axis the mapping is the identity on roll, pitch and ω and ψ = −heading; a board mounted
//! rotated on the airframe, or a firmware with other axes, is one setting here. `fly` takes yaw
//! from the mocap (`estimate.rs`), so the heading only matters for the log.

use aerovdc_model::rotation_zyx;
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the firmware's heading turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeadingSense {
    /// A compass heading: Betaflight, MultiWii, INAV.
    Clockwise,
    /// The mathematical sense about Z up.
    CounterClockwise,
}

/// The firmware frame, as configured (`[fc_frame]` of the hardware file). Defaults: Betaflight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FcFrame {
    /// For F's x, y, z: the MSP_RAW_IMU gyro component, `"x"`, `"y"` or `"z"`, with an optional
    /// `-` to flip it. Betaflight: `["x", "y", "z"]`.
    pub gyro_axes: [String; 3],
    /// +1 when MSP_ATTITUDE roll is the right-handed rotation about F's x (Betaflight), −1 if not.
    pub roll_sign: f64,
    /// +1 when MSP_ATTITUDE pitch is the right-handed rotation about F's y, i.e. nose down with
    /// y left (Betaflight), −1 for a nose-up-positive firmware.
    pub pitch_sign: f64,
    pub heading: HeadingSense,
    /// The heading (firmware degrees) reported when F's x axis points along I's x axis.
    pub heading_of_i_x_deg: f64,
    /// The board on the airframe: F is B0 turned by yaw, then pitch, then roll (degrees).
    pub mount_roll_deg: f64,
    pub mount_pitch_deg: f64,
    pub mount_yaw_deg: f64,
}

impl Default for FcFrame {
    fn default() -> Self {
        FcFrame {
            gyro_axes: ["x".into(), "y".into(), "z".into()],
            roll_sign: 1.0,
            pitch_sign: 1.0,
            heading: HeadingSense::Clockwise,
            heading_of_i_x_deg: 0.0,
            mount_roll_deg: 0.0,
            mount_pitch_deg: 0.0,
            mount_yaw_deg: 0.0,
        }
    }
}

/// Errors of [`FcFrame::map`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FcFrameError {
    #[error("fc_frame.gyro_axes[{index}] = {value:?}: expected x, y or z with an optional '-'")]
    BadAxis { index: usize, value: String },
    #[error("fc_frame.gyro_axes {0:?} uses an axis twice")]
    RepeatedAxis([String; 3]),
    #[error("fc_frame.{name} = {value}: must be +1 or -1")]
    BadSign { name: &'static str, value: f64 },
    #[error("fc_frame.{name} = {value}: must be finite")]
    NotFinite { name: &'static str, value: f64 },
    #[error("the gyro scale must be finite and positive, got {0} LSB per °/s")]
    GyroScale(f64),
}

/// The validated mapping, allocation-free per call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameMap {
    /// (raw index, sign) of F's x, y, z.
    gyro: [(usize, f64); 3],
    roll_sign: f64,
    pitch_sign: f64,
    heading_sign: f64,
    heading_of_i_x: f64,
    r_b0_f: Matrix3<f64>,
    /// rad/s per gyro LSB.
    gyro_rad_per_lsb: f64,
}

impl FcFrame {
    /// The mapping, with the MSP_RAW_IMU gyro scale (LSB per °/s).
    pub fn map(&self, gyro_lsb_per_dps: f64) -> Result<FrameMap, FcFrameError> {
        let mut gyro = [(0usize, 1.0f64); 3];
        for (k, s) in self.gyro_axes.iter().enumerate() {
            let bad = || FcFrameError::BadAxis {
                index: k,
                value: s.clone(),
            };
            let (sign, axis) = match s.trim().strip_prefix('-') {
                Some(a) => (-1.0, a),
                None => (1.0, s.trim().strip_prefix('+').unwrap_or(s.trim())),
            };
            let index = match axis {
                "x" | "X" => 0,
                "y" | "Y" => 1,
                "z" | "Z" => 2,
                _ => return Err(bad()),
            };
            gyro[k] = (index, sign);
        }
        if gyro[0].0 == gyro[1].0 || gyro[0].0 == gyro[2].0 || gyro[1].0 == gyro[2].0 {
            return Err(FcFrameError::RepeatedAxis(self.gyro_axes.clone()));
        }
        for (name, value) in [
            ("roll_sign", self.roll_sign),
            ("pitch_sign", self.pitch_sign),
        ] {
            if value != 1.0 && value != -1.0 {
                return Err(FcFrameError::BadSign { name, value });
            }
        }
        for (name, value) in [
            ("heading_of_i_x_deg", self.heading_of_i_x_deg),
            ("mount_roll_deg", self.mount_roll_deg),
            ("mount_pitch_deg", self.mount_pitch_deg),
            ("mount_yaw_deg", self.mount_yaw_deg),
        ] {
            if !value.is_finite() {
                return Err(FcFrameError::NotFinite { name, value });
            }
        }
        if !(gyro_lsb_per_dps.is_finite() && gyro_lsb_per_dps > 0.0) {
            return Err(FcFrameError::GyroScale(gyro_lsb_per_dps));
        }
        Ok(FrameMap {
            gyro,
            roll_sign: self.roll_sign,
            pitch_sign: self.pitch_sign,
            heading_sign: match self.heading {
                HeadingSense::Clockwise => -1.0,
                HeadingSense::CounterClockwise => 1.0,
            },
            heading_of_i_x: self.heading_of_i_x_deg.to_radians(),
            r_b0_f: rotation_zyx(
                self.mount_roll_deg.to_radians(),
                self.mount_pitch_deg.to_radians(),
                self.mount_yaw_deg.to_radians(),
            ),
            gyro_rad_per_lsb: PI / 180.0 / gyro_lsb_per_dps,
        })
    }
}

/// An angle wrapped into (−π, π].
fn wrap_pi(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

impl FrameMap {
    /// B0's `[roll, pitch, yaw]` (rad, yaw in (−π, π]) from MSP_ATTITUDE's fields as sent
    /// (decidegrees, decidegrees, whole degrees).
    pub fn attitude(&self, roll_decideg: i16, pitch_decideg: i16, heading_deg: i16) -> [f64; 3] {
        let roll = self.roll_sign * (f64::from(roll_decideg) * 0.1).to_radians();
        let pitch = self.pitch_sign * (f64::from(pitch_decideg) * 0.1).to_radians();
        let yaw = wrap_pi(
            self.heading_sign * (f64::from(heading_deg).to_radians() - self.heading_of_i_x),
        );
        let r_i_f = rotation_zyx(roll, pitch, yaw);
        let r_i_b0 = r_i_f * self.r_b0_f.transpose();
        let (r, p, y) = Rotation3::from_matrix_unchecked(r_i_b0).euler_angles();
        [r, p, y]
    }

    /// ω_B0 (rad/s) from MSP_RAW_IMU's gyro as sent (LSB).
    pub fn gyro(&self, raw: [i16; 3]) -> [f64; 3] {
        let f = Vector3::from_fn(|k, _| {
            let (i, s) = self.gyro[k];
            s * f64::from(raw[i]) * self.gyro_rad_per_lsb
        });
        let b0 = self.r_b0_f * f;
        [b0.x, b0.y, b0.z]
    }
}

#[cfg(test)]
mod tests {
    //! Frames built as Betaflight builds them, at known attitudes: an independent quaternion
    //! for the body (FLU) in NWU, Betaflight's `imuComputeRotationMatrix` products and
    //! `imuUpdateEulerAngles` formulas (imu.c), and MSP_ATTITUDE's serialisation (msp.c), then
    //! decoded through [`FrameMap`].
    use super::*;

    /// (w, x, y, z) of a rotation by `deg` about a unit `axis`.
    fn quat(deg: f64, axis: [f64; 3]) -> [f64; 4] {
        let h = deg.to_radians() / 2.0;
        [
            h.cos(),
            axis[0] * h.sin(),
            axis[1] * h.sin(),
            axis[2] * h.sin(),
        ]
    }

    fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ]
    }

    /// Betaflight's rMat[earth NWU][body] from its quaternion (imu.c's products).
    fn bf_rmat(q: [f64; 4]) -> [[f64; 3]; 3] {
        let [w, x, y, z] = q;
        let (ww, wx, wy, wz) = (w * w, w * x, w * y, w * z);
        let (xx, xy, xz, yy, yz, zz) = (x * x, x * y, x * z, y * y, y * z, z * z);
        let _ = ww;
        [
            [1.0 - 2.0 * yy - 2.0 * zz, 2.0 * (xy - wz), 2.0 * (xz + wy)],
            [2.0 * (xy + wz), 1.0 - 2.0 * xx - 2.0 * zz, 2.0 * (yz - wx)],
            [2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * xx - 2.0 * yy],
        ]
    }

    /// MSP_ATTITUDE's three fields as Betaflight computes and sends them.
    fn bf_msp_attitude(r: [[f64; 3]; 3]) -> (i16, i16, i16) {
        let k = 1800.0 / PI;
        let (n, w, u) = (0, 1, 2);
        let (x, y, z) = (0, 1, 2);
        let roll = (r[u][y].atan2(r[u][z]) * k).round() as i32;
        let pitch = ((0.5 * PI - (-r[u][x]).acos()) * k).round() as i32;
        let mut yaw = (-(r[w][x].atan2(r[n][x])) * k).round() as i32;
        if yaw < 0 {
            yaw += 3600;
        }
        (roll as i16, pitch as i16, (yaw / 10) as i16)
    }

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) {
        for k in 0..3 {
            let d = wrap_pi(a[k] - b[k]).abs();
            assert!(d < tol, "{a:?} vs {b:?}");
        }
    }

    const DECIDEG: f64 = 0.1 * PI / 180.0;

    #[test]
    fn betaflight_level_pitch_roll_and_headings_map_to_b0() {
        let map = FcFrame::default().map(16.4).unwrap();
        // Level, nose north: heading 0.
        let (r, p, h) = bf_msp_attitude(bf_rmat([1.0, 0.0, 0.0, 0.0]));
        assert_eq!((r, p, h), (0, 0, 0));
        close(map.attitude(r, p, h), [0.0; 3], 1e-12);
        // Betaflight's own test: +30° about +Y is "30deg pitch forward", pitch +300: nose down,
        // which is +θ about B0's y (left) in the project's ZYX convention too.
        let (r, p, h) = bf_msp_attitude(bf_rmat(quat(30.0, [0.0, 1.0, 0.0])));
        assert_eq!((r, p, h), (0, 300, 0));
        close(
            map.attitude(r, p, h),
            [0.0, 30f64.to_radians(), 0.0],
            DECIDEG,
        );
        // Right side down: +20° about +X (forward); roll +200 in both conventions.
        let (r, p, h) = bf_msp_attitude(bf_rmat(quat(20.0, [1.0, 0.0, 0.0])));
        assert_eq!((r, p, h), (200, 0, 0));
        close(
            map.attitude(r, p, h),
            [20f64.to_radians(), 0.0, 0.0],
            DECIDEG,
        );
        // A turn of 45° to the left (counter-clockwise from above, ψ = +45° about Z up) is
        // heading 315; 45° to the right is heading 45 (Betaflight's "45 degree yaw" test).
        let (r, p, h) = bf_msp_attitude(bf_rmat(quat(45.0, [0.0, 0.0, 1.0])));
        assert_eq!((r, p, h), (0, 0, 315));
        close(map.attitude(r, p, h), [0.0, 0.0, 45f64.to_radians()], 1e-9);
        let (r, p, h) = bf_msp_attitude(bf_rmat(quat(-45.0, [0.0, 0.0, 1.0])));
        assert_eq!((r, p, h), (0, 0, 45));
        close(map.attitude(r, p, h), [0.0, 0.0, -45f64.to_radians()], 1e-9);
        // The heading truncates: ψ = −100.7° is heading 100.7°, sent as 100.
        let (_, _, h) = bf_msp_attitude(bf_rmat(quat(-100.7, [0.0, 0.0, 1.0])));
        assert_eq!(h, 100);
        // The old emulator's unwrapped counter-clockwise −951° is no Betaflight value, but it
        // still maps into (−π, π].
        let y = map.attitude(0, 0, -951)[2];
        assert!(y.abs() <= PI);
    }

    #[test]
    fn betaflight_combined_attitudes_round_trip_within_the_quantisation() {
        let map = FcFrame::default().map(16.4).unwrap();
        for &(roll, pitch, yaw) in &[
            (10.0, -20.0, 30.0),
            (-35.0, 15.0, 170.0),
            (5.0, 40.0, -120.0),
            (-2.5, -3.5, -179.0),
        ] {
            // The body: R = Rz(yaw)·Ry(pitch)·Rx(roll) in NWU, built from quaternions.
            let q = qmul(
                qmul(quat(yaw, [0.0, 0.0, 1.0]), quat(pitch, [0.0, 1.0, 0.0])),
                quat(roll, [1.0, 0.0, 0.0]),
            );
            let (r, p, h) = bf_msp_attitude(bf_rmat(q));
            let want = [roll, pitch, yaw].map(|d: f64| d.to_radians());
            // Roll and pitch to 0.05°, the heading to its whole-degree truncation.
            let got = map.attitude(r, p, h);
            close(
                [got[0], got[1], 0.0],
                [want[0], want[1], 0.0],
                0.06f64.to_radians(),
            );
            assert!(
                wrap_pi(got[2] - want[2]).abs() < 1.01f64.to_radians(),
                "{got:?}"
            );
        }
    }

    #[test]
    fn a_board_turned_on_the_airframe_and_other_axis_conventions() {
        // The board turned 90° to the left on the airframe (its arrow along B0's y): the
        // aircraft pitched nose down by 10° (about B0's y) is, to the board, rolled right by
        // 10° (about its own x), at heading 270.
        let frame = FcFrame {
            mount_yaw_deg: 90.0,
            ..FcFrame::default()
        };
        let map = frame.map(16.4).unwrap();
        // B0 in NWU: pitch +10°; the board F = B0·Rz(90°).
        let q_b0 = quat(10.0, [0.0, 1.0, 0.0]);
        let q_f = qmul(q_b0, quat(90.0, [0.0, 0.0, 1.0]));
        let (r, p, h) = bf_msp_attitude(bf_rmat(q_f));
        assert_eq!((r, p), (100, 0));
        assert_eq!(h, 270);
        close(
            map.attitude(r, p, h),
            [0.0, 10f64.to_radians(), 0.0],
            DECIDEG,
        );
        // A B0 rate about its x axis is about the board's −y.
        let lsb: f64 = 16.4 * 57.29577951308232;
        let w = map.gyro([0, (-lsb).round() as i16, 0]);
        close(w, [1.0, 0.0, 0.0], 1e-3);
        // A firmware with FRD axes (pitch nose up, yaw clockwise) sent (ωx, −ωy, −ωz) of FLU.
        let frd = FcFrame {
            gyro_axes: ["x".into(), "-y".into(), "-z".into()],
            pitch_sign: -1.0,
            ..FcFrame::default()
        };
        let map = frd.map(1.0).unwrap();
        close(
            map.gyro([10, -20, 30]),
            [10.0, 20.0, -30.0].map(f64::to_radians),
            1e-12,
        );
        close(
            map.attitude(0, -100, 0),
            [0.0, 10f64.to_radians(), 0.0],
            1e-12,
        );
        // Permutation: a board whose gyro x is F's y.
        let perm = FcFrame {
            gyro_axes: ["y".into(), "x".into(), "z".into()],
            ..FcFrame::default()
        };
        close(
            perm.map(1.0).unwrap().gyro([1, 2, 3]),
            [2.0, 1.0, 3.0].map(f64::to_radians),
            1e-12,
        );
        // North is not I's x: I's x axis at heading 90 (east).
        let east = FcFrame {
            heading_of_i_x_deg: 90.0,
            ..FcFrame::default()
        };
        close(east.map(1.0).unwrap().attitude(0, 0, 90), [0.0; 3], 1e-12);
        close(
            east.map(1.0).unwrap().attitude(0, 0, 0),
            [0.0, 0.0, 90f64.to_radians()],
            1e-12,
        );
    }

    #[test]
    fn bad_frames_are_errors_not_panics() {
        let bad = |f: FcFrame| f.map(16.4).unwrap_err();
        let mut f = FcFrame::default();
        f.gyro_axes[1] = "w".into();
        assert!(matches!(bad(f), FcFrameError::BadAxis { index: 1, .. }));
        let mut f = FcFrame::default();
        f.gyro_axes[2] = "-x".into();
        assert!(matches!(bad(f), FcFrameError::RepeatedAxis(_)));
        let f = FcFrame {
            roll_sign: 0.5,
            ..FcFrame::default()
        };
        assert!(matches!(bad(f), FcFrameError::BadSign { .. }));
        let f = FcFrame {
            mount_yaw_deg: f64::NAN,
            ..FcFrame::default()
        };
        assert!(matches!(bad(f), FcFrameError::NotFinite { .. }));
        assert!(FcFrame::default().map(0.0).is_err());
    }
}
