//! What each fuzz target checks of one input, shared by the libFuzzer targets
//! (`fuzz/fuzz_targets/*.rs`) and by the corpus replay on stable (`shared/tests/fuzz_corpus.rs`),
//! so that both run exactly the same checks. Each function panics when a parser breaks its
//! contract, and returns whether the input was accepted.

use interdreamer_core::body::BodyModel;
use interdreamer_core::dataset::npz::Npz;
use interdreamer_core::motion::import::bvh;
use interdreamer_core::object::import_mesh;
use interdreamer_core::plan::parse_llm_response;
use interdreamer_core::retrieval::ContactMapDb;
use interdreamer_core::sequence::Sequence;

/// `Sequence::from_json`: anything it accepts survives a write and reads back unchanged.
pub fn sequence_json(data: &[u8]) -> bool {
    let Some(Ok(sequence)) = std::str::from_utf8(data).ok().map(Sequence::from_json) else {
        return false;
    };
    let again = Sequence::from_json(&sequence.to_json()).expect("a written sequence reads back");
    assert_eq!(again.fingerprint(), sequence.fingerprint());
    true
}

/// `parse_llm_response`: an accepted plan is valid.
pub fn llm_response(data: &[u8]) -> bool {
    let Some(Ok(plan)) = std::str::from_utf8(data).ok().map(parse_llm_response) else {
        return false;
    };
    plan.validate().expect("an accepted plan is valid");
    true
}

/// `import_mesh`: an accepted mesh has finite vertices and in-range triangles.
pub fn mesh_import(data: &[u8]) -> bool {
    let Ok((mesh, _format)) = import_mesh(data) else {
        return false;
    };
    let n = mesh.positions().len();
    assert!(mesh.positions().iter().all(|v| v.is_finite()));
    assert!(mesh.triangles().iter().flatten().all(|&i| (i as usize) < n));
    true
}

/// The BVH parser: no panic.
pub fn bvh_import(data: &[u8]) -> bool {
    std::str::from_utf8(data).is_ok_and(|text| bvh::parse(text).is_ok())
}

/// The `.npz` reader: every array the importers ask for has as many values as its shape says.
pub fn npz_import(data: &[u8]) -> bool {
    let Ok(mut npz) = Npz::new(data) else {
        return false;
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
            assert_eq!(array.data.len(), len, "{key}");
        }
    }
    true
}

/// The body asset decoder: no panic.
pub fn body_asset(data: &[u8]) -> bool {
    BodyModel::from_bytes(data).is_ok()
}

/// The contact-map database: a decoded database encodes, and decodes again to the same one.
pub fn contact_maps(data: &[u8]) -> bool {
    let Ok(db) = ContactMapDb::decode(data) else {
        return false;
    };
    let bytes = db.encode().expect("a decoded database encodes");
    let again = ContactMapDb::decode(&bytes).expect("an encoded database decodes");
    assert_eq!(again.fingerprint().ok(), db.fingerprint().ok());
    true
}
