//! Fitting HumanML3D-style joint positions (SMPL joints `0..22`) onto a [`Skeleton`] with IK.
//!
//! Input frames: world positions in metres, Y up, ground y = 0, as HumanML3D and the models
//! trained on it (MDM, MoMask, T2M-GPT) write them; the person faces +Z at frame 0 with +X to
//! their left, like our body frame. The output keeps *our* bone lengths: every pose is played
//! through [`Skeleton::forward_kinematics`], so only bone directions are matched.
//!
//! Per frame, joints are solved parents first, each joint's world rotation chosen to turn its rest
//! bone(s) onto the target direction(s):
//! - pelvis: the hip axis (right hip → left hip) exactly, the spine direction as close as possible;
//! - hips and knees: thigh/shin directions exactly, twist from the knee's hinge plane (the plane
//!   of hip, knee and ankle), blended towards the foot's direction as the leg straightens, so the
//!   twist stays stable when the hinge plane is undefined;
//! - shoulders and elbows: the same with the elbow's hinge plane; where the arm is straight
//!   (the plane undefined) the upper arm's twist is carried over from the nearest frames where
//!   the elbow is clearly bent, so that it never flips (least twist from the parent in a clip
//!   whose arm is never bent);
//! - spine1/spine2: twist interpolated between the hip axis and the shoulder axis; spine3: the
//!   shoulder axis;
//! - ankles, collars, neck: the least rotation from the parent's frame (the 22 joints carry no
//!   twist for them);
//! - leaves (feet, head, wrists) and the hands (22, 23, absent in HumanML3D) keep their parent's
//!   rotation.
//!
//! Root translation: the pelvis follows the target pelvis exactly in x and z. In y, one constant
//! offset for the whole clip makes the fitted feet's lowest point (ankles and toes over all
//! frames) as high as the target's lowest foot point, so a body whose legs are longer or shorter
//! than the source's neither sinks into nor floats above the ground the source stood on. For a
//! target made by this skeleton the offset is zero.

use glam::{Quat, Vec3};

use super::{HumanMotion, MAX_FRAMES, MotionError, MotionSource};
use crate::body::{HUMANML3D_JOINT_COUNT, JOINT_COUNT, JOINT_NAMES, PARENTS, Pose, Skeleton};
use crate::geometry::RigidTransform;

/// Largest coordinate magnitude accepted, metres (anything larger is not a human motion).
pub const MAX_COORDINATE_M: f32 = 10_000.0;

/// Joint ids used below (SMPL order).
const PELVIS: usize = 0;
const L_HIP: usize = 1;
const R_HIP: usize = 2;
const SPINE1: usize = 3;
const L_KNEE: usize = 4;
const R_KNEE: usize = 5;
const SPINE2: usize = 6;
const L_ANKLE: usize = 7;
const R_ANKLE: usize = 8;
const SPINE3: usize = 9;
const L_FOOT: usize = 10;
const R_FOOT: usize = 11;
const NECK: usize = 12;
const L_COLLAR: usize = 13;
const R_COLLAR: usize = 14;
const HEAD: usize = 15;
const L_SHOULDER: usize = 16;
const R_SHOULDER: usize = 17;
const L_ELBOW: usize = 18;
const R_ELBOW: usize = 19;
const L_WRIST: usize = 20;
const R_WRIST: usize = 21;

/// Foot joints whose lowest point sets the clip's ground offset.
const FOOT_JOINTS: [usize; 4] = [L_ANKLE, R_ANKLE, L_FOOT, R_FOOT];

/// Shortest target bone treated as a direction, metres (coincident joints carry no direction).
const MIN_BONE_M: f32 = 1e-6;

/// Below this sine of the knee/elbow angle the hinge plane is ignored; above `HINGE_FULL` it is
/// used alone; in between the two estimates blend smoothly.
const HINGE_NONE: f32 = 0.05;
const HINGE_FULL: f32 = 0.25;

