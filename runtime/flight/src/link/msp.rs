//! MultiWii Serial Protocol framing, v1 and v2: the flight-controller link of thesis §10.2.2 and
//! §10.3.3 (motor PWM out and IMU in at 340 Hz over USB serial).
//!
//! ## v1 (`$M`)
//!
//! ```text
//! '$' 'M' dir  size  cmd  [size_lo size_hi]  payload[size]  xor
//!  24  4D  3C|3E|21  u8   u8   (jumbo only)                 u8
//! ```
//!
//! `dir` is `<` (0x3C) for a request to the flight controller, `>` (0x3E) for its response, `!`
//! (0x21) for its "unknown or failed command" reply. The checksum is the XOR of every byte from
//! `size` to the end of the payload. A payload of 255 bytes or more is sent as a *jumbo* frame:
//! `size` = 255, then after `cmd` the real size as u16 little-endian, also covered by the XOR.
//! The command is 8 bits (255 itself marks v2-over-v1 encapsulation, not decoded here).
//!
//! ## v2 (`$X`)
//!
//! ```text
//! '$' 'X' dir  flag  cmd_lo cmd_hi  size_lo size_hi  payload[size]  crc
//!  24  58  3C|3E|21  u8   u16 LE          u16 LE                    u8
//! ```
//!
//! `crc` is CRC-8/DVB-S2 ([`crc::crc8_dvb_s2`]) over `flag` to the end of the payload.
//!
//! Example: the v1 request for MSP_ATTITUDE (108) is `24 4D 3C 00 6C 6C`.
//!
//! ## The parser
//!
//! [`MspParser`] is a [`StreamParser`] over [`MspFraming`]: it resynchronises after garbage,
//! rejects payloads above [`MspFraming::max_payload`] as soon as the header shows them (the
//! thesis' firmware handles up to 256 bytes, §10.3.3), and counts rejects by reason.
//!
//! ## Per-motor commands in flight (firmware notes)
//!
//! The thesis' ground PC sent the eight ESC PWM values over MSP at 340 Hz (§10.3.3), so the
//! flight controller must apply `MSP_SET_MOTOR` (214) while armed. Stock Betaflight and INAV
//! apply it only while **disarmed** (the configurator's motor-test mode). MultiWii built with
//! `DYNBALANCE`, or a custom build, drives the motors directly from it. The thesis' firmware
//! also cut the motors **100 ms after the last motor command** (§10.4): that timeout is a
//! firmware setting on the flight controller, not something this side can enforce. The
//! runtime must therefore send `MSP_SET_MOTOR` at a steady rate well inside it (340 Hz gives
//! 34 chances per window). `docs/links.md` says more.
//!
//! [`crc::crc8_dvb_s2`]: super::crc::crc8_dvb_s2

use super::crc::{crc8_dvb_s2, xor8};
use super::stream::{Framing, RejectKind, Scan, StreamParser};

/// Protocol version of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MspVersion {
    V1,
    V2,
}

/// Direction of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// `<`: to the flight controller.
    Request,
    /// `>`: from the flight controller.
    Response,
    /// `!`: the flight controller did not accept the command.
    Error,
}

impl Direction {
    /// The direction byte on the wire.
    pub fn byte(self) -> u8 {
        match self {
            Direction::Request => b'<',
            Direction::Response => b'>',
            Direction::Error => b'!',
        }
    }

    /// The direction of a wire byte.
    pub fn from_byte(byte: u8) -> Option<Self> {
        match byte {
            b'<' => Some(Direction::Request),
            b'>' => Some(Direction::Response),
            b'!' => Some(Direction::Error),
            _ => None,
        }
    }
}

/// One MSP frame. `flag` is the v2 flag byte (0 for v1, which has none).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct MspFrame {
    pub version: MspVersion,
    pub direction: Direction,
    pub flag: u8,
    pub command: u16,
    pub payload: Vec<u8>,
}

impl MspFrame {
    /// A frame without payload (and flag 0): the usual request for a telemetry message.
    pub fn request(version: MspVersion, command: u16) -> Self {
        MspFrame {
            version,
            direction: Direction::Request,
            flag: 0,
            command,
            payload: Vec::new(),
        }
    }

    /// The frame's wire bytes.
    pub fn encode(&self) -> Result<Vec<u8>, MspError> {
        let mut out = Vec::with_capacity(self.payload.len() + V2_HEADER + 1);
        encode_into(self, &mut out)?;
        Ok(out)
    }
}

