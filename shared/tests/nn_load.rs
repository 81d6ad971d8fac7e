//! The `nn` wrapper: committed world-model files load, run for any number of vertices and give
//! the same numbers twice; bad files and bad inputs are errors, not panics.

use interdreamer_core::nn::{MAX_MODEL_BYTES, NnError, OnnxModel};
use interdreamer_core::world::{ActionVariant, ModelShape};

fn model_path(variant: ActionVariant, shape: ModelShape) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!(
        "../static/assets/models/world_{}_h{}f{}.onnx",
        variant.id(),
        shape.history,
        shape.future
    ))
}

/// The committed files of `variant` and `shape`: the product model, then its other seeds
/// (`..._seed<S>.onnx`, which only the evaluation reads), in name order.
fn committed_files(variant: ActionVariant, shape: ModelShape) -> Vec<std::path::PathBuf> {
    let product = model_path(variant, shape);
    let stem = product
        .file_stem()
        .and_then(|s| s.to_str())
        .expect("a file name")
        .to_string();
    let dir = product.parent().expect("a folder");
    let mut seeds: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .expect("the models folder")
        .map(|e| e.expect("an entry").path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "onnx")
                && p.file_stem()
                    .and_then(|s| s.to_str())
                    .is_some_and(|s| s.starts_with(&format!("{stem}_seed")))
        })
        .collect();
    seeds.sort();
    let mut files = vec![product];
    files.extend(seeds);
    files
}

#[test]
fn bad_files_are_errors() {
    let shape = ModelShape::ROLLOUT;
    assert!(matches!(
        OnnxModel::from_bytes(b"not an onnx file", shape),
        Err(NnError::Load(_))
    ));
    assert!(matches!(
        OnnxModel::from_bytes(&[], shape),
        Err(NnError::Load(_) | NnError::Shape(_))
    ));
    assert!(matches!(
        OnnxModel::from_bytes(&vec![0u8; MAX_MODEL_BYTES + 1], shape),
        Err(NnError::TooLarge(_))
    ));
}

#[test]
fn committed_models_run_for_any_vertex_count() {
    for (variant, shape) in [
        (ActionVariant::ContactVertices, ModelShape::INITIAL),
        (ActionVariant::ContactVertices, ModelShape::ROLLOUT),
        (ActionVariant::NoAction, ModelShape::ROLLOUT),
        (ActionVariant::Markers, ModelShape::ROLLOUT),
        (ActionVariant::RawMotion, ModelShape::ROLLOUT),
    ] {
        for path in committed_files(variant, shape) {
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                bytes.len() < 1 << 20,
                "{} is {} bytes",
                path.display(),
                bytes.len()
            );
            let model = OnnxModel::from_bytes(&bytes, shape).expect("loads");
            // A model of the other shape does not load as this one.
            let other = if shape == ModelShape::INITIAL {
                ModelShape::ROLLOUT
            } else {
                ModelShape::INITIAL
            };
            assert!(OnnxModel::from_bytes(&bytes, other).is_err());
            let g = shape.object_features();
            let d = shape.vertex_features();
            let object: Vec<f32> = (0..g).map(|i| (i as f32 * 0.37).sin() * 0.5).collect();
            let mut outputs = Vec::new();
            for n in [0usize, 1, 64] {
                let vertices: Vec<f32> =
                    (0..n * d).map(|i| (i as f32 * 0.11).cos() * 0.3).collect();
                let a = model.run(&object, &vertices, n).expect("runs");
                let b = model.run(&object, &vertices, n).expect("runs");
                assert_eq!(a.len(), shape.outputs());
                assert!(a.iter().all(|x| x.is_finite()));
                assert_eq!(a, b, "not deterministic");
                outputs.push(a);
            }
            // The vertices matter (except to the no-action model, which is trained with N = 0 only
            // but still reads them through the same graph).
            if variant != ActionVariant::NoAction {
                assert_ne!(outputs[0], outputs[2], "{variant:?} ignores its vertices");
            }
            // Wrong input sizes are errors.
            assert!(model.run(&object[1..], &[], 0).is_err());
            assert!(model.run(&object, &[0.0; 5], 1).is_err());
        }
    }
    // Every baseline of the table has its three seeds committed, as the evaluation averages.
    for variant in ActionVariant::ALL {
        assert_eq!(
            committed_files(variant, ModelShape::ROLLOUT).len(),
            3,
            "{variant:?}"
        );
    }
}

