//! Typed messages of the arm-MCU link (thesis §10.2.3, §10.3.2), carried in [`ArmFrame`]s.
//!
//! | type | message | direction | payload (little-endian) | length |
//! |---|---|---|---|---|
//! | 0x01 | [`JointCommand`] | PC → MCU | `u16 seq, u8 n, f32 value[n], u8 mode` | 4 + 4n |
//! | 0x02 | [`EncoderCounts`] | MCU → PC | `u16 seq, u32 timestamp_us, u8 n, i32 counts[n]` | 7 + 4n |
//! | 0x03 | [`Heartbeat`] | both | `u16 seq, u8 flags` | 3 |
//! | 0x04 | [`ArmFault`] | MCU → PC | `u8 code, u16 detail` | 3 |
//!
//! - `n` ≤ [`MAX_JOINTS`]; the length must match `n` exactly (it is this project's protocol, so
//!   decoders are strict).
//! - `mode` ([`JointMode`]): 0 disabled (drivers off), 1 torque in N·m at the joint, 2 position
//!   in rad. The thesis' VDC sends joint torques (§10.3.2: "joint actuation commands"); the MCU
//!   turns them into the Pololu drivers' commands (§10.2.3).
//! - `seq` counts up by one per message of that type and wraps, so the receiver can count drops.
//! - `timestamp_us` is the MCU's microsecond clock when the counts were latched (wraps after
//!   71.6 min); it lets the PC differentiate encoder counts with the MCU's own dt (§10.3.2).
//! - Heartbeat `flags`: bit 0 drivers enabled, bit 1 the MCU's command timeout has tripped.
//! - Command values must be finite: encoding and decoding refuse NaN and ±∞.
//!
//! Command timeout: the MCU firmware should disable the motor drivers when no valid
//! `JointCommand` arrives for 100 ms (20 periods at 200 Hz), as the flight controller cuts the
//! motors in §10.4, and report [`FaultCode::CommandTimeout`].

use super::arm::{ArmFrame, Payload};
use super::wire::Reader;

pub const TYPE_JOINT_COMMAND: u8 = 0x01;
pub const TYPE_ENCODER_COUNTS: u8 = 0x02;
pub const TYPE_HEARTBEAT: u8 = 0x03;
pub const TYPE_FAULT: u8 = 0x04;

/// Most joints one message carries (the thesis arm has 3).
pub const MAX_JOINTS: usize = 16;

/// Heartbeat flag: motor drivers enabled.
pub const HEARTBEAT_DRIVERS_ENABLED: u8 = 0x01;
/// Heartbeat flag: the MCU's command timeout has tripped.
pub const HEARTBEAT_TIMEOUT_TRIPPED: u8 = 0x02;

/// Errors of typed arm-message encoding and decoding.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArmMessageError {
    #[error("arm message type 0x{msg_type:02x} is unknown")]
    UnknownType { msg_type: u8 },
    #[error("arm message type 0x{msg_type:02x}: payload of {got} bytes, the layout needs {need}")]
    BadLength {
        msg_type: u8,
        need: usize,
        got: usize,
    },
    #[error("arm message carries {n} joints; at most {MAX_JOINTS} are allowed")]
    TooManyJoints { n: usize },
    #[error("arm joint command mode {mode} is unknown (0 disabled, 1 torque, 2 position)")]
    UnknownMode { mode: u8 },
    #[error("arm joint command value {index} is not finite")]
    NonFinite { index: usize },
}

/// What a [`JointCommand`]'s values mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointMode {
    /// Drivers off; values ignored.
    Disabled,
    /// Joint torque, N·m.
    Torque,
    /// Joint position, rad.
    Position,
}

impl JointMode {
    pub fn byte(self) -> u8 {
        match self {
            JointMode::Disabled => 0,
            JointMode::Torque => 1,
            JointMode::Position => 2,
        }
    }

    pub fn from_byte(mode: u8) -> Result<Self, ArmMessageError> {
        match mode {
            0 => Ok(JointMode::Disabled),
            1 => Ok(JointMode::Torque),
            2 => Ok(JointMode::Position),
            _ => Err(ArmMessageError::UnknownMode { mode }),
        }
    }
}

/// PC → MCU: one command per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCommand {
    pub seq: u16,
    pub mode: JointMode,
    pub values: Vec<f32>,
}

/// MCU → PC: the encoder counts of every joint, latched at `timestamp_us`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EncoderCounts {
    pub seq: u16,
    pub timestamp_us: u32,
    pub counts: Vec<i32>,
}

