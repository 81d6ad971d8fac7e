//! Motion quality: foot skating, ground penetration, joint-limit violations and jerk.

use glam::Vec3;
use serde::Serialize;

use crate::body::limits;
use crate::body::{BodyModel, BodyPart, JOINT_COUNT, JointTransforms};
use crate::motion::{FPS, HumanMotion, Rig};

/// A foot closer to the ground than this (metres) counts as on the ground.
pub const FOOT_GROUND_M: f32 = 0.05;
/// A foot on the ground that moves more than this horizontally in one frame is skating (metres).
pub const FOOT_SKATE_M_PER_FRAME: f32 = 0.025;
/// A joint rotation beyond its limit by more than this (degrees) is a violation.
pub const LIMIT_TOLERANCE_DEG: f32 = 0.01;
/// The fastest a joint of the synthesised motion may turn relative to its parent (rad/s). The
/// release of a throw, the fastest thing the built-in motions do, turns the shoulder at up to
/// about 23 rad/s; a joint snapping through half a turn in one frame (the failure this catches)
/// turns at about 94.
pub const MAX_JOINT_TURN_RAD_PER_S: f32 = 25.0;

/// Quality figures for one motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotionMetrics {
    /// Number of frames.
    pub frames: usize,
    /// Fraction of (foot, frame-to-frame) pairs where the foot is within [`FOOT_GROUND_M`] of the
    /// ground yet a sole point that low moves more than [`FOOT_SKATE_M_PER_FRAME`] horizontally.
    pub foot_skating_ratio: f32,
    /// Deepest any foot goes below the ground (metres, 0 when never below).
    pub max_foot_penetration_m: f32,
    /// Frames with a foot more than 1 cm below the ground.
    pub frames_foot_below_1cm: usize,
    /// (frame, joint) pairs beyond their joint limit.
    pub joint_limit_violations: usize,
    /// The largest excess over a limit, degrees.
    pub worst_limit_excess_deg: f32,
    /// Mean magnitude of the third time derivative of the joint positions, m/s³.
    pub mean_jerk: f32,
    /// The fastest any joint turns relative to its parent between two frames (rad/s): catches
    /// one-frame flips that positions alone can hide.
    pub max_joint_turn_rad_per_s: f32,
    /// The joint index of that turn (SMPL order) and the frame it ends on.
    pub fastest_turn_at: (usize, usize),
}

/// World positions of the foot sole points (heel, toe) per side.
fn sole_world(rig: &Rig, joints: &JointTransforms) -> [[Vec3; 2]; 2] {
    let soles = rig.sole_points();
    let mut out = [[Vec3::ZERO; 2]; 2];
    for s in 0..2 {
        for k in 0..2 {
            let (p, j) = soles[s][k];
            out[s][k] = joints.transform_point(j, p).unwrap_or(p);
        }
    }
    out
}

/// Computes the motion metrics. With `body`, ground penetration uses the skinned contact mesh's
/// foot vertices; without, the rig's heel and toe points.
pub fn motion_metrics(rig: &Rig, body: Option<&BodyModel>, motion: &HumanMotion) -> MotionMetrics {
    let joints: Vec<JointTransforms> = motion
        .poses
        .iter()
        .map(|p| rig.skeleton.forward_kinematics(p))
        .collect();
    let soles: Vec<[[Vec3; 2]; 2]> = joints.iter().map(|j| sole_world(rig, j)).collect();

    // Skating.
    let mut skating = 0usize;
    let mut pairs = 0usize;
    for w in soles.windows(2) {
        for s in 0..2 {
            pairs += 1;
            let mut skates = false;
            for k in 0..2 {
                let (a, b) = (w[0][s][k], w[1][s][k]);
                if a.y.min(b.y) < FOOT_GROUND_M {
                    let moved = Vec3::new(b.x - a.x, 0.0, b.z - a.z).length();
                    if moved > FOOT_SKATE_M_PER_FRAME {
                        skates = true;
                    }
                }
            }
            if skates {
                skating += 1;
            }
        }
    }

    // Penetration.
    let foot_vertices: Vec<u32> = body
        .map(|b| {
            let mut v = b.contact.coarse_part_vertices(BodyPart::LeftFoot);
            v.extend(b.contact.coarse_part_vertices(BodyPart::RightFoot));
            v
        })
        .unwrap_or_default();
    let mut skinned = body.map(|b| vec![Vec3::ZERO; b.contact.vertex_count()]);
    let mut deepest = 0.0f32;
    let mut below = 0usize;
    for (f, j) in joints.iter().enumerate() {
        let mut lowest = soles[f]
            .iter()
            .flatten()
            .fold(f32::INFINITY, |m, p| m.min(p.y));
        if let (Some(b), Some(buf)) = (body, skinned.as_mut())
            && b.contact.skin_positions_into(j, buf).is_ok()
        {
            for &i in &foot_vertices {
                if let Some(p) = buf.get(i as usize) {
                    lowest = lowest.min(p.y);
                }
            }
        }
        deepest = deepest.max(-lowest);
        if lowest < -0.01 {
            below += 1;
        }
    }

    // Joint limits.
    let mut violations = 0usize;
    let mut worst = 0.0f32;
    for pose in &motion.poses {
        for i in 0..JOINT_COUNT {
            let e = limits::excess_deg(&rig.limits[i], rig.bone_axes[i], pose.local_rotations[i]);
            worst = worst.max(e);
            if e > LIMIT_TOLERANCE_DEG {
                violations += 1;
            }
        }
    }

    // Jerk.
    let fps = FPS as f32;
    let mut jerk_sum = 0.0f64;
    let mut jerk_n = 0usize;
    for w in joints.windows(4) {
        for i in 0..JOINT_COUNT {
            let p = [0, 1, 2, 3].map(|k| w[k].world_positions[i]);
            let j3 = p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0];
            jerk_sum += f64::from(j3.length() * fps * fps * fps);
            jerk_n += 1;
        }
    }

    // The fastest local turn.
    let (mut fastest, mut fastest_at) = (0.0f32, (0usize, 0usize));
    for (f, w) in motion.poses.windows(2).enumerate() {
        for i in 0..JOINT_COUNT {
            let turn = w[1].local_rotations[i] * w[0].local_rotations[i].conjugate();
            let rate = limits::angle_deg(turn.normalize()).to_radians() * fps;
            if rate > fastest {
                fastest = rate;
                fastest_at = (i, f + 1);
            }
        }
    }

    MotionMetrics {
        frames: motion.poses.len(),
        foot_skating_ratio: if pairs == 0 {
            0.0
        } else {
            skating as f32 / pairs as f32
        },
        max_foot_penetration_m: deepest.max(0.0),
        frames_foot_below_1cm: below,
        joint_limit_violations: violations,
        worst_limit_excess_deg: worst,
        mean_jerk: if jerk_n == 0 {
            0.0
        } else {
            (jerk_sum / jerk_n as f64) as f32
        },
        max_joint_turn_rad_per_s: fastest,
        fastest_turn_at: fastest_at,
    }
}
