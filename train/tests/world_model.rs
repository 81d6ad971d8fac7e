//! The world model network: masked padding equals unpadded inference, training reduces the loss
//! on a learnable target and is reproducible, weights round-trip through a file, and the ONNX
//! export run by tract-onnx 0.23.10 equals burn's `predict`.

use burn::tensor::{Tensor, TensorData};
use interdreamer_core::rng::Rng;
use interdreamer_train::world_model::{
    FitConfig, FitHooks, LrSchedule, StopReason, WorldModelDims, WorldModelError, WorldModelNet,
    WorldSample, cosine_learning_rate, cpu_device, export_onnx, fit, fit_with, load_weights,
    predict, save_weights,
};
use tract_onnx::prelude::*;

fn random_vec(rng: &mut Rng, len: usize, scale: f32) -> Vec<f32> {
    (0..len).map(|_| rng.range_f32(-scale, scale)).collect()
}

/// Random samples with `n` drawn in `0..=max_n` and random targets.
fn random_samples(dims: WorldModelDims, count: usize, max_n: usize, seed: u64) -> Vec<WorldSample> {
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|_| {
            let n = rng.below(max_n + 1);
            WorldSample {
                object: random_vec(&mut rng, dims.object_width(), 1.0),
                vertices: random_vec(&mut rng, n * dims.vertex_width(), 1.0),
                n,
                target: random_vec(&mut rng, dims.output_width(), 1.0),
            }
        })
        .collect()
}

fn config(dims: WorldModelDims, epochs: usize, batch_size: usize, seed: u64) -> FitConfig {
    FitConfig {
        history: dims.history,
        future: dims.future,
        epochs,
        batch_size,
        learning_rate: 3e-3,
        schedule: LrSchedule::Cosine,
        seed,
        patience: 0,
        max_vertices: 64,
        time_limit_s: None,
    }
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

fn fresh_model(dims: WorldModelDims, seed: u64) -> WorldModelNet {
    WorldModelNet::new(dims, &cpu_device(), seed)
}

#[test]
fn masked_padded_batch_equals_each_sample_alone() {
    let dims = WorldModelDims::new(4, 12).expect("dims");
    let model = fresh_model(dims, 11);
    let device = model.device();
    let (g, d) = (dims.object_width(), dims.vertex_width());
    let mut rng = Rng::new(5);
    let counts = [0usize, 2, 7, 1];
    let nmax = 9; // more than any sample: every row has padding
    let mut object = Vec::new();
    let mut vertices = Vec::new();
    let mut mask = Vec::new();
    let mut singles = Vec::new();
    for &n in &counts {
        let o = random_vec(&mut rng, g, 1.0);
        let v = random_vec(&mut rng, n * d, 1.0);
        object.extend_from_slice(&o);
        vertices.extend_from_slice(&v);
        // Padding rows hold large garbage: masking must make them irrelevant, not their zeros.
        vertices.extend(random_vec(&mut rng, (nmax - n) * d, 50.0));
        mask.extend((0..nmax).map(|j| if j < n { 1.0f32 } else { 0.0 }));
        singles.push(predict(&model, &o, &v, n).expect("predict"));
    }
    let b = counts.len();
    let out = model.forward(
        Tensor::from_data(TensorData::new(object, [b, g]), &device),
        Some(Tensor::from_data(
            TensorData::new(vertices, [b, nmax, d]),
            &device,
        )),
        Some(Tensor::from_data(TensorData::new(mask, [b, nmax]), &device)),
    );
    let out = out.into_data();
    let out = out.as_slice::<f32>().expect("readback");
    let width = dims.output_width();
    for (i, single) in singles.iter().enumerate() {
        let row = &out[i * width..(i + 1) * width];
        let err = max_abs_diff(row, single);
        assert!(
            err < 1e-5,
            "sample {i} (n = {}): max error {err}",
            counts[i]
        );
    }
    // The vertices matter: the n = 7 sample differs from its object alone.
    let alone = predict(&model, &vec![0.0; g], &[], 0).expect("predict");
    assert!(max_abs_diff(&singles[2], &alone) > 1e-3);
}

/// Target = a fixed linear map of the object input plus, per output, the mean over vertices of
/// one vertex feature.
fn learnable_samples(dims: WorldModelDims, count: usize, seed: u64) -> Vec<WorldSample> {
    let (g, d, o) = (
        dims.object_width(),
        dims.vertex_width(),
        dims.output_width(),
    );
    let mut weights_rng = Rng::new(1234);
    let weights = random_vec(&mut weights_rng, o * g, 1.0 / (g as f32).sqrt());
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|_| {
            let n = rng.below(17);
            let object = random_vec(&mut rng, g, 1.0);
            let vertices = random_vec(&mut rng, n * d, 1.0);
            let target = (0..o)
                .map(|k| {
                    let linear: f32 = (0..g).map(|i| weights[k * g + i] * object[i]).sum();
                    let feature = k % d;
                    let mean = if n == 0 {
                        0.0
                    } else {
                        (0..n).map(|j| vertices[j * d + feature]).sum::<f32>() / n as f32
                    };
                    linear + 2.0 * mean
                })
                .collect();
            WorldSample {
                object,
                vertices,
                n,
                target,
            }
        })
        .collect()
}

