//! `interdreamer-train world-model`: build samples from a dataset, train one variant of the
//! world model, and write its ONNX file, weights and model card.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::Context;
use interdreamer_core::body::BodyModel;
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::world::eval::{centroid_in_object, translation_error, window_starts};
use interdreamer_core::world::{
    ActionPoints, ActionVariant, ModelShape, RolloutError, STEP_FRAMES, StepInput, StepPredictor,
    rollout,
};
use serde::Serialize;

use crate::assets::{load_body, load_object};
use crate::sequence::{HoiSequence, SequenceDir, sequence_dirs};
use crate::world_data::{SampleConfig, build_samples, step_sample};
use crate::world_model::{
    FitConfig, FitHooks, LrSchedule, StopReason, WorldModelError, WorldModelNet, WorldSample,
    export_onnx, fit_with, predict, save_weights,
};

/// Rollout length of the checkpoint selection, frames (1 s, as `interdreamer eval world-model`).
pub const SELECT_FRAMES: usize = 30;

/// What to train.
#[derive(Debug, Clone)]
pub struct WorldJob {
    /// Dataset folder (`interdreamer-train gen` output, or a BEHAVE conversion).
    pub data: PathBuf,
    /// Asset folder (body, objects).
    pub assets: PathBuf,
    /// Output folder for `<name>.onnx`, `<name>.json` (model card) and `<name>.mpk` (weights).
    pub out: PathBuf,
    /// Samples and features.
    pub samples: SampleConfig,
    /// Training settings (`history` and `future` must match `samples.shape`).
    pub fit: FitConfig,
    /// Threads for building samples.
    pub threads: usize,
    /// Read at most this many sequences per split.
    pub limit: Option<usize>,
    /// Keep the epoch whose weights roll the object out best over the first this many val
    /// sequences ([`RolloutSet::val`]); 0 keeps the epoch with the lowest one-step val MSE.
    pub select_sequences: usize,
    /// Train also on steps whose past is the model's own rollout ([`RolloutSet::own_rollout_samples`]) from this many
    /// train sequences (0: never).
    pub rollout_sequences: usize,
    /// The first epoch that trains on them; they are redrawn every [`ROLLOUT_REDRAW_EPOCHS`].
    pub rollout_from_epoch: usize,
    /// Name the files with `_seed<S>` ([`output_name`]).
    pub seed_suffix: bool,
}

/// Epochs between redraws of the own-rollout samples.
pub const ROLLOUT_REDRAW_EPOCHS: usize = 3;
/// The longest own rollout before a sample, in steps of [`STEP_FRAMES`].
pub const MAX_OWN_STEPS: usize = 4;
/// Own rollouts that end farther than this from the truth (metres) give no sample: their target
/// would ask for a jump, not a recovery.
pub const MAX_OWN_DRIFT_M: f32 = 0.1;

/// One point of the loss curve.
#[derive(Debug, Clone, Serialize)]
pub struct CurvePoint {
    /// 0-based epoch.
    pub epoch: usize,
    /// Mean training MSE.
    pub train_mse: f32,
    /// Validation MSE.
    pub val_mse: f32,
    /// Mean translation error of 1 s val rollouts, mm (when selecting by rollouts).
    pub val_rollout_mm: Option<f32>,
    /// Learning rate of the epoch.
    pub learning_rate: f64,
}

