//! The links of the flight runtime (thesis Ch. 10): checksums against their published check
//! values, frames against byte vectors written by hand from the layouts in `docs/links.md`,
//! encode → decode round trips of every message, resynchronisation, every single-bit corruption,
//! a million seeded random inputs, and a serial link over a real pty pair.

use aerovdc_flight::link::arm::{ArmFrame, ArmFraming, ArmParser};
use aerovdc_flight::link::arm_messages::{
    ArmFault, ArmMessage, ArmMessageError, EncoderCounts, FaultCode, Heartbeat, JointCommand,
    JointMode, MAX_JOINTS,
};
use aerovdc_flight::link::crc::{crc16_ccitt_false, crc32, crc8_dvb_s2, xor8};
use aerovdc_flight::link::joint_encoder::{JointEncoder, THESIS_COUNTS_PER_REV};
use aerovdc_flight::link::mocap_axes::{
    quat_to_euler_zyx, y_up_to_z_up_position, y_up_to_z_up_quat,
};
use aerovdc_flight::link::msp::{Direction, MspError, MspFrame, MspFraming, MspParser, MspVersion};
use aerovdc_flight::link::msp_messages::{
    Analog, Attitude, Motor, MspMessage, MspMessageError, RawImu, SetMotor, MSP_ATTITUDE,
};
use aerovdc_flight::link::natnet::{self, NatNetError, NatNetFrame, NatNetVersion, RigidBody};
use aerovdc_flight::link::natnet_command;
use aerovdc_flight::link::serial::{open_serial, Link};
use aerovdc_flight::link::simple_pose::{SimplePose, SimplePoseError, LEN as POSE_LEN};
use aerovdc_flight::link::stream::{Framing, StreamParser, StreamStats};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

// ---------------------------------------------------------------------------------------------
// Helpers

fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).unwrap())
        .collect()
}

/// Feeds `bytes` and returns the frames and errors, in order.
fn run<P: Framing>(parser: &mut StreamParser<P>, bytes: &[u8]) -> Vec<Result<P::Frame, P::Error>> {
    parser.feed(bytes).collect()
}

fn frames<P: Framing>(parser: &mut StreamParser<P>, bytes: &[u8]) -> Vec<P::Frame> {
    run(parser, bytes)
        .into_iter()
        .filter_map(Result::ok)
        .collect()
}

/// The accounting invariant of every stream parser.
fn assert_balanced<P: Framing>(parser: &StreamParser<P>) {
    let s = parser.stats();
    assert_eq!(
        s.bytes_received,
        s.bytes_in_frames + s.bytes_discarded + parser.buffered() as u64,
        "{s:?}"
    );
}

fn msp_v1(direction: Direction, command: u16, payload: &[u8]) -> MspFrame {
    MspFrame {
        version: MspVersion::V1,
        direction,
        flag: 0,
        command,
        payload: payload.to_vec(),
    }
}

// ---------------------------------------------------------------------------------------------
// Checksums: catalogue check values (the CRC of the ASCII string "123456789")

#[test]
fn checksums_match_their_catalogue_check_values() {
    assert_eq!(xor8(b"123456789"), 0x31);
    assert_eq!(crc8_dvb_s2(b"123456789"), 0xBC);
    assert_eq!(crc16_ccitt_false(b"123456789"), 0x29B1);
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    // From the definition: with init 0, one set bit shifted through 8 times leaves the polynomial.
    assert_eq!(crc8_dvb_s2(&[0x01]), 0xD5);
    assert_eq!(crc8_dvb_s2(&[0x00]), 0x00);
    assert_eq!(crc8_dvb_s2(&[]), 0x00);
    assert_eq!(crc16_ccitt_false(&[]), 0xFFFF);
}

// ---------------------------------------------------------------------------------------------
// MSP: hand-written vectors

#[test]
fn msp_v1_attitude_request_matches_the_spec_bytes() {
    let frame = MspFrame::request(MspVersion::V1, MSP_ATTITUDE);
    assert_eq!(frame.encode().unwrap(), hex("24 4D 3C 00 6C 6C"));
    let mut p = MspParser::default();
    assert_eq!(frames(&mut p, &hex("24 4D 3C 00 6C 6C")), vec![frame]);
}

#[test]
fn msp_v1_attitude_response_vector() {
    // roll −1.5° = −15 (F1 FF), pitch 2.0° = 20 (14 00), yaw 359° (67 01);
    // XOR = 06^6C^F1^FF^14^00^67^01 = 0x16.
    let bytes = hex("24 4D 3E 06 6C F1 FF 14 00 67 01 16");
    let att = Attitude {
        roll_decideg: -15,
        pitch_decideg: 20,
        yaw_deg: 359,
    };
    let frame = att.to_frame(MspVersion::V1, Direction::Response);
    assert_eq!(frame.encode().unwrap(), bytes);
    let mut p = MspParser::default();
    let got = frames(&mut p, &bytes);
    assert_eq!(Attitude::from_frame(&got[0]).unwrap(), att);
    let [r, pi, y] = att.radians();
    assert!((r + 1.5f64.to_radians()).abs() < 1e-12);
    assert!((pi - 2.0f64.to_radians()).abs() < 1e-12);
    assert!((y - 359.0f64.to_radians()).abs() < 1e-12);
}

#[test]
fn msp_v1_set_motor_vector() {
    // 16 payload bytes of E8 03 (1000 µs): the pairs cancel in the XOR, leaving 0x10 ^ 0xD6.
    let mut bytes = hex("24 4D 3C 10 D6");
    for _ in 0..8 {
        bytes.extend(hex("E8 03"));
    }
    bytes.push(0xC6);
    let cmd = SetMotor { pwm: [1000; 8] };
    let frame = cmd.to_frame(MspVersion::V1, Direction::Request);
    assert_eq!(frame.encode().unwrap(), bytes);
}

#[test]
fn msp_v2_vectors() {
    // CRC-8/DVB-S2 over 00 6C 00 00 00 (flag, cmd, size) is 0xD8.
    let bytes = hex("24 58 3C 00 6C 00 00 00 D8");
    let frame = MspFrame::request(MspVersion::V2, MSP_ATTITUDE);
    assert_eq!(frame.encode().unwrap(), bytes);
    let mut p = MspParser::default();
    assert_eq!(frames(&mut p, &bytes), vec![frame]);

    let mut bytes = hex("24 58 3C 00 D6 00 10 00");
    for _ in 0..8 {
        bytes.extend(hex("DC 05"));
    }
    bytes.push(0x3A);
    let frame = SetMotor { pwm: [1500; 8] }.to_frame(MspVersion::V2, Direction::Request);
    assert_eq!(frame.encode().unwrap(), bytes);
    assert_eq!(frames(&mut p, &bytes), vec![frame]);
}

