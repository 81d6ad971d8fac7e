//! One world-model step's tensors: the canonical frame, contact-vertex selection, and the
//! encoding of inputs and targets (layout in [`super`]).
//!
//! The canonical frame of a step at frame `t` is the object's frame at `t`, its last known pose:
//! `world_from_canonical = world_from_object[t]`. Expressing everything there makes the features
//! independent of where the interaction happens and which way it faces.

use glam::Vec3;

use super::points::ActionPoints;
use super::prior;
use super::{
    ActionVariant, CONTACT_RADIUS, CONTACT_SPACING, MAX_CONTACT_VERTICES, ModelShape,
    TRANSLATION_SCALE, VELOCITY_SCALE, WorldError, rotation6d,
};
use crate::geometry::RigidTransform;
use crate::motion::FPS;
use crate::object::ObjectModel;

/// The inputs of one step, ready for the network.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInput {
    /// `[9H + 7 + 9F]`.
    pub object: Vec<f32>,
    /// `[N, 3(H + F) + 9]`, row-major.
    pub vertices: Vec<f32>,
    /// N, the number of action points.
    pub n: usize,
    /// Indices (into [`ActionPoints::rest`]) of the points in `vertices`, in row order.
    pub point_ids: Vec<usize>,
    /// Indices of the points the kinematic prior could attach ([`prior::attached_points`]):
    /// for contact vertices the paper's selection, those near the object in a past frame, kept
    /// apart among themselves (so it leaves out the arriving vertices of `point_ids`, and can
    /// keep some that an arriving vertex pushed out of `point_ids`); for the other variants
    /// `point_ids`.
    pub prior_point_ids: Vec<usize>,
    /// The step's canonical frame: the object's pose at the last known frame.
    pub world_from_canonical: RigidTransform,
    /// The kinematic prior ([`super::prior`]): for each of the F future frames, where the object
    /// would be if it moved with its attached points. The network's output is relative to it.
    pub world_from_prior: Vec<RigidTransform>,
    /// The last known frame `t`.
    pub frame: usize,
}

/// Encodes the step at frame `t`: `world_from_object_past` holds the object's poses at frames
/// `t - H + 1 ..= t` (oldest first, so the last is the canonical frame); `points` gives the
/// human at every frame (past and future frames outside the motion are clamped to its ends).
pub fn encode_step(
    shape: ModelShape,
    object: &ObjectModel,
    points: &ActionPoints,
    world_from_object_past: &[RigidTransform],
    t: usize,
) -> Result<StepInput, WorldError> {
    if world_from_object_past.len() != shape.history || shape.history == 0 {
        return Err(WorldError::Shape {
            what: "object past",
            expected: shape.history,
            actual: world_from_object_past.len(),
        });
    }
    if t >= points.frames() && points.variant != ActionVariant::NoAction {
        return Err(WorldError::Window(format!(
            "frame {t} is outside the motion ({} frames)",
            points.frames()
        )));
    }
    let h = shape.history;
    let world_from_canonical = world_from_object_past[h - 1];
    let canonical_from_world = world_from_canonical.inverse();

    let mut object_in = Vec::with_capacity(shape.object_features());
    for world_from_object in world_from_object_past {
        push_pose(&mut object_in, &canonical_from_world.mul(world_from_object));
    }
    object_in.extend_from_slice(&object.size().to_array());
    object_in.extend_from_slice(&canonical_from_world.transform_vector(Vec3::Y).to_array());
    object_in.push(world_from_canonical.translation.y);

    let Selection {
        shown: point_ids,
        prior: prior_point_ids,
    } = select_points(shape, object, points, world_from_object_past, t);
    // The prior goes in too: the network corrects it, so it must know what it is.
    let attached =
        prior::attached_points(object, points, &prior_point_ids, world_from_object_past, t);
    let world_from_prior =
        prior::prior_poses(points, &attached, &world_from_canonical, t, shape.future);
    for world_from_prior in &world_from_prior {
        push_pose(&mut object_in, &canonical_from_world.mul(world_from_prior));
    }
    let ti = t as isize;
    let previous_world_from_object = (h >= 2).then(|| world_from_object_past[h - 2]);
    let fps = FPS as f32;
    let mut vertices = Vec::with_capacity(point_ids.len() * shape.vertex_features());
    for &i in &point_ids {
        let point = |frame: isize| {
            let at = points.at(frame);
            canonical_from_world.transform_point(at.get(i).copied().unwrap_or(Vec3::ZERO))
        };
        for f in (ti - h as isize + 1)..=(ti + shape.future as isize) {
            vertices.extend_from_slice(&(point(f) * TRANSLATION_SCALE).to_array());
        }
        vertices.extend_from_slice(&points.rest.get(i).copied().unwrap_or(Vec3::ZERO).to_array());
        let now = point(ti);
        let closest = object.project(now).point;
        vertices.extend_from_slice(&((closest - now) * TRANSLATION_SCALE).to_array());
        let human_velocity = (now - point(ti - 1)) * fps;
        let object_velocity = match previous_world_from_object {
            Some(world_from_previous) => {
                let before = canonical_from_world
                    .transform_point(world_from_previous.transform_point(closest));
                (closest - before) * fps
            }
            None => Vec3::ZERO,
        };
        vertices
            .extend_from_slice(&((human_velocity - object_velocity) * VELOCITY_SCALE).to_array());
    }
    Ok(StepInput {
        object: object_in,
        n: point_ids.len(),
        vertices,
        point_ids,
        prior_point_ids,
        world_from_canonical,
        world_from_prior,
        frame: t,
    })
}

