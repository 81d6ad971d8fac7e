//! Per-frame contact labels: which body vertices and object points are within 2 cm.

use glam::Vec3;
use interdreamer_core::body::{BodyModel, BodySdf, Pose};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::object::ObjectModel;

/// Contact distance threshold, metres.
pub const CONTACT_THRESHOLD_M: f32 = 0.02;
/// Object samples are only tested against the posed body (which needs a BVH build) when some body
/// vertex is at most this far from the object.
const NEAR_M: f32 = 0.06;

/// Skins the contact mesh of `body` at `pose` into `out` (one position per contact-mesh vertex,
/// world frame). False when `out` does not fit the mesh.
pub(crate) fn skin_contact_mesh(body: &BodyModel, pose: &Pose, out: &mut [Vec3]) -> bool {
    let joints = body.forward_kinematics(pose);
    body.contact.skin_positions_into(&joints, out).is_ok()
}

/// Reusable buffers for [`label_frame`].
pub struct Labeller<'a> {
    body: &'a BodyModel,
    object: &'a ObjectModel,
    skinned: Vec<Vec3>,
    min_in_object: Vec3,
    max_in_object: Vec3,
}

impl<'a> Labeller<'a> {
    /// Prepares buffers for `body` and `object`.
    pub fn new(body: &'a BodyModel, object: &'a ObjectModel) -> Self {
        let aabb = object.mesh.aabb();
        Self {
            body,
            object,
            skinned: vec![Vec3::ZERO; body.contact.vertex_count()],
            min_in_object: aabb.min,
            max_in_object: aabb.max,
        }
    }

    /// The contact labels of one frame: (contact-mesh vertex ids within the threshold of the
    /// object or inside it, object surface-sample ids within the threshold of the body or
    /// inside it), both ascending.
    pub fn label_frame(
        &mut self,
        pose: &Pose,
        world_from_object: &RigidTransform,
    ) -> (Vec<u32>, Vec<u32>) {
        if !skin_contact_mesh(self.body, pose, &mut self.skinned) {
            return (Vec::new(), Vec::new());
        }
        let object_from_world = world_from_object.inverse();
        let lo = self.min_in_object - Vec3::splat(NEAR_M);
        let hi = self.max_in_object + Vec3::splat(NEAR_M);
        let mut human = Vec::new();
        let mut near = false;
        for (i, p) in (0u32..).zip(&self.skinned) {
            let q = object_from_world.transform_point(*p);
            if q.cmplt(lo).any() || q.cmpgt(hi).any() {
                continue;
            }
            let d = match self.object.sdf.project_within(q, NEAR_M) {
                Some(proj) => proj.distance,
                None if self.object.sdf.contains(q) => -NEAR_M,
                None => continue,
            };
            near = true;
            if d <= CONTACT_THRESHOLD_M {
                human.push(i);
            }
        }
        let mut object = Vec::new();
        if near && let Ok(sdf) = BodySdf::new(self.skinned.clone(), self.body.contact.indices()) {
            for (i, s) in (0u32..).zip(&self.object.surface_samples) {
                let p = world_from_object.transform_point(s.point);
                if sdf.signed_distance(p) <= CONTACT_THRESHOLD_M {
                    object.push(i);
                }
            }
        }
        (human, object)
    }
}
