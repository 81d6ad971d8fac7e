//! The kinematic prior of a step: where the object would go if it kept moving with the human
//! points attached to it. The network predicts the object's pose relative to this prior, so a
//! held object needs no correction and the network learns only what contact does not explain
//! (slips, releases, pushes that do not move the object, free flight).
//!
//! A point is attached when, at the last known frame, it is within [`ATTACH_RADIUS`] of the
//! object's surface, and over the step's past frames it stayed within [`ATTACH_DRIFT`] of the same
//! place on the object, while the object was off the floor or moving (see [`MIN_PAST_MOTION`]).
//! The prior is the rigid motion that best carries the attached points from
//! the last known frame to each future frame (Horn's quaternion fit, or their mean translation when
//! they are too few or too close together to fix a rotation). With no attached point, or a single
//! past frame (the initial step, which cannot tell a grasp from a touch), the prior is the object
//! staying where it is.

use glam::{Quat, Vec3};

use crate::geometry::RigidTransform;
use crate::object::ObjectModel;

use super::points::ActionPoints;

/// A point this close to the surface (|SDF|, metres) at the last known frame can be attached.
pub const ATTACH_RADIUS: f32 = 0.02;
/// An attached point moved at most this far over the object's surface in the past frames
/// (metres, in the object's frame).
pub const ATTACH_DRIFT: f32 = 0.01;
/// An object resting on the floor counts as moving with its points only when, over the past
/// frames, it moved at least this far (metres) or turned at least [`MIN_PAST_TURN`]: a still
/// object on the floor under still points (a seat under a sitter, a box a hand rests on, a push
/// that does not move it) is not being carried, and the points leaving it (standing up, letting
/// go) must not take it along. An object off the floor ([`AIRBORNE_M`]) is held by whatever it
/// is attached to.
pub const MIN_PAST_MOTION: f32 = 0.01;
/// The object's lowest vertex higher than this above the floor (metres): it is off the floor.
pub const AIRBORNE_M: f32 = 0.03;
/// See [`MIN_PAST_MOTION`] (radians).
pub const MIN_PAST_TURN: f32 = 0.05;
/// Attached points spread over less than this (metres, farthest from their centroid) fix only a
/// translation.
pub const MIN_ROTATION_SPREAD: f32 = 0.03;

/// The attached points among `point_ids` at frame `t`, given the object's past poses
/// (`t - H + 1 ..= t`, oldest first).
pub fn attached_points(
    object: &ObjectModel,
    points: &ActionPoints,
    point_ids: &[usize],
    world_from_object_past: &[RigidTransform],
    t: usize,
) -> Vec<usize> {
    let h = world_from_object_past.len();
    let Some(world_from_now) = world_from_object_past.last() else {
        return Vec::new();
    };
    if h < 2 {
        return Vec::new();
    }
    let oldest = &world_from_object_past[0];
    let moved = oldest.translation.distance(world_from_now.translation) >= MIN_PAST_MOTION
        || oldest.rotation.angle_between(world_from_now.rotation) >= MIN_PAST_TURN;
    let lowest = object
        .mesh
        .positions()
        .iter()
        .map(|p| world_from_now.transform_point(*p).y)
        .fold(f32::INFINITY, f32::min);
    if !moved && lowest <= AIRBORNE_M {
        return Vec::new();
    }
    // Each past pose inverted once, not once per point.
    let object_from_world_past: Vec<RigidTransform> = world_from_object_past
        .iter()
        .map(RigidTransform::inverse)
        .collect();
    let now_from_world = world_from_now.inverse();
    let now = points.at(t as isize);
    let first = t as isize + 1 - h as isize;
    point_ids
        .iter()
        .copied()
        .filter(|&i| {
            let Some(p) = now.get(i) else {
                return false;
            };
            let on_object = now_from_world.transform_point(*p);
            if object.signed_distance(on_object).abs() > ATTACH_RADIUS {
                return false;
            }
            object_from_world_past
                .iter()
                .enumerate()
                .all(|(k, object_from_world)| {
                    points.at(first + k as isize).get(i).is_some_and(|q| {
                        object_from_world.transform_point(*q).distance(on_object) <= ATTACH_DRIFT
                    })
                })
        })
        .collect()
}

