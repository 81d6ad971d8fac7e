//! Training of the world model on plain `f32` buffers: padded, masked mini-batches, MSE loss over
//! all `9F` outputs, Adam, early stopping on a validation split, and batch-1 inference.
//!
//! Runs on burn's `NdArray` CPU backend. A fixed seed gives the same model (the time limit, when
//! it fires, is the one thing that depends on the clock).

use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};
use interdreamer_core::rng::Rng;

use super::network::{WorldModelDims, WorldModelNet};
use super::{WorldModelError, cpu_device};

/// One training example in the tensor contract of [`super`] (already normalised).
#[derive(Debug, Clone, PartialEq)]
pub struct WorldSample {
    /// `[G]` with `G = 9*H + 7`: object past states, object size, floor plane.
    pub object: Vec<f32>,
    /// `[n, D]` row-major with `D = 3*(H+F) + 9`: one feature row per vertex.
    pub vertices: Vec<f32>,
    /// Number of vertex rows in `vertices` (0 is allowed).
    pub n: usize,
    /// `[9F]`: the future object poses (per frame: 6D rotation then translation).
    pub target: Vec<f32>,
}

/// Training settings of [`fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitConfig {
    /// `H`: past object states per sample.
    pub history: usize,
    /// `F`: future object poses per sample.
    pub future: usize,
    /// Maximum number of passes over the training set.
    pub epochs: usize,
    /// Samples per Adam step (the last batch of an epoch may be smaller).
    pub batch_size: usize,
    /// Adam learning rate at the start; [`FitConfig::schedule`] says how it falls (never below
    /// 1% of this), so that the late epochs refine rather than wander.
    pub learning_rate: f64,
    /// How the learning rate falls and what early stopping watches.
    pub schedule: LrSchedule,
    /// Seeds the initial weights, the shuffling and the vertex subsampling (burn's own RNG is
    /// not used).
    pub seed: u64,
    /// Stop after this many consecutive epochs without improvement (0: never stop early): of the
    /// validation MSE under [`LrSchedule::HalveOnPlateau`], of the kept checkpoint's score under
    /// [`LrSchedule::Cosine`].
    pub patience: usize,
    /// Each sample keeps at most this many vertices, a seeded random subset, redrawn every epoch
    /// for training and fixed for validation. Must be at least 1.
    pub max_vertices: usize,
    /// Stop (after finishing the current step and evaluating) once this many seconds have passed.
    pub time_limit_s: Option<f64>,
}

/// How [`fit`] sets each epoch's learning rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LrSchedule {
    /// Halve after every epoch that does not lower the validation MSE; early stopping counts
    /// epochs since its lowest value. The rate then depends on the noise of that MSE: a variant
    /// whose val MSE wobbles early is cut to a few percent within a few epochs.
    HalveOnPlateau,
    /// Half a cosine from the start rate at epoch 0 to 1% of it at the last epoch, the same for
    /// every run of the same length; early stopping counts epochs since the kept checkpoint's
    /// score (the selection hook's when given, else the val MSE) last improved.
    #[default]
    Cosine,
}

impl LrSchedule {
    /// The identifier used on the command line and in model cards.
    pub fn id(self) -> &'static str {
        match self {
            Self::HalveOnPlateau => "halve_on_plateau",
            Self::Cosine => "cosine",
        }
    }

    /// Parses [`LrSchedule::id`].
    pub fn from_id(id: &str) -> Option<Self> {
        [Self::HalveOnPlateau, Self::Cosine]
            .into_iter()
            .find(|s| s.id() == id)
    }
}

/// The learning rate of `epoch` (0-based) of `epochs` under the cosine schedule: `start` at
/// epoch 0, `start / 100` at the last.
pub fn cosine_learning_rate(start: f64, epoch: usize, epochs: usize) -> f64 {
    let floor = start * LR_FLOOR;
    let t = if epochs > 1 {
        epoch.min(epochs - 1) as f64 / (epochs - 1) as f64
    } else {
        0.0
    };
    floor + 0.5 * (start - floor) * (1.0 + (std::f64::consts::PI * t).cos())
}

