//! The body asset decoder (`body.bin`, or a converted SMPL model).
#![no_main]

use interdreamer_core::body::BodyModel;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = BodyModel::from_bytes(data);
});