fn mse(model: &WorldModelNet, samples: &[WorldSample]) -> f32 {
    let total: f32 = samples
        .iter()
        .map(|s| {
            let out = predict(model, &s.object, &s.vertices, s.n).expect("predict");
            out.iter()
                .zip(&s.target)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f32>()
                / out.len() as f32
        })
        .sum();
    total / samples.len() as f32
}

#[test]
fn adam_steps_cut_the_mse_on_a_learnable_target_tenfold() {
    let dims = WorldModelDims::new(1, 2).expect("dims");
    let train = learnable_samples(dims, 2048, 1);
    let val = learnable_samples(dims, 128, 2);
    let cfg = FitConfig {
        learning_rate: 3e-3,
        ..config(dims, 12, 64, 9)
    };
    let before = mse(&fresh_model(dims, cfg.seed), &val);
    let result = fit(&train, &val, &cfg, &mut |e| {
        eprintln!("epoch {}: train {} val {}", e.epoch, e.train_mse, e.val_mse)
    })
    .expect("fit");
    let steps: usize = result.epochs.iter().map(|e| e.steps).sum();
    assert_eq!(steps, 12 * 32);
    let after = mse(&result.model, &val);
    eprintln!("held-out MSE {before} → {after} after {steps} Adam steps");
    assert!(
        after * 10.0 < before,
        "held-out MSE {before} → {after} after {steps} steps"
    );
    // The reported best is the minimum of the curve, and it is the returned model's MSE.
    let min = result
        .epochs
        .iter()
        .map(|e| e.val_mse)
        .fold(f32::INFINITY, f32::min);
    assert_eq!(result.best_val_mse, min);
    assert_eq!(result.epochs[result.best_epoch].val_mse, min);
    assert!(
        (after - min).abs() <= 1e-4 * min.max(1.0),
        "{after} vs {min}"
    );
}

#[test]
fn same_seed_trains_the_same_model_and_weights_round_trip() {
    let dims = WorldModelDims::new(1, 3).expect("dims");
    let train = random_samples(dims, 24, 10, 3);
    let val = random_samples(dims, 8, 10, 4);
    let cfg = FitConfig {
        max_vertices: 6, // exercises the seeded subsampling
        ..config(dims, 2, 8, 21)
    };
    let a = fit(&train, &val, &cfg, &mut |_| {}).expect("fit a");
    let b = fit(&train, &val, &cfg, &mut |_| {}).expect("fit b");
    let c = fit(
        &train,
        &val,
        &FitConfig {
            seed: 22,
            ..cfg.clone()
        },
        &mut |_| {},
    )
    .expect("fit c");
    assert_eq!(a.epochs.len(), 2);
    let losses = |r: &interdreamer_train::world_model::FitResult| {
        r.epochs
            .iter()
            .map(|e| (e.train_mse, e.val_mse))
            .collect::<Vec<_>>()
    };
    assert_eq!(losses(&a), losses(&b));
    assert_ne!(losses(&a), losses(&c));
    let s = &val[0];
    let pa = predict(&a.model, &s.object, &s.vertices, s.n).expect("predict");
    let pb = predict(&b.model, &s.object, &s.vertices, s.n).expect("predict");
    assert_eq!(pa, pb);

    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("world.bpk");
    save_weights(&a.model, &path).expect("save");
    let loaded = load_weights(&path, 1, 3).expect("load");
    assert_eq!(
        predict(&loaded, &s.object, &s.vertices, s.n).expect("predict"),
        pa
    );
    // A file of other sizes is refused, not silently reshaped.
    assert!(matches!(
        load_weights(&path, 4, 12),
        Err(WorldModelError::Weights(_))
    ));
}

