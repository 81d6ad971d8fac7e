//! The human "action points" each [`ActionVariant`] shows the world model, in the world frame
//! for every frame of a motion, with their rest (T-pose) coordinates.

use glam::Vec3;

use super::{ActionVariant, WorldError};
use crate::body::{BodyModel, Pose};

/// How many body-surface markers the [`ActionVariant::Markers`] baseline uses (InterDiff's 67).
pub const MARKER_COUNT: usize = 67;

/// Candidate action points of one motion.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionPoints {
    /// The variant these points serve.
    pub variant: ActionVariant,
    /// Rest (T-pose) coordinates, body frame, one per point.
    pub rest: Vec<Vec3>,
    /// `world[frame][point]`: positions in the world frame.
    pub world: Vec<Vec<Vec3>>,
}

impl ActionPoints {
    /// The points of `variant` for every pose: all contact-mesh vertices (contact vertices are
    /// selected from them per step), [`MARKER_COUNT`] fixed contact-mesh vertices spread over the
    /// body (markers), the 24 joints (raw motion), or none.
    pub fn new(
        variant: ActionVariant,
        body: &BodyModel,
        poses: &[Pose],
    ) -> Result<ActionPoints, WorldError> {
        let rest: Vec<Vec3> = match variant {
            ActionVariant::NoAction => Vec::new(),
            ActionVariant::ContactVertices => body.contact.rest_positions().to_vec(),
            ActionVariant::Markers => marker_indices(body)
                .iter()
                .map(|&i| body.contact.rest_positions()[i])
                .collect(),
            ActionVariant::RawMotion => body.skeleton.rest_joints.to_vec(),
        };
        let markers = match variant {
            ActionVariant::Markers => marker_indices(body),
            _ => Vec::new(),
        };
        let mut skinned = vec![Vec3::ZERO; body.contact.vertex_count()];
        let mut world = Vec::with_capacity(poses.len());
        for pose in poses {
            let frame: Vec<Vec3> = match variant {
                ActionVariant::NoAction => Vec::new(),
                ActionVariant::RawMotion => body.forward_kinematics(pose).world_positions.to_vec(),
                ActionVariant::ContactVertices | ActionVariant::Markers => {
                    let joints = body.forward_kinematics(pose);
                    body.contact
                        .skin_positions_into(&joints, &mut skinned)
                        .map_err(|e| WorldError::Body(e.to_string()))?;
                    if variant == ActionVariant::Markers {
                        markers.iter().map(|&i| skinned[i]).collect()
                    } else {
                        skinned.clone()
                    }
                }
            };
            world.push(frame);
        }
        Ok(ActionPoints {
            variant,
            rest,
            world,
        })
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.world.len()
    }

    /// Positions at `frame`, clamped into the motion (the first or last frame outside it).
    pub fn at(&self, frame: isize) -> &[Vec3] {
        let last = self.world.len().saturating_sub(1);
        let f = usize::try_from(frame.max(0)).unwrap_or(0).min(last);
        self.world.get(f).map(Vec::as_slice).unwrap_or(&[])
    }
}

/// [`MARKER_COUNT`] contact-mesh vertex ids spread evenly over the rest body: farthest-point
/// sampling from the vertex nearest the top of the head (deterministic).
pub fn marker_indices(body: &BodyModel) -> Vec<usize> {
    let rest = body.contact.rest_positions();
    if rest.is_empty() {
        return Vec::new();
    }
    let mut first = 0;
    for (i, p) in rest.iter().enumerate() {
        if p.y > rest[first].y {
            first = i;
        }
    }
    let mut chosen = vec![first];
    let mut nearest: Vec<f32> = rest
        .iter()
        .map(|p| p.distance_squared(rest[first]))
        .collect();
    while chosen.len() < MARKER_COUNT.min(rest.len()) {
        let mut best = 0;
        for (i, d) in nearest.iter().enumerate() {
            if *d > nearest[best] {
                best = i;
            }
        }
        chosen.push(best);
        for (d, p) in nearest.iter_mut().zip(rest) {
            *d = d.min(p.distance_squared(rest[best]));
        }
    }
    chosen
}