/// Knee bends below this angle are checked for hyperextension against the foot's twist.
const HYPEREXTENSION_CHECK_RAD: f32 = 0.5;

/// How far the fitted joint positions are from the targets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitResidual {
    /// Mean distance over all frames and the 22 joints, metres.
    pub mean_m: f32,
    /// Largest distance, metres.
    pub max_m: f32,
}

/// Checks joint-position frames: at least one, at most [`MAX_FRAMES`], all finite and within
/// [`MAX_COORDINATE_M`].
pub fn validate_joint_positions(
    joints: &[[Vec3; HUMANML3D_JOINT_COUNT]],
) -> Result<(), MotionError> {
    if joints.is_empty() {
        return Err(MotionError::Fit("the motion has no frames".into()));
    }
    if joints.len() > MAX_FRAMES {
        return Err(MotionError::TooLong {
            frames: joints.len(),
        });
    }
    for (f, frame) in joints.iter().enumerate() {
        for (j, p) in frame.iter().enumerate() {
            if !p.is_finite() {
                return Err(MotionError::Fit(format!(
                    "frame {f}, joint {}: position is not a finite number",
                    JOINT_NAMES[j]
                )));
            }
            if p.abs().max_element() > MAX_COORDINATE_M {
                return Err(MotionError::Fit(format!(
                    "frame {f}, joint {}: coordinate beyond {MAX_COORDINATE_M} m",
                    JOINT_NAMES[j]
                )));
            }
        }
    }
    Ok(())
}

/// Fits HumanML3D joint positions (one `[Vec3; 22]` per frame, world frame, metres) onto
/// `skeleton`. The result has one pose per input frame (no resampling: give frames at
/// [`super::FPS`]), empty steps and contacts, identity object transforms and
/// [`MotionSource::HumanMl3d`].
pub fn fit_joint_positions(
    skeleton: &Skeleton,
    joints: &[[Vec3; HUMANML3D_JOINT_COUNT]],
) -> Result<HumanMotion, MotionError> {
    validate_joint_positions(joints)?;
    if skeleton.rest_joints.iter().any(|p| !p.is_finite()) {
        return Err(MotionError::Fit(
            "the skeleton has non-finite rest joints".into(),
        ));
    }
    let rest = RestFrame::new(skeleton);
    // Two passes: the first measures what each frame's elbow hinge says of the upper arms'
    // twist, the second fits with that twist carried across frames where the arm is straight.
    let measured: Vec<[Option<ArmTwist>; 2]> = joints
        .iter()
        .map(|frame| fit_frame(skeleton, &rest, frame, None).1)
        .collect();
    let left = resolve_arm_twist(measured.iter().map(|m| m[0]));
    let right = resolve_arm_twist(measured.iter().map(|m| m[1]));
    let mut poses: Vec<Pose> = joints
        .iter()
        .zip(left.iter().zip(&right))
        .map(|(frame, (&l, &r))| fit_frame(skeleton, &rest, frame, Some([l, r])).0)
        .collect();
    // One vertical offset for the clip: the fitted feet's lowest point meets the target's.
    let mut target_low = f32::INFINITY;
    let mut fitted_low = f32::INFINITY;
    for (pose, frame) in poses.iter().zip(joints) {
        let fk = skeleton.forward_kinematics(pose);
        for &j in &FOOT_JOINTS {
            target_low = target_low.min(frame[j].y);
            fitted_low = fitted_low.min(fk.world_positions[j].y);
        }
    }
    let lift = target_low - fitted_low;
    if lift.is_finite() {
        for pose in &mut poses {
            pose.root_translation.y += lift;
        }
    }
    let frames = poses.len();
    Ok(HumanMotion {
        poses,
        steps: Vec::new(),
        contacts: Vec::new(),
        world_from_object_rest: RigidTransform::IDENTITY,
        intended_world_from_object: vec![RigidTransform::IDENTITY; frames],
        source: MotionSource::HumanMl3d,
    })
}

