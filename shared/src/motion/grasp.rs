//! Where hands hold an object and where a held object sits on the body, by object shape and class.

use glam::{Quat, Vec3};

use super::ObjectSpec;
use super::targets::{forward, left, yaw};
use crate::geometry::RigidTransform;
use crate::object::ObjectClass;

/// How an object is gripped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum GraspStyle {
    /// Palms on the left and right sides (boxes, balls, chairs, tables by their top edges).
    Sides,
    /// One hand on a handle on top (suitcase, toolbox, backpack), carried hanging at the side.
    TopHandle,
    /// Both hands around a tall pole or handle (mop, lamp, tripod, clothes stand, vacuum).
    Pole,
}

/// A pole-gripped object wider than this (metres, half its width across the person) is a frame
/// held by its top rail (a clothes rack), not by a pole at its centre.
const FRAME_HALF_WIDTH_M: f32 = 0.5;

/// A grip on the object, in the object frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Grip {
    pub point: Vec3,
    pub fingers: Vec3,
    pub palm: Vec3,
    /// A palm pressed flat on a face, free to turn about its normal ([`HandTarget::spin`]).
    ///
    /// [`HandTarget::spin`]: super::targets::HandTarget::spin
    pub spin: bool,
}

impl Grip {
    /// The grip in the world, for the object at `world_from_object`.
    pub fn in_world(&self, world_from_object: &RigidTransform) -> Grip {
        Grip {
            point: world_from_object.transform_point(self.point),
            fingers: world_from_object.transform_vector(self.fingers),
            palm: world_from_object.transform_vector(self.palm),
            spin: self.spin,
        }
    }

    /// A world grip expressed in the object frame.
    pub fn from_world(grip_in_world: &Grip, world_from_object: &RigidTransform) -> Grip {
        let object_from_world = world_from_object.inverse();
        Grip {
            point: object_from_world.transform_point(grip_in_world.point),
            fingers: object_from_world.transform_vector(grip_in_world.fingers),
            palm: object_from_world.transform_vector(grip_in_world.palm),
            spin: grip_in_world.spin,
        }
    }
}

/// The grasp style for an object.
pub(crate) fn style(object: &ObjectSpec) -> GraspStyle {
    let size = object.size();
    match object.class {
        ObjectClass::Wearable => GraspStyle::TopHandle,
        ObjectClass::HandHeld if size.y > 0.9 => GraspStyle::Pole,
        ObjectClass::HandHeld if size.y >= 0.2 && size.x >= 0.3 => GraspStyle::TopHandle,
        ObjectClass::Pushable if size.y > 1.0 => GraspStyle::Pole,
        _ => GraspStyle::Sides,
    }
}

/// The heights above an object's bottom (metres, `[upper, lower]`) at which two hands grip a
/// pole, for an object `height` tall: the upper at 85% of it, at most 1.1 m, the lower 15 cm
/// below.
pub(crate) fn pole_grip_heights(height: f32) -> [f32; 2] {
    let top = (0.85 * height).min(1.1);
    [top, top - 0.15]
}

/// The bottom of the pole a [`GraspStyle::Pole`] grip holds, in the object frame
/// ([`ObjectSpec::pole_centre`] at the bottom of the bounding box); the pole runs up along +Y.
fn pole_bottom_in_object(object: &ObjectSpec) -> Vec3 {
    Vec3::new(
        object.pole_centre.x,
        object.min_in_object.y,
        object.pole_centre.y,
    )
}

/// For an object both hands hold by a tall pole or handle ([`GraspStyle::Pole`]), one above the
/// other, the bottom of that pole in the object frame (it runs up along +Y); `None` for objects
/// gripped otherwise. (A wide frame held by its top rail, the clothes rack, has this style too,
/// but its grips are side by side, away from the line.)
pub fn pole_axis_in_object(object: &ObjectSpec) -> Option<Vec3> {
    (style(object) == GraspStyle::Pole).then(|| pole_bottom_in_object(object))
}

