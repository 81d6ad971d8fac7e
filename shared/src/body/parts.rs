//! Body-part labels: SMPL's 24 parts and the planner's coarse parts.
//!
//! The 24-part label of a vertex is the SMPL joint with the largest skin weight (ties go to the
//! lower joint id), the way SMPL's own segmentation follows its weights. Every vertex has exactly
//! one, so the labels partition the mesh.
//!
//! The coarse parts the planner names are a bitmask per vertex, defined from the 24-part labels
//! and the rest (T-pose) geometry in the body frame; a vertex may be in none of them:
//! - `left_hand` / `right_hand`: parts `*_wrist` and `*_hand` (palm and fingers);
//! - `left_foot` / `right_foot`: parts `*_ankle` and `*_foot`;
//! - `pelvis`: part `pelvis` (hips and buttocks);
//! - `head`: part `head`;
//! - `back`: parts `spine1`, `spine2`, `spine3` whose rest normal faces backwards
//!   (`normal.z < -0.5`, i.e. within 60 degrees of -Z);
//! - `left_shoulder` / `right_shoulder`: part `*_collar`, plus the vertices of part
//!   `*_shoulder` (the upper arm) within [`SHOULDER_RADIUS`] of the shoulder joint.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::skeleton::{JOINT_COUNT, joint_index};

/// Radius around the shoulder joint, metres, within which upper-arm vertices count as shoulder.
pub const SHOULDER_RADIUS: f32 = 0.10;

/// A body part the planner can name as touching the object first (JSON: `left_hand`, ...).
/// Each maps to a set of body vertices through the per-vertex coarse mask.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyPart {
    LeftHand,
    RightHand,
    LeftFoot,
    RightFoot,
    Pelvis,
    Back,
    Head,
    LeftShoulder,
    RightShoulder,
}

impl BodyPart {
    /// All nine parts, in bit order (also the canonical order in plans).
    pub const ALL: [BodyPart; 9] = [
        BodyPart::LeftHand,
        BodyPart::RightHand,
        BodyPart::LeftFoot,
        BodyPart::RightFoot,
        BodyPart::Pelvis,
        BodyPart::Back,
        BodyPart::Head,
        BodyPart::LeftShoulder,
        BodyPart::RightShoulder,
    ];

    /// The id used in JSON and by the planner (`left_hand`, ...).
    pub fn id(self) -> &'static str {
        match self {
            BodyPart::LeftHand => "left_hand",
            BodyPart::RightHand => "right_hand",
            BodyPart::LeftFoot => "left_foot",
            BodyPart::RightFoot => "right_foot",
            BodyPart::Pelvis => "pelvis",
            BodyPart::Back => "back",
            BodyPart::Head => "head",
            BodyPart::LeftShoulder => "left_shoulder",
            BodyPart::RightShoulder => "right_shoulder",
        }
    }

    /// The part with this id, if any.
    pub fn from_id(id: &str) -> Option<BodyPart> {
        BodyPart::ALL.into_iter().find(|p| p.id() == id)
    }

    /// The part's bit in a per-vertex coarse mask.
    pub fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// Mask of all defined coarse-part bits.
pub const COARSE_MASK_ALL: u16 = (1 << BodyPart::ALL.len()) - 1;

/// SMPL part label (joint id) with the largest weight in a dense 24-weight vector.
pub fn dominant_joint(weights: &[f32; JOINT_COUNT]) -> u8 {
    let mut best = 0usize;
    for (j, w) in weights.iter().enumerate() {
        if *w > weights[best] {
            best = j;
        }
    }
    best as u8
}

/// Coarse-part masks of the vertices of a rest mesh, from their 24-part labels, rest positions
/// and rest normals (body frame) and the rest joints. Slices must have equal lengths; extra
/// entries in longer slices are ignored.
pub fn coarse_masks(
    part_labels: &[u8],
    rest_positions: &[Vec3],
    rest_normals: &[Vec3],
    rest_joints: &[Vec3; JOINT_COUNT],
) -> Vec<u16> {
    let j = |name: &str| joint_index(name).unwrap_or(0) as u8;
    let (lw, lh, rw, rh) = (
        j("left_wrist"),
        j("left_hand"),
        j("right_wrist"),
        j("right_hand"),
    );
    let (la, lf, ra, rf) = (
        j("left_ankle"),
        j("left_foot"),
        j("right_ankle"),
        j("right_foot"),
    );
    let (pelvis, head) = (j("pelvis"), j("head"));
    let spine = [j("spine1"), j("spine2"), j("spine3")];
    let (lc, ls, rc, rs) = (
        j("left_collar"),
        j("left_shoulder"),
        j("right_collar"),
        j("right_shoulder"),
    );
    let left_shoulder_joint = rest_joints[ls as usize];
    let right_shoulder_joint = rest_joints[rs as usize];
    part_labels
        .iter()
        .zip(rest_positions)
        .zip(rest_normals)
        .map(|((&label, &p), &n)| {
            let mut mask = 0u16;
            let mut set = |part: BodyPart, on: bool| {
                if on {
                    mask |= part.bit();
                }
            };
            set(BodyPart::LeftHand, label == lw || label == lh);
            set(BodyPart::RightHand, label == rw || label == rh);
            set(BodyPart::LeftFoot, label == la || label == lf);
            set(BodyPart::RightFoot, label == ra || label == rf);
            set(BodyPart::Pelvis, label == pelvis);
            set(BodyPart::Head, label == head);
            set(BodyPart::Back, spine.contains(&label) && n.z < -0.5);
            set(
                BodyPart::LeftShoulder,
                label == lc || (label == ls && p.distance(left_shoulder_joint) < SHOULDER_RADIUS),
            );
            set(
                BodyPart::RightShoulder,
                label == rc || (label == rs && p.distance(right_shoulder_joint) < SHOULDER_RADIUS),
            );
            mask
        })
        .collect()
}