/// Errors of MSP framing.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MspError {
    #[error("MSP header: byte {offset} is 0x{byte:02x}, expected {expected}")]
    BadHeader {
        offset: usize,
        byte: u8,
        expected: &'static str,
    },
    #[error("MSP frame for command {command} declares {size} payload bytes; the limit is {max}")]
    Oversize {
        command: u16,
        size: usize,
        max: usize,
    },
    #[error(
        "MSP {version:?} frame for command {command}: checksum 0x{received:02x}, computed 0x{computed:02x}"
    )]
    Checksum {
        version: MspVersion,
        command: u16,
        received: u8,
        computed: u8,
    },
    #[error("MSP v1 commands are 8-bit; {command} needs v2")]
    CommandTooLarge { command: u16 },
    #[error("an MSP payload of {size} bytes does not fit the 16-bit size field")]
    PayloadTooLarge { size: usize },
    #[error("an MSP frame of {need} bytes does not fit the {have} bytes left in the buffer")]
    BufferTooSmall { need: usize, have: usize },
}

/// The wire size of a frame with `payload_len` payload bytes.
pub fn frame_len(version: MspVersion, payload_len: usize) -> usize {
    match version {
        MspVersion::V1 if payload_len >= usize::from(JUMBO) => V1_JUMBO_HEADER + payload_len + 1,
        MspVersion::V1 => V1_HEADER + payload_len + 1,
        MspVersion::V2 => V2_HEADER + payload_len + 1,
    }
}

/// The header fields of a frame, for [`encode_to_slice`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MspHeader {
    pub version: MspVersion,
    pub direction: Direction,
    /// The v2 flag byte (ignored for v1).
    pub flag: u8,
    pub command: u16,
}

impl MspHeader {
    /// A request (flag 0).
    pub fn request(version: MspVersion, command: u16) -> Self {
        MspHeader {
            version,
            direction: Direction::Request,
            flag: 0,
            command,
        }
    }
}

/// Writes the wire bytes of one frame (`header`, `payload`) at the start of `out` and returns
/// their count, allocating nothing (the flight loop's per-cycle path). Fails, with `out`
/// unspecified, for a v1 command above 255, a payload above 65535 bytes or a buffer too small.
pub fn encode_to_slice(
    header: MspHeader,
    payload: &[u8],
    out: &mut [u8],
) -> Result<usize, MspError> {
    let size = u16::try_from(payload.len()).map_err(|_| MspError::PayloadTooLarge {
        size: payload.len(),
    })?;
    let need = frame_len(header.version, payload.len());
    if out.len() < need {
        return Err(MspError::BufferTooSmall {
            need,
            have: out.len(),
        });
    }
    let dir = header.direction.byte();
    let start = match header.version {
        MspVersion::V1 => {
            let command = u8::try_from(header.command).map_err(|_| MspError::CommandTooLarge {
                command: header.command,
            })?;
            out[..3].copy_from_slice(&[b'$', b'M', dir]);
            if size >= u16::from(JUMBO) {
                let [lo, hi] = size.to_le_bytes();
                out[3..V1_JUMBO_HEADER].copy_from_slice(&[JUMBO, command, lo, hi]);
                V1_JUMBO_HEADER
            } else {
                out[3..V1_HEADER].copy_from_slice(&[size as u8, command]);
                V1_HEADER
            }
        }
        MspVersion::V2 => {
            let [c0, c1] = header.command.to_le_bytes();
            let [s0, s1] = size.to_le_bytes();
            out[..V2_HEADER].copy_from_slice(&[b'$', b'X', dir, header.flag, c0, c1, s0, s1]);
            V2_HEADER
        }
    };
    out[start..start + payload.len()].copy_from_slice(payload);
    let end = start + payload.len();
    out[end] = match header.version {
        MspVersion::V1 => xor8(&out[3..end]),
        MspVersion::V2 => crc8_dvb_s2(&out[3..end]),
    };
    Ok(need)
}

/// The default payload limit: the 256 bytes of thesis §10.3.3.
pub const DEFAULT_MAX_PAYLOAD: usize = 256;

/// Size byte that announces a v1 jumbo frame.
const JUMBO: u8 = 255;
/// `$ M dir size cmd`.
const V1_HEADER: usize = 5;
/// `$ M dir 255 cmd size_lo size_hi`.
const V1_JUMBO_HEADER: usize = 7;
/// `$ X dir flag cmd_lo cmd_hi size_lo size_hi`.
const V2_HEADER: usize = 8;

