//! The URDF front-end on arbitrary bytes: it must return a model or an error, never panic.
//! `cargo +nightly fuzz run urdf fuzz/corpus/urdf` (seed the corpus with robots/*.urdf).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = aerovdc_codegen::parse_model(text, "fuzz.urdf");
    }
});