/// Either way: liveness and status flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Heartbeat {
    pub seq: u16,
    pub flags: u8,
}

/// What went wrong on the MCU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultCode {
    /// No valid command for the timeout; drivers disabled.
    CommandTimeout,
    /// The MCU received a frame with a bad CRC (detail: how many so far).
    BadFrame,
    /// A motor driver reported a fault (detail: joint index).
    DriverFault,
    /// An encoder fault, e.g. an impossible quadrature transition (detail: joint index).
    EncoderFault,
    /// A code this side does not know.
    Other(u8),
}

impl FaultCode {
    pub fn byte(self) -> u8 {
        match self {
            FaultCode::CommandTimeout => 1,
            FaultCode::BadFrame => 2,
            FaultCode::DriverFault => 3,
            FaultCode::EncoderFault => 4,
            FaultCode::Other(code) => code,
        }
    }

    pub fn from_byte(code: u8) -> Self {
        match code {
            1 => FaultCode::CommandTimeout,
            2 => FaultCode::BadFrame,
            3 => FaultCode::DriverFault,
            4 => FaultCode::EncoderFault,
            other => FaultCode::Other(other),
        }
    }
}

/// MCU → PC: a fault report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArmFault {
    pub code: FaultCode,
    pub detail: u16,
}

/// Any arm-link message.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmMessage {
    JointCommand(JointCommand),
    EncoderCounts(EncoderCounts),
    Heartbeat(Heartbeat),
    Fault(ArmFault),
}

impl ArmMessage {
    /// The message type byte.
    pub fn msg_type(&self) -> u8 {
        match self {
            ArmMessage::JointCommand(_) => TYPE_JOINT_COMMAND,
            ArmMessage::EncoderCounts(_) => TYPE_ENCODER_COUNTS,
            ArmMessage::Heartbeat(_) => TYPE_HEARTBEAT,
            ArmMessage::Fault(_) => TYPE_FAULT,
        }
    }

    /// The message as a frame.
    pub fn to_frame(&self) -> Result<ArmFrame, ArmMessageError> {
        match self {
            ArmMessage::JointCommand(c) => joint_command_frame(c.seq, c.mode, &c.values),
            ArmMessage::EncoderCounts(e) => {
                let n = joint_count(e.counts.len())?;
                let mut p = Payload::new();
                put(&mut p, &e.seq.to_le_bytes());
                put(&mut p, &e.timestamp_us.to_le_bytes());
                put(&mut p, &[n]);
                for c in &e.counts {
                    put(&mut p, &c.to_le_bytes());
                }
                Ok(frame(TYPE_ENCODER_COUNTS, p))
            }
            ArmMessage::Heartbeat(h) => {
                let mut p = Payload::new();
                put(&mut p, &h.seq.to_le_bytes());
                put(&mut p, &[h.flags]);
                Ok(frame(TYPE_HEARTBEAT, p))
            }
            ArmMessage::Fault(f) => {
                let mut p = Payload::new();
                put(&mut p, &[f.code.byte()]);
                put(&mut p, &f.detail.to_le_bytes());
                Ok(frame(TYPE_FAULT, p))
            }
        }
    }

    /// Decodes a frame. The payload length must match the layout exactly.
    pub fn from_frame(frame: &ArmFrame) -> Result<Self, ArmMessageError> {
        let p = &frame.payload;
        let t = frame.msg_type;
        let mut r = Reader::new(p);
        let message = match t {
            TYPE_JOINT_COMMAND => {
                let n = joints_at(t, p, 2, 4)?;
                let need = 4 + 4 * n;
                check_length(t, need, p.len())?;
                let mut read = || {
                    let seq = r.u16()?;
                    r.u8()?;
                    let values: Option<Vec<f32>> = (0..n).map(|_| r.f32()).collect();
                    Some((seq, values?, r.u8()?))
                };
                let (seq, values, mode) = read().ok_or(bad_length(t, need, p.len()))?;
                if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                    return Err(ArmMessageError::NonFinite { index });
                }
                let mode = JointMode::from_byte(mode)?;
                ArmMessage::JointCommand(JointCommand { seq, mode, values })
            }
            TYPE_ENCODER_COUNTS => {
                let n = joints_at(t, p, 6, 7)?;
                let need = 7 + 4 * n;
                check_length(t, need, p.len())?;
                let mut read = || {
                    let seq = r.u16()?;
                    let timestamp_us = r.u32()?;
                    r.u8()?;
                    let counts: Option<Vec<i32>> = (0..n).map(|_| r.i32()).collect();
                    Some((seq, timestamp_us, counts?))
                };
                let (seq, timestamp_us, counts) = read().ok_or(bad_length(t, need, p.len()))?;
                ArmMessage::EncoderCounts(EncoderCounts {
                    seq,
                    timestamp_us,
                    counts,
                })
            }
            TYPE_HEARTBEAT => {
                check_length(t, 3, p.len())?;
                let mut read = || Some((r.u16()?, r.u8()?));
                let (seq, flags) = read().ok_or(bad_length(t, 3, p.len()))?;
                ArmMessage::Heartbeat(Heartbeat { seq, flags })
            }
            TYPE_FAULT => {
                check_length(t, 3, p.len())?;
                let mut read = || Some((r.u8()?, r.u16()?));
                let (code, detail) = read().ok_or(bad_length(t, 3, p.len()))?;
                let code = FaultCode::from_byte(code);
                ArmMessage::Fault(ArmFault { code, detail })
            }
            _ => return Err(ArmMessageError::UnknownType { msg_type: t }),
        };
        Ok(message)
    }
}

