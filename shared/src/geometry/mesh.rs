//! A validated, indexed triangle mesh.

use glam::Vec3;

use super::error::GeometryError;
use super::transform::RigidTransform;

/// The most triangles a [`TriMesh`] may have (imports above this are refused).
pub const MAX_TRIANGLES: usize = 200_000;
/// The most vertices a [`TriMesh`] may have.
pub const MAX_VERTICES: usize = 600_000;

/// An axis-aligned bounding box, in the frame of the points it bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// The box around `points`, or `None` when there are none.
    pub fn from_points(points: &[Vec3]) -> Option<Self> {
        let first = *points.first()?;
        let (min, max) = points
            .iter()
            .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        Some(Self { min, max })
    }

    /// `max - min`.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// The centre of the box.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
}

/// A triangle mesh in one frame (for objects: the object frame, Y up, bottom on y = 0).
///
/// Invariants, checked by [`TriMesh::new`]: at least one vertex and one triangle, every index in
/// range, every coordinate finite, at most [`MAX_TRIANGLES`] triangles and [`MAX_VERTICES`]
/// vertices. Triangles are counter-clockwise seen from outside (outward normals).
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from vertex positions and triangles (indices into `positions`), validated.
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, GeometryError> {
        if positions.is_empty() {
            return Err(GeometryError::NoVertices);
        }
        if triangles.is_empty() {
            return Err(GeometryError::NoTriangles);
        }
        if triangles.len() > MAX_TRIANGLES {
            return Err(GeometryError::TooManyTriangles {
                count: triangles.len(),
                limit: MAX_TRIANGLES,
            });
        }
        if positions.len() > MAX_VERTICES {
            return Err(GeometryError::TooManyVertices {
                count: positions.len(),
                limit: MAX_VERTICES,
            });
        }
        if let Some(vertex) = positions.iter().position(|p| !p.is_finite()) {
            return Err(GeometryError::NonFiniteVertex { vertex });
        }
        for (triangle, tri) in triangles.iter().enumerate() {
            for &index in tri {
                if index as usize >= positions.len() {
                    return Err(GeometryError::IndexOutOfRange {
                        triangle,
                        index,
                        vertex_count: positions.len(),
                    });
                }
            }
        }
        Ok(Self {
            positions,
            triangles,
        })
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Triangles as indices into [`Self::positions`], counter-clockwise from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The positions and triangles, giving the mesh up.
    pub fn into_parts(self) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (self.positions, self.triangles)
    }

    /// The three corners of triangle `i`, or `None` if `i` is out of range.
    pub fn triangle_corners(&self, i: usize) -> Option<[Vec3; 3]> {
        let t = self.triangles.get(i)?;
        Some([
            *self.positions.get(t[0] as usize)?,
            *self.positions.get(t[1] as usize)?,
            *self.positions.get(t[2] as usize)?,
        ])
    }

    /// Iterates over every triangle's corners.
    pub fn corners(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        (0..self.triangles.len()).filter_map(|i| self.triangle_corners(i))
    }

    /// The height of the highest surface point over `(x, z)` (the vertical line through it), or
    /// `None` when no triangle lies over it.
    pub fn highest_over(&self, x: f32, z: f32) -> Option<f32> {
        let at = glam::Vec2::new(x, z);
        self.corners()
            .filter_map(|[a, b, c]| {
                let flat = |p: Vec3| glam::Vec2::new(p.x, p.z);
                let (pa, pb, pc) = (flat(a), flat(b), flat(c));
                let area = (pb - pa).perp_dot(pc - pa);
                if area.abs() < 1e-12 {
                    return None;
                }
                let u = (at - pa).perp_dot(pc - pa) / area;
                let v = (pb - pa).perp_dot(at - pa) / area;
                (u >= 0.0 && v >= 0.0 && u + v <= 1.0)
                    .then_some(a.y + u * (b.y - a.y) + v * (c.y - a.y))
            })
            .reduce(f32::max)
    }

    /// The bounding box of the vertices.
    pub fn aabb(&self) -> Aabb {
        Aabb::from_points(&self.positions).unwrap_or(Aabb {
            min: Vec3::ZERO,
            max: Vec3::ZERO,
        })
    }

    /// The unit outward normal of each triangle (zero for degenerate ones).
    pub fn face_normals(&self) -> Vec<Vec3> {
        self.corners()
            .map(|[a, b, c]| (b - a).cross(c - a).normalize_or_zero())
            .collect()
    }

    /// Area-weighted unit vertex normals (zero for a vertex only on degenerate triangles).
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut normals = vec![Vec3::ZERO; self.positions.len()];
        for (t, [a, b, c]) in self.triangles.iter().zip(self.corners()) {
            let n = (b - a).cross(c - a);
            for &i in t {
                if let Some(slot) = normals.get_mut(i as usize) {
                    *slot += n;
                }
            }
        }
        normals.iter().map(|n| n.normalize_or_zero()).collect()
    }

    /// Total surface area in square metres.
    pub fn surface_area(&self) -> f32 {
        self.corners()
            .map(|[a, b, c]| 0.5 * (b - a).cross(c - a).length())
            .sum()
    }

    /// Enclosed volume (signed, positive for a closed mesh with outward normals).
    pub fn volume(&self) -> f32 {
        self.corners()
            .map(|[a, b, c]| a.dot(b.cross(c)) / 6.0)
            .sum()
    }

    /// Non-indexed buffers for flat-shaded rendering: three positions and three copies of the
    /// face normal per triangle, in the mesh's frame.
    pub fn flat_shaded(&self) -> (Vec<Vec3>, Vec<Vec3>) {
        let mut positions = Vec::with_capacity(self.triangles.len() * 3);
        let mut normals = Vec::with_capacity(self.triangles.len() * 3);
        for [a, b, c] in self.corners() {
            let n = (b - a).cross(c - a).normalize_or_zero();
            positions.extend([a, b, c]);
            normals.extend([n, n, n]);
        }
        (positions, normals)
    }

    /// This mesh moved by `target_from_source` (a rigid motion keeps it valid).
    pub fn transformed(&self, target_from_source: &RigidTransform) -> TriMesh {
        TriMesh {
            positions: self
                .positions
                .iter()
                .map(|&p| target_from_source.transform_point(p))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }
}