/// MSP as a [`Framing`] for [`StreamParser`], with its payload limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MspFraming {
    /// Largest payload accepted; larger frames are rejected as [`RejectKind::Oversize`].
    pub max_payload: usize,
}

impl Default for MspFraming {
    fn default() -> Self {
        MspFraming {
            max_payload: DEFAULT_MAX_PAYLOAD,
        }
    }
}

impl MspFraming {
    pub fn new(max_payload: usize) -> Self {
        MspFraming { max_payload }
    }
}

/// The MSP stream parser.
pub type MspParser = StreamParser<MspFraming>;

impl Framing for MspFraming {
    type Frame = MspFrame;
    type Error = MspError;

    fn scan(&self, b: &[u8]) -> Scan<MspFrame, MspError> {
        if b[0] != b'$' {
            return Scan::Garbage;
        }
        if b.len() < 2 {
            return Scan::NeedMore(2);
        }
        let version = match b[1] {
            b'M' => MspVersion::V1,
            b'X' => MspVersion::V2,
            byte => return bad_header(1, byte, "'M' or 'X'"),
        };
        if b.len() < 3 {
            return Scan::NeedMore(3);
        }
        let Some(direction) = Direction::from_byte(b[2]) else {
            return bad_header(2, b[2], "'<', '>' or '!'");
        };
        // Header length, flag, command and payload size.
        let (header, flag, command, size) = match version {
            MspVersion::V1 => {
                if b.len() < V1_HEADER {
                    return Scan::NeedMore(V1_HEADER);
                }
                if b[3] == JUMBO {
                    if b.len() < V1_JUMBO_HEADER {
                        return Scan::NeedMore(V1_JUMBO_HEADER);
                    }
                    let size = u16::from_le_bytes([b[5], b[6]]);
                    (V1_JUMBO_HEADER, 0, u16::from(b[4]), usize::from(size))
                } else {
                    (V1_HEADER, 0, u16::from(b[4]), usize::from(b[3]))
                }
            }
            MspVersion::V2 => {
                if b.len() < V2_HEADER {
                    return Scan::NeedMore(V2_HEADER);
                }
                let command = u16::from_le_bytes([b[4], b[5]]);
                let size = u16::from_le_bytes([b[6], b[7]]);
                (V2_HEADER, b[3], command, usize::from(size))
            }
        };
        if size > self.max_payload {
            let error = MspError::Oversize {
                command,
                size,
                max: self.max_payload,
            };
            return Scan::Reject(error, RejectKind::Oversize);
        }
        let total = header + size + 1;
        if b.len() < total {
            return Scan::NeedMore(total);
        }
        let covered = &b[3..header + size];
        let computed = match version {
            MspVersion::V1 => xor8(covered),
            MspVersion::V2 => crc8_dvb_s2(covered),
        };
        let received = b[total - 1];
        if computed != received {
            let error = MspError::Checksum {
                version,
                command,
                received,
                computed,
            };
            return Scan::Reject(error, RejectKind::Checksum);
        }
        let frame = MspFrame {
            version,
            direction,
            flag,
            command,
            payload: b[header..header + size].to_vec(),
        };
        Scan::Frame(frame, total)
    }

    fn encode(&self, frame: &MspFrame, out: &mut Vec<u8>) -> Result<(), MspError> {
        encode_into(frame, out)
    }
}

fn bad_header(offset: usize, byte: u8, expected: &'static str) -> Scan<MspFrame, MspError> {
    let error = MspError::BadHeader {
        offset,
        byte,
        expected,
    };
    Scan::Reject(error, RejectKind::BadHeader)
}

