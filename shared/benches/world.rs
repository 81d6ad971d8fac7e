//! World-model step benchmarks (targets: one rollout step with N = 64 under 0.5 ms in tract
//! native; the browser within 3× of it): the network alone (`nn`, tract) for N = 0, 16 and 64,
//! and a whole step (feature encoding with contact-vertex selection, network, decoding) on a
//! synthesised carry. After criterion's runs it times onnxruntime (PyPI, single-threaded) on the
//! same inputs in one run and prints both, with their ratio.
//!
//! `cargo bench -p interdreamer-core --bench world`; onnxruntime runs with `$INTERDREAMER_PYTHON`
//! (else `ort-venv/bin/python` in `$CARGO_TARGET_DIR` or `target/`, which `cargo xtask test` creates).

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use interdreamer_core::body::BodyModel;
use interdreamer_core::dataset::npz::{NpyData, encode_npy};
use interdreamer_core::motion::{ObjectSpec, Rig, synthesize};
use interdreamer_core::nn::OnnxModel;
use interdreamer_core::object::{ObjectModel, by_id};
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::world::bench::bench_inputs;
use interdreamer_core::world::{
    ActionPoints, ActionVariant, ModelShape, StepPredictor, decode_future, encode_step,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn model_path() -> PathBuf {
    root().join("static/assets/models/world_contact_vertices_h4f12.onnx")
}

fn bench(c: &mut Criterion) {
    let shape = ModelShape::ROLLOUT;
    let bytes = std::fs::read(model_path()).expect("committed model");
    let model = OnnxModel::from_bytes(&bytes, shape).expect("loads");
    for n in [0usize, 16, 64] {
        let (object, vertices) = bench_inputs(shape, n);
        c.bench_function(&format!("world_rollout_step_network_n{n}"), |b| {
            b.iter(|| black_box(model.run(black_box(&object), black_box(&vertices), n)))
        });
    }

    let body =
        BodyModel::from_bytes(&std::fs::read(root().join("static/assets/body.bin")).expect("body"))
            .expect("body");
    let object = ObjectModel::builtin(
        "boxsmall",
        &std::fs::read(root().join("static/assets/objects/boxsmall.idob")).expect("object"),
    )
    .expect("object");
    let plan = plan_builtin("a person picks up the small box and carries it forward 1 metre")
        .expect("plan");
    let rig = Rig::for_body(&body).expect("rig");
    let motion = synthesize(
        &plan,
        &rig,
        &ObjectSpec::from_category(by_id("boxsmall").expect("category")),
        7,
    )
    .expect("motion");
    let points =
        ActionPoints::new(ActionVariant::ContactVertices, &body, &motion.poses).expect("points");
    let held = motion.contacts.first().expect("contact");
    let t = (held.start_frame + held.end_frame) / 2;
    let past = &motion.intended_world_from_object[t + 1 - shape.history..=t];
    let step = encode_step(shape, &object, &points, past, t).expect("step");
    eprintln!("whole step: {} contact vertices at frame {t}", step.n);
    c.bench_function("world_rollout_step_whole_carry", |b| {
        b.iter(|| {
            let input = encode_step(shape, &object, &points, black_box(past), t).expect("step");
            let out = model.predict(&input).expect("runs");
            black_box(decode_future(shape, &input.world_from_prior, &out).expect("decodes"))
        })
    });
}

/// Times tract and onnxruntime on the same N = 64 input, in one run.
fn compare_onnxruntime(_: &mut Criterion) {
    let shape = ModelShape::ROLLOUT;
    let bytes = std::fs::read(model_path()).expect("committed model");
    let model = OnnxModel::from_bytes(&bytes, shape).expect("loads");
    let dir = std::env::temp_dir().join(format!("interdreamer-ort-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let n = 64;
    let (object, vertices) = bench_inputs(shape, n);
    std::fs::write(
        dir.join("object_0.npy"),
        encode_npy(&[1, shape.object_features()], &NpyData::F32(&object)),
    )
    .expect("write");
    std::fs::write(
        dir.join("vertices_0.npy"),
        encode_npy(&[1, n, shape.vertex_features()], &NpyData::F32(&vertices)),
    )
    .expect("write");
    let repeats = 2000;
    let mut samples = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let t0 = Instant::now();
        black_box(model.run(&object, &vertices, n).expect("runs"));
        samples.push(t0.elapsed().as_secs_f64() * 1e6);
    }
    samples.sort_by(f64::total_cmp);
    let tract_us = samples[repeats / 2];
    let python = std::env::var_os("INTERDREAMER_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            // Where `cargo xtask test` makes it: in the target directory, wherever that is.
            std::env::var_os("CARGO_TARGET_DIR")
                .map_or_else(|| root().join("target"), |t| root().join(t))
                .join("ort-venv/bin/python")
        });
    let out = std::process::Command::new(&python)
        .arg(root().join("tests/onnxruntime/run_model.py"))
        .arg(model_path())
        .arg(&dir)
        .args(["--time", &repeats.to_string()])
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let line = String::from_utf8_lossy(&o.stdout);
            let v: serde_json::Value = serde_json::from_str(line.trim()).expect("json line");
            let ort_us = v["median_us_by_n"]["64"].as_f64().unwrap_or(f64::NAN);
            println!(
                "world rollout step, N = 64, median of {repeats}: tract {tract_us:.1} us, onnxruntime {} {ort_us:.1} us (single thread), tract/onnxruntime = {:.2}",
                v["onnxruntime"],
                tract_us / ort_us
            );
        }
        Ok(o) => println!(
            "onnxruntime comparison failed: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => println!("onnxruntime comparison not run: {} ({e})", python.display()),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench, compare_onnxruntime);
criterion_main!(benches);
