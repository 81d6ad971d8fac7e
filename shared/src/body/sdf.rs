//! Signed distance to a posed body (negative inside), on the closed contact mesh.
//!
//! The distance is the exact distance to the nearest triangle, and the sign comes from the
//! angle-weighted pseudo-normal at the nearest feature (face, edge or vertex), which is
//! consistent for a closed, outward-oriented mesh such as the contact mesh. The mesh itself is
//! within about 2 cm of the render surface (it is a 10% decimation of it).
//!
//! The topology (edges, the bounding-volume tree's structure) depends only on the triangle
//! list, so a sequence builds it once and [`BodySdf::update`] re-poses it each frame: the tree's
//! boxes are refitted, nothing is hashed or sorted again. A pseudo-normal is computed when a
//! query needs it, from the triangles around its vertex or edge.

use glam::Vec3;

use super::BodyError;
use crate::geometry::{Feature, closest_feature};

/// Most triangles in a leaf of the tree.
const LEAF_TRIANGLES: usize = 4;

/// The traversal stacks' size: a median-split tree over fewer than 2³² triangles is at most 32
/// levels deep, and a depth-first walk holds at most one pending sibling per level.
const STACK: usize = 64;

/// A node of the bounding-volume tree; children follow their parent in the node list.
#[derive(Debug, Clone, Copy)]
enum Node {
    /// Triangles `leaf_triangles[start..start + count]`.
    Leaf { start: u32, count: u32 },
    /// The two children's node indices.
    Inner { left: u32, right: u32 },
}

/// The signed distance field of a posed body mesh, in the world frame.
#[derive(Clone)]
pub struct BodySdf {
    triangles: Vec<[u32; 3]>,
    /// Per triangle, the edge ids of ab, bc and ca.
    triangle_edges: Vec<[u32; 3]>,
    nodes: Vec<Node>,
    /// Triangle ids in leaf order.
    leaf_triangles: Vec<u32>,
    /// The triangles around each vertex, ascending: `vertex_triangles[vertex_start[v]..][..]`.
    vertex_start: Vec<u32>,
    vertex_triangles: Vec<u32>,
    /// The triangles on each edge, ascending, in the same layout.
    edge_start: Vec<u32>,
    edge_triangles: Vec<u32>,
    positions_in_world: Vec<Vec3>,
    /// Per node, its box (min, max).
    boxes: Vec<(Vec3, Vec3)>,
}

impl core::fmt::Debug for BodySdf {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("BodySdf")
            .field("triangles", &self.triangles.len())
            .finish()
    }
}

/// The nearest surface point found so far.
#[derive(Clone, Copy)]
struct Nearest {
    d2: f32,
    point: Vec3,
    triangle: u32,
    feature: Feature,
}

impl BodySdf {
    /// Builds the field from posed world positions and a triangle list (closed, outward
    /// winding). Errors on an empty or out-of-range triangle list or a non-finite vertex.
    pub fn new(positions_in_world: Vec<Vec3>, indices: &[u32]) -> Result<Self, BodyError> {
        if !indices.len().is_multiple_of(3) || indices.is_empty() {
            return Err(BodyError::Invalid(
                "SDF needs a non-empty triangle list".into(),
            ));
        }
        if indices
            .iter()
            .any(|&i| i as usize >= positions_in_world.len())
        {
            return Err(BodyError::Invalid("SDF triangle index out of range".into()));
        }
        check_finite(&positions_in_world)?;
        let triangles: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let (triangle_edges, edge_count) = edge_ids(&triangles);
        let centres: Vec<Vec3> = triangles
            .iter()
            .map(|t| {
                t.iter()
                    .map(|&v| positions_in_world[v as usize])
                    .sum::<Vec3>()
                    / 3.0
            })
            .collect();
        let mut leaf_triangles: Vec<u32> = (0..triangles.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF_TRIANGLES + 1);
        build_tree(&centres, &mut leaf_triangles, 0, &mut nodes);
        let (vertex_start, vertex_triangles) = incidence(
            positions_in_world.len(),
            triangles
                .iter()
                .enumerate()
                .flat_map(|(t, tri)| tri.map(|v| (v, t))),
        );
        let (edge_start, edge_triangles) = incidence(
            edge_count,
            triangle_edges
                .iter()
                .enumerate()
                .flat_map(|(t, edges)| edges.map(|e| (e, t))),
        );
        let mut sdf = Self {
            vertex_start,
            vertex_triangles,
            edge_start,
            edge_triangles,
            boxes: vec![(Vec3::ZERO, Vec3::ZERO); nodes.len()],
            triangles,
            triangle_edges,
            nodes,
            leaf_triangles,
            positions_in_world,
        };
        sdf.refresh();
        Ok(sdf)
    }

