//! Geometry: meshes, signed distance fields, closest points, surface samples.
