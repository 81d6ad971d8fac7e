//! Anatomical joint limits for SMPL's 24 joints, as swing/twist cones or hinge ranges.
//!
//! A local rotation (relative to the parent joint, rest pose = identity) is split into a *twist*
//! about the joint's bone axis (the rest direction to its child) and a *swing* that tilts the bone.
//! Ball joints (hips, shoulders, spine, ...) limit the swing angle and the twist angle. Hinges
//! (knees, elbows) limit the rotation about their hinge axis to a flexion range and allow only a
//! few degrees about any other axis. Limits are generous everyday ranges of motion, not extremes.

use glam::{Quat, Vec3};

use super::{JOINT_COUNT, Skeleton};

/// How far one joint may rotate from rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointLimit {
    /// No limit (the root: its rotation is the body's orientation in the world).
    Free,
    /// A ball joint: at most `swing_deg` of bone tilt and `twist_deg` of rotation about the bone.
    Ball {
        /// Largest swing, degrees.
        swing_deg: f32,
        /// Largest twist, degrees.
        twist_deg: f32,
    },
    /// A hinge about `axis` (body frame at rest): flexion in `[min_deg, max_deg]`, plus at most
    /// `off_axis_deg` about other axes.
    Hinge {
        /// Unit hinge axis; positive rotation about it is flexion.
        axis: Vec3,
        /// Least flexion (negative is hyperextension), degrees.
        min_deg: f32,
        /// Most flexion, degrees.
        max_deg: f32,
        /// Largest rotation about other axes, degrees.
        off_axis_deg: f32,
    },
}

/// The hinge axis of the left knee at rest (+X, the body's left): positive rotation swings the
/// shin backwards.
pub const KNEE_AXIS: Vec3 = Vec3::X;

/// The hinge axis of the left elbow at rest (the T-pose arm points along +X with the palm down, so
/// flexion about −Y swings the forearm forwards). The right elbow's is +Y.
pub const LEFT_ELBOW_AXIS: Vec3 = Vec3::NEG_Y;

/// The limit of each joint, by SMPL index.
pub fn joint_limits() -> [JointLimit; JOINT_COUNT] {
    use JointLimit::{Ball, Free, Hinge};
    let ball = |swing_deg, twist_deg| Ball {
        swing_deg,
        twist_deg,
    };
    let knee = Hinge {
        axis: KNEE_AXIS,
        min_deg: -3.0,
        max_deg: 155.0,
        off_axis_deg: 6.0,
    };
    let elbow = |axis| Hinge {
        axis,
        min_deg: -3.0,
        max_deg: 150.0,
        off_axis_deg: 6.0,
    };
    [
        Free,               // pelvis
        ball(130.0, 50.0),  // left_hip
        ball(130.0, 50.0),  // right_hip
        ball(40.0, 35.0),   // spine1
        knee,               // left_knee
        knee,               // right_knee
        ball(35.0, 30.0),   // spine2
        ball(55.0, 35.0),   // left_ankle
        ball(55.0, 35.0),   // right_ankle
        ball(35.0, 30.0),   // spine3
        ball(50.0, 15.0),   // left_foot (toes)
        ball(50.0, 15.0),   // right_foot
        ball(50.0, 60.0),   // neck
        ball(35.0, 30.0),   // left_collar
        ball(35.0, 30.0),   // right_collar
        ball(45.0, 50.0),   // head
        ball(170.0, 100.0), // left_shoulder
        ball(170.0, 100.0), // right_shoulder
        elbow(LEFT_ELBOW_AXIS),
        elbow(-LEFT_ELBOW_AXIS),
        ball(80.0, 90.0), // left_wrist
        ball(80.0, 90.0), // right_wrist
        ball(40.0, 25.0), // left_hand
        ball(40.0, 25.0), // right_hand
    ]
}