#[test]
fn cosine_schedule_falls_from_the_start_rate_to_one_percent() {
    assert_eq!(cosine_learning_rate(1e-3, 0, 20), 1e-3);
    assert!((cosine_learning_rate(1e-3, 19, 20) - 1e-5).abs() < 1e-12);
    // Halfway, the mean of the two ends; strictly falling all along.
    assert!((cosine_learning_rate(1e-3, 5, 11) - 0.5 * (1e-3 + 1e-5)).abs() < 1e-12);
    let rates: Vec<f64> = (0..20).map(|e| cosine_learning_rate(1e-3, e, 20)).collect();
    assert!(rates.windows(2).all(|w| w[1] < w[0]), "{rates:?}");
    assert_eq!(cosine_learning_rate(1e-3, 0, 1), 1e-3);
    for id in ["cosine", "halve_on_plateau"] {
        assert_eq!(LrSchedule::from_id(id).map(LrSchedule::id), Some(id));
    }
    assert_eq!(LrSchedule::from_id("step"), None);
}

#[test]
fn each_schedule_sets_the_rate_and_stops_on_what_it_watches() {
    let dims = WorldModelDims::new(1, 2).expect("dims");
    let train = random_samples(dims, 48, 4, 5);
    let val = random_samples(dims, 16, 4, 6);
    // Cosine: the logged rates follow the formula, and early stopping watches the selection
    // score, which here is best at epoch 1 and worse after, whatever the val MSE does.
    let cfg = FitConfig {
        patience: 2,
        ..config(dims, 8, 16, 3)
    };
    let mut calls = 0usize;
    let mut select = |_: &WorldModelNet| {
        calls += 1;
        Ok(if calls == 2 { 1.0 } else { 2.0 + calls as f32 })
    };
    let result = fit_with(
        &train,
        &val,
        &cfg,
        FitHooks {
            select: Some(&mut select),
            redraw: None,
        },
        &mut |_| {},
    )
    .expect("fit");
    assert_eq!(result.best_epoch, 1);
    assert_eq!(result.stop, StopReason::EarlyStop);
    assert_eq!(
        result.epochs.len(),
        4,
        "stops 2 epochs after the best score"
    );
    for e in &result.epochs {
        assert_eq!(e.learning_rate, cosine_learning_rate(3e-3, e.epoch, 8));
    }
    // Halve on plateau: the rate halves exactly after the epochs that did not lower the
    // running minimum of the val MSE.
    let cfg = FitConfig {
        schedule: LrSchedule::HalveOnPlateau,
        learning_rate: 3e-2, // large enough that the val MSE wobbles
        ..config(dims, 8, 16, 3)
    };
    let result = fit(&train, &val, &cfg, &mut |_| {}).expect("fit");
    let mut low = f32::INFINITY;
    let mut halvings = 0;
    for pair in result.epochs.windows(2) {
        let improved = pair[0].val_mse < low;
        low = low.min(pair[0].val_mse);
        let expected = if improved {
            pair[0].learning_rate
        } else {
            halvings += 1;
            pair[0].learning_rate * 0.5
        };
        assert_eq!(pair[1].learning_rate, expected, "epoch {}", pair[1].epoch);
    }
    assert!(halvings > 0, "the test should exercise a halving");
}