/// The points of one step: what the network sees and what the kinematic prior may attach.
struct Selection {
    /// Rows of the vertex tensor, in order.
    shown: Vec<usize>,
    /// The candidates of [`prior::attached_points`].
    prior: Vec<usize>,
}

/// The points a step shows the network: none, all markers or joints, or the contact vertices.
///
/// Contact vertices ([`contact_distances`], [`kept_apart`]) are the paper's (|SDF| ≤
/// [`CONTACT_RADIUS`] in any past frame) together with the arriving ones, those the step's known
/// future human motion brings within [`CONTACT_RADIUS`] of the object's last known pose: one
/// nearest-first order over both, kept [`CONTACT_SPACING`] apart at frame `t`, at most
/// [`MAX_CONTACT_VERTICES`]. The kinematic prior attaches only the paper's, so that a vertex
/// that has not touched the object yet never carries it.
fn select_points(
    shape: ModelShape,
    object: &ObjectModel,
    points: &ActionPoints,
    world_from_object_past: &[RigidTransform],
    t: usize,
) -> Selection {
    match points.variant {
        ActionVariant::NoAction => Selection {
            shown: Vec::new(),
            prior: Vec::new(),
        },
        ActionVariant::Markers | ActionVariant::RawMotion => {
            let all: Vec<usize> = (0..points.rest.len()).collect();
            Selection {
                shown: all.clone(),
                prior: all,
            }
        }
        ActionVariant::ContactVertices => {
            let (past, future) =
                contact_distances(shape, object, points, world_from_object_past, t);
            let now = points.at(t as isize);
            let near_in_past: Vec<(f32, usize)> = past
                .iter()
                .enumerate()
                .filter(|(_, d)| **d <= CONTACT_RADIUS)
                .map(|(i, d)| (*d, i))
                .collect();
            let near_ever: Vec<(f32, usize)> = past
                .iter()
                .zip(&future)
                .enumerate()
                .map(|(i, (p, f))| (p.min(*f), i))
                .filter(|(d, _)| *d <= CONTACT_RADIUS)
                .collect();
            Selection {
                shown: kept_apart(near_ever, now),
                prior: kept_apart(near_in_past, now),
            }
        }
    }
}

/// For every contact-mesh vertex, its least |SDF| to the object over the past frames (each at
/// that frame's pose), and over the F future frames to the last known pose (the object staying
/// where it is last known); infinity where it never comes within [`CONTACT_RADIUS`] of the
/// object's bounding box.
fn contact_distances(
    shape: ModelShape,
    object: &ObjectModel,
    points: &ActionPoints,
    world_from_object_past: &[RigidTransform],
    t: usize,
) -> (Vec<f32>, Vec<f32>) {
    let aabb = object.mesh.aabb();
    let least = |best: &mut Vec<f32>, object_from_world: &RigidTransform, frame: isize| {
        for (i, p) in points.at(frame).iter().enumerate() {
            let q = object_from_world.transform_point(*p);
            let outside = (aabb.min - q).max(q - aabb.max).max(Vec3::ZERO).length();
            let Some(b) = best.get_mut(i) else { continue };
            // Outside the box, |SDF| is at least the distance to it: a frame that cannot beat
            // the least so far (with a margin for rounding) is skipped.
            if outside > CONTACT_RADIUS || outside > *b + 1e-4 {
                continue;
            }
            *b = b.min(object.signed_distance(q).abs());
        }
    };
    let mut past = vec![f32::INFINITY; points.rest.len()];
    let first = t as isize + 1 - world_from_object_past.len() as isize;
    for (k, world_from_object) in world_from_object_past.iter().enumerate() {
        least(&mut past, &world_from_object.inverse(), first + k as isize);
    }
    let mut future = vec![f32::INFINITY; points.rest.len()];
    if let Some(world_from_now) = world_from_object_past.last() {
        let now_from_world = world_from_now.inverse();
        for f in 1..=shape.future {
            least(&mut future, &now_from_world, (t + f) as isize);
        }
    }
    (past, future)
}

