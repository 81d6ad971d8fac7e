//! Grips: fixed joints between a hand part and the object while the motion holds it.

use glam::Vec3;
use interdreamer_core::body::{BodyModel, BodyPart, JOINT_COUNT};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::motion::{ContactKind, HumanMotion};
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

struct Active {
    record: usize,
    joint: ImpulseJointHandle,
    part_body: RigidBodyHandle,
    anchor_in_part: Vec3,
    anchor_in_object: Vec3,
}

/// The grip state machine of one simulation.
pub(super) struct Grips<'a> {
    body: &'a BodyModel,
    motion: &'a HumanMotion,
    config: &'a SimConfig,
    hand_vertices: [(BodyPart, Vec<u32>); 2],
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

        // Attempt pending grips whose window contains this frame; drop expired ones.
        let window = self.config.grasp_window_frames.max(1);
        let due = |p: &Pending| {
            frame >= p.start_frame && frame < p.end_frame && frame < p.start_frame + window
        };
        if !self.pending.iter().any(due) {
            self.pending
                .retain(|p| frame < p.start_frame + window && frame < p.end_frame);
            return;
        }
        let Some(pose) = self.motion.poses.get(frame) else {
            return;
        };
        let joints = self.body.forward_kinematics(pose);
        if self
            .body
            .contact
            .skin_positions_into(&joints, &mut self.skinned)
            .is_err()
        {
            return;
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
                anchor_in_part,
                anchor_in_object,
            });
        }
        self.pending = still_pending;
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
