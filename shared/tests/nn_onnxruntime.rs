//! The committed world-model files give the same outputs in tract (through `nn`) and in
//! onnxruntime (PyPI) to 1e-4, for N = 0, 1 and 64.
//!
//! onnxruntime runs in Python: the interpreter is `$INTERDREAMER_PYTHON`, else
//! `ort-venv/bin/python` in `$CARGO_TARGET_DIR` (else `target/`) when `cargo xtask test` made it,
//! else `python3`. It must have
//! `onnxruntime` and `numpy` (`cargo xtask test` and `.ci/run` install them).

use std::path::{Path, PathBuf};
use std::process::Command;

use interdreamer_core::dataset::npz::{NpyData, encode_npy, parse_npy};
use interdreamer_core::nn::OnnxModel;
use interdreamer_core::world::{ActionVariant, ModelShape};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("INTERDREAMER_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root().join("target"), |t| root().join(t))
        .join("ort-venv/bin/python");
    if venv.is_file() {
        return venv;
    }
    PathBuf::from("python3")
}

#[test]
fn tract_and_onnxruntime_agree_on_the_committed_models() {
    for (variant, shape) in [
        (ActionVariant::ContactVertices, ModelShape::ROLLOUT),
        (ActionVariant::ContactVertices, ModelShape::INITIAL),
    ] {
        let path = root().join(format!(
            "static/assets/models/world_{}_h{}f{}.onnx",
            variant.id(),
            shape.history,
            shape.future
        ));
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let model = OnnxModel::from_bytes(&bytes, shape).expect("tract loads the model");
        let dir = tempfile::tempdir().expect("temp dir");
        let g = shape.object_features();
        let d = shape.vertex_features();
        let mut tract_out = Vec::new();
        for (k, n) in [0usize, 1, 64].into_iter().enumerate() {
            let object: Vec<f32> = (0..g).map(|i| ((i * 7 + k) as f32 * 0.37).sin()).collect();
            let vertices: Vec<f32> = (0..n * d)
                .map(|i| ((i + 3 * k) as f32 * 0.13).cos() * 0.4)
                .collect();
            std::fs::write(
                dir.path().join(format!("object_{k}.npy")),
                encode_npy(&[1, g], &NpyData::F32(&object)),
            )
            .unwrap();
            std::fs::write(
                dir.path().join(format!("vertices_{k}.npy")),
                encode_npy(&[1, n, d], &NpyData::F32(&vertices)),
            )
            .unwrap();
            tract_out.push(model.run(&object, &vertices, n).expect("tract runs"));
        }
        let script = root().join("tests/onnxruntime/run_model.py");
        let status = Command::new(python())
            .arg(&script)
            .arg(&path)
            .arg(dir.path())
            .status()
            .unwrap_or_else(|e| {
                panic!(
                    "cannot run {}: {e} (set INTERDREAMER_PYTHON to a python with onnxruntime)",
                    python().display()
                )
            });
        assert!(status.success(), "onnxruntime run failed: {status}");
        for (k, expected) in tract_out.iter().enumerate() {
            let bytes = std::fs::read(dir.path().join(format!("future_{k}.npy"))).unwrap();
            let got = parse_npy(&bytes, "future").expect("npy");
            assert_eq!(got.shape, vec![1, shape.outputs()]);
            let worst = got
                .data
                .iter()
                .zip(expected)
                .map(|(a, b)| (*a as f32 - b).abs())
                .fold(0.0f32, f32::max);
            assert!(
                worst < 1e-4,
                "{}: N case {k} differs by {worst}",
                path.display()
            );
        }
    }
}
