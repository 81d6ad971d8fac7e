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

use super::skeleton::{JOINT_COUNT, joint_index};

/// Radius around the shoulder joint, metres, within which upper-arm vertices count as shoulder.
pub const SHOULDER_RADIUS: f32 = 0.10;

/// A body part the planner can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CoarsePart {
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

impl CoarsePart {
    /// All coarse parts, in bit order.
    pub const ALL: [CoarsePart; 9] = [
        CoarsePart::LeftHand,
        CoarsePart::RightHand,
        CoarsePart::LeftFoot,
        CoarsePart::RightFoot,
        CoarsePart::Pelvis,
        CoarsePart::Back,
        CoarsePart::Head,
        CoarsePart::LeftShoulder,
        CoarsePart::RightShoulder,
    ];

    /// The planner's name for the part (`left_hand`, ...).
    pub fn name(self) -> &'static str {
        match self {
            CoarsePart::LeftHand => "left_hand",
            CoarsePart::RightHand => "right_hand",
            CoarsePart::LeftFoot => "left_foot",
            CoarsePart::RightFoot => "right_foot",
            CoarsePart::Pelvis => "pelvis",
            CoarsePart::Back => "back",
            CoarsePart::Head => "head",
            CoarsePart::LeftShoulder => "left_shoulder",
            CoarsePart::RightShoulder => "right_shoulder",
        }
    }

    /// The part with the planner's name `name`.
    pub fn from_name(name: &str) -> Option<CoarsePart> {
        CoarsePart::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The part's bit in a per-vertex coarse mask.
    pub fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// Mask of all defined coarse-part bits.
pub const COARSE_MASK_ALL: u16 = (1 << CoarsePart::ALL.len()) - 1;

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
            let mut set = |part: CoarsePart, on: bool| {
                if on {
                    mask |= part.bit();
                }
            };
            set(CoarsePart::LeftHand, label == lw || label == lh);
            set(CoarsePart::RightHand, label == rw || label == rh);
            set(CoarsePart::LeftFoot, label == la || label == lf);
            set(CoarsePart::RightFoot, label == ra || label == rf);
            set(CoarsePart::Pelvis, label == pelvis);
            set(CoarsePart::Head, label == head);
            set(CoarsePart::Back, spine.contains(&label) && n.z < -0.5);
            set(
                CoarsePart::LeftShoulder,
                label == lc || (label == ls && p.distance(left_shoulder_joint) < SHOULDER_RADIUS),
            );
            set(
                CoarsePart::RightShoulder,
                label == rc || (label == rs && p.distance(right_shoulder_joint) < SHOULDER_RADIUS),
            );
            mask
        })
        .collect()
}
