//! The body asset decoder (`body.bin`, or a converted SMPL model).
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)] // each target uses one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    checks::body_asset(data);
});
