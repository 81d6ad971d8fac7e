//! Signed distance, closest point, normals, surface samples and rigid transforms on meshes
//! with known answers (a box and a sphere).

#[path = "geometry_common.rs"]
mod common;

use common::{box_mesh, brute_distance, sphere_mesh};
use glam::{Quat, Vec3};
use interdreamer_core::geometry::{
    GeometryError, MAX_TRIANGLES, MeshSdf, RigidTransform, TriMesh, stratified_surface_samples,
};
use interdreamer_core::rng::Rng;

#[test]
fn box_signed_distance_matches_the_analytic_box() {
    let half = Vec3::new(0.3, 0.2, 0.1);
    let sdf = MeshSdf::new(&box_mesh(half)).unwrap();
    let analytic = |p: Vec3| {
        let q = p.abs() - half;
        q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
    };
    let mut rng = Rng::new(1);
    for _ in 0..2000 {
        let p = Vec3::new(
            rng.range_f32(-0.6, 0.6),
            rng.range_f32(-0.5, 0.5),
            rng.range_f32(-0.4, 0.4),
        );
        let d = sdf.signed_distance(p);
        assert!((d - analytic(p)).abs() < 1e-5, "{p} {d} {}", analytic(p));
    }
    // Corners and edges, where the sign depends on the pseudo-normals.
    for p in [
        Vec3::new(0.31, 0.21, 0.11),
        Vec3::new(0.29, 0.19, 0.09),
        Vec3::new(0.31, 0.21, 0.0),
        Vec3::new(0.0, 0.19, 0.09),
    ] {
        assert!((sdf.signed_distance(p) - analytic(p)).abs() < 1e-5, "{p}");
    }
}

#[test]
fn projection_gives_the_closest_point_and_outward_normal() {
    let half = Vec3::new(0.3, 0.2, 0.1);
    let sdf = MeshSdf::new(&box_mesh(half)).unwrap();
    let out = sdf.project(Vec3::new(0.5, 0.0, 0.0));
    assert!((out.point - Vec3::new(0.3, 0.0, 0.0)).length() < 1e-6);
    assert!((out.normal - Vec3::X).length() < 1e-5);
    assert!((out.distance - 0.2).abs() < 1e-6 && !out.is_inside);
    let inside = sdf.project(Vec3::new(0.0, 0.15, 0.0));
    assert!(inside.is_inside);
    assert!((inside.point - Vec3::new(0.0, 0.2, 0.0)).length() < 1e-6);
    assert!(
        (inside.normal - Vec3::Y).length() < 1e-5,
        "{}",
        inside.normal
    );
    assert!((inside.distance + 0.05).abs() < 1e-6);
    // On the surface: the face normal.
    let on = sdf.project(Vec3::new(0.0, 0.0, -0.1));
    assert!(on.distance.abs() < 1e-6);
    assert!((on.normal + Vec3::Z).length() < 1e-5, "{}", on.normal);
    // The gradient agrees with finite differences away from the medial axis.
    let p = Vec3::new(0.4, 0.25, 0.05);
    let (_, g) = sdf.signed_distance_and_gradient(p);
    let e = 1e-3;
    let fd = Vec3::new(
        sdf.signed_distance(p + Vec3::X * e) - sdf.signed_distance(p - Vec3::X * e),
        sdf.signed_distance(p + Vec3::Y * e) - sdf.signed_distance(p - Vec3::Y * e),
        sdf.signed_distance(p + Vec3::Z * e) - sdf.signed_distance(p - Vec3::Z * e),
    ) / (2.0 * e);
    assert!((g - fd).length() < 1e-2, "{g} {fd}");
    // project_within: None beyond the limit, the same answer inside it.
    assert!(sdf.project_within(Vec3::new(0.5, 0.0, 0.0), 0.1).is_none());
    let near = sdf.project_within(Vec3::new(0.5, 0.0, 0.0), 0.3).unwrap();
    assert!((near.distance - 0.2).abs() < 1e-6);
}

#[test]
fn sphere_distance_matches_brute_force_and_sign() {
    let mesh = sphere_mesh(24, 32, 0.3);
    assert!(mesh.volume() > 0.0);
    let sdf = MeshSdf::new(&mesh).unwrap();
    let mut rng = Rng::new(2);
    for _ in 0..500 {
        let p = Vec3::new(
            rng.range_f32(-0.5, 0.5),
            rng.range_f32(-0.5, 0.5),
            rng.range_f32(-0.5, 0.5),
        );
        let d = sdf.signed_distance(p);
        let brute = brute_distance(&mesh, p);
        assert!((d.abs() - brute).abs() < 1e-5, "{p} {d} {brute}");
        // The polyhedral sphere is within 5 mm of the round one.
        if (p.length() - 0.3).abs() > 0.01 {
            assert_eq!(d < 0.0, p.length() < 0.3, "{p}");
        }
    }
    let batch = sdf.signed_distances(&[Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)]);
    assert!(batch[0] < -0.29 && batch[1] > 0.69);
    assert!(sdf.signed_distance(Vec3::NAN).is_infinite());
}

