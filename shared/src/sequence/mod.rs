//! `Sequence`: the result of the pipeline, as a versioned JSON document that the share store, the
//! exports and the tests all use. The schema is described in `docs/sequence.md`.
//!
//! Numbers are quantised to [`QUANTUM`] (1e-5: 10 µm, 1e-5 of a quaternion component) when a
//! sequence is built, so that the last-bit differences between native and wasm arithmetic vanish,
//! and f32 values are written in their shortest round-tripping form: parsing and writing a
//! sequence again gives the same bytes.

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::body::{JOINT_COUNT, Pose};
use crate::geometry::RigidTransform;
use crate::motion::{FPS, HumanMotion, MAX_FRAMES, MotionSource};
use crate::plan::Plan;

/// The schema version this build writes.
pub const SEQUENCE_VERSION: u32 = 2;
/// The oldest schema version this build reads (version 1 always has an object).
pub const OLDEST_SEQUENCE_VERSION: u32 = 1;
/// The largest sequence document accepted, in bytes.
pub const MAX_SEQUENCE_BYTES: usize = 4 << 20;
/// The quantisation step of every stored number.
pub const QUANTUM: f32 = 1e-5;
/// The largest seed: integers above 2^53 − 1 do not survive JavaScript's numbers.
pub const MAX_SEED: u64 = (1 << 53) - 1;
/// Most contact indices stored for one frame (each of humans and objects).
pub const MAX_CONTACTS_PER_FRAME: usize = 4096;
/// Longest prompt and identifier strings, in characters.
pub const MAX_TEXT_CHARS: usize = 2000;

/// Errors reading or checking a sequence.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SequenceError {
    #[error("sequence is {0} bytes; the limit is {MAX_SEQUENCE_BYTES}")]
    TooLarge(usize),
    #[error("not a sequence document: {0}")]
    Json(String),
    #[error(
        "sequence version {0} is not supported (this build reads {OLDEST_SEQUENCE_VERSION} to {SEQUENCE_VERSION})"
    )]
    Version(u32),
    #[error("invalid sequence: {0}")]
    Invalid(String),
}

/// Who made the sequence, so that a link can say which build regenerates it exactly.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generator {
    /// The program, e.g. `interdreamer`.
    pub name: String,
    /// Its version (the model version of share links).
    pub version: String,
    /// How the object motion was made: `intended` (the motion's kinematic guess, before the world
    /// model exists in the pipeline), `world_model`, `physics` or `captured`.
    pub object_motion: String,
    /// Where the object's pose at first contact came from, for generated sequences:
    /// `retrieval:<category>/<source sequence>/<frame>` (the contact-map record chosen, with
    /// ` transferred` when it came from another category of the same class) or `intended` (the
    /// motion's placement: no record matched). Absent in other documents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_object_pose: Option<String>,
}

/// A human pose: 24 local joint rotations (quaternions `[x, y, z, w]`, SMPL order) and the root
/// translation (metres, world frame), as [`Pose`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanFrame {
    pub rotations: Vec<[f32; 4]>,
    pub root_translation: [f32; 3],
}

/// The object's pose in one frame: `world_from_object`, rotation `[x, y, z, w]` then translation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectFrame {
    pub rotation: [f32; 4],
    pub translation: [f32; 3],
}

/// What touches in one frame: contact-mesh vertex ids of the body and surface-sample ids of the
/// object that are within 2 cm of the other, ascending.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameContacts {
    pub human_vertices: Vec<u32>,
    pub object_points: Vec<u32>,
}

/// A generated (or loaded) human–object interaction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sequence {
    /// [`SEQUENCE_VERSION`].
    pub version: u32,
    pub generator: Generator,
    /// The text the user typed.
    pub prompt: String,
    /// The seed every random choice came from (at most [`MAX_SEED`]).
    pub seed: u64,
    /// The planner's answer.
    pub plan: Plan,
    /// Frames per second ([`FPS`]).
    pub fps: u32,
    /// The body model's id (e.g. `makehuman-cc0 anny 0.6.2`).
    pub body: String,
    /// The object category id (or a custom object's name); `null` when the person touches no
    /// object (a plan without one).
    pub object: Option<String>,
    /// One pose per frame.
    pub human: Vec<HumanFrame>,
    /// One object pose per frame; empty when there is no object.
    pub object_poses: Vec<ObjectFrame>,
    /// One entry per frame (may be empty lists).
    pub contacts: Vec<FrameContacts>,
}

