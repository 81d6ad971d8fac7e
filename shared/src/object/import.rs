//! Importing a user's own object mesh (glTF 2.0 / GLB, or Wavefront OBJ) from bytes.
//!
//! Limits: at most [`MAX_IMPORT_BYTES`] of input, [`MAX_TRIANGLES`] triangles and
//! [`MAX_VERTICES`] vertices; only triangle primitives are read; glTF buffers must be the GLB
//! binary chunk or embedded `data:` URIs (external files are refused, the core reads no files).
//! Units are taken as metres (glTF's convention) unless a target height is given. The mesh is
//! placed upright in the object frame: centred on x and z with its bottom on y = 0. The SDF sign is
//! exact only for closed meshes; an open mesh still gives exact unsigned distances.

use std::collections::HashMap;

use glam::{Mat4, Vec3};
use thiserror::Error;

use super::catalogue::ObjectClass;
use super::model::{ObjectError, ObjectModel};
use crate::geometry::{GeometryError, MAX_TRIANGLES, MAX_VERTICES, TriMesh};

/// The largest file accepted, in bytes.
pub const MAX_IMPORT_BYTES: usize = 64 * 1024 * 1024;
/// The largest extent (metres) of an imported object after scaling.
pub const MAX_IMPORT_EXTENT_M: f32 = 20.0;
/// The smallest extent (metres) of an imported object after scaling.
pub const MIN_IMPORT_EXTENT_M: f32 = 1e-3;

/// Which format the bytes were read as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImportFormat {
    Glb,
    GltfJson,
    Obj,
}

/// Why an import was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ImportError {
    #[error("file is empty")]
    Empty,
    #[error("file is {0} bytes, more than the limit of {MAX_IMPORT_BYTES}")]
    TooLarge(usize),
    #[error("unrecognised format: expected glTF/GLB or OBJ")]
    UnknownFormat,
    #[error("invalid glTF: {0}")]
    Gltf(String),
    #[error("glTF buffer {0} refers to an external file; embed it (GLB or a data: URI)")]
    ExternalUri(usize),
    #[error("glTF accessor {0} reads outside its buffer")]
    AccessorOutOfBounds(usize),
    #[error("invalid OBJ at line {line}: {message}")]
    Obj { line: usize, message: String },
    #[error("the file has no triangles")]
    NoTriangles,
    #[error("the file has more than {MAX_TRIANGLES} triangles")]
    TooManyTriangles,
    #[error("the file has more than {MAX_VERTICES} vertices")]
    TooManyVertices,
    #[error("the mesh extent {0} m is outside {MIN_IMPORT_EXTENT_M}..{MAX_IMPORT_EXTENT_M} m")]
    BadExtent(f32),
    #[error("bad target height {0} m")]
    BadTargetHeight(f32),
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Object(#[from] ObjectError),
}

/// Reads a mesh from glTF/GLB or OBJ bytes, in the file's own frame and units, with exactly
/// coincident vertices welded.
pub fn import_mesh(bytes: &[u8]) -> Result<(TriMesh, ImportFormat), ImportError> {
    if bytes.is_empty() {
        return Err(ImportError::Empty);
    }
    if bytes.len() > MAX_IMPORT_BYTES {
        return Err(ImportError::TooLarge(bytes.len()));
    }
    let (format, positions, triangles) = if bytes.starts_with(b"glTF") {
        let (p, t) = read_gltf(bytes)?;
        (ImportFormat::Glb, p, t)
    } else if bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{') {
        let (p, t) = read_gltf(bytes)?;
        (ImportFormat::GltfJson, p, t)
    } else {
        let text = core::str::from_utf8(bytes).map_err(|_| ImportError::UnknownFormat)?;
        let (p, t) = read_obj(text)?;
        (ImportFormat::Obj, p, t)
    };
    if triangles.is_empty() {
        return Err(ImportError::NoTriangles);
    }
    let (positions, triangles) = weld_exact(&positions, &triangles);
    if triangles.is_empty() {
        return Err(ImportError::NoTriangles);
    }
    Ok((TriMesh::new(positions, triangles)?, format))
}

