//! `interdreamer-train world-model`: build samples from a dataset, train one variant of the
//! world model, and write its ONNX file, weights and model card.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::Context;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::world::{ActionVariant, ModelShape};
use serde::Serialize;

use crate::assets::{load_body, load_object};
use crate::world_data::{SampleConfig, build_samples};
use crate::world_model::{FitConfig, StopReason, export_onnx, fit, save_weights};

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
}

/// One point of the loss curve.
#[derive(Debug, Clone, Serialize)]
pub struct CurvePoint {
    /// 0-based epoch.
    pub epoch: usize,
    /// Mean training MSE.
    pub train_mse: f32,
    /// Validation MSE.
    pub val_mse: f32,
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
    /// Dataset folder as given, its train/val sample counts and the sampling settings.
    pub data: String,
    /// Training samples.
    pub train_samples: usize,
    /// Validation samples.
    pub val_samples: usize,
    /// Sampling stride (frames).
    pub stride: usize,
    /// History noise (metres).
    pub history_noise_m: f32,
    /// Seed of sampling and training.
    pub seed: u64,
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Batch size.
    pub batch_size: usize,
    /// Epochs run.
    pub epochs: usize,
    /// Epoch whose weights were kept.
    pub best_epoch: usize,
    /// Validation MSE of the kept weights.
    pub best_val_mse: f32,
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

/// The file stem of a variant's model.
pub fn model_name(variant: ActionVariant, shape: ModelShape) -> String {
    format!("world_{}_h{}f{}", variant.id(), shape.history, shape.future)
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
        let object = Arc::new(load_object(&assets, id)?);
        object.grid();
        cache
            .lock()
            .map_err(|_| anyhow::anyhow!("cache poisoned"))?
            .insert(id.to_string(), object.clone());
        Ok(object)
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
        model_name(job.samples.variant, shape),
        train.len(),
        val.len(),
        t0.elapsed().as_secs_f64()
    );
    if train.is_empty() {
        anyhow::bail!("no training samples under {}", job.data.display());
    }
    let t1 = Instant::now();
    let result = fit(&train, &val, &job.fit, &mut |e| {
        eprintln!(
            "epoch {:3}: train {:.5} val {:.5} (lr {:.1e}, {} steps, {:.1} ms/step, {:.0} s)",
            e.epoch, e.train_mse, e.val_mse, e.learning_rate, e.steps, e.step_ms, e.elapsed_s
        );
    })?;
    let train_seconds = t1.elapsed().as_secs_f64();
    let onnx = export_onnx(&result.model, shape.history, shape.future)?;
    std::fs::create_dir_all(&job.out)?;
    let name = model_name(job.samples.variant, shape);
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
        data: job.data.display().to_string(),
        train_samples: train.len(),
        val_samples: val.len(),
        stride: job.samples.stride,
        history_noise_m: job.samples.history_noise_m,
        seed: job.fit.seed,
        learning_rate: job.fit.learning_rate,
        batch_size: job.fit.batch_size,
        epochs: result.epochs.len(),
        best_epoch: result.best_epoch,
        best_val_mse: result.best_val_mse,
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
                learning_rate: e.learning_rate,
            })
            .collect(),
    };
    let path = job.out.join(format!("{name}.json"));
    std::fs::write(&path, serde_json::to_string_pretty(&card)?)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(card)
}