/// The JSON model card written next to the ONNX file.
#[derive(Debug, Clone, Serialize)]
pub struct ModelCard {
    /// `world_<variant>_h<H>f<F>`.
    pub name: String,
    /// Action representation (`contact_vertices`, ...).
    pub variant: String,
    /// Window.
    pub shape: ModelShape,
    /// Input and output widths.
    pub object_features: usize,
    /// Width of a vertex row.
    pub vertex_features: usize,
    /// Output width.
    pub outputs: usize,
    /// What the outputs are relative to ([`interdreamer_core::world::OUTPUT_FRAME`]).
    pub output_frame: String,
    /// Which contact vertices the steps show
    /// ([`interdreamer_core::world::CONTACT_SELECTION`]).
    pub contact_selection: String,
    /// How near the object a human vertex must come to be shown (metres,
    /// [`interdreamer_core::world::CONTACT_RADIUS`]): the selection's name does not say it.
    pub contact_radius_m: f32,
    /// What the dataset is ([`describe_dataset`]), its train/val sample counts and the sampling
    /// settings.
    pub data: String,
    /// Training samples.
    pub train_samples: usize,
    /// Validation samples.
    pub val_samples: usize,
    /// Sampling stride (frames).
    pub stride: usize,
    /// History noise (metres, independent per past pose).
    pub history_noise_m: f32,
    /// History offset (metres, one rigid offset shared by a sample's past poses).
    pub history_offset_m: f32,
    /// Seed of sampling and training.
    pub seed: u64,
    /// Adam learning rate at the start.
    pub learning_rate: f64,
    /// How it fell over the epochs, and what early stopping watched.
    pub schedule: LrSchedule,
    /// Early-stopping patience (epochs; 0: none).
    pub patience: usize,
    /// Batch size.
    pub batch_size: usize,
    /// Epochs run.
    pub epochs: usize,
    /// Epoch whose weights were kept.
    pub best_epoch: usize,
    /// Validation MSE of the kept weights.
    pub best_val_mse: f32,
    /// How the kept epoch was chosen: `val_mse`, or `val_rollout` (the lowest mean translation
    /// error of 1 s rollouts from 4 true past frames over `select_sequences` val sequences).
    pub selection: String,
    /// Val sequences of the rollout selection (0 with `val_mse`).
    pub select_sequences: usize,
    /// The kept weights' mean val rollout translation error, mm (with `val_rollout`).
    pub best_val_rollout_mm: Option<f32>,
    /// Train sequences whose own-rollout steps joined training (0: none).
    pub rollout_sequences: usize,
    /// The first epoch that trained on them.
    pub rollout_from_epoch: usize,
    /// Why training stopped.
    pub stop: String,
    /// Training time, seconds.
    pub train_seconds: f64,
    /// Mean step time, milliseconds.
    pub step_ms: f64,
    /// ONNX file size, bytes.
    pub onnx_bytes: usize,
    /// The loss curve.
    pub loss_curve: Vec<CurvePoint>,
}

/// The file stem a job writes: [`ActionVariant::model_stem`], or with `_seed<S>` appended when the model is
/// a further seed of a committed one (the name `interdreamer eval world-model` averages with
/// the product file's).
pub fn output_name(
    variant: ActionVariant,
    shape: ModelShape,
    seed: u64,
    seed_suffix: bool,
) -> String {
    let name = variant.model_stem(shape);
    if seed_suffix {
        format!("{name}_seed{seed}")
    } else {
        name
    }
}

/// A thread-safe cache of catalogue objects (building an object's grid SDF takes a while).
pub fn object_cache(assets: &Path) -> impl Fn(&str) -> anyhow::Result<Arc<ObjectModel>> + Sync {
    let cache: Mutex<HashMap<String, Arc<ObjectModel>>> = Mutex::new(HashMap::new());
    let assets = assets.to_path_buf();
    move |id: &str| {
        if let Some(o) = cache
            .lock()
            .map_err(|_| anyhow::anyhow!("cache poisoned"))?
            .get(id)
        {
            return Ok(o.clone());
        }
        let object = Arc::new(load_object(&assets.join("objects"), id)?);
        object.grid();
        cache
            .lock()
            .map_err(|_| anyhow::anyhow!("cache poisoned"))?
            .insert(id.to_string(), object.clone());
        Ok(object)
    }
}

/// What a dataset folder holds, for a model card, without the machine's path: for a generated set
/// (its `stats.json` has the generator's format, seed and sequence count) the `gen` command that
/// makes it and the FNV-1a 64 of its `index.jsonl`, which tells two sets apart; otherwise (a
/// BEHAVE conversion) the folder's name.
pub fn describe_dataset(dir: &Path) -> String {
    let name = dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let stats: Option<serde_json::Value> = std::fs::read(dir.join("stats.json"))
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok());
    let index = std::fs::read(dir.join("index.jsonl")).ok();
    match (stats, index) {
        (Some(stats), Some(index)) => {
            let field = |k: &str| stats.get(k).map_or("?".to_string(), |v| v.to_string());
            format!(
                "{}: interdreamer-train gen --sequences {} --seed {}; index.jsonl fnv1a64 {:016x}",
                field("format").trim_matches('"'),
                field("sequences"),
                field("seed"),
                interdreamer_core::hash::fnv1a64(index.iter().copied())
            )
        }
        _ => name,
    }
}