#[test]
fn bad_shapes_are_errors() {
    let dims = WorldModelDims::new(1, 15).expect("dims");
    let model = fresh_model(dims, 1);
    let g = dims.object_width();
    assert!(predict(&model, &vec![0.0; g - 1], &[], 0).is_err());
    assert!(predict(&model, &vec![0.0; g], &[0.0; 5], 1).is_err());
    assert!(matches!(
        export_onnx(&model, 4, 12),
        Err(WorldModelError::Shape(_))
    ));
    let mut samples = random_samples(dims, 4, 3, 1);
    samples[2].target.push(0.0);
    assert!(matches!(
        fit(&samples, &[], &config(dims, 1, 2, 1), &mut |_| {}),
        Err(WorldModelError::Shape(_))
    ));
    assert!(matches!(
        fit(&[], &[], &config(dims, 1, 2, 1), &mut |_| {}),
        Err(WorldModelError::NoTrainingData)
    ));
}

/// Loads ONNX bytes with tract, N symbolic, as the core does.
fn tract_plan(bytes: &[u8], dims: WorldModelDims) -> Arc<TypedRunnableModel> {
    let mut reader = bytes;
    let mut model = tract_onnx::onnx()
        .model_for_read(&mut reader)
        .expect("tract reads the model");
    assert_eq!(model.inputs.len(), 2);
    assert_eq!(model.outputs.len(), 1);
    let names: Vec<&str> = model
        .inputs
        .iter()
        .map(|o| model.node(o.node).name.as_str())
        .collect();
    assert_eq!(names, ["object", "vertices"]);
    let n = model.symbols.sym("N");
    model
        .set_input_fact(0, f32::fact([1usize, dims.object_width()]).into())
        .expect("object fact");
    model
        .set_input_fact(
            1,
            f32::fact(&[1.to_dim(), n.into(), dims.vertex_width().to_dim()]).into(),
        )
        .expect("vertices fact");
    model
        .into_optimized()
        .and_then(|m| m.into_runnable())
        .expect("tract optimises the model")
}

fn tract_run(
    plan: &Arc<TypedRunnableModel>,
    dims: WorldModelDims,
    object: &[f32],
    vertices: &[f32],
    n: usize,
) -> Vec<f32> {
    let object = tract_onnx::prelude::Tensor::from_shape(&[1, dims.object_width()], object)
        .expect("object tensor");
    let vertices = tract_onnx::prelude::Tensor::from_shape(&[1, n, dims.vertex_width()], vertices)
        .expect("vertices tensor");
    let outputs = plan
        .run(tvec![object.into_tvalue(), vertices.into_tvalue()])
        .expect("tract runs");
    let view = outputs[0].to_plain_array_view::<f32>().expect("f32 output");
    assert_eq!(view.shape(), [1, dims.output_width()]);
    view.iter().copied().collect()
}

#[test]
fn exported_onnx_equals_burn_predict_in_tract() {
    for (history, future) in [(1, 15), (4, 12)] {
        let dims = WorldModelDims::new(history, future).expect("dims");
        let train = random_samples(dims, 16, 8, 7);
        let result = fit(&train, &[], &config(dims, 2, 8, 3), &mut |_| {}).expect("fit");
        let bytes = export_onnx(&result.model, history, future).expect("export");
        assert!(bytes.len() < 1 << 20, "{} bytes", bytes.len());
        let plan = tract_plan(&bytes, dims);
        let mut rng = Rng::new(100 + history as u64);
        for n in [0usize, 1, 64] {
            let object = random_vec(&mut rng, dims.object_width(), 1.0);
            let vertices = random_vec(&mut rng, n * dims.vertex_width(), 1.0);
            let burn = predict(&result.model, &object, &vertices, n).expect("predict");
            let tract = tract_run(&plan, dims, &object, &vertices, n);
            let err = max_abs_diff(&burn, &tract);
            eprintln!(
                "H={history} F={future} N={n}: {} bytes, max |burn - tract| = {err:e}",
                bytes.len()
            );
            assert!(err < 1e-4, "H={history} F={future} N={n}: max error {err}");
        }
    }
}