/// Contact distances (metres) this close are ties in [`kept_apart`]'s nearest-first order.
const TIE_M: f32 = 1e-3;

/// `candidates` (distance, vertex id), nearest first (ties by id), each kept when it is
/// [`CONTACT_SPACING`] from those kept before it at the positions `now`, at most
/// [`MAX_CONTACT_VERTICES`].
fn kept_apart(mut candidates: Vec<(f32, usize)>, now: &[Vec3]) -> Vec<usize> {
    // Distances within [`TIE_M`] of each other are equally near and go by index, so that the
    // order does not hang on rounding (a palm flat on a face puts many vertices at one distance).
    let bin = |d: f32| libm::floorf(d / TIE_M);
    candidates.sort_by(|a, b| bin(a.0).total_cmp(&bin(b.0)).then(a.1.cmp(&b.1)));
    let mut kept: Vec<usize> = Vec::new();
    for (_, i) in candidates {
        let Some(p) = now.get(i) else { continue };
        let apart = kept.iter().all(|&j| {
            now.get(j)
                .is_none_or(|q| q.distance_squared(*p) >= CONTACT_SPACING * CONTACT_SPACING)
        });
        if apart {
            kept.push(i);
            if kept.len() == MAX_CONTACT_VERTICES {
                break;
            }
        }
    }
    kept
}

fn push_pose(out: &mut Vec<f32>, canonical_from_object: &RigidTransform) {
    out.extend_from_slice(&rotation6d::encode(canonical_from_object.rotation));
    out.extend_from_slice(&(canonical_from_object.translation * TRANSLATION_SCALE).to_array());
}

/// The training target of a step: the true `world_from_object` of the F future frames, each as
/// `prior_from_object` (relative to the step's prior pose for that frame), `[9F]`.
pub fn encode_target(
    shape: ModelShape,
    world_from_prior: &[RigidTransform],
    world_from_object_future: &[RigidTransform],
) -> Result<Vec<f32>, WorldError> {
    for (what, len) in [
        ("object future", world_from_object_future.len()),
        ("prior", world_from_prior.len()),
    ] {
        if len != shape.future {
            return Err(WorldError::Shape {
                what,
                expected: shape.future,
                actual: len,
            });
        }
    }
    let mut out = Vec::with_capacity(shape.outputs());
    for (world_from_prior, world_from_object) in
        world_from_prior.iter().zip(world_from_object_future)
    {
        push_pose(&mut out, &world_from_prior.inverse().mul(world_from_object));
    }
    Ok(out)
}

/// Decodes a network output `[9F]` (each frame's `prior_from_object`) into the F future
/// `world_from_object` poses.
pub fn decode_future(
    shape: ModelShape,
    world_from_prior: &[RigidTransform],
    output: &[f32],
) -> Result<Vec<RigidTransform>, WorldError> {
    if output.len() != shape.outputs() {
        return Err(WorldError::Shape {
            what: "future",
            expected: shape.outputs(),
            actual: output.len(),
        });
    }
    if world_from_prior.len() != shape.future {
        return Err(WorldError::Shape {
            what: "prior",
            expected: shape.future,
            actual: world_from_prior.len(),
        });
    }
    let mut poses = Vec::with_capacity(shape.future);
    for (frame, (chunk, world_from_prior)) in
        output.chunks_exact(9).zip(world_from_prior).enumerate()
    {
        let mut six = [0.0; 6];
        six.copy_from_slice(&chunk[..6]);
        let rotation = rotation6d::decode(&six).ok_or(WorldError::NotFinite { frame })?;
        let translation = Vec3::new(chunk[6], chunk[7], chunk[8]) / TRANSLATION_SCALE;
        if !translation.is_finite() {
            return Err(WorldError::NotFinite { frame });
        }
        let prior_from_object = RigidTransform::new(rotation, translation);
        poses.push(world_from_prior.mul(&prior_from_object));
    }
    Ok(poses)
}
