//! Links of the flight runtime (thesis Ch. 10): MSP to the flight controller, the arm MCU
//! protocol, mocap streams.
//!
//! The thesis wired the aircraft to a ground PC (§10.1): the flight controller over USB serial
//! with the MultiWii Serial Protocol (§10.2.2, §10.3.3, 340 Hz), the arm microcontroller over a
//! second serial link with a custom protocol (§10.2.3, §10.3.2, 200 Hz), and OptiTrack Motive
//! streaming poses over UDP (§10.2.1, §10.3.1, 120 Hz). This module holds the codecs of those
//! three links, in both directions, so that the flight loop can talk to hardware and the
//! hardware-in-the-loop emulator can stand in for it.
//!
//! | file | what |
//! |---|---|
//! | [`crc`] | XOR, CRC-8/DVB-S2, CRC-16/CCITT-FALSE, CRC-32 |
//! | [`wire`] | bounds-checked little-endian reading |
//! | [`stream`] | the resynchronising frame scanner shared by the serial protocols, with reject counters |
//! | [`msp`] | MSP v1/v2 framing |
//! | [`msp_messages`] | typed MSP messages: RAW_IMU, ATTITUDE, ANALOG, MOTOR, SET_MOTOR |
//! | [`arm`] | the arm MCU framing |
//! | [`arm_messages`] | typed arm messages: joint commands, encoder counts, heartbeat, fault |
//! | [`joint_encoder`] | encoder counts ↔ joint angle |
//! | [`natnet`] | NatNet frame-of-data packets, bitstreams 3.0–4.4 (rigid bodies) |
//! | [`natnet_command`] | NatNet's command channel: NAT_CONNECT/SERVERINFO, data descriptions (names) |
//! | [`udp`] | `SO_REUSEADDR` and `IP_MULTICAST_IF` for NatNet's multicast |
//! | [`simple_pose`] | the project's own one-pose UDP datagram, "AVP1" |
//! | [`mocap_axes`] | Y-up → Z-up, quaternion → ZYX Euler |
//! | [`serial`] | opening a serial port and the [`serial::Link`] that reads and writes frames |
//!
//! `docs/links.md` has every byte layout, the firmware notes and how to set up a real link.
//! No decoder panics or allocates in proportion to a length field it has not checked: every
//! input either decodes or returns an error, and the stream parsers count what they drop.

pub mod arm;
pub mod arm_messages;
pub mod crc;
pub mod joint_encoder;
pub mod mocap_axes;
pub mod msp;
pub mod msp_messages;
pub mod natnet;
pub mod natnet_command;
pub mod serial;
pub mod simple_pose;
pub mod stream;
pub mod udp;
pub mod wire;

pub use arm::{ArmError, ArmFrame, ArmFraming, ArmParser};
pub use arm_messages::{
    ArmFault, ArmMessage, ArmMessageError, EncoderCounts, FaultCode, Heartbeat, JointCommand,
    JointMode,
};
pub use joint_encoder::{JointEncoder, JointEncoderError};
pub use mocap_axes::{
    quat_to_euler_zyx, y_up_to_z_up_position, y_up_to_z_up_quat, z_up_to_y_up_position,
    z_up_to_y_up_quat,
};
pub use msp::{
    encode_to_slice, frame_len, Direction, MspError, MspFrame, MspFraming, MspHeader, MspParser,
    MspVersion,
};
pub use msp_messages::{Analog, Attitude, Motor, MspMessage, MspMessageError, RawImu, SetMotor};
pub use natnet::{NatNetError, NatNetFrame, NatNetVersion, RigidBody};
pub use serial::{open_serial, Link, LinkError};
pub use simple_pose::{SimplePose, SimplePoseError};
pub use stream::{Framing, RejectKind, Scan, StreamParser, StreamStats};
