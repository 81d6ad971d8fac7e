//! Text-to-motion (the paper's Section 3.2): the human motion that executes a plan.
//!
//! The built-in synthesiser ([`synthesize`]) turns the planner's action script into SMPL-24 motion
//! at [`FPS`] frames per second: footstep-planned locomotion with planted feet, two-bone IK for the
//! legs and arms, key-posed reaching, crouching, sitting and kicking, and blended transitions. It
//! is kinematic and deterministic per seed. External text-to-motion models plug in through
//! [`import`] (HumanML3D joint positions, BVH), fitted onto the same skeleton by [`fit`].
//!
//! Frames: poses follow [`crate::body::Pose`] (local joint rotations in the body frame, root
//! translation in the world frame: metres, Y up, ground y = 0). The person starts at the origin
//! facing +Z.

// Left and right are indexed together across parallel per-side arrays (`0..2`).
#![allow(clippy::needless_range_loop)]

pub mod fit;
pub(crate) mod gait;
pub(crate) mod grasp;
pub mod import;
pub(crate) mod rig;
pub(crate) mod solve;
pub(crate) mod synth;
pub(crate) mod targets;

use glam::{Vec2, Vec3};

use crate::body::{BodyPart, Pose};
use crate::geometry::RigidTransform;
use crate::object::{Category, ObjectClass, ObjectModel};

pub use grasp::pole_axis_in_object;
pub use rig::Rig;
pub use synth::{kick_speed_mps, synthesize};

/// Frames per second of every motion the core makes or imports.
/// How fast a ball rolling on the floor slows down, m/s²: the synthesiser's planned rolls and
/// the pipeline's untouched ball ([`crate::optim::untouched`]) use the same value, so that a ball
/// ends where the steps planned after it expect it.
pub const ROLL_DECEL_MPS2: f32 = 1.6;
pub const FPS: u32 = 30;

/// Longest motion accepted, in frames (5 minutes at [`FPS`]).
pub const MAX_FRAMES: usize = 5 * 60 * FPS as usize;

/// Errors from synthesising, importing or fitting motion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The plan cannot be executed (empty script, invalid numbers).
    #[error("cannot synthesise this plan: {0}")]
    Plan(String),
    /// The motion would be longer than [`MAX_FRAMES`].
    #[error("motion of {frames} frames is longer than the limit of {MAX_FRAMES}")]
    TooLong {
        /// Frames asked for.
        frames: usize,
    },
    /// An imported file is malformed.
    #[error("motion import: {0}")]
    Import(String),
    /// Fitting joint positions onto the skeleton failed.
    #[error("motion fit: {0}")]
    Fit(String),
}

/// What an object is like, as far as the motion needs to know: how it is handled and its shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectSpec {
    /// How it is usually handled.
    pub class: ObjectClass,
    /// Bounding box corners in the object frame (upright, y up, resting on y = 0).
    pub min_in_object: Vec3,
    /// See [`Self::min_in_object`].
    pub max_in_object: Vec3,
    /// Mass in kilograms (heavier objects are lifted more slowly).
    pub mass_kg: f32,
    /// Half extents `[x, z]` (metres) of what the object stands on, from the centre of its
    /// bounding box to the nearer edge of its footprint: the points within
    /// [`FOOTPRINT_BAND_M`] of its bottom (a table's feet, a bin's tapered base). A push tips the
    /// object over its far edge unless the friction times the press height stays below this.
    pub support_half_extent: Vec2,
    /// Where a two-handed pole grip holds the object: the centre `[x, z]` (object frame) of its
    /// mesh points at the grip heights (85% of its height, at most 1.1 m, and 15 cm below). A pole need not stand at the
    /// centre of the bounding box: the tripod's column leans 9 cm off it, and grips at the
    /// centre gripped nothing (47 failed grips in the generated data). The bounding box's centre
    /// when no point is there, and for [`Self::solid_box`].
    pub pole_centre: Vec2,
    /// Height above the bottom (metres) of the highest surface over the centre of the bounding
    /// box, measured on the mesh: the seat of a chair, the top of a stool or a ball. `None` when
    /// nothing is there, or without a mesh ([`Self::solid_box`]).
    pub centre_top_m: Option<f32>,
}

