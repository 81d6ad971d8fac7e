//! Topology checks on a triangle mesh: is it a closed, 2-manifold, consistently oriented
//! surface without folds (the condition under which the pseudo-normal SDF sign of
//! [`super::MeshSdf`] is exact)?
//!
//! Pure index arithmetic plus one area test; no positions are changed. Deterministic (sorting,
//! no hashing).

use glam::Vec3;

use super::mesh::TriMesh;

/// Triangles whose doubled area squared is at most this (m⁴) count as degenerate: the same
/// threshold [`super::MeshSdf::new`] uses to drop triangles, so a degenerate triangle would be a
/// hole in the SDF's surface.
pub const DEGENERATE_AREA2: f32 = 1e-24;

/// Two triangles across an edge whose unit normals have a dot product below this, one of
/// them a sliver (see [`SLIVER_HEIGHT`]), are folded: an inverted sliver (within about 11
/// degrees of a full fold), not a sharp but real crease.
pub const FOLD_COS: f32 = -0.98;

/// A triangle whose smallest height (twice its area over its longest side) is below this
/// (metres) is a sliver.
pub const SLIVER_HEIGHT: f32 = 1e-4;

/// The unit normal of triangle `t` and whether it is a sliver, or `None` if it is degenerate
/// or out of range.
fn unit_normal(positions: &[Vec3], t: &[u32; 3]) -> Option<(Vec3, bool)> {
    let a = *positions.get(t[0] as usize)?;
    let b = *positions.get(t[1] as usize)?;
    let c = *positions.get(t[2] as usize)?;
    let cross = (b - a).cross(c - a);
    let longest = (b - a).length().max((c - b).length()).max((a - c).length());
    Some((
        cross.try_normalize()?,
        cross.length() < SLIVER_HEIGHT * longest,
    ))
}

/// Whether the two triangles owning half-edges `h0` and `h1` (index = 3 * triangle + corner)
/// fold back onto each other.
fn is_fold(positions: &[Vec3], triangles: &[[u32; 3]], h0: usize, h1: usize) -> bool {
    let n = |h: usize| triangles.get(h / 3).and_then(|t| unit_normal(positions, t));
    match (n(h0), n(h1)) {
        (Some((a, sa)), Some((b, sb))) => (sa || sb) && a.dot(b) < FOLD_COS,
        _ => false,
    }
}

/// What [`check_topology`] found. Every count is zero for a closed, 2-manifold, consistently
/// oriented mesh without degenerate triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TopologyReport {
    /// Undirected edges used by exactly one triangle (holes).
    pub boundary_edges: usize,
    /// Undirected edges used by three or more triangles.
    pub non_manifold_edges: usize,
    /// Undirected edges used by exactly two triangles that traverse it in the same direction
    /// (the two triangles disagree on orientation).
    pub inconsistent_edges: usize,
    /// Vertices whose incident triangles form more than one fan (two sheets meeting at a
    /// point), or whose fan is not a single closed cycle.
    pub non_manifold_vertices: usize,
    /// Triangles that repeat a vertex index or have (near) zero area.
    pub degenerate_triangles: usize,
    /// Manifold edges whose two triangles fold back onto each other, one of them a sliver
    /// (see [`FOLD_COS`]): an inverted sliver, which turns the pseudo-normal the wrong way
    /// next to it.
    pub folded_edges: usize,
}

impl TopologyReport {
    /// Whether the mesh is a closed, 2-manifold, consistently oriented surface with no
    /// degenerate triangle and no folded edge.
    pub fn is_closed_manifold(&self) -> bool {
        *self == Self::default()
    }
}

impl core::fmt::Display for TopologyReport {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "{} boundary edges, {} non-manifold edges, {} inconsistently oriented edges, \
             {} non-manifold vertices, {} degenerate triangles, {} folded edges",
            self.boundary_edges,
            self.non_manifold_edges,
            self.inconsistent_edges,
            self.non_manifold_vertices,
            self.degenerate_triangles,
            self.folded_edges
        )
    }
}

/// Checks that `mesh` is closed, edge- and vertex-manifold and consistently oriented, and that
/// no triangle is degenerate.
pub fn check_topology(mesh: &TriMesh) -> TopologyReport {
    check_triangles(mesh.positions(), mesh.triangles())
}