/// The unit bone axis of each joint at rest: the direction to its first child (or its own bone
/// direction for end joints), in the body frame.
pub fn bone_axes(skeleton: &Skeleton) -> [Vec3; JOINT_COUNT] {
    let j = &skeleton.rest_joints;
    // The first child of each joint in SMPL's tree; end joints use their parent's bone.
    const CHILD: [Option<usize>; JOINT_COUNT] = [
        Some(3),
        Some(4),
        Some(5),
        Some(6),
        Some(7),
        Some(8),
        Some(9),
        Some(10),
        Some(11),
        Some(12),
        None,
        None,
        Some(15),
        Some(16),
        Some(17),
        None,
        Some(18),
        Some(19),
        Some(20),
        Some(21),
        Some(22),
        Some(23),
        None,
        None,
    ];
    let mut out = [Vec3::Y; JOINT_COUNT];
    for i in 0..JOINT_COUNT {
        let dir = match CHILD[i] {
            Some(c) => j[c] - j[i],
            None => match super::PARENTS[i] {
                Some(p) => j[i] - j[p],
                None => Vec3::Y,
            },
        };
        out[i] = dir.try_normalize().unwrap_or(Vec3::Y);
    }
    out
}

/// Splits `q` into `(swing, twist)` with `q = swing * twist` and `twist` about `axis` (unit).
pub fn swing_twist(q: Quat, axis: Vec3) -> (Quat, Quat) {
    let r = Vec3::new(q.x, q.y, q.z);
    let p = axis * r.dot(axis);
    let twist = Quat::from_xyzw(p.x, p.y, p.z, q.w);
    let twist = if twist.length_squared() < 1e-12 {
        Quat::IDENTITY
    } else {
        twist.normalize()
    };
    let swing = q * twist.conjugate();
    (swing, twist)
}

/// The rotation angle of a unit quaternion in degrees, in `[0, 180]`.
pub fn angle_deg(q: Quat) -> f32 {
    let w = q.w.abs().min(1.0);
    2.0 * libm::acosf(w).to_degrees()
}

/// Signed angle of `q` about `axis` (its twist part), degrees in `[-180, 180]`.
pub(crate) fn signed_twist_deg(q: Quat, axis: Vec3) -> f32 {
    let (_, twist) = swing_twist(q, axis);
    let mut s = Vec3::new(twist.x, twist.y, twist.z).dot(axis);
    let mut w = twist.w;
    if w < 0.0 {
        s = -s;
        w = -w;
    }
    2.0 * libm::atan2f(s, w).to_degrees()
}

/// By how many degrees `local` exceeds `limit` (0 when within it). `bone_axis` is the joint's rest
/// bone direction ([`bone_axes`]).
pub fn excess_deg(limit: &JointLimit, bone_axis: Vec3, local: Quat) -> f32 {
    let q = local.normalize();
    match *limit {
        JointLimit::Free => 0.0,
        JointLimit::Ball {
            swing_deg,
            twist_deg,
        } => {
            let (swing, twist) = swing_twist(q, bone_axis);
            (angle_deg(swing) - swing_deg)
                .max(angle_deg(twist) - twist_deg)
                .max(0.0)
        }
        JointLimit::Hinge {
            axis,
            min_deg,
            max_deg,
            off_axis_deg,
        } => {
            let flex = signed_twist_deg(q, axis);
            let (off, _) = swing_twist(q, axis);
            let range = (min_deg - flex).max(flex - max_deg);
            range.max(angle_deg(off) - off_axis_deg).max(0.0)
        }
    }
}

/// The rotation nearest `local` (by scaling its swing and twist, or its flexion) that lies within
/// `limit` shrunk by `margin_deg`.
pub fn clamp(limit: &JointLimit, bone_axis: Vec3, local: Quat, margin_deg: f32) -> Quat {
    let q = local.normalize();
    match *limit {
        JointLimit::Free => q,
        JointLimit::Ball {
            swing_deg,
            twist_deg,
        } => {
            let (swing, twist) = swing_twist(q, bone_axis);
            let swing = scale_to(swing, swing_deg - margin_deg);
            let twist = scale_to(twist, twist_deg - margin_deg);
            (swing * twist).normalize()
        }
        JointLimit::Hinge {
            axis,
            min_deg,
            max_deg,
            ..
        } => {
            let flex = signed_twist_deg(q, axis).clamp(min_deg + margin_deg, max_deg - margin_deg);
            Quat::from_axis_angle(axis, flex.to_radians())
        }
    }
}

/// `q` with its angle reduced to at most `max_deg` (same axis).
fn scale_to(q: Quat, max_deg: f32) -> Quat {
    let a = angle_deg(q);
    if a <= max_deg || a < 1e-6 {
        return q;
    }
    Quat::IDENTITY.slerp(q, (max_deg.max(0.0) / a).clamp(0.0, 1.0))
}
