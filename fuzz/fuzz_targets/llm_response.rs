//! `parse_llm_response`: whatever an LLM (or whoever answers on its URL) sends. An accepted
//! plan must be valid.
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)] // each target uses one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    checks::llm_response(data);
});