/// The frame of a joint command, without allocation (the arm thread's path).
pub fn joint_command_frame(
    seq: u16,
    mode: JointMode,
    values: &[f32],
) -> Result<ArmFrame, ArmMessageError> {
    let n = joint_count(values.len())?;
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(ArmMessageError::NonFinite { index });
    }
    let mut p = Payload::new();
    put(&mut p, &seq.to_le_bytes());
    put(&mut p, &[n]);
    for v in values {
        put(&mut p, &v.to_le_bytes());
    }
    put(&mut p, &[mode.byte()]);
    Ok(frame(TYPE_JOINT_COMMAND, p))
}

/// The encoder counts of a frame into `counts`, without allocation (the arm thread's path):
/// `(seq, timestamp_us, n)`. The same checks as [`ArmMessage::from_frame`].
pub fn decode_encoder_counts(
    frame: &ArmFrame,
    counts: &mut [i32; MAX_JOINTS],
) -> Result<(u16, u32, usize), ArmMessageError> {
    let (p, t) = (&frame.payload[..], frame.msg_type);
    if t != TYPE_ENCODER_COUNTS {
        return Err(ArmMessageError::UnknownType { msg_type: t });
    }
    let n = joints_at(t, p, 6, 7)?;
    let need = 7 + 4 * n;
    check_length(t, need, p.len())?;
    let mut r = Reader::new(p);
    let mut read = || {
        let seq = r.u16()?;
        let ts = r.u32()?;
        r.u8()?;
        for c in counts.iter_mut().take(n) {
            *c = r.i32()?;
        }
        Some((seq, ts))
    };
    let (seq, ts) = read().ok_or(bad_length(t, need, p.len()))?;
    Ok((seq, ts, n))
}

fn frame(msg_type: u8, payload: Payload) -> ArmFrame {
    ArmFrame { msg_type, payload }
}

/// Appends to a payload whose layout is known to fit (at most 7 + 4·MAX_JOINTS bytes).
fn put(p: &mut Payload, b: &[u8]) {
    let fits = p.extend_from_slice(b);
    debug_assert!(fits.is_ok(), "layouts are at most 71 bytes");
}

/// The joint count `n` at `offset` of a payload whose fixed part is `fixed` bytes long.
fn joints_at(
    msg_type: u8,
    p: &[u8],
    offset: usize,
    fixed: usize,
) -> Result<usize, ArmMessageError> {
    let n = usize::from(*p.get(offset).ok_or(bad_length(msg_type, fixed, p.len()))?);
    check_joints(n)?;
    Ok(n)
}

fn bad_length(msg_type: u8, need: usize, got: usize) -> ArmMessageError {
    ArmMessageError::BadLength {
        msg_type,
        need,
        got,
    }
}

fn check_length(msg_type: u8, need: usize, got: usize) -> Result<(), ArmMessageError> {
    if need == got {
        Ok(())
    } else {
        Err(bad_length(msg_type, need, got))
    }
}

fn check_joints(n: usize) -> Result<(), ArmMessageError> {
    if n <= MAX_JOINTS {
        Ok(())
    } else {
        Err(ArmMessageError::TooManyJoints { n })
    }
}

