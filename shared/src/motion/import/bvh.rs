//! BVH motion capture: a parser ([`parse`]) and a retargeter onto our skeleton ([`import_bvh`]).
//!
//! Parsing: `HIERARCHY` with one `ROOT`, nested `JOINT`s and `End Site`s, `OFFSET x y z`,
//! `CHANNELS n` with any of `Xposition Yposition Zposition Xrotation Yrotation Zrotation` in any
//! order; `MOTION` with `Frames: n`, `Frame Time: s` and `n` rows of channel values. A joint's
//! local rotation is the product of its rotation channels in the order listed (degrees), its
//! local translation is its `OFFSET` plus its position channels. Sizes are bounded
//! ([`MAX_BVH_BYTES`], [`MAX_BVH_JOINTS`], [`MAX_BVH_FRAMES`]).
//!
//! Retargeting: every output frame (resampled to [`FPS`], interpolating each joint's local
//! rotation and translation) is played through the BVH's own forward kinematics, the world
//! positions of the joints that correspond to SMPL's 22 HumanML3D joints are picked by name
//! (CMU, cgspeed's Daz-friendly CMU release and Mixamo names; see `Mapping`), scaled, and fitted with
//! [`fit_joint_positions`].
//!
//! When the BVH's rest pose (every rotation channel zero) is a T-pose like ours (each limb bone
//! within [`REST_MATCH_DEG`] of our rest direction), the targets are built from its rotations
//! instead of its positions: each of our joints turns from our rest pose as the BVH joint it
//! maps to turns from the BVH's rest pose, along our own bones. Skeletons place the hip and
//! spine joints differently (CMU's hip joints sit above its root, SMPL's below its pelvis), so
//! matching those bones' directions would tilt the pelvis and bend the spine back and forth.
//!
//! Units: BVH files carry no unit (the CMU conversion uses about 0.0564 m per unit, others use
//! centimetres). The figure is scaled so that its leg length (hip to knee to ankle, the mean of
//! both legs, from the `OFFSET`s) equals our skeleton's; the root path is scaled by the same
//! factor. Axes: BVH is taken as Y up with the figure's rest pose facing +Z and its left on +X,
//! like our body frame (true of the CMU clips); no facing change is applied, so the motion keeps
//! its recorded direction and place.

use glam::{Quat, Vec3};

use super::humanml3d::{resampled_frame_count, source_position};
use crate::body::{HUMANML3D_JOINT_COUNT, PARENTS, Skeleton};
use crate::motion::fit::fit_joint_positions;
use crate::motion::{FPS, HumanMotion, MotionError, MotionSource};

/// Largest BVH text accepted, bytes.
pub const MAX_BVH_BYTES: usize = 64 * 1024 * 1024;
/// Most joints (ROOT and JOINT entries) accepted.
pub const MAX_BVH_JOINTS: usize = 512;
/// Most source frames accepted (before resampling to [`FPS`]).
pub const MAX_BVH_FRAMES: usize = 200_000;
/// Deepest joint nesting accepted.
const MAX_DEPTH: usize = 128;

/// One channel of a BVH joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Translation along X.
    Xposition,
    /// Translation along Y.
    Yposition,
    /// Translation along Z.
    Zposition,
    /// Rotation about X, degrees.
    Xrotation,
    /// Rotation about Y, degrees.
    Yrotation,
    /// Rotation about Z, degrees.
    Zrotation,
}

impl Channel {
    fn parse(token: &str) -> Option<Self> {
        Some(match token.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
}

/// A joint of the BVH hierarchy (in file order: parents before children).
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    /// The joint's name as written.
    pub name: String,
    /// Index of the parent joint (`None` for the root).
    pub parent: Option<usize>,
    /// Offset from the parent joint in the parent's frame, BVH units.
    pub offset: Vec3,
    /// The joint's channels in file order.
    pub channels: Vec<Channel>,
    /// Index of the joint's first channel within a frame's values.
    pub first_channel: usize,
    /// Offset of its `End Site`, if it has one.
    pub end_site: Option<Vec3>,
}

/// A parsed BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// Joints, parents first.
    pub joints: Vec<BvhJoint>,
    /// Seconds between frames.
    pub frame_time_s: f64,
    /// Values per frame (the sum of all joints' channel counts).
    pub channel_count: usize,
    /// All frames' channel values, frame after frame.
    pub values: Vec<f32>,
}

