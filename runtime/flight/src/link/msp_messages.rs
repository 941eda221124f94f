//! Typed MSP messages of the flight-controller link (thesis §10.2.2, §10.3.3): the IMU and
//! attitude the ground PC reads, the battery telemetry, and the motor PWM it writes.
//!
//! Payload layouts, all little-endian (the MultiWii/Betaflight definitions):
//!
//! | command | id | direction | payload |
//! |---|---|---|---|
//! | MSP_RAW_IMU | 102 | response | `i16 acc[3], i16 gyro[3], i16 mag[3]` (18 bytes, raw sensor units) |
//! | MSP_MOTOR | 104 | response | `u16 motor[k]`, k ≤ 8 (Betaflight and MultiWii send 8), PWM µs |
//! | MSP_ATTITUDE | 108 | response | `i16 roll` (0.1°), `i16 pitch` (0.1°), `i16 yaw` (1°) (6 bytes) |
//! | MSP_ANALOG | 110 | response | `u8 vbat` (0.1 V), `u16 mAh drawn`, `u16 rssi` (0–1023), `i16 amperage` (0.01 A) (7 bytes); newer firmware appends `u16 vbat` (0.01 V) (9 bytes) |
//! | MSP_SET_MOTOR | 214 | request | `u16 motor[8]`, PWM µs (16 bytes); the response is empty |
//!
//! The telemetry requests carry no payload ([`MspFrame::request`]). Decoders accept trailing
//! bytes (firmware appends fields in newer versions) and fail with [`MspMessageError::Short`]
//! when a payload is shorter than the layout. `MSP_RAW_IMU` units depend on the firmware and
//! the sensor (Betaflight: acc in 1/512 g after its alignment, gyro in its internal scale);
//! scale them where the sensor is known.
//!
//! See [`super::msp`] for which firmware applies `MSP_SET_MOTOR` in flight.

use super::msp::{Direction, MspFrame, MspVersion};
use super::wire::Reader;

/// Identity messages a client such as a configurator or YAMSPy asks first (Betaflight
/// `src/main/msp/msp_protocol.h`, API 1.49, betaflight/betaflight at 301d01a, 2026-08): their
/// payloads are written by the emulated flight controller (`src/hil/fc_info.rs`).
pub const MSP_API_VERSION: u16 = 1;
pub const MSP_FC_VARIANT: u16 = 2;
pub const MSP_FC_VERSION: u16 = 3;
pub const MSP_BOARD_INFO: u16 = 4;
pub const MSP_BUILD_INFO: u16 = 5;
pub const MSP_NAME: u16 = 10;
pub const MSP_STATUS: u16 = 101;
pub const MSP_STATUS_EX: u16 = 150;
pub const MSP_UID: u16 = 160;
pub const MSP_ACC_TRIM: u16 = 240;

pub const MSP_RAW_IMU: u16 = 102;
pub const MSP_MOTOR: u16 = 104;
pub const MSP_ATTITUDE: u16 = 108;
pub const MSP_ANALOG: u16 = 110;
pub const MSP_SET_MOTOR: u16 = 214;

/// Motor outputs of MSP_MOTOR and MSP_SET_MOTOR.
pub const MAX_MOTORS: usize = 8;

/// Errors of typed MSP decoding.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MspMessageError {
    #[error("MSP command {command}: payload of {got} bytes, the layout needs {need}")]
    Short {
        command: u16,
        need: usize,
        got: usize,
    },
    #[error("expected MSP command {expected}, the frame carries {got}")]
    WrongCommand { expected: u16, got: u16 },
    #[error("the flight controller answered MSP command {command} with an error frame ('!')")]
    ErrorReply { command: u16 },
}

/// A typed MSP message: its command id and payload codec.
pub trait MspMessage: Sized {
    const COMMAND: u16;

    /// Decodes a payload.
    fn decode(payload: &[u8]) -> Result<Self, MspMessageError>;

