//! The per-frame solver: [`FrameTargets`] → [`Pose`], with two-bone IK for the legs and arms and
//! joint limits enforced on every local rotation.

use glam::{Quat, Vec3};

use super::rig::{Rig, joint, two_bone_ik};
use super::targets::{FootTarget, FrameTargets, yaw};
use crate::body::limits;
use crate::body::{JOINT_COUNT, PARENTS, Pose};

/// A hanging arm's angle down from the T-pose (radians; 90° would be straight down).
const HANGING_ARM_DOWN_RAD: f32 = 1.36;
/// A hanging arm's elbow bend at rest, and how much more it bends per radian of swing.
const HANGING_ELBOW_RAD: f32 = 0.25;
const SWING_ELBOW_RAD: f32 = 0.9;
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

/// What the solver carries from one frame to the next so that a joint driven past its limit
/// stays on the side it came from.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Continuity {
    /// Per side: the wrist's wanted twist about its bone (degrees), unwrapped over time, so a
    /// target that turns on past ±180° reads as 190° rather than -170°.
    wrist_twist_deg: [Option<f32>; 2],
    /// Per side: the wrist's local rotation in the frame before.
    wrist_local: [Option<Quat>; 2],
    /// Per side: the signed ends of the upper arm's blend from hanging to reaching, a frame
    /// earlier (see [`nlerp_on_path`]).
    shoulder_path: [Option<(Quat, Quat)>; 2],
    /// Per side: the upper arm's wanted twist, unwrapped as the wrist's is.
    shoulder_twist_deg: [Option<f32>; 2],
}

/// The fastest a wrist turns towards its target, radians per frame (12 rad/s at 30 fps). A hand
/// target the wrist cannot reach (a held object turned further than a forearm can follow) leaves
/// the clamped wrist near a singularity of its swing and twist, where a small change of target
/// swings the clamped rotation through a large angle; the wrist follows such jumps at this rate.
const WRIST_MAX_TURN_RAD_PER_FRAME: f32 = 0.4;

/// Solves one frame on its own (no history: a target past a joint's limit is clamped to the
/// nearer side).
pub(crate) fn solve(rig: &Rig, t: &FrameTargets) -> Pose {
    solve_next(rig, t, &mut Continuity::default())
}

/// Solves consecutive frames, keeping each wrist's twist continuous across them.
pub(crate) fn solve_sequence(rig: &Rig, frames: &[FrameTargets]) -> Vec<Pose> {
    let mut continuity = Continuity::default();
    frames
        .iter()
        .map(|f| solve_next(rig, f, &mut continuity))
        .collect()
}

/// Ball joint `i`'s local rotation nearest `local` within its twist limit, with the twist
/// unwrapped against the previous frame's (`prev_twist_deg`, updated). Clamping each frame on its
/// own snaps the joint through twice its twist limit when the wanted twist passes 180° (a held
/// object turned further than the forearm can follow, a hand reaching behind the back).
fn continuous_twist(rig: &Rig, i: usize, local: Quat, prev_twist_deg: &mut Option<f32>) -> Quat {
    let (Some(limit), Some(&axis)) = (rig.limits.get(i), rig.bone_axes.get(i)) else {
        return local;
    };
    let limits::JointLimit::Ball { twist_deg, .. } = *limit else {
        return local;
    };
    let (swing, _) = limits::swing_twist(local.normalize(), axis);
    let raw = limits::signed_twist_deg(local, axis);
    let unwrapped = match *prev_twist_deg {
        Some(prev) => raw + 360.0 * libm::roundf((prev - raw) / 360.0),
        None => raw,
    };
    *prev_twist_deg = Some(unwrapped);
    let bound = (twist_deg - LIMIT_MARGIN_DEG).max(0.0);
    let twist = unwrapped.clamp(-bound, bound);
    (swing * Quat::from_axis_angle(axis, twist.to_radians())).normalize()
}

/// How far the fingers curl about the hand joint while gripping (radians, towards the palm).
const GRIP_CURL_RAD: f32 = 0.35;

/// How much a spinning palm's fingers keep to their scripted direction against the forearm's
/// ([`HandTarget::spin`]): it steadies them when the forearm meets the surface head-on.
const SPIN_FINGERS_PRIOR: f32 = 0.3;