/// Mean and largest distance between `motion`'s joints (forward kinematics on `skeleton`) and
/// the targets `joints`, over the 22 HumanML3D joints of every frame. The frame counts must agree.
pub fn fit_error(
    skeleton: &Skeleton,
    joints: &[[Vec3; HUMANML3D_JOINT_COUNT]],
    motion: &HumanMotion,
) -> Result<FitResidual, MotionError> {
    if joints.len() != motion.poses.len() || joints.is_empty() {
        return Err(MotionError::Fit(format!(
            "cannot compare {} target frames with {} motion frames",
            joints.len(),
            motion.poses.len()
        )));
    }
    let mut sum = 0.0f64;
    let mut max = 0.0f32;
    for (pose, frame) in motion.poses.iter().zip(joints) {
        let fk = skeleton.forward_kinematics(pose);
        for (fitted, target) in fk.world_positions.iter().zip(frame) {
            let d = fitted.distance(*target);
            sum += f64::from(d);
            max = max.max(d);
        }
    }
    let count = (joints.len() * HUMANML3D_JOINT_COUNT) as f64;
    Ok(FitResidual {
        mean_m: (sum / count) as f32,
        max_m: max,
    })
}

/// Directions of the rest skeleton that the fit aligns (body frame).
struct RestFrame {
    bones: [Vec3; JOINT_COUNT],
    hip_axis: Vec3,
    shoulder_axis: Vec3,
    pelvis_up: Vec3,
}

impl RestFrame {
    fn new(skeleton: &Skeleton) -> Self {
        let r = &skeleton.rest_joints;
        Self {
            bones: skeleton.rest_bone_offsets(),
            hip_axis: r[L_HIP] - r[R_HIP],
            shoulder_axis: r[L_SHOULDER] - r[R_SHOULDER],
            pelvis_up: r[SPINE1] - r[PELVIS],
        }
    }
}

/// The rest hinge axis of a knee (+X: the shin swings back) in the `cross(upper, lower)` sense.
const KNEE_HINGE_REST: Vec3 = Vec3::X;

/// The rest hinge axis of an elbow: in the T-pose the forearm flexes forwards (+Z), so
/// `cross(upper, lower)` is −Y for the left arm (along +X) and +Y for the right (along −X).
fn elbow_hinge_rest(left: bool) -> Vec3 {
    if left { Vec3::NEG_Y } else { Vec3::Y }
}