/// Imports a user's object: reads the mesh ([`import_mesh`]), scales it uniformly to
/// `target_height_m` if given, places it upright (centred on x/z, bottom on y = 0) and builds
/// its SDF and surface samples. The mass is estimated from the enclosed volume at 400 kg/m³
/// (clamped to 0.1..200 kg); friction is 0.5.
pub fn import_object(
    bytes: &[u8],
    name: &str,
    class: ObjectClass,
    target_height_m: Option<f32>,
) -> Result<ObjectModel, ImportError> {
    let (mesh, _) = import_mesh(bytes)?;
    let bb = mesh.aabb();
    let scale = match target_height_m {
        Some(h) if h.is_finite() && h > 0.0 => {
            let height = bb.size().y;
            if height <= 0.0 {
                return Err(ImportError::BadExtent(height));
            }
            h / height
        }
        Some(h) => return Err(ImportError::BadTargetHeight(h)),
        None => 1.0,
    };
    let extent = bb.size().max_element() * scale;
    if !(MIN_IMPORT_EXTENT_M..=MAX_IMPORT_EXTENT_M).contains(&extent) {
        return Err(ImportError::BadExtent(extent));
    }
    let offset = Vec3::new(bb.center().x, bb.min.y, bb.center().z);
    let (positions, triangles) = mesh.into_parts();
    let positions = positions.iter().map(|&p| (p - offset) * scale).collect();
    let mesh = TriMesh::new(positions, triangles)?;
    let volume = mesh.volume().abs();
    let mass = (volume * 400.0).clamp(0.1, 200.0);
    let name = if name.trim().is_empty() {
        "custom object"
    } else {
        name.trim()
    };
    Ok(ObjectModel::from_mesh(name, name, class, mesh, mass, 0.5)?)
}

/// Merges vertices with bit-identical positions and drops triangles that collapse.
fn weld_exact(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut map: HashMap<[u32; 3], u32> = HashMap::new();
    let mut remap = Vec::with_capacity(positions.len());
    let mut out = Vec::new();
    for p in positions {
        let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let next = out.len() as u32;
        let idx = *map.entry(key).or_insert(next);
        if idx == next {
            out.push(*p);
        }
        remap.push(idx);
    }
    let tris = triangles
        .iter()
        .filter_map(|t| {
            let a = *remap.get(t[0] as usize)?;
            let b = *remap.get(t[1] as usize)?;
            let c = *remap.get(t[2] as usize)?;
            (a != b && b != c && a != c).then_some([a, b, c])
        })
        .collect();
    (out, tris)
}

type Soup = (Vec<Vec3>, Vec<[u32; 3]>);

/// Checks that every accessor a mesh primitive names exists, before the `gltf` crate validates
/// the document: its validation indexes the accessor of `POSITION` without a bounds check and
/// panics on a file that names a missing one (found by `fuzz/fuzz_targets/mesh_import.rs`).
fn check_primitive_accessors(bytes: &[u8]) -> Result<(), ImportError> {
    let glb;
    let json: &[u8] = if bytes.starts_with(b"glTF") {
        glb = gltf::Glb::from_slice(bytes).map_err(|e| ImportError::Gltf(e.to_string()))?;
        &glb.json
    } else {
        bytes
    };
    let root: serde_json::Value =
        serde_json::from_slice(json).map_err(|e| ImportError::Gltf(e.to_string()))?;
    let accessors = root
        .get("accessors")
        .and_then(|a| a.as_array())
        .map_or(0, Vec::len);
    let primitives = root
        .get("meshes")
        .and_then(|m| m.as_array())
        .into_iter()
        .flatten()
        .filter_map(|mesh| mesh.get("primitives").and_then(|p| p.as_array()))
        .flatten();
    for primitive in primitives {
        let attributes = primitive
            .get("attributes")
            .and_then(|a| a.as_object())
            .into_iter()
            .flat_map(|a| a.values());
        let targets = primitive
            .get("targets")
            .and_then(|t| t.as_array())
            .into_iter()
            .flatten()
            .filter_map(|t| t.as_object())
            .flat_map(|t| t.values());
        for index in attributes.chain(targets).chain(primitive.get("indices")) {
            if let Some(i) = index.as_u64()
                && i >= accessors as u64
            {
                return Err(ImportError::Gltf(format!(
                    "a mesh primitive names accessor {i}, but the file has {accessors}"
                )));
            }
        }
    }
    Ok(())
}

