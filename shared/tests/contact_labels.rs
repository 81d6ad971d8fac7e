//! The one contact-label rule (`contact::ContactLabeller`): a body vertex touches within the
//! radius of the object or inside it; an object sample touches within the radius of a touching
//! vertex.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, BodyPart, Pose};
use interdreamer_core::contact::{CONTACT_RADIUS_M, ContactLabeller, touches};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::object::ObjectModel;

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn box_small() -> ObjectModel {
    let path = format!(
        "{}/../static/assets/objects/boxsmall.idob",
        env!("CARGO_MANIFEST_DIR")
    );
    ObjectModel::builtin("boxsmall", &std::fs::read(path).unwrap()).unwrap()
}

/// The lowest right-hand vertex at rest (id, world position).
fn lowest_right_hand_vertex(body: &BodyModel) -> (u32, Vec3) {
    let joints = body.forward_kinematics(&Pose::rest());
    body.contact
        .coarse_part_vertices(BodyPart::RightHand)
        .into_iter()
        .map(|v| (v, body.contact.skin_vertex(&joints, v as usize).unwrap()))
        .min_by(|a, b| a.1.y.total_cmp(&b.1.y))
        .unwrap()
}

/// The box with its top `gap` metres below `p` (negative: `p` is inside), centred under it.
fn box_under(object: &ObjectModel, p: Vec3, gap: f32) -> RigidTransform {
    let aabb = object.mesh.aabb();
    let centre = aabb.center();
    RigidTransform {
        rotation: Quat::IDENTITY,
        translation: Vec3::new(p.x - centre.x, p.y - aabb.max.y - gap, p.z - centre.z),
    }
}

#[test]
fn the_boundary_is_inclusive_and_inside_always_touches() {
    assert!(touches(CONTACT_RADIUS_M, CONTACT_RADIUS_M));
    assert!(touches(-0.5, CONTACT_RADIUS_M));
    assert!(!touches(CONTACT_RADIUS_M + 1e-4, CONTACT_RADIUS_M));
}

#[test]
fn a_hand_vertex_touches_within_the_radius_or_inside_and_not_beyond() {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let object = box_small();
    let (vertex, p) = lowest_right_hand_vertex(&body);
    let mut labeller = ContactLabeller::new(&body, &object);
    let pose = Pose::rest();
    for (gap, expected) in [(0.015, true), (-0.01, true), (0.03, false), (50.0, false)] {
        let labels = labeller.label(&pose, &box_under(&object, p, gap));
        assert_eq!(
            labels.human_vertices.contains(&vertex),
            expected,
            "gap {gap}: {:?}",
            labels.human_vertices
        );
        assert_eq!(!labels.object_points.is_empty(), expected, "gap {gap}");
    }
    // CMD's 3 cm radius reaches the box 2.5 cm below.
    let mut wide = ContactLabeller::with_radius(&body, &object, 0.03);
    let labels = wide.label(&pose, &box_under(&object, p, 0.025));
    assert!(labels.human_vertices.contains(&vertex));
}

#[test]
fn every_label_follows_the_rule_on_both_sides() {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let object = box_small();
    let (_, p) = lowest_right_hand_vertex(&body);
    let pose = Pose::rest();
    let joints = body.forward_kinematics(&pose);
    let skinned: Vec<Vec3> = (0..body.contact.vertex_count())
        .map(|v| body.contact.skin_vertex(&joints, v).unwrap())
        .collect();
    let mut labeller = ContactLabeller::new(&body, &object);
    // The hand pressed 1 cm into the box: several vertices and samples touch.
    let world_from_object = box_under(&object, p, -0.01);
    let labels = labeller.label(&pose, &world_from_object);
    assert!(labels.human_vertices.len() > 1, "{labels:?}");
    let object_from_world = world_from_object.inverse();
    let in_object: Vec<Vec3> = skinned
        .iter()
        .map(|p| object_from_world.transform_point(*p))
        .collect();
    // Body side: exactly the vertices within the radius of the object or inside it.
    for (v, q) in in_object.iter().enumerate() {
        let expected = object.signed_distance(*q) <= CONTACT_RADIUS_M;
        assert_eq!(
            labels.human_vertices.contains(&(v as u32)),
            expected,
            "vertex {v}"
        );
    }
    // Object side: exactly the samples within the radius of a touching vertex.
    for (i, s) in object.surface_samples.iter().enumerate() {
        let expected = labels
            .human_vertices
            .iter()
            .any(|&v| in_object[v as usize].distance(s.point) <= CONTACT_RADIUS_M);
        assert_eq!(
            labels.object_points.contains(&(i as u32)),
            expected,
            "sample {i}"
        );
    }
    assert!(labels.human_vertices.is_sorted() && labels.object_points.is_sorted());
}

#[test]
fn labels_of_an_already_skinned_mesh_are_the_labels_of_its_pose() {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let object = box_small();
    let (_, p) = lowest_right_hand_vertex(&body);
    let mut pose = Pose::rest();
    pose.local_rotations[21] = Quat::from_rotation_z(0.4);
    pose.root_translation = Vec3::new(0.01, -0.02, 0.0);
    let world_from_object = box_under(&object, p, -0.005);
    let mut labeller = ContactLabeller::new(&body, &object);
    let from_pose = labeller.label(&pose, &world_from_object);
    assert!(!from_pose.human_vertices.is_empty(), "{from_pose:?}");
    let skinned = labeller.skinned().to_vec();
    // Another frame in between, so that the buffer holds something else.
    let elsewhere = labeller.label(&Pose::rest(), &box_under(&object, p, 50.0));
    assert!(elsewhere.human_vertices.is_empty());
    assert_eq!(
        labeller.label_skinned(&skinned, &world_from_object),
        from_pose
    );
    // A buffer of another body's length labels nothing.
    let short = labeller.label_skinned(&skinned[1..], &world_from_object);
    assert!(short.human_vertices.is_empty() && short.object_points.is_empty());
}
