//! The generator: deterministic per seed whatever the thread count, a combination-level split,
//! statistics per category and action, and files that read back.

use std::collections::BTreeMap;
use std::path::Path;

use interdreamer_train::assets::default_assets_dir;
use interdreamer_train::generate::grammar::{ActionKind, combos};
use interdreamer_train::generate::{
    GenConfig, MAX_PUSHED_TILT_DEG, MIN_PUSH_CONTACT_FRAMES, MIN_PUSHED_TRAVEL_M,
    MIN_THROWN_DISTANCE_M, Outcome, PlanCheck, UNSEEN_CATEGORIES, combo_split, generate,
    plan_check, split_of,
};
use interdreamer_train::sequence::{HoiSequence, SequenceDir};
use interdreamer_train::sim::SimConfig;

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn config(out: &Path, threads: usize) -> GenConfig {
    GenConfig {
        out: out.to_path_buf(),
        sequences: 5,
        seed: 42,
        threads,
        max_frames: 120,
        sim: SimConfig::default(),
    }
}

#[test]
fn output_is_identical_with_one_or_two_threads_and_reads_back() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let assets = default_assets_dir();
    assert_eq!(generate(&assets, &config(a.path(), 1)).unwrap(), 5);
    assert_eq!(generate(&assets, &config(b.path(), 2)).unwrap(), 5);
    let fa = files(a.path());
    let fb = files(b.path());
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (k, v) in &fa {
        assert!(fb[k] == *v, "{k} differs between 1 and 2 threads");
    }
    // 5 folders × 4 files + index.jsonl + stats.json.
    assert_eq!(fa.len(), 5 * 4 + 2);

    let stats: serde_json::Value = serde_json::from_slice(&fa["stats.json"]).unwrap();
    assert_eq!(stats["sequences"], 5);
    let per_cat: u64 = stats["per_category"]
        .as_object()
        .unwrap()
        .values()
        .map(|g| g["sequences"].as_u64().unwrap())
        .sum();
    let per_action: u64 = stats["per_action"]
        .as_object()
        .unwrap()
        .values()
        .map(|g| g["sequences"].as_u64().unwrap())
        .sum();
    assert_eq!((per_cat, per_action), (5, 5));
    // Each sequence's plan check follows from its counts, and the statistics count them.
    let index = String::from_utf8(fa["index.jsonl"].clone()).unwrap();
    let mut not_met = 0;
    let mut checks: BTreeMap<String, u64> = BTreeMap::new();
    for line in index.lines() {
        let row: serde_json::Value = serde_json::from_str(line).unwrap();
        let kind = ActionKind::ALL
            .into_iter()
            .find(|k| k.id() == row["action"])
            .unwrap();
        let expected = plan_check(
            kind,
            &Outcome {
                grasps: row["grasps"].as_u64().unwrap() as usize,
                object_travel_m: row["object_travel_m"].as_f64().unwrap() as f32,
                contact_frames: row["contact_frames"].as_u64().unwrap() as usize,
                object_tilt_deg: row["object_tilt_deg"].as_f64().map(|t| t as f32),
                object_from_pelvis_m: row["object_from_pelvis_m"].as_f64().unwrap() as f32,
            },
        );
        assert_eq!(row["plan_check"], expected.id(), "{line}");
        if expected != PlanCheck::Met {
            not_met += 1;
        }
        *checks.entry(expected.id().to_string()).or_default() += 1;
    }
    assert_eq!(stats["plan_not_met"], not_met);
    let mut counted: BTreeMap<String, u64> = BTreeMap::new();
    for group in stats["per_action"].as_object().unwrap().values() {
        for (check, n) in group["plan_check"].as_object().unwrap() {
            *counted.entry(check.clone()).or_default() += n.as_u64().unwrap();
        }
    }
    assert_eq!(counted, checks);

    let mut exported_count = 0;
    // Every sequence reads back with consistent shapes; the object is simulated (frame 0 is the
    // rest pose, and contacts refer to existing frames).
    for i in 0..5 {
        let seq = HoiSequence::read_dir(&a.path().join(format!("{i:06}"))).unwrap();
        assert_eq!(seq.poses.len(), seq.info.frames);
        assert_eq!(seq.world_from_object.len(), seq.info.frames);
        assert!(seq.info.frames > 30 && seq.info.frames <= 120);
        assert!(!seq.info.prompt.is_empty());
        assert_eq!(seq.info.plan["object"], seq.info.category.as_str());
        // It exports as a valid core `Sequence` (what the web app plays at a share link) that
        // keeps the simulated object poses and the contact labels.
        let body = interdreamer_train::assets::load_body(&assets).unwrap();
        let exported = interdreamer_train::export::to_sequence(&seq, &body);
        let contact_free = seq.human_contacts.iter().all(|c| c.is_empty());
        match exported {
            Err(_) if contact_free => {}
            Err(e) => panic!("sequence {i} does not export: {e}"),
            Ok(doc) => {
                exported_count += 1;
                if exported_count == 1 {
                    only_unnamed_vertices_touch(&seq, &body);
                }
                let back =
                    interdreamer_core::sequence::Sequence::from_json(&doc.to_json()).unwrap();
                assert_eq!(back, doc);
                assert_eq!(back.frame_count(), seq.info.frames);
                assert_eq!(back.generator.object_motion, "physics");
                assert_eq!(back.object.as_deref(), Some(seq.info.category.as_str()));
                assert!(!back.plan.body_parts.is_empty());
                let last = seq.info.frames - 1;
                let moved = back.world_from_object(last).unwrap().translation;
                let d = (moved - seq.world_from_object[last].translation).abs();
                assert!(d.max_element() < 1e-4);
                let labelled: usize = seq.human_contacts.iter().map(|c| c.len()).sum();
                let kept: usize = back.contacts.iter().map(|c| c.human_vertices.len()).sum();
                assert_eq!(kept, labelled);
            }
        }
        let (split, holdout) = split_of(&seq.info.category, &seq.info.action, 42, i);
        assert_eq!(
            (seq.info.split.as_str(), seq.info.holdout.as_str()),
            (split, holdout)
        );
        for ids in &seq.human_contacts {
            assert!(ids.windows(2).all(|w| w[0] < w[1]));
            assert!(ids.iter().all(|&v| v < 1500));
        }
        for ids in &seq.object_contacts {
            assert!(ids.iter().all(|&v| v < 1024));
        }
    }
    assert!(exported_count >= 1, "no generated sequence exported");
}