/// Mesh points within this (metres) below the lower pole grip or above the upper one are the pole
/// ([`ObjectSpec::pole_centre`]).
pub const POLE_BAND_M: f32 = 0.05;

/// Mesh points this close (metres) to an object's bottom are its footprint
/// ([`ObjectSpec::support_half_extent`]).
pub const FOOTPRINT_BAND_M: f32 = 0.03;

impl ObjectSpec {
    /// The spec of a loaded object (built-in or custom): its mesh bounding box.
    pub fn from_model(model: &ObjectModel) -> Self {
        let aabb = model.mesh.aabb();
        let centre = 0.5 * (aabb.min + aabb.max);
        let [upper, lower] = grasp::pole_grip_heights(aabb.max.y - aabb.min.y);
        let pole_band = (aabb.min.y + lower - POLE_BAND_M)..=(aabb.min.y + upper + POLE_BAND_M);
        // One pass: the footprint's and the pole's horizontal bounds.
        let empty = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        let ((mut lo, mut hi), (mut pole_lo, mut pole_hi)) = (empty, empty);
        for p in model.mesh.positions() {
            let xz = Vec2::new(p.x, p.z);
            if p.y <= aabb.min.y + FOOTPRINT_BAND_M {
                lo = lo.min(xz);
                hi = hi.max(xz);
            }
            if pole_band.contains(&p.y) {
                pole_lo = pole_lo.min(xz);
                pole_hi = pole_hi.max(xz);
            }
        }
        let c = Vec2::new(centre.x, centre.z);
        let pole_centre = 0.5 * (pole_lo + pole_hi);
        Self {
            class: model.class,
            min_in_object: aabb.min,
            max_in_object: aabb.max,
            mass_kg: model.mass_kg,
            // The lowest vertex is always in the band; an empty mesh (infinite or NaN bounds)
            // stands on nothing, as `max` keeps the zero over a NaN or a negative infinity.
            support_half_extent: (c - lo).min(hi - c).max(Vec2::ZERO),
            pole_centre: if pole_centre.is_finite() {
                pole_centre
            } else {
                c
            },
            centre_top_m: model
                .mesh
                .highest_over(centre.x, centre.z)
                .map(|y| y - aabb.min.y)
                .filter(|h| h.is_finite() && *h > 0.0),
        }
    }

    /// What the synthesiser is given for a plan without an object: a small box its steps never
    /// reach for (every step of such a plan moves the body alone), left out of the sequence.
    pub fn body_only() -> Self {
        Self::solid_box(
            ObjectClass::TwoHanded,
            Vec3::new(-0.1, 0.0, -0.1),
            Vec3::new(0.1, 0.2, 0.1),
            1.0,
        )
    }

    /// The spec of a box-shaped object standing on its whole bottom face.
    pub fn solid_box(
        class: ObjectClass,
        min_in_object: Vec3,
        max_in_object: Vec3,
        mass_kg: f32,
    ) -> Self {
        let half = 0.5 * (max_in_object - min_in_object);
        Self {
            class,
            min_in_object,
            max_in_object,
            mass_kg,
            support_half_extent: Vec2::new(half.x, half.z).max(Vec2::ZERO),
            pole_centre: Vec2::new(
                0.5 * (min_in_object.x + max_in_object.x),
                0.5 * (min_in_object.z + max_in_object.z),
            ),
            centre_top_m: None,
        }
    }

    /// The spec of a catalogue category from its nominal size (centred on x and z, on y = 0).
    pub fn from_category(category: &Category) -> Self {
        let [w, h, d] = category.size;
        Self::solid_box(
            category.class,
            Vec3::new(-0.5 * w, 0.0, -0.5 * d),
            Vec3::new(0.5 * w, h, 0.5 * d),
            category.mass_kg,
        )
    }

