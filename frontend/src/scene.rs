//! Scene geometry the renderer draws: indexed, lit triangle meshes with per-vertex colour.

use glam::Vec3;

/// A vertex as the GPU sees it: position, normal and linear RGB colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub color: [f32; 3],
}

/// An indexed triangle mesh ready to upload.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl MeshData {
    /// Axis-aligned bounds of the vertices, or `None` when empty.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = Vec3::from(self.vertices.first()?.position);
        Some(self.vertices.iter().fold((first, first), |(lo, hi), v| {
            let p = Vec3::from(v.position);
            (lo.min(p), hi.max(p))
        }))
    }
}

/// A UV sphere of `radius` at `centre`, `rings` × `segments` quads, one colour.
pub fn sphere(centre: Vec3, radius: f32, rings: u32, segments: u32, color: [f32; 3]) -> MeshData {
    let rings = rings.max(2);
    let segments = segments.max(3);
    let mut mesh = MeshData::default();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            mesh.vertices.push(Vertex {
                position: (centre + radius * n).into(),
                normal: n.into(),
                color,
            });
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            mesh.indices.extend_from_slice(&[a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    mesh
}

/// The placeholder figure of the shell: a stack of spheres roughly the size of a standing person.
pub fn placeholder_figure() -> MeshData {
    let orange = [0.86, 0.42, 0.16];
    let parts = [
        (Vec3::new(0.0, 1.62, 0.0), 0.12),
        (Vec3::new(0.0, 1.25, 0.0), 0.22),
        (Vec3::new(0.0, 0.92, 0.0), 0.2),
        (Vec3::new(-0.1, 0.5, 0.0), 0.12),
        (Vec3::new(0.1, 0.5, 0.0), 0.12),
        (Vec3::new(-0.1, 0.12, 0.0), 0.11),
        (Vec3::new(0.1, 0.12, 0.0), 0.11),
    ];
    let mut mesh = MeshData::default();
    for (centre, radius) in parts {
        let part = sphere(centre, radius, 16, 24, orange);
        let base = mesh.vertices.len() as u32;
        mesh.vertices.extend(part.vertices);
        mesh.indices.extend(part.indices.iter().map(|i| i + base));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_is_closed_and_unit_normals_point_outwards() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        let m = sphere(c, 0.5, 8, 12, [1.0; 3]);
        assert_eq!(m.indices.len(), 8 * 12 * 6);
        assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
        for v in &m.vertices {
            let p = Vec3::from(v.position);
            let n = Vec3::from(v.normal);
            assert!((n.length() - 1.0).abs() < 1e-5);
            assert!(((p - c).length() - 0.5).abs() < 1e-5);
            assert!((p - c).normalize().dot(n) > 0.999);
        }
    }

    #[test]
    fn placeholder_stands_on_the_ground_at_person_height() {
        let (lo, hi) = placeholder_figure().bounds().unwrap();
        assert!(lo.y.abs() < 0.02, "{lo}");
        assert!(hi.y > 1.6 && hi.y < 1.9, "{hi}");
        assert!(MeshData::default().bounds().is_none());
    }
}