/// A sitter's contact can lie wholly outside the nine named parts' masks (the backs of the
/// thighs on a stool's edge); such a sequence used to fail to export ("no contact touches any
/// of the nine named body parts"). It exports, naming the part nearest those vertices.
fn only_unnamed_vertices_touch(seq: &HoiSequence, body: &interdreamer_core::body::BodyModel) {
    use interdreamer_core::body::BodyPart;
    let masks = body.contact.coarse_masks();
    let rest = body.contact.rest_positions();
    let unnamed: Vec<u32> = (0..masks.len() as u32)
        .filter(|&v| masks[v as usize] == 0)
        .collect();
    assert!(
        unnamed.len() > 20,
        "{} vertices outside every part",
        unnamed.len()
    );
    for &v in unnamed.iter().step_by(unnamed.len() / 10) {
        let mut edited = seq.clone();
        for c in &mut edited.human_contacts {
            if !c.is_empty() {
                *c = vec![v];
            }
        }
        let doc = interdreamer_train::export::to_sequence(&edited, body)
            .unwrap_or_else(|e| panic!("vertex {v} alone: {e}"));
        let [part] = doc.plan.body_parts[..] else {
            panic!("vertex {v}: parts {:?}", doc.plan.body_parts);
        };
        // No vertex of another part is nearer than the named part's nearest one.
        let nearest = |p: BodyPart| {
            rest.iter()
                .zip(masks)
                .filter(|(_, m)| *m & p.bit() != 0)
                .map(|(q, _)| q.distance(rest[v as usize]))
                .fold(f32::INFINITY, f32::min)
        };
        let named = nearest(part);
        for other in BodyPart::ALL {
            assert!(
                named <= nearest(other),
                "vertex {v}: {part:?} at {named} m, {other:?} at {} m",
                nearest(other)
            );
        }
    }
}

