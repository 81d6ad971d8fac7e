//! The motion of an object nothing touches: in the air it keeps its velocity and spin and falls
//! under gravity; on the floor a ball rolls on, slowed by rolling resistance, so that a kicked,
//! thrown or rolled ball carries its momentum, and anything else rests where it is (pushes,
//! pulls and drags are planned with the object stopping where the hands let go).

use glam::{Quat, Vec3};

use super::Refiner;
use crate::geometry::RigidTransform;
use crate::motion::ROLL_DECEL_MPS2;
use crate::object::ObjectClass;

const GRAVITY: f32 = 9.81;
/// The object is on the floor when its lowest point is within this (metres).
const ON_FLOOR_M: f32 = 0.002;
/// A ball slower than this along the floor (m/s) is at rest: the optimiser's last nudges do not
/// roll it.
const AT_REST_MPS: f32 = 0.05;

impl Refiner<'_> {
    /// The next pose of an object nothing touches, from its last two poses (most recent first):
    /// in the air it keeps its velocity and spin and falls under gravity; where it lands a ball
    /// keeps its speed along the floor and anything else comes to rest half a step on; on the
    /// floor (lowest point within 2 mm of it) a ball rolls on without slipping, slowed by
    /// [`ROLL_DECEL_MPS2`], until it stops, and anything else stays where it is. It never ends
    /// below the floor.
    pub fn untouched_step(&self, last: RigidTransform, before: RigidTransform) -> RigidTransform {
        let dt = 1.0 / crate::motion::FPS as f32;
        let lowest = self
            .hull_in_object
            .iter()
            .map(|p| last.transform_point(*p).y)
            .fold(f32::INFINITY, f32::min);
        let centre = last.transform_point(self.centre_in_object);
        // Velocity per frame from the last two poses, about the centre.
        let velocity = centre - before.transform_point(self.centre_in_object);
        let mut next = last;
        if lowest.is_finite() && lowest > ON_FLOOR_M {
            let spin = (last.rotation * before.rotation.inverse()).normalize();
            let rotation = (spin * last.rotation).normalize();
            let moved = centre + velocity + Vec3::new(0.0, -GRAVITY * dt * dt, 0.0);
            next = RigidTransform::new(rotation, moved - rotation * self.centre_in_object);
            if self.lift_out_of_floor(&mut next) > 0.0 {
                // Landed, as it was turned: a ball rolls on at its speed along the floor;
                // anything else comes to rest half a step on.
                let along_floor = Vec3::new(velocity.x, 0.0, velocity.z);
                let kept = if self.object.class == ObjectClass::Kickable {
                    1.0
                } else {
                    0.5
                };
                next = last;
                next.translation += along_floor * kept;
                next.translation.y -= lowest;
            }
            return next;
        }
        let along_floor = Vec3::new(velocity.x, 0.0, velocity.z);
        let speed = along_floor.length() / dt;
        if let Some(heading) = along_floor.try_normalize()
            && speed >= AT_REST_MPS
            && self.object.class == ObjectClass::Kickable
        {
            // A ball rolls on without slipping, about the horizontal axis across its heading.
            let travel = (speed - ROLL_DECEL_MPS2 * dt).max(0.0) * dt;
            let radius = self.centre_in_object.y.max(0.02);
            let axis = Vec3::Y.cross(heading).normalize_or(Vec3::X);
            let rotation =
                (Quat::from_axis_angle(axis, travel / radius) * last.rotation).normalize();
            next = RigidTransform::new(
                rotation,
                centre + heading * travel - rotation * self.centre_in_object,
            );
            // It stays on the floor: a turned hull rests on its new lowest point.
            let lowest = self
                .hull_in_object
                .iter()
                .map(|p| next.transform_point(*p).y)
                .fold(f32::INFINITY, f32::min);
            if lowest.is_finite() {
                next.translation.y -= lowest;
            }
            return next;
        }
        self.lift_out_of_floor(&mut next);
        next
    }
}