/// Reads every triangle primitive of a glTF (JSON or GLB) with its node transforms applied.
fn read_gltf(bytes: &[u8]) -> Result<Soup, ImportError> {
    check_primitive_accessors(bytes)?;
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| ImportError::Gltf(e.to_string()))?;
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for buffer in gltf.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                ImportError::Gltf("buffer refers to a missing GLB binary chunk".into())
            })?,
            gltf::buffer::Source::Uri(uri) => match uri.strip_prefix("data:") {
                Some(rest) => {
                    let b64 = rest
                        .split_once(";base64,")
                        .map(|(_, d)| d)
                        .ok_or_else(|| ImportError::Gltf("data URI is not base64".into()))?;
                    decode_base64(b64)
                        .ok_or_else(|| ImportError::Gltf("bad base64 in data URI".into()))?
                }
                None => return Err(ImportError::ExternalUri(buffer.index())),
            },
        };
        if data.len() < buffer.length() {
            return Err(ImportError::Gltf(format!(
                "buffer {} has {} bytes, declares {}",
                buffer.index(),
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let roots: Vec<gltf::Node> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => gltf.nodes().collect(),
    };
    let mut stack: Vec<(gltf::Node, Mat4, usize)> =
        roots.into_iter().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 64 {
            return Err(ImportError::Gltf("node hierarchy deeper than 64".into()));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    continue;
                }
                read_primitive(&prim, &buffers, world, &mut positions, &mut triangles)?;
            }
        }
        for child in node.children() {
            stack.push((child, world, depth + 1));
        }
    }
    Ok((positions, triangles))
}

/// Checks that an accessor's reads stay inside its buffer (the `gltf` reader trusts them).
fn check_accessor(acc: &gltf::Accessor, buffers: &[Vec<u8>]) -> Result<(), ImportError> {
    let bad = ImportError::AccessorOutOfBounds(acc.index());
    let view = acc
        .view()
        .ok_or_else(|| ImportError::Gltf(format!("accessor {} has no buffer view", acc.index())))?;
    let buf = buffers.get(view.buffer().index()).ok_or(bad.clone())?;
    let view_end = view
        .offset()
        .checked_add(view.length())
        .ok_or(bad.clone())?;
    if view_end > buf.len() {
        return Err(bad);
    }
    // The `gltf` reader computes `count - 1`, asserts `stride >= size` in debug builds and
    // does not bound sparse substitutions: refuse all three here (the first found by fuzzing).
    if acc.count() == 0 {
        return Err(ImportError::Gltf(format!(
            "accessor {} is empty",
            acc.index()
        )));
    }
    if acc.sparse().is_some() {
        return Err(ImportError::Gltf(format!(
            "accessor {} is sparse, which is not supported",
            acc.index()
        )));
    }
    let elem = acc.size();
    if view.stride().is_some_and(|s| s < elem) {
        return Err(ImportError::Gltf(format!(
            "accessor {}: its buffer view's stride is smaller than an element",
            acc.index()
        )));
    }
    let stride = view.stride().unwrap_or(elem);
    let last = (acc.count() - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(acc.offset()))
        .and_then(|x| x.checked_add(elem))
        .ok_or(bad.clone())?;
    if last > view.length() {
        return Err(bad);
    }
    Ok(())
}

