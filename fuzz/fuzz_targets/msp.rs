//! The MSP stream parser on arbitrary bytes: frames or counted rejects, never a panic. The
//! counters balance, every typed decoder accepts or refuses what comes out, and every frame
//! re-encodes to bytes that parse back to it.
//! `cargo +nightly fuzz run msp` (the first byte sets the payload limit and the read split).
#![no_main]

use aerovdc_runtime::link::msp::{MspFraming, MspParser};
use aerovdc_runtime::link::msp_messages::{Analog, Attitude, Motor, MspMessage, RawImu, SetMotor};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&knob, bytes)) = data.split_first() else {
        return;
    };
    let mut parser = MspParser::new(MspFraming::new(usize::from(knob) * 4));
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
        let _ = RawImu::from_frame(frame);
        let _ = Attitude::from_frame(frame);
        let _ = Analog::from_frame(frame);
        let _ = Motor::from_frame(frame);
        let _ = SetMotor::from_frame(frame);
        let wire = frame.encode().expect("a parsed frame re-encodes");
        let again: Vec<_> = MspParser::new(MspFraming::new(usize::from(u16::MAX)))
            .feed(&wire)
            .collect();
        assert_eq!(again, [Ok(frame.clone())]);
    }
});