/// The last stretch of an arm's reach (metres) over which the wrist target eases in.
const ARM_SOFT_REACH_M: f32 = 0.04;

/// `target` eased towards `root` as it nears the chain's full `reach` ("soft IK"): the distance
/// follows `reach - soft * exp(-(d - (reach - soft)) / soft)` past `reach - soft`, so the elbow
/// straightens smoothly instead of snapping over the last centimetre (the law of cosines has an
/// unbounded rate at full extension). The shortfall is taken across `palm` (the way the palm
/// faces, into what it holds; `None` for a rig without [`Rig::surface_grips`]), so a hand that
/// falls short slides along the surface it holds instead of sinking into it; without `palm`, or
/// when the distance along it alone is out of reach, it comes in along the line to the shoulder.
fn soften_reach(root: Vec3, target: Vec3, reach: f32, palm: Option<Vec3>) -> Vec3 {
    let to_target = target - root;
    let d = to_target.length();
    let knee = reach - ARM_SOFT_REACH_M;
    if knee <= 0.0 || d <= knee {
        return target;
    }
    let eased = knee + ARM_SOFT_REACH_M * (1.0 - libm::expf(-(d - knee) / ARM_SOFT_REACH_M));
    let on_line = root + to_target * (eased / d);
    let Some(palm) = palm else {
        return on_line;
    };
    let normal = palm.normalize_or_zero();
    let along = to_target.dot(normal);
    let across = to_target - normal * along;
    let across_len = across.length();
    if along.abs() >= eased || across_len <= 1e-6 {
        return on_line;
    }
    let kept = libm::sqrtf(eased * eased - along * along);
    root + normal * along + across * (kept / across_len)
}

