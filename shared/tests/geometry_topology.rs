//! Topology checks (closed, 2-manifold, consistently oriented, no degenerate or inverted
//! sliver triangles) on small meshes with known defects.

#[path = "geometry_common.rs"]
mod common;

use common::{box_mesh, sphere_mesh};
use glam::Vec3;
use interdreamer_core::geometry::{TopologyReport, TriMesh, check_topology, defective_vertices};

fn report(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> TopologyReport {
    check_topology(&TriMesh::new(positions, triangles).unwrap())
}

#[test]
fn closed_meshes_are_clean() {
    for mesh in [
        box_mesh(Vec3::new(0.3, 0.2, 0.1)),
        sphere_mesh(12, 16, 0.25),
    ] {
        let r = check_topology(&mesh);
        assert!(r.is_closed_manifold(), "{r}");
        assert!(defective_vertices(mesh.positions(), mesh.triangles()).is_empty());
    }
}

#[test]
fn a_missing_triangle_leaves_three_boundary_edges() {
    let (p, mut t) = box_mesh(Vec3::splat(0.1)).into_parts();
    t.pop();
    let r = report(p.clone(), t.clone());
    assert_eq!(r.boundary_edges, 3, "{r}");
    assert!(!r.is_closed_manifold());
    assert_eq!(defective_vertices(&p, &t).len(), 3);
}

#[test]
fn a_flipped_triangle_makes_its_edges_inconsistent() {
    let (p, mut t) = box_mesh(Vec3::splat(0.1)).into_parts();
    t[0].swap(1, 2);
    let r = report(p, t);
    assert_eq!(r.inconsistent_edges, 3, "{r}");
    assert_eq!(r.boundary_edges + r.non_manifold_edges, 0);
}

#[test]
fn two_boxes_sharing_an_edge_or_a_vertex_are_not_manifold() {
    let (p, t) = box_mesh(Vec3::splat(0.1)).into_parts();
    // A second box shifted by (0.2, 0.2, 0): it touches the first along the edge x = y = 0.1.
    let n = p.len() as u32;
    let mut positions = p.clone();
    positions.extend(p.iter().map(|q| *q + Vec3::new(0.2, 0.2, 0.0)));
    let weld = |positions: &[Vec3], v: u32| {
        let q = positions[v as usize];
        positions
            .iter()
            .position(|o| (*o - q).length() < 1e-6)
            .map_or(v, |i| i as u32)
    };
    let mut triangles = t.clone();
    triangles.extend(t.iter().map(|tri| tri.map(|v| weld(&positions, v + n))));
    let r = report(positions.clone(), triangles);
    assert_eq!(r.non_manifold_edges, 1, "{r}");
    assert_eq!(r.non_manifold_vertices, 2, "{r}");
    // Shifted by (0.2, 0.2, 0.2): they share only the corner (0.1, 0.1, 0.1).
    let mut positions = p.clone();
    positions.extend(p.iter().map(|q| *q + Vec3::splat(0.2)));
    let mut triangles = t.clone();
    triangles.extend(t.iter().map(|tri| tri.map(|v| weld(&positions, v + n))));
    let r = report(positions, triangles);
    assert_eq!(r.non_manifold_edges, 0, "{r}");
    assert_eq!(r.non_manifold_vertices, 1, "{r}");
}

#[test]
fn degenerate_and_inverted_sliver_triangles_are_found() {
    // A tetrahedron with one extra zero-area triangle is degenerate (and leaves open edges).
    let p = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::Z,
        Vec3::Y,
        Vec3::new(2.0, 0.0, 0.0),
    ];
    let tetra = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
    assert!(report(p.clone(), tetra.clone()).is_closed_manifold());
    let mut with_line = tetra.clone();
    with_line.push([0, 1, 4]);
    assert_eq!(report(p.clone(), with_line).degenerate_triangles, 1);
    // A flat square split into a big triangle and an inverted sliver: the fold is found.
    // Square bottom (y = 0) of a pyramid; vertex 4 sits just past the diagonal 0-2, so the
    // sliver (2, 0, 4) faces up while its neighbour across 0-2, (2, 3, 0), faces down.
    let p = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.5, 0.0, 0.500_01),
        Vec3::new(0.5, 1.0, 0.5),
    ];
    let pyramid = vec![
        [0, 1, 4],
        [1, 2, 4],
        [2, 3, 0],
        [2, 0, 4],
        [0, 5, 1],
        [1, 5, 2],
        [2, 5, 3],
        [3, 5, 0],
    ];
    let r = report(p, pyramid);
    assert!(r.folded_edges > 0, "{r}");
    assert_eq!(
        r.boundary_edges + r.non_manifold_edges + r.inconsistent_edges,
        0,
        "{r}"
    );
}