    /// Appends the payload to `out`.
    fn encode_payload(&self, out: &mut Vec<u8>);

    /// The payload bytes.
    fn payload(&self) -> Vec<u8> {
        let mut out = Vec::new();
        self.encode_payload(&mut out);
        out
    }

    /// The message as a frame (flag 0).
    fn to_frame(&self, version: MspVersion, direction: Direction) -> MspFrame {
        MspFrame {
            version,
            direction,
            flag: 0,
            command: Self::COMMAND,
            payload: self.payload(),
        }
    }

    /// Decodes a frame, checking its command and that it is not an error reply.
    fn from_frame(frame: &MspFrame) -> Result<Self, MspMessageError> {
        if frame.command != Self::COMMAND {
            return Err(MspMessageError::WrongCommand {
                expected: Self::COMMAND,
                got: frame.command,
            });
        }
        if frame.direction == Direction::Error {
            return Err(MspMessageError::ErrorReply {
                command: frame.command,
            });
        }
        Self::decode(&frame.payload)
    }
}

fn short(command: u16, need: usize, got: usize) -> MspMessageError {
    MspMessageError::Short { command, need, got }
}

fn read_i16x3(r: &mut Reader) -> Option<[i16; 3]> {
    Some([r.i16()?, r.i16()?, r.i16()?])
}

/// MSP_RAW_IMU (102): raw accelerometer, gyroscope and magnetometer readings.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RawImu {
    pub acc: [i16; 3],
    pub gyro: [i16; 3],
    pub mag: [i16; 3],
}

impl MspMessage for RawImu {
    const COMMAND: u16 = MSP_RAW_IMU;

    fn decode(payload: &[u8]) -> Result<Self, MspMessageError> {
        let mut r = Reader::new(payload);
        let mut read = || {
            Some((
                read_i16x3(&mut r)?,
                read_i16x3(&mut r)?,
                read_i16x3(&mut r)?,
            ))
        };
        let (acc, gyro, mag) = read().ok_or(short(Self::COMMAND, 18, payload.len()))?;
        Ok(RawImu { acc, gyro, mag })
    }

