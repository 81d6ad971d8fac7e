//! A skeleton measured for motion synthesis: bone lengths, foot geometry, grip points, limits,
//! and the two-bone IK that the legs and arms use.

use glam::{Quat, Vec3};

use super::MotionError;
use crate::body::limits::{self, JointLimit};
use crate::body::{BodyMesh, BodyModel, JOINT_COUNT, Skeleton};

/// The most the palm is rolled about the fingers to meet a surface flat ([`Rig::fit_grips_to_hands`]).
const MAX_PALM_ROLL_DEG: i32 = 20;

/// SMPL joint indices the synthesiser uses.
pub(crate) mod joint {
    pub const PELVIS: usize = 0;
    pub const HIP: [usize; 2] = [1, 2];
    pub const SPINE: [usize; 3] = [3, 6, 9];
    pub const KNEE: [usize; 2] = [4, 5];
    pub const ANKLE: [usize; 2] = [7, 8];
    pub const TOE: [usize; 2] = [10, 11];
    pub const NECK: usize = 12;
    pub const COLLAR: [usize; 2] = [13, 14];
    pub const HEAD: usize = 15;
    pub const SHOULDER: [usize; 2] = [16, 17];
    pub const ELBOW: [usize; 2] = [18, 19];
    pub const WRIST: [usize; 2] = [20, 21];
    pub const HAND: [usize; 2] = [22, 23];
}

/// Where a flat foot's parts sit relative to its *ground point* (the point on the sole plane right
/// below the ankle), in the foot's rest frame (body axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootGeometry {
    /// The ankle joint.
    pub ankle: Vec3,
    /// The ball of the foot (the toe joint), the pivot when the heel rises.
    pub ball: Vec3,
    /// The back of the heel on the sole, the pivot when the toes rise.
    pub heel: Vec3,
    /// The tip of the toes on the sole.
    pub toe: Vec3,
}

/// A skeleton prepared for motion synthesis and motion metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    /// The skeleton (rest joints in the body frame).
    pub skeleton: Skeleton,
    /// Per side (0 = left, 1 = right): foot geometry.
    pub feet: [FootGeometry; 2],
    /// Per side: rest ground point of the foot (below the ankle, y = 0), body frame.
    pub rest_foot_ground: [Vec3; 2],
    /// Half the distance between the feet when standing naturally, metres.
    pub stance_half_width: f32,
    /// Per side: hip-knee and knee-ankle lengths.
    pub leg_lengths: [(f32, f32); 2],
    /// Per side: shoulder-elbow and elbow-wrist lengths.
    pub arm_lengths: [(f32, f32); 2],
    /// Per side: the palm's grip point relative to the wrist, in the rest hand frame: where the
    /// hand meets a flat surface it holds.
    pub grip_from_wrist: [Vec3; 2],
    /// Per side: the way the palm faces, in the rest hand frame (the fingers run along ±X): what
    /// a grip turns to face the surface it holds.
    pub palm_normal: [Vec3; 2],
    /// Whether the grips were measured on the hands' mesh ([`Self::for_body`]): then a hand that
    /// falls short of its grip slides along the surface it holds, and a pressing palm may turn
    /// about its normal. A rig of the skeleton alone keeps the skeleton's grips, which the
    /// physics simulation of the training data grips with (a simulated hand grips within 2 cm
    /// of the surface: sliding short, the hands missed a table's edge and let a pushed ball roll
    /// over them).
    pub surface_grips: bool,
    /// Rest bone axis of each joint (for limits).
    pub bone_axes: [Vec3; JOINT_COUNT],
    /// Joint limits.
    pub limits: [JointLimit; JOINT_COUNT],
}

