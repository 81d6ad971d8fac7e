//! The page's world-model benchmark, `/?bench=world`: instead of the app, it loads the rollout
//! model, times one N = 64 step in wasm and writes the result as `data-world-bench-*` on `<body>`.
//!
//! The inputs and the output fingerprint (`interdreamer_core::world::bench`) are those of
//! `interdreamer bench world-step` (`cli/src/bench_world.rs`); `tests/e2e/world_bench.test.mjs` compares the two.

use interdreamer_core::nn::OnnxModel;
use interdreamer_core::world::ModelShape;
use interdreamer_core::world::bench::{bench_inputs, output_fingerprint};

use super::{dom, fetch};

/// The rollout model (H = 4, F = 12), served from `static/assets/models/`.
const MODEL_URL: &str = "/assets/models/world_contact_vertices_h4f12.onnx";
/// Contact vertices in the timed step.
const N: usize = 64;
/// Untimed runs before timing.
const WARMUP_RUNS: usize = 20;
/// Timed batches; the median batch gives the step time.
const BATCHES: usize = 60;
/// Steps per timed batch: `performance.now()` is coarsened (100 µs in a page that is not
/// cross-origin isolated), so single steps are not timed one by one.
const RUNS_PER_BATCH: usize = 10;

/// Runs the benchmark and writes its signals (or `data-world-bench-error`).
pub async fn run_world() {
    dom::remove_body_data("worldBenchError");
    if let Err(message) = measure().await {
        dom::set_body_data("worldBenchError", &message);
        web_sys::console::error_1(&format!("world bench: {message}").into());
    }
}

/// The page clock in milliseconds.
fn now_ms() -> f64 {
    dom::now_s() * 1e3
}

async fn measure() -> Result<(), String> {
    let shape = ModelShape::ROLLOUT;
    let bytes = fetch::bytes(MODEL_URL).await?;
    let t0 = now_ms();
    let model = OnnxModel::from_bytes(&bytes, shape).map_err(|e| format!("{MODEL_URL}: {e}"))?;
    let load_ms = now_ms() - t0;
    let (object, vertices) = bench_inputs(shape, N);
    let step = || model.run(&object, &vertices, N).map_err(|e| e.to_string());
    let output = step()?;
    for _ in 0..WARMUP_RUNS {
        step()?;
    }
    let mut batch_us = Vec::with_capacity(BATCHES);
    for _ in 0..BATCHES {
        let t = now_ms();
        for _ in 0..RUNS_PER_BATCH {
            std::hint::black_box(step()?);
        }
        batch_us.push((now_ms() - t) * 1e3 / RUNS_PER_BATCH as f64);
    }
    batch_us.sort_by(f64::total_cmp);
    let step_us = batch_us.get(BATCHES / 2).copied().unwrap_or(f64::NAN);
    let values: Vec<String> = output.iter().map(f32::to_string).collect();
    dom::set_body_data("worldBenchN", &N.to_string());
    dom::set_body_data("worldBenchRuns", &(BATCHES * RUNS_PER_BATCH).to_string());
    dom::set_body_data("worldBenchLoadMs", &format!("{load_ms:.3}"));
    dom::set_body_data("worldBenchValues", &values.join(","));
    dom::set_body_data("worldBenchOutput", &output_fingerprint(&output));
    // Last: the test waits for this one.
    dom::set_body_data("worldBenchStepUs", &format!("{step_us:.3}"));
    Ok(())
}