/// Height above the object's bottom at which side grips sit.
pub(crate) fn side_grip_height(object: &ObjectSpec) -> f32 {
    let h = object.size().y;
    match object.class {
        ObjectClass::Sittable if h > 0.7 => object.seat_height(),
        // Stools and tables: by the top edges.
        ObjectClass::Sittable | ObjectClass::Pushable => (h - 0.03).max(0.5 * h),
        _ => 0.5 * h,
    }
}

/// The bottom centre of the object's bounding box, object frame.
pub(crate) fn bottom_centre(object: &ObjectSpec) -> Vec3 {
    let c = 0.5 * (object.min_in_object + object.max_in_object);
    Vec3::new(c.x, object.min_in_object.y, c.z)
}

/// Half the object's horizontal extent along the unit world direction `dir` when placed at
/// `world_from_object`.
pub(crate) fn half_extent(
    object: &ObjectSpec,
    world_from_object: &RigidTransform,
    dir: Vec3,
) -> f32 {
    let half = 0.5 * object.size();
    extent_along(glam::Vec2::new(half.x, half.z), world_from_object, dir)
}

/// How far a footprint of half extents `half` (`[x, z]`, object frame) reaches from its centre
/// along the unit world direction `dir` when placed at `world_from_object`.
fn extent_along(half: glam::Vec2, world_from_object: &RigidTransform, dir: Vec3) -> f32 {
    let local = world_from_object.rotation.conjugate() * dir;
    local.x.abs() * half.x + local.z.abs() * half.y
}

/// How far (metres) the object's footprint reaches from its centre along the unit world
/// direction `dir` when placed at `world_from_object` ([`ObjectSpec::support_half_extent`]).
pub(crate) fn support_extent(
    object: &ObjectSpec,
    world_from_object: &RigidTransform,
    dir: Vec3,
) -> f32 {
    extent_along(object.support_half_extent, world_from_object, dir)
}

/// The world position of the bottom centre of the object.
pub(crate) fn world_bottom_centre(object: &ObjectSpec, world_from_object: &RigidTransform) -> Vec3 {
    world_from_object.transform_point(bottom_centre(object))
}

/// A transform that puts the object's bottom centre at `bottom_in_world` with yaw `object_yaw`.
pub(crate) fn placed(
    object: &ObjectSpec,
    bottom_in_world: Vec3,
    object_yaw: f32,
) -> RigidTransform {
    let r = yaw(object_yaw);
    RigidTransform::new(r, bottom_in_world - r * bottom_centre(object))
}

/// World grips for the hands `which` (`[left, right]`) on the object at `world_from_object`, for
/// a person facing `heading`. `None` for a hand that does not grip.
pub(crate) fn grips(
    object: &ObjectSpec,
    world_from_object: &RigidTransform,
    heading: f32,
    which: [bool; 2],
) -> [Option<Grip>; 2] {
    let fwd = forward(heading);
    let lft = left(heading);
    let bottom = world_bottom_centre(object, world_from_object);
    let size = object.size();
    // Half the object's width across the person.
    let half = half_extent(object, world_from_object, lft);
    let mut out = [None, None];
    match style(object) {
        GraspStyle::Sides => {
            let gh = side_grip_height(object);
            let depth = half_extent(object, world_from_object, fwd);
            for (s, slot) in out.iter_mut().enumerate() {
                if !which[s] {
                    continue;
                }
                let side = if s == 0 { 1.0 } else { -1.0 };
                // Wide objects: grip the near corners' sides a little towards the person.
                let toward = if half > 0.3 { -0.5 * depth } else { 0.0 };
                let point = bottom + Vec3::Y * gh + lft * (side * half) + fwd * toward;
                let grip = Grip {
                    point,
                    fingers: (fwd - 0.3 * Vec3::Y).normalize(),
                    palm: -lft * side,
                    spin: false,
                };
                *slot = Some(Grip::from_world(&grip, world_from_object));
            }
        }
        GraspStyle::TopHandle => {
            // One hand: the right unless only the left is asked.
            let s = if which[1] { 1 } else { 0 };
            let side = if s == 0 { 1.0 } else { -1.0 };
            let grip = Grip {
                point: bottom + Vec3::Y * size.y,
                fingers: (fwd * 0.3 - lft * side).normalize(),
                palm: Vec3::NEG_Y,
                spin: false,
            };
            out[s] = Some(Grip::from_world(&grip, world_from_object));
        }
        GraspStyle::Pole if half > FRAME_HALF_WIDTH_M => {
            // A wide frame (a clothes rack) has no pole at its centre: both hands on its top
            // rail, shoulder width apart, palms down.
            for (s, slot) in out.iter_mut().enumerate() {
                if !which[s] && which != [false, false] {
                    continue;
                }
                let side = if s == 0 { 1.0 } else { -1.0 };
                let grip = Grip {
                    point: bottom + Vec3::Y * size.y + lft * (side * 0.2),
                    fingers: fwd,
                    palm: Vec3::NEG_Y,
                    spin: false,
                };
                *slot = Some(Grip::from_world(&grip, world_from_object));
            }
        }
        GraspStyle::Pole => {
            let heights = pole_grip_heights(size.y);
            let pole_bottom = world_from_object.transform_point(pole_bottom_in_object(object));
            // The upper hand is the right unless only the left grips.
            let upper = if which[1] { 1 } else { 0 };
            for (s, slot) in out.iter_mut().enumerate() {
                if !which[s] && which != [false, false] {
                    continue;
                }
                let side = if s == 0 { 1.0 } else { -1.0 };
                let h = if s == upper { heights[0] } else { heights[1] };
                let grip = Grip {
                    point: pole_bottom + Vec3::Y * h - fwd * 0.03 + lft * (side * 0.03),
                    fingers: (lft * -side).normalize(),
                    palm: fwd,
                    spin: false,
                };
                *slot = Some(Grip::from_world(&grip, world_from_object));
            }
        }
    }
    out
}