/// The prior pose of the object at each of the `future` frames after `t`: the object at
/// `world_from_now` carried by the rigid motion of the `attached` points from frame `t`.
pub fn prior_poses(
    points: &ActionPoints,
    attached: &[usize],
    world_from_now: &RigidTransform,
    t: usize,
    future: usize,
) -> Vec<RigidTransform> {
    if attached.is_empty() {
        return vec![*world_from_now; future];
    }
    let at_now = points.at(t as isize);
    let from: Vec<Vec3> = attached
        .iter()
        .map(|&i| at_now.get(i).copied().unwrap_or(Vec3::ZERO))
        .collect();
    (1..=future)
        .map(|k| {
            let at_then = points.at((t + k) as isize);
            let to: Vec<Vec3> = attached
                .iter()
                .map(|&i| at_then.get(i).copied().unwrap_or(Vec3::ZERO))
                .collect();
            rigid_fit(&from, &to).mul(world_from_now)
        })
        .collect()
}

/// The rigid motion `M` minimising Σ |M aᵢ − bᵢ|² (Horn 1987, unit quaternions), or the mean
/// translation when the points cannot fix a rotation. `a` and `b` have the same length.
pub fn rigid_fit(a: &[Vec3], b: &[Vec3]) -> RigidTransform {
    let n = a.len().min(b.len());
    if n == 0 {
        return RigidTransform::IDENTITY;
    }
    let ca = a.iter().take(n).copied().sum::<Vec3>() / n as f32;
    let cb = b.iter().take(n).copied().sum::<Vec3>() / n as f32;
    let spread = a
        .iter()
        .take(n)
        .map(|p| p.distance(ca))
        .fold(0.0f32, f32::max);
    if n < 3 || spread < MIN_ROTATION_SPREAD {
        return RigidTransform::new(Quat::IDENTITY, cb - ca);
    }
    // Cross-covariance S[r][c] = Σ a_r b_c of the centred points.
    let mut s = [[0.0f32; 3]; 3];
    for (p, q) in a.iter().zip(b).take(n) {
        let (p, q) = ((*p - ca).to_array(), (*q - cb).to_array());
        for (r, row) in s.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v += p[r] * q[c];
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let m = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    // The eigenvector of the largest eigenvalue, by power iteration on m + shift·I (the shift, a
    // bound on every eigenvalue's size, makes them all non-negative), from the identity.
    let shift = m.iter().flatten().map(|v| v * v).sum::<f32>().sqrt();
    let mut v = [1.0f32, 0.0, 0.0, 0.0];
    for _ in 0..64 {
        let mut next = [0.0f32; 4];
        for (r, out) in next.iter_mut().enumerate() {
            *out = shift * v[r] + (0..4).map(|c| m[r][c] * v[c]).sum::<f32>();
        }
        let len = next.iter().map(|x| x * x).sum::<f32>().sqrt();
        if len.is_nan() || len <= 1e-12 || !len.is_finite() {
            return RigidTransform::new(Quat::IDENTITY, cb - ca);
        }
        v = next.map(|x| x / len);
    }
    let rotation = Quat::from_xyzw(v[1], v[2], v[3], v[0]).normalize();
    if !rotation.is_finite() {
        return RigidTransform::new(Quat::IDENTITY, cb - ca);
    }
    RigidTransform::new(rotation, cb - rotation * ca)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud() -> Vec<Vec3> {
        vec![
            Vec3::new(0.1, 0.0, 0.0),
            Vec3::new(-0.1, 0.05, 0.02),
            Vec3::new(0.0, 0.12, -0.04),
            Vec3::new(0.03, -0.08, 0.1),
            Vec3::new(-0.06, 0.02, -0.09),
        ]
    }

    #[test]
    fn recovers_a_rigid_motion_and_falls_back_to_a_translation() {
        let motion = RigidTransform::new(
            Quat::from_axis_angle(Vec3::new(0.3, 1.0, -0.2).normalize(), 2.4),
            Vec3::new(0.5, -0.2, 1.0),
        );
        let a = cloud();
        let b: Vec<Vec3> = a.iter().map(|p| motion.transform_point(*p)).collect();
        let fit = rigid_fit(&a, &b);
        for (p, q) in a.iter().zip(&b) {
            assert!(fit.transform_point(*p).distance(*q) < 1e-4, "{fit:?}");
        }
        // Two points close together: only their mean translation.
        let near = [Vec3::ZERO, Vec3::new(0.01, 0.0, 0.0)];
        let moved = near.map(|p| motion.transform_point(p));
        let fit = rigid_fit(&near, &moved);
        assert!(fit.rotation.angle_between(Quat::IDENTITY) < 1e-6);
        let mean_a = (near[0] + near[1]) * 0.5;
        let mean_b = (moved[0] + moved[1]) * 0.5;
        assert!(fit.transform_point(mean_a).distance(mean_b) < 1e-5);
        assert_eq!(rigid_fit(&[], &[]), RigidTransform::IDENTITY);
    }
}
