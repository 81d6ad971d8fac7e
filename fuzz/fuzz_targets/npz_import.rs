//! The `.npz` reader (BEHAVE and AMASS files, SMPL models): opens the archive and reads the
//! arrays the importers ask for.
#![no_main]

use interdreamer_core::dataset::npz::Npz;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(mut npz) = Npz::new(data) else {
        return;
    };
    for key in [
        "poses",
        "trans",
        "obj_angles",
        "obj_trans",
        "v_template",
        "weights",
        "f",
    ] {
        if let Ok(array) = npz.array(key) {
            let len: usize = array.shape.iter().product();
            assert_eq!(array.data.len(), len);
        }
    }
});