/// The lowest learning rate of either schedule, as a fraction of the start.
const LR_FLOOR: f64 = 0.01;

/// What one epoch did, passed to the `log` callback of [`fit`] and kept in [`FitResult::epochs`].
#[derive(Debug, Clone, PartialEq)]
pub struct EpochLog {
    /// 0-based epoch index.
    pub epoch: usize,
    /// Mean training MSE over the epoch's steps (weights changing during the epoch).
    pub train_mse: f32,
    /// Validation MSE at the end of the epoch (the training split's when there is no validation
    /// split).
    pub val_mse: f32,
    /// Adam steps taken in this epoch.
    pub steps: usize,
    /// Mean wall time of one step (batch build, forward, backward and Adam), in milliseconds.
    pub step_ms: f64,
    /// Seconds since `fit` started, at the end of this epoch.
    pub elapsed_s: f64,
    /// The learning rate this epoch ran with.
    pub learning_rate: f64,
    /// The selection score of the epoch's weights ([`fit_with`]), when one was given: lower
    /// is better.
    pub selection: Option<f32>,
}

/// Scores a model in inference form for checkpoint selection (lower is better), for example its
/// rollout error on validation sequences.
pub type Selection<'a> = &'a mut dyn FnMut(&WorldModelNet) -> Result<f32, WorldModelError>;

/// Training samples drawn from the model being trained (in inference form), for example steps
/// whose past is the model's own rollout: the second argument is the epoch about to run.
pub type Redraw<'a> =
    &'a mut dyn FnMut(&WorldModelNet, usize) -> Result<Vec<WorldSample>, WorldModelError>;

/// Optional hooks of [`fit_with`].
#[derive(Default)]
pub struct FitHooks<'a> {
    /// Keep the epoch whose weights score lowest under this, not the one with the lowest val MSE.
    pub select: Option<Selection<'a>>,
    /// From epoch `from_epoch` on, every `every` epochs, replace the extra training samples with
    /// what `draw` returns for the current weights (they join the fixed training set).
    pub redraw: Option<(usize, usize, Redraw<'a>)>,
}

/// Why [`fit`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// All `epochs` ran.
    Epochs,
    /// `patience` epochs passed without a lower validation MSE.
    EarlyStop,
    /// `time_limit_s` was reached.
    TimeLimit,
}

/// The outcome of [`fit`] and [`fit_with`].
#[derive(Debug, Clone)]
pub struct FitResult {
    /// The weights of the epoch with the lowest validation MSE (or selection score, see
    /// [`fit_with`]), in inference form (`valid()`).
    pub model: WorldModelNet,
    /// One entry per epoch run: the loss curve.
    pub epochs: Vec<EpochLog>,
    /// 0-based epoch whose weights are in `model`.
    pub best_epoch: usize,
    /// Validation MSE of `model`.
    pub best_val_mse: f32,
    /// Why training ended.
    pub stop: StopReason,
}

/// A padded batch in flat row-major buffers.
struct Batch {
    /// `[B, G]`
    object: Vec<f32>,
    /// `[B, nmax, D]`, zero rows for padding.
    vertices: Vec<f32>,
    /// `[B, nmax]`, 1 real, 0 padding.
    mask: Vec<f32>,
    /// `[B, 9F]`
    target: Vec<f32>,
    size: usize,
    nmax: usize,
}

/// Checks every sample against the contract of `dims`.
fn check_samples(
    samples: &[WorldSample],
    dims: WorldModelDims,
    split: &str,
) -> Result<(), WorldModelError> {
    for (index, sample) in samples.iter().enumerate() {
        check_buffers(dims, &sample.object, &sample.vertices, sample.n)
            .map_err(|e| WorldModelError::Shape(format!("{split} sample {index}: {e}")))?;
        if sample.target.len() != dims.output_width() {
            return Err(WorldModelError::Shape(format!(
                "{split} sample {index}: target has {} values, expected 9F = {}",
                sample.target.len(),
                dims.output_width()
            )));
        }
        if sample.target.iter().any(|v| !v.is_finite()) {
            return Err(WorldModelError::Shape(format!(
                "{split} sample {index}: target is not finite"
            )));
        }
    }
    Ok(())
}