    /// Re-poses the field: the same mesh with its vertices at `positions_in_world`. Errors
    /// (and leaves the field as it was) on a different vertex count or a non-finite vertex.
    pub fn update(&mut self, positions_in_world: &[Vec3]) -> Result<(), BodyError> {
        if positions_in_world.len() != self.positions_in_world.len() {
            return Err(BodyError::Invalid(format!(
                "SDF update with {} vertices for a mesh of {}",
                positions_in_world.len(),
                self.positions_in_world.len()
            )));
        }
        check_finite(positions_in_world)?;
        self.positions_in_world.copy_from_slice(positions_in_world);
        self.refresh();
        Ok(())
    }

    /// Refits the tree's boxes to the current positions.
    fn refresh(&mut self) {
        for i in (0..self.nodes.len()).rev() {
            self.boxes[i] = match self.nodes[i] {
                Node::Leaf { start, count } => {
                    let ids = &self.leaf_triangles[start as usize..(start + count) as usize];
                    ids.iter()
                        .flat_map(|&t| self.triangles[t as usize])
                        .map(|v| self.positions_in_world[v as usize])
                        .fold(
                            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                            |(lo, hi), p| (lo.min(p), hi.max(p)),
                        )
                }
                Node::Inner { left, right } => {
                    let (l, r) = (self.boxes[left as usize], self.boxes[right as usize]);
                    (l.0.min(r.0), l.1.max(r.1))
                }
            };
        }
    }

