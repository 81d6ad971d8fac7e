//! A plan without an object through the pipeline: the motion goes straight to a sequence with no
//! object track and no contacts, the sequence round-trips and exports, its quality is its steps'
//! own checks, and version 1 sequences (which always had an object) still read.

use interdreamer_core::body::BodyModel;
use interdreamer_core::export::sequence_to_glb;
use interdreamer_core::nn::OnnxModel;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::optim::OptimConfig;
use interdreamer_core::pipeline::{Generated, Stage, WorldModels, generate, quality, score};
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::sequence::{SEQUENCE_VERSION, Sequence, SequenceError};
use interdreamer_core::world::{ActionVariant, ModelShape, StepPredictor};

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));
const ROLLOUT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/models/world_contact_vertices_h4f12.onnx"
));

fn body() -> BodyModel {
    BodyModel::from_bytes(BODY).expect("body asset")
}

fn object(id: &str) -> ObjectModel {
    let path = format!(
        "{}/../static/assets/objects/{id}.idob",
        env!("CARGO_MANIFEST_DIR")
    );
    ObjectModel::builtin(id, &std::fs::read(path).expect("object asset")).expect("decodes")
}

fn run(
    text: &str,
    seed: u64,
    body: &BodyModel,
    object: Option<&ObjectModel>,
) -> Result<(Generated, Vec<Stage>), String> {
    let rollout = OnnxModel::from_bytes(ROLLOUT, ModelShape::ROLLOUT).expect("rollout model");
    let plan = plan_builtin(text).expect(text);
    let mut stages = Vec::new();
    let generated = generate(
        text,
        seed,
        &plan,
        body,
        object,
        None,
        WorldModels {
            variant: ActionVariant::ContactVertices,
            initial: None,
            rollout: &rollout as &dyn StepPredictor,
        },
        OptimConfig::default(),
        &mut |s| stages.push(s),
    )
    .map_err(|e| e.to_string())?;
    Ok((generated, stages))
}

#[test]
fn a_plan_without_an_object_makes_a_sequence_without_one() {
    let body = body();
    let text = "a person dances, then does jumping jacks and bows";
    let (g, stages) = run(text, 5, &body, None).expect("generates");
    assert_eq!(stages, [Stage::Motion, Stage::Retrieval, Stage::Sequence]);
    let seq = &g.sequence;
    assert_eq!(seq.version, SEQUENCE_VERSION);
    assert_eq!(seq.object, None);
    assert!(seq.object_poses.is_empty());
    assert_eq!(seq.generator.object_motion, "none");
    assert_eq!(seq.generator.initial_object_pose, None);
    assert_eq!(seq.contacts.len(), seq.frame_count());
    assert!(seq.contacts.iter().all(|c| c.human_vertices.is_empty()));
    assert!(seq.frame_count() > 150, "{} frames", seq.frame_count());
    let json = seq.to_json();
    assert!(json.contains("\"object\":null"));
    let back = Sequence::from_json(&json).expect("reads back");
    assert_eq!(back.to_json(), json, "round-trips byte for byte");
    // The same text and seed give the same sequence.
    let (again, _) = run(text, 5, &body, None).expect("generates");
    assert_eq!(again.sequence.fingerprint(), seq.fingerprint());
    // Its quality is the steps' own checks: all pass, with no interaction gates.
    let metrics = score(&body, None, &g).expect("scores");
    let q = quality(&body, None, &g.sequence.plan, &g, &metrics);
    assert!(q.gates.is_empty());
    assert_eq!(q.outcomes.len(), g.sequence.plan.actions.len());
    assert!(q.ok, "{:?}", q.failures());
}

#[test]
fn the_object_given_must_match_the_plan() {
    let body = body();
    let chair = object("chairwood");
    let err = run("a person is dancing", 1, &body, Some(&chair)).expect_err("refused");
    assert!(err.contains("disagree"), "{err}");
    let err = run("a person sits on the wooden chair", 1, &body, None).expect_err("refused");
    assert!(err.contains("disagree"), "{err}");
}

#[test]
fn a_sequence_without_an_object_exports_a_glb_of_the_body_alone() {
    let body = body();
    let (g, _) = run("a person waves with the right hand", 2, &body, None).expect("generates");
    let glb = sequence_to_glb(&g.sequence, &body, None).expect("exports");
    let json_len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
    let doc: serde_json::Value =
        serde_json::from_slice(&glb[20..20 + json_len]).expect("the GLB's JSON chunk");
    assert_eq!(doc["meshes"].as_array().map(Vec::len), Some(1));
    assert_eq!(doc["scenes"][0]["nodes"].as_array().map(Vec::len), Some(2));
    // An object given for a sequence without one is refused, and the other way round.
    assert!(sequence_to_glb(&g.sequence, &body, Some(&object("boxsmall"))).is_err());
}

#[test]
fn version_1_sequences_still_read_and_unknown_versions_do_not() {
    let body = body();
    let (g, _) = run("a person sits down on the floor", 3, &body, None).expect("generates");
    let json = g.sequence.to_json();
    // A version 1 document must have an object; this one has none.
    let v1 = json.replacen("\"version\":2", "\"version\":1", 1);
    assert!(matches!(
        Sequence::from_json(&v1),
        Err(SequenceError::Invalid(_))
    ));
    let v3 = json.replacen("\"version\":2", "\"version\":3", 1);
    assert!(matches!(
        Sequence::from_json(&v3),
        Err(SequenceError::Version(3))
    ));
    // A version 1 document with an object (as earlier builds wrote them) reads.
    let stored = include_str!("data/sequence_v1.json");
    let old = Sequence::from_json(stored).expect("a version 1 sequence reads");
    assert_eq!(old.version, 1);
    assert!(old.object.is_some());
    assert_eq!(old.object_poses.len(), old.frame_count());
}

#[test]
fn every_line_of_the_wide_set_generates_a_sequence() {
    const WIDE: &str = include_str!("../src/plan/eval_wide.jsonl");
    const MAPS: &[u8] = include_bytes!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../static/assets/retrieval/contact_maps.idcm"
    ));
    let body = body();
    let maps = interdreamer_core::retrieval::ContactMapDb::decode(MAPS).expect("contact maps");
    let rollout = OnnxModel::from_bytes(ROLLOUT, ModelShape::ROLLOUT).expect("rollout model");
    let mut objects: std::collections::BTreeMap<String, ObjectModel> = Default::default();
    let lines = interdreamer_core::plan::parse_eval_jsonl(WIDE).expect("parses");
    let mut without_object = 0;
    for line in &lines {
        let plan = plan_builtin(&line.text).expect(&line.text);
        let object = plan.object.as_deref().map(|id| {
            objects
                .entry(id.to_string())
                .or_insert_with(|| object(id))
                .clone()
        });
        without_object += usize::from(object.is_none());
        let g = generate(
            &line.text,
            1,
            &plan,
            &body,
            object.as_ref(),
            Some(&maps),
            WorldModels {
                variant: ActionVariant::ContactVertices,
                initial: None,
                rollout: &rollout as &dyn StepPredictor,
            },
            OptimConfig::default(),
            &mut |_| {},
        )
        .unwrap_or_else(|e| panic!("{}: {e}", line.text));
        assert!(g.sequence.frame_count() > 10, "{}", line.text);
        assert!(
            Sequence::from_json(&g.sequence.to_json()).is_ok(),
            "{}",
            line.text
        );
    }
    assert!(
        without_object >= 50,
        "{without_object} sequences without an object"
    );
}