#[test]
fn surface_samples_are_on_the_surface_stratified_and_deterministic() {
    let mesh = box_mesh(Vec3::new(0.3, 0.2, 0.1));
    let sdf = MeshSdf::new(&mesh).unwrap();
    let a = stratified_surface_samples(&mesh, 1024, &mut Rng::new(9));
    let b = stratified_surface_samples(&mesh, 1024, &mut Rng::new(9));
    assert_eq!(a, b);
    assert_eq!(a.len(), 1024);
    let mut per_face = [0usize; 6];
    for s in &a {
        assert!(sdf.signed_distance(s.point).abs() < 1e-5);
        let pr = sdf.project(s.point);
        // On an edge or a corner the normal is the pseudo-normal (45 or 55 degrees off a face).
        assert!(pr.normal.dot(s.normal) > 0.5);
        per_face[(s.triangle / 2) as usize] += 1;
    }
    // Faces: 2 of 0.6x0.4, 2 of 0.6x0.2, 2 of 0.4x0.2 (total 0.88 m^2); stratification keeps
    // each face's count within a couple of samples of its area share.
    let areas = [0.24, 0.24, 0.12, 0.12, 0.08, 0.08];
    for (f, &n) in per_face.iter().enumerate() {
        let expected = 1024.0 * areas[f] / 0.88;
        assert!(
            (n as f32 - expected).abs() <= 3.0,
            "face {f}: {n} vs {expected}"
        );
    }
}

#[test]
fn rigid_transforms_round_trip_and_move_queries() {
    let world_from_object = RigidTransform::new(
        Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 1.1),
        Vec3::new(1.0, 0.5, -2.0),
    );
    let object_from_world = world_from_object.inverse();
    let mut rng = Rng::new(3);
    for _ in 0..100 {
        let p = Vec3::new(
            rng.range_f32(-1.0, 1.0),
            rng.range_f32(-1.0, 1.0),
            rng.range_f32(-1.0, 1.0),
        );
        let back = object_from_world.transform_point(world_from_object.transform_point(p));
        assert!((back - p).length() < 1e-5);
        let n = world_from_object.transform_vector(Vec3::Y);
        assert!((n.length() - 1.0).abs() < 1e-5);
    }
    let id = world_from_object * object_from_world;
    assert!(id.translation.length() < 1e-5 && id.rotation.angle_between(Quat::IDENTITY) < 1e-3);
    let m = world_from_object.to_mat4();
    let p = Vec3::new(0.2, -0.1, 0.3);
    assert!((m.transform_point3(p) - world_from_object.transform_point(p)).length() < 1e-5);

    // A world-space query against a placed object equals the object-space query.
    let mesh = box_mesh(Vec3::new(0.3, 0.2, 0.1));
    let sdf = MeshSdf::new(&mesh).unwrap();
    let placed = MeshSdf::new(&mesh.transformed(&world_from_object)).unwrap();
    for _ in 0..100 {
        let p_world = world_from_object.translation
            + Vec3::new(
                rng.range_f32(-0.5, 0.5),
                rng.range_f32(-0.5, 0.5),
                rng.range_f32(-0.5, 0.5),
            );
        let p_object = object_from_world.transform_point(p_world);
        let a = placed.project(p_world);
        let b = sdf.project(p_object);
        assert!((a.distance - b.distance).abs() < 1e-4);
        assert!((a.point - world_from_object.transform_point(b.point)).length() < 1e-4);
        assert!((a.normal - world_from_object.transform_vector(b.normal)).length() < 1e-3);
    }
}

#[test]
fn bad_meshes_are_refused() {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    assert_eq!(
        TriMesh::new(p.clone(), vec![]),
        Err(GeometryError::NoTriangles)
    );
    assert_eq!(
        TriMesh::new(vec![], vec![[0, 1, 2]]),
        Err(GeometryError::NoVertices)
    );
    assert!(matches!(
        TriMesh::new(p.clone(), vec![[0, 1, 3]]),
        Err(GeometryError::IndexOutOfRange { index: 3, .. })
    ));
    assert!(matches!(
        TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, f32::NAN, 0.0)],
            vec![[0, 1, 2]]
        ),
        Err(GeometryError::NonFiniteVertex { vertex: 2 })
    ));
    assert!(matches!(
        TriMesh::new(p.clone(), vec![[0, 1, 2]; MAX_TRIANGLES + 1]),
        Err(GeometryError::TooManyTriangles { .. })
    ));
    let flat = TriMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0], vec![[0, 1, 2]]).unwrap();
    assert_eq!(
        MeshSdf::new(&flat).unwrap_err(),
        GeometryError::AllTrianglesDegenerate
    );
}

#[test]
fn grid_sdf_matches_the_exact_sdf_on_a_box_and_a_sphere() {
    use interdreamer_core::geometry::GridSdf;
    let mut rng = Rng::new(21);
    for mesh in [box_mesh(Vec3::new(0.3, 0.2, 0.1)), sphere_mesh(24, 32, 0.3)] {
        let sdf = MeshSdf::new(&mesh).unwrap();
        let grid = GridSdf::new(&mesh, &sdf);
        let mut checked = 0;
        while checked < 400 {
            let p = Vec3::new(
                rng.range_f32(-0.5, 0.5),
                rng.range_f32(-0.4, 0.4),
                rng.range_f32(-0.5, 0.5),
            );
            let exact = sdf.project(p);
            if exact.distance.abs() > 0.2 {
                continue;
            }
            checked += 1;
            let s = grid.sample(p).unwrap();
            assert!(
                (s.distance - exact.distance).abs() < 5e-3,
                "{p}: {} vs {}",
                s.distance,
                exact.distance
            );
            if exact.distance.abs() > 2e-3 {
                assert_eq!(s.distance < 0.0, exact.is_inside, "{p}");
            }
            // Outside (inside a polyhedral sphere the medial axis is everywhere).
            if exact.distance > 0.02 {
                assert!(s.normal().dot(exact.normal) > 0.9, "{p}");
                let (q, _, _) = grid.closest_point(p).unwrap();
                // p - d * n: the gradient's direction error grows the error with distance.
                assert!(
                    (q - exact.point).length() < 5e-3 + 0.1 * exact.distance.abs(),
                    "{p}: {q} vs {}",
                    exact.point
                );
            }
        }
        assert!(grid.sample(Vec3::splat(5.0)).is_none());
        assert!(grid.sample(Vec3::NAN).is_none());
    }
}
