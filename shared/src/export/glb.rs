//! GLB (binary glTF 2.0) export of a sequence: the skinned, animated human and the animated
//! object in one file, for Blender, game engines and three.js.
//!
//! - The human is the body's render mesh (positions, normals, up to four joints and weights per
//!   vertex) skinned to SMPL's 24 joints as a node tree: node `j` is joint `j`, its rest
//!   translation is its offset from its parent (the root's is its rest position plus the root
//!   translation), and each inverse bind matrix undoes the T-pose joint position. This is the
//!   same linear blend skinning as the core's, so a viewer shows what the app shows.
//! - The object is its mesh, with smooth normals, on a node animated by `world_from_object`.
//! - One animation, `interaction`, at the sequence's frame rate: a rotation channel per joint, the
//!   root's translation and the object's translation and rotation, linear interpolation.
//!
//! Units are metres, Y up, as glTF wants; the world frame is the sequence's.

use glam::{Mat4, Quat, Vec3};
use serde_json::{Value, json};

use crate::body::{BodyModel, JOINT_COUNT, JOINT_NAMES, PARENTS};
use crate::object::ObjectModel;
use crate::sequence::Sequence;

/// Errors of the export.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ExportError {
    /// The sequence and the body or object do not go together, or hold nothing to export.
    #[error("export: {0}")]
    Input(String),
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_INT: u32 = 5125;

/// The binary chunk being built, with its buffer views and accessors.
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn align(&mut self) {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
    }

    /// Appends `bytes` as a buffer view (optionally with a target) and returns its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        self.align();
        let mut view = json!({
            "buffer": 0,
            "byteOffset": self.bin.len(),
            "byteLength": bytes.len(),
        });
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }

    fn accessor(&mut self, accessor: Value) -> usize {
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// A float accessor of `kind` (`SCALAR`, `VEC3`, ...) over `values` (`width` floats each),
    /// with min and max when asked (glTF requires them for positions and animation inputs).
    fn floats(
        &mut self,
        values: &[f32],
        width: usize,
        kind: &str,
        target: Option<u32>,
        bounds: bool,
    ) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let count = values.len() / width.max(1);
        let mut accessor = json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": count,
            "type": kind,
        });
        if bounds {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for chunk in values.chunks_exact(width) {
                for (k, v) in chunk.iter().enumerate() {
                    lo[k] = lo[k].min(*v);
                    hi[k] = hi[k].max(*v);
                }
            }
            accessor["min"] = json!(lo);
            accessor["max"] = json!(hi);
        }
        self.accessor(accessor)
    }

    fn indices(&mut self, indices: &[u32]) -> usize {
        let bytes: Vec<u8> = indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        self.accessor(json!({
            "bufferView": view,
            "componentType": UNSIGNED_INT,
            "count": indices.len(),
            "type": "SCALAR",
        }))
    }
}

fn vec3s(values: impl Iterator<Item = Vec3>) -> Vec<f32> {
    values.flat_map(|v| v.to_array()).collect()
}

/// `q` at unit length, as glTF requires of rotations (identity for a degenerate one).
fn unit(q: Quat) -> Quat {
    let n = q.normalize();
    if n.is_finite() { n } else { Quat::IDENTITY }
}

/// Smooth, area-weighted vertex normals of a triangle mesh (unit length; +Y for a vertex no
/// triangle spans).
fn smooth_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let (Some(pa), Some(pb), Some(pc)) = (positions.get(a), positions.get(b), positions.get(c))
        else {
            continue;
        };
        let n = (*pb - *pa).cross(*pc - *pa);
        for i in [a, b, c] {
            normals[i] += n;
        }
    }
    normals
        .into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
        .collect()
}

