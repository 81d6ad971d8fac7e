//! World-model training samples from interaction sequences: every `stride`-th frame of a
//! sequence becomes one step in the tensor contract of [`interdreamer_core::world`], with the true
//! future object poses as the target.

use std::path::{Path, PathBuf};

use glam::{Quat, Vec3};
use interdreamer_core::body::BodyModel;
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::rng::Rng;
use interdreamer_core::world::{
    ActionPoints, ActionVariant, ModelShape, WorldError, encode_step, encode_target,
};

use crate::sequence::{HoiSequence, SequenceDir, sequence_dirs};
use crate::world_model::WorldSample;

/// How samples are drawn from a sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleConfig {
    /// The model's window.
    pub shape: ModelShape,
    /// The human representation.
    pub variant: ActionVariant,
    /// One sample every this many frames.
    pub stride: usize,
    /// Fraction of windows kept where the object does not move and nothing touches it (they
    /// are common and easy).
    pub keep_static: f32,
    /// Standard deviation of one rigid offset applied to all of a sample's past object poses
    /// alike, in the object's frame (metres; radians × [`ROTATION_NOISE_PER_M`]). A rollout's
    /// error looks like this: within one window the predicted poses are off from the truth by
    /// nearly the same motion, so the points on a held object stay put on it (independent noise
    /// makes them seem to slide, which breaks the prior's attachment test,
    /// [`interdreamer_core::world::prior::ATTACH_DRIFT`]). The targets stay the true poses.
    /// (Measured: 3 mm of it instead of independent noise made 1 s rollouts worse, 74 against
    /// 57 mm; the committed models use 0.)
    pub history_offset_m: f32,
    /// Standard deviation of independent noise added to each past pose, after the offset
    /// (metres; radians × [`ROTATION_NOISE_PER_M`]), so that the model learns to recover from
    /// errors in its past. The targets stay the true poses.
    pub history_noise_m: f32,
    /// Seed of the window and noise choices.
    pub seed: u64,
}

/// Rotation noise (radians) per metre of [`SampleConfig::history_offset_m`] and
/// [`SampleConfig::history_noise_m`].
pub const ROTATION_NOISE_PER_M: f32 = 5.0;

/// Whether the object is still over frames `a..=b` (under 1 mm and 0.2° from frame `a`) and
/// nothing touches it.
fn is_static(seq: &HoiSequence, a: usize, b: usize) -> bool {
    let Some(first) = seq.world_from_object.get(a) else {
        return false;
    };
    (a..=b).all(|f| {
        let touched = seq.human_contacts.get(f).is_some_and(|c| !c.is_empty());
        let moved = seq.world_from_object.get(f).is_none_or(|w| {
            w.translation.distance(first.translation) > 1e-3
                || w.rotation.angle_between(first.rotation) > 0.0035
        });
        !touched && !moved
    })
}

fn gaussian(rng: &mut Rng) -> f32 {
    let u1 = rng.next_f32().max(1e-7);
    let u2 = rng.next_f32();
    libm::sqrtf(-2.0 * libm::logf(u1)) * libm::cosf(std::f32::consts::TAU * u2)
}

/// A random rigid motion: a Gaussian translation of standard deviation `sigma` per axis and a
/// rotation of Gaussian angle (`sigma` × [`ROTATION_NOISE_PER_M`]) about a random axis.
fn random_offset(sigma: f32, rng: &mut Rng) -> RigidTransform {
    if sigma <= 0.0 {
        return RigidTransform::IDENTITY;
    }
    let dt = Vec3::new(gaussian(rng), gaussian(rng), gaussian(rng)) * sigma;
    let axis = Vec3::new(gaussian(rng), gaussian(rng), gaussian(rng));
    let angle = gaussian(rng) * sigma * ROTATION_NOISE_PER_M;
    let dq = match axis.try_normalize() {
        Some(a) => Quat::from_axis_angle(a, angle),
        None => Quat::IDENTITY,
    };
    RigidTransform::new(dq, dt)
}