impl Rig {
    /// Measures `skeleton`; fails if it is not an upright human in a T-pose-like rest pose.
    pub fn new(skeleton: &Skeleton) -> Result<Self, MotionError> {
        let j = &skeleton.rest_joints;
        let bad = |what: &str| Err(MotionError::Plan(format!("unsupported skeleton: {what}")));
        if j.iter().any(|p| !p.is_finite()) {
            return bad("non-finite joints");
        }
        if !(j[joint::HEAD].y > j[joint::PELVIS].y && j[joint::PELVIS].y > 0.3) {
            return bad("not upright (head above pelvis above the ground)");
        }
        if !(j[joint::WRIST[0]].x > j[joint::SHOULDER[0]].x + 0.2
            && j[joint::WRIST[1]].x < j[joint::SHOULDER[1]].x - 0.2)
        {
            return bad("arms are not out to the sides (expected a T-pose, left arm along +X)");
        }
        let mut feet = [FootGeometry {
            ankle: Vec3::ZERO,
            ball: Vec3::ZERO,
            heel: Vec3::ZERO,
            toe: Vec3::ZERO,
        }; 2];
        let mut rest_foot_ground = [Vec3::ZERO; 2];
        let mut leg_lengths = [(0.0, 0.0); 2];
        let mut arm_lengths = [(0.0, 0.0); 2];
        let mut grip_from_wrist = [Vec3::ZERO; 2];
        for s in 0..2 {
            let ankle = j[joint::ANKLE[s]];
            let ball = j[joint::TOE[s]];
            let foot_len = ball.z - ankle.z;
            if foot_len <= 0.03 || ankle.y <= 0.0 {
                return bad("feet do not point forward (+Z)");
            }
            let ground = Vec3::new(ankle.x, 0.0, ankle.z);
            rest_foot_ground[s] = ground;
            feet[s] = FootGeometry {
                ankle: ankle - ground,
                ball: ball - ground,
                heel: Vec3::new(0.0, 0.0, -0.37 * foot_len),
                toe: Vec3::new(ball.x - ankle.x, 0.0, foot_len * 1.4),
            };
            leg_lengths[s] = (
                (j[joint::KNEE[s]] - j[joint::HIP[s]]).length(),
                (ankle - j[joint::KNEE[s]]).length(),
            );
            arm_lengths[s] = (
                (j[joint::ELBOW[s]] - j[joint::SHOULDER[s]]).length(),
                (j[joint::WRIST[s]] - j[joint::ELBOW[s]]).length(),
            );
            let hand_len = (j[joint::HAND[s]] - j[joint::WRIST[s]]).length();
            let out = if s == 0 { 1.0 } else { -1.0 };
            grip_from_wrist[s] = Vec3::new(out * 0.8 * hand_len, -0.025, 0.0);
        }
        let stance_half_width = (j[joint::HIP[0]].x - j[joint::HIP[1]].x).abs() * 0.5 + 0.01;
        Ok(Self {
            skeleton: skeleton.clone(),
            feet,
            rest_foot_ground,
            stance_half_width,
            leg_lengths,
            arm_lengths,
            grip_from_wrist,
            palm_normal: [Vec3::NEG_Y; 2],
            surface_grips: false,
            bone_axes: limits::bone_axes(skeleton),
            limits: limits::joint_limits(),
        })
    }

    /// [`Self::new`] on `body`'s skeleton, with each hand's grip measured on its contact mesh
    /// ([`Self::fit_grips_to_hands`]).
    pub fn for_body(body: &BodyModel) -> Result<Self, MotionError> {
        let mut rig = Self::new(&body.skeleton)?;
        rig.fit_grips_to_hands(&body.contact);
        Ok(rig)
    }

    /// Puts each hand's grip where its mesh meets a flat surface: the palm rolled about the
    /// fingers (at most [`MAX_PALM_ROLL_DEG`]) to the plane that the hand's palm-side vertices
    /// lie closest behind, and the grip point on that plane. A grip on the palm's centre plane
    /// left the thumb, which hangs below the palm, 2 cm inside every box held by its sides.
    /// Sets [`Self::surface_grips`].
    pub fn fit_grips_to_hands(&mut self, contact: &BodyMesh) {
        self.surface_grips = true;
        let labels = contact.part_labels();
        for s in 0..2 {
            let wrist = self.rest(joint::WRIST[s]);
            let hand: Vec<Vec3> = contact
                .rest_positions()
                .iter()
                .zip(labels)
                .filter(|(_, l)| {
                    let j = usize::from(**l);
                    j == joint::WRIST[s] || j == joint::HAND[s]
                })
                .map(|(p, _)| *p - wrist)
                .collect();
            if hand.is_empty() {
                continue;
            }
            let support = |n: Vec3| {
                hand.iter()
                    .map(|p| p.dot(n))
                    .fold(f32::NEG_INFINITY, f32::max)
            };
            let mut best = (support(Vec3::NEG_Y), Vec3::NEG_Y);
            for step in -MAX_PALM_ROLL_DEG..=MAX_PALM_ROLL_DEG {
                let roll = (step as f32).to_radians();
                let normal = Vec3::new(0.0, -libm::cosf(roll), libm::sinf(roll));
                let depth = support(normal);
                if depth < best.0 - 1e-5 {
                    best = (depth, normal);
                }
            }
            let (depth, normal) = best;
            // Below the palm's centre line, which the grip point keeps along the fingers.
            let along = Vec3::new(self.grip_from_wrist[s].x, 0.0, 0.0);
            self.grip_from_wrist[s] = along + normal * depth;
            self.palm_normal[s] = normal;
        }
    }

