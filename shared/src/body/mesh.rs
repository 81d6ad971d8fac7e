//! A skinned body mesh (render or contact) and linear blend skinning.
//!
//! All rest data is in the body frame (see [`super::skeleton`]). Skinning writes world-frame
//! positions (and normals) into a caller buffer without allocating.

use glam::{Mat3, Vec2, Vec3};

use super::BodyError;
use super::skeleton::{JOINT_COUNT, JointTransforms};

/// Maximum number of joint influences per vertex.
pub const MAX_INFLUENCES: usize = 4;

/// Skin influences of one vertex: up to four joints and their weights (weights sum to 1;
/// unused slots have weight 0).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SkinInfluences {
    /// SMPL joint ids (`< 24`).
    pub joints: [u8; MAX_INFLUENCES],
    /// Weights, non-negative, summing to 1.
    pub weights: [f32; MAX_INFLUENCES],
}

impl SkinInfluences {
    /// The `MAX_INFLUENCES` largest of a dense 24-weight vector, renormalised to sum 1.
    /// Ties keep the lower joint id. Errors if all weights are zero or any is negative/non-finite.
    pub fn from_dense(dense: &[f32; JOINT_COUNT]) -> Result<Self, BodyError> {
        if dense.iter().any(|w| !w.is_finite() || *w < 0.0) {
            return Err(BodyError::Invalid(
                "skin weight negative or not finite".into(),
            ));
        }
        let mut order: [usize; JOINT_COUNT] = core::array::from_fn(|i| i);
        // Stable sort by descending weight keeps lower ids first on ties.
        order.sort_by(|&a, &b| dense[b].total_cmp(&dense[a]));
        let mut out = SkinInfluences::default();
        let mut sum = 0.0f32;
        for (slot, &j) in order.iter().take(MAX_INFLUENCES).enumerate() {
            out.joints[slot] = j as u8;
            out.weights[slot] = dense[j];
            sum += dense[j];
        }
        if sum <= 0.0 {
            return Err(BodyError::Invalid("vertex has no skin weight".into()));
        }
        for w in &mut out.weights {
            *w /= sum;
        }
        Ok(out)
    }
}

/// A triangle mesh rigged to the SMPL skeleton, in its rest (T-pose) shape.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyMesh {
    rest_positions: Vec<Vec3>,
    rest_normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<u32>,
    skin: Vec<SkinInfluences>,
    part_labels: Vec<u8>,
    coarse_masks: Vec<u16>,
}

/// Everything a [`BodyMesh`] is built from; [`BodyMesh::new`] validates it.
#[derive(Clone, Debug, Default)]
pub struct BodyMeshParts {
    /// Rest positions, body frame, metres.
    pub rest_positions: Vec<Vec3>,
    /// Unit rest normals, body frame, one per vertex.
    pub rest_normals: Vec<Vec3>,
    /// Texture coordinates, one per vertex, or empty when the source has none.
    pub uvs: Vec<Vec2>,
    /// Triangle list, counter-clockwise seen from outside (outward normals).
    pub indices: Vec<u32>,
    /// Skin influences, one per vertex.
    pub skin: Vec<SkinInfluences>,
    /// SMPL 24-part label (joint id) per vertex.
    pub part_labels: Vec<u8>,
    /// Coarse-part bitmask per vertex (bits of [`super::BodyPart`]).
    pub coarse_masks: Vec<u16>,
}