/// A joint's local transform: translation in the parent's frame and rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Local {
    translation: Vec3,
    rotation: Quat,
}

impl Bvh {
    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.values
            .len()
            .checked_div(self.channel_count)
            .unwrap_or(0)
    }

    /// Index of the joint called `name` (exact match).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The channel values of frame `frame`.
    pub fn frame_values(&self, frame: usize) -> Option<&[f32]> {
        let start = frame.checked_mul(self.channel_count)?;
        self.values
            .get(start..start.checked_add(self.channel_count)?)
    }

    fn locals(&self, frame: usize) -> Option<Vec<Local>> {
        let values = self.frame_values(frame)?;
        let mut out = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            let mut translation = joint.offset;
            let mut rotation = Quat::IDENTITY;
            for (k, channel) in joint.channels.iter().enumerate() {
                let v = *values.get(joint.first_channel + k)?;
                let angle = v.to_radians();
                match channel {
                    Channel::Xposition => translation.x += v,
                    Channel::Yposition => translation.y += v,
                    Channel::Zposition => translation.z += v,
                    Channel::Xrotation => rotation *= Quat::from_rotation_x(angle),
                    Channel::Yrotation => rotation *= Quat::from_rotation_y(angle),
                    Channel::Zrotation => rotation *= Quat::from_rotation_z(angle),
                }
            }
            out.push(Local {
                translation,
                rotation: rotation.normalize(),
            });
        }
        Some(out)
    }

    /// World positions and rotations of every joint from local transforms (BVH units).
    fn world(&self, locals: &[Local]) -> (Vec<Vec3>, Vec<Quat>) {
        let n = self.joints.len();
        let mut positions = vec![Vec3::ZERO; n];
        let mut rotations = vec![Quat::IDENTITY; n];
        for (i, (joint, local)) in self.joints.iter().zip(locals).enumerate() {
            match joint.parent.filter(|&p| p < i) {
                None => {
                    positions[i] = local.translation;
                    rotations[i] = local.rotation;
                }
                Some(p) => {
                    positions[i] = positions[p] + rotations[p] * local.translation;
                    rotations[i] = (rotations[p] * local.rotation).normalize();
                }
            }
        }
        (positions, rotations)
    }

    /// World positions of every joint in frame `frame`, BVH units (`None` past the last frame).
    pub fn world_positions(&self, frame: usize) -> Option<Vec<Vec3>> {
        let locals = self.locals(frame)?;
        Some(self.world(&locals).0)
    }

    /// World positions and rotations at source position `(i, w)`: frame `i` blended towards
    /// frame `i + 1` with weight `w` (slerp rotations, lerp translations).
    fn world_at(&self, i: usize, w: f32) -> Option<(Vec<Vec3>, Vec<Quat>)> {
        let a = self.locals(i)?;
        if w <= 0.0 {
            return Some(self.world(&a));
        }
        let Some(b) = self.locals(i + 1) else {
            return Some(self.world(&a));
        };
        let mixed: Vec<Local> = a
            .iter()
            .zip(&b)
            .map(|(a, b)| Local {
                translation: a.translation.lerp(b.translation, w),
                rotation: a.rotation.slerp(b.rotation, w).normalize(),
            })
            .collect();
        Some(self.world(&mixed))
    }
}

fn error(line: usize, msg: impl core::fmt::Display) -> MotionError {
    MotionError::Import(format!("BVH line {line}: {msg}"))
}