    fn encode_payload(&self, out: &mut Vec<u8>) {
        for v in self.acc.iter().chain(&self.gyro).chain(&self.mag) {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// MSP_ATTITUDE (108): the flight controller's attitude estimate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Attitude {
    /// Roll in tenths of a degree.
    pub roll_decideg: i16,
    /// Pitch in tenths of a degree.
    pub pitch_decideg: i16,
    /// Yaw (heading) in whole degrees.
    pub yaw_deg: i16,
}

impl Attitude {
    /// `[roll, pitch, yaw]` in radians, as sent (the firmware's sign conventions; Betaflight's
    /// heading is 0..360° clockwise from north, so compare with mocap yaw only after
    /// aligning frames).
    pub fn radians(&self) -> [f64; 3] {
        let deg = std::f64::consts::PI / 180.0;
        [
            f64::from(self.roll_decideg) * 0.1 * deg,
            f64::from(self.pitch_decideg) * 0.1 * deg,
            f64::from(self.yaw_deg) * deg,
        ]
    }
}

impl MspMessage for Attitude {
    const COMMAND: u16 = MSP_ATTITUDE;

    fn decode(payload: &[u8]) -> Result<Self, MspMessageError> {
        let [roll_decideg, pitch_decideg, yaw_deg] =
            read_i16x3(&mut Reader::new(payload)).ok_or(short(Self::COMMAND, 6, payload.len()))?;
        Ok(Attitude {
            roll_decideg,
            pitch_decideg,
            yaw_deg,
        })
    }

    fn encode_payload(&self, out: &mut Vec<u8>) {
        for v in [self.roll_decideg, self.pitch_decideg, self.yaw_deg] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// MSP_ANALOG (110): battery voltage, consumption, RSSI and current.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Analog {
    /// Battery voltage in 0.1 V (saturates at 25.5 V, just above a full 6S pack's 25.2 V).
    pub vbat_decivolt: u8,
    pub mah_drawn: u16,
    /// RSSI, 0–1023.
    pub rssi: u16,
    /// Current in 0.01 A.
    pub amperage_centiamp: i16,
    /// Battery voltage in 0.01 V, sent by newer firmware (Betaflight ≥ 4.0).
    pub vbat_centivolt: Option<u16>,
}

impl Analog {
    /// Battery voltage in volts, from the finer field when present.
    pub fn vbat_volts(&self) -> f64 {
        match self.vbat_centivolt {
            Some(cv) => f64::from(cv) * 0.01,
            None => f64::from(self.vbat_decivolt) * 0.1,
        }
    }

    /// Current in amperes.
    pub fn current_amps(&self) -> f64 {
        f64::from(self.amperage_centiamp) * 0.01
    }
}

impl MspMessage for Analog {
    const COMMAND: u16 = MSP_ANALOG;

    fn decode(payload: &[u8]) -> Result<Self, MspMessageError> {
        let mut r = Reader::new(payload);
        let mut read = || Some((r.u8()?, r.u16()?, r.u16()?, r.i16()?));
        let (vbat_decivolt, mah_drawn, rssi, amperage_centiamp) =
            read().ok_or(short(Self::COMMAND, 7, payload.len()))?;
        Ok(Analog {
            vbat_decivolt,
            mah_drawn,
            rssi,
            amperage_centiamp,
            vbat_centivolt: r.u16(),
        })
    }

    fn encode_payload(&self, out: &mut Vec<u8>) {
        out.push(self.vbat_decivolt);
        out.extend_from_slice(&self.mah_drawn.to_le_bytes());
        out.extend_from_slice(&self.rssi.to_le_bytes());
        out.extend_from_slice(&self.amperage_centiamp.to_le_bytes());
        if let Some(cv) = self.vbat_centivolt {
            out.extend_from_slice(&cv.to_le_bytes());
        }
    }
}

/// MSP_MOTOR (104): the motor outputs the flight controller is driving (PWM µs), up to 8.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Motor {
    pub pwm: Vec<u16>,
}

impl MspMessage for Motor {
    const COMMAND: u16 = MSP_MOTOR;

    /// Reads `min(len / 2, 8)` values; a trailing odd byte is ignored like any trailing field.
    fn decode(payload: &[u8]) -> Result<Self, MspMessageError> {
        let pwm = payload
            .chunks_exact(2)
            .take(MAX_MOTORS)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        Ok(Motor { pwm })
    }

    /// Writes at most 8 values.
    fn encode_payload(&self, out: &mut Vec<u8>) {
        for v in self.pwm.iter().take(MAX_MOTORS) {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// MSP_SET_MOTOR (214): eight motor PWM values in µs (1000 idle … 2000 full on most ESCs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SetMotor {
    pub pwm: [u16; MAX_MOTORS],
}

impl SetMotor {
    /// The 16 payload bytes, without allocating (the flight loop's per-cycle path).
    pub fn payload_bytes(&self) -> [u8; 2 * MAX_MOTORS] {
        let mut out = [0u8; 2 * MAX_MOTORS];
        for (c, v) in out.chunks_exact_mut(2).zip(self.pwm) {
            c.copy_from_slice(&v.to_le_bytes());
        }
        out
    }
}

impl MspMessage for SetMotor {
    const COMMAND: u16 = MSP_SET_MOTOR;

    fn decode(payload: &[u8]) -> Result<Self, MspMessageError> {
        let mut r = Reader::new(payload);
        let mut pwm = [0u16; MAX_MOTORS];
        for v in &mut pwm {
            *v = r.u16().ok_or(short(Self::COMMAND, 16, payload.len()))?;
        }
        Ok(SetMotor { pwm })
    }

    fn encode_payload(&self, out: &mut Vec<u8>) {
        for v in self.pwm {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
}
