//! Exact signed distance, closest point and normal queries on a triangle mesh, over a BVH
//! (parry3d). The sign uses angle-weighted pseudo-normals (Baerentzen and Aanaes), which is
//! exact for a closed, consistently oriented mesh.

use glam::Vec3;
use parry3d::query::PointQueryWithLocation;
use parry3d::shape::{TriMesh as ParryMesh, TriMeshFlags, TrianglePointLocation};

use super::error::GeometryError;
use super::mesh::TriMesh;

/// Closer to the surface than this (metres), the normal is the pseudo-normal of the closest
/// feature rather than the (numerically unstable) direction to the query.
const NORMAL_FROM_FEATURE_BELOW: f32 = 1e-5;

/// The result of projecting a point onto a mesh surface, in the mesh's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointProjection {
    /// The closest point on the surface.
    pub point: Vec3,
    /// The outward unit normal of the surface at `point` (the SDF gradient direction).
    pub normal: Vec3,
    /// Signed distance from the query to the surface: negative inside.
    pub distance: f32,
    /// Whether the query point is inside the closed surface.
    pub is_inside: bool,
}

/// The signed distance field of a closed triangle mesh, answered exactly from a BVH.
///
/// Queries are in the mesh's frame; to query a placed object, map the world point through
/// `world_from_object.inverse()` first. Non-finite query points give an infinite distance.
#[derive(Clone)]
pub struct MeshSdf {
    mesh: ParryMesh,
}

impl core::fmt::Debug for MeshSdf {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("MeshSdf")
            .field("triangles", &self.mesh.indices().len())
            .finish()
    }
}

impl MeshSdf {
    /// Builds the BVH and pseudo-normals. Zero-area triangles are dropped (they have no
    /// normal to sign with); a mesh with nothing else left is refused.
    pub fn new(mesh: &TriMesh) -> Result<Self, GeometryError> {
        let triangles: Vec<[u32; 3]> = mesh
            .triangles()
            .iter()
            .zip(mesh.corners())
            .filter(|(_, [a, b, c])| (*b - *a).cross(*c - *a).length_squared() > 1e-24)
            .map(|(t, _)| *t)
            .collect();
        if triangles.is_empty() {
            return Err(GeometryError::AllTrianglesDegenerate);
        }
        let extent = mesh.aabb().size().max_element();
        if !(1e-4..=1e4).contains(&extent) {
            return Err(GeometryError::BadExtent { extent });
        }
        let parry =
            ParryMesh::with_flags(mesh.positions().to_vec(), triangles, TriMeshFlags::ORIENTED)
                .map_err(|e| GeometryError::Bvh(e.to_string()))?;
        Ok(Self { mesh: parry })
    }

    /// The closest surface point, outward normal and signed distance of `point`.
    pub fn project(&self, point: Vec3) -> PointProjection {
        if !point.is_finite() {
            return PointProjection {
                point,
                normal: Vec3::Y,
                distance: f32::INFINITY,
                is_inside: false,
            };
        }
        let (proj, (tri, location)) = self.mesh.project_local_point_and_get_location(point, false);
        self.finish(point, proj.point, proj.is_inside, tri, location)
    }

    /// [`Self::project`] limited to surface points within `max_distance` of `point` (faster
    /// far from the surface): `None` when the surface is farther than that.
    pub fn project_within(&self, point: Vec3, max_distance: f32) -> Option<PointProjection> {
        if !point.is_finite() || max_distance.is_nan() || max_distance < 0.0 {
            return None;
        }
        let (proj, (tri, location)) = self
            .mesh
            .project_local_point_and_get_location_with_max_dist(point, false, max_distance)?;
        Some(self.finish(point, proj.point, proj.is_inside, tri, location))
    }