/// Checks the input buffers of one sample; the message names the first mismatch.
fn check_buffers(
    dims: WorldModelDims,
    object: &[f32],
    vertices: &[f32],
    n: usize,
) -> Result<(), String> {
    if object.len() != dims.object_width() {
        return Err(format!(
            "object has {} values, expected G = 9H+7 = {}",
            object.len(),
            dims.object_width()
        ));
    }
    let expected = n.checked_mul(dims.vertex_width());
    if expected != Some(vertices.len()) {
        return Err(format!(
            "vertices has {} values, expected n*D = {n}*{}",
            vertices.len(),
            dims.vertex_width()
        ));
    }
    if object.iter().chain(vertices).any(|v| !v.is_finite()) {
        return Err("input is not finite".into());
    }
    Ok(())
}

/// Indices of the vertices a sample keeps: all when `n <= max`, else a random `max`-subset in
/// ascending order.
fn keep_indices(n: usize, max: usize, rng: &mut Rng) -> Vec<usize> {
    let mut all: Vec<usize> = (0..n).collect();
    if n <= max {
        return all;
    }
    for i in 0..max {
        let j = i + rng.below(n - i);
        all.swap(i, j);
    }
    all.truncate(max);
    all.sort_unstable();
    all
}

/// Packs `samples` into one padded batch, subsampling each to at most `max_vertices`.
fn build_batch(
    samples: &[&WorldSample],
    dims: WorldModelDims,
    max_vertices: usize,
    rng: &mut Rng,
) -> Batch {
    let d = dims.vertex_width();
    let kept: Vec<Vec<usize>> = samples
        .iter()
        .map(|s| keep_indices(s.n, max_vertices, rng))
        .collect();
    let nmax = kept.iter().map(Vec::len).max().unwrap_or(0);
    let size = samples.len();
    let mut batch = Batch {
        object: Vec::with_capacity(size * dims.object_width()),
        vertices: vec![0.0; size * nmax * d],
        mask: vec![0.0; size * nmax],
        target: Vec::with_capacity(size * dims.output_width()),
        size,
        nmax,
    };
    for (b, (sample, keep)) in samples.iter().zip(&kept).enumerate() {
        batch.object.extend_from_slice(&sample.object);
        batch.target.extend_from_slice(&sample.target);
        for (slot, &vertex) in keep.iter().enumerate() {
            let row = (b * nmax + slot) * d;
            let src = sample.vertices.get(vertex * d..(vertex + 1) * d);
            if let (Some(dst), Some(src)) = (batch.vertices.get_mut(row..row + d), src) {
                dst.copy_from_slice(src);
            }
            if let Some(m) = batch.mask.get_mut(b * nmax + slot) {
                *m = 1.0;
            }
        }
    }
    batch
}

/// The batch's forward pass and MSE loss `[1]` on `device`.
fn batch_loss(
    model: &WorldModelNet,
    batch: &Batch,
    dims: WorldModelDims,
    device: &Device,
) -> Tensor<1> {
    let object = Tensor::<2>::from_data(
        TensorData::new(batch.object.clone(), [batch.size, dims.object_width()]),
        device,
    );
    let (vertices, mask) = if batch.nmax == 0 {
        (None, None)
    } else {
        let vertices = Tensor::<3>::from_data(
            TensorData::new(
                batch.vertices.clone(),
                [batch.size, batch.nmax, dims.vertex_width()],
            ),
            device,
        );
        let mask = Tensor::<2>::from_data(
            TensorData::new(batch.mask.clone(), [batch.size, batch.nmax]),
            device,
        );
        (Some(vertices), Some(mask))
    };
    let target = Tensor::<2>::from_data(
        TensorData::new(batch.target.clone(), [batch.size, dims.output_width()]),
        device,
    );
    let diff = model.forward(object, vertices, mask) - target;
    (diff.clone() * diff).mean()
}

