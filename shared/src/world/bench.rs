//! Fixed inputs and an output fingerprint for the world-model step benchmarks. The native
//! command (`interdreamer bench world-step`), the browser page (`/?bench=world`) and the
//! criterion bench (`shared/benches/world.rs`) all use these, so their outputs can be compared.

use glam::Vec2;

use super::ModelShape;

/// The benchmark's inputs for `n` vertices: `object[i] = sin(0.37 i) / 2` (`[9H + 7 + 9F]`) and
/// `vertices[i] = 0.3 cos(0.11 i)` (`[n, 3(H + F) + 9]`, row-major). Computed with glam's libm
/// `sin_cos`, so native and wasm builds agree to the bit.
pub fn bench_inputs(shape: ModelShape, n: usize) -> (Vec<f32>, Vec<f32>) {
    let object = (0..shape.object_features())
        .map(|i| Vec2::from_angle(i as f32 * 0.37).y * 0.5)
        .collect();
    let vertices = (0..n * shape.vertex_features())
        .map(|i| Vec2::from_angle(i as f32 * 0.11).x * 0.3)
        .collect();
    (object, vertices)
}

use crate::hash::fnv1a64;

/// FNV-1a 64 over the little-endian bytes of `values`, as 16 hex digits.
pub fn output_fingerprint(values: &[f32]) -> String {
    format!(
        "{:016x}",
        fnv1a64(values.iter().flat_map(|v| v.to_le_bytes()))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_is_fnv1a_over_little_endian_bytes() {
        // 1.0f32 is 3f800000, little-endian 00 00 80 3f.
        assert_eq!(
            output_fingerprint(&[1.0]),
            format!("{:016x}", fnv1a64([0x00, 0x00, 0x80, 0x3f]))
        );
        assert_ne!(output_fingerprint(&[0.0]), output_fingerprint(&[-0.0]));
    }

    #[test]
    fn inputs_follow_the_bench_formulas() {
        let shape = ModelShape::ROLLOUT;
        let (object, vertices) = bench_inputs(shape, 3);
        assert_eq!(object.len(), shape.object_features());
        assert_eq!(vertices.len(), 3 * shape.vertex_features());
        for (i, v) in object.iter().enumerate() {
            assert!(
                (v - (i as f32 * 0.37).sin() * 0.5).abs() < 1e-6,
                "object[{i}] = {v}"
            );
        }
        for (i, v) in vertices.iter().enumerate() {
            assert!(
                (v - (i as f32 * 0.11).cos() * 0.3).abs() < 1e-6,
                "vertices[{i}] = {v}"
            );
        }
    }
}
