//! `Sequence::from_json`: share bodies and files from anyone. Anything it accepts must survive
//! a write and read back unchanged.
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)] // each target uses one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    checks::sequence_json(data);
});