#[test]
fn msp_v1_jumbo_frame() {
    // 300 bytes: size byte 255, cmd, then 300 = 2C 01; XOR over FF 01 2C 01 and zeros = 0xD3.
    let frame = msp_v1(Direction::Response, 1, &[0; 300]);
    let bytes = frame.encode().unwrap();
    assert_eq!(bytes[..7], hex("24 4D 3E FF 01 2C 01")[..]);
    assert_eq!(bytes.len(), 7 + 300 + 1);
    assert_eq!(*bytes.last().unwrap(), 0xD3);
    let mut p = StreamParser::new(MspFraming::new(1024));
    assert_eq!(frames(&mut p, &bytes), vec![frame.clone()]);
    // 255 bytes is already jumbo, 254 is not.
    assert_eq!(
        msp_v1(Direction::Response, 1, &[7; 255]).encode().unwrap()[3],
        255
    );
    assert_eq!(
        msp_v1(Direction::Response, 1, &[7; 254]).encode().unwrap()[3],
        254
    );
    // Above the default 256-byte limit: rejected as oversize as soon as the header is in.
    let mut p = MspParser::default();
    let out = run(&mut p, &bytes[..7]);
    assert!(matches!(
        out[..],
        [Err(MspError::Oversize { size: 300, .. })]
    ));
    assert_eq!(p.stats().oversize, 1);
}

#[test]
fn msp_error_frames_are_frames() {
    let bytes = hex("24 4D 21 00 6C 6C");
    let mut p = MspParser::default();
    let got = frames(&mut p, &bytes);
    assert_eq!(got[0].direction, Direction::Error);
    assert_eq!(
        Attitude::from_frame(&got[0]),
        Err(MspMessageError::ErrorReply { command: 108 })
    );
    let v2 = MspFrame {
        direction: Direction::Error,
        ..MspFrame::request(MspVersion::V2, 0x1001)
    };
    assert_eq!(frames(&mut p, &v2.encode().unwrap()), vec![v2]);
}

#[test]
fn msp_encoder_refuses_what_cannot_be_framed() {
    assert_eq!(
        MspFrame::request(MspVersion::V1, 300).encode(),
        Err(MspError::CommandTooLarge { command: 300 })
    );
    let big = msp_v1(Direction::Response, 1, &vec![0; 70_000]);
    assert_eq!(
        big.encode(),
        Err(MspError::PayloadTooLarge { size: 70_000 })
    );
}

// ---------------------------------------------------------------------------------------------
// MSP: typed messages

fn msp_round_trip<M: MspMessage + PartialEq + std::fmt::Debug>(msg: &M, direction: Direction) {
    for version in [MspVersion::V1, MspVersion::V2] {
        let frame = msg.to_frame(version, direction);
        let bytes = frame.encode().unwrap();
        let mut p = MspParser::default();
        let got = frames(&mut p, &bytes);
        assert_eq!(got, vec![frame]);
        assert_eq!(&M::from_frame(&got[0]).unwrap(), msg);
        assert_eq!(p.stats().frames, 1);
        assert_eq!(p.stats().bytes_in_frames, bytes.len() as u64);
    }
}

#[test]
fn msp_messages_round_trip() {
    let imu = RawImu {
        acc: [1, -512, 32767],
        gyro: [-32768, 0, 17],
        mag: [300, -300, 5],
    };
    msp_round_trip(&imu, Direction::Response);
    msp_round_trip(
        &Attitude {
            roll_decideg: -1800,
            pitch_decideg: 900,
            yaw_deg: 180,
        },
        Direction::Response,
    );
    let old = Analog {
        vbat_decivolt: 222,
        mah_drawn: 1234,
        rssi: 1023,
        amperage_centiamp: -150,
        vbat_centivolt: None,
    };
    msp_round_trip(&old, Direction::Response);
    let new = Analog {
        vbat_centivolt: Some(2220),
        ..old
    };
    msp_round_trip(&new, Direction::Response);
    assert_eq!(old.payload().len(), 7);
    assert_eq!(new.payload().len(), 9);
    assert!((old.vbat_volts() - 22.2).abs() < 1e-9);
    assert!((new.vbat_volts() - 22.2).abs() < 1e-9);
    assert!((old.current_amps() + 1.5).abs() < 1e-12);
    for n in 0..=8 {
        let motor = Motor {
            pwm: (0..n).map(|i| 1000 + 100 * i).collect(),
        };
        msp_round_trip(&motor, Direction::Response);
    }
    msp_round_trip(
        &SetMotor {
            pwm: [1000, 1100, 1200, 1300, 1400, 1500, 1600, 2000],
        },
        Direction::Request,
    );
}

#[test]
fn msp_decoders_reject_short_payloads_and_wrong_commands() {
    let imu = RawImu::default().payload();
    for len in 0..imu.len() {
        assert_eq!(
            RawImu::decode(&imu[..len]),
            Err(MspMessageError::Short {
                command: 102,
                need: 18,
                got: len
            })
        );
    }
    assert!(Attitude::decode(&[0; 5]).is_err());
    assert!(Analog::decode(&[0; 6]).is_err());
    assert_eq!(Analog::decode(&[0; 8]).unwrap().vbat_centivolt, None);
    assert!(SetMotor::decode(&[0; 15]).is_err());
    // Trailing bytes are tolerated (newer firmware appends fields).
    assert!(Attitude::decode(&[0; 8]).is_ok());
    assert_eq!(Motor::decode(&[0; 20]).unwrap().pwm.len(), 8);
    assert_eq!(Motor::decode(&[1, 0, 2]).unwrap().pwm, vec![1]);
    let frame = MspFrame::request(MspVersion::V1, 109);
    assert_eq!(
        Attitude::from_frame(&frame),
        Err(MspMessageError::WrongCommand {
            expected: 108,
            got: 109
        })
    );
}

// ---------------------------------------------------------------------------------------------
// MSP: the stream parser

#[test]
fn msp_parser_resynchronises_after_garbage() {
    let a = RawImu::default()
        .to_frame(MspVersion::V1, Direction::Response)
        .encode()
        .unwrap();
    let b = MspFrame::request(MspVersion::V2, 0x2001).encode().unwrap();
    // Garbage with stray start bytes and partial headers.
    let mut bytes = b"noise $ $M $X? $M<".to_vec();
    bytes.extend(&a);
    bytes.extend(hex("00 FF 24 24 4D"));
    bytes.extend(&b);
    bytes.extend(b"tail");
    let mut p = MspParser::default();
    let out = frames(&mut p, &bytes);
    assert_eq!(out.len(), 2);
    assert_eq!(out[0].command, 102);
    assert_eq!(out[1].command, 0x2001);
    assert!(p.stats().bad_header >= 3);
    assert_balanced(&p);
    // Byte by byte: the same frames.
    let mut q = MspParser::default();
    let mut one_by_one = Vec::new();
    for byte in &bytes {
        one_by_one.extend(frames(&mut q, std::slice::from_ref(byte)));
    }
    assert_eq!(one_by_one, out);
    assert_eq!(q.stats(), p.stats());
}

