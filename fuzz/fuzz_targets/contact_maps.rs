//! The contact-map database decoder (served by `/api/retrieval`, read by the page).
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)] // each target uses one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    checks::contact_maps(data);
});
