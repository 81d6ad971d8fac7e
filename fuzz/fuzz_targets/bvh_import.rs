//! The BVH importer's parser: motion files from anyone.
#![no_main]

use interdreamer_core::motion::import::bvh;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = bvh::parse(text);
});
