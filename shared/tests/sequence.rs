//! The `Sequence` document: exact round trips, quantisation, and clear errors for bad documents.

use interdreamer_core::body::BodyModel;
use interdreamer_core::motion::{ObjectSpec, Rig, synthesize};
use interdreamer_core::object::by_id;
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::sequence::{
    FrameContacts, Generator, MAX_SEED, MAX_SEQUENCE_BYTES, SEQUENCE_VERSION, Sequence,
    SequenceError,
};

const ASSET: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));
const PROMPT: &str = "a person picks up the small box with both hands and carries it to the left";

fn sequence(seed: u64) -> (Sequence, interdreamer_core::motion::HumanMotion) {
    let body = BodyModel::from_bytes(ASSET).expect("body");
    let rig = Rig::for_body(&body).expect("rig");
    let plan = plan_builtin(PROMPT).expect("plans");
    let spec = ObjectSpec::from_category(by_id(plan.object_id()).expect("category"));
    let motion = synthesize(&plan, &rig, &spec, seed).expect("synthesises");
    let generator = Generator {
        name: "interdreamer".into(),
        version: "test".into(),
        object_motion: "intended".into(),
        initial_object_pose: None,
    };
    let seq =
        Sequence::from_motion(PROMPT, seed, &plan, &motion, &body.name, generator).expect("valid");
    (seq, motion)
}

#[test]
fn a_sequence_round_trips_exactly_and_byte_for_byte() {
    let (seq, motion) = sequence(3);
    assert_eq!(seq.version, SEQUENCE_VERSION);
    assert_eq!(seq.frame_count(), motion.frame_count());
    let json = seq.to_json();
    let back = Sequence::from_json(&json).expect("reads back");
    assert_eq!(back, seq);
    assert_eq!(back.to_json(), json, "writing again changes the bytes");
    // Quantised to 1e-5, and within that of the motion.
    for f in [0, seq.frame_count() / 2, seq.frame_count() - 1] {
        let pose = back.pose(f).expect("frame");
        for (a, b) in pose
            .local_rotations
            .iter()
            .zip(&motion.poses[f].local_rotations)
        {
            let b = if a.dot(*b) < 0.0 { -*b } else { *b };
            assert!((*a - b).length() < 2e-5, "frame {f}");
            for v in a.to_array() {
                assert_eq!((v * 1e5).round() / 1e5, v, "{v} is not quantised");
            }
        }
        assert!(
            (pose.root_translation - motion.poses[f].root_translation)
                .abs()
                .max_element()
                < 1e-5
        );
        let o = back.world_from_object(f).expect("frame");
        assert!(
            (o.translation - motion.intended_world_from_object[f].translation)
                .abs()
                .max_element()
                < 1e-5
        );
    }
    // Played back, it is the motion again (within the quantum).
    let played = back.to_motion();
    assert_eq!(played.frame_count(), motion.frame_count());
    assert_eq!(
        played.intended_world_from_object.len(),
        motion.frame_count()
    );
    assert!(played.steps.is_empty());
    for f in 0..motion.frame_count() {
        let d = played.poses[f].root_translation - motion.poses[f].root_translation;
        assert!(d.abs().max_element() < 1e-5, "frame {f}");
    }
    // The same inputs give the same document; another seed another.
    assert_eq!(sequence(3).0.to_json(), json);
    assert_ne!(sequence(4).0.to_json(), json);
}

fn with(json: &str, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(json).expect("json");
    edit(&mut v);
    v.to_string()
}

#[test]
fn bad_documents_are_clear_errors() {
    let (seq, _) = sequence(1);
    let json = seq.to_json();
    let err = |s: &str| Sequence::from_json(s).expect_err("must be refused");
    assert!(matches!(err("not json"), SequenceError::Json(_)));
    assert!(matches!(err("{}"), SequenceError::Json(_)));
    assert_eq!(
        err(&with(&json, |v| v["version"] = 99.into())),
        SequenceError::Version(99)
    );
    assert!(matches!(
        err(&with(&json, |v| v["fps"] = 25.into())),
        SequenceError::Invalid(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| v["seed"] = (MAX_SEED + 1).into())),
        SequenceError::Invalid(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| v["extra"] = 1.into())),
        SequenceError::Json(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| {
            v["object_poses"].as_array_mut().expect("array").pop();
        })),
        SequenceError::Invalid(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| v["human"] = serde_json::json!([]))),
        SequenceError::Invalid(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| v["human"][0]["rotations"][3] =
            serde_json::json!([0.0, 0.0, 0.0, 2.0]))),
        SequenceError::Invalid(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| v["human"][0]["rotations"]
            .as_array_mut()
            .expect("array")
            .truncate(23))),
        SequenceError::Invalid(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| v["object_poses"][2]["translation"][1] =
            1e9.into())),
        SequenceError::Invalid(_)
    ));
    let unsorted = FrameContacts {
        human_vertices: vec![5, 3],
        object_points: vec![],
    };
    assert!(matches!(
        err(&with(&json, |v| v["contacts"][0] =
            serde_json::to_value(&unsorted).expect("value"))),
        SequenceError::Invalid(_)
    ));
    assert!(matches!(
        err(&with(&json, |v| v["plan"]["object"] = "spaceship".into())),
        SequenceError::Invalid(_)
    ));
    // Too large, and absurdly deep, without panicking.
    let big = " ".repeat(MAX_SEQUENCE_BYTES + 1);
    assert_eq!(err(&big), SequenceError::TooLarge(MAX_SEQUENCE_BYTES + 1));
    let deep = "[".repeat(100_000);
    assert!(matches!(err(&deep), SequenceError::Json(_)));
}

#[test]
fn documents_over_the_frame_text_and_contact_limits_are_refused_by_name() {
    let (seq, _) = sequence(1);
    let json = seq.to_json();
    let err = |s: &str| match Sequence::from_json(s) {
        Err(SequenceError::Invalid(message)) => message,
        other => panic!("not refused as invalid: {other:?}"),
    };
    // MAX_FRAMES + 1 frames, written as compactly as JSON allows so that the document stays
    // under the byte limit and the frame limit is what refuses it.
    let frames = interdreamer_core::motion::MAX_FRAMES + 1;
    let long = with(&json, |v| {
        let mut frame = v["human"][0].clone();
        frame["rotations"] = serde_json::json!(vec![[0, 0, 0, 1]; 24]);
        frame["root_translation"] = serde_json::json!([0, 1, 0]);
        v["human"] = serde_json::Value::Array(vec![frame; frames]);
        let pose = serde_json::json!({"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]});
        v["object_poses"] = serde_json::Value::Array(vec![pose; frames]);
        let none = serde_json::json!({"human_vertices": [], "object_points": []});
        v["contacts"] = serde_json::Value::Array(vec![none; frames]);
    });
    assert!(long.len() < MAX_SEQUENCE_BYTES, "{} bytes", long.len());
    let message = err(&long);
    assert!(message.contains(&format!("{frames} frames")), "{message}");
    // A prompt over the text limit.
    let prompt = "a".repeat(interdreamer_core::sequence::MAX_TEXT_CHARS + 1);
    let message = err(&with(&json, |v| v["prompt"] = prompt.into()));
    assert!(message.contains("longer than"), "{message}");
    // More contact indices in a frame than the limit.
    let many: Vec<u32> = (0..=interdreamer_core::sequence::MAX_CONTACTS_PER_FRAME as u32).collect();
    let message = err(&with(&json, |v| {
        v["contacts"][0]["object_points"] = serde_json::json!(many)
    }));
    assert!(!message.is_empty());
}
