//! Grips: joints between a hand part and the object while the motion holds it.
//!
//! A grip is a fixed joint at the hand's contact vertex, so the object keeps its pose relative to
//! the hand. Two hands on a pole ([`pole_axis_in_object`]) hold it by
//! their positions instead (the floor lamp's stand, the vacuum cleaner's handle): each grip becomes
//! a spherical joint on the pole's axis, level with its vertex. The two points fix that axis, so the
//! object stays as upright as the hands hold it, and the hands' rotations, which the wrists do not
//! hold through a walk (they drift 30 to 40 degrees relative to the lamp), no longer lean it: with
//! fixed joints the lamp leant 32 degrees as it was walked and rocked back into the head when let
//! go. The object is free to turn about its axis, about which gravity has no torque. When one
//! hand lets go, the other's grip is fixed again.

use glam::Vec3;
use interdreamer_core::body::{BodyModel, BodyPart, JOINT_COUNT};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::motion::{ContactKind, HumanMotion, ObjectSpec, pole_axis_in_object};
use interdreamer_core::object::ObjectModel;
use rapier3d::prelude::*;

use super::{BodyColliders, SimConfig, SimError};

/// One grip that was made during a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspRecord {
    /// The hand that gripped.
    pub hand: BodyPart,
    /// The contact-mesh vertex at which the joint was attached.
    pub vertex: u32,
    /// SMPL part (joint index) whose collider the joint is attached to.
    pub joint: usize,
    /// Frame at which the grip was made.
    pub start_frame: usize,
    /// The hold interval's end: the first frame whose object pose the grip no longer sets.
    pub end_frame: usize,
    /// Distance from the vertex to the object's surface when gripping, metres (negative inside).
    pub distance_m: f32,
    /// Largest anchor separation seen while the grip was active, metres.
    pub max_error_m: f32,
}

/// A hand of a hold interval waiting to grip.
struct Pending {
    hand: BodyPart,
    start_frame: usize,
    end_frame: usize,
}

/// A hand's vertex at most this far from the pole's axis (metres, horizontally in the object
/// frame) holds the pole: 3 to 6 cm on the floor lamp and the vacuum cleaner's handle; the clothes
/// rack's top rail is gripped 20 cm from its centre line.
const POLE_GRIP_RADIUS_M: f32 = 0.07;
/// Two hands on the pole at least this far apart along it (metres) fix its axis. (The tripod's
/// hands touch its column only 5 cm apart, and keep fixed grips: 4 cm let it spin and topple.)
const POLE_GRIP_SPAN_M: f32 = 0.08;

struct Active {
    record: usize,
    joint: ImpulseJointHandle,
    part_body: RigidBodyHandle,
    /// The contact vertex the grip was made at, in the part's and the object's frames.
    vertex_in_part: Vec3,
    vertex_in_object: Vec3,
    /// The joint's anchor: the vertex, or its point on the pole while two hands hold the pole.
    anchor_in_part: Vec3,
    anchor_in_object: Vec3,
}

/// The grip state machine of one simulation.
pub(super) struct Grips<'a> {
    body: &'a BodyModel,
    motion: &'a HumanMotion,
    config: &'a SimConfig,
    hand_vertices: [(BodyPart, Vec<u32>); 2],
    /// The pole's axis, `(x, z)` in the object frame, for an object held by a pole
    /// ([`pole_axis_in_object`]).
    pole_axis: Option<glam::Vec2>,
    /// Whether the active grips are spherical joints on the pole.
    on_pole: bool,
    pending: Vec<Pending>,
    active: Vec<Active>,
    records: Vec<GraspRecord>,
    skinned: Vec<Vec3>,
}

impl<'a> Grips<'a> {
    pub(super) fn new(
        body: &'a BodyModel,
        colliders: &BodyColliders,
        motion: &'a HumanMotion,
        object: &ObjectSpec,
        config: &'a SimConfig,
    ) -> Result<Self, SimError> {
        if colliders.parts.len() != JOINT_COUNT {
            return Err(SimError::Body(
                "part colliders do not match the skeleton".into(),
            ));
        }
        let mut pending = Vec::new();
        for interval in &motion.contacts {
            if interval.kind != ContactKind::Hold || interval.end_frame <= interval.start_frame {
                continue;
            }
            for hand in [BodyPart::LeftHand, BodyPart::RightHand] {
                if interval.parts.contains(&hand) {
                    pending.push(Pending {
                        hand,
                        start_frame: interval.start_frame,
                        end_frame: interval.end_frame,
                    });
                }
            }
        }
        let hand_vertices = [
            (
                BodyPart::LeftHand,
                body.contact.coarse_part_vertices(BodyPart::LeftHand),
            ),
            (
                BodyPart::RightHand,
                body.contact.coarse_part_vertices(BodyPart::RightHand),
            ),
        ];
        Ok(Self {
            body,
            motion,
            config,
            hand_vertices,
            pole_axis: pole_axis_in_object(object).map(|p| glam::Vec2::new(p.x, p.z)),
            on_pole: false,
            pending,
            active: Vec::new(),
            records: Vec::new(),
            skinned: vec![Vec3::ZERO; body.contact.vertex_count()],
        })
    }