/// Runs the job, printing progress, and returns the model card it wrote.
pub fn run(job: &WorldJob) -> anyhow::Result<ModelCard> {
    let shape = job.samples.shape;
    if job.fit.history != shape.history || job.fit.future != shape.future {
        anyhow::bail!("fit config and sample shape disagree");
    }
    let body = load_body(&job.assets)?;
    let objects = object_cache(&job.assets);
    let t0 = Instant::now();
    let train = build_samples(
        &job.data,
        "train",
        &body,
        &objects,
        &job.samples,
        job.threads,
        job.limit,
    )?;
    let mut val_cfg = job.samples;
    val_cfg.history_offset_m = 0.0;
    val_cfg.history_noise_m = 0.0;
    let val = build_samples(
        &job.data,
        "val",
        &body,
        &objects,
        &val_cfg,
        job.threads,
        job.limit,
    )?;
    eprintln!(
        "world-model {}: {} train and {} val samples in {:.1} s",
        job.samples.variant.model_stem(shape),
        train.len(),
        val.len(),
        t0.elapsed().as_secs_f64()
    );
    if train.is_empty() {
        anyhow::bail!("no training samples under {}", job.data.display());
    }
    let rollouts = if job.select_sequences > 0 {
        let r = RolloutSet::val(
            &job.data,
            &body,
            &objects,
            job.samples.variant,
            shape,
            job.select_sequences,
        )?;
        eprintln!(
            "world-model: checkpoints chosen by {} rollouts of {} frames over {} val sequences",
            r.windows(),
            SELECT_FRAMES,
            r.sequences()
        );
        Some(r)
    } else {
        None
    };
    let own = if job.rollout_sequences > 0 && shape.history >= 2 {
        let r = RolloutSet::train(
            &job.data,
            &body,
            &objects,
            &job.samples,
            job.rollout_sequences,
        )?;
        eprintln!(
            "world-model: from epoch {} on, also {} steps after own rollouts of 1 to {} steps from {} train sequences",
            job.rollout_from_epoch,
            r.windows(),
            MAX_OWN_STEPS,
            r.sequences()
        );
        Some(r)
    } else {
        None
    };
    let mut score = rollouts
        .as_ref()
        .map(|r| |model: &WorldModelNet| r.mean_trans_err_mm(model));
    let mut draw = own.as_ref().map(|r| {
        |model: &WorldModelNet, epoch: usize| {
            let t = Instant::now();
            let out = r.own_rollout_samples(model)?;
            eprintln!(
                "epoch {epoch:3}: drew {} own-rollout samples in {:.0} s",
                out.len(),
                t.elapsed().as_secs_f64()
            );
            Ok(out)
        }
    });
    let hooks = FitHooks {
        select: score.as_mut().map(|f| f as _),
        redraw: draw
            .as_mut()
            .map(|f| (job.rollout_from_epoch, ROLLOUT_REDRAW_EPOCHS, f as _)),
    };
    let t1 = Instant::now();
    let result = fit_with(&train, &val, &job.fit, hooks, &mut |e| {
        let rollout = e
            .selection
            .map(|mm| format!(", val rollout {mm:.1} mm"))
            .unwrap_or_default();
        eprintln!(
            "epoch {:3}: train {:.5} val {:.5}{rollout} (lr {:.1e}, {} steps, {:.1} ms/step, {:.0} s)",
            e.epoch, e.train_mse, e.val_mse, e.learning_rate, e.steps, e.step_ms, e.elapsed_s
        );
    })?;
    let train_seconds = t1.elapsed().as_secs_f64();
    let onnx = export_onnx(&result.model, shape.history, shape.future)?;
    std::fs::create_dir_all(&job.out)?;
    let name = output_name(job.samples.variant, shape, job.fit.seed, job.seed_suffix);
    std::fs::write(job.out.join(format!("{name}.onnx")), &onnx)?;
    save_weights(&result.model, &job.out.join(format!("{name}.mpk")))?;
    let step_ms = if result.epochs.is_empty() {
        0.0
    } else {
        result.epochs.iter().map(|e| e.step_ms).sum::<f64>() / result.epochs.len() as f64
    };
    let card = ModelCard {
        name: name.clone(),
        variant: job.samples.variant.id().to_string(),
        shape,
        object_features: shape.object_features(),
        vertex_features: shape.vertex_features(),
        outputs: shape.outputs(),
        output_frame: interdreamer_core::world::OUTPUT_FRAME.to_string(),
        contact_selection: interdreamer_core::world::CONTACT_SELECTION.to_string(),
        contact_radius_m: interdreamer_core::world::CONTACT_RADIUS,
        data: describe_dataset(&job.data),
        train_samples: train.len(),
        val_samples: val.len(),
        stride: job.samples.stride,
        history_offset_m: job.samples.history_offset_m,
        history_noise_m: job.samples.history_noise_m,
        seed: job.fit.seed,
        learning_rate: job.fit.learning_rate,
        schedule: job.fit.schedule,
        patience: job.fit.patience,
        batch_size: job.fit.batch_size,
        epochs: result.epochs.len(),
        best_epoch: result.best_epoch,
        best_val_mse: result.best_val_mse,
        selection: if rollouts.is_some() {
            "val_rollout"
        } else {
            "val_mse"
        }
        .to_string(),
        select_sequences: rollouts.as_ref().map_or(0, RolloutSet::sequences),
        rollout_sequences: own.as_ref().map_or(0, RolloutSet::sequences),
        rollout_from_epoch: job.rollout_from_epoch,
        best_val_rollout_mm: result
            .epochs
            .get(result.best_epoch)
            .and_then(|e| e.selection),
        stop: match result.stop {
            StopReason::Epochs => "epochs",
            StopReason::EarlyStop => "early_stop",
            StopReason::TimeLimit => "time_limit",
        }
        .to_string(),
        train_seconds,
        step_ms,
        onnx_bytes: onnx.len(),
        loss_curve: result
            .epochs
            .iter()
            .map(|e| CurvePoint {
                epoch: e.epoch,
                train_mse: e.train_mse,
                val_mse: e.val_mse,
                val_rollout_mm: e.selection,
                learning_rate: e.learning_rate,
            })
            .collect(),
    };
    let path = job.out.join(format!("{name}.json"));
    std::fs::write(&path, serde_json::to_string_pretty(&card)?)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(card)
}