/// Fits one frame. `arm_twist_rad` gives each upper arm's twist about its bone from the least
/// twist (left, right; from [`resolve_arm_twist`]); without it the elbow hinge of this frame
/// alone sets it. Also returns what this frame's elbow hinges say of that twist.
fn fit_frame(
    skeleton: &Skeleton,
    rest: &RestFrame,
    t: &[Vec3; HUMANML3D_JOINT_COUNT],
    arm_twist_rad: Option<[f32; 2]>,
) -> (Pose, [Option<ArmTwist>; 2]) {
    let mut world = [Quat::IDENTITY; JOINT_COUNT];
    let mut measured = [None; 2];

    // Pelvis: hip axis exact, spine as close as possible.
    world[PELVIS] = align(
        rest.hip_axis,
        t[L_HIP] - t[R_HIP],
        rest.pelvis_up,
        t[SPINE1] - t[PELVIS],
        Quat::IDENTITY,
    );

    // Legs: thigh and shin with the knee hinge, blended towards the foot when straight.
    for (hip, knee, ankle, foot) in [
        (L_HIP, L_KNEE, L_ANKLE, L_FOOT),
        (R_HIP, R_KNEE, R_ANKLE, R_FOOT),
    ] {
        let parent = world[PELVIS];
        let thigh = t[knee] - t[hip];
        let shin = t[ankle] - t[knee];
        let rest_thigh = rest.bones[knee];
        // Twist for a straight leg: the foot's forward direction (the plane of thigh and toes).
        let by_foot = align(
            rest_thigh,
            thigh,
            rest.bones[foot].cross(rest_thigh),
            (t[foot] - t[ankle]).cross(thigh),
            parent,
        );
        let chain = Chain {
            rest_upper: rest_thigh,
            rest_lower: rest.bones[ankle],
            hinge: KNEE_HINGE_REST,
        };
        let by_knee = chain.solve_upper(thigh, shin, by_foot);
        // A knee does not bend backwards: for a nearly straight leg, a hinge plane half a turn
        // from the foot's means a hyperextended (or noisy) knee, and the foot's twist is the
        // better guess. (Bent further, the foot may point along the thigh and its plane flips.)
        let nearly_straight = thigh.angle_between(shin) < HYPEREXTENSION_CHECK_RAD;
        world[hip] =
            if nearly_straight && by_knee.angle_between(by_foot) > core::f32::consts::FRAC_PI_2 {
                by_foot
            } else {
                by_knee
            };
        world[knee] = align(
            rest.bones[ankle],
            shin,
            KNEE_HINGE_REST,
            world[hip] * KNEE_HINGE_REST,
            world[hip],
        );
        // Ankle: least twist from the shin.
        world[ankle] = swing(world[knee], rest.bones[foot], t[foot] - t[ankle]);
        world[foot] = world[ankle];
    }

    // Spine: twist spread between the hip axis and the shoulder axis.
    let target_hip_axis = t[L_HIP] - t[R_HIP];
    let target_shoulder_axis = t[L_SHOULDER] - t[R_SHOULDER];
    for (joint, child, w) in [(SPINE1, SPINE2, 1.0 / 3.0), (SPINE2, SPINE3, 2.0 / 3.0)] {
        let parent = world[PARENTS[joint].unwrap_or(PELVIS)];
        let rest_side = axis_lerp(rest.hip_axis, rest.shoulder_axis, w);
        let target_side = axis_lerp(target_hip_axis, target_shoulder_axis, w);
        world[joint] = align(
            rest.bones[child],
            t[child] - t[joint],
            rest_side,
            target_side,
            parent,
        );
    }
    world[SPINE3] = align(
        rest.bones[NECK],
        t[NECK] - t[SPINE3],
        rest.shoulder_axis,
        target_shoulder_axis,
        world[SPINE2],
    );
    world[NECK] = swing(world[SPINE3], rest.bones[HEAD], t[HEAD] - t[NECK]);
    world[HEAD] = world[NECK];

    // Arms: collar by least twist, upper arm and forearm with the elbow hinge.
    for (side, (collar, shoulder, elbow, wrist, left)) in [
        (L_COLLAR, L_SHOULDER, L_ELBOW, L_WRIST, true),
        (R_COLLAR, R_SHOULDER, R_ELBOW, R_WRIST, false),
    ]
    .into_iter()
    .enumerate()
    {
        world[collar] = swing(world[SPINE3], rest.bones[shoulder], t[shoulder] - t[collar]);
        let upper = t[elbow] - t[shoulder];
        let lower = t[wrist] - t[elbow];
        let hinge_rest = elbow_hinge_rest(left);
        let swing_only = swing(world[collar], rest.bones[elbow], upper);
        let chain = Chain {
            rest_upper: rest.bones[elbow],
            rest_lower: rest.bones[wrist],
            hinge: hinge_rest,
        };
        let hinge = chain.hinge_upper(upper, lower, swing_only);
        measured[side] = hinge.map(|(bent, weight)| ArmTwist {
            hinge_rad: twist_about(bent * swing_only.inverse(), upper),
            weight,
        });
        world[shoulder] = match (arm_twist_rad, direction(upper)) {
            (Some(twist), Some(axis)) => {
                (Quat::from_axis_angle(axis, twist[side]) * swing_only).normalize()
            }
            _ => hinge.map_or(swing_only, |(bent, w)| {
                swing_only.slerp(bent, w).normalize()
            }),
        };
        world[elbow] = align(
            rest.bones[wrist],
            lower,
            hinge_rest,
            world[shoulder] * hinge_rest,
            world[shoulder],
        );
        world[wrist] = world[elbow];
    }
    // Hands (absent in HumanML3D) keep the wrists' rotation.
    world[22] = world[L_WRIST];
    world[23] = world[R_WRIST];

    let mut pose = Pose::rest();
    for i in 0..JOINT_COUNT {
        let parent = PARENTS[i].map_or(Quat::IDENTITY, |p| world[p]);
        pose.local_rotations[i] = (parent.inverse() * world[i]).normalize();
    }
    pose.root_translation = t[PELVIS] - skeleton.rest_joints[PELVIS];
    (pose, measured)
}