/// Whitespace-separated tokens with their 1-based line numbers.
struct Tokens<'a> {
    lines: core::str::Lines<'a>,
    current: core::str::SplitWhitespace<'a>,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            lines: text.lines(),
            current: "".split_whitespace(),
            line: 0,
        }
    }

    fn next(&mut self) -> Option<&'a str> {
        loop {
            if let Some(t) = self.current.next() {
                return Some(t);
            }
            self.current = self.lines.next()?.split_whitespace();
            self.line += 1;
        }
    }

    fn expect_any(&mut self, what: &str) -> Result<&'a str, MotionError> {
        self.next()
            .ok_or_else(|| error(self.line, format!("file ends where {what} was expected")))
    }

    fn expect(&mut self, keyword: &str) -> Result<(), MotionError> {
        let t = self.expect_any(keyword)?;
        if t.eq_ignore_ascii_case(keyword) {
            Ok(())
        } else {
            Err(error(
                self.line,
                format!("expected `{keyword}`, found `{t}`"),
            ))
        }
    }

    fn number(&mut self, what: &str) -> Result<f32, MotionError> {
        let t = self.expect_any(what)?;
        let v: f32 = t
            .parse()
            .map_err(|_| error(self.line, format!("`{t}` is not a number ({what})")))?;
        if !v.is_finite() {
            return Err(error(self.line, format!("{what} is not finite")));
        }
        Ok(v)
    }

    fn vec3(&mut self, what: &str) -> Result<Vec3, MotionError> {
        Ok(Vec3::new(
            self.number(what)?,
            self.number(what)?,
            self.number(what)?,
        ))
    }
}

/// Parses BVH text (see the module docs for the accepted grammar and limits).
pub fn parse(text: &str) -> Result<Bvh, MotionError> {
    if text.len() > MAX_BVH_BYTES {
        return Err(MotionError::Import(format!(
            "BVH file of {} bytes is larger than the limit of {MAX_BVH_BYTES}",
            text.len()
        )));
    }
    let mut tokens = Tokens::new(text);
    tokens.expect("HIERARCHY")?;
    tokens.expect("ROOT")?;
    let mut joints: Vec<BvhJoint> = Vec::new();
    let mut channel_count = 0usize;
    parse_joint(&mut tokens, &mut joints, None, &mut channel_count, 0)?;
    let keyword = tokens.expect_any("MOTION")?;
    if keyword.eq_ignore_ascii_case("ROOT") {
        return Err(error(tokens.line, "only one ROOT is supported"));
    }
    if !keyword.eq_ignore_ascii_case("MOTION") {
        return Err(error(
            tokens.line,
            format!("expected `MOTION`, found `{keyword}`"),
        ));
    }
    tokens.expect("Frames:")?;
    let frames_token = tokens.expect_any("the frame count")?;
    let frames: usize = frames_token.parse().map_err(|_| {
        error(
            tokens.line,
            format!("frame count `{frames_token}` is not a whole number"),
        )
    })?;
    if frames == 0 {
        return Err(error(tokens.line, "the file has no frames"));
    }
    if frames > MAX_BVH_FRAMES {
        return Err(error(
            tokens.line,
            format!("{frames} frames are more than the limit of {MAX_BVH_FRAMES}"),
        ));
    }
    tokens.expect("Frame")?;
    tokens.expect("Time:")?;
    let frame_time = tokens.number("the frame time")?;
    if !(1e-4..=10.0).contains(&frame_time) {
        return Err(error(
            tokens.line,
            format!("frame time {frame_time} s is not in [0.0001, 10]"),
        ));
    }
    let total = frames
        .checked_mul(channel_count)
        .filter(|&n| n <= MAX_BVH_BYTES / 2)
        .ok_or_else(|| error(tokens.line, "too many frame values"))?;
    // Each value takes at least two bytes of text: a short file cannot reserve much.
    let mut values = Vec::with_capacity(total.min(text.len() / 2));
    for k in 0..total {
        let t = tokens.next().ok_or_else(|| {
            error(
                tokens.line,
                format!(
                    "motion data ends after {} of {frames} frames",
                    k / channel_count.max(1)
                ),
            )
        })?;
        let v: f32 = t
            .parse()
            .map_err(|_| error(tokens.line, format!("`{t}` is not a number")))?;
        if !v.is_finite() {
            return Err(error(tokens.line, "a channel value is not finite"));
        }
        values.push(v);
    }
    if tokens.next().is_some() {
        return Err(error(
            tokens.line,
            format!("more motion data than the {frames} frames announced"),
        ));
    }
    Ok(Bvh {
        joints,
        frame_time_s: f64::from(frame_time),
        channel_count,
        values,
    })
}

