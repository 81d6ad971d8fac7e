//! Importing custom objects from glTF/GLB and OBJ bytes that the tests generate, valid and broken.

use glam::Vec3;
use interdreamer_core::geometry::{GeometryError, MAX_TRIANGLES};
use interdreamer_core::object::{
    ImportError, ImportFormat, ObjectClass, import_mesh, import_object,
};

/// A closed unit cube (side 2 cm scaled by `s`) as OBJ text with quads.
fn cube_obj(s: f32) -> String {
    let mut t = String::from("# cube\no cube\n");
    for z in [-1.0, 1.0] {
        for y in [-1.0, 1.0] {
            for x in [-1.0, 1.0] {
                t.push_str(&format!("v {} {} {}\n", x * s, y * s + 1.0, z * s));
            }
        }
    }
    // vertex index = 1 + x + 2y + 4z
    t.push_str("vn 0 0 1\nvt 0 0\n");
    for f in [
        "1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6",
    ] {
        let face: Vec<String> = f.split(' ').map(|i| format!("{i}/1/1")).collect();
        t.push_str(&format!("f {}\n", face.join(" ")));
    }
    t
}

/// The same cube as glTF pieces: positions (f32 xyz) and u16 indices.
fn cube_buffers(s: f32) -> (Vec<u8>, usize, usize) {
    let mut bin = Vec::new();
    for z in [-1.0f32, 1.0] {
        for y in [-1.0f32, 1.0] {
            for x in [-1.0f32, 1.0] {
                for c in [x * s, y * s, z * s] {
                    bin.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
    }
    let pos_len = bin.len();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    for q in quads {
        for i in [q[0], q[1], q[2], q[0], q[2], q[3]] {
            bin.extend_from_slice(&(i as u16).to_le_bytes());
        }
    }
    (bin, pos_len, 36)
}

fn gltf_json(
    buffer_uri: Option<&str>,
    byte_len: usize,
    pos_len: usize,
    index_count: usize,
    translation_y: f32,
) -> String {
    let uri = buffer_uri
        .map(|u| format!(r#""uri":"{u}","#))
        .unwrap_or_default();
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"mesh":0,"translation":[0,{translation_y},0]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"buffers":[{{{uri}"byteLength":{byte_len}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pos_len}}},{{"buffer":0,"byteOffset":{pos_len},"byteLength":{ilen}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3","min":[-1,-1,-1],"max":[1,1,1]}},
{{"bufferView":1,"componentType":5123,"count":{index_count},"type":"SCALAR"}}]}}"#,
        ilen = index_count * 2
    )
}

fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for i in 0..4 {
            if i <= c.len() {
                s.push(A[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[test]
fn obj_cube_imports_closed_upright_with_a_working_sdf() {
    let (mesh, format) = import_mesh(cube_obj(0.1).as_bytes()).unwrap();
    assert_eq!(format, ImportFormat::Obj);
    assert_eq!(mesh.positions().len(), 8);
    assert_eq!(mesh.triangles().len(), 12);
    assert!((mesh.volume() - 0.008).abs() < 1e-6);
    let obj = import_object(
        cube_obj(0.1).as_bytes(),
        "my cube",
        ObjectClass::HandHeld,
        None,
    )
    .unwrap();
    assert_eq!(obj.id, "my cube");
    assert_eq!(obj.category, None);
    let bb = obj.mesh.aabb();
    assert!(bb.min.y.abs() < 1e-6 && (bb.size() - Vec3::splat(0.2)).length() < 1e-5);
    assert!(obj.sdf.signed_distance(Vec3::new(0.0, 0.1, 0.0)) < -0.099);
    assert!((obj.sdf.signed_distance(Vec3::new(0.0, 0.3, 0.0)) - 0.1).abs() < 1e-5);
    assert!((obj.mass_kg - 0.008 * 400.0).abs() < 1e-3);
    // A target height scales uniformly.
    let tall = import_object(
        cube_obj(0.1).as_bytes(),
        "c",
        ObjectClass::TwoHanded,
        Some(0.5),
    )
    .unwrap();
    assert!((tall.size() - Vec3::splat(0.5)).length() < 1e-4);
}

#[test]
fn glb_and_embedded_gltf_import_with_node_transforms() {
    let (bin, pos_len, n) = cube_buffers(0.25);
    let json = gltf_json(None, bin.len(), pos_len, n, 2.0);
    let bytes = glb(&json, &bin);
    let (mesh, format) = import_mesh(&bytes).unwrap();
    assert_eq!(format, ImportFormat::Glb);
    assert_eq!(mesh.triangles().len(), 12);
    assert!(
        (mesh.aabb().min.y - 1.75).abs() < 1e-6,
        "node translation applied"
    );
    assert!((mesh.volume() - 0.125).abs() < 1e-5);

    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let json = gltf_json(Some(&uri), bin.len(), pos_len, n, 0.0);
    let (mesh, format) = import_mesh(json.as_bytes()).unwrap();
    assert_eq!(format, ImportFormat::GltfJson);
    assert!((mesh.volume() - 0.125).abs() < 1e-5);
    let obj = import_object(json.as_bytes(), "crate", ObjectClass::Pushable, None).unwrap();
    assert!(obj.sdf.signed_distance(Vec3::new(0.0, 0.25, 0.0)) < -0.24);
}

#[test]
fn broken_files_give_clear_errors() {
    assert_eq!(import_mesh(b"").unwrap_err(), ImportError::Empty);
    assert_eq!(
        import_mesh(&[0xFF, 0xD8, 0xFF, 0xE0, 1, 2]).unwrap_err(),
        ImportError::UnknownFormat
    );
    assert_eq!(
        import_mesh(b"hello world\nthis is not a mesh\n").unwrap_err(),
        ImportError::UnknownFormat
    );
    // Wrong magic / truncated GLB.
    let (bin, pos_len, n) = cube_buffers(0.25);
    let good = glb(&gltf_json(None, bin.len(), pos_len, n, 0.0), &bin);
    let mut wrong_magic = good.clone();
    wrong_magic[..4].copy_from_slice(b"glTX");
    assert!(import_mesh(&wrong_magic).is_err());
    for cut in [4, 12, 20, 100, good.len() - 10] {
        assert!(import_mesh(&good[..cut]).is_err(), "truncated at {cut}");
    }
    // An accessor reading past its buffer.
    let lying = glb(
        &gltf_json(None, bin.len(), pos_len, n + 30, 0.0).replace(
            &format!("\"byteLength\":{}}}]", 2 * n),
            &format!("\"byteLength\":{}}}]", 2 * (n + 30)),
        ),
        &bin,
    );
    assert!(import_mesh(&lying).is_err());
    // External URIs are refused.
    let ext = gltf_json(Some("cube.bin"), bin.len(), pos_len, n, 0.0);
    assert_eq!(
        import_mesh(ext.as_bytes()).unwrap_err(),
        ImportError::ExternalUri(0)
    );
    // Malformed JSON.
    assert!(matches!(
        import_mesh(b"{\"asset\": ").unwrap_err(),
        ImportError::Gltf(_)
    ));
    // OBJ: no triangles, NaN, out-of-range index, bad number.
    assert_eq!(
        import_mesh(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap_err(),
        ImportError::NoTriangles
    );
    assert!(matches!(
        import_mesh(b"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n").unwrap_err(),
        ImportError::Obj { line: 2, .. }
    ));
    assert!(matches!(
        import_mesh(b"v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n").unwrap_err(),
        ImportError::Obj { line: 2, .. }
    ));
    assert!(matches!(
        import_mesh(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err(),
        ImportError::Geometry(GeometryError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        import_mesh(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n").unwrap_err(),
        ImportError::Obj { line: 4, .. }
    ));
    assert_eq!(
        import_mesh(b"v 0 0 0\nv 1 0 0\nf 1 2\n").unwrap_err(),
        ImportError::NoTriangles
    );
    // Only degenerate triangles.
    assert_eq!(
        import_mesh(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\n").unwrap_err(),
        ImportError::NoTriangles
    );
    // Over the triangle limit (a fan of MAX_TRIANGLES + 1 triangles).
    let mut big = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    let tri = "f 1 2 3\n";
    big.reserve(tri.len() * (MAX_TRIANGLES + 1));
    for _ in 0..=MAX_TRIANGLES {
        big.push_str(tri);
    }
    assert_eq!(
        import_mesh(big.as_bytes()).unwrap_err(),
        ImportError::TooManyTriangles
    );
    // Extent limits and bad target heights.
    assert!(matches!(
        import_object(
            cube_obj(50.0).as_bytes(),
            "huge",
            ObjectClass::Pushable,
            None
        )
        .unwrap_err(),
        ImportError::BadExtent(_)
    ));
    assert!(matches!(
        import_object(
            cube_obj(0.1).as_bytes(),
            "c",
            ObjectClass::Pushable,
            Some(f32::NAN)
        )
        .unwrap_err(),
        ImportError::BadTargetHeight(_)
    ));
}
