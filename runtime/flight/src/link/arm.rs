//! Framing of the arm-MCU link: the serial line between the ground PC and the manipulator's
//! microcontroller (a SAM3X8E in the thesis, §10.2.3), which carries joint commands out and
//! encoder counts back at 200 Hz (§10.3.2). The thesis calls it "its own custom protocol" and
//! does not give it; this is this project's design, kept in the style of MSP.
//!
//! ```text
//! offset  0     1     2     3       4 .. 4+len     4+len   5+len
//!         0xA5  0x5A  type  len u8  payload[len]   crc lo  crc hi
//! ```
//!
//! - Two sync bytes, `A5 5A` (alternating bit patterns, unlikely in idle lines and in small
//!   integers).
//! - `type` selects the message ([`super::arm_messages`]); the framing does not interpret it.
//! - `crc` is CRC-16/CCITT-FALSE ([`crc16_ccitt_false`]) over `type`, `len` and the payload,
//!   sent little-endian. It catches every burst of up to 16 bits, where MSP v1's XOR misses
//!   two flips in one bit column.
//! - All multi-byte fields are little-endian (both ends are little-endian MCUs and PCs).
//!
//! [`ArmParser`] is a [`StreamParser`] over [`ArmFraming`]: it resynchronises, bounds the
//! payload and counts rejects exactly as the MSP parser does.

use super::crc::crc16_ccitt_false;
use super::stream::{Framing, RejectKind, Scan, StreamParser};

/// The two sync bytes.
pub const SYNC: [u8; 2] = [0xA5, 0x5A];
/// Sync, type and length.
const HEADER: usize = 4;
/// The CRC.
const TRAILER: usize = 2;

/// Most payload bytes of one frame (the 8-bit length field's range).
pub const MAX_PAYLOAD: usize = u8::MAX as usize;

/// A payload held in place (no heap: the arm thread decodes and encodes every cycle without
/// allocating). Reads as a `&[u8]`.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Payload {
    len: u8,
    bytes: [u8; MAX_PAYLOAD],
}

impl Payload {
    pub const fn new() -> Self {
        Payload {
            len: 0,
            bytes: [0; MAX_PAYLOAD],
        }
    }

    /// Appends `b`; refuses, appending nothing, beyond [`MAX_PAYLOAD`].
    pub fn extend_from_slice(&mut self, b: &[u8]) -> Result<(), ArmError> {
        let len = usize::from(self.len);
        let end = len + b.len();
        if end > MAX_PAYLOAD {
            return Err(ArmError::PayloadTooLarge { len: end });
        }
        self.bytes[len..end].copy_from_slice(b);
        self.len = end as u8;
        Ok(())
    }
}

impl Default for Payload {
    fn default() -> Self {
        Payload::new()
    }
}

impl TryFrom<&[u8]> for Payload {
    type Error = ArmError;
    fn try_from(b: &[u8]) -> Result<Self, ArmError> {
        let mut p = Payload::new();
        p.extend_from_slice(b)?;
        Ok(p)
    }
}

impl std::ops::Deref for Payload {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        &self.bytes[..usize::from(self.len)]
    }
}

impl std::fmt::Debug for Payload {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

/// One arm-link frame: a message type and its payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ArmFrame {
    pub msg_type: u8,
    pub payload: Payload,
}

impl ArmFrame {
    /// The frame's wire bytes.
    pub fn encode(&self) -> Result<Vec<u8>, ArmError> {
        let mut out = Vec::with_capacity(HEADER + self.payload.len() + TRAILER);
        encode_into(self, &mut out)?;
        Ok(out)
    }
}

/// Errors of arm-link framing.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArmError {
    #[error("arm link: sync byte 0x{byte:02x} after 0xa5, expected 0x5a")]
    BadSync { byte: u8 },
    #[error("arm link: message type {msg_type} declares {len} payload bytes; the limit is {max}")]
    Oversize {
        msg_type: u8,
        len: usize,
        max: usize,
    },
    #[error("arm link: message type {msg_type}: CRC 0x{received:04x}, computed 0x{computed:04x}")]
    Checksum {
        msg_type: u8,
        received: u16,
        computed: u16,
    },
    #[error("arm link: a payload of {len} bytes does not fit the 8-bit length field")]
    PayloadTooLarge { len: usize },
}

/// The arm link as a [`Framing`], with its payload limit (at most 255, the length field's range).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArmFraming {
    pub max_payload: usize,
}

impl Default for ArmFraming {
    fn default() -> Self {
        ArmFraming {
            max_payload: usize::from(u8::MAX),
        }
    }
}

impl ArmFraming {
    pub fn new(max_payload: usize) -> Self {
        ArmFraming { max_payload }
    }
}

/// The arm-link stream parser.
pub type ArmParser = StreamParser<ArmFraming>;

impl Framing for ArmFraming {
    type Frame = ArmFrame;
    type Error = ArmError;

