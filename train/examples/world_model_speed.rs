//! Measures the world model's training step time on this CPU: one epoch of `fit` on synthetic
//! samples with N uniform in 0..=64, for batch sizes 32 and 64, then the export size.
//!
//! `cargo run --release -p interdreamer-train --example world_model_speed [SAMPLES]`

use std::time::Instant;

use interdreamer_core::rng::Rng;
use interdreamer_train::world_model::{
    FitConfig, LrSchedule, WorldModelDims, WorldSample, export_onnx, fit,
};

fn main() -> anyhow::Result<()> {
    let count: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(2048);
    for (history, future) in [(1, 15), (4, 12)] {
        let dims = WorldModelDims::new(history, future)?;
        let mut rng = Rng::new(1);
        let mut values =
            |len: usize| -> Vec<f32> { (0..len).map(|_| rng.range_f32(-1.0, 1.0)).collect() };
        let samples: Vec<WorldSample> = (0..count)
            .map(|i| {
                let n = (i * 7919) % 65;
                WorldSample {
                    object: values(dims.object_width()),
                    vertices: values(n * dims.vertex_width()),
                    n,
                    target: values(dims.output_width()),
                }
            })
            .collect();
        for batch_size in [32, 64] {
            let cfg = FitConfig {
                history,
                future,
                epochs: 1,
                batch_size,
                learning_rate: 1e-3,
                schedule: LrSchedule::Cosine,
                seed: 1,
                patience: 0,
                max_vertices: 64,
                time_limit_s: None,
            };
            let start = Instant::now();
            let result = fit(&samples, &samples[..256], &cfg, &mut |_| {})?;
            let epoch = &result.epochs[0];
            println!(
                "H={history} F={future} batch {batch_size}: {} steps, {:.1} ms/step \
                 ({:.0} samples/s), epoch with val {:.1} s",
                epoch.steps,
                epoch.step_ms,
                batch_size as f64 * 1000.0 / epoch.step_ms,
                start.elapsed().as_secs_f64()
            );
            if batch_size == 64 {
                let bytes = export_onnx(&result.model, history, future)?;
                println!("H={history} F={future}: ONNX {} bytes", bytes.len());
            }
        }
    }
    Ok(())
}
