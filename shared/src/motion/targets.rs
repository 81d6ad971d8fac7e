//! Per-frame targets: what the body should do in one frame, in the world frame, before IK.
//!
//! The script builder ([`super::script`]) writes one [`FrameTargets`] per frame; the solver
//! ([`super::solve`]) turns each into a [`crate::body::Pose`].

use glam::{Quat, Vec3};

use crate::geometry::RigidTransform;

/// Where a foot should be: its ground point (below the ankle on the sole plane; `y` is how far
/// that point is lifted), its yaw, and its pitch. Positive pitch raises the heel about the ball of
/// the foot; negative pitch raises the toes about the heel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FootTarget {
    pub ground: Vec3,
    pub yaw: f32,
    pub pitch: f32,
}

/// Where a hand should be: `weight` 0 leaves the arm hanging (with `swing`), 1 puts the palm's
/// grip point on `grip` with the fingers along `fingers` and the palm facing `palm` (world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HandTarget {
    pub weight: f32,
    pub grip: Vec3,
    pub fingers: Vec3,
    pub palm: Vec3,
    /// Whether the palm, pressed flat on a surface, may turn about its normal: the solver then
    /// points the fingers where the wrist reaches them best (`fingers` only steadies the choice).
    pub spin: bool,
}

impl HandTarget {
    /// A hanging arm.
    pub const FREE: HandTarget = HandTarget {
        weight: 0.0,
        grip: Vec3::ZERO,
        fingers: Vec3::NEG_Y,
        palm: Vec3::X,
        spin: false,
    };
}

/// Everything the solver needs for one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FrameTargets {
    /// Pelvis joint position (world). Its height may be lowered so the legs reach the feet.
    pub pelvis: Vec3,
    /// Facing direction, radians about +Y (0 faces +Z; positive turns left, counter-clockwise
    /// seen from above).
    pub heading: f32,
    /// Extra pelvis rotation in the heading frame: x = forward tilt, y = yaw, z = roll (radians).
    pub pelvis_tilt: Vec3,
    /// Forward bend of the spine, summed over its three joints (radians, + = forward).
    pub bend: f32,
    /// Twist of the chest relative to the pelvis (radians, + = left).
    pub twist: f32,
    /// The chest's counter-turn against the legs while stepping (radians, + = left), on top of
    /// `twist`; set afresh for every frame from where the feet are.
    pub stride_twist: f32,
    /// Sideways bend of the spine (radians, + = towards the left).
    pub side_bend: f32,
    /// Extra head pitch (radians, + = look down), on top of keeping the gaze level.
    pub look_down: f32,
    /// Feet, left then right.
    pub feet: [FootTarget; 2],
    /// Hands, left then right.
    pub hands: [HandTarget; 2],
    /// Forward swing of hanging arms, radians.
    pub arm_swing: [f32; 2],
    /// Raises the shoulders (collars) towards the ears, 0..1 per side (overhead work).
    pub shrug: [f32; 2],
    /// The object's intended pose.
    pub world_from_object: RigidTransform,
}

/// Rotation about +Y by `heading`.
pub(crate) fn yaw(heading: f32) -> Quat {
    Quat::from_rotation_y(heading)
}

/// The unit forward vector for `heading`.
pub(crate) fn forward(heading: f32) -> Vec3 {
    Vec3::new(libm::sinf(heading), 0.0, libm::cosf(heading))
}

/// `a` wrapped to `(-π, π]`.
pub(crate) fn wrap_angle(mut a: f32) -> f32 {
    while a > core::f32::consts::PI {
        a -= core::f32::consts::TAU;
    }
    while a <= -core::f32::consts::PI {
        a += core::f32::consts::TAU;
    }
    a
}

/// The unit vector to the person's left for `heading`.
pub(crate) fn left(heading: f32) -> Vec3 {
    Vec3::new(libm::cosf(heading), 0.0, -libm::sinf(heading))
}