/// The GLB of `sequence`, drawn with `body` (its render mesh) and `object` (the sequence's
/// object; `None` exactly when the sequence has none).
pub fn sequence_to_glb(
    sequence: &Sequence,
    body: &BodyModel,
    object: Option<&ObjectModel>,
) -> Result<Vec<u8>, ExportError> {
    let frames = sequence.frame_count();
    if frames == 0 {
        return Err(ExportError::Input("the sequence has no frames".into()));
    }
    match (sequence.object.as_deref(), object) {
        (Some(want), Some(o)) if want != o.id => {
            return Err(ExportError::Input(format!(
                "the sequence's object is `{want}`, not `{}`",
                o.id
            )));
        }
        (Some(want), None) => {
            return Err(ExportError::Input(format!(
                "the sequence's object `{want}` was not given"
            )));
        }
        (None, Some(o)) => {
            return Err(ExportError::Input(format!(
                "the sequence has no object, but `{}` was given",
                o.id
            )));
        }
        _ => {}
    }
    let poses = sequence.poses();
    let path = sequence.object_path();
    let object_frames = if object.is_some() { frames } else { 0 };
    if poses.len() != frames || path.len() != object_frames {
        return Err(ExportError::Input(
            "the sequence has frames without a pose".into(),
        ));
    }
    let fps = sequence.fps.max(1) as f32;
    let rest = &body.skeleton.rest_joints;
    let mut b = Builder {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };

    // The body mesh.
    let mesh = &body.render;
    let positions = b.floats(
        &vec3s(mesh.rest_positions().iter().copied()),
        3,
        "VEC3",
        Some(ARRAY_BUFFER),
        true,
    );
    let normals = b.floats(
        &vec3s(
            mesh.rest_normals()
                .iter()
                .map(|n| n.try_normalize().unwrap_or(Vec3::Y)),
        ),
        3,
        "VEC3",
        Some(ARRAY_BUFFER),
        false,
    );
    let mut joints = Vec::with_capacity(mesh.vertex_count() * 4);
    let mut weights = Vec::with_capacity(mesh.vertex_count() * 4);
    for s in mesh.skin() {
        let mut j = [0u8; 4];
        let mut w = [0f32; 4];
        for ((jk, wk), (sj, sw)) in j
            .iter_mut()
            .zip(w.iter_mut())
            .zip(s.joints.iter().zip(&s.weights))
        {
            *jk = *sj;
            *wk = sw.max(0.0);
        }
        let sum: f32 = w.iter().sum();
        if sum > 0.0 {
            for x in &mut w {
                *x /= sum;
            }
        } else {
            w = [1.0, 0.0, 0.0, 0.0];
        }
        // glTF: a joint with zero weight is 0.
        for (jk, wk) in j.iter_mut().zip(&w) {
            if *wk == 0.0 {
                *jk = 0;
            }
        }
        joints.extend_from_slice(&j);
        weights.extend_from_slice(&w);
    }
    let joints_view = b.view(&joints, Some(ARRAY_BUFFER));
    let joints_accessor = b.accessor(json!({
        "bufferView": joints_view,
        "componentType": UNSIGNED_BYTE,
        "count": mesh.vertex_count(),
        "type": "VEC4",
    }));
    let weights_accessor = b.floats(&weights, 4, "VEC4", Some(ARRAY_BUFFER), false);
    let body_indices = b.indices(mesh.indices());

    // The object mesh: (position, normal, index) accessors.
    let object_accessors = object.map(|object| {
        let object_positions: &[Vec3] = object.mesh.positions();
        let object_normals = smooth_normals(object_positions, object.mesh.triangles());
        let position = b.floats(
            &vec3s(object_positions.iter().copied()),
            3,
            "VEC3",
            Some(ARRAY_BUFFER),
            true,
        );
        let normal = b.floats(
            &vec3s(object_normals.into_iter()),
            3,
            "VEC3",
            Some(ARRAY_BUFFER),
            false,
        );
        let indices: Vec<u32> = object.mesh.triangles().iter().flatten().copied().collect();
        (position, normal, b.indices(&indices))
    });

    // The skin.
    let ibms: Vec<f32> = rest
        .iter()
        .flat_map(|j| Mat4::from_translation(-*j).to_cols_array())
        .collect();
    let ibm_accessor = b.floats(&ibms, 16, "MAT4", None, false);

    // The animation.
    let times: Vec<f32> = (0..frames).map(|f| f as f32 / fps).collect();
    let time_accessor = b.floats(&times, 1, "SCALAR", None, true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let mut channel = |b: &mut Builder, node: usize, path: &str, values: Vec<f32>, kind: &str| {
        let width = if kind == "VEC4" { 4 } else { 3 };
        let output = b.floats(&values, width, kind, None, false);
        samplers.push(json!({"input": time_accessor, "output": output, "interpolation": "LINEAR"}));
        channels
            .push(json!({"sampler": samplers.len() - 1, "target": {"node": node, "path": path}}));
    };
    for j in 0..JOINT_COUNT {
        let values = poses
            .iter()
            .flat_map(|p| unit(p.local_rotations[j]).to_array())
            .collect();
        channel(&mut b, j, "rotation", values, "VEC4");
    }
    channel(
        &mut b,
        0,
        "translation",
        vec3s(poses.iter().map(|p| rest[0] + p.root_translation)),
        "VEC3",
    );
    let object_node = JOINT_COUNT + 1;
    if object.is_some() {
        channel(
            &mut b,
            object_node,
            "translation",
            vec3s(path.iter().map(|x| x.translation)),
            "VEC3",
        );
        channel(
            &mut b,
            object_node,
            "rotation",
            path.iter()
                .flat_map(|x| unit(x.rotation).to_array())
                .collect(),
            "VEC4",
        );
    }

    // The nodes: joints 0..24 (first frame's pose), the body mesh, the object.
    let mut nodes = Vec::with_capacity(JOINT_COUNT + 2);
    for j in 0..JOINT_COUNT {
        let translation = match PARENTS[j] {
            None => rest[0] + poses[0].root_translation,
            Some(p) => rest[j] - rest[p],
        };
        let children: Vec<usize> = (0..JOINT_COUNT)
            .filter(|&c| PARENTS[c] == Some(j))
            .collect();
        let mut node = json!({
            "name": JOINT_NAMES[j],
            "translation": translation.to_array(),
            "rotation": unit(poses[0].local_rotations[j]).to_array(),
        });
        if !children.is_empty() {
            node["children"] = json!(children);
        }
        nodes.push(node);
    }
    nodes.push(json!({"name": "human", "mesh": 0, "skin": 0}));
    let mut meshes = vec![json!({"name": "human", "primitives": [{
        "attributes": {"POSITION": positions, "NORMAL": normals, "JOINTS_0": joints_accessor, "WEIGHTS_0": weights_accessor},
        "indices": body_indices,
        "material": 0,
    }]})];
    let mut scene_nodes = vec![0, JOINT_COUNT];
    if let (Some(object), Some((position, normal, indices)), Some(first)) =
        (object, object_accessors, path.first())
    {
        nodes.push(json!({
            "name": object.id,
            "mesh": 1,
            "translation": first.translation.to_array(),
            "rotation": unit(first.rotation).to_array(),
        }));
        meshes.push(json!({"name": object.id, "primitives": [{
            "attributes": {"POSITION": position, "NORMAL": normal},
            "indices": indices,
            "material": 1,
        }]}));
        scene_nodes.push(object_node);
    }

    b.align();
    let document = json!({
        "asset": {"version": "2.0", "generator": format!("interdreamer {}", sequence.generator.version)},
        "scene": 0,
        "scenes": [{"name": sequence.prompt, "nodes": scene_nodes}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [
            {"name": "skin", "pbrMetallicRoughness": {"baseColorFactor": [0.80, 0.62, 0.52, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}},
            {"name": "object", "pbrMetallicRoughness": {"baseColorFactor": [0.35, 0.55, 0.85, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}},
        ],
        "skins": [{"name": "smpl", "joints": (0..JOINT_COUNT).collect::<Vec<_>>(), "inverseBindMatrices": ibm_accessor, "skeleton": 0}],
        "animations": [{"name": "interaction", "samplers": samplers, "channels": channels}],
        "buffers": [{"byteLength": b.bin.len()}],
        "bufferViews": b.views,
        "accessors": b.accessors,
    });
    let mut json_bytes = document.to_string().into_bytes();
    while !json_bytes.len().is_multiple_of(4) {
        json_bytes.push(b' ');
    }
    let total = 12 + 8 + json_bytes.len() + 8 + b.bin.len();
    let total = u32::try_from(total)
        .map_err(|_| ExportError::Input(format!("{total} bytes is too large for GLB")))?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(b.bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b.bin);
    Ok(out)
}