    /// Bounding box size `[x, y, z]`.
    pub fn size(&self) -> Vec3 {
        self.max_in_object - self.min_in_object
    }

    /// Height above the object's bottom of the surface one sits on: a chair's seat (the surface
    /// over its centre when the mesh was measured, [`Self::centre_top_m`], else about half its
    /// height), and the top of anything else (a stool, a box, a ball, a bin's lid).
    pub fn seat_height(&self) -> f32 {
        let h = self.size().y;
        if self.class == ObjectClass::Sittable && h > 0.7 {
            self.centre_top_m
                .filter(|top| *top < h)
                .unwrap_or((0.47 * h).clamp(0.35, 0.55))
        } else {
            h
        }
    }
}

/// How a body part touches the object during a contact interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactKind {
    /// The parts grasp or carry it (the object moves with them).
    Hold,
    /// The parts press on it while it stays on its support (push, pull, touch, lean).
    Press,
    /// The body rests on it (sit, lie, stand on).
    Support,
    /// A short strike (kick, hit).
    Strike,
}

/// A time span in which some body parts are meant to touch the object.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactInterval {
    /// The parts in contact, in [`BodyPart::ALL`] order.
    pub parts: Vec<BodyPart>,
    /// First frame of contact.
    pub start_frame: usize,
    /// One past the last frame of contact.
    pub end_frame: usize,
    /// How they touch.
    pub kind: ContactKind,
}

/// The frames one action step occupies.
#[derive(Debug, Clone, PartialEq)]
pub struct StepSpan {
    /// Index of the step in the plan's action script.
    pub action_index: usize,
    /// The step's `"type"` tag, e.g. `"pick_up"`.
    pub kind: &'static str,
    /// First frame of the step.
    pub start_frame: usize,
    /// One past the last frame of the step.
    pub end_frame: usize,
}

/// Where a motion came from.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionSource {
    /// The built-in synthesiser with this seed.
    Builtin {
        /// The seed it was run with.
        seed: u64,
    },
    /// HumanML3D-style joint positions (a `.npy` file or an HTTP text-to-motion endpoint).
    HumanMl3d,
    /// A BVH file.
    Bvh,
    /// A stored [`crate::sequence::Sequence`] (a shared link, a generated or captured dataset).
    Sequence,
}

/// A human motion: one pose per frame at [`FPS`], plus what each part of it is meant to do.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanMotion {
    /// One pose per frame.
    pub poses: Vec<Pose>,
    /// The frames of each action step, in time order (empty for imported motion).
    pub steps: Vec<StepSpan>,
    /// When which body parts are meant to touch the object (empty for imported motion).
    pub contacts: Vec<ContactInterval>,
    /// Where the object rests before first contact: `world_from_object`.
    pub world_from_object_rest: RigidTransform,
    /// The object's intended pose in each frame (`world_from_object`), as the motion imagines it:
    /// at rest, carried rigidly with the hands while held, sliding while pushed. The world model
    /// and the optimiser replace it with physically plausible object motion.
    pub intended_world_from_object: Vec<RigidTransform>,
    /// Where the motion came from.
    pub source: MotionSource,
}

impl HumanMotion {
    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.poses.len()
    }

    /// Duration in seconds.
    pub fn duration_s(&self) -> f32 {
        self.poses.len() as f32 / FPS as f32
    }

    /// A 64-bit FNV-1a hash (16 hex digits) of the exact bits of every pose and object pose: equal
    /// fingerprints mean bit-identical motion (used to check that native and wasm builds agree).
    pub fn fingerprint(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |v: f32| {
            for b in v.to_bits().to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        };
        for pose in &self.poses {
            for q in &pose.local_rotations {
                q.to_array().into_iter().for_each(&mut eat);
            }
            pose.root_translation
                .to_array()
                .into_iter()
                .for_each(&mut eat);
        }
        for t in &self.intended_world_from_object {
            t.rotation.to_array().into_iter().for_each(&mut eat);
            t.translation.to_array().into_iter().for_each(&mut eat);
        }
        format!("{h:016x}")
    }
}