/// Rounds to the quantum (exact for |v| < 167, which every stored number is).
pub fn quantise(v: f32) -> f32 {
    let q = (v * 1e5).round() / 1e5;
    // Avoid writing "-0.0".
    if q == 0.0 { 0.0 } else { q }
}

fn q3(v: Vec3) -> [f32; 3] {
    v.to_array().map(quantise)
}

fn q4(q: Quat) -> [f32; 4] {
    let q = if q.w < 0.0 { -q } else { q };
    q.to_array().map(quantise)
}

impl Sequence {
    /// A sequence from a motion: the human poses, the object poses the motion intends, and no
    /// contact labels (the pipeline fills them in once the world model runs).
    pub fn from_motion(
        prompt: &str,
        seed: u64,
        plan: &Plan,
        motion: &HumanMotion,
        body: &str,
        generator: Generator,
    ) -> Result<Sequence, SequenceError> {
        let seq = Sequence {
            version: SEQUENCE_VERSION,
            generator,
            prompt: prompt.to_string(),
            seed,
            plan: plan.clone(),
            fps: FPS,
            body: body.to_string(),
            object: plan.object.clone(),
            human: motion
                .poses
                .iter()
                .map(|p| HumanFrame {
                    rotations: p.local_rotations.iter().map(|&q| q4(q)).collect(),
                    root_translation: q3(p.root_translation),
                })
                .collect(),
            object_poses: match plan.object {
                Some(_) => motion
                    .intended_world_from_object
                    .iter()
                    .map(|t| ObjectFrame {
                        rotation: q4(t.rotation),
                        translation: q3(t.translation),
                    })
                    .collect(),
                None => Vec::new(),
            },
            contacts: vec![FrameContacts::default(); motion.poses.len()],
        };
        seq.validate()?;
        Ok(seq)
    }

    /// The sequence as a motion to play: its poses, and its object poses as the object path
    /// (the first one as the rest pose). Steps and contact intervals are not stored, so are empty.
    pub fn to_motion(&self) -> HumanMotion {
        let n = self.frame_count();
        let poses: Vec<Pose> = (0..n).filter_map(|f| self.pose(f)).collect();
        let path: Vec<RigidTransform> = (0..n).filter_map(|f| self.world_from_object(f)).collect();
        HumanMotion {
            world_from_object_rest: path.first().copied().unwrap_or_default(),
            intended_world_from_object: path,
            poses,
            steps: Vec::new(),
            contacts: Vec::new(),
            source: MotionSource::Sequence,
        }
    }

    /// A 64-bit FNV-1a hash of [`Self::to_json`] as 16 hex digits: equal documents, byte for
    /// byte, have equal fingerprints (the native and browser builds are compared by it).
    pub fn fingerprint(&self) -> String {
        format!("{:016x}", crate::hash::fnv1a64(self.to_json().bytes()))
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.human.len()
    }

    /// The human pose of frame `f`.
    pub fn pose(&self, f: usize) -> Option<Pose> {
        let h = self.human.get(f)?;
        let mut pose = Pose::rest();
        for (slot, q) in pose.local_rotations.iter_mut().zip(&h.rotations) {
            *slot = Quat::from_array(*q);
        }
        pose.root_translation = Vec3::from_array(h.root_translation);
        Some(pose)
    }

    /// Every frame's pose, in order.
    pub fn poses(&self) -> Vec<Pose> {
        (0..self.frame_count())
            .filter_map(|f| self.pose(f))
            .collect()
    }

    /// Every frame's object pose (`world_from_object`), in order.
    pub fn object_path(&self) -> Vec<RigidTransform> {
        (0..self.object_poses.len())
            .filter_map(|f| self.world_from_object(f))
            .collect()
    }

    /// The object pose of frame `f`.
    pub fn world_from_object(&self, f: usize) -> Option<RigidTransform> {
        let o = self.object_poses.get(f)?;
        Some(RigidTransform::new(
            Quat::from_array(o.rotation),
            Vec3::from_array(o.translation),
        ))
    }

    /// The JSON document (compact; the same sequence always gives the same bytes).
    pub fn to_json(&self) -> String {
        // Plain structs of numbers and strings: serialising cannot fail.
        serde_json::to_string(self).unwrap_or_else(|_| "{}".to_string())
    }

