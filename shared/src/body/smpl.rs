//! Loads a user's own SMPL or SMPL-H model (`.npz` as distributed) into a [`BodyModel`].
//!
//! Keys read: `v_template` (V×3), `shapedirs` (V×3×B), `J_regressor` (J×V, dense), `weights`
//! (V×J), `kintree_table` (2×J), `f` (F×3). `posedirs` is ignored: the body model has no
//! pose-corrective blend shapes (plain linear blend skinning, as SMPL with `pose2rot` off).
//! Other keys are not read, so object arrays elsewhere in the file do no harm.
//!
//! - Shape: `v_shaped = v_template + shapedirs · betas` (missing betas are zero), then
//!   `joints = J_regressor · v_shaped`.
//! - SMPL (J = 24) maps one to one. SMPL-H (J = 52) keeps joints 0..22; the left-hand finger
//!   joints (descendants of `left_wrist`) merge their weights into `left_hand` (22), placed at
//!   the first finger joint whose parent is the left wrist (`left_index1`); the right hand
//!   likewise into `right_hand` (23).
//! - Weights keep the 4 largest influences, renormalised. Part labels follow the dominant weight.
//! - The same mesh serves as render and contact mesh (SMPL's mesh is closed). It has no UVs.
//! - The body frame shift (feet on y = 0, pelvis at x = z = 0) is stored in
//!   [`BodyModel::source_offset`].

use std::io::Read;

use glam::Vec3;

use super::mesh::{BodyMesh, BodyMeshParts, SkinInfluences};
use super::parts::{coarse_masks, dominant_joint};
use super::skeleton::{JOINT_COUNT, PARENTS, Skeleton};
use super::{BodyError, BodyModel};
use crate::dataset::npz::{NpyArray, parse_npy};

/// Which model file the user supplied (only used to name the result; each file holds one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SmplGender {
    #[default]
    Neutral,
    Male,
    Female,
}

/// Options for [`BodyModel::from_smpl_npz`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SmplOptions {
    /// Shape coefficients; at most as many as the file's `shapedirs` has.
    pub betas: Vec<f32>,
    /// Gender of the file, for the model name.
    pub gender: SmplGender,
}

const SMPLH_JOINTS: usize = 52;

fn npz_err(msg: impl Into<String>) -> BodyError {
    BodyError::Npz(msg.into())
}

/// Reads an array `key` from the npz archive.
fn read_array(
    archive: &mut zip::ZipArchive<std::io::Cursor<&[u8]>>,
    key: &str,
) -> Result<NpyArray, BodyError> {
    let name = format!("{key}.npy");
    let mut file = archive
        .by_name(&name)
        .map_err(|e| npz_err(format!("missing key {key}: {e}")))?;
    // Cap the read: SMPL arrays are tens of MB at most.
    let limit = file.size().min(1 << 30);
    let mut bytes = Vec::with_capacity(limit as usize);
    file.by_ref()
        .take(limit)
        .read_to_end(&mut bytes)
        .map_err(|e| npz_err(format!("{key}: cannot read: {e}")))?;
    parse_npy(&bytes, key).map_err(|e| npz_err(e.to_string()))
}

fn expect_shape(a: &NpyArray, key: &str, dims: usize) -> Result<(), BodyError> {
    if a.shape.len() == dims {
        Ok(())
    } else {
        Err(npz_err(format!(
            "{key} has shape {:?}, expected {dims} dimensions",
            a.shape
        )))
    }
}

