//! Interaction retrieval: the contact-map database format, candidate lookup with the class
//! fallback, the 6-DoF fit and the draw in proportion to 1(E_pene = 0) / E_cont.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, BodyPart};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::object::{ObjectClass, ObjectModel};
use interdreamer_core::retrieval::db::{
    CategoryMaps, ContactMap, ContactMapDb, ContactPair, DbError, MAX_PAIRS, mask_of,
};
use interdreamer_core::retrieval::{Fitted, Fitter, choose};
use interdreamer_core::rng::Rng;

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));
const CONTACT_MAPS: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/retrieval/contact_maps.idcm"
));

fn object(id: &str) -> ObjectModel {
    let path = format!(
        "{}/../static/assets/objects/{id}.idob",
        env!("CARGO_MANIFEST_DIR")
    );
    ObjectModel::builtin(id, &std::fs::read(path).expect("object asset")).expect("decodes")
}

fn hands() -> u16 {
    mask_of(&[BodyPart::LeftHand, BodyPart::RightHand])
}

/// A database with one boxsmall record per given parts mask, pairing vertex i with sample i.
fn small_db(body: &BodyModel, object: &ObjectModel, masks: &[u16]) -> ContactMapDb {
    let bb = object.mesh.aabb();
    let mut maps = CategoryMaps {
        category: object.id.clone(),
        class: object.class,
        aabb_min: bb.min,
        aabb_size: bb.size(),
        records: Vec::new(),
    };
    let coarse = body.contact.coarse_masks();
    for (n, &mask) in masks.iter().enumerate() {
        let vertices: Vec<u16> = (0u16..)
            .zip(coarse)
            .filter(|(_, m)| **m & mask != 0)
            .map(|(v, _)| v)
            .take(8)
            .collect();
        let pairs = vertices
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let sample = (i * 97 + n) % object.surface_samples.len();
                ContactPair {
                    human_vertex: v,
                    object_sample: sample as u16,
                    position: maps.quantise(object.surface_samples[sample].point),
                }
            })
            .collect();
        maps.records.push(ContactMap {
            parts: mask,
            source: n as u32,
            frame: 10,
            pairs,
        });
    }
    ContactMapDb {
        body_vertices: body.contact.vertex_count() as u32,
        categories: vec![maps],
    }
}