#[test]
fn the_grammar_crosses_categories_with_every_action_and_holds_out_whole_combinations() {
    let all = combos();
    assert!(all.len() > 150, "only {} combinations", all.len());
    for k in ActionKind::ALL {
        assert!(
            all.iter().any(|(_, a)| *a == k),
            "no category takes {}",
            k.id()
        );
    }
    let cats = &interdreamer_core::object::CATEGORIES;
    let held: Vec<_> = all
        .iter()
        .filter_map(|(c, k)| combo_split(cats[*c].id, k.id()).map(|s| (cats[*c].id, k.id(), s)))
        .collect();
    assert!(held.iter().all(|h| h.2 == "test"));
    assert!(
        held.len() < all.len() / 4,
        "{} of {} held out",
        held.len(),
        all.len()
    );
    // Whole categories are unseen: every combination of one is held out, and they have
    // siblings of the same class in training.
    for unseen in UNSEEN_CATEGORIES {
        let class = interdreamer_core::object::by_id(unseen).unwrap().class;
        assert!(
            all.iter()
                .filter(|(c, _)| cats[*c].id == unseen)
                .all(|(c, k)| combo_split(cats[*c].id, k.id()).is_some())
        );
        assert!(
            cats.iter()
                .any(|c| c.id != unseen && c.class == class && !UNSEEN_CATEGORIES.contains(&c.id))
        );
    }
    // Some combinations of seen categories are held out too.
    assert!(held.iter().any(|h| !UNSEEN_CATEGORIES.contains(&h.0)));
    // A held-out combination is never in train, whatever the seed or index.
    for (c, k, s) in &held {
        let reason = if UNSEEN_CATEGORIES.contains(c) {
            "category"
        } else {
            "combo"
        };
        for seed in 0..3 {
            for i in 0..50 {
                assert_eq!(split_of(c, k, seed, i), (*s, reason));
            }
        }
    }
    // A seen combination sends some sequences to each split (held-out seeds).
    let seen = all
        .iter()
        .find(|(c, k)| combo_split(cats[*c].id, k.id()).is_none())
        .unwrap();
    let splits: std::collections::BTreeSet<_> = (0..200)
        .map(|i| split_of(cats[seen.0].id, seen.1.id(), 7, i).0)
        .collect();
    assert_eq!(splits.len(), 3);
    // Most sequences of seen combinations train.
    let train = (0..1000)
        .filter(|&i| split_of(cats[seen.0].id, seen.1.id(), 7, i).0 == "train")
        .count();
    assert!((800..=900).contains(&train), "{train} of 1000 in train");
}

/// An [`Outcome`] with `grasps` grips, `travel` metres of travel, `contact` contact frames and
/// the object upright at the end.
fn outcome(grasps: usize, travel: f32, contact: usize) -> Outcome {
    Outcome {
        grasps,
        object_travel_m: travel,
        contact_frames: contact,
        object_tilt_deg: Some(2.0),
        object_from_pelvis_m: 2.0,
    }
}