/// Loads the model (see the module docs).
pub fn load_npz(bytes: &[u8], options: &SmplOptions) -> Result<BodyModel, BodyError> {
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| npz_err(format!("not a zip/npz archive: {e}")))?;
    let v_template = read_array(&mut archive, "v_template")?;
    expect_shape(&v_template, "v_template", 2)?;
    let nv = v_template.shape[0];
    if v_template.shape[1] != 3 || nv == 0 {
        return Err(npz_err("v_template must be V×3 with V > 0"));
    }
    let shapedirs = read_array(&mut archive, "shapedirs")?;
    expect_shape(&shapedirs, "shapedirs", 3)?;
    if shapedirs.shape[0] != nv || shapedirs.shape[1] != 3 {
        return Err(npz_err(format!(
            "shapedirs has shape {:?}",
            shapedirs.shape
        )));
    }
    let nb = shapedirs.shape[2];
    if options.betas.len() > nb {
        return Err(npz_err(format!(
            "{} betas given, the model has {nb} shape directions",
            options.betas.len()
        )));
    }
    if options.betas.iter().any(|b| !b.is_finite()) {
        return Err(npz_err("betas must be finite"));
    }
    let regressor = read_array(&mut archive, "J_regressor")?;
    expect_shape(&regressor, "J_regressor", 2)?;
    let nj = regressor.shape[0];
    if regressor.shape[1] != nv {
        return Err(npz_err(format!(
            "J_regressor has shape {:?}",
            regressor.shape
        )));
    }
    if nj != JOINT_COUNT && nj != SMPLH_JOINTS {
        return Err(npz_err(format!(
            "{nj} joints: only SMPL (24) and SMPL-H (52) are supported"
        )));
    }
    let weights = read_array(&mut archive, "weights")?;
    expect_shape(&weights, "weights", 2)?;
    if weights.shape != [nv, nj] {
        return Err(npz_err(format!("weights has shape {:?}", weights.shape)));
    }
    let kintree = read_array(&mut archive, "kintree_table")?;
    expect_shape(&kintree, "kintree_table", 2)?;
    if kintree.shape != [2, nj] {
        return Err(npz_err(format!(
            "kintree_table has shape {:?}",
            kintree.shape
        )));
    }
    let faces = read_array(&mut archive, "f")?;
    expect_shape(&faces, "f", 2)?;
    if faces.shape[1] != 3 || faces.shape[0] == 0 {
        return Err(npz_err(format!("f has shape {:?}", faces.shape)));
    }

    // Source parents (None for the root: -1 or 2^32-1 as stored).
    let parents: Vec<Option<usize>> = kintree
        .data
        .get(..nj)
        .unwrap_or(&[])
        .iter()
        .map(|&p| {
            if p >= 0.0 && (p as usize) < nj {
                Some(p as usize)
            } else {
                None
            }
        })
        .collect();
    let joint_map = map_joints(&parents)?;

    // Shaped template.
    let mut v_shaped: Vec<[f64; 3]> = Vec::with_capacity(nv);
    for v in 0..nv {
        let mut p = [0f64; 3];
        for (c, pc) in p.iter_mut().enumerate() {
            *pc = v_template.data[v * 3 + c];
            for (b, beta) in options.betas.iter().enumerate() {
                *pc += shapedirs.data[(v * 3 + c) * nb + b] * *beta as f64;
            }
        }
        v_shaped.push(p);
    }
    // Regressed joints.
    let mut src_joints = vec![[0f64; 3]; nj];
    for (j, out) in src_joints.iter_mut().enumerate() {
        let row = &regressor.data[j * nv..(j + 1) * nv];
        for (w, p) in row.iter().zip(&v_shaped) {
            if *w != 0.0 {
                for c in 0..3 {
                    out[c] += w * p[c];
                }
            }
        }
    }
    let mut rest_joints = [Vec3::ZERO; JOINT_COUNT];
    for (ours, src) in joint_map.position_source.iter().enumerate() {
        let p = src_joints[*src];
        rest_joints[ours] = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    }
    let mut positions: Vec<Vec3> = v_shaped
        .iter()
        .map(|p| Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))
        .collect();

    // Body frame: feet on y = 0, pelvis at x = z = 0.
    let min_y = positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let offset = Vec3::new(-rest_joints[0].x, -min_y, -rest_joints[0].z);
    for p in &mut positions {
        *p += offset;
    }
    for j in &mut rest_joints {
        *j += offset;
    }
    if positions.iter().chain(&rest_joints).any(|p| !p.is_finite()) {
        return Err(npz_err("non-finite vertices or joints"));
    }

    // Weights merged onto 24 joints.
    let mut skin = Vec::with_capacity(nv);
    let mut labels = Vec::with_capacity(nv);
    for v in 0..nv {
        let mut dense = [0f32; JOINT_COUNT];
        for (src, ours) in joint_map.weight_target.iter().enumerate() {
            dense[*ours] += weights.data[v * nj + src] as f32;
        }
        labels.push(dominant_joint(&dense));
        skin.push(
            SkinInfluences::from_dense(&dense).map_err(|e| npz_err(format!("vertex {v}: {e}")))?,
        );
    }

    let mut indices = Vec::with_capacity(faces.data.len());
    for &i in &faces.data {
        if i < 0.0 || i >= nv as f64 || i.fract() != 0.0 {
            return Err(npz_err(format!("face index {i} out of range")));
        }
        indices.push(i as u32);
    }
    let normals = vertex_normals(&positions, &indices);
    let coarse = coarse_masks(&labels, &positions, &normals, &rest_joints);
    let mesh = BodyMesh::new(BodyMeshParts {
        rest_positions: positions,
        rest_normals: normals,
        uvs: Vec::new(),
        indices,
        skin,
        part_labels: labels,
        coarse_masks: coarse,
    })?;
    let kind = if nj == JOINT_COUNT { "smpl" } else { "smplh" };
    let gender = match options.gender {
        SmplGender::Neutral => "neutral",
        SmplGender::Male => "male",
        SmplGender::Female => "female",
    };
    Ok(BodyModel {
        name: format!("{kind} {gender} (user file), {} betas", options.betas.len()),
        source_offset: offset,
        skeleton: Skeleton { rest_joints },
        render: mesh.clone(),
        contact: mesh,
    })
}

