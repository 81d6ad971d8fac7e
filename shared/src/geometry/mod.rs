//! Geometry: triangle meshes, exact signed distances, closest points, surface samples and rigid
//! transforms.
//!
//! Everything here works in one frame at a time: a [`TriMesh`] and its [`MeshSdf`] live in the
//! object's own frame (`point_in_object`); a [`RigidTransform`] named `world_from_object` takes
//! those points and normals to the world.

mod error;
mod mesh;
mod sampling;
mod sdf;
mod transform;

pub use error::GeometryError;
pub use mesh::{Aabb, MAX_TRIANGLES, MAX_VERTICES, TriMesh};
pub use sampling::{SurfaceSample, stratified_surface_samples};
pub use sdf::{MeshSdf, PointProjection};
pub use transform::RigidTransform;