/// Reads a one-element tensor back as `f32`.
fn scalar(tensor: Tensor<1>) -> Result<f32, WorldModelError> {
    let data = tensor.into_data();
    data.as_slice::<f32>()
        .ok()
        .and_then(|values| values.first().copied())
        .ok_or_else(|| WorldModelError::Readback(format!("expected one f32, got {data:?}")))
}

/// Mean MSE of `model` (inference form) over `samples`, in batches of `batch_size`; the vertex
/// subsets are drawn from a generator seeded with `seed`, so the same call gives the same value.
fn evaluate(
    model: &WorldModelNet,
    samples: &[WorldSample],
    cfg: &FitConfig,
    dims: WorldModelDims,
    seed: u64,
) -> Result<f32, WorldModelError> {
    let device = model.device();
    let mut rng = Rng::new(seed);
    let mut total = 0.0f64;
    // Batches of similar vertex counts pad less; the mean does not depend on the order.
    let mut sorted: Vec<&WorldSample> = samples.iter().collect();
    sorted.sort_by_key(|s| s.n);
    for chunk in sorted.chunks(cfg.batch_size) {
        let refs: Vec<&WorldSample> = chunk.to_vec();
        let batch = build_batch(&refs, dims, cfg.max_vertices, &mut rng);
        let loss = scalar(batch_loss(model, &batch, dims, &device))?;
        total += f64::from(loss) * chunk.len() as f64;
    }
    Ok((total / samples.len().max(1) as f64) as f32)
}

/// How many batches are sorted by vertex count together (see [`fit`]).
const BUCKET_BATCHES: usize = 32;

/// Trains a world model with Adam on `train`, selecting the epoch with the lowest MSE on `val`
/// (on `train` itself when `val` is empty), and calls `log` after every epoch.
///
/// Samples follow [`WorldSample`]'s shapes for `cfg.history`/`cfg.future`; a mismatch is an
/// error before any training. Returns the best model in inference form and the loss curve.
pub fn fit(
    train: &[WorldSample],
    val: &[WorldSample],
    cfg: &FitConfig,
    log: &mut dyn FnMut(&EpochLog),
) -> Result<FitResult, WorldModelError> {
    fit_with(train, val, cfg, FitHooks::default(), log)
}