/// Parses one `ROOT`/`JOINT` body (the keyword already consumed): name, `{`, `OFFSET`,
/// `CHANNELS`, children, `}`.
fn parse_joint(
    tokens: &mut Tokens<'_>,
    joints: &mut Vec<BvhJoint>,
    parent: Option<usize>,
    channel_count: &mut usize,
    depth: usize,
) -> Result<(), MotionError> {
    if depth > MAX_DEPTH {
        return Err(error(tokens.line, "joints are nested too deeply"));
    }
    if joints.len() >= MAX_BVH_JOINTS {
        return Err(error(
            tokens.line,
            format!("more than {MAX_BVH_JOINTS} joints"),
        ));
    }
    let mut name = String::new();
    loop {
        let t = tokens.expect_any("a joint name")?;
        if t == "{" {
            break;
        }
        if name.len() > 256 {
            return Err(error(tokens.line, "joint name too long"));
        }
        if !name.is_empty() {
            name.push(' ');
        }
        name.push_str(t);
    }
    if name.is_empty() {
        return Err(error(tokens.line, "a joint has no name"));
    }
    tokens.expect("OFFSET")?;
    let offset = tokens.vec3("an OFFSET value")?;
    let index = joints.len();
    let mut joint = BvhJoint {
        name,
        parent,
        offset,
        channels: Vec::new(),
        first_channel: *channel_count,
        end_site: None,
    };
    let mut next = tokens.expect_any("CHANNELS, JOINT, End Site or }")?;
    if next.eq_ignore_ascii_case("CHANNELS") {
        let n_token = tokens.expect_any("the channel count")?;
        let n: usize = n_token.parse().ok().filter(|n| *n <= 6).ok_or_else(|| {
            error(
                tokens.line,
                format!("bad channel count `{n_token}` (0 to 6)"),
            )
        })?;
        for _ in 0..n {
            let t = tokens.expect_any("a channel name")?;
            let channel = Channel::parse(t)
                .ok_or_else(|| error(tokens.line, format!("unknown channel `{t}`")))?;
            if joint.channels.contains(&channel) {
                return Err(error(tokens.line, format!("channel `{t}` appears twice")));
            }
            joint.channels.push(channel);
        }
        *channel_count += n;
        next = tokens.expect_any("JOINT, End Site or }")?;
    }
    joints.push(joint);
    loop {
        if next == "}" {
            return Ok(());
        }
        if next.eq_ignore_ascii_case("JOINT") {
            parse_joint(tokens, joints, Some(index), channel_count, depth + 1)?;
        } else if next.eq_ignore_ascii_case("End") {
            tokens.expect("Site")?;
            tokens.expect("{")?;
            tokens.expect("OFFSET")?;
            let end = tokens.vec3("an End Site OFFSET value")?;
            tokens.expect("}")?;
            if let Some(j) = joints.get_mut(index) {
                j.end_site = Some(end);
            }
        } else {
            return Err(error(
                tokens.line,
                format!("expected JOINT, End Site or `}}`, found `{next}`"),
            ));
        }
        next = tokens.expect_any("JOINT, End Site or }")?;
    }
}

/// A name without a namespace prefix (`mixamorig:Hips` → `Hips`).
fn bare(name: &str) -> &str {
    name.rsplit(':').next().unwrap_or(name)
}

/// Which BVH joints give the SMPL targets.
#[derive(Debug, Clone, Copy)]
struct Mapping {
    hips: usize,
    up_leg: [usize; 2],
    leg: [usize; 2],
    foot: [usize; 2],
    toe: [Option<usize>; 2],
    spine: usize,
    spine_mid: Option<usize>,
    spine_top: Option<usize>,
    neck: Option<usize>,
    head: usize,
    shoulder: [Option<usize>; 2],
    arm: [usize; 2],
    fore_arm: [usize; 2],
    hand: [usize; 2],
}

fn find(bvh: &Bvh, names: &[&str]) -> Option<usize> {
    names.iter().find_map(|n| {
        bvh.joints
            .iter()
            .position(|j| bare(&j.name).eq_ignore_ascii_case(n))
    })
}

