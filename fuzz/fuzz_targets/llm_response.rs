//! `parse_llm_response`: whatever an LLM (or whoever answers on its URL) sends. An accepted
//! plan must be valid.
#![no_main]

use interdreamer_core::plan::parse_llm_response;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(plan) = parse_llm_response(text) {
        plan.validate().expect("an accepted plan is valid");
    }
});