    /// Reads and checks a sequence document.
    pub fn from_json(json: &str) -> Result<Sequence, SequenceError> {
        if json.len() > MAX_SEQUENCE_BYTES {
            return Err(SequenceError::TooLarge(json.len()));
        }
        // Read the version first, so an old or new document gets a clear error.
        #[derive(Deserialize)]
        struct Head {
            version: u32,
        }
        let head: Head =
            serde_json::from_str(json).map_err(|e| SequenceError::Json(e.to_string()))?;
        if !(OLDEST_SEQUENCE_VERSION..=SEQUENCE_VERSION).contains(&head.version) {
            return Err(SequenceError::Version(head.version));
        }
        let seq: Sequence =
            serde_json::from_str(json).map_err(|e| SequenceError::Json(e.to_string()))?;
        seq.validate()?;
        Ok(seq)
    }

    /// Checks counts, numbers, limits and the plan.
    pub fn validate(&self) -> Result<(), SequenceError> {
        let bad = |m: String| Err(SequenceError::Invalid(m));
        if !(OLDEST_SEQUENCE_VERSION..=SEQUENCE_VERSION).contains(&self.version) {
            return Err(SequenceError::Version(self.version));
        }
        if self.object.is_none() && self.version < 2 {
            return bad("a version 1 sequence must have an object".into());
        }
        if self.object.is_some() != self.plan.object.is_some() {
            return bad("the sequence and its plan disagree on whether there is an object".into());
        }
        if self.fps != FPS {
            return bad(format!("fps is {}, expected {FPS}", self.fps));
        }
        if self.seed > MAX_SEED {
            return bad(format!("seed {} is above {MAX_SEED}", self.seed));
        }
        for (name, text) in [
            ("prompt", &self.prompt),
            ("body", &self.body),
            ("object", self.object.as_ref().unwrap_or(&String::new())),
            ("generator name", &self.generator.name),
            ("generator version", &self.generator.version),
            ("generator object_motion", &self.generator.object_motion),
        ] {
            if text.chars().count() > MAX_TEXT_CHARS {
                return bad(format!("{name} is longer than {MAX_TEXT_CHARS} characters"));
            }
        }
        let n = self.human.len();
        if n == 0 {
            return bad("no frames".into());
        }
        if n > MAX_FRAMES {
            return bad(format!("{n} frames; the limit is {MAX_FRAMES}"));
        }
        let object_frames = if self.object.is_some() { n } else { 0 };
        if self.object_poses.len() != object_frames || self.contacts.len() != n {
            return bad(format!(
                "{n} human frames but {} object poses and {} contact frames",
                self.object_poses.len(),
                self.contacts.len()
            ));
        }
        let unit = |q: &[f32; 4]| {
            let len2: f32 = q.iter().map(|v| v * v).sum();
            q.iter().all(|v| v.is_finite()) && (len2 - 1.0).abs() < 1e-3
        };
        let place = |t: &[f32; 3]| t.iter().all(|v| v.is_finite() && v.abs() <= 150.0);
        for (f, h) in self.human.iter().enumerate() {
            if h.rotations.len() != JOINT_COUNT {
                return bad(format!(
                    "frame {f}: {} rotations, expected {JOINT_COUNT}",
                    h.rotations.len()
                ));
            }
            if !h.rotations.iter().all(unit) {
                return bad(format!(
                    "frame {f}: a joint rotation is not a unit quaternion"
                ));
            }
            if !place(&h.root_translation) {
                return bad(format!("frame {f}: root translation out of range"));
            }
        }
        for (f, o) in self.object_poses.iter().enumerate() {
            if !unit(&o.rotation) || !place(&o.translation) {
                return bad(format!("frame {f}: invalid object pose"));
            }
        }
        for (f, c) in self.contacts.iter().enumerate() {
            for (name, ids) in [
                ("human_vertices", &c.human_vertices),
                ("object_points", &c.object_points),
            ] {
                if ids.len() > MAX_CONTACTS_PER_FRAME {
                    return bad(format!(
                        "frame {f}: more than {MAX_CONTACTS_PER_FRAME} {name}"
                    ));
                }
                if !ids.windows(2).all(|w| w[0] < w[1]) {
                    return bad(format!("frame {f}: {name} are not strictly ascending"));
                }
            }
        }
        self.plan
            .validate()
            .map_err(|e| SequenceError::Invalid(format!("plan: {e}")))?;
        Ok(())
    }
}
