//! Contact labels: which contact-mesh vertices of the body and which surface samples of the
//! object touch in a frame. One rule serves training labels, generated sequences and metrics:
//! a body vertex touches when its signed distance to the object (negative inside) is at most the
//! radius, and an object sample touches when it is within the radius of a touching vertex (the
//! body's surface is taken at its contact-mesh vertices: an exact distance field of the posed body
//! costs a BVH build per frame, about 1.6 ms, more than the rest of a frame's generation).

use glam::Vec3;

use crate::body::{BodyError, BodyModel, Pose};
use crate::geometry::RigidTransform;
use crate::object::ObjectModel;
use crate::sequence::FrameContacts;

/// The radius of stored contact labels (training data and generated sequences), metres.
pub const CONTACT_RADIUS_M: f32 = 0.02;

/// Whether a point `signed_distance_m` from a surface (negative inside) touches it at `radius_m`.
pub fn touches(signed_distance_m: f32, radius_m: f32) -> bool {
    signed_distance_m <= radius_m
}

/// Labels the frames of one body and one object, with reusable buffers.
pub struct ContactLabeller<'a> {
    body: &'a BodyModel,
    object: &'a ObjectModel,
    radius_m: f32,
    /// The contact mesh of the last skinned frame (world frame).
    skinned: Vec<Vec3>,
    /// The object's bounding box grown by the radius (object frame): only vertices inside it
    /// can touch.
    lo_in_object: Vec3,
    hi_in_object: Vec3,
}

impl<'a> ContactLabeller<'a> {
    /// A labeller at [`CONTACT_RADIUS_M`].
    pub fn new(body: &'a BodyModel, object: &'a ObjectModel) -> Self {
        Self::with_radius(body, object, CONTACT_RADIUS_M)
    }

    /// A labeller at `radius_m` (CMD, for one, counts contacts at the paper's 3 cm).
    pub fn with_radius(body: &'a BodyModel, object: &'a ObjectModel, radius_m: f32) -> Self {
        let aabb = object.mesh.aabb();
        Self {
            body,
            object,
            radius_m,
            skinned: vec![Vec3::ZERO; body.contact.vertex_count()],
            lo_in_object: aabb.min - Vec3::splat(radius_m),
            hi_in_object: aabb.max + Vec3::splat(radius_m),
        }
    }

    /// Skins the contact mesh at `pose` into the labeller's buffer.
    pub fn skin(&mut self, pose: &Pose) -> Result<(), BodyError> {
        let joints = self.body.forward_kinematics(pose);
        self.body
            .contact
            .skin_positions_into(&joints, &mut self.skinned)
    }

    /// The contact mesh as last skinned by [`Self::skin`] (world frame).
    pub fn skinned(&self) -> &[Vec3] {
        &self.skinned
    }

    /// Whether the body point `p_in_world` touches the object at `world_from_object`'s inverse.
    pub fn point_touches(&self, p_in_world: Vec3, object_from_world: &RigidTransform) -> bool {
        let q = object_from_world.transform_point(p_in_world);
        if q.cmplt(self.lo_in_object).any() || q.cmpgt(self.hi_in_object).any() {
            return false;
        }
        touches(self.object.signed_distance(q), self.radius_m)
    }

    /// The touching contact-mesh vertices of the last skinned frame, ascending.
    pub fn touching_vertices(&self, world_from_object: &RigidTransform) -> Vec<u32> {
        let object_from_world = world_from_object.inverse();
        (0u32..)
            .zip(&self.skinned)
            .filter(|(_, p)| self.point_touches(**p, &object_from_world))
            .map(|(i, _)| i)
            .collect()
    }

    /// The contact labels of one frame.
    pub fn label(&mut self, pose: &Pose, world_from_object: &RigidTransform) -> FrameContacts {
        if self.skin(pose).is_err() {
            return FrameContacts::default();
        }
        let human_vertices = self.touching_vertices(world_from_object);
        let object_from_world = world_from_object.inverse();
        let touching_in_object: Vec<Vec3> = human_vertices
            .iter()
            .filter_map(|&v| self.skinned.get(v as usize))
            .map(|p| object_from_world.transform_point(*p))
            .collect();
        let r2 = self.radius_m * self.radius_m;
        let object_points = (0u32..)
            .zip(&self.object.surface_samples)
            .filter(|(_, s)| {
                touching_in_object
                    .iter()
                    .any(|p| p.distance_squared(s.point) <= r2)
            })
            .map(|(i, _)| i)
            .collect();
        FrameContacts {
            human_vertices,
            object_points,
        }
    }
}
