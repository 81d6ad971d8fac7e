//! Every catalogue category's processed mesh (static/assets/objects/<id>.idob): it loads, has
//! the catalogue size, is closed with a correct SDF sign, and its SDF matches brute force.

#[path = "geometry_common.rs"]
mod common;

use common::{brute_distance, winding_number};
use glam::Vec3;
use interdreamer_core::geometry::check_topology;
use interdreamer_core::object::{
    AssetError, CATEGORIES, ObjectModel, SURFACE_SAMPLE_COUNT, decode_asset, encode_asset,
};
use interdreamer_core::rng::Rng;

fn asset_bytes(id: &str) -> Vec<u8> {
    let path = format!(
        "{}/../static/assets/objects/{id}.idob",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn load(id: &str) -> ObjectModel {
    ObjectModel::builtin(id, &asset_bytes(id)).unwrap_or_else(|e| panic!("{id}: {e}"))
}

#[test]
fn every_category_loads_with_its_catalogue_size_upright_on_the_floor() {
    for (i, c) in CATEGORIES.iter().enumerate() {
        let m = load(c.id);
        assert_eq!(m.category, Some(i));
        assert_eq!(m.class, c.class);
        let bb = m.mesh.aabb();
        for a in 0..3 {
            assert!(
                (bb.size()[a] - c.size[a]).abs() < 2e-3,
                "{}: size {} vs {:?}",
                c.id,
                bb.size(),
                c.size
            );
        }
        assert!(bb.min.y.abs() < 1e-3, "{}: bottom at {}", c.id, bb.min.y);
        assert!(
            bb.center().x.abs() < 1e-3 && bb.center().z.abs() < 1e-3,
            "{}",
            c.id
        );
        let topology = check_topology(&m.mesh);
        assert!(topology.is_closed_manifold(), "{}: {topology}", c.id);
        let t = m.mesh.triangles().len();
        assert!((100..=2000).contains(&t), "{}: {t} triangles", c.id);
        assert_eq!(m.surface_samples.len(), SURFACE_SAMPLE_COUNT);
        // Closed and outward: positive volume, no more than the box.
        let v = m.mesh.volume();
        assert!(
            v > 0.0 && v <= c.size.iter().product::<f32>() * 1.01,
            "{}: volume {v}",
            c.id
        );
    }
}

#[test]
fn sdf_sign_is_right_one_centimetre_out_and_in_along_the_normal() {
    for c in &CATEGORIES {
        let m = load(c.id);
        let (mut wrong, mut outside, mut inside) = (0, 0, 0);
        for s in &m.surface_samples {
            // The winding number (an independent oracle) says where each probe really is: 1 cm
            // in leaves a part thinner than 2 cm, 1 cm out can enter a neighbouring part.
            for probe in [s.point + s.normal * 0.01, s.point - s.normal * 0.01] {
                let w = winding_number(&m.mesh, probe);
                if (w - 0.5).abs() < 0.25 {
                    continue;
                }
                if w > 0.5 {
                    inside += 1;
                } else {
                    outside += 1;
                }
                if (m.sdf.signed_distance(probe) < 0.0) != (w > 0.5) {
                    wrong += 1;
                }
            }
        }
        // Every asset is a closed 2-manifold (see the topology test), so the pseudo-normal
        // sign is exact: no probe may be wrong.
        assert_eq!(wrong, 0, "{}: {wrong} probes with the wrong sign", c.id);
        assert!(
            outside > SURFACE_SAMPLE_COUNT / 2,
            "{}: only {outside} probes outside",
            c.id
        );
        assert!(inside > 0, "{}: no probe inside", c.id);
    }
}

#[test]
fn sdf_sign_agrees_with_the_winding_number_and_distance_with_brute_force() {
    let mut rng = Rng::new(11);
    for c in &CATEGORIES {
        let m = load(c.id);
        let bb = m.mesh.aabb();
        let lo = bb.min - Vec3::splat(0.2);
        let hi = bb.max + Vec3::splat(0.2);
        let mut checked = 0;
        let mut worst = 0.0f32;
        while checked < 60 {
            let p = Vec3::new(
                rng.range_f32(lo.x, hi.x),
                rng.range_f32(lo.y, hi.y),
                rng.range_f32(lo.z, hi.z),
            );
            let brute = brute_distance(&m.mesh, p);
            if brute > 0.2 {
                continue;
            }
            checked += 1;
            let d = m.sdf.signed_distance(p);
            worst = worst.max((d.abs() - brute).abs());
            if brute > 2e-3 {
                let inside = winding_number(&m.mesh, p) > 0.5;
                assert_eq!(d < 0.0, inside, "{}: sign at {p} (d = {d})", c.id);
            }
        }
        assert!(worst < 5e-3, "{}: distance error {worst}", c.id);
    }
}

#[test]
fn closest_points_lie_on_the_surface_with_the_surface_normal() {
    for c in CATEGORIES.iter().step_by(3) {
        let m = load(c.id);
        for s in m.surface_samples.iter().step_by(16) {
            let p = s.point + s.normal * 0.05;
            let pr = m.sdf.project(p);
            assert!(m.sdf.signed_distance(pr.point).abs() < 1e-4, "{}", c.id);
            assert!(
                (pr.distance.abs() - (p - pr.point).length()).abs() < 1e-5,
                "{}",
                c.id
            );
            assert!((pr.normal.length() - 1.0).abs() < 1e-4);
            // The normal is outward: it points towards an outside query, away from an inside one.
            assert!(
                pr.normal.dot(p - pr.point) * pr.distance.signum() > 0.0,
                "{}",
                c.id
            );
        }
    }
}

#[test]
fn encoding_is_deterministic_and_round_trips() {
    let bytes = asset_bytes("boxsmall");
    let decoded = decode_asset(&bytes).unwrap();
    let again = encode_asset(&decoded.id, &decoded.mesh).unwrap();
    assert_eq!(
        decode_asset(&again).unwrap().mesh.triangles(),
        decoded.mesh.triangles()
    );
    let d2 = decode_asset(&again).unwrap();
    for (a, b) in decoded.mesh.positions().iter().zip(d2.mesh.positions()) {
        assert!((*a - *b).length() < 1e-5);
    }
    assert_eq!(encode_asset(&d2.id, &d2.mesh).unwrap(), again);
    let a = load("chairwood");
    let b = load("chairwood");
    assert_eq!(a.surface_samples, b.surface_samples);
}

#[test]
fn corrupt_asset_bytes_give_errors_not_panics() {
    let bytes = asset_bytes("keyboard");
    for n in [0, 3, 4, 9, 20, 40, bytes.len() / 2, bytes.len() - 1] {
        assert!(decode_asset(&bytes[..n]).is_err(), "truncated at {n}");
    }
    let mut bad = bytes.clone();
    bad[0] = b'X';
    assert_eq!(decode_asset(&bad).unwrap_err(), AssetError::BadMagic);
    let mut bad = bytes.clone();
    bad[4] = 9;
    assert_eq!(
        decode_asset(&bad).unwrap_err(),
        AssetError::UnsupportedVersion(9)
    );
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x55;
    assert_eq!(decode_asset(&bad).unwrap_err(), AssetError::BadChecksum);
    let mut long = bytes.clone();
    long.push(0);
    assert!(matches!(
        decode_asset(&long),
        Err(AssetError::TrailingBytes(1))
    ));
    // Random flips anywhere never panic.
    let mut rng = Rng::new(5);
    for _ in 0..300 {
        let mut b = bytes.clone();
        let i = rng.below(b.len());
        b[i] = rng.next_u64() as u8;
        let cut = rng.below(b.len() + 1);
        let _ = decode_asset(&b[..cut]);
        let _ = ObjectModel::from_asset_bytes(&b);
    }
    assert!(ObjectModel::builtin("stool", &bytes).is_err());
}

/// The fast grid SDF meets the same bars as the exact one on every category: the sign at probes
/// 1 cm out and in (against the winding number), the distance against brute force within 20 cm,
/// and agreement with the exact SDF (distance, sign, closest point) at thousands of points.
#[test]
fn grid_sdf_meets_the_exact_sdf_bars_on_every_category() {
    let mut rng = Rng::new(23);
    for c in &CATEGORIES {
        let m = load(c.id);
        let grid = m.grid();
        let mut wrong = 0;
        for s in &m.surface_samples {
            for probe in [s.point + s.normal * 0.01, s.point - s.normal * 0.01] {
                let w = winding_number(&m.mesh, probe);
                if (w - 0.5).abs() < 0.25 {
                    continue;
                }
                let d = grid.signed_distance(probe).expect("probe inside the grid");
                if (d < 0.0) != (w > 0.5) {
                    wrong += 1;
                }
            }
        }
        assert_eq!(
            wrong, 0,
            "{}: {wrong} probes with the wrong grid sign",
            c.id
        );

        let bb = m.mesh.aabb();
        let lo = bb.min - Vec3::splat(0.2);
        let hi = bb.max + Vec3::splat(0.2);
        let (mut brute_checked, mut worst_brute, mut worst_exact) = (0, 0.0f32, 0.0f32);
        for i in 0..3000 {
            let p = Vec3::new(
                rng.range_f32(lo.x, hi.x),
                rng.range_f32(lo.y, hi.y),
                rng.range_f32(lo.z, hi.z),
            );
            let exact = m.sdf.project(p);
            let s = grid.sample(p).expect("within the grid");
            worst_exact = worst_exact.max((s.distance - exact.distance).abs());
            if exact.distance.abs() > 1e-3 {
                assert_eq!(s.distance < 0.0, exact.is_inside, "{}: sign at {p}", c.id);
            }
            // The closest point is on the surface and as far as the distance says.
            assert!(
                (p.distance(s.closest) - s.distance.abs()).abs() < 1e-4,
                "{}",
                c.id
            );
            if i % 25 == 0 {
                let brute = brute_distance(&m.mesh, p);
                if brute <= 0.2 {
                    brute_checked += 1;
                    worst_brute = worst_brute.max((s.distance.abs() - brute).abs());
                }
            }
        }
        assert!(brute_checked > 20, "{}", c.id);
        // Beyond the grid the model's queries fall back to the exact SDF.
        let far = bb.max + Vec3::splat(1.0);
        assert!(grid.sample(far).is_none());
        assert_eq!(m.signed_distance(far), m.sdf.signed_distance(far));
        assert_eq!(m.project(far), m.sdf.project(far));
        let near = m.surface_samples[0].point + m.surface_samples[0].normal * 0.05;
        assert_eq!(
            m.signed_distance(near),
            grid.signed_distance(near).expect("in the grid")
        );
        assert!(
            worst_brute < 5e-3,
            "{}: grid error against brute force {worst_brute}",
            c.id
        );
        assert!(
            worst_exact < 5e-3,
            "{}: grid error against the exact SDF {worst_exact}",
            c.id
        );
    }
}

/// Chairs face +Z (their backrest is behind the seat), which the motion synthesiser relies on to
/// sit down facing away from the backrest.
#[test]
fn chairs_face_forward_with_the_backrest_behind() {
    for c in CATEGORIES
        .iter()
        .filter(|c| c.class == interdreamer_core::object::ObjectClass::Sittable && c.size[1] > 0.7)
    {
        let m = load(c.id);
        let bb = m.mesh.aabb();
        let top: Vec<Vec3> = m
            .mesh
            .positions()
            .iter()
            .copied()
            .filter(|p| p.y > bb.min.y + 0.75 * bb.size().y)
            .collect();
        assert!(!top.is_empty(), "{}", c.id);
        let mean_z = top.iter().map(|p| p.z).sum::<f32>() / top.len() as f32;
        let centre_z = bb.center().z;
        assert!(
            mean_z < centre_z - 0.1 * bb.size().z,
            "{}: the top of the chair (its backrest) is not behind the seat: mean z {mean_z} vs centre {centre_z}",
            c.id
        );
    }
}

#[test]
fn a_chair_is_sat_on_at_its_seat() {
    use interdreamer_core::motion::ObjectSpec;
    for c in CATEGORIES
        .iter()
        .filter(|c| c.class == interdreamer_core::object::ObjectClass::Sittable && c.size[1] > 0.7)
    {
        let m = load(c.id);
        let spec = ObjectSpec::from_model(&m);
        let bb = m.mesh.aabb();
        let centre = bb.center();
        let seat = Vec3::new(centre.x, bb.min.y + spec.seat_height(), centre.z);
        // Just above the seat is free; just below it is the seat itself.
        assert!(
            m.signed_distance(seat + Vec3::Y * 0.01) > 0.0,
            "{}: 1 cm above the seat is inside the chair",
            c.id
        );
        assert!(
            m.signed_distance(seat - Vec3::Y * 0.005) < 0.006,
            "{}: the seat height {:.3} m is not on the seat ({:.3} m from it)",
            c.id,
            spec.seat_height(),
            m.signed_distance(seat - Vec3::Y * 0.005)
        );
    }
}