    /// The nearest surface point to `point_in_world`, or `None` for a non-finite point.
    fn nearest(&self, point_in_world: Vec3) -> Option<Nearest> {
        if !point_in_world.is_finite() {
            return None;
        }
        let mut best = Nearest {
            d2: f32::INFINITY,
            point: point_in_world,
            triangle: u32::MAX,
            feature: Feature::Face,
        };
        // Depth first, the nearer child first, pruned by the distance to each box.
        let mut stack = [(0u32, 0.0f32); STACK];
        stack[0] = (0, box_distance2(self.boxes[0], point_in_world));
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            let (node, bound) = stack[depth];
            if bound >= best.d2 {
                continue;
            }
            match self.nodes[node as usize] {
                Node::Leaf { start, count } => {
                    let ids = &self.leaf_triangles[start as usize..(start + count) as usize];
                    self.try_triangles(point_in_world, ids, &mut best);
                }
                Node::Inner { left, right } => {
                    if depth + 2 > STACK {
                        // Deeper than a median-split tree can be: answer by a full scan.
                        self.try_triangles(point_in_world, &self.leaf_triangles, &mut best);
                        break;
                    }
                    let dl = box_distance2(self.boxes[left as usize], point_in_world);
                    let dr = box_distance2(self.boxes[right as usize], point_in_world);
                    let (near, far) = if dl <= dr {
                        ((left, dl), (right, dr))
                    } else {
                        ((right, dr), (left, dl))
                    };
                    stack[depth] = far;
                    stack[depth + 1] = near;
                    depth += 2;
                }
            }
        }
        (best.triangle != u32::MAX).then_some(best)
    }

    /// Keeps the nearest of triangles `ids` to `point_in_world` in `best`.
    fn try_triangles(&self, point_in_world: Vec3, ids: &[u32], best: &mut Nearest) {
        for &t in ids {
            let [a, b, c] = self.triangles[t as usize].map(|v| self.positions_in_world[v as usize]);
            let (q, feature) = closest_feature(point_in_world, a, b, c);
            let d2 = q.distance_squared(point_in_world);
            if d2 < best.d2 {
                *best = Nearest {
                    d2,
                    point: q,
                    triangle: t,
                    feature,
                };
            }
        }
    }

    /// Whether `point_in_world` lies behind the pseudo-normal of its nearest feature (a point
    /// on the surface counts as inside).
    fn is_inside(&self, point_in_world: Vec3, nearest: &Nearest) -> bool {
        let t = nearest.triangle as usize;
        let pseudo_normal = match nearest.feature {
            Feature::Face => self.scaled_normal(t),
            Feature::Edge(i) => {
                let e = self.triangle_edges[t][i] as usize;
                around(&self.edge_start, &self.edge_triangles, e)
                    .iter()
                    .filter_map(|&u| self.scaled_normal(u as usize).try_normalize())
                    .fold(Vec3::ZERO, |sum, n| sum + n)
            }
            Feature::Vertex(i) => {
                let v = self.triangles[t][i];
                around(&self.vertex_start, &self.vertex_triangles, v as usize)
                    .iter()
                    .filter_map(|&u| {
                        let tri = self.triangles[u as usize];
                        let n = self.scaled_normal(u as usize).try_normalize()?;
                        let k = tri.iter().position(|&w| w == v)?;
                        let [a, b, c] = [0, 1, 2].map(|j| self.corner(u as usize, (k + j) % 3));
                        Some(n * (b - a).angle_between(c - a))
                    })
                    .fold(Vec3::ZERO, |sum, n| sum + n)
            }
        };
        (point_in_world - nearest.point).dot(pseudo_normal) <= 0.0
    }

    /// Corner `k` of triangle `t` (world frame).
    fn corner(&self, t: usize, k: usize) -> Vec3 {
        self.positions_in_world[self.triangles[t][k] as usize]
    }

    /// The cross product of triangle `t`'s edges (outward, not normalised).
    fn scaled_normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = [0, 1, 2].map(|k| self.corner(t, k));
        (b - a).cross(c - a)
    }

    /// Signed distance from `point_in_world` to the body surface, metres (negative inside;
    /// infinite for a non-finite point).
    pub fn signed_distance(&self, point_in_world: Vec3) -> f32 {
        let Some(nearest) = self.nearest(point_in_world) else {
            return f32::INFINITY;
        };
        let d = nearest.d2.sqrt();
        if self.is_inside(point_in_world, &nearest) {
            -d
        } else {
            d
        }
    }

    /// Whether `point_in_world` is inside the body. A point from which some axis-aligned ray
    /// meets no triangle's box has winding number 0 and is outside a closed, outward-oriented
    /// mesh, so it is answered without the nearest-feature search.
    pub fn contains(&self, point_in_world: Vec3) -> bool {
        let (lo, hi) = self.boxes[0];
        if point_in_world.cmplt(lo).any() || point_in_world.cmpgt(hi).any() {
            return false;
        }
        let escapes = (0..3).any(|axis| {
            !self.ray_meets_leaf(point_in_world, axis, true)
                || !self.ray_meets_leaf(point_in_world, axis, false)
        });
        if escapes {
            return false;
        }
        self.nearest(point_in_world)
            .is_some_and(|n| self.is_inside(point_in_world, &n))
    }

    /// Whether the ray from `p` along `axis` (towards + when `positive`) meets some leaf's box.
    fn ray_meets_leaf(&self, p: Vec3, axis: usize, positive: bool) -> bool {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let meets = |(lo, hi): (Vec3, Vec3)| {
            lo[u] <= p[u]
                && p[u] <= hi[u]
                && lo[v] <= p[v]
                && p[v] <= hi[v]
                && if positive {
                    hi[axis] >= p[axis]
                } else {
                    lo[axis] <= p[axis]
                }
        };
        let mut stack = [0u32; STACK];
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            let node = stack[depth];
            if !meets(self.boxes[node as usize]) {
                continue;
            }
            match self.nodes[node as usize] {
                Node::Leaf { .. } => return true,
                Node::Inner { left, right } => {
                    if depth + 2 > stack.len() {
                        // Deeper than any balanced tree of a body mesh: assume it meets.
                        return true;
                    }
                    stack[depth] = right;
                    stack[depth + 1] = left;
                    depth += 2;
                }
            }
        }
        false
    }

    /// The nearest surface point to `point_in_world` and whether the point is inside.
    pub fn nearest_point(&self, point_in_world: Vec3) -> (Vec3, bool) {
        match self.nearest(point_in_world) {
            Some(n) => (n.point, self.is_inside(point_in_world, &n)),
            None => (point_in_world, false),
        }
    }
}

