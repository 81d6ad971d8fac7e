//! `Sequence::from_json`: share bodies and files from anyone. Anything it accepts must survive
//! a write and read back unchanged.
#![no_main]

use interdreamer_core::sequence::Sequence;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(sequence) = Sequence::from_json(text) {
        let again =
            Sequence::from_json(&sequence.to_json()).expect("a written sequence reads back");
        assert_eq!(again.fingerprint(), sequence.fingerprint());
    }
});