/// [`fit`] with [`FitHooks`]:
/// - `select`: keep the epoch whose weights score lowest under it instead of the one with the
///   lowest validation MSE. Under [`LrSchedule::HalveOnPlateau`] the one-step validation MSE
///   still drives the halving and early stopping; under [`LrSchedule::Cosine`] `patience`
///   counts from the best score;
/// - `redraw`: train on extra samples drawn from the model itself (checked like `train`).
///
/// With no hooks this is [`fit`].
pub fn fit_with(
    train: &[WorldSample],
    val: &[WorldSample],
    cfg: &FitConfig,
    hooks: FitHooks<'_>,
    log: &mut dyn FnMut(&EpochLog),
) -> Result<FitResult, WorldModelError> {
    let FitHooks {
        mut select,
        mut redraw,
    } = hooks;
    let dims = WorldModelDims::new(cfg.history, cfg.future)?;
    if train.is_empty() {
        return Err(WorldModelError::NoTrainingData);
    }
    if cfg.batch_size == 0 || cfg.max_vertices == 0 || cfg.epochs == 0 {
        return Err(WorldModelError::Config(format!(
            "batch_size ({}), max_vertices ({}) and epochs ({}) must be at least 1",
            cfg.batch_size, cfg.max_vertices, cfg.epochs
        )));
    }
    if !(cfg.learning_rate.is_finite() && cfg.learning_rate > 0.0) {
        return Err(WorldModelError::Config(format!(
            "learning_rate must be positive, got {}",
            cfg.learning_rate
        )));
    }
    check_samples(train, dims, "train")?;
    check_samples(val, dims, "val")?;
    let selection = if val.is_empty() { train } else { val };

    let start = Instant::now();
    let device = cpu_device().autodiff();
    let mut model = WorldModelNet::new(dims, &device, cfg.seed);
    let mut optim = AdamConfig::new().init();
    let root = Rng::new(cfg.seed);
    let mut shuffle_rng = root.fork("world-model-shuffle");
    let mut subsample_rng = root.fork("world-model-subsample");
    let val_seed = root.fork("world-model-val").next_u64();

    let mut extra: Vec<WorldSample> = Vec::new();
    fn sample<'s>(
        train: &'s [WorldSample],
        extra: &'s [WorldSample],
        i: usize,
    ) -> Option<&'s WorldSample> {
        match i.checked_sub(train.len()) {
            None => train.get(i),
            Some(j) => extra.get(j),
        }
    }
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut epochs = Vec::new();
    // The kept weights, their epoch, val MSE and selection score (the val MSE without `select`).
    let mut best: Option<(WorldModelNet, usize, f32, f32)> = None;
    let mut best_mse: Option<(usize, f32)> = None;
    let mut stop = StopReason::Epochs;
    let mut learning_rate = cfg.learning_rate;
    for epoch in 0..cfg.epochs {
        if cfg.schedule == LrSchedule::Cosine {
            learning_rate = cosine_learning_rate(cfg.learning_rate, epoch, cfg.epochs);
        }
        if let Some((from, every, draw)) = redraw.as_mut()
            && epoch >= *from
            && (epoch - *from) % (*every).max(1) == 0
        {
            extra = draw(&model.valid(), epoch)?;
            check_samples(&extra, dims, "redrawn")?;
            order = (0..train.len() + extra.len()).collect();
        }
        for i in (1..order.len()).rev() {
            order.swap(i, shuffle_rng.below(i + 1));
        }
        let epoch_start = Instant::now();
        let mut loss_sum = 0.0f64;
        let mut steps = 0usize;
        let mut timed_out = false;
        // Bucketing: within each run of BUCKET_BATCHES shuffled batches, samples are sorted by
        // vertex count so that a batch pads little; then the batches are shuffled.
        let mut batches: Vec<Vec<usize>> = Vec::new();
        for group in order.chunks(cfg.batch_size * BUCKET_BATCHES) {
            let mut group = group.to_vec();
            group.sort_by_key(|&i| sample(train, &extra, i).map_or(0, |s| s.n));
            batches.extend(group.chunks(cfg.batch_size).map(<[usize]>::to_vec));
        }
        for i in (1..batches.len()).rev() {
            batches.swap(i, shuffle_rng.below(i + 1));
        }
        for chunk in &batches {
            let samples: Vec<&WorldSample> = chunk
                .iter()
                .filter_map(|&i| sample(train, &extra, i))
                .collect();
            let batch = build_batch(&samples, dims, cfg.max_vertices, &mut subsample_rng);
            let loss = batch_loss(&model, &batch, dims, &device);
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            let value = scalar(loss)?;
            if !value.is_finite() {
                return Err(WorldModelError::Diverged { epoch, loss: value });
            }
            model = optim.step(learning_rate, model, grads);
            loss_sum += f64::from(value);
            steps += 1;
            if cfg
                .time_limit_s
                .is_some_and(|limit| start.elapsed().as_secs_f64() >= limit)
            {
                timed_out = true;
                break;
            }
        }
        let step_ms = epoch_start.elapsed().as_secs_f64() * 1000.0 / steps.max(1) as f64;
        let inference = model.valid();
        let val_mse = evaluate(&inference, selection, cfg, dims, val_seed)?;
        let score = match select.as_mut() {
            Some(select) => Some(select(&inference)?),
            None => None,
        };
        let entry = EpochLog {
            epoch,
            train_mse: (loss_sum / steps.max(1) as f64) as f32,
            val_mse,
            steps,
            step_ms,
            elapsed_s: start.elapsed().as_secs_f64(),
            learning_rate,
            selection: score,
        };
        log(&entry);
        epochs.push(entry);
        let key = score.unwrap_or(val_mse);
        if best.as_ref().is_none_or(|(_, _, _, k)| key < *k) {
            best = Some((inference, epoch, val_mse, key));
        }
        if best_mse.is_none_or(|(_, mse)| val_mse < mse) {
            best_mse = Some((epoch, val_mse));
        } else if cfg.schedule == LrSchedule::HalveOnPlateau {
            learning_rate = (learning_rate * 0.5).max(cfg.learning_rate * LR_FLOOR);
        }
        if timed_out {
            stop = StopReason::TimeLimit;
            break;
        }
        let since_best = match cfg.schedule {
            LrSchedule::HalveOnPlateau => best_mse.map_or(0, |(e, _)| epoch - e),
            LrSchedule::Cosine => best.as_ref().map_or(0, |(_, e, _, _)| epoch - e),
        };
        if cfg.patience > 0 && since_best >= cfg.patience {
            stop = StopReason::EarlyStop;
            break;
        }
    }
    let (model, best_epoch, best_val_mse, _) = best.ok_or(WorldModelError::NoTrainingData)?;
    Ok(FitResult {
        model,
        epochs,
        best_epoch,
        best_val_mse,
        stop,
    })
}