/// What one frame's elbow hinge says of its upper arm's twist.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ArmTwist {
    /// The hinge's twist about the upper bone, from the least twist, radians.
    hinge_rad: f32,
    /// How far the hinge plane is trusted: 0 for a straight arm, 1 once clearly bent.
    weight: f32,
}

/// The signed angle of `rotation` about `axis` (its twist), radians in (-π, π].
fn twist_about(rotation: Quat, axis: Vec3) -> f32 {
    let axis = axis.try_normalize().unwrap_or(Vec3::ZERO);
    let along = Vec3::new(rotation.x, rotation.y, rotation.z).dot(axis);
    wrap_pi(2.0 * libm::atan2f(along, rotation.w))
}

/// `angle` wrapped into (-π, π].
fn wrap_pi(angle: f32) -> f32 {
    let tau = core::f32::consts::TAU;
    let wrapped = angle - tau * libm::roundf(angle / tau);
    if wrapped <= -core::f32::consts::PI {
        wrapped + tau
    } else {
        wrapped
    }
}

/// One upper arm's twist for every frame. Where the elbow is clearly bent the hinge sets it;
/// a straight arm's twist is undefined, so it is interpolated between the nearest clearly bent
/// frames (unwrapped, so that it never turns the long way), and the hinge of a slightly bent
/// arm is blended in by its weight. Without any bent frame the arm keeps the least twist.
fn resolve_arm_twist(measured: impl Iterator<Item = Option<ArmTwist>>) -> Vec<f32> {
    let measured: Vec<Option<ArmTwist>> = measured.collect();
    // Clearly bent frames, with their twist unwrapped along the clip.
    let mut anchors: Vec<(usize, f32)> = Vec::new();
    for (frame, m) in measured.iter().enumerate() {
        let Some(m) = m.filter(|m| m.weight >= 1.0) else {
            continue;
        };
        let twist = match anchors.last() {
            Some(&(_, previous)) => previous + wrap_pi(m.hinge_rad - previous),
            None => m.hinge_rad,
        };
        anchors.push((frame, twist));
    }
    let mut next = 0;
    measured
        .iter()
        .enumerate()
        .map(|(frame, m)| {
            while next < anchors.len() && anchors[next].0 < frame {
                next += 1;
            }
            let carried = match (next.checked_sub(1).map(|i| anchors[i]), anchors.get(next)) {
                (_, Some(&(f, twist))) if f == frame => twist,
                (Some((f0, a)), Some(&(f1, b))) => {
                    a + (b - a) * (frame - f0) as f32 / (f1 - f0) as f32
                }
                (Some((_, a)), None) => a,
                (None, Some(&(_, b))) => b,
                (None, None) => 0.0,
            };
            match m {
                Some(m) => carried + m.weight * wrap_pi(m.hinge_rad - carried),
                None => carried,
            }
        })
        .collect()
}