/// [`check_topology`] on raw positions and triangles (any size; a triangle with an index out of
/// range counts as degenerate).
pub fn check_triangles(positions: &[Vec3], triangles: &[[u32; 3]]) -> TopologyReport {
    let mut report = TopologyReport::default();
    for t in triangles {
        let repeats = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
        let corner = |i: usize| t.get(i).and_then(|&v| positions.get(v as usize)).copied();
        let area2 = match (corner(0), corner(1), corner(2)) {
            (Some(a), Some(b), Some(c)) => (b - a).cross(c - a).length_squared(),
            _ => 0.0,
        };
        if repeats || area2 <= DEGENERATE_AREA2 {
            report.degenerate_triangles += 1;
        }
    }
    let edges = sorted_edges(triangles);
    for group in edges.chunk_by(|x, y| x.0 == y.0) {
        match group {
            [_] => report.boundary_edges += 1,
            [(_, d0, h0), (_, d1, h1)] => {
                if d0 == d1 {
                    report.inconsistent_edges += 1;
                } else if is_fold(positions, triangles, *h0, *h1) {
                    report.folded_edges += 1;
                }
            }
            _ => report.non_manifold_edges += 1,
        }
    }
    // Vertex fans: each triangle (v, a, b) maps a -> b in v's link; a manifold vertex's link
    // is one cycle through every incident triangle.
    let mut link: Vec<(u32, u32, u32)> = triangles
        .iter()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
        .flat_map(|t| [(t[0], t[1], t[2]), (t[1], t[2], t[0]), (t[2], t[0], t[1])])
        .collect();
    link.sort_unstable();
    for fan in link.chunk_by(|x, y| x.0 == y.0) {
        if !is_single_cycle(fan) {
            report.non_manifold_vertices += 1;
        }
    }
    report
}

/// Every half-edge as (undirected key, whether it runs from the lower index, 3 * triangle +
/// corner), sorted; half-edges that repeat a vertex are left out.
fn sorted_edges(triangles: &[[u32; 3]]) -> Vec<((u32, u32), bool, usize)> {
    let mut edges: Vec<((u32, u32), bool, usize)> = triangles
        .iter()
        .enumerate()
        .flat_map(|(i, t)| {
            [
                (t[0], t[1], 3 * i),
                (t[1], t[2], 3 * i + 1),
                (t[2], t[0], 3 * i + 2),
            ]
        })
        .filter(|(a, b, _)| a != b)
        .map(|(a, b, h)| ((a.min(b), a.max(b)), a < b, h))
        .collect();
    edges.sort_unstable();
    edges
}

/// Whether the maps a -> b of one vertex's fan (sorted by a) form one cycle through all.
fn is_single_cycle(fan: &[(u32, u32, u32)]) -> bool {
    let Some(&(_, start, mut next)) = fan.first() else {
        return false;
    };
    for steps in 1..=fan.len() {
        if next == start {
            return steps == fan.len();
        }
        let found = fan.binary_search_by(|e| e.1.cmp(&next));
        match found {
            // Two triangles leaving `next` means it is not a simple cycle.
            Ok(i) => {
                let dup = fan.get(i + 1).is_some_and(|e| e.1 == next)
                    || (i > 0 && fan.get(i - 1).is_some_and(|e| e.1 == next));
                if dup {
                    return false;
                }
                next = fan.get(i).map_or(start, |e| e.2);
            }
            Err(_) => return false,
        }
    }
    false
}

/// The vertices that [`check_triangles`] objects to, sorted and deduplicated: the ends of
/// boundary, non-manifold, inconsistently oriented and folded edges, non-manifold vertices and the
/// corners of degenerate triangles. Empty for a closed manifold.
pub fn defective_vertices(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<u32> {
    let mut bad = Vec::new();
    for t in triangles {
        let repeats = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
        let corner = |i: usize| t.get(i).and_then(|&v| positions.get(v as usize)).copied();
        let area2 = match (corner(0), corner(1), corner(2)) {
            (Some(a), Some(b), Some(c)) => (b - a).cross(c - a).length_squared(),
            _ => 0.0,
        };
        if repeats || area2 <= DEGENERATE_AREA2 {
            bad.extend_from_slice(t);
        }
    }
    let edges = sorted_edges(triangles);
    for group in edges.chunk_by(|x, y| x.0 == y.0) {
        let good = matches!(group, [(_, d0, h0), (_, d1, h1)]
            if d0 != d1 && !is_fold(positions, triangles, *h0, *h1));
        if let (false, Some(((a, b), _, _))) = (good, group.first()) {
            bad.push(*a);
            bad.push(*b);
        }
    }
    let mut link: Vec<(u32, u32, u32)> = triangles
        .iter()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
        .flat_map(|t| [(t[0], t[1], t[2]), (t[1], t[2], t[0]), (t[2], t[0], t[1])])
        .collect();
    link.sort_unstable();
    for fan in link.chunk_by(|x, y| x.0 == y.0) {
        if let (false, Some(first)) = (is_single_cycle(fan), fan.first()) {
            bad.push(first.0);
        }
    }
    bad.sort_unstable();
    bad.dedup();
    bad
}