    /// Whether any grip holds the object now.
    pub(super) fn any_active(&self) -> bool {
        !self.active.is_empty()
    }

    /// Whether a hand is reaching in to grip at `frame`: a pending grip starts within
    /// [`SimConfig::grasp_lead_frames`] or is still being attempted.
    pub(super) fn reaching(&self, frame: usize) -> bool {
        let window = self.config.grasp_window_frames.max(1);
        self.pending.iter().any(|p| {
            frame + self.config.grasp_lead_frames >= p.start_frame
                && frame < p.start_frame + window
                && frame < p.end_frame
        })
    }

    /// Releases the grips that end at `frame` and makes the grips that may start at `frame`,
    /// given the object's current pose and the parts' poses at `frame`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn update(
        &mut self,
        frame: usize,
        world: &mut PhysicsWorld,
        object: RigidBodyHandle,
        part_bodies: &[RigidBodyHandle],
        world_from_object: &RigidTransform,
        model: &ObjectModel,
        part_poses: &[Pose; JOINT_COUNT],
    ) {
        // Release before the step into the interval's end frame, the first frame the motion
        // does not hold: a joint kept through that step ties the object to hands that have
        // already begun to let go (after a throw they stop dead, and so did the object).
        let mut kept = Vec::with_capacity(self.active.len());
        for a in self.active.drain(..) {
            let end = self.records.get(a.record).map_or(0, |r| r.end_frame);
            if frame + 1 >= end {
                world.remove_impulse_joint(a.joint);
            } else {
                kept.push(a);
            }
        }
        self.active = kept;

        'grip: {
            // Attempt pending grips whose window contains this frame; drop expired ones.
            let window = self.config.grasp_window_frames.max(1);
            let due = |p: &Pending| {
                frame >= p.start_frame && frame < p.end_frame && frame < p.start_frame + window
            };
            if !self.pending.iter().any(due) {
                self.pending
                    .retain(|p| frame < p.start_frame + window && frame < p.end_frame);
                break 'grip;
            }
            let Some(pose) = self.motion.poses.get(frame) else {
                break 'grip;
            };
            let joints = self.body.forward_kinematics(pose);
            if self
                .body
                .contact
                .skin_positions_into(&joints, &mut self.skinned)
                .is_err()
            {
                break 'grip;
            }
            let object_from_world = world_from_object.inverse();
            let reach = self.config.grasp_distance_m;
            let mut still_pending = Vec::with_capacity(self.pending.len());
            for p in self.pending.drain(..) {
                if !due(&p) {
                    if frame < p.start_frame + window && frame < p.end_frame {
                        still_pending.push(p);
                    }
                    continue;
                }
                let vertices = self
                    .hand_vertices
                    .iter()
                    .find(|(h, _)| *h == p.hand)
                    .map(|(_, v)| v.as_slice())
                    .unwrap_or(&[]);
                // The hand vertex closest to the object's surface.
                let mut best: Option<(u32, f32, Vec3)> = None;
                for &v in vertices {
                    let Some(&point_in_world) = self.skinned.get(v as usize) else {
                        continue;
                    };
                    let point_in_object = object_from_world.transform_point(point_in_world);
                    let d = match model.sdf.project_within(point_in_object, reach) {
                        Some(proj) => proj.distance,
                        None if model.sdf.contains(point_in_object) => -reach,
                        None => continue,
                    };
                    if best.is_none_or(|(_, bd, _)| d < bd) {
                        best = Some((v, d, point_in_world));
                    }
                }
                let Some((vertex, distance_m, point_in_world)) = best else {
                    still_pending.push(p);
                    continue;
                };
                let joint = self
                    .body
                    .contact
                    .part_labels()
                    .get(vertex as usize)
                    .map_or(0, |l| usize::from(*l));
                let (Some(part_pose), Some(&part_body)) =
                    (part_poses.get(joint), part_bodies.get(joint))
                else {
                    continue;
                };
                let anchor_in_part = part_pose.inverse_transform_point(point_in_world);
                let anchor_in_object = object_from_world.transform_point(point_in_world);
                let world_from_object_pose = super::to_pose(world_from_object);
                let frame1 = Pose::from_translation(anchor_in_part);
                let frame2 = world_from_object_pose.inverse() * (*part_pose * frame1);
                let fixed = FixedJointBuilder::new()
                    .local_frame1(frame1)
                    .local_frame2(frame2)
                    .contacts_enabled(false);
                let handle = world.insert_impulse_joint(part_body, object, fixed);
                self.records.push(GraspRecord {
                    hand: p.hand,
                    vertex,
                    joint,
                    start_frame: frame,
                    end_frame: p.end_frame,
                    distance_m,
                    max_error_m: 0.0,
                });
                self.active.push(Active {
                    record: self.records.len() - 1,
                    joint: handle,
                    part_body,
                    vertex_in_part: anchor_in_part,
                    vertex_in_object: anchor_in_object,
                    anchor_in_part,
                    anchor_in_object,
                });
            }
            self.pending = still_pending;
        }
        self.rejoint(world, object);
    }

    /// The pole's axis `(x, z)` (object frame) while two hands hold the pole one above the other,
    /// `None` otherwise.
    fn pole_line(&self) -> Option<glam::Vec2> {
        let axis = self.pole_axis?;
        let [a, b] = self.active.as_slice() else {
            return None;
        };
        let (p, q) = (a.vertex_in_object, b.vertex_in_object);
        let near = |v: Vec3| glam::Vec2::new(v.x, v.z).distance(axis) <= POLE_GRIP_RADIUS_M;
        (near(p) && near(q) && (p.y - q.y).abs() >= POLE_GRIP_SPAN_M).then_some(axis)
    }

    /// Rebuilds the active grips' joints when they change between fixed joints at their vertices
    /// and spherical joints on the pole (see the module docs), from the bodies' current poses.
    fn rejoint(&mut self, world: &mut PhysicsWorld, object: RigidBodyHandle) {
        let line = self.pole_line();
        let on_pole = line.is_some();
        if on_pole == self.on_pole {
            return;
        }
        self.on_pole = on_pole;
        let Some(object_pose) = world.bodies.get(object).map(|b| *b.position()) else {
            return;
        };
        let axis = line.unwrap_or(glam::Vec2::ZERO);
        for a in &mut self.active {
            let Some(part_pose) = world.bodies.get(a.part_body).map(|b| *b.position()) else {
                continue;
            };
            world.remove_impulse_joint(a.joint);
            if on_pole {
                a.anchor_in_object = Vec3::new(axis.x, a.vertex_in_object.y, axis.y);
                a.anchor_in_part = part_pose
                    .inverse_transform_point(object_pose.transform_point(a.anchor_in_object));
                let spherical = SphericalJointBuilder::new()
                    .local_anchor1(a.anchor_in_part)
                    .local_anchor2(a.anchor_in_object)
                    .contacts_enabled(false);
                a.joint = world.insert_impulse_joint(a.part_body, object, spherical);
            } else {
                a.anchor_in_part = a.vertex_in_part;
                a.anchor_in_object = a.vertex_in_object;
                let frame1 = Pose::from_translation(a.anchor_in_part);
                let frame2 = object_pose.inverse() * (part_pose * frame1);
                let fixed = FixedJointBuilder::new()
                    .local_frame1(frame1)
                    .local_frame2(frame2)
                    .contacts_enabled(false);
                a.joint = world.insert_impulse_joint(a.part_body, object, fixed);
            }
        }
    }

    /// The largest anchor separation of the active grips now (updates each record's maximum).
    pub(super) fn error_m(&mut self, world: &PhysicsWorld, object: RigidBodyHandle) -> f32 {
        let Some(object_body) = world.bodies.get(object) else {
            return 0.0;
        };
        let mut worst = 0.0f32;
        for a in &self.active {
            let Some(part) = world.bodies.get(a.part_body) else {
                continue;
            };
            let on_hand = part.position().transform_point(a.anchor_in_part);
            let on_object = object_body.position().transform_point(a.anchor_in_object);
            let e = on_hand.distance(on_object);
            if let Some(r) = self.records.get_mut(a.record) {
                r.max_error_m = r.max_error_m.max(e);
            }
            worst = worst.max(e);
        }
        worst
    }

    pub(super) fn into_records(self) -> Vec<GraspRecord> {
        self.records
    }
}