fn check_finite(positions: &[Vec3]) -> Result<(), BodyError> {
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(BodyError::Invalid("non-finite posed vertex".into()));
    }
    Ok(())
}

/// Per triangle, the ids of its edges ab, bc and ca (shared edges get one id), and the number
/// of edges. Sorting, not hashing, so the ids are the same on every platform.
fn edge_ids(triangles: &[[u32; 3]]) -> (Vec<[u32; 3]>, usize) {
    let mut half_edges: Vec<(u32, u32, usize)> = triangles
        .iter()
        .enumerate()
        .flat_map(|(t, tri)| {
            (0..3).map(move |i| {
                let (a, b) = (tri[i], tri[(i + 1) % 3]);
                (a.min(b), a.max(b), 3 * t + i)
            })
        })
        .collect();
    half_edges.sort_unstable();
    let mut out = vec![[0u32; 3]; triangles.len()];
    let mut id = 0u32;
    for (k, &(a, b, slot)) in half_edges.iter().enumerate() {
        if k > 0 && (half_edges[k - 1].0, half_edges[k - 1].1) != (a, b) {
            id += 1;
        }
        out[slot / 3][slot % 3] = id;
    }
    let count = if half_edges.is_empty() {
        0
    } else {
        id as usize + 1
    };
    (out, count)
}

/// A compressed incidence list: for `pairs` of (key, triangle) with keys below `keys`, the
/// start of each key's triangles and the triangles, ascending within a key.
fn incidence(
    keys: usize,
    pairs: impl Iterator<Item = (u32, usize)> + Clone,
) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; keys + 1];
    for (k, _) in pairs.clone() {
        start[k as usize + 1] += 1;
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut triangles = vec![0u32; start[keys] as usize];
    for (k, t) in pairs {
        triangles[fill[k as usize] as usize] = t as u32;
        fill[k as usize] += 1;
    }
    (start, triangles)
}

/// The triangles of `key` in an [`incidence`] list.
fn around<'a>(start: &[u32], triangles: &'a [u32], key: usize) -> &'a [u32] {
    match (start.get(key), start.get(key + 1)) {
        (Some(&from), Some(&to)) => triangles.get(from as usize..to as usize).unwrap_or(&[]),
        _ => &[],
    }
}

/// Builds the subtree over `ids` (triangle ids, reordered in place) at `offset` into the leaf
/// order: a median split of the centres along the widest axis.
fn build_tree(centres: &[Vec3], ids: &mut [u32], offset: usize, nodes: &mut Vec<Node>) {
    let me = nodes.len();
    if ids.len() <= LEAF_TRIANGLES {
        nodes.push(Node::Leaf {
            start: offset as u32,
            count: ids.len() as u32,
        });
        return;
    }
    let (lo, hi) = ids.iter().map(|&t| centres[t as usize]).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = ids.len() / 2;
    ids.select_nth_unstable_by(mid, |&a, &b| {
        centres[a as usize][axis]
            .total_cmp(&centres[b as usize][axis])
            .then(a.cmp(&b))
    });
    nodes.push(Node::Inner { left: 0, right: 0 });
    let (left_ids, right_ids) = ids.split_at_mut(mid);
    let left = nodes.len() as u32;
    build_tree(centres, left_ids, offset, nodes);
    let right = nodes.len() as u32;
    build_tree(centres, right_ids, offset + mid, nodes);
    nodes[me] = Node::Inner { left, right };
}

