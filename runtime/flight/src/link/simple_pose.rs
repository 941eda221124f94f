//! "AVP1": this project's one-pose UDP datagram, for mocap bridges that are not Motive (a
//! Vicon or ROS relay, a script, the emulator) and for tests. The thesis' mocap thread received
//! position and yaw over a socket at 120 Hz (§10.3.1); this carries the full pose.
//!
//! ```text
//! offset  size  field
//!      0     4  magic "AVP1" (41 56 50 31)
//!      4     4  u32 seq            counts up by one per datagram, wraps
//!      8     8  f64 t              sender's time of the measurement, s
//!     16    24  f64 x, y, z        position in the inertial frame I (Z up), m
//!     40    32  f64 qw, qx, qy, qz orientation of B0 in I, unit quaternion
//!     72     1  u8 valid           1 tracked, 0 lost (the pose is then the last known one)
//!     73     4  u32 crc            CRC-32 (ISO-HDLC) of bytes 0..73
//!     77        end
//! ```
//!
//! Little-endian throughout, in the project's frames (`docs/conventions.md`), so no axis
//! conversion is needed. Decoding refuses a wrong length, magic or CRC, a `valid` byte other
//! than 0 or 1, and non-finite numbers.

use super::crc::crc32;
use super::wire::Reader;

/// The magic.
pub const MAGIC: [u8; 4] = *b"AVP1";
/// Datagram length.
pub const LEN: usize = 77;

/// One pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplePose {
    pub seq: u32,
    /// Seconds.
    pub t: f64,
    /// Metres, in I.
    pub position: [f64; 3],
    /// `[w, x, y, z]`.
    pub quat_wxyz: [f64; 4],
    pub valid: bool,
}

/// Errors of [`SimplePose::decode`] and [`SimplePose::encode`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SimplePoseError {
    #[error("AVP1 datagram of {got} bytes; it must be {LEN}")]
    Length { got: usize },
    #[error("AVP1 magic missing: starts with {got:02x?}")]
    Magic { got: [u8; 4] },
    #[error("AVP1 CRC 0x{received:08x}, computed 0x{computed:08x}")]
    Crc { received: u32, computed: u32 },
    #[error("AVP1 valid byte is {got}; it must be 0 or 1")]
    ValidByte { got: u8 },
    #[error("AVP1 field {field} is not finite")]
    NonFinite { field: &'static str },
}

impl SimplePose {
    /// The datagram; fails on non-finite numbers.
    pub fn encode(&self) -> Result<[u8; LEN], SimplePoseError> {
        self.check_finite()?;
        let mut out = [0u8; LEN];
        out[0..4].copy_from_slice(&MAGIC);
        out[4..8].copy_from_slice(&self.seq.to_le_bytes());
        let numbers = std::iter::once(&self.t)
            .chain(&self.position)
            .chain(&self.quat_wxyz);
        for (i, v) in numbers.enumerate() {
            out[8 + 8 * i..16 + 8 * i].copy_from_slice(&v.to_le_bytes());
        }
        out[72] = u8::from(self.valid);
        let crc = crc32(&out[..73]);
        out[73..].copy_from_slice(&crc.to_le_bytes());
        Ok(out)
    }

    /// Decodes a datagram.
    pub fn decode(bytes: &[u8]) -> Result<Self, SimplePoseError> {
        if bytes.len() != LEN {
            return Err(SimplePoseError::Length { got: bytes.len() });
        }
        let mut r = Reader::new(bytes);
        let magic: [u8; 4] = r
            .take(4)
            .and_then(|m| m.try_into().ok())
            .unwrap_or_default();
        if magic != MAGIC {
            return Err(SimplePoseError::Magic { got: magic });
        }
        let computed = crc32(&bytes[..73]);
        let received = u32::from_le_bytes([bytes[73], bytes[74], bytes[75], bytes[76]]);
        if computed != received {
            return Err(SimplePoseError::Crc { received, computed });
        }
        // The length is checked, so every read below succeeds.
        let seq = r.u32().unwrap_or_default();
        let mut f64s = [0.0; 8];
        for v in &mut f64s {
            *v = r.f64().unwrap_or_default();
        }
        let valid = match r.u8().unwrap_or_default() {
            0 => false,
            1 => true,
            got => return Err(SimplePoseError::ValidByte { got }),
        };
        let [t, x, y, z, qw, qx, qy, qz] = f64s;
        let pose = SimplePose {
            seq,
            t,
            position: [x, y, z],
            quat_wxyz: [qw, qx, qy, qz],
            valid,
        };
        pose.check_finite()?;
        Ok(pose)
    }

    fn check_finite(&self) -> Result<(), SimplePoseError> {
        let fields = [
            ("t", self.t.is_finite()),
            ("position", self.position.iter().all(|v| v.is_finite())),
            ("quaternion", self.quat_wxyz.iter().all(|v| v.is_finite())),
        ];
        match fields.iter().find(|(_, ok)| !ok) {
            Some((field, _)) => Err(SimplePoseError::NonFinite { field }),
            None => Ok(()),
        }
    }
}
