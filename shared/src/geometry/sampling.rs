//! Deterministic, stratified, area-weighted surface samples.

use glam::Vec3;

use super::mesh::TriMesh;
use crate::rng::Rng;

/// One point on a mesh surface with its outward unit normal, in the mesh's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSample {
    pub point: Vec3,
    pub normal: Vec3,
    /// The triangle the point lies on.
    pub triangle: u32,
}

/// `count` points spread over the surface in proportion to area: the unit interval of
/// cumulative area is cut into `count` equal strata and one point is drawn in each, so samples
/// cover the surface evenly. Same mesh, count and `rng` state give the same samples.
/// Degenerate triangles get no samples. Returns an empty list for a zero-area mesh.
pub fn stratified_surface_samples(
    mesh: &TriMesh,
    count: usize,
    rng: &mut Rng,
) -> Vec<SurfaceSample> {
    let mut cumulative = Vec::with_capacity(mesh.triangles().len());
    let mut normals = Vec::with_capacity(mesh.triangles().len());
    let mut total = 0.0f64;
    for [a, b, c] in mesh.corners() {
        let n = (b - a).cross(c - a);
        total += 0.5 * f64::from(n.length());
        cumulative.push(total);
        normals.push(n.normalize_or_zero());
    }
    if total <= 0.0 || count == 0 {
        return Vec::new();
    }
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let u = (i as f64 + f64::from(rng.next_f32())) / count as f64 * total;
        let t = cumulative
            .partition_point(|&c| c <= u)
            .min(cumulative.len().saturating_sub(1));
        let Some([a, b, c]) = mesh.triangle_corners(t) else {
            continue;
        };
        let r1 = rng.next_f32().sqrt();
        let r2 = rng.next_f32();
        let point = a * (1.0 - r1) + b * (r1 * (1.0 - r2)) + c * (r1 * r2);
        let normal = normals.get(t).copied().unwrap_or(Vec3::Y);
        out.push(SurfaceSample {
            point,
            normal,
            triangle: t as u32,
        });
    }
    out
}