/// Solves one frame, carrying `continuity` from the frame before.
fn solve_next(rig: &Rig, t: &FrameTargets, continuity: &mut Continuity) -> Pose {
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
        let q = Quat::from_rotation_y((t.twist + t.stride_twist) * SPINE_SHARE[k])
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
        Quat::from_rotation_y(-0.5 * t.twist - t.stride_twist)
            * Quat::from_rotation_x(0.5 * head_pitch),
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
        let free_shoulder_world = chest
            * Quat::from_rotation_x(-swing)
            * Quat::from_rotation_z(-out * HANGING_ARM_DOWN_RAD);
        let elbow_axis = if s == 0 {
            limits::LEFT_ELBOW_AXIS
        } else {
            -limits::LEFT_ELBOW_AXIS
        };
        let free_elbow_local = Quat::from_axis_angle(
            elbow_axis,
            HANGING_ELBOW_RAD + SWING_ELBOW_RAD * swing.abs() + 0.4 * swing.max(0.0),
        );
        let free_wrist_local = Quat::IDENTITY;

        let (shoulder_world, elbow_local, wrist_local) = if w > 0.0 {
            let (upper_len, lower_len) = rig.arm_lengths[s];
            // Elbows point down and out, a little back.
            let pole = chest * Vec3::new(out * 0.6, -1.0, -0.5);
            let reach = |fingers: Vec3| {
                let hand_rot =
                    super::rig::frame_rotation(Vec3::X * out, rig.palm_normal[s], fingers, h.palm)
                        .unwrap_or(chest);
                let wrist_target = soften_reach(
                    pos[shoulder],
                    h.grip - hand_rot * rig.grip_from_wrist[s],
                    upper_len + lower_len,
                    rig.surface_grips.then_some(h.palm),
                );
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
                (hand_rot, ik)
            };
            let (mut hand_rot, mut ik) = reach(h.fingers);
            if h.spin && rig.surface_grips {
                // A palm pressed flat may turn about its normal: the fingers take the direction
                // on the surface nearest the forearm's, which the wrist can reach. Fingers up on
                // a low face bent the wrist past its limit and drove them into the object.
                let forearm = ik.lower_world * (rest[wrist] - rest[elbow]);
                let palm = h.palm.normalize_or_zero();
                let on_surface = |v: Vec3| v - palm * v.dot(palm);
                let fingers = (on_surface(forearm.normalize_or_zero())
                    + SPIN_FINGERS_PRIOR * on_surface(h.fingers))
                .normalize_or(h.fingers);
                (hand_rot, ik) = reach(fingers);
            }
            let elbow_local_ik = ik.upper_world.conjugate() * ik.lower_world;
            // The forearm at full weight, as the limits will leave it, and the wrist rotation that
            // turns it to the hand target. The wrist then blends in its own frame: blending world
            // rotations let a far-off target drag the clamped wrist through most of a turn in the
            // last frames of a reach or a release.
            let collar_world = world[collar];
            let shoulder_local_held = limits::clamp(
                &rig.limits[shoulder],
                rig.bone_axes[shoulder],
                collar_world.conjugate() * ik.upper_world,
                LIMIT_MARGIN_DEG,
            );
            let elbow_local_held = limits::clamp(
                &rig.limits[elbow],
                rig.bone_axes[elbow],
                elbow_local_ik,
                LIMIT_MARGIN_DEG,
            );
            let forearm_held = collar_world * shoulder_local_held * elbow_local_held;
            let wrist_local_held = continuous_twist(
                rig,
                wrist,
                forearm_held.conjugate() * hand_rot,
                &mut continuity.wrist_twist_deg[s],
            );
            (
                nlerp_on_path(
                    free_shoulder_world,
                    ik.upper_world,
                    w,
                    &mut continuity.shoulder_path[s],
                ),
                nlerp(free_elbow_local, elbow_local_ik, w),
                nlerp(free_wrist_local, wrist_local_held, w),
            )
        } else {
            continuity.wrist_twist_deg[s] = None;
            continuity.shoulder_path[s] = None;
            (free_shoulder_world, free_elbow_local, free_wrist_local)
        };
        let shoulder_local = continuous_twist(
            rig,
            shoulder,
            world[collar].conjugate() * shoulder_world,
            &mut continuity.shoulder_twist_deg[s],
        );
        set_local(shoulder, shoulder_local, rig, &mut local, &mut world);
        place(elbow, rest, &world, &mut pos);
        set_local(elbow, elbow_local, rig, &mut local, &mut world);
        place(wrist, rest, &world, &mut pos);
        let wrist_local = match continuity.wrist_local[s] {
            Some(prev) => turn_at_most(prev, wrist_local, WRIST_MAX_TURN_RAD_PER_FRAME),
            None => wrist_local,
        };
        set_local(wrist, wrist_local, rig, &mut local, &mut world);
        continuity.wrist_local[s] = Some(local[wrist]);
        // A light finger curl while gripping.
        set_local(
            hand,
            Quat::from_axis_angle(Vec3::Z, -out * GRIP_CURL_RAD * w),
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

/// `to`, or the rotation `max_rad` of the way from `from` towards it when it is further.
fn turn_at_most(from: Quat, to: Quat, max_rad: f32) -> Quat {
    let angle = limits::angle_deg(to * from.conjugate()).to_radians();
    if angle <= max_rad || angle < 1e-6 {
        return to;
    }
    from.slerp(to, max_rad / angle).normalize()
}

/// Normalised lerp from `a` to `b` that keeps to one path for the whole of a blend. Plain
/// shortest-path nlerp picks its path afresh each frame; when `a` and `b` are nearly half a turn
/// apart (a hand reaching behind the back from a hanging arm) the shorter side changes from one
/// frame to the next and the blend flips through half a turn. Here the sign of each end follows
/// its own sign a frame earlier (`path`, updated), and the path is chosen as the shorter one only
/// when a blend starts; at `t` = 0 or 1 the path does not matter and is chosen afresh.
fn nlerp_on_path(a: Quat, b: Quat, t: f32, path: &mut Option<(Quat, Quat)>) -> Quat {
    let (a, b) = match *path {
        Some((prev_a, prev_b)) => (
            if a.dot(prev_a) < 0.0 { -a } else { a },
            if b.dot(prev_b) < 0.0 { -b } else { b },
        ),
        None => (a, if a.dot(b) < 0.0 { -b } else { b }),
    };
    *path = if t <= 0.0 || t >= 1.0 {
        None
    } else {
        Some((a, b))
    };
    let blend = a * (1.0 - t) + b * t;
    let len = blend.length();
    if len > 1e-4 {
        blend * (1.0 / len)
    } else {
        nlerp(a, b, t)
    }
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