/// A network in training as a rollout step.
struct NetStep<'a> {
    model: &'a WorldModelNet,
    shape: ModelShape,
}

impl StepPredictor for NetStep<'_> {
    fn shape(&self) -> ModelShape {
        self.shape
    }

    fn predict(&self, input: &StepInput) -> Result<Vec<f32>, RolloutError> {
        predict(self.model, &input.object, &input.vertices, input.n)
            .map_err(|e| RolloutError::Inference(e.to_string()))
    }
}

/// One sequence of a [`RolloutSet`].
struct RolloutSequence {
    object: Arc<ObjectModel>,
    points: ActionPoints,
    world_from_object: Vec<RigidTransform>,
    starts: Vec<usize>,
}

/// Sequences and window starts that a network in training is rolled out on:
/// - [`RolloutSet::val`] and [`RolloutSet::mean_trans_err_mm`]: the checkpoint selection of [`run`],
///   1 s rollouts from 4 true past frames on val sequences, scored as `interdreamer eval
///   world-model` scores the test split (mean translation error of the object's centroid over
///   the window, then over windows), so that the kept weights are the ones that hold up when fed their
///   own predictions, which a one-step MSE does not measure;
/// - [`RolloutSet::train`] and [`RolloutSet::own_rollout_samples`]: training steps after the
///   model's own rollout (DAgger-style), so that it learns to recover from its own errors rather
///   than from noise.
pub struct RolloutSet {
    sequences: Vec<RolloutSequence>,
    shape: ModelShape,
}