/// A two-bone chain (thigh and shin, upper arm and forearm) whose middle joint is a hinge.
struct Chain {
    /// Rest direction of the upper bone (body frame).
    rest_upper: Vec3,
    /// Rest direction of the lower bone.
    rest_lower: Vec3,
    /// Rest hinge axis: a positive turn about it is the natural bend.
    hinge: Vec3,
}

impl Chain {
    /// The upper joint's world rotation: the upper bone exactly on `upper`, twisted so that a
    /// pure hinge bend of the middle joint (by the target's bend angle) puts the lower bone on
    /// `lower`. As the chain straightens (the hinge plane becomes undefined) the twist blends
    /// into `fallback`'s (which must also put the upper bone on `upper`).
    fn solve_upper(&self, upper: Vec3, lower: Vec3, fallback: Quat) -> Quat {
        self.hinge_upper(upper, lower, fallback)
            .map_or(fallback, |(bent, w)| fallback.slerp(bent, w).normalize())
    }

    /// The upper joint's world rotation that the hinge plane alone gives, with the weight it
    /// deserves (0 to 1, from how bent the chain is); `None` when straight or degenerate.
    fn hinge_upper(&self, upper: Vec3, lower: Vec3, fallback: Quat) -> Option<(Quat, f32)> {
        let (Some(u), Some(l), Some(t0), Some(s0), Some(h)) = (
            direction(upper),
            direction(lower),
            self.rest_upper.try_normalize(),
            self.rest_lower.try_normalize(),
            self.hinge.try_normalize(),
        ) else {
            return None;
        };
        let w = smoothstep(HINGE_NONE, HINGE_FULL, u.cross(l).length());
        if w <= 0.0 {
            return None;
        }
        // Bend angle beta about the hinge with angle(t0, R(h, beta) s0) = angle(u, l):
        // t0 . R s0 = a + b cos(beta) + c sin(beta).
        let a = h.dot(t0) * h.dot(s0);
        let b = t0.dot(s0) - a;
        let c = t0.dot(h.cross(s0));
        let r = libm::sqrtf(b * b + c * c);
        if r <= 1e-6 {
            return None;
        }
        let phi = libm::atan2f(c, b);
        let gamma = libm::acosf(((u.dot(l) - a) / r).clamp(-1.0, 1.0));
        let beta = phi + gamma;
        let bent_rest = Quat::from_axis_angle(h, beta) * s0;
        Some((align(t0, u, bent_rest, l, fallback), w))
    }
}

fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// `a` and `b` normalised and mixed with weight `w` on `b` (zero when degenerate).
fn axis_lerp(a: Vec3, b: Vec3, w: f32) -> Vec3 {
    let a = a.try_normalize().unwrap_or(Vec3::ZERO);
    let b = b.try_normalize().unwrap_or(Vec3::ZERO);
    a * (1.0 - w) + b * w
}

/// The world rotation that turns the rest bone `rest_bone` (already placed by `parent`) onto
/// `target` with the least extra rotation; `parent` when the target carries no direction.
fn swing(parent: Quat, rest_bone: Vec3, target: Vec3) -> Quat {
    let (Some(from), Some(to)) = ((parent * rest_bone).try_normalize(), direction(target)) else {
        return parent;
    };
    (Quat::from_rotation_arc(from, to) * parent).normalize()
}

/// A world rotation taking `rest_primary` exactly onto `target_primary` and `rest_secondary` as
/// close as possible to `target_secondary` (by twisting about the primary). Falls back to the
/// least rotation from `parent` when the secondary is degenerate, and to `parent` when the
/// primary is.
fn align(
    rest_primary: Vec3,
    target_primary: Vec3,
    rest_secondary: Vec3,
    target_secondary: Vec3,
    parent: Quat,
) -> Quat {
    let (Some(a_rest), Some(a_target)) = (rest_primary.try_normalize(), direction(target_primary))
    else {
        return parent;
    };
    let swung = swing(parent, rest_primary, target_primary);
    let base = Quat::from_rotation_arc(a_rest, a_target);
    let b_now = perpendicular(base * rest_secondary, a_target);
    let b_target = perpendicular(target_secondary, a_target);
    let (Some(b_now), Some(b_target)) = (b_now, b_target) else {
        return swung;
    };
    let angle = libm::atan2f(b_now.cross(b_target).dot(a_target), b_now.dot(b_target));
    (Quat::from_axis_angle(a_target, angle) * base).normalize()
}

