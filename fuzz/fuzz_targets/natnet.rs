//! The NatNet decoders (frames of data, server info, data descriptions) and the "AVP1" pose
//! decoder on arbitrary datagrams: a value or an error, never a panic or a huge allocation. A
//! decoded frame re-encodes, and the re-encoding is a fixed point of decode ∘ encode (compared
//! as bytes, so NaNs compare). `cargo +nightly fuzz run natnet` (the first byte picks the
//! bitstream version, 3.0 to 4.4 and some unsupported ones).
#![no_main]

use aerovdc_runtime::link::natnet::{self, NatNetVersion};
use aerovdc_runtime::link::natnet_command;
use aerovdc_runtime::link::simple_pose::SimplePose;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&knob, datagram)) = data.split_first() else {
        return;
    };
    let version = NatNetVersion {
        major: 2 + knob % 4,
        minor: (knob / 4) % 6,
    };
    if let Ok(view) = natnet::decode_frame(datagram, version) {
        assert!(view.counts.rigid_bodies * natnet::RIGID_BODY_BYTES <= datagram.len());
        let frame = view.to_frame();
        let wire = natnet::encode(&frame, 0.0, version).expect("a decoded frame re-encodes");
        let again = natnet::decode(&wire, version).expect("an encoded frame decodes");
        assert_eq!(natnet::encode(&again, 0.0, version).as_ref(), Ok(&wire));
    }
    let _ = natnet_command::find_rigid_body(datagram, version, "drone");
    let _ = natnet_command::decode_server_info(datagram);
    if let Ok(pose) = SimplePose::decode(datagram) {
        assert_eq!(pose.encode().map(|b| b.to_vec()), Ok(datagram.to_vec()));
    }
});