#[test]
fn the_plan_check_names_what_the_physics_failed_to_do() {
    use ActionKind::*;
    for kind in [Carry, Lift, PutDown, Throw, HandOver, Rotate, Pull] {
        assert_eq!(
            plan_check(kind, &outcome(0, 1.0, 40)),
            PlanCheck::NoGrasp,
            "{}",
            kind.id()
        );
        assert_eq!(
            plan_check(kind, &outcome(1, 0.0, 40)),
            PlanCheck::Met,
            "{}",
            kind.id()
        );
    }
    for kind in [Push, Kick] {
        assert_eq!(
            plan_check(kind, &outcome(0, 0.05, 40)),
            PlanCheck::NotMoved,
            "{}",
            kind.id()
        );
        assert_eq!(
            plan_check(kind, &outcome(0, f32::NAN, 40)),
            PlanCheck::NotMoved
        );
        assert_eq!(
            plan_check(kind, &outcome(0, MIN_PUSHED_TRAVEL_M + 0.01, 40)),
            PlanCheck::Met
        );
    }
    // A push needs half a second of contact and leaves the object upright (balls may roll).
    let short = outcome(0, 0.45, MIN_PUSH_CONTACT_FRAMES - 1);
    assert_eq!(plan_check(Push, &short), PlanCheck::Knocked);
    assert_eq!(plan_check(Kick, &short), PlanCheck::Met);
    let mut tipped = outcome(0, 0.6, 60);
    tipped.object_tilt_deg = Some(MAX_PUSHED_TILT_DEG + 5.0);
    assert_eq!(plan_check(Push, &tipped), PlanCheck::Toppled);
    tipped.object_tilt_deg = Some(f32::NAN);
    assert_eq!(plan_check(Push, &tipped), PlanCheck::Toppled);
    tipped.object_tilt_deg = None;
    assert_eq!(plan_check(Push, &tipped), PlanCheck::Met);
    // A pull grips, and then also leaves the object upright.
    tipped.object_tilt_deg = Some(MAX_PUSHED_TILT_DEG + 5.0);
    assert_eq!(plan_check(Pull, &tipped), PlanCheck::NoGrasp);
    tipped.grasps = 2;
    assert_eq!(plan_check(Pull, &tipped), PlanCheck::Toppled);
    tipped.object_tilt_deg = Some(MAX_PUSHED_TILT_DEG - 5.0);
    assert_eq!(plan_check(Pull, &tipped), PlanCheck::Met);
    tipped.grasps = 0;
    // Only a push or a pull claims the object stays upright.
    tipped.object_tilt_deg = Some(MAX_PUSHED_TILT_DEG + 5.0);
    tipped.grasps = 1;
    assert_eq!(plan_check(Rotate, &tipped), PlanCheck::Met);
    assert_eq!(
        plan_check(NoContact, &outcome(0, 0.0, 1)),
        PlanCheck::Touched
    );
    assert_eq!(plan_check(NoContact, &outcome(0, 0.0, 0)), PlanCheck::Met);
    // Left alone, the object stays where it is, upright.
    let mut alone = outcome(0, MIN_PUSHED_TRAVEL_M - 0.01, 0);
    assert_eq!(plan_check(NoContact, &alone), PlanCheck::Met);
    alone.object_tilt_deg = Some(MAX_PUSHED_TILT_DEG + 5.0);
    assert_eq!(plan_check(NoContact, &alone), PlanCheck::Disturbed);
    alone.object_tilt_deg = None;
    alone.object_travel_m = MIN_PUSHED_TRAVEL_M;
    assert_eq!(plan_check(NoContact, &alone), PlanCheck::Disturbed);
    alone.object_travel_m = f32::NAN;
    assert_eq!(plan_check(NoContact, &alone), PlanCheck::Disturbed);
    // A throw lands away from the thrower; other actions make no such claim.
    let mut dropped = outcome(2, 0.6, 40);
    dropped.object_from_pelvis_m = MIN_THROWN_DISTANCE_M - 0.1;
    assert_eq!(plan_check(Throw, &dropped), PlanCheck::Dropped);
    dropped.object_from_pelvis_m = f32::NAN;
    assert_eq!(plan_check(Throw, &dropped), PlanCheck::Dropped);
    dropped.object_from_pelvis_m = MIN_THROWN_DISTANCE_M + 0.1;
    assert_eq!(plan_check(Throw, &dropped), PlanCheck::Met);
    dropped.object_from_pelvis_m = 0.2;
    assert_eq!(plan_check(PutDown, &dropped), PlanCheck::Met);
    assert_eq!(plan_check(Throw, &outcome(0, 0.6, 40)), PlanCheck::NoGrasp);
    // Sitting makes no claim these counts can check.
    assert_eq!(plan_check(Sit, &outcome(0, 0.0, 0)), PlanCheck::Met);
    let ids: std::collections::BTreeSet<_> = [
        PlanCheck::Met,
        PlanCheck::NoGrasp,
        PlanCheck::NotMoved,
        PlanCheck::Knocked,
        PlanCheck::Toppled,
        PlanCheck::Touched,
        PlanCheck::Disturbed,
        PlanCheck::Dropped,
    ]
    .iter()
    .map(|c| c.id())
    .collect();
    assert_eq!(ids.len(), 8);
}

