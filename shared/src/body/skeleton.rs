//! SMPL's 24-joint kinematic tree, a pose, and forward kinematics.
//!
//! Frames: the *body frame* is the frame of the rest (T-pose) mesh: metres, Y up, +Z forward
//! (the way the body faces), +X to the body's left, feet on y = 0. World transforms returned by
//! forward kinematics map the body frame's rest geometry into the world frame.

use glam::{Mat3, Quat, Vec3};

/// Number of joints in the SMPL body tree.
pub const JOINT_COUNT: usize = 24;

/// Number of joints HumanML3D uses: SMPL joints `0..22` (no `left_hand`/`right_hand`).
pub const HUMANML3D_JOINT_COUNT: usize = 22;

/// SMPL joint names, indexed by joint id.
pub const JOINT_NAMES: [&str; JOINT_COUNT] = [
    "pelvis",
    "left_hip",
    "right_hip",
    "spine1",
    "left_knee",
    "right_knee",
    "spine2",
    "left_ankle",
    "right_ankle",
    "spine3",
    "left_foot",
    "right_foot",
    "neck",
    "left_collar",
    "right_collar",
    "head",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hand",
    "right_hand",
];

/// Parent of each joint in SMPL's tree (`None` for the root, `pelvis`). Every parent has a
/// smaller index than its child, so a forward pass in index order visits parents first.
pub const PARENTS: [Option<usize>; JOINT_COUNT] = [
    None,
    Some(0),
    Some(0),
    Some(0),
    Some(1),
    Some(2),
    Some(3),
    Some(4),
    Some(5),
    Some(6),
    Some(7),
    Some(8),
    Some(9),
    Some(9),
    Some(9),
    Some(12),
    Some(13),
    Some(14),
    Some(16),
    Some(17),
    Some(18),
    Some(19),
    Some(20),
    Some(21),
];

/// Index of a joint by its SMPL name.
pub fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES.iter().position(|n| *n == name)
}

/// A body pose: SMPL's 24 local joint rotations plus the root translation.
///
/// `local_rotations[i]` rotates joint `i`'s frame relative to its parent's (for the root,
/// relative to the body frame). `root_translation` is the displacement of the whole body in the
/// world frame, as SMPL's `transl`: the pelvis sits at `rest_joints[0] + root_translation`.
/// [`Pose::rest`] (identity rotations, zero translation) reproduces the rest mesh exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Local rotation of each joint relative to its parent.
    pub local_rotations: [Quat; JOINT_COUNT],
    /// World-frame displacement of the body from its rest placement, in metres.
    pub root_translation: Vec3,
}

impl Pose {
    /// The rest pose (T-pose in place).
    pub fn rest() -> Self {
        Self {
            local_rotations: [Quat::IDENTITY; JOINT_COUNT],
            root_translation: Vec3::ZERO,
        }
    }
}

impl Default for Pose {
    fn default() -> Self {
        Self::rest()
    }
}

/// The skeleton: SMPL's tree with this body's rest joint positions.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// Rest (T-pose) joint positions in the body frame, metres.
    pub rest_joints: [Vec3; JOINT_COUNT],
}

/// World transforms of all joints after forward kinematics.
///
/// Joint `i` maps a rest-frame point `p` to `world_rotations[i] * (p - rest_joints[i]) +
/// world_positions[i]`. Skinning uses the equivalent *delta* form `p + delta_linear[i] * p +
/// delta_translation[i]`, which is exactly `p` for the rest pose.
#[derive(Clone, Debug, PartialEq)]
pub struct JointTransforms {
    /// World rotation of each joint frame.
    pub world_rotations: [Quat; JOINT_COUNT],
    /// World position of each joint, metres.
    pub world_positions: [Vec3; JOINT_COUNT],
    /// `R_i - I` for each joint (the linear part of the skinning delta).
    pub delta_linear: [Mat3; JOINT_COUNT],
    /// `world_position_i - R_i * rest_joint_i`: the translation part of the skinning delta.
    pub delta_translation: [Vec3; JOINT_COUNT],
}

impl Skeleton {
    /// Bone vectors `rest_joints[i] - rest_joints[parent(i)]` (zero for the root).
    pub fn rest_bone_offsets(&self) -> [Vec3; JOINT_COUNT] {
        let mut out = [Vec3::ZERO; JOINT_COUNT];
        for (i, parent) in PARENTS.iter().enumerate() {
            if let Some(p) = parent {
                out[i] = self.rest_joints[i] - self.rest_joints[*p];
            }
        }
        out
    }

    /// Forward kinematics: world transforms of all joints for `pose`.
    ///
    /// Quaternions are normalised first (a zero or non-finite quaternion counts as identity).
    /// Displacements are accumulated relative to the rest pose, so [`Pose::rest`] yields exact
    /// zero deltas (and skinning then reproduces the rest mesh bit for bit).
    pub fn forward_kinematics(&self, pose: &Pose) -> JointTransforms {
        let mut world_rotations = [Quat::IDENTITY; JOINT_COUNT];
        let mut world_positions = [Vec3::ZERO; JOINT_COUNT];
        let mut delta_linear = [Mat3::ZERO; JOINT_COUNT];
        let mut delta_translation = [Vec3::ZERO; JOINT_COUNT];
        // World displacement of each joint from its rest position.
        let mut displacement = [Vec3::ZERO; JOINT_COUNT];
        let mut parent_delta = [Mat3::ZERO; JOINT_COUNT];
        for i in 0..JOINT_COUNT {
            let local = normalised(pose.local_rotations[i]);
            let (rotation, disp) = match PARENTS[i] {
                None => (local, pose.root_translation),
                Some(p) => {
                    let bone = self.rest_joints[i] - self.rest_joints[p];
                    // p_i = p_parent + R_parent * bone, written as a displacement from rest.
                    (
                        world_rotations[p] * local,
                        displacement[p] + parent_delta[p] * bone,
                    )
                }
            };
            let rotation = normalised(rotation);
            let linear = Mat3::from_quat(rotation) - Mat3::IDENTITY;
            world_rotations[i] = rotation;
            displacement[i] = disp;
            parent_delta[i] = linear;
            world_positions[i] = self.rest_joints[i] + disp;
            delta_linear[i] = linear;
            delta_translation[i] = disp - linear * self.rest_joints[i];
        }
        JointTransforms {
            world_rotations,
            world_positions,
            delta_linear,
            delta_translation,
        }
    }
}

impl JointTransforms {
    /// World positions of the HumanML3D joint subset (SMPL joints `0..22`).
    pub fn humanml3d_positions(&self) -> [Vec3; HUMANML3D_JOINT_COUNT] {
        let mut out = [Vec3::ZERO; HUMANML3D_JOINT_COUNT];
        out.copy_from_slice(&self.world_positions[..HUMANML3D_JOINT_COUNT]);
        out
    }

    /// Maps a rest-frame point rigidly with joint `joint`'s transform (`None` if out of range).
    pub fn transform_point(&self, joint: usize, point_in_rest: Vec3) -> Option<Vec3> {
        let linear = self.delta_linear.get(joint)?;
        let translation = self.delta_translation.get(joint)?;
        Some(point_in_rest + *linear * point_in_rest + *translation)
    }
}

/// Normalises a quaternion; identity when it cannot be normalised (zero, NaN, infinite).
fn normalised(q: Quat) -> Quat {
    let len2 = q.length_squared();
    if !len2.is_finite() || len2 <= f32::MIN_POSITIVE {
        return Quat::IDENTITY;
    }
    if len2 == 1.0 {
        return q;
    }
    q * (1.0 / libm::sqrtf(len2))
}