    fn finish(
        &self,
        point: Vec3,
        closest: Vec3,
        is_inside: bool,
        tri: u32,
        location: TrianglePointLocation,
    ) -> PointProjection {
        let delta = point - closest;
        let dist = delta.length();
        let sign = if is_inside { -1.0 } else { 1.0 };
        let normal = if dist > NORMAL_FROM_FEATURE_BELOW {
            delta * (sign / dist)
        } else {
            self.feature_normal(tri, location)
        };
        PointProjection {
            point: closest,
            normal,
            distance: sign * dist,
            is_inside,
        }
    }

    /// Signed distance (metres, negative inside).
    pub fn signed_distance(&self, point: Vec3) -> f32 {
        self.project(point).distance
    }

    /// Signed distance and its gradient (a unit vector, the outward normal direction).
    pub fn signed_distance_and_gradient(&self, point: Vec3) -> (f32, Vec3) {
        let p = self.project(point);
        (p.distance, p.normal)
    }

    /// [`Self::signed_distance`] for many points.
    pub fn signed_distances(&self, points: &[Vec3]) -> Vec<f32> {
        points.iter().map(|&p| self.signed_distance(p)).collect()
    }

    /// [`Self::project`] for many points.
    pub fn project_many(&self, points: &[Vec3]) -> Vec<PointProjection> {
        points.iter().map(|&p| self.project(p)).collect()
    }

    /// Whether `point` is inside the surface.
    pub fn contains(&self, point: Vec3) -> bool {
        self.project(point).is_inside
    }

    /// Every (non-degenerate) triangle with the unit pseudo-normals that sign queries near it:
    /// `(corners [a, b, c], face, edges [ab, bc, ca], vertices [a, b, c])`.
    #[allow(clippy::type_complexity)]
    pub(crate) fn triangles_with_pseudo_normals(
        &self,
    ) -> Vec<([Vec3; 3], Vec3, [Vec3; 3], [Vec3; 3])> {
        let pn = self.mesh.pseudo_normals();
        let vertices = self.mesh.vertices();
        self.mesh
            .indices()
            .iter()
            .enumerate()
            .map(|(t, idx)| {
                let corner = |i: usize| {
                    idx.get(i)
                        .and_then(|&v| vertices.get(v as usize).copied())
                        .unwrap_or(Vec3::ZERO)
                };
                let corners = [corner(0), corner(1), corner(2)];
                let face = (corners[1] - corners[0])
                    .cross(corners[2] - corners[0])
                    .try_normalize()
                    .unwrap_or(Vec3::Y);
                let unit = |n: Option<Vec3>| n.and_then(|n| n.try_normalize()).unwrap_or(face);
                let edges =
                    [0, 1, 2].map(|i| {
                        unit(pn.and_then(|p| {
                            p.edges_pseudo_normal.get(t).and_then(|e| e.get(i).copied())
                        }))
                    });
                let verts = [0, 1, 2].map(|i| {
                    unit(pn.and_then(|p| {
                        idx.get(i)
                            .and_then(|&v| p.vertices_pseudo_normal.get(v as usize).copied())
                    }))
                });
                (corners, face, edges, verts)
            })
            .collect()
    }

    /// The unit pseudo-normal of the feature (face, edge or vertex) a query landed on.
    fn feature_normal(&self, tri: u32, location: TrianglePointLocation) -> Vec3 {
        let face = self.mesh.triangle(tri).normal().unwrap_or(Vec3::Y);
        let Some(pn) = self.mesh.pseudo_normals() else {
            return face;
        };
        let n = match location {
            TrianglePointLocation::OnEdge(i, _) => pn
                .edges_pseudo_normal
                .get(tri as usize)
                .and_then(|e| e.get(i as usize).copied()),
            TrianglePointLocation::OnVertex(i) => self
                .mesh
                .indices()
                .get(tri as usize)
                .and_then(|idx| idx.get(i as usize))
                .and_then(|&v| pn.vertices_pseudo_normal.get(v as usize).copied()),
            _ => None,
        };
        n.and_then(|n| n.try_normalize()).unwrap_or(face)
    }
}
