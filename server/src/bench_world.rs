//! `interdreamer bench world-step`: one world-model rollout step (the N = 64 network call) timed
//! natively on fixed inputs, with a fingerprint of its output. The browser runs the same step on
//! the same inputs (`frontend/src/web/bench.rs`, page `/?bench=world`); the e2e test
//! `tests/e2e/world_bench.test.mjs` compares the two fingerprints and reports the time ratio.
//!
//! The inputs and the fingerprint here must stay identical to the browser's twin.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use glam::Vec2;
use interdreamer_core::nn::OnnxModel;
use interdreamer_core::world::ModelShape;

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

/// The benchmark's inputs for `n` vertices: `object[i] = sin(0.37 i) / 2` (`[9H + 7]`) and
/// `vertices[i] = 0.3 cos(0.11 i)` (`[n, 3(H + F) + 9]` row-major), the formulas of
/// `shared/benches/world.rs`. Computed with glam's libm `sin_cos` so that native and wasm agree
/// to the bit.
pub fn inputs(shape: ModelShape, n: usize) -> (Vec<f32>, Vec<f32>) {
    let object = (0..shape.object_features())
        .map(|i| Vec2::from_angle(i as f32 * 0.37).y * 0.5)
        .collect();
    let vertices = (0..n * shape.vertex_features())
        .map(|i| Vec2::from_angle(i as f32 * 0.11).x * 0.3)
        .collect();
    (object, vertices)
}

/// FNV-1a 64 of `bytes`.
fn fnv1a64(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |hash, byte| {
        (hash ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// FNV-1a 64 over the little-endian bytes of `values`, as 16 hex digits.
pub fn fingerprint(values: &[f32]) -> String {
    format!(
        "{:016x}",
        fnv1a64(values.iter().flat_map(|v| v.to_le_bytes()))
    )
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
    let (object, vertices) = inputs(shape, args.n);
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
    let output_fnv = fingerprint(&output);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_is_fnv1a_over_little_endian_bytes() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(*b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(*b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(*b"foobar"), 0x8594_4171_f739_67e8);
        // 1.0f32 is 3f800000, little-endian 00 00 80 3f.
        assert_eq!(
            fingerprint(&[1.0]),
            format!("{:016x}", fnv1a64([0x00, 0x00, 0x80, 0x3f]))
        );
        assert_ne!(fingerprint(&[0.0]), fingerprint(&[-0.0]));
    }

    #[test]
    fn inputs_follow_the_bench_formulas() {
        let shape = ModelShape::ROLLOUT;
        let (object, vertices) = inputs(shape, 3);
        assert_eq!(object.len(), shape.object_features());
        assert_eq!(vertices.len(), 3 * shape.vertex_features());
        for (i, v) in object.iter().enumerate() {
            assert!(
                (v - (i as f32 * 0.37).sin() * 0.5).abs() < 1e-6,
                "object[{i}] = {v}"
            );
        }
        for (i, v) in vertices.iter().enumerate() {
            assert!(
                (v - (i as f32 * 0.11).cos() * 0.3).abs() < 1e-6,
                "vertices[{i}] = {v}"
            );
        }
    }
}
