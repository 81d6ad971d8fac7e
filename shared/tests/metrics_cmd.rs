//! CMD's ingredients: per-part contact fractions at 3 cm, the distance between two maps, and the
//! prompt lists the evaluations read.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, BodyPart, JOINT_COUNT, Pose};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::metrics::interaction::{
    PromptListError, contact_map_distance, parse_prompt_list, part_contact_fractions,
};
use interdreamer_core::object::ObjectModel;

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

#[test]
fn a_part_counts_in_the_frames_it_is_within_three_centimetres() {
    let body = BodyModel::from_bytes(BODY).expect("body");
    let path = format!(
        "{}/../static/assets/objects/boxsmall.idob",
        env!("CARGO_MANIFEST_DIR")
    );
    let object = ObjectModel::builtin("boxsmall", &std::fs::read(path).unwrap()).unwrap();
    let pose = Pose::rest();
    let joints = body.forward_kinematics(&pose);
    // The lowest right-hand vertex, and the box placed with its top 2.5 cm below it (in reach)
    // or 4 cm below it (out of reach), or far away.
    let (vertex, p) = body
        .contact
        .coarse_part_vertices(BodyPart::RightHand)
        .into_iter()
        .map(|v| {
            (
                v as usize,
                body.contact.skin_vertex(&joints, v as usize).unwrap(),
            )
        })
        .min_by(|a, b| a.1.y.total_cmp(&b.1.y))
        .unwrap();
    let label = usize::from(body.contact.part_labels()[vertex]);
    let top = object.mesh.aabb().max.y;
    let centre = object.mesh.aabb().center();
    let under = |gap: f32| RigidTransform {
        rotation: Quat::IDENTITY,
        translation: Vec3::new(p.x - centre.x, p.y - top - gap, p.z - centre.z),
    };
    let far = RigidTransform {
        rotation: Quat::IDENTITY,
        translation: Vec3::new(50.0, 0.0, 50.0),
    };
    let poses = vec![pose; 4];
    let path = [under(0.025), under(0.04), far, under(0.0)];
    let fractions = part_contact_fractions(&body, &object, &poses, &path).unwrap();
    // In contact in frames 0 and 3: half of the frames.
    assert_eq!(fractions[label], 0.5, "{fractions:?}");
    // Nothing touches a box 50 m away, and the feet never touch a box at hand height.
    let none = part_contact_fractions(&body, &object, &poses[..1], &[far]).unwrap();
    assert_eq!(none, [0.0; JOINT_COUNT]);
    assert_eq!(
        fractions[7] + fractions[8] + fractions[10] + fractions[11],
        0.0
    );

    // CMD: the mean over 24 parts of |p − p_gt|.
    assert_eq!(contact_map_distance(&fractions, &fractions), 0.0);
    let d = contact_map_distance(&fractions, &none);
    let expected = fractions.iter().sum::<f32>() / JOINT_COUNT as f32;
    assert!((d - expected).abs() < 1e-6);
    assert!(d >= 0.5 / JOINT_COUNT as f32);
}

#[test]
fn prompt_lists_are_json_lines_or_plain_lines() {
    let jsonl =
        "{\"text\": \"lift the box\", \"object\": \"boxsmall\"}\n\n{\"text\": \"kick the ball\"}\n";
    assert_eq!(
        parse_prompt_list(jsonl).unwrap(),
        ["lift the box", "kick the ball"]
    );
    assert_eq!(
        parse_prompt_list("  sit on the stool \npush the table\n").unwrap(),
        ["sit on the stool", "push the table"]
    );
    assert_eq!(parse_prompt_list(" \n\n"), Err(PromptListError::Empty));
    assert!(matches!(
        parse_prompt_list("ok\n{\"text\": 3}\n"),
        Err(PromptListError::Line { line: 2, .. })
    ));
    assert!(matches!(
        parse_prompt_list("{not json\n"),
        Err(PromptListError::Line { line: 1, .. })
    ));
}