struct JointMap {
    /// For each of our 24 joints, the source joint giving its position.
    position_source: [usize; JOINT_COUNT],
    /// For each source joint, which of our joints receives its weights.
    weight_target: Vec<usize>,
}

/// Maps the source tree onto SMPL's 24 joints, checking that it is SMPL's (or SMPL-H's) tree.
fn map_joints(parents: &[Option<usize>]) -> Result<JointMap, BodyError> {
    let n = parents.len();
    let body = JOINT_COUNT.min(n).min(22);
    for (i, expected) in PARENTS.iter().enumerate().take(body) {
        if parents.get(i) != Some(expected) {
            return Err(npz_err(format!(
                "kintree_table: joint {i} has parent {:?}, SMPL has {expected:?}",
                parents.get(i).copied().flatten()
            )));
        }
    }
    let mut position_source: [usize; JOINT_COUNT] = core::array::from_fn(|i| i);
    let mut weight_target: Vec<usize> = (0..n).collect();
    if n == JOINT_COUNT {
        for i in 22..JOINT_COUNT {
            if parents[i] != PARENTS[i] {
                return Err(npz_err(format!("kintree_table: joint {i} is not SMPL's")));
            }
        }
        return Ok(JointMap {
            position_source,
            weight_target,
        });
    }
    // SMPL-H: fingers descend from the wrists (20, 21).
    let wrist_of = |mut j: usize| -> Option<usize> {
        for _ in 0..n {
            match parents.get(j).copied().flatten() {
                Some(p) if p == 20 || p == 21 => return Some(p),
                Some(p) if p < 22 => return None,
                Some(p) => j = p,
                None => return None,
            }
        }
        None
    };
    let mut first_child = [None::<usize>; 2];
    for (j, target) in weight_target.iter_mut().enumerate().skip(22) {
        let wrist = wrist_of(j).ok_or_else(|| {
            npz_err(format!(
                "kintree_table: joint {j} does not descend from a wrist"
            ))
        })?;
        let side = wrist - 20;
        *target = 22 + side;
        if parents.get(j).copied().flatten() == Some(wrist) && first_child[side].is_none() {
            first_child[side] = Some(j);
        }
    }
    for (side, child) in first_child.iter().enumerate() {
        position_source[22 + side] =
            child.ok_or_else(|| npz_err("kintree_table: a wrist has no finger joint"))?;
    }
    Ok(JointMap {
        position_source,
        weight_target,
    })
}

/// Area-weighted vertex normals of a triangle list (unit; +Y where undefined).
pub fn vertex_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let (Some(a), Some(b), Some(c)) = (
            positions.get(tri[0] as usize),
            positions.get(tri[1] as usize),
            positions.get(tri[2] as usize),
        ) else {
            continue;
        };
        let n = (*b - *a).cross(*c - *a);
        for &i in tri {
            if let Some(v) = normals.get_mut(i as usize) {
                *v += n;
            }
        }
    }
    normals
        .into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
        .collect()
}