fn require(bvh: &Bvh, names: &[&str]) -> Result<usize, MotionError> {
    find(bvh, names).ok_or_else(|| {
        MotionError::Import(format!(
            "BVH: no joint named {} (CMU, Daz or Mixamo names are needed)",
            names.join(" or ")
        ))
    })
}

impl Mapping {
    fn new(bvh: &Bvh) -> Result<Self, MotionError> {
        let side = |left: &[&str], right: &[&str]| -> Result<[usize; 2], MotionError> {
            Ok([require(bvh, left)?, require(bvh, right)?])
        };
        let has_spine2 = find(bvh, &["Spine2"]).is_some();
        Ok(Self {
            hips: require(bvh, &["Hips", "Hip", "Pelvis"])?,
            up_leg: side(
                &["LeftUpLeg", "LeftHip", "lThigh"],
                &["RightUpLeg", "RightHip", "rThigh"],
            )?,
            leg: side(
                &["LeftLeg", "LeftKnee", "lShin"],
                &["RightLeg", "RightKnee", "rShin"],
            )?,
            foot: side(
                &["LeftFoot", "LeftAnkle", "lFoot"],
                &["RightFoot", "RightAnkle", "rFoot"],
            )?,
            toe: [
                find(bvh, &["LeftToeBase", "LeftToe", "lToe"]),
                find(bvh, &["RightToeBase", "RightToe", "rToe"]),
            ],
            spine: require(bvh, &["Spine", "LowerBack", "abdomen", "Chest"])?,
            spine_mid: if has_spine2 {
                find(bvh, &["Spine1"])
            } else {
                None
            },
            spine_top: find(bvh, &["Spine2", "Spine1", "Chest"]),
            neck: find(bvh, &["Neck1", "Neck"]),
            head: require(bvh, &["Head"])?,
            shoulder: [
                find(bvh, &["LeftShoulder", "LeftCollar", "lCollar"]),
                find(bvh, &["RightShoulder", "RightCollar", "rCollar"]),
            ],
            arm: side(
                &["LeftArm", "LeftUpArm", "lShldr"],
                &["RightArm", "RightUpArm", "rShldr"],
            )?,
            fore_arm: side(
                &["LeftForeArm", "LeftLowArm", "lForeArm"],
                &["RightForeArm", "RightLowArm", "rForeArm"],
            )?,
            hand: side(
                &["LeftHand", "LeftWrist", "lHand"],
                &["RightHand", "RightWrist", "rHand"],
            )?,
        })
    }
}

/// What [`import_bvh_with_info`] did besides fitting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhImportInfo {
    /// Metres per BVH unit applied to the figure and its root path.
    pub scale_m_per_unit: f32,
    /// Frames in the file.
    pub source_frames: usize,
    /// The file's frame rate, frames per second.
    pub source_fps: f64,
}

fn offset_length(bvh: &Bvh, joint: usize) -> f32 {
    bvh.joints.get(joint).map_or(0.0, |j| j.offset.length())
}

/// Metres per BVH unit that give the BVH figure our skeleton's leg length.
fn leg_scale(skeleton: &Skeleton, bvh: &Bvh, map: &Mapping) -> Result<f32, MotionError> {
    let bones = skeleton.rest_bone_offsets();
    // SMPL: left_knee 4, right_knee 5, left_ankle 7, right_ankle 8.
    let ours =
        0.5 * (bones[4].length() + bones[7].length() + bones[5].length() + bones[8].length());
    let theirs = 0.5
        * (offset_length(bvh, map.leg[0])
            + offset_length(bvh, map.foot[0])
            + offset_length(bvh, map.leg[1])
            + offset_length(bvh, map.foot[1]));
    let scale = ours / theirs;
    if !(scale.is_finite() && scale > 0.0 && theirs > 0.0) {
        return Err(MotionError::Import(
            "BVH: the legs have no length (knee and ankle OFFSETs are zero)".into(),
        ));
    }
    Ok(scale)
}

