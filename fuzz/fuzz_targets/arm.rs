//! The arm-MCU stream parser on arbitrary bytes: frames or counted rejects, never a panic. The
//! counters balance, and every frame that decodes as a message re-encodes to the same frame.
//! `cargo +nightly fuzz run arm` (the first byte sets the payload limit and the read split).
#![no_main]

use aerovdc_runtime::link::arm::{ArmFraming, ArmParser};
use aerovdc_runtime::link::arm_messages::ArmMessage;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&knob, bytes)) = data.split_first() else {
        return;
    };
    let mut parser = ArmParser::new(ArmFraming::new(usize::from(knob)));
    let cut = usize::from(knob) % (bytes.len() + 1);
    let mut frames = Vec::new();
    for chunk in [&bytes[..cut], &bytes[cut..]] {
        frames.extend(parser.feed(chunk).filter_map(Result::ok));
    }
    let s = parser.stats();
    assert_eq!(s.bytes_received, bytes.len() as u64);
    assert_eq!(
        s.bytes_received,
        s.bytes_in_frames + s.bytes_discarded + parser.buffered() as u64
    );
    assert_eq!(s.frames as usize, frames.len());
    for frame in &frames {
        let wire = frame.encode().expect("a parsed frame re-encodes");
        let again: Vec<_> = ArmParser::default().feed(&wire).collect();
        assert_eq!(again, [Ok(frame.clone())]);
        if let Ok(message) = ArmMessage::from_frame(frame) {
            assert_eq!(message.to_frame().as_ref(), Ok(frame));
        }
    }
});