/// Appends the wire bytes of `frame` to `out` (jumbo v1 frames for payloads of 255 bytes or
/// more). Fails, writing nothing, for a v1 command above 255 or a payload above 65535 bytes.
pub fn encode_into(frame: &MspFrame, out: &mut Vec<u8>) -> Result<(), MspError> {
    let header = MspHeader {
        version: frame.version,
        direction: frame.direction,
        flag: frame.flag,
        command: frame.command,
    };
    if frame.payload.len() > usize::from(u16::MAX) {
        return Err(MspError::PayloadTooLarge {
            size: frame.payload.len(),
        });
    }
    let start = out.len();
    out.resize(start + frame_len(frame.version, frame.payload.len()), 0);
    match encode_to_slice(header, &frame.payload, &mut out[start..]) {
        Ok(_) => Ok(()),
        Err(e) => {
            out.truncate(start);
            Err(e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every proper prefix of a valid frame asks for more than it holds (the contract of
    /// [`Scan::NeedMore`]), and the whole frame scans as one; v1, v1 jumbo and v2. Kills the
    /// `<` → `<=` mutants of the header-length checks that the stream tests let pass.
    #[test]
    fn every_prefix_of_a_frame_needs_more_than_it_holds() {
        use crate::link::stream::{Framing, Scan};
        let framing = MspFraming::default();
        let with = |version, command, payload: Vec<u8>| MspFrame {
            payload,
            ..MspFrame::request(version, command)
        };
        let frames = [
            with(MspVersion::V1, 108, vec![]),
            with(MspVersion::V1, 214, vec![7; 256]),
            with(MspVersion::V2, 108, vec![1, 2, 3]),
        ];
        for frame in frames {
            let wire = frame.encode().unwrap();
            for k in 1..wire.len() {
                match framing.scan(&wire[..k]) {
                    Scan::NeedMore(n) => assert!(n > k, "prefix {k} of {}: {n}", wire.len()),
                    _ => panic!("prefix {k} of {} is not NeedMore", wire.len()),
                }
            }
            match framing.scan(&wire) {
                Scan::Frame(_, len) => assert_eq!(len, wire.len()),
                _ => panic!("the whole frame does not scan"),
            }
        }
    }

    #[test]
    fn encode_to_slice_matches_the_documented_examples_and_refuses_small_buffers() {
        let mut buf = [0u8; 16];
        let n = encode_to_slice(MspHeader::request(MspVersion::V1, 108), &[], &mut buf).unwrap();
        assert_eq!(&buf[..n], &[0x24, 0x4D, 0x3C, 0x00, 0x6C, 0x6C]);
        let n = encode_to_slice(MspHeader::request(MspVersion::V2, 108), &[], &mut buf).unwrap();
        assert_eq!(
            &buf[..n],
            &[0x24, 0x58, 0x3C, 0x00, 0x6C, 0x00, 0x00, 0x00, 0xD8]
        );
        let e = encode_to_slice(MspHeader::request(MspVersion::V1, 214), &[0; 16], &mut buf);
        assert_eq!(e, Err(MspError::BufferTooSmall { need: 22, have: 16 }));
        let e = encode_to_slice(MspHeader::request(MspVersion::V1, 300), &[], &mut buf);
        assert_eq!(e, Err(MspError::CommandTooLarge { command: 300 }));
    }

    #[test]
    fn encode_into_and_encode_to_slice_agree_jumbo_included() {
        for (version, len) in [
            (MspVersion::V1, 0),
            (MspVersion::V1, 16),
            (MspVersion::V1, 300),
            (MspVersion::V2, 300),
        ] {
            let frame = MspFrame {
                version,
                direction: Direction::Response,
                flag: 0,
                command: 104,
                payload: (0..len).map(|i| i as u8).collect(),
            };
            let v = frame.encode().unwrap();
            let mut buf = vec![0u8; 400];
            let n = encode_to_slice(
                MspHeader {
                    version,
                    direction: Direction::Response,
                    flag: 0,
                    command: 104,
                },
                &frame.payload,
                &mut buf,
            )
            .unwrap();
            assert_eq!(&buf[..n], &v[..]);
            let mut p = MspParser::new(MspFraming::new(512));
            let got: Vec<_> = p.feed(&v).collect();
            assert_eq!(got.len(), 1);
            assert_eq!(got[0].as_ref().unwrap(), &frame);
        }
    }

    /// The largest payload the 16-bit size fields carry, 65535 bytes, is encoded (v1 jumbo and
    /// v2) and parsed back; one byte more is refused and nothing is written. Kills `>` → `==`
    /// and `>` → `>=` in `encode_into`'s size check.
    #[test]
    fn a_payload_of_65535_bytes_is_framed_and_one_more_is_refused() {
        for version in [MspVersion::V1, MspVersion::V2] {
            let mut frame = MspFrame {
                payload: (0..65535).map(|i| (i % 251) as u8).collect(),
                ..MspFrame::request(version, 100)
            };
            let mut out = vec![0xEE];
            encode_into(&frame, &mut out).unwrap();
            assert_eq!(out[0], 0xEE);
            let mut p = MspParser::new(MspFraming::new(65535));
            let got: Vec<_> = p.feed(&out[1..]).collect();
            assert_eq!(got, [Ok(frame.clone())]);
            frame.payload.push(0);
            assert_eq!(
                encode_into(&frame, &mut out),
                Err(MspError::PayloadTooLarge { size: 65536 })
            );
            assert_eq!(out.len(), 1 + frame_len(version, 65535), "nothing appended");
        }
    }
}
