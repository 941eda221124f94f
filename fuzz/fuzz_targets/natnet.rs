//! The NatNet frame-of-data decoder and the "AVP1" pose decoder on arbitrary datagrams: a frame
//! or an error, never a panic or a huge allocation. A decoded frame re-encodes, and the
//! re-encoding is a fixed point of decode ∘ encode (compared as bytes, so NaNs compare).
//! `cargo +nightly fuzz run natnet` (the first byte picks the bitstream version).
#![no_main]

use aerovdc_runtime::link::natnet::{self, NatNetVersion};
use aerovdc_runtime::link::simple_pose::SimplePose;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&knob, datagram)) = data.split_first() else {
        return;
    };
    let version = NatNetVersion {
        major: 2 + knob % 4,
        minor: (knob / 4) % 3,
    };
    if let Ok(frame) = natnet::decode(datagram, version) {
        assert!(frame.rigid_bodies.len() * natnet::RIGID_BODY_BYTES <= datagram.len());
        let wire = natnet::encode(&frame, 0.0, version).expect("a decoded frame re-encodes");
        let again = natnet::decode(&wire, version).expect("an encoded frame decodes");
        assert_eq!(natnet::encode(&again, 0.0, version).as_ref(), Ok(&wire));
    }
    if let Ok(pose) = SimplePose::decode(datagram) {
        assert_eq!(pose.encode().map(|b| b.to_vec()), Ok(datagram.to_vec()));
    }
});