#[test]
fn msp_frame_behind_a_corrupted_length_is_found() {
    let good = MspFrame::request(MspVersion::V1, MSP_ATTITUDE)
        .encode()
        .unwrap();
    // A header claiming 200 bytes swallows the good frame, fails its checksum, and the rescan
    // from the byte after its '$' finds the good frame.
    let mut bytes = hex("24 4D 3E C8 6C");
    bytes.extend(&good);
    bytes.extend([0u8; 200]);
    let mut p = MspParser::default();
    let out = run(&mut p, &bytes);
    let good_frames: Vec<_> = out.iter().filter_map(|e| e.as_ref().ok()).collect();
    assert_eq!(good_frames.len(), 1);
    assert_eq!(good_frames[0].command, MSP_ATTITUDE);
    assert_eq!(p.stats().checksum, 1);
    assert_balanced(&p);
}

#[test]
fn msp_payload_limit_is_configurable() {
    let mut p = StreamParser::new(MspFraming::new(16));
    let ok = msp_v1(Direction::Response, 5, &[1; 16]).encode().unwrap();
    let too_big = msp_v1(Direction::Response, 5, &[1; 17]).encode().unwrap();
    let mut bytes = too_big.clone();
    bytes.extend(&ok);
    let out = run(&mut p, &bytes);
    assert!(matches!(
        out[0],
        Err(MspError::Oversize {
            size: 17,
            max: 16,
            ..
        })
    ));
    assert_eq!(out.iter().filter(|e| e.is_ok()).count(), 1);
    assert_eq!(p.stats().oversize, 1);
    assert_eq!(p.stats().bytes_discarded, too_big.len() as u64);
    assert_balanced(&p);
}

#[test]
fn reset_discards_a_partial_frame() {
    let bytes = RawImu::default()
        .to_frame(MspVersion::V2, Direction::Response)
        .encode()
        .unwrap();
    let mut p = MspParser::default();
    assert!(run(&mut p, &bytes[..10]).is_empty());
    assert_eq!(p.buffered(), 10);
    p.reset();
    assert_eq!(p.buffered(), 0);
    assert_eq!(p.stats().bytes_discarded, 10);
    assert_balanced(&p);
    assert_eq!(frames(&mut p, &bytes).len(), 1);
}

/// Flips every bit of `valid` in turn, follows it with `flush` zero bytes (enough to complete any
/// candidate) and one clean copy, and checks: no panic, the counters balance, the clean copy is
/// always recovered, and the corrupted copy is either dropped (rejected or skipped as garbage)
/// or, rarely, decodes as a different frame. Returns how many flips gave such a collision.
fn flip_every_bit<P: Framing + Clone>(framing: P, valid: &[u8], flush: usize) -> usize
where
    P::Frame: PartialEq + std::fmt::Debug,
    P::Error: std::fmt::Debug,
{
    let mut reference = StreamParser::new(framing.clone());
    let clean = frames(&mut reference, valid);
    assert_eq!(clean.len(), 1);
    let mut collisions = 0;
    for bit in 0..valid.len() * 8 {
        let mut bytes = valid.to_vec();
        bytes[bit / 8] ^= 1 << (bit % 8);
        let mut p = StreamParser::new(framing.clone());
        let before: Vec<_> = frames(&mut p, &bytes);
        assert!(
            !before.contains(&clean[0]),
            "bit {bit} left the frame intact"
        );
        let mut tail = vec![0u8; flush];
        tail.extend(valid);
        let after = frames(&mut p, &tail);
        assert_eq!(after.last(), Some(&clean[0]), "bit {bit}: clean copy lost");
        let stray = before.len() + after.len() - 1;
        collisions += stray;
        let s: StreamStats = p.stats();
        assert_eq!(s.frames as usize, stray + 1);
        assert_eq!(p.buffered(), 0);
        assert_balanced(&p);
        if stray == 0 {
            // Everything but the clean copy was discarded.
            assert_eq!(s.bytes_discarded as usize, bytes.len() + flush);
        }
    }
    collisions
}

#[test]
fn msp_every_single_bit_flip_is_caught() {
    let frames = [
        Attitude {
            roll_decideg: 123,
            pitch_decideg: -45,
            yaw_deg: 270,
        }
        .to_frame(MspVersion::V1, Direction::Response),
        SetMotor { pwm: [1234; 8] }.to_frame(MspVersion::V1, Direction::Request),
        RawImu::default().to_frame(MspVersion::V2, Direction::Response),
        SetMotor { pwm: [1500; 8] }.to_frame(MspVersion::V2, Direction::Request),
        msp_v1(Direction::Response, 9, &[0x5A; 260]),
    ];
    let framing = MspFraming::new(512);
    let mut total_flips = 0;
    let mut total_collisions = 0;
    for frame in &frames {
        let bytes = frame.encode().unwrap();
        total_flips += bytes.len() * 8;
        let collisions = flip_every_bit(framing, &bytes, 600);
        // The direction byte is not covered by the checksum: '<' (3C) and '>' (3E) are one bit
        // apart. Everything else that survives is a checksum collision after a size change.
        assert!(collisions <= 3, "{frame:?}: {collisions} collisions");
        total_collisions += collisions;
    }
    println!("MSP: {total_flips} single-bit flips, {total_collisions} formed another valid frame");
}

// ---------------------------------------------------------------------------------------------
// Arm MCU link

#[test]
fn arm_vectors() {
    // Heartbeat seq 1 flags 1; CRC-16/CCITT-FALSE of 03 03 01 00 01 is 0x4313, sent LE.
    let bytes = hex("A5 5A 03 03 01 00 01 13 43");
    let hb = ArmMessage::Heartbeat(Heartbeat { seq: 1, flags: 1 });
    assert_eq!(hb.to_frame().unwrap().encode().unwrap(), bytes);
    let mut p = ArmParser::default();
    let got = frames(&mut p, &bytes);
    assert_eq!(ArmMessage::from_frame(&got[0]).unwrap(), hb);

    // Joint command seq 7, torques [0.5, −1.25, 2.0] N·m.
    let bytes = hex("A5 5A 01 10 07 00 03 00 00 00 3F 00 00 A0 BF 00 00 00 40 01 C0 53");
    let jc = ArmMessage::JointCommand(JointCommand {
        seq: 7,
        mode: JointMode::Torque,
        values: vec![0.5, -1.25, 2.0],
    });
    assert_eq!(jc.to_frame().unwrap().encode().unwrap(), bytes);
    let got = frames(&mut p, &bytes);
    assert_eq!(ArmMessage::from_frame(&got[0]).unwrap(), jc);
    assert_balanced(&p);
}