/// The committed contact-vertex models were trained on the rows the core encodes now: their
/// cards name the current contact-vertex selection, its radius and the output frame (a model trained on other
/// rows loads and runs, but predicts from inputs it never saw), the window the file has, and the
/// ONNX size the file has.
#[test]
fn committed_contact_vertex_cards_match_the_features_the_core_encodes() {
    for shape in [ModelShape::INITIAL, ModelShape::ROLLOUT] {
        for onnx in committed_files(ActionVariant::ContactVertices, shape) {
            let card_path = onnx.with_extension("json");
            let card: serde_json::Value = serde_json::from_slice(
                &std::fs::read(&card_path)
                    .unwrap_or_else(|e| panic!("{}: {e}", card_path.display())),
            )
            .expect("the card is JSON");
            let at = card_path.display();
            assert_eq!(
                card["contact_selection"],
                interdreamer_core::world::CONTACT_SELECTION,
                "{at}"
            );
            // The same selection from another radius shows other vertices (5 cm until session 25).
            let radius = card["contact_radius_m"].as_f64();
            assert_eq!(
                radius.map(|r| r as f32),
                Some(interdreamer_core::world::CONTACT_RADIUS),
                "{at}"
            );
            assert_eq!(
                card["output_frame"],
                interdreamer_core::world::OUTPUT_FRAME,
                "{at}"
            );
            assert_eq!(card["variant"], "contact_vertices", "{at}");
            assert_eq!(card["shape"]["history"], shape.history, "{at}");
            assert_eq!(card["shape"]["future"], shape.future, "{at}");
            let bytes = std::fs::metadata(&onnx).expect("the model file").len();
            assert_eq!(card["onnx_bytes"], bytes, "{at}");
            // A further seed's card names the seed its file does.
            let stem = onnx.file_stem().and_then(|s| s.to_str()).expect("a name");
            let seed = stem
                .rsplit_once("_seed")
                .map_or(Some(0), |(_, n)| n.parse().ok());
            assert_eq!(card["seed"].as_u64(), seed, "{at}");
        }
    }
}

/// Every committed model has a card that names its file, its variant and its seed (0 for the
/// product file, `S` for `..._seed<S>.onnx`), and the size of its ONNX file: what
/// `interdreamer-train world-model [--seed-suffix]` writes.
#[test]
fn every_committed_card_names_its_file_variant_and_seed() {
    let mut checked = 0;
    for variant in ActionVariant::ALL {
        for shape in [ModelShape::INITIAL, ModelShape::ROLLOUT] {
            if !model_path(variant, shape).exists() {
                continue;
            }
            for onnx in committed_files(variant, shape) {
                let card_path = onnx.with_extension("json");
                let at = card_path.display().to_string();
                let card: serde_json::Value = serde_json::from_slice(
                    &std::fs::read(&card_path).unwrap_or_else(|e| panic!("{at}: {e}")),
                )
                .expect("the card is JSON");
                let stem = onnx.file_stem().and_then(|s| s.to_str()).expect("a name");
                assert_eq!(card["name"], stem, "{at}");
                assert_eq!(card["variant"], variant.id(), "{at}");
                let seed = stem
                    .rsplit_once("_seed")
                    .map_or(Some(0), |(_, n)| n.parse::<u64>().ok());
                assert_eq!(card["seed"].as_u64(), seed, "{at}");
                let bytes = std::fs::metadata(&onnx).expect("the model file").len();
                assert_eq!(card["onnx_bytes"], bytes, "{at}");
                checked += 1;
            }
        }
    }
    // The initial contact-vertex model, and three seeds of each of the four rollout variants.
    assert_eq!(checked, 1 + 4 * 3);
}

/// `ActionVariant::model_stem` is the name every loader reads: each variant's committed rollout
/// model (and the initial contact-vertex model) is found under it.
#[test]
fn model_stem_names_the_committed_files() {
    for variant in ActionVariant::ALL {
        let stem = variant.model_stem(ModelShape::ROLLOUT);
        assert_eq!(stem, format!("world_{}_h4f12", variant.id()));
        assert_eq!(
            model_path(variant, ModelShape::ROLLOUT)
                .file_stem()
                .and_then(|s| s.to_str()),
            Some(stem.as_str())
        );
        assert!(model_path(variant, ModelShape::ROLLOUT).is_file(), "{stem}");
    }
    assert_eq!(
        ActionVariant::ContactVertices.model_stem(ModelShape::INITIAL),
        "world_contact_vertices_h1f15"
    );
}
