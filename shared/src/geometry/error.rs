//! The geometry error type.

use thiserror::Error;

/// Why a mesh or a geometric query was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    #[error("mesh has no triangles")]
    NoTriangles,
    #[error("mesh has no vertices")]
    NoVertices,
    #[error("mesh has {count} triangles, more than the limit of {limit}")]
    TooManyTriangles { count: usize, limit: usize },
    #[error("mesh has {count} vertices, more than the limit of {limit}")]
    TooManyVertices { count: usize, limit: usize },
    #[error(
        "triangle {triangle} refers to vertex {index}, but there are only {vertex_count} vertices"
    )]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        vertex_count: usize,
    },
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFiniteVertex { vertex: usize },
    #[error("every triangle of the mesh is degenerate (zero area)")]
    AllTrianglesDegenerate,
    #[error("mesh extent is {extent} m, outside the accepted range 1e-4..1e4 m")]
    BadExtent { extent: f32 },
    #[error("cannot build the distance structure: {0}")]
    Bvh(String),
}