/// The trainer's rollout hooks (`interdreamer-train world-model --select-sequences`,
/// `--rollout-sequences`) on generated sequences: the val rollout score covers every evaluation
/// window and is a deterministic, finite error; own-rollout steps have the network's shapes, and
/// rollouts that drift away (a fresh network's do) give no step.
#[test]
fn rollout_hooks_score_windows_and_draw_steps_after_own_rollouts() {
    use interdreamer_core::world::eval::window_starts;
    use interdreamer_core::world::{ActionVariant, ModelShape};
    use interdreamer_train::world_data::SampleConfig;
    use interdreamer_train::world_job::{RolloutSet, object_cache};
    use interdreamer_train::world_model::{WorldModelDims, WorldModelNet, cpu_device};

    let assets = default_assets_dir();
    let dir = tempfile::tempdir().unwrap();
    let cfg = GenConfig {
        sequences: 8,
        ..config(dir.path(), 2)
    };
    assert_eq!(generate(&assets, &cfg).unwrap(), 8);
    // Half the sequences become val, half train.
    let mut val_windows = 0;
    let shape = ModelShape::ROLLOUT;
    let mut folders: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("info.json").is_file())
        .collect();
    folders.sort();
    for (i, folder) in folders.iter().enumerate() {
        let info = folder.join("info.json");
        let mut value: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&info).unwrap()).unwrap();
        let split = if i % 2 == 0 { "train" } else { "val" };
        value["split"] = split.into();
        std::fs::write(&info, serde_json::to_vec(&value).unwrap()).unwrap();
        if split == "val" {
            let seq = HoiSequence::read_dir(folder).unwrap();
            val_windows += window_starts(&seq, shape.history, 30).len();
        }
    }
    assert!(val_windows > 0);
    let body = interdreamer_train::assets::load_body(&assets).unwrap();
    let objects = object_cache(&assets);
    let variant = ActionVariant::ContactVertices;
    let val = RolloutSet::val(dir.path(), &body, &objects, variant, shape, 10).unwrap();
    assert_eq!(val.windows(), val_windows);
    let dims = WorldModelDims::new(shape.history, shape.future).unwrap();
    let fresh = WorldModelNet::new(dims, &cpu_device(), 3);
    let score = val.mean_trans_err_mm(&fresh).unwrap();
    assert!(score.is_finite() && score > 0.0, "{score} mm");
    assert_eq!(val.mean_trans_err_mm(&fresh).unwrap(), score);
    let other = WorldModelNet::new(dims, &cpu_device(), 4);
    assert_ne!(val.mean_trans_err_mm(&other).unwrap(), score);

    let samples_cfg = SampleConfig {
        shape,
        variant,
        stride: 6,
        keep_static: 1.0,
        history_noise_m: 0.0,
        history_offset_m: 0.0,
        seed: 0,
    };
    let own = RolloutSet::train(dir.path(), &body, &objects, &samples_cfg, 10).unwrap();
    assert!(own.windows() > 0);
    let steps = own.own_rollout_samples(&fresh).unwrap();
    assert!(
        steps.len() < own.windows(),
        "{} of {}",
        steps.len(),
        own.windows()
    );
    for s in &steps {
        assert_eq!(s.object.len(), dims.object_width());
        assert_eq!(s.vertices.len(), s.n * dims.vertex_width());
        assert_eq!(s.target.len(), dims.output_width());
        assert!(s.target.iter().all(|v| v.is_finite()));
    }
}