/// A BVH limb bone may point this far from ours in the rest poses (degrees) for the BVH's rest
/// pose to count as ours.
pub const REST_MATCH_DEG: f32 = 25.0;

/// World positions of every joint with every rotation channel zero (BVH units).
fn rest_positions(bvh: &Bvh) -> Vec<Vec3> {
    let mut out: Vec<Vec3> = Vec::with_capacity(bvh.joints.len());
    for (i, joint) in bvh.joints.iter().enumerate() {
        let parent = joint
            .parent
            .filter(|&p| p < i)
            .and_then(|p| out.get(p).copied());
        out.push(parent.unwrap_or(Vec3::ZERO) + joint.offset);
    }
    out
}

/// Whether the BVH's rest pose is a T-pose like `skeleton`'s: thighs, shins, upper arms and
/// forearms within [`REST_MATCH_DEG`] of our rest bones.
fn rest_pose_matches(skeleton: &Skeleton, bvh: &Bvh, map: &Mapping) -> bool {
    let theirs = rest_positions(bvh);
    let ours = &skeleton.rest_joints;
    let limit = REST_MATCH_DEG.to_radians();
    (0..2).all(|s| {
        let bones = [
            ((map.up_leg[s], map.leg[s]), (1 + s, 4 + s)),
            ((map.leg[s], map.foot[s]), (4 + s, 7 + s)),
            ((map.arm[s], map.fore_arm[s]), (16 + s, 18 + s)),
            ((map.fore_arm[s], map.hand[s]), (18 + s, 20 + s)),
        ];
        bones.iter().all(|&((a, b), (x, y))| {
            match (theirs.get(a), theirs.get(b), ours.get(x), ours.get(y)) {
                (Some(&a), Some(&b), Some(&x), Some(&y)) => {
                    let (t, o) = (b - a, y - x);
                    t.length() > 0.0 && o.length() > 0.0 && t.angle_between(o) <= limit
                }
                _ => false,
            }
        })
    })
}

/// For each of SMPL's 22 joints, the BVH joint whose rotation it takes (the bones from an SMPL
/// joint to its children turn with it).
fn rotation_sources(map: &Mapping) -> [usize; HUMANML3D_JOINT_COUNT] {
    let spine_top = map.spine_top.unwrap_or(map.spine);
    let mut out = [map.hips; HUMANML3D_JOINT_COUNT];
    out[3] = map.spine;
    out[6] = map.spine_mid.unwrap_or(map.spine);
    out[9] = spine_top;
    out[12] = map.neck.unwrap_or(spine_top);
    out[15] = map.head;
    for s in 0..2 {
        out[1 + s] = map.up_leg[s];
        out[4 + s] = map.leg[s];
        out[7 + s] = map.foot[s];
        out[10 + s] = map.toe[s].unwrap_or(map.foot[s]);
        out[13 + s] = map.shoulder[s].unwrap_or(spine_top);
        out[16 + s] = map.arm[s];
        out[18 + s] = map.fore_arm[s];
        out[20 + s] = map.hand[s];
    }
    out
}

/// World positions of SMPL's 22 HumanML3D joints for each output frame (resampled to [`FPS`]),
/// in metres after scaling by the leg ratio, with the scale used. Built from the BVH's rotations
/// along our bones when its rest pose is ours, else from its joint positions (module docs).
pub fn bvh_joint_positions(
    skeleton: &Skeleton,
    bvh: &Bvh,
) -> Result<(Vec<[Vec3; HUMANML3D_JOINT_COUNT]>, f32), MotionError> {
    joint_positions(skeleton, bvh, true)
}

/// The BVH's own joints at SMPL's 22 places for each output frame (resampled to [`FPS`], scaled
/// by the leg ratio), whatever its rest pose: what the retargeted motion is compared with.
pub fn bvh_source_joint_positions(
    skeleton: &Skeleton,
    bvh: &Bvh,
) -> Result<(Vec<[Vec3; HUMANML3D_JOINT_COUNT]>, f32), MotionError> {
    joint_positions(skeleton, bvh, false)
}