#[test]
fn arm_messages_round_trip() {
    let mut messages = vec![
        ArmMessage::Heartbeat(Heartbeat {
            seq: 65535,
            flags: 0x03,
        }),
        ArmMessage::Fault(ArmFault {
            code: FaultCode::CommandTimeout,
            detail: 100,
        }),
        ArmMessage::Fault(ArmFault {
            code: FaultCode::Other(200),
            detail: 0,
        }),
    ];
    for code in [
        FaultCode::BadFrame,
        FaultCode::DriverFault,
        FaultCode::EncoderFault,
    ] {
        messages.push(ArmMessage::Fault(ArmFault { code, detail: 2 }));
    }
    for n in 0..=MAX_JOINTS {
        for mode in [JointMode::Disabled, JointMode::Torque, JointMode::Position] {
            messages.push(ArmMessage::JointCommand(JointCommand {
                seq: n as u16 * 1000,
                mode,
                values: (0..n).map(|i| i as f32 * -0.75 + 0.1).collect(),
            }));
        }
        messages.push(ArmMessage::EncoderCounts(EncoderCounts {
            seq: n as u16,
            timestamp_us: u32::MAX - n as u32,
            counts: (0..n).map(|i| i as i32 * -123_456 + 7).collect(),
        }));
    }
    let mut stream = Vec::new();
    for m in &messages {
        let frame = m.to_frame().unwrap();
        assert_eq!(ArmMessage::from_frame(&frame).unwrap(), *m);
        stream.extend(frame.encode().unwrap());
    }
    // All of them as one stream.
    let mut p = ArmParser::default();
    let decoded: Vec<ArmMessage> = frames(&mut p, &stream)
        .iter()
        .map(|f| ArmMessage::from_frame(f).unwrap())
        .collect();
    assert_eq!(decoded, messages);
    assert_eq!(p.stats().bytes_in_frames, stream.len() as u64);
}

#[test]
fn arm_messages_reject_bad_contents() {
    let too_many = ArmMessage::EncoderCounts(EncoderCounts {
        seq: 0,
        timestamp_us: 0,
        counts: vec![0; MAX_JOINTS + 1],
    });
    assert_eq!(
        too_many.to_frame(),
        Err(ArmMessageError::TooManyJoints { n: MAX_JOINTS + 1 })
    );
    let nan = ArmMessage::JointCommand(JointCommand {
        seq: 0,
        mode: JointMode::Torque,
        values: vec![0.0, f32::NAN],
    });
    assert_eq!(nan.to_frame(), Err(ArmMessageError::NonFinite { index: 1 }));
    let frame = |msg_type, payload: &[u8]| ArmFrame {
        msg_type,
        payload: payload.try_into().unwrap(),
    };
    assert_eq!(
        ArmMessage::from_frame(&frame(9, &[])),
        Err(ArmMessageError::UnknownType { msg_type: 9 })
    );
    // n = 1 but no value.
    assert!(matches!(
        ArmMessage::from_frame(&frame(1, &[0, 0, 1, 1])),
        Err(ArmMessageError::BadLength { need: 8, .. })
    ));
    assert_eq!(
        ArmMessage::from_frame(&frame(1, &[0, 0, 0, 7])),
        Err(ArmMessageError::UnknownMode { mode: 7 })
    );
    let mut inf = vec![0, 0, 1];
    inf.extend(f32::INFINITY.to_le_bytes());
    inf.push(1);
    assert_eq!(
        ArmMessage::from_frame(&frame(1, &inf)),
        Err(ArmMessageError::NonFinite { index: 0 })
    );
    assert!(ArmMessage::from_frame(&frame(2, &[0; 6])).is_err());
    assert!(ArmMessage::from_frame(&frame(3, &[0; 4])).is_err());
    assert!(ArmMessage::from_frame(&frame(4, &[0; 2])).is_err());
    assert!(matches!(
        ArmMessage::from_frame(&frame(2, &[0, 0, 0, 0, 0, 0, 200])),
        Err(ArmMessageError::TooManyJoints { n: 200 })
    ));
}

#[test]
fn arm_parser_resync_and_limits() {
    let hb = ArmMessage::Heartbeat(Heartbeat { seq: 9, flags: 0 })
        .to_frame()
        .unwrap()
        .encode()
        .unwrap();
    // False syncs: A5 00, A5 A5, A5 00; then A5 A5 again after a stray 5A.
    let mut bytes = hex("A5 00 A5 A5 00");
    bytes.extend(&hb);
    bytes.extend(hex("5A A5"));
    bytes.extend(&hb);
    let mut p = ArmParser::default();
    assert_eq!(frames(&mut p, &bytes).len(), 2);
    assert_eq!(p.stats().bad_header, 4);
    assert_balanced(&p);

    let mut p = StreamParser::new(ArmFraming::new(2));
    let out = run(&mut p, &hb);
    assert_eq!(out.len(), 1);
    assert!(out[0].is_err());
    assert_eq!(p.stats().oversize, 1);
    assert_eq!(
        aerovdc_flight::link::arm::Payload::try_from(&[0u8; 256][..]).map(|_| ()),
        Err(aerovdc_flight::link::arm::ArmError::PayloadTooLarge { len: 256 })
    );
}

#[test]
fn arm_every_single_bit_flip_is_caught() {
    let messages = [
        ArmMessage::Heartbeat(Heartbeat { seq: 3, flags: 1 }),
        ArmMessage::JointCommand(JointCommand {
            seq: 1,
            mode: JointMode::Torque,
            values: vec![0.25, -3.5, 1.0],
        }),
        ArmMessage::EncoderCounts(EncoderCounts {
            seq: 2,
            timestamp_us: 123_456_789,
            counts: vec![5000, -20_000, 7],
        }),
    ];
    let mut total = 0;
    for m in &messages {
        let bytes = m.to_frame().unwrap().encode().unwrap();
        total += bytes.len() * 8;
        // CRC-16 catches every single-bit error in what it covers; the sync bytes are checked.
        assert_eq!(flip_every_bit(ArmFraming::default(), &bytes, 300), 0);
    }
    println!("arm: {total} single-bit flips, all rejected");
}