/// The squared distance from `p` to the box `(lo, hi)` (0 inside).
fn box_distance2((lo, hi): (Vec3, Vec3), p: Vec3) -> f32 {
    (lo - p).max(p - hi).max(Vec3::ZERO).length_squared()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed, outward-wound unit cube at the origin (12 triangles).
    fn cube(offset: Vec3) -> (Vec<Vec3>, Vec<u32>) {
        let positions: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    (i & 1) as f32 - 0.5,
                    ((i >> 1) & 1) as f32 - 0.5,
                    ((i >> 2) & 1) as f32 - 0.5,
                ) + offset
            })
            .collect();
        let quads = [
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
        ];
        let indices = quads
            .iter()
            .flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]])
            .collect();
        (positions, indices)
    }

    #[test]
    fn distances_and_signs_of_a_cube_are_exact() {
        let (positions, indices) = cube(Vec3::ZERO);
        let sdf = BodySdf::new(positions, &indices).expect("cube");
        let cases = [
            (Vec3::ZERO, -0.5),
            (Vec3::new(0.2, 0.1, 0.0), -0.3),
            (Vec3::new(1.5, 0.0, 0.0), 1.0),
            // Nearest to an edge, and to a corner, from outside.
            (Vec3::new(1.5, 1.5, 0.0), 2f32.sqrt()),
            (Vec3::splat(1.5), 3f32.sqrt()),
            // Just inside near a corner: the vertex and edge pseudo-normals give the sign.
            (Vec3::splat(0.49), -0.01),
        ];
        for (p, want) in cases {
            let d = sdf.signed_distance(p);
            assert!((d - want).abs() < 1e-5, "{p}: {d} against {want}");
            assert_eq!(sdf.contains(p), want < 0.0, "{p}");
        }
        assert!(sdf.signed_distance(Vec3::NAN).is_infinite());
        assert!(!sdf.contains(Vec3::NAN));
    }

    #[test]
    fn an_update_gives_what_a_new_build_at_the_new_pose_gives() {
        let (positions, indices) = cube(Vec3::ZERO);
        let mut moved = BodySdf::new(positions, &indices).expect("cube");
        let (shifted, _) = cube(Vec3::new(0.3, -0.2, 2.0));
        moved.update(&shifted).expect("same vertex count");
        let fresh = BodySdf::new(shifted, &indices).expect("cube");
        for k in 0..200 {
            let f = k as f32;
            let p = Vec3::new(
                (f * 0.37).sin(),
                (f * 0.53).cos() - 0.2,
                2.0 + (f * 0.71).sin(),
            );
            assert_eq!(moved.signed_distance(p), fresh.signed_distance(p), "{p}");
            assert_eq!(moved.contains(p), fresh.contains(p), "{p}");
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let (positions, indices) = cube(Vec3::ZERO);
        assert!(BodySdf::new(positions.clone(), &[]).is_err());
        assert!(BodySdf::new(positions.clone(), &indices[..5]).is_err());
        assert!(BodySdf::new(positions.clone(), &[0, 1, 99]).is_err());
        let mut bad = positions.clone();
        bad[3] = Vec3::NAN;
        assert!(BodySdf::new(bad.clone(), &indices).is_err());
        let mut sdf = BodySdf::new(positions, &indices).expect("cube");
        assert!(sdf.update(&bad).is_err());
        assert!(sdf.update(&[Vec3::ZERO; 3]).is_err());
        assert!(
            sdf.contains(Vec3::ZERO),
            "a failed update leaves the field as it was"
        );
    }
}