/// How far out from the body's centre line (metres) the near side of an object carried by its
/// handle hangs: clear of the thigh even when the simulated hand sits 10 to 18 cm from where the
/// motion puts it.
const HANDLE_CARRY_CLEARANCE_M: f32 = 0.25;

/// Where the object sits while carried, relative to the body frame (pelvis on the ground,
/// facing +Z): `body_from_object`, for an object currently at `world_from_object` and a body frame
/// `world_from_body`. Keeps the object's yaw relative to the body except for handle carries.
pub(crate) fn carry_pose(
    object: &ObjectSpec,
    world_from_object: &RigidTransform,
    world_from_body: &RigidTransform,
    grip_hand: usize,
) -> RigidTransform {
    let body_from_object_now = world_from_body.inverse().mul(world_from_object);
    let rotation = body_from_object_now.rotation;
    let size = object.size();
    let bottom_now = bottom_centre(object);
    let r = |q: Quat| RigidTransform::new(q, Vec3::ZERO);
    match style(object) {
        GraspStyle::Sides => {
            let tmp = r(rotation);
            let depth = half_extent(object, &tmp, Vec3::Z);
            let gh = side_grip_height(object);
            let bottom = Vec3::new(0.0, 1.0 - gh, 0.17 + depth);
            RigidTransform::new(rotation, bottom - rotation * bottom_now)
        }
        GraspStyle::TopHandle => {
            let side = if grip_hand == 0 { 1.0 } else { -1.0 };
            // Long side along the walking direction, turned a quarter turn towards the hand's
            // side (mirrored between the hands). Turned the same way for both, the right hand's
            // grip turned with it past what the wrist follows: the hand came out of the lift
            // 150 degrees from its grip, and the simulated suitcase, toolbox or backpack hung
            // upside down over it, 0.5 to 1.4 m from where the motion carried it.
            let q = Quat::from_rotation_y(side * core::f32::consts::FRAC_PI_2);
            let tmp = r(q);
            let thick = half_extent(object, &tmp, Vec3::X);
            let top = Vec3::new(side * (HANDLE_CARRY_CLEARANCE_M + thick), 0.76, 0.03);
            let bottom = top - Vec3::Y * size.y;
            RigidTransform::new(q, bottom - q * bottom_now)
        }
        GraspStyle::Pole => {
            let bottom = Vec3::new(0.0, 0.15, 0.35);
            RigidTransform::new(rotation, bottom - rotation * bottom_now)
        }
    }
}