/// Batch-1 inference with burn: `object [G]`, `vertices [n, D]` (row-major) → `future [9F]`.
///
/// The same computation as the exported ONNX graph. Buffers are checked against the model's
/// [`WorldModelNet::dims`]. Runs on the model's device (use a `valid()` model).
pub fn predict(
    model: &WorldModelNet,
    object: &[f32],
    vertices: &[f32],
    n: usize,
) -> Result<Vec<f32>, WorldModelError> {
    let dims = model.dims();
    check_buffers(dims, object, vertices, n).map_err(WorldModelError::Shape)?;
    let device = model.device();
    let object = Tensor::<2>::from_data(
        TensorData::new(object.to_vec(), [1, dims.object_width()]),
        &device,
    );
    let vertices = (n > 0).then(|| {
        Tensor::<3>::from_data(
            TensorData::new(vertices.to_vec(), [1, n, dims.vertex_width()]),
            &device,
        )
    });
    let out = model.forward(object, vertices, None).into_data();
    out.as_slice::<f32>()
        .map(<[f32]>::to_vec)
        .map_err(|e| WorldModelError::Readback(format!("{e:?}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keep_indices_is_a_sorted_subset_of_the_requested_size() {
        let mut rng = Rng::new(3);
        let kept = keep_indices(100, 10, &mut rng);
        assert_eq!(kept.len(), 10);
        assert!(kept.windows(2).all(|w| w[0] < w[1]));
        assert!(kept.iter().all(|&i| i < 100));
        assert_eq!(keep_indices(5, 10, &mut rng), vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn samples_of_the_wrong_width_are_rejected() {
        let dims = WorldModelDims::new(1, 2).unwrap_or(WorldModelDims {
            history: 1,
            future: 2,
        });
        let good = WorldSample {
            object: vec![0.0; dims.object_width()],
            vertices: vec![0.0; 2 * dims.vertex_width()],
            n: 2,
            target: vec![0.0; dims.output_width()],
        };
        assert!(check_samples(std::slice::from_ref(&good), dims, "t").is_ok());
        let mut bad = good.clone();
        bad.n = 3;
        assert!(check_samples(&[bad], dims, "t").is_err());
        let mut bad = good;
        bad.target.pop();
        assert!(check_samples(&[bad], dims, "t").is_err());
    }
}