/// The past poses as a rollout might have predicted them: each `world_from_object` moved by
/// one shared offset in the object's frame, then by its own jitter (see
/// [`SampleConfig::history_offset_m`]).
pub fn perturb_history(
    past: &[RigidTransform],
    offset_m: f32,
    jitter_m: f32,
    rng: &mut Rng,
) -> Vec<RigidTransform> {
    let object_from_offset = random_offset(offset_m, rng);
    past.iter()
        .map(|world_from_object| {
            let jitter = random_offset(jitter_m, rng);
            world_from_object.mul(&object_from_offset).mul(&jitter)
        })
        .collect()
}

/// One training step at frame `t`: the inputs from the past object poses `past` (frames
/// `t - H + 1 ..= t`, true or not) and the true future poses `future` (frames `t + 1 ..= t + F`)
/// as the target, relative to the step's prior.
pub fn step_sample(
    shape: ModelShape,
    object: &ObjectModel,
    points: &ActionPoints,
    past: &[RigidTransform],
    t: usize,
    future: &[RigidTransform],
) -> Result<WorldSample, WorldError> {
    let input = encode_step(shape, object, points, past, t)?;
    let target = encode_target(shape, &input.world_from_prior, future)?;
    Ok(WorldSample {
        object: input.object,
        vertices: input.vertices,
        n: input.n,
        target,
    })
}

/// The samples of one sequence.
pub fn sequence_samples(
    seq: &HoiSequence,
    body: &BodyModel,
    object: &ObjectModel,
    cfg: &SampleConfig,
) -> anyhow::Result<Vec<WorldSample>> {
    let h = cfg.shape.history;
    let f = cfg.shape.future;
    let frames = seq.poses.len().min(seq.world_from_object.len());
    if frames < h + f {
        return Ok(Vec::new());
    }
    let points = ActionPoints::new(cfg.variant, body, &seq.poses[..frames])?;
    let mut rng = Rng::new(cfg.seed).fork(&format!("samples/{}", seq.info.id));
    let mut out = Vec::new();
    let mut t = h - 1;
    while t + f < frames {
        let keep = !is_static(seq, t + 1 - h, t + f) || rng.next_f32() < cfg.keep_static;
        if keep {
            let past = perturb_history(
                &seq.world_from_object[t + 1 - h..=t],
                cfg.history_offset_m,
                cfg.history_noise_m,
                &mut rng,
            );
            out.push(step_sample(
                cfg.shape,
                object,
                &points,
                &past,
                t,
                &seq.world_from_object[t + 1..=t + f],
            )?);
        }
        t += cfg.stride.max(1);
    }
    Ok(out)
}

/// Loads the sequences of `split` under `data` and turns them into samples on `threads` threads
/// (deterministic: the result does not depend on the thread count). `limit` caps the number of
/// sequences read.
pub fn build_samples(
    data: &Path,
    split: &str,
    body: &BodyModel,
    objects: &(dyn Fn(&str) -> anyhow::Result<std::sync::Arc<ObjectModel>> + Sync),
    cfg: &SampleConfig,
    threads: usize,
    limit: Option<usize>,
) -> anyhow::Result<Vec<WorldSample>> {
    let mut dirs = sequence_dirs(data, split)?;
    if let Some(l) = limit {
        dirs.truncate(l);
    }
    let threads = threads.max(1);
    let chunks: Vec<Vec<(usize, PathBuf)>> = (0..threads)
        .map(|k| {
            dirs.iter()
                .cloned()
                .enumerate()
                .filter(|(i, _)| i % threads == k)
                .collect()
        })
        .collect();
    type Numbered = Vec<(usize, Vec<WorldSample>)>;
    let results: Vec<anyhow::Result<Numbered>> = std::thread::scope(|s| {
        let handles: Vec<_> = chunks
            .iter()
            .map(|chunk| {
                s.spawn(move || {
                    let mut out = Vec::new();
                    for (i, dir) in chunk {
                        let seq = HoiSequence::read_dir(dir)?;
                        let object = objects(&seq.info.category)?;
                        out.push((*i, sequence_samples(&seq, body, &object, cfg)?));
                    }
                    Ok(out)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("a sample thread panicked")))
            })
            .collect()
    });
    let mut all: Numbered = Vec::new();
    for r in results {
        all.extend(r?);
    }
    all.sort_by_key(|(i, _)| *i);
    Ok(all.into_iter().flat_map(|(_, s)| s).collect())
}
