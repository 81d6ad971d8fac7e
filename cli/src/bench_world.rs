//! `interdreamer bench world-step`: one world-model rollout step (the N = 64 network call) timed
//! natively on fixed inputs, with a fingerprint of its output. The browser runs the same step on
//! the same inputs (`frontend/src/web/bench.rs`, page `/?bench=world`); the e2e test
//! `tests/e2e/world_bench.test.mjs` compares the two fingerprints and reports the time ratio.
//!
//! Inputs and fingerprint: `interdreamer_core::world::bench`, shared with the browser.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use interdreamer_core::nn::OnnxModel;
use interdreamer_core::world::ModelShape;
use interdreamer_core::world::bench::{bench_inputs, output_fingerprint};

/// Arguments of `bench world-step`.
#[derive(clap::Args, Debug)]
pub struct WorldStepArgs {
    /// The rollout model (H = 4, F = 12) to time.
    #[arg(
        long,
        default_value = "static/assets/models/world_contact_vertices_h4f12.onnx"
    )]
    pub model: PathBuf,
    /// Contact vertices in the step.
    #[arg(long, default_value_t = 64)]
    pub n: usize,
    /// Untimed runs before timing.
    #[arg(long, default_value_t = 200)]
    pub warmup: usize,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 2000)]
    pub runs: usize,
    /// Print one JSON line instead of a sentence.
    #[arg(long)]
    pub json: bool,
}

/// The median of `samples` (sorted in place); NaN when empty.
fn median(samples: &mut [f64]) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples.get(samples.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Runs `bench world-step`.
pub fn world_step(args: WorldStepArgs) -> anyhow::Result<()> {
    let shape = ModelShape::ROLLOUT;
    let bytes = std::fs::read(&args.model)
        .with_context(|| format!("cannot read {}", args.model.display()))?;
    let t0 = Instant::now();
    let model = OnnxModel::from_bytes(&bytes, shape)
        .with_context(|| format!("{} does not load", args.model.display()))?;
    let load_ms = t0.elapsed().as_secs_f64() * 1e3;
    let (object, vertices) = bench_inputs(shape, args.n);
    let output = model.run(&object, &vertices, args.n)?;
    for _ in 0..args.warmup {
        std::hint::black_box(model.run(&object, &vertices, args.n)?);
    }
    let mut samples = Vec::with_capacity(args.runs);
    for _ in 0..args.runs {
        let t = Instant::now();
        std::hint::black_box(model.run(
            std::hint::black_box(&object),
            std::hint::black_box(&vertices),
            args.n,
        )?);
        samples.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let step_us = median(&mut samples);
    let output_fnv = output_fingerprint(&output);
    if args.json {
        let line = serde_json::json!({
            "n": args.n,
            "runs": args.runs,
            "step_us": step_us,
            "load_ms": load_ms,
            "output_fnv": output_fnv,
            "output": output,
        });
        println!("{line}");
    } else {
        println!(
            "world rollout step, N = {}: median {step_us:.1} us over {} runs; model load {load_ms:.1} ms; output fingerprint {output_fnv}",
            args.n, args.runs
        );
    }
    Ok(())
}