impl RolloutSet {
    /// The first `count` val sequences of `data` (id order) with their evaluation windows
    /// (`world::eval::window_starts`, [`SELECT_FRAMES`] long).
    pub fn val(
        data: &Path,
        body: &BodyModel,
        objects: &(dyn Fn(&str) -> anyhow::Result<Arc<ObjectModel>> + Sync),
        variant: ActionVariant,
        shape: ModelShape,
        count: usize,
    ) -> anyhow::Result<Self> {
        let set = Self::load(
            data,
            "val",
            body,
            objects,
            variant,
            shape,
            count,
            |seq, _| window_starts(seq, shape.history, SELECT_FRAMES),
        )?;
        if set.sequences.is_empty() {
            anyhow::bail!(
                "no val sequence with a rollout window under {}",
                data.display()
            );
        }
        Ok(set)
    }

    /// The first `count` train sequences of `data` (id order), with a window start every
    /// `cfg.stride` frames that leaves room for one own step and a full future.
    pub fn train(
        data: &Path,
        body: &BodyModel,
        objects: &(dyn Fn(&str) -> anyhow::Result<Arc<ObjectModel>> + Sync),
        cfg: &SampleConfig,
        count: usize,
    ) -> anyhow::Result<Self> {
        let shape = cfg.shape;
        Self::load(
            data,
            "train",
            body,
            objects,
            cfg.variant,
            shape,
            count,
            |_, frames| {
                (shape.history - 1..frames)
                    .step_by(cfg.stride.max(1))
                    .filter(|t0| t0 + STEP_FRAMES + shape.future < frames)
                    .collect()
            },
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn load(
        data: &Path,
        split: &str,
        body: &BodyModel,
        objects: &(dyn Fn(&str) -> anyhow::Result<Arc<ObjectModel>> + Sync),
        variant: ActionVariant,
        shape: ModelShape,
        count: usize,
        starts: impl Fn(&HoiSequence, usize) -> Vec<usize>,
    ) -> anyhow::Result<Self> {
        let mut sequences = Vec::new();
        for dir in sequence_dirs(data, split)?.into_iter().take(count) {
            let seq = HoiSequence::read_dir(&dir)?;
            let frames = seq.poses.len().min(seq.world_from_object.len());
            let starts = starts(&seq, frames);
            if starts.is_empty() {
                continue;
            }
            sequences.push(RolloutSequence {
                object: objects(&seq.info.category)?,
                points: ActionPoints::new(variant, body, &seq.poses[..frames])?,
                world_from_object: seq.world_from_object[..frames].to_vec(),
                starts,
            });
        }
        Ok(Self { sequences, shape })
    }

    /// Number of sequences with at least one window.
    pub fn sequences(&self) -> usize {
        self.sequences.len()
    }

    /// Number of window starts.
    pub fn windows(&self) -> usize {
        self.sequences.iter().map(|s| s.starts.len()).sum()
    }

    /// `model`'s rollout of `frames` frames from the true past at `t0`, with that past.
    fn roll(
        &self,
        model: &WorldModelNet,
        seq: &RolloutSequence,
        t0: usize,
        frames: usize,
    ) -> Result<(Vec<RigidTransform>, Vec<RigidTransform>), WorldModelError> {
        let h = self.shape.history;
        let known = seq
            .world_from_object
            .get(t0 + 1 - h..=t0)
            .ok_or_else(|| WorldModelError::Rollout(format!("no past at frame {t0}")))?;
        let step = NetStep {
            model,
            shape: self.shape,
        };
        let predicted = rollout(None, &step, &seq.object, &seq.points, known, t0, frames)
            .map_err(|e| WorldModelError::Rollout(e.to_string()))?;
        Ok((known.to_vec(), predicted))
    }

    /// Mean translation error of `model`'s [`SELECT_FRAMES`]-frame rollouts, mm.
    pub fn mean_trans_err_mm(&self, model: &WorldModelNet) -> Result<f32, WorldModelError> {
        let mut total = 0.0f64;
        let mut windows = 0usize;
        for seq in &self.sequences {
            let centroid = centroid_in_object(&seq.object);
            for &t0 in &seq.starts {
                let (_, predicted) = self.roll(model, seq, t0, SELECT_FRAMES)?;
                let errors: Vec<f32> = predicted
                    .iter()
                    .zip(seq.world_from_object.iter().skip(t0 + 1))
                    .map(|(p, truth)| translation_error(p, truth, centroid))
                    .collect();
                if errors.is_empty() {
                    continue;
                }
                total += f64::from(errors.iter().sum::<f32>()) / errors.len() as f64;
                windows += 1;
            }
        }
        Ok((1000.0 * total / windows.max(1) as f64) as f32)
    }

    /// Steps after `model`'s own rollouts: from each window start `t0` the model rolls the
    /// object out for 1 to [`MAX_OWN_STEPS`] steps from the true past (the count cycles with the
    /// window), and the step after that, whose past now ends with predicted poses, gets the true
    /// future as its target, unless the rollout drifted more than [`MAX_OWN_DRIFT_M`].
    pub fn own_rollout_samples(
        &self,
        model: &WorldModelNet,
    ) -> Result<Vec<WorldSample>, WorldModelError> {
        let (h, f) = (self.shape.history, self.shape.future);
        let mut out = Vec::new();
        let mut cycle = 0usize;
        for seq in &self.sequences {
            let frames = seq.world_from_object.len();
            for &t0 in &seq.starts {
                cycle += 1;
                let steps = 1 + cycle % MAX_OWN_STEPS;
                let own = (steps * STEP_FRAMES).min(frames.saturating_sub(t0 + 1 + f));
                if own == 0 {
                    continue;
                }
                let (mut past, predicted) = self.roll(model, seq, t0, own)?;
                let Some(last) = predicted.last() else {
                    continue;
                };
                let t = t0 + predicted.len();
                let (Some(truth_now), Some(future)) = (
                    seq.world_from_object.get(t),
                    seq.world_from_object.get(t + 1..=t + f),
                ) else {
                    continue;
                };
                if truth_now.translation.distance(last.translation) > MAX_OWN_DRIFT_M {
                    continue;
                }
                past.extend_from_slice(&predicted);
                let past = &past[past.len() - h..];
                out.push(
                    step_sample(self.shape, &seq.object, &seq.points, past, t, future)
                        .map_err(|e| WorldModelError::Rollout(e.to_string()))?,
                );
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::{ActionVariant, ModelShape, describe_dataset, output_name};

    #[test]
    fn further_seeds_are_named_by_their_seed() {
        let (v, shape) = (ActionVariant::Markers, ModelShape::ROLLOUT);
        assert_eq!(output_name(v, shape, 2, false), "world_markers_h4f12");
        assert_eq!(output_name(v, shape, 2, true), "world_markers_h4f12_seed2");
        assert_eq!(
            output_name(ActionVariant::ContactVertices, ModelShape::INITIAL, 0, true),
            "world_contact_vertices_h1f15_seed0"
        );
    }

    #[test]
    fn a_model_card_names_the_generated_set_not_the_machines_path() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("data7");
        std::fs::create_dir(&data).unwrap();
        assert_eq!(describe_dataset(&data), "data7");
        std::fs::write(
            data.join("stats.json"),
            r#"{"format":"interdreamer-hoi-v1","seed":3,"sequences":12}"#,
        )
        .unwrap();
        std::fs::write(data.join("index.jsonl"), "{\"id\":\"000000\"}\n").unwrap();
        let described = describe_dataset(&data);
        assert!(
            described.starts_with(
                "interdreamer-hoi-v1: interdreamer-train gen --sequences 12 --seed 3; index.jsonl fnv1a64 "
            ),
            "{described}"
        );
        assert!(!described.contains(&dir.path().display().to_string()));
        // Another index, another fingerprint.
        std::fs::write(data.join("index.jsonl"), "{\"id\":\"000001\"}\n").unwrap();
        assert_ne!(describe_dataset(&data), described);
    }
}