#[test]
fn history_noise_moves_the_whole_past_by_one_offset() {
    use glam::{Quat, Vec3};
    use interdreamer_core::geometry::RigidTransform;
    use interdreamer_train::world_data::perturb_history;
    // A carried object: it moves and turns from frame to frame, and a hand point rides on it.
    let past: Vec<RigidTransform> = (0..4)
        .map(|k| {
            let k = k as f32;
            RigidTransform::new(
                Quat::from_rotation_y(0.2 * k) * Quat::from_rotation_x(0.1),
                Vec3::new(0.05 * k, 0.8 + 0.01 * k, -0.03 * k),
            )
        })
        .collect();
    let on_object = Vec3::new(0.12, 0.05, -0.08);
    let hand: Vec<Vec3> = past.iter().map(|w| w.transform_point(on_object)).collect();
    let mut rng = Rng::new(7);
    let noisy = perturb_history(&past, 0.003, 0.0, &mut rng);
    // The hand stays at one place on the perturbed object (so a rollout-like past keeps its
    // attachment), and that place is not the true one (there is an offset).
    let seen: Vec<Vec3> = noisy
        .iter()
        .zip(&hand)
        .map(|(w, p)| w.inverse().transform_point(*p))
        .collect();
    for s in &seen {
        assert!(s.distance(seen[0]) < 1e-5, "{s} against {}", seen[0]);
    }
    let offset = seen[0].distance(on_object);
    assert!(offset > 1e-4 && offset < 0.05, "offset {offset}");
    // Jitter moves each pose on its own, by about its size.
    let mut rng = Rng::new(7);
    let jittered = perturb_history(&past, 0.003, 0.002, &mut rng);
    let spread = jittered
        .iter()
        .zip(&hand)
        .map(|(w, p)| w.inverse().transform_point(*p).distance(seen[0]))
        .fold(0.0f32, f32::max);
    assert!(spread > 1e-4 && spread < 0.03, "jitter spread {spread}");
    // No noise: the poses themselves.
    assert_eq!(perturb_history(&past, 0.0, 0.0, &mut rng), past);
}

/// `fit_with`'s hooks: the kept epoch is the one `select` scores lowest (not the lowest val MSE),
/// and `redraw`'s samples join training from its first epoch on, redrawn on schedule from the
/// weights of that moment.
#[test]
fn hooks_choose_the_kept_epoch_and_add_redrawn_samples() {
    use interdreamer_train::world_model::{FitHooks, fit_with};
    let dims = WorldModelDims::new(1, 2).expect("dims");
    let train = learnable_samples(dims, 256, 1);
    let val = learnable_samples(dims, 64, 2);
    let cfg = config(dims, 5, 64, 4);
    // The scores favour epoch 1, which is not the last (the val MSE keeps falling here).
    let scores = [5.0f32, 1.0, 4.0, 3.0, 2.0];
    let mut calls = 0usize;
    let mut select = |_: &WorldModelNet| -> Result<f32, WorldModelError> {
        calls += 1;
        Ok(scores[calls - 1])
    };
    // 128 extra samples (2 batches) from epoch 2, redrawn every 2 epochs.
    let mut drawn_at = Vec::new();
    let extra = learnable_samples(dims, 128, 3);
    let mut draw = |model: &WorldModelNet, epoch: usize| {
        drawn_at.push((
            epoch,
            predict(model, &extra[0].object, &[], 0).expect("predict"),
        ));
        Ok(extra.clone())
    };
    let hooks = FitHooks {
        select: Some(&mut select),
        redraw: Some((2, 2, &mut draw)),
    };
    let result = fit_with(&train, &val, &cfg, hooks, &mut |_| {}).expect("fit");
    assert_eq!(result.best_epoch, 1);
    assert_eq!(result.best_val_mse, result.epochs[1].val_mse);
    let selection: Vec<Option<f32>> = result.epochs.iter().map(|e| e.selection).collect();
    assert_eq!(selection, scores.map(Some).to_vec());
    let steps: Vec<usize> = result.epochs.iter().map(|e| e.steps).collect();
    assert_eq!(steps, vec![4, 4, 6, 6, 6]);
    let epochs: Vec<usize> = drawn_at.iter().map(|(e, _)| *e).collect();
    assert_eq!(epochs, vec![2, 4]);
    // Each draw saw the weights of its time: training moved them in between.
    assert!(max_abs_diff(&drawn_at[0].1, &drawn_at[1].1) > 1e-4);
    // The kept weights are epoch 1's, not the final ones.
    let kept = mse(&result.model, &val);
    assert!((kept - result.epochs[1].val_mse).abs() <= 1e-4 * kept.max(1.0));
    assert!(result.epochs[4].val_mse < result.epochs[1].val_mse);
}
