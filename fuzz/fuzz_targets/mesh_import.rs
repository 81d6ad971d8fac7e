//! `import_mesh`: a user's custom object, as glTF, GLB or OBJ. An accepted mesh has finite
//! vertices and in-range triangles.
#![no_main]

use interdreamer_core::object::import_mesh;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((mesh, _format)) = import_mesh(data) {
        let n = mesh.positions().len();
        assert!(mesh.positions().iter().all(|v| v.is_finite()));
        assert!(mesh.triangles().iter().flatten().all(|&i| (i as usize) < n));
    }
});
