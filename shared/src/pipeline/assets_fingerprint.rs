//! The fingerprint of the assets that decide what the pipeline makes: the body, the objects,
//! the retrieval's contact maps and the two world models the browser runs. It is part of
//! [`super::MODEL_VERSION`], so a regenerate link made with other weights says so instead of
//! making a different sequence under the same version.
//!
//! No IO here: the build script (`shared/build.rs`) reads the files and includes this module, and
//! a test recomputes the fingerprint from the files to check the one compiled in.

/// The assets (paths under `static/assets/`) whose bytes make the fingerprint, besides every
/// `objects/*.idob` ([`OBJECTS_DIR`]).
pub const VERSIONED_ASSETS: [&str; 4] = [
    "body.bin",
    "retrieval/contact_maps.idcm",
    "models/world_contact_vertices_h1f15.onnx",
    "models/world_contact_vertices_h4f12.onnx",
];

/// The folder (under `static/assets/`) whose `.idob` files all count.
pub const OBJECTS_DIR: &str = "objects";

/// The sorted names (under `static/assets/`) of the fingerprinted files, given the file names
/// found in [`OBJECTS_DIR`]: [`VERSIONED_ASSETS`] and every `.idob` among them.
pub fn versioned_names(object_files: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut names: Vec<String> = VERSIONED_ASSETS.iter().map(|s| s.to_string()).collect();
    names.extend(
        object_files
            .into_iter()
            .filter(|n| n.ends_with(".idob"))
            .map(|n| format!("{OBJECTS_DIR}/{n}")),
    );
    names.sort();
    names
}

/// FNV-1a over each file's name, length and bytes, in the order given (sort the names first);
/// `None` for a file that could not be read counts as such.
pub fn fingerprint<'a>(files: impl IntoIterator<Item = (&'a str, Option<&'a [u8]>)>) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h = OFFSET;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(PRIME);
        }
    };
    for (name, bytes) in files {
        eat(name.as_bytes());
        eat(&[0]);
        match bytes {
            Some(bytes) => {
                eat(&(bytes.len() as u64).to_le_bytes());
                eat(bytes);
            }
            None => eat(b"missing"),
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_byte_name_or_missing_file_changes_the_fingerprint() {
        let a = fingerprint([("body.bin", Some(&b"abc"[..])), ("x.onnx", Some(&b"d"[..]))]);
        assert_eq!(
            a,
            fingerprint([("body.bin", Some(&b"abc"[..])), ("x.onnx", Some(&b"d"[..]))])
        );
        for other in [
            fingerprint([("body.bin", Some(&b"abd"[..])), ("x.onnx", Some(&b"d"[..]))]),
            fingerprint([("body.bin", Some(&b"ab"[..])), ("x.onnx", Some(&b"cd"[..]))]),
            fingerprint([("body.bin", Some(&b"abc"[..])), ("y.onnx", Some(&b"d"[..]))]),
            fingerprint([("body.bin", Some(&b"abc"[..])), ("x.onnx", None)]),
            fingerprint([("body.bin", Some(&b"abc"[..]))]),
        ] {
            assert_ne!(a, other);
        }
    }
}
