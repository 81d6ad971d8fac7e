//! The per-frame solver: [`FrameTargets`] → [`Pose`], with two-bone IK for the legs and arms and
//! joint limits enforced on every local rotation.

use glam::{Quat, Vec3};

use super::rig::{Rig, joint, two_bone_ik};
use super::targets::{FootTarget, FrameTargets, yaw};
use crate::body::limits;
use crate::body::{JOINT_COUNT, PARENTS, Pose};

/// Shares of the spine's bend and twist taken by spine1, spine2 and spine3.
const SPINE_SHARE: [f32; 3] = [0.4, 0.3, 0.3];
/// Margin kept inside every joint limit, degrees.
const LIMIT_MARGIN_DEG: f32 = 0.5;

/// The foot's world rotation for a target (yaw, then pitch about the foot's own left axis).
pub(crate) fn foot_rotation(target: &FootTarget) -> Quat {
    yaw(target.yaw) * Quat::from_rotation_x(target.pitch)
}

/// The ankle's world position for a foot target on side `s`.
pub(crate) fn ankle_position(rig: &Rig, s: usize, target: &FootTarget) -> Vec3 {
    let geo = &rig.feet[s];
    let pivot = if target.pitch >= 0.0 {
        geo.ball
    } else {
        geo.heel
    };
    let r = foot_rotation(target);
    target.ground + yaw(target.yaw) * pivot + r * (geo.ankle - pivot)
}

/// The pelvis world rotation for the targets.
pub(crate) fn pelvis_rotation(t: &FrameTargets) -> Quat {
    yaw(t.heading + t.pelvis_tilt.y)
        * Quat::from_rotation_x(t.pelvis_tilt.x)
        * Quat::from_rotation_z(t.pelvis_tilt.z)
}

