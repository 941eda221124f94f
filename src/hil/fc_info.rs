//! The emulated flight controller's identity and status replies, in Betaflight's layouts
//! (betaflight/betaflight at 301d01a, 2026-08, `src/main/msp/msp.c`: `mspCommonProcessOutCommand`
//! and `mspProcessOutCommand`; read for the layouts, nothing copied), so that third-party MSP
//! clients connect: YAMSPy's `MSPy.connect` asks MSP_API_VERSION and MSP_FC_VARIANT, then
//! MSP_FC_VERSION, MSP_BUILD_INFO, MSP_BOARD_INFO, MSP_UID, MSP_ACC_TRIM, MSP_NAME, MSP_STATUS and
//! MSP_STATUS_EX, and waits for each reply (a command without any reply hangs it).
//!
//! It identifies as Betaflight ("BTFL", API 1.49, version 2026.12.0) on a board "AVDC", target
//! "AEROVDC_HIL": its MSP_ATTITUDE, MSP_RAW_IMU and MSP_ANALOG follow Betaflight's conventions.
//! Unlike stock Betaflight it applies MSP_SET_MOTOR while armed (the thesis' firmware).

use aerovdc_flight::link::msp_messages as m;

/// MSP_API_VERSION: protocol 0, API 1.49.
pub const API_VERSION: [u8; 3] = [0, 1, 49];

/// The payload of an identity or status command, or `None` when it is not one of them.
pub fn payload(command: u16, out: &mut Vec<u8>) -> Option<()> {
    let u16le = |out: &mut Vec<u8>, v: u16| out.extend_from_slice(&v.to_le_bytes());
    let pstring = |out: &mut Vec<u8>, s: &str| {
        out.push(s.len() as u8);
        out.extend_from_slice(s.as_bytes());
    };
    match command {
        m::MSP_API_VERSION => out.extend_from_slice(&API_VERSION),
        m::MSP_FC_VARIANT => out.extend_from_slice(b"BTFL"),
        m::MSP_FC_VERSION => {
            // Year since 2000, month, patch; then the version string (API ≥ 1.47).
            out.extend_from_slice(&[26, 12, 0]);
            pstring(out, "2026.12.0");
        }
        m::MSP_BOARD_INFO => {
            out.extend_from_slice(b"AVDC");
            u16le(out, 0); // hardware revision
            out.push(0); // 0: a flight controller (no OSD chip)
            out.push(1); // capabilities: bit 0, a USB virtual COM port
            pstring(out, "AEROVDC_HIL");
            pstring(out, ""); // board name
            pstring(out, ""); // manufacturer id
            out.extend_from_slice(&[0; 32]); // signature
            out.push(254); // MCU type: given by name
            out.push(0); // configuration state
            u16le(out, 1000); // gyro sample rate (Hz): the emulator's loop
            out.extend_from_slice(&0u32.to_le_bytes()); // configuration problems
            out.extend_from_slice(&[0, 0]); // SPI, I2C device counts
        }
        m::MSP_BUILD_INFO => {
            out.extend_from_slice(b"Dec 17 2026");
            out.extend_from_slice(b"00:00:00");
            out.extend_from_slice(b"0000000");
        }
        m::MSP_NAME => out.extend_from_slice(b"aerovdc-hil"),
        m::MSP_UID => {
            for w in [0x4145_524f_u32, 0x5644_4321, 0x0000_0001] {
                out.extend_from_slice(&w.to_le_bytes());
            }
        }
        m::MSP_ACC_TRIM => out.extend_from_slice(&[0; 4]), // pitch, roll trims
        m::MSP_STATUS | m::MSP_STATUS_EX => {
            u16le(out, 1000); // PID loop time (µs)
            u16le(out, 0); // I2C errors
            u16le(out, 1 | 1 << 5); // sensors: accelerometer, gyro
            out.extend_from_slice(&[0; 4]); // flight mode flags
            out.push(0); // PID profile
            u16le(out, 0); // CPU load
            if command == m::MSP_STATUS_EX {
                out.extend_from_slice(&[4, 0]); // PID profile count, rate profile
            } else {
                u16le(out, 0); // gyro cycle time
            }
            out.push(0); // further flight mode flag bytes
            out.push(30); // arming-disable flag count
            out.extend_from_slice(&0u32.to_le_bytes()); // arming-disable flags
            out.push(0); // configuration state (reboot required)
            u16le(out, 0); // CPU temperature
            out.push(4); // rate profile count
            out.extend_from_slice(&[1, 0]); // battery profile count, current
        }
        _ => return None,
    }
    Some(())
}
