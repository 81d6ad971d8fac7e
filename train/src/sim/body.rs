//! Kinematic human colliders: one convex hull per SMPL part, built from the contact mesh.
//!
//! Each of the 24 SMPL joints gets one kinematic rigid body. Its collider is the convex hull of the
//! rest-pose contact-mesh vertices labelled with that part, expressed in the *rest body frame*
//! (the frame of [`interdreamer_core::body::Skeleton::rest_joints`]). The body's pose in the
//! world is therefore `world_from_rest_j = (R_j, p_j - R_j * rest_joint_j)`, which maps a rest
//! point of part `j` exactly where rigid skinning by joint `j` puts it.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, BodyPart, JOINT_COUNT, JointTransforms};
use rapier3d::prelude::SharedShape;

use super::SimError;

/// Parts with fewer vertices than this get a small ball around their joint instead of a hull.
const MIN_HULL_POINTS: usize = 4;
/// Radius of the fallback ball, metres.
const FALLBACK_RADIUS: f32 = 0.03;
/// SMPL parts padded with soft tissue (pelvis and thighs): their hulls are shrunk by
/// [`SOFT_TISSUE_M`] along the vertex normals, as buttocks and thighs compress under a sitter's
/// weight. Without it, a seated kinematic pelvis that sinks a centimetre into the seat squeezes
/// the seat into the ground.
const SOFT_PARTS: [usize; 3] = [0, 1, 2];
/// How far the soft parts' hulls are shrunk, metres.
pub const SOFT_TISSUE_M: f32 = 0.02;

/// The collider of one SMPL part, in the rest body frame.
#[derive(Clone)]
pub struct PartCollider {
    /// SMPL joint index (0..24) whose frame moves this part.
    pub joint: usize,
    /// The shape, in the rest body frame.
    pub shape: SharedShape,
    /// Contact-mesh vertex ids of this part.
    pub vertices: Vec<u32>,
    /// The planner's body parts ([`interdreamer_core::body::BodyPart::bit`]) this SMPL part
    /// belongs to: those whose coarse mask covers at least half of its vertices.
    pub body_parts: u16,
}

/// The human's colliders, built once per body model and reused by every simulation.
#[derive(Clone)]
pub struct BodyColliders {
    /// One entry per SMPL joint, in joint order.
    pub parts: Vec<PartCollider>,
}

impl BodyColliders {
    /// Builds one convex hull per SMPL part from the rest-pose contact mesh of `body`.
    pub fn new(body: &BodyModel) -> Result<Self, SimError> {
        let rest = body.contact.rest_positions();
        let labels = body.contact.part_labels();
        let mut parts = Vec::with_capacity(JOINT_COUNT);
        for joint in 0..JOINT_COUNT {
            let vertices: Vec<u32> = (0u32..)
                .zip(labels)
                .filter(|(_, l)| usize::from(**l) == joint)
                .map(|(i, _)| i)
                .collect();
            let inset = if SOFT_PARTS.contains(&joint) {
                SOFT_TISSUE_M
            } else {
                0.0
            };
            let normals = body.contact.rest_normals();
            let points: Vec<Vec3> = vertices
                .iter()
                .filter_map(|&i| {
                    let p = rest.get(i as usize)?;
                    let n = normals.get(i as usize).copied().unwrap_or(Vec3::ZERO);
                    Some(*p - n * inset)
                })
                .collect();
            let centre = body.skeleton.rest_joints[joint];
            let shape = if points.len() >= MIN_HULL_POINTS {
                SharedShape::convex_hull(&points)
            } else {
                None
            };
            let shape = shape.unwrap_or_else(|| {
                let ball = SharedShape::ball(FALLBACK_RADIUS);
                SharedShape::compound(vec![(rapier3d::math::Pose::from_translation(centre), ball)])
            });
            let masks = body.contact.coarse_masks();
            let body_parts = BodyPart::ALL
                .iter()
                .filter(|b| {
                    let inside = vertices
                        .iter()
                        .filter(|&&v| masks.get(v as usize).is_some_and(|m| m & b.bit() != 0))
                        .count();
                    !vertices.is_empty() && 2 * inside >= vertices.len()
                })
                .fold(0u16, |acc, b| acc | b.bit());
            parts.push(PartCollider {
                joint,
                shape,
                vertices,
                body_parts,
            });
        }
        if parts.iter().all(|p| p.vertices.is_empty()) {
            return Err(SimError::Body("the contact mesh has no part labels".into()));
        }
        Ok(Self { parts })
    }
}

/// `world_from_rest` of joint `joint`: maps rest-frame points of that part into the world.
pub fn world_from_rest(
    joints: &JointTransforms,
    rest_joint: Vec3,
    joint: usize,
) -> rapier3d::math::Pose {
    let (rotation, position) = match (
        joints.world_rotations.get(joint),
        joints.world_positions.get(joint),
    ) {
        (Some(r), Some(p)) => (*r, *p),
        _ => (Quat::IDENTITY, rest_joint),
    };
    rapier3d::math::Pose::from_parts(position - rotation * rest_joint, rotation)
}