    /// Rest position of joint `i` (body frame).
    pub(crate) fn rest(&self, i: usize) -> Vec3 {
        self.skeleton.rest_joints[i]
    }

    /// The sole points of each foot in the rest pose, with the joint each is rigid with:
    /// `[(heel, ankle joint), (toe tip, toe joint)]` per side.
    pub fn sole_points(&self) -> [[(Vec3, usize); 2]; 2] {
        let mut out = [[(Vec3::ZERO, 0); 2]; 2];
        for s in 0..2 {
            let g = self.rest_foot_ground[s];
            out[s] = [
                (g + self.feet[s].heel, joint::ANKLE[s]),
                (g + self.feet[s].toe, joint::TOE[s]),
            ];
        }
        out
    }
}

/// Two-bone IK result: world rotations of the upper and lower joints.
pub(crate) struct TwoBone {
    pub upper_world: Quat,
    pub lower_world: Quat,
}

/// Solves a two-bone chain (root → mid → end) so the end reaches `target` (or gets as close as the
/// chain allows), bending about `hinge` (rest frame; positive angle is flexion) with the mid joint
/// turned towards `pole`. `rest_*` are rest joint positions; `root` is the root's world position.
#[allow(clippy::too_many_arguments)]
pub(crate) fn two_bone_ik(
    rest_root: Vec3,
    rest_mid: Vec3,
    rest_end: Vec3,
    hinge: Vec3,
    min_flex: f32,
    root: Vec3,
    target: Vec3,
    pole: Vec3,
) -> TwoBone {
    let a = rest_mid - rest_root;
    let b = rest_end - rest_mid;
    let b_par = hinge * hinge.dot(b);
    let b_perp = b - b_par;
    let k = a.length_squared() + b.length_squared() + 2.0 * a.dot(b_par);
    let ca = a.dot(b_perp);
    let cb = a.dot(hinge.cross(b_perp));
    let m = libm::sqrtf(ca * ca + cb * cb).max(1e-9);
    let phi0 = libm::atan2f(cb, ca);
    let to_target = target - root;
    let d2 = to_target.length_squared();
    let c = ((d2 - k) / (2.0 * m)).clamp(-1.0, 1.0);
    let theta = (phi0 + libm::acosf(c)).max(min_flex);
    let lower_local = Quat::from_axis_angle(hinge, theta);
    let end_rest_chain = a + lower_local * b;
    let u = to_target
        .try_normalize()
        .unwrap_or(end_rest_chain.normalize_or(Vec3::NEG_Y));
    let q1 = Quat::from_rotation_arc(end_rest_chain.normalize_or(u), u);
    let mid1 = q1 * a;
    let mid_perp = mid1 - u * mid1.dot(u);
    let pole_perp = pole - u * pole.dot(u);
    let q2 = match (mid_perp.try_normalize(), pole_perp.try_normalize()) {
        (Some(from), Some(to)) => {
            let angle = libm::atan2f(from.cross(to).dot(u), from.dot(to));
            Quat::from_axis_angle(u, angle)
        }
        _ => Quat::IDENTITY,
    };
    let upper_world = (q2 * q1).normalize();
    TwoBone {
        upper_world,
        lower_world: (upper_world * lower_local).normalize(),
    }
}

/// The rotation that maps the rest frame `(x0, y0)` (two orthogonal unit vectors) onto `(x1, y1)`
/// (orthonormalised here), or `None` when degenerate.
pub(crate) fn frame_rotation(x0: Vec3, y0: Vec3, x1: Vec3, y1: Vec3) -> Option<Quat> {
    let basis = |x: Vec3, y: Vec3| -> Option<glam::Mat3> {
        let x = x.try_normalize()?;
        let z = x.cross(y).try_normalize()?;
        let y = z.cross(x);
        Some(glam::Mat3::from_cols(x, y, z))
    };
    let b0 = basis(x0, y0)?;
    let b1 = basis(x1, y1)?;
    Some(Quat::from_mat3(&(b1 * b0.transpose())).normalize())
}
