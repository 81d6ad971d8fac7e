//! The continuous 6D rotation representation (Zhou et al. 2019): the first two columns of the
//! rotation matrix. Decoding orthonormalises them (Gram–Schmidt), so any network output that is
//! not degenerate maps to a rotation.

use glam::{Mat3, Quat, Vec3};

/// The first two columns of `rotation`'s matrix: `[c0.x, c0.y, c0.z, c1.x, c1.y, c1.z]`.
pub fn encode(rotation: Quat) -> [f32; 6] {
    let m = Mat3::from_quat(rotation);
    [
        m.x_axis.x, m.x_axis.y, m.x_axis.z, m.y_axis.x, m.y_axis.y, m.y_axis.z,
    ]
}

/// The rotation whose first two matrix columns are nearest `six` (Gram–Schmidt), or `None` when
/// the values are not finite or the two columns are (nearly) zero or parallel.
pub fn decode(six: &[f32; 6]) -> Option<Quat> {
    let a = Vec3::new(six[0], six[1], six[2]);
    let b = Vec3::new(six[3], six[4], six[5]);
    let x = a.try_normalize()?;
    let y = (b - x * x.dot(b)).try_normalize()?;
    let z = x.cross(y);
    let q = Quat::from_mat3(&Mat3::from_cols(x, y, z));
    (q.is_finite() && q.length_squared() > 1e-12).then(|| q.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_orthonormalisation() {
        for (axis, angle) in [
            (Vec3::Y, 0.0),
            (Vec3::Y, 1.3),
            (Vec3::new(1.0, 2.0, -0.5).normalize(), 2.9),
            (Vec3::X, -3.1),
        ] {
            let q = Quat::from_axis_angle(axis, angle);
            let back = decode(&encode(q)).unwrap();
            assert!(q.dot(back).abs() > 1.0 - 1e-6, "{q:?} -> {back:?}");
            // Scaled, skewed columns decode to the same rotation.
            let e = encode(q);
            let c1 = Vec3::new(e[3], e[4], e[5]) * 0.5 + Vec3::new(e[0], e[1], e[2]) * 0.3;
            let skewed = [e[0] * 2.0, e[1] * 2.0, e[2] * 2.0, c1.x, c1.y, c1.z];
            let back = decode(&skewed).unwrap();
            assert!(q.dot(back).abs() > 1.0 - 1e-5);
        }
    }

    #[test]
    fn degenerate_outputs_are_rejected() {
        assert!(decode(&[0.0; 6]).is_none());
        assert!(decode(&[1.0, 0.0, 0.0, 2.0, 0.0, 0.0]).is_none());
        assert!(decode(&[f32::NAN, 0.0, 0.0, 0.0, 1.0, 0.0]).is_none());
    }
}