/// Solves one frame.
pub(crate) fn solve(rig: &Rig, t: &FrameTargets) -> Pose {
    let mut local = [Quat::IDENTITY; JOINT_COUNT];
    let mut world = [Quat::IDENTITY; JOINT_COUNT];
    let mut pos = [Vec3::ZERO; JOINT_COUNT];
    let rest = &rig.skeleton.rest_joints;

    // World position of joint i once its parent's world transform is known.
    fn place(
        i: usize,
        rest: &[Vec3; JOINT_COUNT],
        world: &[Quat; JOINT_COUNT],
        pos: &mut [Vec3; JOINT_COUNT],
    ) {
        if let Some(p) = PARENTS[i] {
            pos[i] = pos[p] + world[p] * (rest[i] - rest[p]);
        }
    }
    fn set_local(
        i: usize,
        q: Quat,
        rig: &Rig,
        local: &mut [Quat; JOINT_COUNT],
        world: &mut [Quat; JOINT_COUNT],
    ) {
        let q = limits::clamp(&rig.limits[i], rig.bone_axes[i], q, LIMIT_MARGIN_DEG);
        local[i] = q;
        world[i] = match PARENTS[i] {
            Some(p) => (world[p] * q).normalize(),
            None => q,
        };
    }
    fn set_world(
        i: usize,
        q: Quat,
        rig: &Rig,
        local: &mut [Quat; JOINT_COUNT],
        world: &mut [Quat; JOINT_COUNT],
    ) {
        let parent = PARENTS[i].map_or(Quat::IDENTITY, |p| world[p]);
        set_local(i, parent.conjugate() * q, rig, local, world);
    }

    // Pelvis and spine.
    set_local(
        joint::PELVIS,
        pelvis_rotation(t),
        rig,
        &mut local,
        &mut world,
    );
    pos[joint::PELVIS] = t.pelvis;
    for (k, &sj) in joint::SPINE.iter().enumerate() {
        let q = Quat::from_rotation_y(t.twist * SPINE_SHARE[k])
            * Quat::from_rotation_x(t.bend * SPINE_SHARE[k])
            * Quat::from_rotation_z(-t.side_bend * SPINE_SHARE[k]);
        set_local(sj, q, rig, &mut local, &mut world);
        place(sj, rest, &world, &mut pos);
    }
    // Neck and head: keep the gaze near level, then look down by `look_down`.
    let chest_pitch = t.pelvis_tilt.x + t.bend;
    let head_pitch = -0.7 * chest_pitch + t.look_down;
    set_local(
        joint::NECK,
        Quat::from_rotation_y(-0.5 * t.twist) * Quat::from_rotation_x(0.5 * head_pitch),
        rig,
        &mut local,
        &mut world,
    );
    place(joint::NECK, rest, &world, &mut pos);
    set_local(
        joint::HEAD,
        Quat::from_rotation_x(0.5 * head_pitch),
        rig,
        &mut local,
        &mut world,
    );
    place(joint::HEAD, rest, &world, &mut pos);

    // Legs.
    let pelvis_fwd = world[joint::PELVIS] * Vec3::Z;
    for s in 0..2 {
        let (hip, knee, ankle, toe) = (
            joint::HIP[s],
            joint::KNEE[s],
            joint::ANKLE[s],
            joint::TOE[s],
        );
        place(hip, rest, &world, &mut pos);
        // Raise the heel (pivoting on the ball of the foot) when the ankle would bend past its
        // limit, as people do in a deep crouch.
        let mut foot = t.feet[s];
        let mut ik = leg_ik(rig, s, &foot, pos[hip], pelvis_fwd);
        for _ in 0..16 {
            let ankle_local = ik.lower_world.conjugate() * foot_rotation(&foot);
            if limits::excess_deg(&rig.limits[ankle], rig.bone_axes[ankle], ankle_local) <= 0.0 {
                break;
            }
            foot.pitch = foot.pitch.max(0.0) + 0.04;
            ik = leg_ik(rig, s, &foot, pos[hip], pelvis_fwd);
        }
        let foot = &foot;
        set_world(hip, ik.upper_world, rig, &mut local, &mut world);
        place(knee, rest, &world, &mut pos);
        set_world(knee, ik.lower_world, rig, &mut local, &mut world);
        place(ankle, rest, &world, &mut pos);
        set_world(ankle, foot_rotation(foot), rig, &mut local, &mut world);
        place(toe, rest, &world, &mut pos);
        let toe_local = if foot.pitch > 0.0 {
            Quat::from_rotation_x(-foot.pitch)
        } else {
            Quat::IDENTITY
        };
        set_local(toe, toe_local, rig, &mut local, &mut world);
    }

    // Arms.
    let chest = world[joint::SPINE[2]];
    for s in 0..2 {
        let out = if s == 0 { 1.0 } else { -1.0 };
        let (collar, shoulder, elbow, wrist, hand) = (
            joint::COLLAR[s],
            joint::SHOULDER[s],
            joint::ELBOW[s],
            joint::WRIST[s],
            joint::HAND[s],
        );
        let h = &t.hands[s];
        let w = smooth(h.weight.clamp(0.0, 1.0));
        // Collar: shrug for overhead work, a little protraction when reaching.
        let reach_up = if w > 0.0 {
            ((h.grip.y - pos[joint::SPINE[2]].y - 0.1) / 0.5).clamp(0.0, 1.0) * w
        } else {
            0.0
        };
        let shrug = t.shrug[s].max(reach_up).clamp(0.0, 1.0);
        set_local(
            collar,
            Quat::from_rotation_z(out * 0.30 * shrug) * Quat::from_rotation_y(-out * 0.12 * w),
            rig,
            &mut local,
            &mut world,
        );
        place(collar, rest, &world, &mut pos);
        place(shoulder, rest, &world, &mut pos);

        // The hanging arm, in the chest frame.
        let swing = t.arm_swing[s];
        let free_shoulder_world =
            chest * Quat::from_rotation_x(-swing) * Quat::from_rotation_z(-out * 1.36);
        let elbow_axis = if s == 0 {
            limits::LEFT_ELBOW_AXIS
        } else {
            -limits::LEFT_ELBOW_AXIS
        };
        let free_elbow_local = Quat::from_axis_angle(elbow_axis, 0.25 + 0.5 * swing.max(0.0));
        let free_wrist_local = Quat::IDENTITY;

        let (shoulder_world, elbow_local, wrist_world) = if w > 0.0 {
            let hand_rot =
                super::rig::frame_rotation(Vec3::X * out, Vec3::NEG_Y, h.fingers, h.palm)
                    .unwrap_or(chest);
            let wrist_target = h.grip - hand_rot * rig.grip_from_wrist[s];
            // Elbows point down and out, a little back.
            let pole = chest * Vec3::new(out * 0.6, -1.0, -0.5);
            let ik = two_bone_ik(
                rest[shoulder],
                rest[elbow],
                rest[wrist],
                elbow_axis,
                0.05,
                pos[shoulder],
                wrist_target,
                pole,
            );
            let elbow_local_ik = ik.upper_world.conjugate() * ik.lower_world;
            let free_wrist_world = free_shoulder_world * free_elbow_local * free_wrist_local;
            (
                nlerp(free_shoulder_world, ik.upper_world, w),
                nlerp(free_elbow_local, elbow_local_ik, w),
                nlerp(free_wrist_world, hand_rot, w),
            )
        } else {
            (
                free_shoulder_world,
                free_elbow_local,
                free_shoulder_world * free_elbow_local * free_wrist_local,
            )
        };
        set_world(shoulder, shoulder_world, rig, &mut local, &mut world);
        place(elbow, rest, &world, &mut pos);
        set_local(elbow, elbow_local, rig, &mut local, &mut world);
        place(wrist, rest, &world, &mut pos);
        set_world(wrist, wrist_world, rig, &mut local, &mut world);
        // A light finger curl while gripping.
        set_local(
            hand,
            Quat::from_axis_angle(Vec3::Z, -out * 0.35 * w),
            rig,
            &mut local,
            &mut world,
        );
    }

    Pose {
        local_rotations: local,
        root_translation: t.pelvis - rest[joint::PELVIS],
    }
}

/// Two-bone IK of leg `s` to the foot target, knee towards the foot's and the pelvis's forward.
fn leg_ik(
    rig: &Rig,
    s: usize,
    foot: &FootTarget,
    hip: Vec3,
    pelvis_fwd: Vec3,
) -> super::rig::TwoBone {
    let rest = &rig.skeleton.rest_joints;
    let target = ankle_position(rig, s, foot);
    let foot_fwd = yaw(foot.yaw) * Vec3::Z;
    let pole = (foot_fwd + pelvis_fwd).normalize_or(pelvis_fwd);
    two_bone_ik(
        rest[joint::HIP[s]],
        rest[joint::KNEE[s]],
        rest[joint::ANKLE[s]],
        limits::KNEE_AXIS,
        0.0,
        hip,
        target,
        pole,
    )
}

/// Shortest-path normalised lerp between two rotations.
fn nlerp(a: Quat, b: Quat, t: f32) -> Quat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    (a * (1.0 - t) + b * t).normalize()
}

/// Smoothstep.
pub(crate) fn smooth(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}
