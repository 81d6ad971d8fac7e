//! Signed distance to a posed body (negative inside), on the closed contact mesh.
//!
//! Built with parry3d's `TriMesh` with the `ORIENTED` flag: the distance is the exact distance
//! to the nearest triangle, and the sign comes from the angle-weighted pseudo-normal at the
//! nearest feature, which is consistent for a closed, outward-oriented mesh such as the contact
//! mesh. The result is exact for the triangle mesh; the mesh itself is within about 2 cm of the
//! render surface (it is a 10% decimation of it).

use glam::Vec3;
use parry3d::query::PointQuery;
use parry3d::shape::{TriMesh, TriMeshFlags};

use super::BodyError;

/// The signed distance field of a posed body mesh, in the world frame.
#[derive(Clone)]
pub struct BodySdf {
    mesh: TriMesh,
}

impl core::fmt::Debug for BodySdf {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("BodySdf")
            .field("triangles", &self.mesh.indices().len())
            .finish()
    }
}

impl BodySdf {
    /// Builds the field from posed world positions and a triangle list (closed, outward
    /// winding). Errors on an empty or out-of-range triangle list.
    pub fn new(positions_in_world: Vec<Vec3>, indices: &[u32]) -> Result<Self, BodyError> {
        if !indices.len().is_multiple_of(3) || indices.is_empty() {
            return Err(BodyError::Invalid(
                "SDF needs a non-empty triangle list".into(),
            ));
        }
        if positions_in_world.iter().any(|p| !p.is_finite()) {
            return Err(BodyError::Invalid("non-finite posed vertex".into()));
        }
        let tris: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let mesh = TriMesh::with_flags(positions_in_world, tris, TriMeshFlags::ORIENTED)
            .map_err(|e| BodyError::Invalid(format!("SDF mesh: {e:?}")))?;
        Ok(Self { mesh })
    }

    /// Signed distance from `point_in_world` to the body surface, metres (negative inside).
    pub fn signed_distance(&self, point_in_world: Vec3) -> f32 {
        let proj = self.mesh.project_local_point(point_in_world, false);
        let d = proj.point.distance(point_in_world);
        if proj.is_inside { -d } else { d }
    }

    /// Whether `point_in_world` is inside the body; points outside its bounding box are
    /// answered without a projection.
    pub fn contains(&self, point_in_world: Vec3) -> bool {
        let aabb = self.mesh.local_aabb();
        if point_in_world.cmplt(aabb.mins).any() || point_in_world.cmpgt(aabb.maxs).any() {
            return false;
        }
        self.mesh
            .project_local_point(point_in_world, false)
            .is_inside
    }

    /// The nearest surface point to `point_in_world` and whether the point is inside.
    pub fn nearest_point(&self, point_in_world: Vec3) -> (Vec3, bool) {
        let proj = self.mesh.project_local_point(point_in_world, false);
        (proj.point, proj.is_inside)
    }
}