impl BodyMesh {
    /// Validates and builds a mesh: equal per-vertex lengths, indices in range and a multiple of
    /// three, joint ids and labels below 24, finite data, weights summing to 1 (within 1e-3).
    pub fn new(parts: BodyMeshParts) -> Result<Self, BodyError> {
        let n = parts.rest_positions.len();
        if n == 0 || parts.indices.is_empty() {
            return Err(BodyError::Invalid(
                "mesh has no vertices or triangles".into(),
            ));
        }
        if n > u32::MAX as usize {
            return Err(BodyError::Invalid("too many vertices".into()));
        }
        let same = |len: usize, what: &str| {
            if len == n {
                Ok(())
            } else {
                Err(BodyError::Invalid(format!(
                    "{what} has {len} entries for {n} vertices"
                )))
            }
        };
        same(parts.rest_normals.len(), "normals")?;
        if !parts.uvs.is_empty() {
            same(parts.uvs.len(), "uvs")?;
        }
        same(parts.skin.len(), "skin weights")?;
        same(parts.part_labels.len(), "part labels")?;
        same(parts.coarse_masks.len(), "coarse masks")?;
        if !parts.indices.len().is_multiple_of(3) {
            return Err(BodyError::Invalid("index count not a multiple of 3".into()));
        }
        if parts.indices.iter().any(|&i| i as usize >= n) {
            return Err(BodyError::Invalid("triangle index out of range".into()));
        }
        if parts
            .rest_positions
            .iter()
            .chain(&parts.rest_normals)
            .any(|v| !v.is_finite())
            || parts.uvs.iter().any(|v| !v.is_finite())
        {
            return Err(BodyError::Invalid("non-finite vertex data".into()));
        }
        for s in &parts.skin {
            if s.joints.iter().any(|&j| j as usize >= JOINT_COUNT) {
                return Err(BodyError::Invalid("skin joint id out of range".into()));
            }
            if s.weights.iter().any(|w| !w.is_finite() || *w < 0.0) {
                return Err(BodyError::Invalid(
                    "skin weight negative or not finite".into(),
                ));
            }
            let sum: f32 = s.weights.iter().sum();
            if (sum - 1.0).abs() > 1e-3 {
                return Err(BodyError::Invalid(format!("skin weights sum to {sum}")));
            }
        }
        if parts.part_labels.iter().any(|&l| l as usize >= JOINT_COUNT) {
            return Err(BodyError::Invalid("part label out of range".into()));
        }
        if parts
            .coarse_masks
            .iter()
            .any(|&m| m & !super::parts::COARSE_MASK_ALL != 0)
        {
            return Err(BodyError::Invalid("unknown coarse-part bit".into()));
        }
        Ok(Self {
            rest_positions: parts.rest_positions,
            rest_normals: parts.rest_normals,
            uvs: parts.uvs,
            indices: parts.indices,
            skin: parts.skin,
            part_labels: parts.part_labels,
            coarse_masks: parts.coarse_masks,
        })
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.rest_positions.len()
    }
    /// Rest (T-pose) positions in the body frame, metres.
    pub fn rest_positions(&self) -> &[Vec3] {
        &self.rest_positions
    }
    /// Unit rest normals in the body frame.
    pub fn rest_normals(&self) -> &[Vec3] {
        &self.rest_normals
    }
    /// Texture coordinates per vertex (empty when the source has none).
    pub fn uvs(&self) -> &[Vec2] {
        &self.uvs
    }
    /// Triangle list (three indices per triangle, outward winding).
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }
    /// Skin influences per vertex.
    pub fn skin(&self) -> &[SkinInfluences] {
        &self.skin
    }
    /// SMPL 24-part label (joint id) per vertex.
    pub fn part_labels(&self) -> &[u8] {
        &self.part_labels
    }
    /// Coarse-part bitmask per vertex.
    pub fn coarse_masks(&self) -> &[u16] {
        &self.coarse_masks
    }
    /// Indices of the vertices in coarse part `part`, ascending.
    pub fn coarse_part_vertices(&self, part: super::BodyPart) -> Vec<u32> {
        let bit = part.bit();
        (0u32..)
            .zip(&self.coarse_masks)
            .filter(|(_, m)| **m & bit != 0)
            .map(|(i, _)| i)
            .collect()
    }

    /// Linear blend skinning of the rest positions into `out` (world frame). `out` must hold
    /// exactly [`Self::vertex_count`] entries. The rest pose reproduces the rest positions exactly.
    pub fn skin_positions_into(
        &self,
        joints: &JointTransforms,
        out: &mut [Vec3],
    ) -> Result<(), BodyError> {
        self.check_len(out.len())?;
        let deltas = Deltas::new(joints);
        for ((o, p), s) in out.iter_mut().zip(&self.rest_positions).zip(&self.skin) {
            let (linear, translation) = deltas.blend(s);
            *o = *p + linear * *p + translation;
        }
        Ok(())
    }

    /// Linear blend skinning of one vertex (world frame); `None` when `index` is out of range.
    pub fn skin_vertex(&self, joints: &JointTransforms, index: usize) -> Option<Vec3> {
        let p = *self.rest_positions.get(index)?;
        let s = self.skin.get(index)?;
        // The same blend as `Deltas::blend`, straight from `joints` (no copy of all 24).
        let (linear, translation) = blend(&joints.delta_linear, &joints.delta_translation, s);
        Some(p + linear * p + translation)
    }

    /// Skins positions and normals together (normals use the blended rotation, renormalised).
    pub fn skin_into(
        &self,
        joints: &JointTransforms,
        out_positions: &mut [Vec3],
        out_normals: &mut [Vec3],
    ) -> Result<(), BodyError> {
        self.check_len(out_positions.len())?;
        self.check_len(out_normals.len())?;
        let deltas = Deltas::new(joints);
        let rest = self.rest_positions.iter().zip(&self.rest_normals);
        let outs = out_positions.iter_mut().zip(out_normals.iter_mut());
        for (((op, on), (p, n)), s) in outs.zip(rest).zip(&self.skin) {
            let (linear, translation) = deltas.blend(s);
            *op = *p + linear * *p + translation;
            *on = (*n + linear * *n).try_normalize().unwrap_or(*n);
        }
        Ok(())
    }

    fn check_len(&self, len: usize) -> Result<(), BodyError> {
        if len == self.rest_positions.len() {
            Ok(())
        } else {
            Err(BodyError::BufferSize {
                expected: self.rest_positions.len(),
                actual: len,
            })
        }
    }
}

/// Per-joint skinning deltas laid out for fast blending.
struct Deltas {
    linear: [Mat3; JOINT_COUNT],
    translation: [Vec3; JOINT_COUNT],
}

impl Deltas {
    fn new(joints: &JointTransforms) -> Self {
        Self {
            linear: joints.delta_linear,
            translation: joints.delta_translation,
        }
    }

    #[inline(always)]
    fn blend(&self, s: &SkinInfluences) -> (Mat3, Vec3) {
        blend(&self.linear, &self.translation, s)
    }
}

/// The skinning weights' blend of the joints' linear parts and translations for one vertex.
#[inline(always)]
fn blend(linears: &[Mat3], translations: &[Vec3], s: &SkinInfluences) -> (Mat3, Vec3) {
    let mut linear = Mat3::ZERO;
    let mut translation = Vec3::ZERO;
    for (&j, &w) in s.joints.iter().zip(&s.weights) {
        if w == 0.0 {
            continue;
        }
        if let (Some(l), Some(t)) = (linears.get(j as usize), translations.get(j as usize)) {
            linear += *l * w;
            translation += *t * w;
        }
    }
    (linear, translation)
}