fn read_primitive(
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    world_from_node: Mat4,
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
) -> Result<(), ImportError> {
    let pos_acc = prim
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| ImportError::Gltf("primitive has no POSITION".into()))?;
    if pos_acc.dimensions() != gltf::accessor::Dimensions::Vec3
        || pos_acc.data_type() != gltf::accessor::DataType::F32
    {
        return Err(ImportError::Gltf("POSITION must be float VEC3".into()));
    }
    check_accessor(&pos_acc, buffers)?;
    if positions.len() + pos_acc.count() > MAX_VERTICES {
        return Err(ImportError::TooManyVertices);
    }
    if let Some(idx) = prim.indices() {
        if idx.dimensions() != gltf::accessor::Dimensions::Scalar
            || !matches!(
                idx.data_type(),
                gltf::accessor::DataType::U8
                    | gltf::accessor::DataType::U16
                    | gltf::accessor::DataType::U32
            )
        {
            return Err(ImportError::Gltf(
                "indices must be unsigned integer scalars".into(),
            ));
        }
        check_accessor(&idx, buffers)?;
        if idx.count() / 3 + triangles.len() > MAX_TRIANGLES {
            return Err(ImportError::TooManyTriangles);
        }
    } else if pos_acc.count() / 3 + triangles.len() > MAX_TRIANGLES {
        return Err(ImportError::TooManyTriangles);
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
    let base = positions.len() as u32;
    let read = reader
        .read_positions()
        .ok_or_else(|| ImportError::Gltf("cannot read POSITION".into()))?;
    let mut count = 0u32;
    for p in read {
        let p = world_from_node.transform_point3(Vec3::from_array(p));
        positions.push(p);
        count += 1;
    }
    let flip = world_from_node.determinant() < 0.0;
    let mut push = |a: u32, b: u32, c: u32| -> Result<(), ImportError> {
        if a >= count || b >= count || c >= count {
            return Err(ImportError::Geometry(GeometryError::IndexOutOfRange {
                triangle: triangles.len(),
                index: a.max(b).max(c),
                vertex_count: count as usize,
            }));
        }
        let t = if flip {
            [base + a, base + c, base + b]
        } else {
            [base + a, base + b, base + c]
        };
        triangles.push(t);
        Ok(())
    };
    match reader.read_indices() {
        Some(indices) => {
            let all: Vec<u32> = indices.into_u32().collect();
            for t in all.chunks_exact(3) {
                push(t[0], t[1], t[2])?;
            }
        }
        None => {
            for i in 0..count / 3 {
                push(3 * i, 3 * i + 1, 3 * i + 2)?;
            }
        }
    }
    Ok(())
}

/// Standard base64 (with or without padding); `None` on a bad character.
fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    let mut acc = 0u32;
    let mut bits = 0u32;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            b'\r' | b'\n' | b' ' => continue,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// A small Wavefront OBJ reader: `v x y z` and `f` polygons (fan-triangulated; `i`, `i/t`,
/// `i/t/n`, `i//n`, negative indices). Faces of fewer than three vertices and every other
/// statement are ignored.
fn read_obj(text: &str) -> Result<Soup, ImportError> {
    let mut positions: Vec<Vec3> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut seen_geometry = false;
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let err = |message: &str| ImportError::Obj {
            line: line_no,
            message: message.to_string(),
        };
        let mut parts = line.split_whitespace();
        match parts.next() {
            Some("v") => {
                seen_geometry = true;
                let mut c = [0.0f32; 3];
                for slot in &mut c {
                    let s = parts
                        .next()
                        .ok_or_else(|| err("vertex needs 3 coordinates"))?;
                    *slot = s
                        .parse()
                        .map_err(|_| err("vertex coordinate is not a number"))?;
                }
                let p = Vec3::from_array(c);
                if !p.is_finite() {
                    return Err(err("vertex coordinate is not finite"));
                }
                if positions.len() >= MAX_VERTICES {
                    return Err(ImportError::TooManyVertices);
                }
                positions.push(p);
            }
            Some("f") => {
                seen_geometry = true;
                let mut poly: Vec<u32> = Vec::new();
                for tok in parts {
                    let first = tok.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| err("face index is not an integer"))?;
                    let n = positions.len() as i64;
                    let idx = if i > 0 { i - 1 } else { n + i };
                    if i == 0 || idx < 0 || idx >= n {
                        return Err(ImportError::Geometry(GeometryError::IndexOutOfRange {
                            triangle: triangles.len(),
                            index: i.clamp(0, i64::from(u32::MAX)) as u32,
                            vertex_count: positions.len(),
                        }));
                    }
                    poly.push(idx as u32);
                }
                // Real exporters write two-vertex "faces" (edges); they hold no triangle.
                if let Some((&a, rest)) = poly.split_first() {
                    for w in rest.windows(2) {
                        if triangles.len() >= MAX_TRIANGLES {
                            return Err(ImportError::TooManyTriangles);
                        }
                        triangles.push([a, w[0], w[1]]);
                    }
                }
            }
            _ => {}
        }
    }
    if !seen_geometry {
        return Err(ImportError::UnknownFormat);
    }
    Ok((positions, triangles))
}