    fn scan(&self, b: &[u8]) -> Scan<ArmFrame, ArmError> {
        if b[0] != SYNC[0] {
            return Scan::Garbage;
        }
        if b.len() < 2 {
            return Scan::NeedMore(2);
        }
        if b[1] != SYNC[1] {
            return Scan::Reject(ArmError::BadSync { byte: b[1] }, RejectKind::BadHeader);
        }
        if b.len() < HEADER {
            return Scan::NeedMore(HEADER);
        }
        let msg_type = b[2];
        let len = usize::from(b[3]);
        if len > self.max_payload {
            let error = ArmError::Oversize {
                msg_type,
                len,
                max: self.max_payload,
            };
            return Scan::Reject(error, RejectKind::Oversize);
        }
        let total = HEADER + len + TRAILER;
        if b.len() < total {
            return Scan::NeedMore(total);
        }
        let computed = crc16_ccitt_false(&b[2..HEADER + len]);
        let received = u16::from_le_bytes([b[total - 2], b[total - 1]]);
        if computed != received {
            let error = ArmError::Checksum {
                msg_type,
                received,
                computed,
            };
            return Scan::Reject(error, RejectKind::Checksum);
        }
        let mut payload = Payload::new();
        payload.bytes[..len].copy_from_slice(&b[HEADER..HEADER + len]);
        payload.len = len as u8;
        let frame = ArmFrame { msg_type, payload };
        Scan::Frame(frame, total)
    }

    fn encode(&self, frame: &ArmFrame, out: &mut Vec<u8>) -> Result<(), ArmError> {
        encode_into(frame, out)
    }
}

/// Appends the wire bytes of `frame` to `out` (a [`Payload`] always fits the length field).
pub fn encode_into(frame: &ArmFrame, out: &mut Vec<u8>) -> Result<(), ArmError> {
    let len = frame.payload.len;
    let start = out.len();
    out.extend_from_slice(&SYNC);
    out.extend_from_slice(&[frame.msg_type, len]);
    out.extend_from_slice(&frame.payload);
    let crc = crc16_ccitt_false(&out[start + 2..]);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(msg_type: u8, payload: &[u8]) -> ArmFrame {
        ArmFrame {
            msg_type,
            payload: Payload::try_from(payload).unwrap(),
        }
    }

    /// Every proper prefix of a valid frame asks for more than it holds (the contract of
    /// [`Scan::NeedMore`]) and the whole frame scans as one. Kills the `<` → `<=` mutants of
    /// the two header-length checks of `scan`.
    #[test]
    fn every_prefix_of_a_frame_needs_more_than_it_holds() {
        let framing = ArmFraming::default();
        for payload in [&[][..], &[9][..], &[1, 2, 3, 4, 5][..]] {
            let wire = frame(3, payload).encode().unwrap();
            for k in 1..wire.len() {
                match framing.scan(&wire[..k]) {
                    Scan::NeedMore(n) => assert!(n > k, "prefix {k} of {}: {n}", wire.len()),
                    _ => panic!("prefix {k} of {} is not NeedMore", wire.len()),
                }
            }
            match framing.scan(&wire) {
                Scan::Frame(f, len) => {
                    assert_eq!(len, wire.len());
                    assert_eq!(&f.payload[..], payload);
                }
                _ => panic!("the whole frame does not scan"),
            }
        }
    }

    /// A payload of exactly the limit is a frame, one byte more is `Oversize`; likewise
    /// [`Payload`] holds exactly [`MAX_PAYLOAD`] bytes. Kills `>` → `>=` in both checks.
    #[test]
    fn a_payload_of_exactly_the_limit_is_accepted() {
        let full = Payload::try_from(&[0xEE; MAX_PAYLOAD][..]).unwrap();
        assert_eq!(full.len(), MAX_PAYLOAD);
        let mut p = Payload::try_from(&[1u8; MAX_PAYLOAD - 1][..]).unwrap();
        assert_eq!(p.extend_from_slice(&[2]), Ok(()));
        assert_eq!(
            p.extend_from_slice(&[3]),
            Err(ArmError::PayloadTooLarge {
                len: MAX_PAYLOAD + 1
            })
        );
        assert_eq!(p.len(), MAX_PAYLOAD, "a refused append appends nothing");

        let framing = ArmFraming::new(3);
        let wire = frame(2, &[7, 8, 9]).encode().unwrap();
        assert!(matches!(framing.scan(&wire), Scan::Frame(_, n) if n == wire.len()));
        let wire = frame(2, &[7, 8, 9, 10]).encode().unwrap();
        assert!(matches!(
            framing.scan(&wire),
            Scan::Reject(
                ArmError::Oversize {
                    msg_type: 2,
                    len: 4,
                    max: 3
                },
                RejectKind::Oversize
            )
        ));
    }

    /// [`Framing::encode`] appends the frame's bytes (after what `out` holds) exactly as
    /// [`ArmFrame::encode`] does: sync, type, length, payload, CRC-16 little-endian.
    #[test]
    fn framing_encode_appends_the_wire_bytes() {
        let f = frame(4, &[0x10, 0x20]);
        let mut out = vec![0xFF];
        ArmFraming::default().encode(&f, &mut out).unwrap();
        let crc = crc16_ccitt_false(&[4, 2, 0x10, 0x20]).to_le_bytes();
        assert_eq!(out, [0xFF, 0xA5, 0x5A, 4, 2, 0x10, 0x20, crc[0], crc[1]]);
        assert_eq!(&out[1..], &f.encode().unwrap()[..]);
    }

    #[test]
    fn payload_debug_lists_its_bytes() {
        let p = Payload::try_from(&[1, 2, 255][..]).unwrap();
        assert_eq!(format!("{p:?}"), "[1, 2, 255]");
        assert_eq!(format!("{:?}", Payload::new()), "[]");
    }
}