#[test]
fn joint_encoder_scales() {
    let enc = JointEncoder::thesis(1.0).unwrap();
    assert_eq!(THESIS_COUNTS_PER_REV, 5000.0);
    assert!((enc.radians(5000) - std::f64::consts::TAU).abs() < 1e-12);
    assert!((enc.radians(-1250) + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let geared = JointEncoder::thesis(100.0).unwrap();
    assert!((geared.radians(500_000) - std::f64::consts::TAU).abs() < 1e-12);
    let reversed = JointEncoder::new(20_000.0, 4.0, true)
        .unwrap()
        .with_zero(1000);
    assert!((reversed.radians(1000 + 20_000) + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    for counts in [-2_000_000, -1, 0, 1, 12_345, 2_000_000] {
        assert_eq!(reversed.counts(reversed.radians(counts)), counts);
    }
    assert_eq!(enc.counts(f64::NAN), 0);
    assert_eq!(enc.counts(1e30), i32::MAX);
    assert!(JointEncoder::new(0.0, 1.0, false).is_err());
    assert!(JointEncoder::new(5000.0, f64::NAN, false).is_err());
    assert!(JointEncoder::new(5000.0, -2.0, false).is_err());
}

// ---------------------------------------------------------------------------------------------
// NatNet

/// A little-endian packet builder, written independently of `natnet::encode`.
#[derive(Default)]
struct Packet(Vec<u8>);

impl Packet {
    fn i32(&mut self, v: i32) -> &mut Self {
        self.0.extend(v.to_le_bytes());
        self
    }
    fn f32(&mut self, v: f32) -> &mut Self {
        self.0.extend(v.to_le_bytes());
        self
    }
    fn i16(&mut self, v: i16) -> &mut Self {
        self.0.extend(v.to_le_bytes());
        self
    }
    fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.0.extend(b);
        self
    }
    /// Prepends the NAT_FRAMEOFDATA header with the right byte count.
    fn datagram(&self) -> Vec<u8> {
        let mut out = vec![7, 0];
        out.extend((self.0.len() as u16).to_le_bytes());
        out.extend(&self.0);
        out
    }
}

fn body(id: i32, seed: f32) -> RigidBody {
    RigidBody {
        id,
        position: [seed, -2.0 * seed, 0.5 + seed],
        orientation_xyzw: [0.0, 0.0, (seed * 0.1).sin(), (seed * 0.1).cos()],
        mean_marker_error: 0.0002 * seed,
        params: if id % 2 == 0 { 1 } else { 0 },
    }
}

fn put_body(p: &mut Packet, b: &RigidBody) {
    p.i32(b.id);
    for v in b.position.iter().chain(&b.orientation_xyzw) {
        p.f32(*v);
    }
    p.f32(b.mean_marker_error).i16(b.params);
}

/// A hand-built 3.x packet: two marker sets, three legacy markers, the bodies, then empty
/// skeleton, labeled-marker, force-plate and device sections and a 3.x suffix.
fn natnet_3x_packet(bodies: &[RigidBody]) -> Vec<u8> {
    let mut p = Packet::default();
    p.i32(4242); // frame number
    p.i32(2); // marker sets
    p.bytes(b"uav\0").i32(2);
    for v in [0.1, 0.2, 0.3, 0.4, 0.5, 0.6] {
        p.f32(v);
    }
    p.bytes(b"all\0").i32(0);
    p.i32(3); // legacy markers
    for i in 0..9 {
        p.f32(i as f32);
    }
    p.i32(bodies.len() as i32);
    for b in bodies {
        put_body(&mut p, b);
    }
    p.i32(0).i32(0).i32(0).i32(0); // skeletons, labeled, force plates, devices
    p.bytes(&[0xEE; 46]); // suffix
    p.datagram()
}

/// The same in the 4.1 layout, with section byte counts.
fn natnet_41_packet(bodies: &[RigidBody]) -> Vec<u8> {
    let mut p = Packet::default();
    p.i32(4242);
    p.i32(1).i32(4 + 4 + 12); // one marker set, its bytes
    p.bytes(b"uav\0").i32(1).f32(1.0).f32(2.0).f32(3.0);
    p.i32(1).i32(12).f32(4.0).f32(5.0).f32(6.0); // one legacy marker
    p.i32(bodies.len() as i32).i32(38 * bodies.len() as i32);
    for b in bodies {
        put_body(&mut p, b);
    }
    p.bytes(&[0; 40]); // skeletons, assets, labeled markers, force plates, devices: 0, 0 bytes
    p.bytes(&[0; 54]); // suffix with the 4.1 precision time stamp, params, end tag
    p.datagram()
}

#[test]
fn natnet_decodes_hand_built_packets() {
    let bodies = [body(1, 1.0), body(2, -3.0)];
    for version in [
        NatNetVersion::V3_0,
        NatNetVersion::V3_1,
        NatNetVersion::V4_0,
    ] {
        let frame = natnet::decode(&natnet_3x_packet(&bodies), version).unwrap();
        assert_eq!(frame.frame_number, 4242);
        assert_eq!(frame.rigid_bodies, bodies);
    }
    let frame = natnet::decode(&natnet_41_packet(&bodies), NatNetVersion::V4_1).unwrap();
    assert_eq!(frame.rigid_bodies, bodies);
    assert!(!frame.rigid_bodies[0].tracking_valid());
    assert!(frame.rigid_bodies[1].tracking_valid());
    let q = frame.rigid_bodies[0].quat_wxyz();
    assert_eq!(q[0], f64::from(bodies[0].orientation_xyzw[3]));
    // The wrong layout for the packet fails cleanly.
    assert!(natnet::decode(&natnet_41_packet(&bodies), NatNetVersion::V3_1).is_err());
    assert!(matches!(
        natnet::decode(
            &natnet_3x_packet(&bodies),
            NatNetVersion { major: 2, minor: 9 }
        ),
        Err(NatNetError::UnsupportedVersion { .. })
    ));
}

#[test]
fn natnet_encoder_round_trips_and_has_the_3x_size() {
    let frame = NatNetFrame {
        frame_number: -7,
        rigid_bodies: vec![body(10, 0.5)],
    };
    let bytes = natnet::encode(&frame, 12.5, NatNetVersion::V3_1).unwrap();
    // 4 header + 4 frame + 4 + 4 + 4 + 38 + 4 × 4 empty sections + 8 timecode + 8 timestamp
    // + 24 camera stamps + 2 params + 4 end tag.
    assert_eq!(bytes.len(), 120);
    assert_eq!(bytes[..4], [7, 0, 116, 0]);
    assert_eq!(bytes[82..90], 12.5f64.to_le_bytes());
    for version in [
        NatNetVersion::V3_0,
        NatNetVersion::V3_1,
        NatNetVersion::V4_0,
        NatNetVersion::V4_1,
        NatNetVersion { major: 4, minor: 2 },
    ] {
        for n in [0, 1, 5, 200] {
            let frame = NatNetFrame {
                frame_number: n,
                rigid_bodies: (0..n).map(|i| body(i, i as f32 * 0.3)).collect(),
            };
            let bytes = natnet::encode(&frame, 1.0, version).unwrap();
            assert_eq!(natnet::decode(&bytes, version).unwrap(), frame);
        }
    }
    let too_many = NatNetFrame {
        frame_number: 0,
        rigid_bodies: vec![body(0, 0.0); 2000],
    };
    assert!(natnet::encode(&too_many, 0.0, NatNetVersion::V3_1).is_err());
}

#[test]
fn natnet_rejects_truncated_and_lying_packets() {
    let bodies = [body(1, 1.0), body(2, 2.0)];
    for (packet, version) in [
        (natnet_3x_packet(&bodies), NatNetVersion::V3_1),
        (natnet_41_packet(&bodies), NatNetVersion::V4_1),
    ] {
        // Cut anywhere, with the header's count left alone or made to agree.
        for len in 0..packet.len() {
            assert!(natnet::decode(&packet[..len], version).is_err());
            if len >= 4 {
                let mut cut = packet[..len].to_vec();
                cut[2..4].copy_from_slice(&((len - 4) as u16).to_le_bytes());
                // Everything through the suffix's params is required, the end tag is not.
                assert_eq!(
                    natnet::decode(&cut, version).is_ok(),
                    len >= packet.len() - 4,
                    "{len}"
                );
            }
        }
        let mut longer = packet.clone();
        longer.push(0);
        assert!(matches!(
            natnet::decode(&longer, version),
            Err(NatNetError::ByteCount { .. })
        ));
    }
    let mut wrong_id = natnet_3x_packet(&bodies);
    wrong_id[0] = 5;
    assert_eq!(
        natnet::decode(&wrong_id, NatNetVersion::V3_1),
        Err(NatNetError::NotFrameOfData { id: 5 })
    );
    // Counts that lie: huge, negative, or more than the bytes left.
    for count in [i32::MAX, -1, 1_000_000, 3] {
        let mut p = Packet::default();
        p.i32(1).i32(0).i32(0).i32(count);
        put_body(&mut p, &bodies[0]);
        put_body(&mut p, &bodies[1]);
        assert!(natnet::decode(&p.datagram(), NatNetVersion::V3_1).is_err());
    }
    let mut p = Packet::default();
    p.i32(1).i32(1).bytes(b"no terminator");
    assert!(natnet::decode(&p.datagram(), NatNetVersion::V3_1).is_err());
    // A 4.1 rigid-body byte count that disagrees with the count.
    let mut p = Packet::default();
    p.i32(1).i32(0).i32(0).i32(0).i32(0).i32(1).i32(37);
    put_body(&mut p, &bodies[0]);
    assert!(matches!(
        natnet::decode(&p.datagram(), NatNetVersion::V4_1),
        Err(NatNetError::SectionSize { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// "AVP1" pose datagram

#[test]
fn simple_pose_round_trip_and_layout() {
    let pose = SimplePose {
        seq: 0xDEAD_BEEF,
        t: 12.25,
        position: [1.0, -2.0, 3.5],
        quat_wxyz: [0.5, 0.5, -0.5, 0.5],
        valid: true,
    };
    let bytes = pose.encode().unwrap();
    assert_eq!(bytes.len(), 77);
    assert_eq!(&bytes[..8], &hex("41 56 50 31 EF BE AD DE")[..]);
    assert_eq!(bytes[8..16], 12.25f64.to_le_bytes());
    assert_eq!(bytes[40..48], 0.5f64.to_le_bytes());
    assert_eq!(bytes[72], 1);
    assert_eq!(bytes[73..], crc32(&bytes[..73]).to_le_bytes());
    assert_eq!(SimplePose::decode(&bytes).unwrap(), pose);
    let lost = SimplePose {
        valid: false,
        ..pose
    };
    assert_eq!(SimplePose::decode(&lost.encode().unwrap()).unwrap(), lost);
    // Every single-bit flip is refused.
    for bit in 0..POSE_LEN * 8 {
        let mut b = bytes;
        b[bit / 8] ^= 1 << (bit % 8);
        assert!(SimplePose::decode(&b).is_err(), "bit {bit}");
    }
    assert_eq!(
        SimplePose::decode(&bytes[..76]),
        Err(SimplePoseError::Length { got: 76 })
    );
    let nan = SimplePose {
        t: f64::NAN,
        ..pose
    };
    assert_eq!(nan.encode(), Err(SimplePoseError::NonFinite { field: "t" }));
    // valid = 2 with a correct CRC.
    let mut b = bytes;
    b[72] = 2;
    let crc = crc32(&b[..73]);
    b[73..].copy_from_slice(&crc.to_le_bytes());
    assert_eq!(
        SimplePose::decode(&b),
        Err(SimplePoseError::ValidByte { got: 2 })
    );
}

// ---------------------------------------------------------------------------------------------
// Mocap axes and Euler angles

/// `Rz(yaw)·Ry(pitch)·Rx(roll)` from elementary rotations (nalgebra), as a unit quaternion.
fn zyx_quat(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    use nalgebra::{Rotation3, UnitQuaternion, Vector3};
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), roll);
    let q = UnitQuaternion::from_rotation_matrix(&r);
    [q.w, q.i, q.j, q.k]
}

#[test]
fn quaternion_to_zyx_euler_matches_the_thesis_convention() {
    let mut rng = StdRng::seed_from_u64(108);
    for _ in 0..2000 {
        let roll = rng.random_range(-3.1..3.1);
        let pitch = rng.random_range(-1.5..1.5);
        let yaw = rng.random_range(-3.1..3.1);
        let q = zyx_quat(roll, pitch, yaw);
        let [r, p, y] = quat_to_euler_zyx(q).unwrap();
        assert!((r - roll).abs() < 1e-9 && (p - pitch).abs() < 1e-9 && (y - yaw).abs() < 1e-9);
        // −q is the same rotation; scale does not matter.
        let neg = quat_to_euler_zyx(q.map(|c| -3.0 * c)).unwrap();
        assert!((neg[0] - roll).abs() < 1e-9 && (neg[2] - yaw).abs() < 1e-9);
    }
    assert_eq!(
        quat_to_euler_zyx([1.0, 0.0, 0.0, 0.0]),
        Some([0.0, 0.0, 0.0])
    );
    assert_eq!(quat_to_euler_zyx([0.0; 4]), None);
    assert_eq!(quat_to_euler_zyx([f64::NAN, 0.0, 0.0, 1.0]), None);
    // Gimbal lock: pitch +90° stays finite.
    let lock = quat_to_euler_zyx(zyx_quat(0.0, std::f64::consts::FRAC_PI_2, 0.0)).unwrap();
    assert!((lock[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    assert!(lock.iter().all(|v| v.is_finite()));
}

#[test]
fn y_up_to_z_up() {
    use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
    assert_eq!(y_up_to_z_up_position([1.0, 2.0, 3.0]), [1.0, -3.0, 2.0]);
    // Motive's up is +Y: it becomes +Z.
    assert_eq!(y_up_to_z_up_position([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
    // A yaw of 30° about Motive's up axis is a yaw of 30° about Z.
    let a = 30f64.to_radians();
    let q = [(a / 2.0).cos(), 0.0, (a / 2.0).sin(), 0.0];
    let [r, p, y] = quat_to_euler_zyx(y_up_to_z_up_quat(q)).unwrap();
    assert!(r.abs() < 1e-12 && p.abs() < 1e-12 && (y - a).abs() < 1e-12);
    // In general R_Zup = C·R_Yup·Cᵀ with C = Rx(+90°).
    let c = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..200 {
        let q = UnitQuaternion::from_quaternion(Quaternion::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ));
        let [w, x, y, z] = y_up_to_z_up_quat([q.w, q.i, q.j, q.k]);
        let converted = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        let expected = c * q.to_rotation_matrix().matrix() * c.transpose();
        assert!((converted.to_rotation_matrix().matrix() - expected).norm() < 1e-12);
        let v = Vector3::new(0.3, -1.2, 2.0);
        let pv = y_up_to_z_up_position([v.x, v.y, v.z]);
        assert!((Vector3::from(pv) - c * v).norm() < 1e-15);
    }
}

// ---------------------------------------------------------------------------------------------
// Randomised: a million inputs, no panic, consistent counters, resynchronisation

/// Random bytes, sometimes with the protocol's start bytes sprinkled in.
fn random_bytes(rng: &mut StdRng, start: &[u8]) -> Vec<u8> {
    let len = rng.random_range(0..64);
    (0..len)
        .map(|_| {
            if rng.random_bool(0.15) {
                start[rng.random_range(0..start.len())]
            } else {
                rng.random()
            }
        })
        .collect()
}

/// Some byte changes, and sometimes a cut.
fn mutate(rng: &mut StdRng, mut bytes: Vec<u8>) -> Vec<u8> {
    for _ in 0..rng.random_range(0..4) {
        if bytes.is_empty() {
            break;
        }
        let i = rng.random_range(0..bytes.len());
        if rng.random_bool(0.5) {
            bytes[i] ^= 1 << rng.random_range(0..8);
        } else {
            bytes[i] = rng.random();
        }
    }
    if rng.random_bool(0.3) && !bytes.is_empty() {
        bytes.truncate(rng.random_range(0..bytes.len()));
    }
    bytes
}

fn random_msp_frame(rng: &mut StdRng, max_payload: usize) -> MspFrame {
    let version = if rng.random_bool(0.5) {
        MspVersion::V1
    } else {
        MspVersion::V2
    };
    let direction =
        [Direction::Request, Direction::Response, Direction::Error][rng.random_range(0..3)];
    let len = rng.random_range(0..=max_payload + 4);
    MspFrame {
        version,
        direction,
        flag: if version == MspVersion::V2 {
            rng.random()
        } else {
            0
        },
        command: if version == MspVersion::V1 {
            rng.random_range(0..256)
        } else {
            rng.random()
        },
        payload: (0..len).map(|_| rng.random()).collect(),
    }
}

fn random_arm_frame(rng: &mut StdRng, max_payload: usize) -> ArmFrame {
    let len = rng.random_range(0..=(max_payload + 4).min(255));
    let bytes: Vec<u8> = (0..len).map(|_| rng.random()).collect();
    ArmFrame {
        msg_type: rng.random_range(0..6),
        payload: bytes[..].try_into().unwrap(),
    }
}

/// Runs `cases` random inputs through fresh parsers; after each, `flush` zero bytes and a
/// sentinel frame must come out last, and the counters must balance.
fn fuzz_stream<P, G>(
    framing: P,
    cases: usize,
    seed: u64,
    start: &[u8],
    flush: usize,
    sentinel: &[u8],
    mut valid: G,
) -> StreamStats
where
    P: Framing + Clone,
    P::Frame: PartialEq + std::fmt::Debug,
    G: FnMut(&mut StdRng) -> Vec<u8>,
{
    let mut rng = StdRng::seed_from_u64(seed);
    let expected = frames(&mut StreamParser::new(framing.clone()), sentinel);
    assert_eq!(expected.len(), 1);
    let mut total = StreamStats::default();
    let mut tail = vec![0u8; flush];
    tail.extend(sentinel);
    for _ in 0..cases {
        let input = match rng.random_range(0..4) {
            0 => random_bytes(&mut rng, start),
            1 => valid(&mut rng),
            2 => {
                let v = valid(&mut rng);
                mutate(&mut rng, v)
            }
            _ => {
                let mut joined = Vec::new();
                for _ in 0..rng.random_range(1..4) {
                    let v = valid(&mut rng);
                    joined.extend(if rng.random_bool(0.5) {
                        mutate(&mut rng, v)
                    } else {
                        v
                    });
                    joined.extend(random_bytes(&mut rng, start).iter().take(5));
                }
                joined
            }
        };
        let mut p = StreamParser::new(framing.clone());
        let mut ok = 0u64;
        let mut err = 0u64;
        // Split the input at a random point, as reads do.
        let cut = rng.random_range(0..=input.len());
        for chunk in [&input[..cut], &input[cut..]] {
            for event in p.feed(chunk) {
                match event {
                    Ok(_) => ok += 1,
                    Err(_) => err += 1,
                }
            }
        }
        assert_eq!(p.stats().bytes_received, input.len() as u64);
        let last = run(&mut p, &tail);
        for event in &last {
            match event {
                Ok(_) => ok += 1,
                Err(_) => err += 1,
            }
        }
        assert_eq!(
            last.last().and_then(|e| e.as_ref().ok()),
            Some(&expected[0])
        );
        let s = p.stats();
        assert_eq!(s.frames, ok);
        assert_eq!(s.rejected(), err);
        assert_eq!(p.buffered(), 0);
        assert_balanced(&p);
        total.bytes_received += s.bytes_received;
        total.bytes_in_frames += s.bytes_in_frames;
        total.bytes_discarded += s.bytes_discarded;
        total.frames += s.frames;
        total.bad_header += s.bad_header;
        total.oversize += s.oversize;
        total.checksum += s.checksum;
    }
    total
}

const MSP_CASES: usize = 500_000;
const ARM_CASES: usize = 300_000;
const NATNET_CASES: usize = 300_000;
const POSE_CASES: usize = 50_000;

#[test]
fn random_msp_inputs() {
    let max = 64;
    let sentinel = MspFrame::request(MspVersion::V1, MSP_ATTITUDE)
        .encode()
        .unwrap();
    let stats = fuzz_stream(
        MspFraming::new(max),
        MSP_CASES,
        0x5EED_0001,
        b"$MX<>!",
        max + 16,
        &sentinel,
        |rng| random_msp_frame(rng, max).encode().unwrap(),
    );
    println!("MSP: {MSP_CASES} random inputs: {stats:?}");
    assert!(stats.frames > MSP_CASES as u64 && stats.checksum > 0 && stats.oversize > 0);
    assert!(stats.bad_header > 0);
}

#[test]
fn random_arm_inputs() {
    let max = 64;
    let sentinel = ArmMessage::Heartbeat(Heartbeat { seq: 1, flags: 0 })
        .to_frame()
        .unwrap()
        .encode()
        .unwrap();
    let stats = fuzz_stream(
        ArmFraming::new(max),
        ARM_CASES,
        0x5EED_0002,
        &[0xA5, 0x5A],
        max + 16,
        &sentinel,
        |rng| {
            if rng.random_bool(0.5) {
                random_arm_frame(rng, max).encode().unwrap()
            } else {
                let n = rng.random_range(0..=MAX_JOINTS);
                let msg = ArmMessage::EncoderCounts(EncoderCounts {
                    seq: rng.random(),
                    timestamp_us: rng.random(),
                    counts: (0..n).map(|_| rng.random()).collect(),
                });
                msg.to_frame().unwrap().encode().unwrap()
            }
        },
    );
    println!("arm: {ARM_CASES} random inputs: {stats:?}");
    assert!(stats.frames > ARM_CASES as u64 && stats.checksum > 0 && stats.oversize > 0);
    // Typed decoding of whatever frames come out never panics either.
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..10_000 {
        let _ = ArmMessage::from_frame(&random_arm_frame(&mut rng, 80));
    }
}

#[test]
fn random_natnet_inputs() {
    let mut rng = StdRng::seed_from_u64(0x5EED_0003);
    let versions = [
        NatNetVersion::V3_0,
        NatNetVersion::V3_1,
        NatNetVersion::V4_0,
        NatNetVersion::V4_1,
        NatNetVersion::V4_2,
        NatNetVersion::V4_3,
        NatNetVersion::V4_4,
    ];
    let (mut ok, mut err) = (0usize, 0usize);
    for case in 0..NATNET_CASES {
        let version = versions[rng.random_range(0..versions.len())];
        let n = rng.random_range(0..6);
        let bodies: Vec<RigidBody> = (0..n).map(|i| body(i, rng.random())).collect();
        let valid = match rng.random_range(0..3) {
            0 => natnet_3x_packet(&bodies),
            1 => natnet_41_packet(&bodies),
            _ => natnet::encode(
                &NatNetFrame {
                    frame_number: case as i32,
                    rigid_bodies: bodies,
                },
                0.0,
                version,
            )
            .unwrap(),
        };
        let input = match rng.random_range(0..4) {
            0 => {
                let mut b = random_bytes(&mut rng, &[7, 0, 0xFF]);
                if b.len() >= 4 && rng.random_bool(0.5) {
                    b[0] = 7;
                    b[1] = 0;
                    let count = (b.len() - 4) as u16;
                    b[2..4].copy_from_slice(&count.to_le_bytes());
                }
                b
            }
            1 => valid,
            2 => mutate(&mut rng, valid),
            _ => {
                // Mutate, then make the header's count agree so that the body is parsed.
                let mut b = mutate(&mut rng, valid);
                if b.len() >= 4 {
                    let count = (b.len() - 4) as u16;
                    b[2..4].copy_from_slice(&count.to_le_bytes());
                }
                b
            }
        };
        match natnet::decode(&input, version) {
            Ok(frame) => {
                ok += 1;
                assert!(frame.rigid_bodies.len() <= natnet::MAX_RIGID_BODIES);
                assert!(frame.rigid_bodies.len() * natnet::RIGID_BODY_BYTES <= input.len());
            }
            Err(_) => err += 1,
        }
        // The command-channel decoders see the same bytes under their own message ids.
        let mut as_modeldef = input.clone();
        if as_modeldef.len() >= 2 {
            as_modeldef[0] = natnet_command::NAT_MODELDEF as u8;
        }
        let _ = natnet_command::find_rigid_body(&as_modeldef, version, "drone");
        let _ = natnet_command::decode_server_info(&input);
    }
    assert_eq!(ok + err, NATNET_CASES);
    println!("NatNet: {NATNET_CASES} random inputs: {ok} decoded, {err} refused");
    assert!(ok > 0 && err > 0);

    // The pose datagram too.
    let pose = SimplePose {
        seq: 1,
        t: 0.0,
        position: [0.0; 3],
        quat_wxyz: [1.0, 0.0, 0.0, 0.0],
        valid: true,
    }
    .encode()
    .unwrap();
    let (mut intact, mut refused) = (0, 0);
    for _ in 0..POSE_CASES {
        let input = if rng.random_bool(0.5) {
            mutate(&mut rng, pose.to_vec())
        } else {
            random_bytes(&mut rng, b"AVP1")
        };
        match SimplePose::decode(&input) {
            Ok(_) => {
                assert_eq!(input[..], pose[..]);
                intact += 1;
            }
            Err(_) => refused += 1,
        }
    }
    assert_eq!(intact + refused, POSE_CASES);
    println!("AVP1: {POSE_CASES} random inputs: {intact} unchanged and decoded, {refused} refused");
}

// ---------------------------------------------------------------------------------------------
// A serial link over a pty pair (the emulator's transport)

#[cfg(target_os = "linux")]
#[test]
fn link_over_a_pty_pair() {
    use std::fs::File;
    use std::io::{Read, Write};
    use std::os::fd::{FromRawFd, OwnedFd};
    use std::time::{Duration, Instant};

    let (mut master, mut slave): (libc::c_int, libc::c_int) = (-1, -1);
    // SAFETY: openpty writes two descriptors into the given ints; the name, termios and
    // winsize arguments may be null.
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: both descriptors were just opened by openpty and are owned here alone.
    let (master, slave) = unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) };
    let slave_path = std::fs::read_link(format!("/proc/self/fd/{}", {
        use std::os::fd::AsRawFd;
        slave.as_raw_fd()
    }))
    .unwrap();
    let port = open_serial(
        slave_path.to_str().unwrap(),
        115_200,
        Duration::from_millis(5),
    )
    .unwrap();
    drop(slave);
    let mut master = File::from(master);
    let mut link = Link::new(port, MspFraming::default());

    // Flight controller → PC: telemetry with every byte value in it (CR, LF, ^C, XON/XOFF, DEL
    // would be mangled by a tty not in raw mode), split by garbage.
    let telemetry: Vec<MspFrame> = vec![
        RawImu {
            acc: [0x0D0A, 0x0311, 0x137F],
            gyro: [-1, 0, 1],
            mag: [0x0A0D, 0x1113, 0x7F03],
        }
        .to_frame(MspVersion::V1, Direction::Response),
        msp_v1(Direction::Response, 200, &(0..=255u8).collect::<Vec<u8>>()),
        Attitude {
            roll_decideg: 10,
            pitch_decideg: -20,
            yaw_deg: 30,
        }
        .to_frame(MspVersion::V2, Direction::Response),
    ];
    let mut wire = Vec::new();
    for f in &telemetry {
        wire.extend(b"\r\n\x03junk");
        wire.extend(f.encode().unwrap());
    }
    master.write_all(&wire).unwrap();
    let mut got = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    while got.len() < telemetry.len() && Instant::now() < deadline {
        link.poll(&mut got).unwrap();
    }
    assert_eq!(got, telemetry);
    assert!(link.since_last_frame().unwrap() < Duration::from_secs(5));
    assert_balanced_link(link.stats(), wire.len());

    // PC → flight controller: the motor command arrives byte-exact.
    let cmd = SetMotor {
        pwm: [1000, 1013, 1010, 1017, 1019, 1127, 1255, 2000],
    }
    .to_frame(MspVersion::V1, Direction::Request);
    link.send(&cmd).unwrap();
    let expected = cmd.encode().unwrap();
    let mut received = vec![0u8; expected.len()];
    master.read_exact(&mut received).unwrap();
    assert_eq!(received, expected);

    // Nothing arriving is not an error.
    let mut none = Vec::new();
    assert_eq!(link.poll(&mut none).unwrap(), 0);
}

#[cfg(target_os = "linux")]
fn assert_balanced_link(s: StreamStats, sent: usize) {
    assert_eq!(s.bytes_received, sent as u64);
    assert_eq!(s.frames, 3);
    assert_eq!(s.bytes_received, s.bytes_in_frames + s.bytes_discarded);
}
