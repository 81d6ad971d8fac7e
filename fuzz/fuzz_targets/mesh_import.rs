//! `import_mesh`: a user's custom object, as glTF, GLB or OBJ. An accepted mesh has finite
//! vertices and in-range triangles.
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)] // each target uses one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    checks::mesh_import(data);
});