fn joint_positions(
    skeleton: &Skeleton,
    bvh: &Bvh,
    calibrate: bool,
) -> Result<(Vec<[Vec3; HUMANML3D_JOINT_COUNT]>, f32), MotionError> {
    let map = Mapping::new(bvh)?;
    let scale = leg_scale(skeleton, bvh, &map)?;
    let source_frames = bvh.frame_count();
    if source_frames == 0 {
        return Err(MotionError::Import("BVH: no frames".into()));
    }
    let count = resampled_frame_count(source_frames, bvh.frame_time_s)?;
    let step = 1.0 / (f64::from(FPS) * bvh.frame_time_s);
    let last = source_frames - 1;
    let rest = &skeleton.rest_joints;
    let calibrated = calibrate && rest_pose_matches(skeleton, bvh, &map);
    let sources = rotation_sources(&map);
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        let (i, w) = source_position(k, step, last);
        let (p, r) = bvh
            .world_at(i, w)
            .ok_or_else(|| MotionError::Import(format!("BVH: frame {i} is missing")))?;
        let at = |j: usize| p.get(j).copied().unwrap_or(Vec3::ZERO) * scale;
        let rot = |j: usize| r.get(j).copied().unwrap_or(Quat::IDENTITY);
        let mut t = [Vec3::ZERO; HUMANML3D_JOINT_COUNT];
        if calibrated {
            t[0] = at(map.hips);
            for c in 1..HUMANML3D_JOINT_COUNT {
                let Some(parent) = PARENTS[c] else { continue };
                t[c] = t[parent] + rot(sources[parent]) * (rest[c] - rest[parent]);
            }
            out.push(t);
            continue;
        }
        t[0] = at(map.hips);
        // Left (s = 0) and right (s = 1): SMPL's left/right joints are adjacent ids.
        for s in 0..2 {
            t[1 + s] = at(map.up_leg[s]);
            t[4 + s] = at(map.leg[s]);
            t[7 + s] = at(map.foot[s]);
            // Without toes, the toe target sits where the foot's rotation puts our rest toe.
            t[10 + s] = match map.toe[s] {
                Some(toe) => at(toe),
                None => t[7 + s] + rot(map.foot[s]) * (rest[10 + s] - rest[7 + s]),
            };
            t[16 + s] = at(map.arm[s]);
            t[18 + s] = at(map.fore_arm[s]);
            t[20 + s] = at(map.hand[s]);
            // The collar target: the shoulder minus our rest clavicle turned by the BVH
            // clavicle's world rotation, so the clavicle's rotation carries over directly
            // (CMU's clavicle joint sits at the spine, where it gives no direction).
            let clavicle = rest[16 + s] - rest[13 + s];
            let clavicle_rotation = map.shoulder[s].map_or_else(|| rot(map.spine), rot);
            t[13 + s] = t[16 + s] - clavicle_rotation * clavicle;
        }
        let spine = at(map.spine);
        let top = map.spine_top.map_or(spine, at);
        t[3] = spine;
        t[6] = map.spine_mid.map_or(spine.lerp(top, 0.5), at);
        t[9] = top;
        t[15] = at(map.head);
        t[12] = map.neck.map_or(top.lerp(t[15], 0.5), at);
        out.push(t);
    }
    Ok((out, scale))
}

/// Parses BVH text and retargets it onto `skeleton` (see the module docs), reporting the scale.
pub fn import_bvh_with_info(
    skeleton: &Skeleton,
    text: &str,
) -> Result<(HumanMotion, BvhImportInfo), MotionError> {
    let bvh = parse(text)?;
    let (joints, scale) = bvh_joint_positions(skeleton, &bvh)?;
    let mut motion = fit_joint_positions(skeleton, &joints)?;
    motion.source = MotionSource::Bvh;
    Ok((
        motion,
        BvhImportInfo {
            scale_m_per_unit: scale,
            source_frames: bvh.frame_count(),
            source_fps: 1.0 / bvh.frame_time_s,
        },
    ))
}

/// Parses BVH text and retargets it onto `skeleton` at [`FPS`] (see the module docs).
pub fn import_bvh(skeleton: &Skeleton, text: &str) -> Result<HumanMotion, MotionError> {
    import_bvh_with_info(skeleton, text).map(|(motion, _)| motion)
}