#[test]
fn the_database_round_trips_and_rejects_damage_with_clear_errors() {
    let body = BodyModel::from_bytes(BODY).expect("body");
    let boxsmall = object("boxsmall");
    let left = mask_of(&[BodyPart::LeftHand]);
    let db = small_db(&body, &boxsmall, &[hands(), left]);
    let bytes = db.encode().expect("encodes");
    assert_eq!(ContactMapDb::decode(&bytes).expect("decodes"), db);

    // Every truncation, and every single flipped byte, is an error, never a panic.
    for n in 0..bytes.len() {
        assert!(
            ContactMapDb::decode(&bytes[..n]).is_err(),
            "truncated to {n}"
        );
    }
    for i in (0..bytes.len()).step_by(7) {
        let mut bad = bytes.clone();
        bad[i] ^= 0x40;
        assert!(ContactMapDb::decode(&bad).is_err(), "byte {i} flipped");
    }
    let mut bad = bytes.clone();
    bad[0] = b'X';
    assert!(matches!(ContactMapDb::decode(&bad), Err(DbError::Corrupt(m)) if m.contains("magic")));

    // A newer version, with a valid checksum, says which version it is.
    let mut newer = db.encode().expect("encodes");
    newer[4] = 2;
    let body_len = newer.len() - 8;
    let sum = {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in &newer[..body_len] {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h
    };
    newer[body_len..].copy_from_slice(&sum.to_le_bytes());
    let err = ContactMapDb::decode(&newer).expect_err("version 2");
    assert!(err.to_string().contains("version 2"), "{err}");

    // Records too long for the format are refused when encoding.
    let mut long = db.clone();
    long.categories[0].records[0].pairs =
        vec![long.categories[0].records[0].pairs[0]; MAX_PAIRS + 1];
    assert!(long.encode().is_err());
}

#[test]
fn the_committed_database_covers_the_training_categories_for_this_body() {
    let body = BodyModel::from_bytes(BODY).expect("body");
    let db = ContactMapDb::decode(CONTACT_MAPS).expect("committed database decodes");
    assert_eq!(db.body_vertices as usize, body.contact.vertex_count());
    assert!(
        db.categories.len() >= 20,
        "{} categories",
        db.categories.len()
    );
    assert!(db.record_count() >= 200, "{} records", db.record_count());
    for c in &db.categories {
        assert!(!c.records.is_empty());
        for r in &c.records {
            assert!(!r.pairs.is_empty() && r.pairs.len() <= MAX_PAIRS);
            assert_ne!(r.parts, 0, "{}: every record names its parts", c.category);
        }
    }
    // Both-hand records of boxes exist (the pick-up of the README's example).
    let boxes = db.category("boxsmall").expect("boxsmall records");
    assert!(boxes.records.iter().any(|r| r.parts == hands()));
    // Every sample id is on the object and its stored position agrees with it.
    let boxsmall = object("boxsmall");
    for r in &boxes.records {
        for p in &r.pairs {
            let exact = boxsmall.surface_samples[usize::from(p.object_sample)].point;
            let stored = boxes.dequantise(p.position);
            assert!(stored.distance(exact) < 0.01, "{stored} vs {exact}");
        }
    }
}

#[test]
fn candidates_match_parts_and_fall_back_to_the_class_on_the_target_surface() {
    let body = BodyModel::from_bytes(BODY).expect("body");
    let boxsmall = object("boxsmall");
    let left = mask_of(&[BodyPart::LeftHand]);
    let right = mask_of(&[BodyPart::RightHand]);
    let db = small_db(&body, &boxsmall, &[hands(), left, hands()]);
    let masks = body.contact.coarse_masks();

    // Exact parts first.
    let both = db
        .candidates(&boxsmall, hands(), masks)
        .expect("candidates");
    assert_eq!(both.len(), 2);
    assert!(both.iter().all(|c| c.parts == hands() && !c.transferred));
    // Own category: the pair's point is the surface sample itself.
    let sample = boxsmall.surface_samples[0].point;
    assert!(both[0].pairs.iter().any(|(_, p)| p.distance(sample) < 1e-6));
    // Only the left hand asked: the left-hand record.
    let l = db.candidates(&boxsmall, left, masks).expect("candidates");
    assert_eq!(l.len(), 1);
    assert_eq!(l[0].parts, left);
    // The right hand alone has no exact record: the records that share it, with their
    // right-hand pairs only.
    let r = db.candidates(&boxsmall, right, masks).expect("candidates");
    assert_eq!(r.len(), 2);
    for c in &r {
        assert!(c.pairs.iter().all(|(v, _)| masks[*v as usize] & right != 0));
    }

    // Another two-handed category with no records of its own borrows boxsmall's, moved onto
    // its own surface.
    let boxlarge = object("boxlarge");
    assert_eq!(boxlarge.class, ObjectClass::TwoHanded);
    let moved = db
        .candidates(&boxlarge, hands(), masks)
        .expect("candidates");
    assert_eq!(moved.len(), 2);
    for c in &moved {
        assert!(c.transferred);
        for (_, p) in &c.pairs {
            assert!(
                boxlarge.signed_distance(*p).abs() < 0.005,
                "{p} is on boxlarge"
            );
        }
    }
    // A class with no records gives nothing.
    let ball = object("basketball");
    assert!(db.candidates(&ball, hands(), masks).expect("ok").is_empty());

    // A database built for another body is refused.
    let mut other = db.clone();
    other.body_vertices += 1;
    assert!(other.candidates(&boxsmall, hands(), masks).is_err());

    // The server's subset: the category's own records, else the class's.
    let own = db.subset_for(Some("boxsmall"), ObjectClass::TwoHanded);
    assert_eq!(own.categories.len(), 1);
    let class = db.subset_for(Some("boxlarge"), ObjectClass::TwoHanded);
    assert_eq!(class.categories[0].category, "boxsmall");
    assert!(
        db.subset_for(None, ObjectClass::Kickable)
            .categories
            .is_empty()
    );
}

/// Body vertices exactly on the object's surface at `truth`: the "hand" of a perfect map.
fn touching(object: &ObjectModel, truth: &RigidTransform) -> (Vec<Vec3>, Vec<(u32, Vec3)>) {
    let samples: Vec<Vec3> = object
        .surface_samples
        .iter()
        .step_by(41)
        .map(|s| s.point)
        .collect();
    let vertices = samples.iter().map(|p| truth.transform_point(*p)).collect();
    let pairs = (0u32..).zip(samples).collect();
    (vertices, pairs)
}

#[test]
fn the_fit_moves_a_grounded_object_only_in_yaw_and_along_the_floor() {
    let boxsmall = object("boxsmall");
    let truth = RigidTransform {
        rotation: Quat::from_rotation_y(0.3),
        translation: Vec3::new(0.4, 0.0, 1.0),
    };
    let (vertices, pairs) = touching(&boxsmall, &truth);
    let intended = RigidTransform {
        rotation: Quat::from_rotation_y(0.1),
        translation: Vec3::new(0.45, 0.0, 0.96),
    };
    let fitter = Fitter::new(&boxsmall, &vertices, intended);
    assert!(fitter.grounded());
    let start_gap = intended.translation.distance(truth.translation);
    let fitted = fitter.fit(&pairs);
    let x = fitted.world_from_object;
    // E_fit holds it back a little; E_cont brings it most of the way.
    let gap = x.translation.distance(truth.translation);
    assert!(gap < 0.25 * start_gap, "from {start_gap} to {gap}");
    let yaw_error = (x.rotation * truth.rotation.inverse()).to_axis_angle().1;
    assert!(yaw_error < 0.03, "yaw error {yaw_error}");
    // Still upright on the floor.
    assert!(x.translation.y.abs() < 1e-5);
    let up = x.rotation * Vec3::Y;
    assert!(up.dot(Vec3::Y) > 0.99999, "tilted: {up}");
    assert!(fitted.contact_energy < 1e-4);
    // E_fit holds the box a little short of the "hand", so a few vertices end up barely past the
    // touching tolerance: at most 1 mm beyond it in all.
    assert!(
        fitted.penetration_energy < 1e-6,
        "{}",
        fitted.penetration_energy
    );
}

#[test]
fn the_fit_recovers_all_six_degrees_in_the_air_and_avoids_penetration() {
    let boxsmall = object("boxsmall");
    let truth = RigidTransform {
        rotation: Quat::from_euler(glam::EulerRot::XYZ, 0.2, -0.4, 0.1),
        translation: Vec3::new(0.0, 1.0, 0.5),
    };
    let (vertices, pairs) = touching(&boxsmall, &truth);
    let intended = RigidTransform {
        rotation: Quat::from_euler(glam::EulerRot::XYZ, 0.1, -0.3, 0.0),
        translation: Vec3::new(0.03, 1.04, 0.48),
    };
    let fitter = Fitter::new(&boxsmall, &vertices, intended);
    assert!(!fitter.grounded());
    let fitted = fitter.fit(&pairs);
    let x = fitted.world_from_object;
    assert!(x.translation.distance(truth.translation) < 0.01);
    assert!((x.rotation * truth.rotation.inverse()).to_axis_angle().1 < 0.05);

    // A body vertex deep inside the box where the pairs would put it: the fit pays to keep it
    // out (penetration energy at the fit is below the one at the pairs' pose).
    let mut with_core = vertices.clone();
    with_core.push(truth.transform_point(boxsmall.mesh.aabb().center()));
    let fitter = Fitter::new(&boxsmall, &with_core, intended);
    let fitted_core = fitter.fit(&pairs);
    let at_truth = fitter.energies(&truth, &pairs);
    assert!(at_truth.penetration_energy > 0.0);
    assert!(fitted_core.penetration_energy < at_truth.penetration_energy);
}

#[test]
fn the_draw_follows_inverse_contact_energy_among_maps_that_do_not_penetrate() {
    let pose = RigidTransform::IDENTITY;
    let f = |contact: f64, pene: f64| Fitted {
        world_from_object: pose,
        contact_energy: contact,
        penetration_energy: pene,
    };
    // A penetrating map with a perfect fit is never drawn; the others 3:1 by 1/E_cont.
    let fitted = [f(1e-4, 0.0), f(1e-9, 0.5), f(3e-4, 0.0)];
    let mut rng = Rng::new(5);
    let mut counts = [0usize; 3];
    let n = 8000;
    for _ in 0..n {
        counts[choose(&fitted, &mut rng)] += 1;
    }
    assert_eq!(counts[1], 0);
    let share = counts[0] as f64 / n as f64;
    assert!((share - 0.75).abs() < 0.03, "share {share}");
    // The same seed draws the same map.
    assert_eq!(
        choose(&fitted, &mut Rng::new(9)),
        choose(&fitted, &mut Rng::new(9))
    );
    // All penetrate: the least penetrating.
    let all = [f(1e-4, 0.3), f(1e-3, 0.1), f(1e-5, 0.2)];
    assert_eq!(choose(&all, &mut Rng::new(1)), 1);
}
