//! The interaction metrics on hand-placed scenes, against a brute-force reading of their
//! definitions: the hold gap is the distance from the nearest holding vertex to the object, and
//! Pene. counts the object's samples inside the posed body.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, BodyPart, Pose};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::metrics::interaction::interaction_metrics;
use interdreamer_core::motion::{ContactInterval, ContactKind};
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

/// The box with its centre at `at` (world).
fn box_at(object: &ObjectModel, at: Vec3) -> RigidTransform {
    RigidTransform {
        rotation: Quat::IDENTITY,
        translation: at - object.mesh.aabb().center(),
    }
}

#[test]
fn the_hold_gap_is_the_nearest_holding_vertex_distance_at_every_range() {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let object = box_small();
    let joints = body.forward_kinematics(&Pose::rest());
    let hand: Vec<Vec3> = body
        .contact
        .coarse_part_vertices(BodyPart::RightHand)
        .into_iter()
        .map(|v| body.contact.skin_vertex(&joints, v as usize).unwrap())
        .collect();
    let palm = hand.iter().copied().sum::<Vec3>() / hand.len() as f32;
    // From a few centimetres off to a forearm away, and beyond the exact range (the
    // metric then takes the distance to the box's bounding sphere).
    let offsets = [0.05, 0.2, 0.45, 0.8, 1.5];
    let aabb = object.mesh.aabb();
    let radius = aabb.size().length() * 0.5;
    for along in offsets {
        let at = palm + Vec3::new(0.0, -along - 0.5 * aabb.size().y, 0.0);
        let pose = box_at(&object, at);
        let frames = 3;
        let interval = ContactInterval {
            parts: vec![BodyPart::RightHand],
            start_frame: 0,
            end_frame: frames,
            kind: ContactKind::Hold,
        };
        let m = interaction_metrics(
            &body,
            &object,
            &vec![Pose::rest(); frames],
            &vec![pose; frames],
            &[interval],
        )
        .unwrap();
        let object_from_world = pose.inverse();
        let want = hand
            .iter()
            .map(|p| {
                let from_centre = p.distance(at);
                if from_centre > radius + 0.5 {
                    from_centre - radius
                } else {
                    object
                        .signed_distance(object_from_world.transform_point(*p))
                        .max(0.0)
                }
            })
            .fold(f32::INFINITY, f32::min);
        assert_eq!(m.hold_gaps_m.len(), frames, "{along}");
        for gap in &m.hold_gaps_m {
            assert_eq!(*gap, want, "box {along} m below the palm");
        }
        assert!(want > 0.0 && want.is_finite(), "{along}: {want}");
    }
}

#[test]
fn pene_counts_the_object_samples_inside_the_posed_body() {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let object = box_small();
    let joints = body.forward_kinematics(&Pose::rest());
    let sdf = body.posed_sdf(&joints).unwrap();
    let chest = joints.world_positions[9];
    // The box pushed into the chest, then moved out of the body to the front.
    let mut last = f32::INFINITY;
    for forward in [0.0, 0.08, 0.16, 0.6] {
        let pose = box_at(&object, chest + Vec3::new(0.0, 0.0, forward));
        let m = interaction_metrics(&body, &object, &[Pose::rest()], &[pose], &[]).unwrap();
        let samples = object.sample_points();
        let inside = samples
            .iter()
            .filter(|s| sdf.signed_distance(pose.transform_point(**s)) <= 0.0)
            .count();
        let want = 100.0 * inside as f32 / samples.len() as f32;
        assert!(
            (m.penetration_pct - want).abs() < 1e-4,
            "{forward}: {} against {want}",
            m.penetration_pct
        );
        assert!(
            m.penetration_pct <= last,
            "{forward}: Pene. grew as the box left the body"
        );
        last = m.penetration_pct;
    }
    assert_eq!(last, 0.0);
}