fn joint_count(n: usize) -> Result<u8, ArmMessageError> {
    check_joints(n)?;
    Ok(n as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts_frame(seq: u16, timestamp_us: u32, counts: &[i32]) -> ArmFrame {
        ArmMessage::EncoderCounts(EncoderCounts {
            seq,
            timestamp_us,
            counts: counts.to_vec(),
        })
        .to_frame()
        .unwrap()
    }

    /// Each message reports the type byte of the table in the module doc, the one its frame
    /// carries.
    #[test]
    fn msg_type_is_the_type_byte_of_its_frame() {
        let messages = [
            ArmMessage::JointCommand(JointCommand {
                seq: 1,
                mode: JointMode::Torque,
                values: vec![0.5],
            }),
            ArmMessage::EncoderCounts(EncoderCounts {
                seq: 2,
                timestamp_us: 3,
                counts: vec![4],
            }),
            ArmMessage::Heartbeat(Heartbeat { seq: 5, flags: 1 }),
            ArmMessage::Fault(ArmFault {
                code: FaultCode::DriverFault,
                detail: 2,
            }),
        ];
        for (m, t) in messages.iter().zip([0x01, 0x02, 0x03, 0x04]) {
            assert_eq!(m.msg_type(), t, "{m:?}");
            assert_eq!(m.to_frame().unwrap().msg_type, t, "{m:?}");
        }
    }

    /// The allocation-free decoder of the arm thread returns what [`ArmMessage::from_frame`]
    /// decodes: `(seq, timestamp_us, n)` and the first n counts, from 0 to [`MAX_JOINTS`]
    /// joints, and leaves the other slots alone.
    #[test]
    fn decode_encoder_counts_agrees_with_from_frame() {
        let all: Vec<i32> = (0..MAX_JOINTS as i32)
            .map(|i| (i - 7) * 1_000_003)
            .collect();
        for (seq, ts, n) in [
            (0xBEEF, 0x0102_0304, 3),
            (1, u32::MAX, 0),
            (0, 7, MAX_JOINTS),
        ] {
            let f = counts_frame(seq, ts, &all[..n]);
            let mut counts = [i32::MIN; MAX_JOINTS];
            assert_eq!(decode_encoder_counts(&f, &mut counts), Ok((seq, ts, n)));
            assert_eq!(&counts[..n], &all[..n]);
            assert!(counts[n..].iter().all(|&c| c == i32::MIN));
            let ArmMessage::EncoderCounts(e) = ArmMessage::from_frame(&f).unwrap() else {
                panic!("not encoder counts")
            };
            assert_eq!(
                (e.seq, e.timestamp_us, &e.counts[..]),
                (seq, ts, &counts[..n])
            );
        }
    }

    /// The same refusals as [`ArmMessage::from_frame`]: another type, a payload one byte short
    /// or long, a missing count byte, more than [`MAX_JOINTS`] joints.
    #[test]
    fn decode_encoder_counts_refuses_what_from_frame_refuses() {
        let mut counts = [0; MAX_JOINTS];
        let good = counts_frame(9, 10, &[1, 2]);
        let with = |msg_type: u8, bytes: &[u8]| ArmFrame {
            msg_type,
            payload: Payload::try_from(bytes).unwrap(),
        };
        let cases = [
            with(TYPE_HEARTBEAT, &good.payload),
            with(TYPE_ENCODER_COUNTS, &good.payload[..good.payload.len() - 1]),
            with(TYPE_ENCODER_COUNTS, &[&good.payload[..], &[0]].concat()),
            with(TYPE_ENCODER_COUNTS, &good.payload[..6]),
            with(
                TYPE_ENCODER_COUNTS,
                &[
                    &[0; 6][..],
                    &[MAX_JOINTS as u8 + 1],
                    &[0; 4 * (MAX_JOINTS + 1)],
                ]
                .concat(),
            ),
        ];
        let expected = [
            ArmMessageError::UnknownType {
                msg_type: TYPE_HEARTBEAT,
            },
            bad_length(TYPE_ENCODER_COUNTS, 15, 14),
            bad_length(TYPE_ENCODER_COUNTS, 15, 16),
            bad_length(TYPE_ENCODER_COUNTS, 7, 6),
            ArmMessageError::TooManyJoints { n: MAX_JOINTS + 1 },
        ];
        for (f, e) in cases.iter().zip(expected) {
            assert_eq!(decode_encoder_counts(f, &mut counts), Err(e.clone()));
            if f.msg_type == TYPE_ENCODER_COUNTS {
                assert_eq!(ArmMessage::from_frame(f), Err(e));
            }
        }
        assert_eq!(counts, [0; MAX_JOINTS], "a refused frame writes no count");
    }
}
