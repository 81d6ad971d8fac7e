//! Geometry: triangle meshes, exact and grid signed distances, closest points, surface samples and rigid
//! transforms.
//!
//! Everything here works in one frame at a time: a [`TriMesh`] and its [`MeshSdf`] live in the
//! object's own frame (`point_in_object`); a [`RigidTransform`] named `world_from_object` takes
//! those points and normals to the world.

mod closest;
mod error;
mod grid_sdf;
mod mesh;
mod sampling;
mod sdf;
mod topology;
mod transform;

pub(crate) use closest::{Feature, closest_feature};
pub use error::GeometryError;
pub use grid_sdf::{GRID_PAD, GridSample, GridSdf};
pub use mesh::{Aabb, MAX_TRIANGLES, MAX_VERTICES, TriMesh};
pub use sampling::{SurfaceSample, stratified_surface_samples};
pub use sdf::{MeshSdf, PointProjection};
pub use topology::{
    DEGENERATE_AREA2, FOLD_COS, SLIVER_HEIGHT, TopologyReport, check_topology, check_triangles,
    defective_vertices,
};
pub use transform::RigidTransform;
