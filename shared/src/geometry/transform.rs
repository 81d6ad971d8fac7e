//! Rigid transforms (rotation then translation), named by the frames they connect.

use glam::{Affine3A, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// A rigid motion `target_from_source`: `p_target = rotation * p_source + translation`.
///
/// Name values after the frames they connect, e.g. `world_from_object`, so that
/// `world_from_object.transform_point(point_in_object)` reads as a frame change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigidTransform {
    /// Unit quaternion.
    pub rotation: Quat,
    pub translation: Vec3,
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl RigidTransform {
    pub const IDENTITY: Self = Self {
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
    };

    /// A transform from a rotation (normalised here; a zero or non-finite quaternion becomes
    /// the identity rotation) and a translation.
    pub fn new(rotation: Quat, translation: Vec3) -> Self {
        let rotation = if rotation.is_finite() && rotation.length_squared() > 1e-12 {
            rotation.normalize()
        } else {
            Quat::IDENTITY
        };
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vec3) -> Self {
        Self {
            rotation: Quat::IDENTITY,
            translation,
        }
    }

    /// Maps a point from the source frame into the target frame.
    pub fn transform_point(&self, point_in_source: Vec3) -> Vec3 {
        self.rotation * point_in_source + self.translation
    }

    /// Maps a direction or normal (rotation only; rigid motions keep normals unit and normal).
    pub fn transform_vector(&self, vector_in_source: Vec3) -> Vec3 {
        self.rotation * vector_in_source
    }

    /// `source_from_target`.
    pub fn inverse(&self) -> Self {
        let rotation = self.rotation.inverse();
        Self {
            rotation,
            translation: -(rotation * self.translation),
        }
    }

    /// Composition: `(a_from_b * b_from_c) = a_from_c`.
    pub fn mul(&self, b_from_c: &RigidTransform) -> RigidTransform {
        RigidTransform {
            rotation: (self.rotation * b_from_c.rotation).normalize(),
            translation: self.rotation * b_from_c.translation + self.translation,
        }
    }

    /// As a glam affine transform.
    pub fn to_affine(&self) -> Affine3A {
        Affine3A::from_rotation_translation(self.rotation, self.translation)
    }

    /// As a column-major 4x4 matrix (for rendering).
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation, self.translation)
    }

    /// Maps many points.
    pub fn transform_points(&self, points_in_source: &[Vec3]) -> Vec<Vec3> {
        points_in_source
            .iter()
            .map(|&p| self.transform_point(p))
            .collect()
    }
}

impl core::ops::Mul for RigidTransform {
    type Output = RigidTransform;
    fn mul(self, rhs: RigidTransform) -> RigidTransform {
        RigidTransform::mul(&self, &rhs)
    }
}