/// `v` without its component along the unit `axis`, normalised; `None` when nearly parallel.
fn perpendicular(v: Vec3, axis: Vec3) -> Option<Vec3> {
    let v = v.try_normalize()?;
    let p = v - axis * v.dot(axis);
    if p.length_squared() < 1e-8 {
        return None;
    }
    p.try_normalize()
}

/// The unit direction of a target bone; `None` for coincident joints.
fn direction(v: Vec3) -> Option<Vec3> {
    if v.length() < MIN_BONE_M {
        return None;
    }
    v.try_normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bent(hinge_rad: f32) -> Option<ArmTwist> {
        Some(ArmTwist {
            hinge_rad,
            weight: 1.0,
        })
    }

    #[test]
    fn a_straight_arm_carries_the_twist_of_its_bent_neighbours_the_short_way() {
        // Bent at 3.0 rad, straight for three frames, bent again at -3.0 rad (0.28 rad further
        // on, across the ±π seam): the straight frames step across the seam, not back through 0.
        let twist = resolve_arm_twist([bent(3.0), None, None, None, bent(-3.0)].into_iter());
        let tau = core::f32::consts::TAU;
        let step = (tau - 6.0) / 4.0;
        for (k, got) in twist.iter().enumerate() {
            let want = 3.0 + step * k as f32;
            assert!((got - want).abs() < 1e-5, "{twist:?}");
        }
        // A slightly bent frame blends its hinge in by its weight.
        let half = Some(ArmTwist {
            hinge_rad: 1.0,
            weight: 0.5,
        });
        let twist = resolve_arm_twist([bent(0.0), half, bent(0.0)].into_iter());
        assert!((twist[1] - 0.5).abs() < 1e-6, "{twist:?}");
        // Before the first and after the last bent frame the nearest one holds; a clip that is
        // never bent keeps the least twist.
        let twist = resolve_arm_twist([None, bent(0.4), None].into_iter());
        assert_eq!(twist, [0.4, 0.4, 0.4]);
        assert_eq!(resolve_arm_twist([None, None].into_iter()), [0.0, 0.0]);
    }

    #[test]
    fn twist_about_reads_the_signed_angle() {
        let axis = Vec3::new(1.0, 2.0, -0.5).normalize();
        for angle in [-3.0f32, -1.0, 0.0, 0.5, 2.9] {
            let got = twist_about(Quat::from_axis_angle(axis, angle), axis);
            assert!((got - angle).abs() < 1e-5, "{angle}: {got}");
        }
    }

    #[test]
    fn align_is_exact_on_primary_and_secondary() {
        let q = Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 1.1);
        let a = Vec3::new(0.1, -1.0, 0.05);
        let b = Vec3::X;
        let r = align(a, q * a, b, q * b, Quat::IDENTITY);
        assert!(r.angle_between(q) < 1e-4, "{r:?} vs {q:?}");
    }

    #[test]
    fn degenerate_targets_fall_back_to_parent() {
        let parent = Quat::from_rotation_y(0.5);
        assert_eq!(align(Vec3::X, Vec3::ZERO, Vec3::Y, Vec3::Y, parent), parent);
        let r = align(Vec3::X, Vec3::Z, Vec3::Y, Vec3::ZERO, Quat::IDENTITY);
        assert!((r * Vec3::X - Vec3::Z).length() < 1e-5);
    }
}
