//! The `.npz` reader (BEHAVE and AMASS files, SMPL models): opens the archive and reads the
//! arrays the importers ask for.
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)] // each target uses one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    checks::npz_import(data);
});
