//! Physics simulation of one human-object interaction with rapier3d.
//!
//! The human is kinematic: one rigid body per SMPL part ([`body::BodyColliders`]), moved to the
//! motion's poses, interpolated over [`SimConfig::substeps`] physics steps per 30 fps frame (so
//! the solver sees the parts' real velocities when they push or kick). The object is a dynamic
//! body with the catalogue's mass and friction ([`object::ObjectPhysics`]) that starts at the
//! motion's `world_from_object_rest`. The ground is a fixed box with its top at y = 0.
//!
//! Grasping ([`grasp`]): when a `Hold` contact interval of the motion starts, each hand it names
//! whose closest contact-mesh vertex is within [`SimConfig::grasp_distance_m`] of the object's
//! surface gets a fixed joint at that vertex; two hands on a pole get spherical joints on it
//! instead ([`grasp`]). A grip is tried on each of the interval's first
//! [`SimConfig::grasp_window_frames`] frames, so a hand that arrives a frame late still grips.
//! The joint is removed before the step into the interval's end frame, so a thrown object leaves
//! the hands at their speed. While any joint holds the object, contacts between
//! the object and the human's other colliders are switched off (the forearms of a two-handed
//! carry would otherwise fight the grip). They are off, too, while the hands reach in to grip
//! ([`SimConfig::grasp_lead_frames`] before the interval starts, until the grip is made or its
//! window ends), or the reach knocks thin objects out of the hand's grasp distance. After a release they stay off for
//! [`SimConfig::release_open_frames`], and then until no human collider
//! is inside the object by more than [`SimConfig::release_clearance_m`]: the hands open and the
//! object drops out of them, where the solver would otherwise push it out of an infinite-mass
//! kinematic body at once and fling it (that flung released objects at up to 70 m/s). Resting,
//! sitting, pushing and kicking are left to the contact solver. The object has angular damping (the rolling resistance rapier does not
//! model, so a kicked ball slows down and stops), and its speed is capped at
//! [`SimConfig::max_speed_mps`] as a last guard against solver blow-ups.
//!
//! Frames: everything is in the world frame (metres, Y up, ground y = 0); the object body's frame
//! is the object frame of its mesh.

pub mod body;
mod grasp;
pub mod object;

use glam::Vec3;
use interdreamer_core::body::{BodyModel, JOINT_COUNT};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::motion::{HumanMotion, ObjectSpec};
use interdreamer_core::object::ObjectModel;
use rapier3d::prelude::*;

pub use body::BodyColliders;
pub use grasp::GraspRecord;
pub use object::{ObjectPhysics, ShapeKind};

/// Output frame rate, frames per second.
pub const FPS: f32 = 30.0;

/// Errors from building or running a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The body model cannot be turned into colliders.
    #[error("simulation body: {0}")]
    Body(String),
    /// The object cannot be turned into a rigid body.
    #[error("simulation object: {0}")]
    Object(String),
    /// The motion or configuration is unusable.
    #[error("simulation input: {0}")]
    Input(String),
}

/// Which of the human's colliders may touch the object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactParts {
    /// Only the SMPL parts that belong to a body part named by one of the motion's contact
    /// intervals (hands for a push, the pelvis for a sit, a foot for a kick); the rest pass
    /// through the object. Kinematic motion is not perfect: without this, a leg that brushes a
    /// pushed box or a thigh that clips a stool while turning to sit would bat the object away
    /// with the infinite mass of a kinematic body.
    Intended,
    /// Every part collides with the object.
    All,
}

/// Simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Physics steps per output frame (the step is `1 / (30 * substeps)` s).
    pub substeps: u32,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// A hand grips only when it is at most this far from the object's surface, metres.
    pub grasp_distance_m: f32,
    /// Frames after a hold interval starts in which a grip is still attempted.
    pub grasp_window_frames: usize,
    /// Frames before a hold interval starts in which the hands reaching in to grip no longer
    /// collide with the object (with the grip window after it). The synthesised reach ends
    /// pressed on the surface, and thin or top-heavy objects (a mop, a tripod) were knocked out
    /// of reach before the grip was made.
    pub grasp_lead_frames: usize,
    /// Friction of the ground and of the human's colliders.
    pub ground_friction: f32,
    /// See [`Self::ground_friction`].
    pub body_friction: f32,
    /// Which human parts collide with the object.
    pub contact_parts: ContactParts,
    /// After a release, human contacts stay off while a human collider is inside the object by
    /// more than this, metres.
    pub release_clearance_m: f32,
    /// After a release, human contacts also stay off for this many frames, however deep the
    /// colliders are: the hands open as they let go. With contacts back at once, the hands'
    /// colliders on either side of a thrown box pinched it and stopped it in the air.
    pub release_open_frames: usize,
    /// The object's linear damping, 1/s (air drag). Off by default: it let a stool under a
    /// sitter creep.
    pub linear_damping: f32,
    /// The object's angular damping, 1/s (rolling resistance).
    pub angular_damping: f32,
    /// The object's speed is capped at this after each solver step, m/s.
    pub max_speed_mps: f32,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            substeps: 4,
            solver_iterations: 4,
            grasp_distance_m: 0.02,
            grasp_window_frames: 6,
            grasp_lead_frames: 30,
            ground_friction: 0.8,
            body_friction: 0.4,
            contact_parts: ContactParts::Intended,
            release_clearance_m: 0.005,
            release_open_frames: 6,
            linear_damping: 0.0,
            angular_damping: 1.0,
            max_speed_mps: 20.0,
        }
    }
}

/// The result of simulating one motion.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOutput {
    /// The object's pose in each frame, `world_from_object` (frame 0 is the rest pose).
    pub world_from_object: Vec<RigidTransform>,
    /// Every grip that was made, in the order made.
    pub grasps: Vec<GraspRecord>,
    /// Per frame, the largest distance (metres) between the hand's and the object's anchor of
    /// any active grip (0 when nothing is gripped): how well the joint holds.
    pub grasp_error_m: Vec<f32>,
    /// Per frame, a bit mask of the SMPL parts (bit `j` = joint `j`) whose colliders touch the
    /// object at the end of the frame (solver contacts, so not while contacts are off for a grip).
    pub touching_parts: Vec<u32>,
}

const HUMAN_GROUP: Group = Group::GROUP_1;
const OBJECT_GROUP: Group = Group::GROUP_2;
const GROUND_GROUP: Group = Group::GROUP_3;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// Converts a core transform to rapier's pose type (the same glam types underneath).
pub fn to_pose(t: &RigidTransform) -> Pose {
    Pose::from_parts(t.translation, t.rotation)
}

/// Converts rapier's pose to a core transform.
pub fn from_pose(p: &Pose) -> RigidTransform {
    RigidTransform::new(p.rotation, p.translation)
}

/// Per-frame `world_from_rest` of every SMPL part (see [`body`]).
fn part_poses(body: &BodyModel, motion: &HumanMotion) -> Vec<[Pose; JOINT_COUNT]> {
    motion
        .poses
        .iter()
        .map(|pose| {
            let joints = body.forward_kinematics(pose);
            std::array::from_fn(|j| body::world_from_rest(&joints, body.skeleton.rest_joints[j], j))
        })
        .collect()
}

fn lerp_pose(a: &Pose, b: &Pose, t: f32) -> Pose {
    Pose::from_parts(
        a.translation.lerp(b.translation, t),
        a.rotation.slerp(b.rotation, t).normalize(),
    )
}

/// Simulates `motion` with the human as kinematic colliders and `object` as a dynamic body.
///
/// `colliders` must come from `body` ([`BodyColliders::new`]); `model` is the object's mesh and
/// SDF (grip distances), `physics` its shape, mass and friction.
pub fn simulate(
    body: &BodyModel,
    colliders: &BodyColliders,
    model: &ObjectModel,
    physics: &ObjectPhysics,
    motion: &HumanMotion,
    config: &SimConfig,
) -> Result<SimOutput, SimError> {
    if motion.poses.is_empty() {
        return Err(SimError::Input("the motion has no frames".into()));
    }
    if config.substeps == 0 || config.substeps > 64 {
        return Err(SimError::Input(format!(
            "substeps must be in 1..=64, got {}",
            config.substeps
        )));
    }
    if colliders.parts.len() != JOINT_COUNT {
        return Err(SimError::Body(format!(
            "expected {JOINT_COUNT} part colliders, got {}",
            colliders.parts.len()
        )));
    }
    let rest = &motion.world_from_object_rest;
    if !(rest.translation.is_finite() && rest.rotation.is_finite()) {
        return Err(SimError::Input(
            "the object's rest pose is not finite".into(),
        ));
    }
    let poses = part_poses(body, motion);

    let mut world = PhysicsWorld::new();
    world.gravity = Vec3::new(0.0, -9.81, 0.0);
    world.integration_parameters.dt = 1.0 / (FPS * config.substeps as f32);
    world.integration_parameters.num_solver_iterations = config.solver_iterations.max(1);
    if !(config.max_speed_mps > 0.0
        && config.linear_damping >= 0.0
        && config.angular_damping >= 0.0)
    {
        return Err(SimError::Input(format!(
            "the speed cap must be positive and the damping not negative (got {} m/s, {}, {})",
            config.max_speed_mps, config.linear_damping, config.angular_damping
        )));
    }
    // `length_unit` is 1 (metres), so the normalised cap is in m/s.
    world.integration_parameters.normalized_max_linear_velocity = config.max_speed_mps;

    // Ground: a large fixed box whose top face is y = 0.
    let ground =
        world.insert_body(RigidBodyBuilder::fixed().translation(Vec3::new(0.0, -0.5, 0.0)));
    world.insert_collider(
        ColliderBuilder::cuboid(50.0, 0.5, 50.0)
            .friction(config.ground_friction)
            .collision_groups(groups(GROUND_GROUP, OBJECT_GROUP)),
        Some(ground),
    );

    // Human: one kinematic body per SMPL part.
    let intended = motion
        .contacts
        .iter()
        .flat_map(|c| c.parts.iter())
        .fold(0u16, |acc, p| acc | p.bit());
    let first = poses
        .first()
        .ok_or_else(|| SimError::Input("no frames".into()))?;
    let mut part_bodies = Vec::with_capacity(JOINT_COUNT);
    for part in &colliders.parts {
        let pose = first.get(part.joint).copied().unwrap_or(Pose::IDENTITY);
        let handle = world.insert_body(RigidBodyBuilder::kinematic_position_based().pose(pose));
        let touches = match config.contact_parts {
            ContactParts::All => true,
            ContactParts::Intended => part.body_parts & intended != 0,
        };
        let filter = if touches { OBJECT_GROUP } else { Group::NONE };
        world.insert_collider(
            ColliderBuilder::new(part.shape.clone())
                .friction(config.body_friction)
                .collision_groups(groups(HUMAN_GROUP, filter))
                // Only the human bit: with the default (every group) the object's solver filter,
                // which drops the human bit to switch contacts off, still matched the ground bit
                // and contacts were never off.
                .solver_groups(groups(HUMAN_GROUP, OBJECT_GROUP)),
            Some(handle),
        );
        part_bodies.push(handle);
    }

    // Object: dynamic, in its mesh frame.
    let object = world.insert_body(
        RigidBodyBuilder::dynamic()
            .pose(to_pose(rest))
            .ccd_enabled(true)
            .linear_damping(config.linear_damping)
            .angular_damping(config.angular_damping)
            .can_sleep(false),
    );
    let object_builder = ColliderBuilder::new(physics.shape.clone());
    let object_builder = match physics.ballast_mass_properties() {
        Some(m) => object_builder.mass_properties(m),
        None => object_builder.mass(physics.mass_kg),
    };
    let object_collider = world.insert_collider(
        object_builder
            .friction(physics.friction)
            .collision_groups(groups(OBJECT_GROUP, HUMAN_GROUP | GROUND_GROUP)),
        Some(object),
    );

    let spec = ObjectSpec::from_model(model);
    let mut grips = grasp::Grips::new(body, colliders, motion, &spec, config)?;
    let frames = poses.len();
    let mut world_from_object = Vec::with_capacity(frames);
    let mut grasp_error_m = Vec::with_capacity(frames);
    world_from_object.push(*rest);
    grasp_error_m.push(0.0);
    let mut touching_parts = Vec::with_capacity(frames);
    touching_parts.push(0);
    // Set while a grip holds the object, cleared once the human is clear of it after the release.
    let mut separating = false;
    // The frame the last grip (or reach) ended, while separating.
    let mut released_at: Option<usize> = None;
    // rapier's warm-start coefficient, kept for every step but the first after a release.
    let warmstart = world.integration_parameters.warmstart_coefficient;

    for f in 1..frames {
        let (Some(prev), Some(next)) = (poses.get(f - 1), poses.get(f)) else {
            break;
        };
        // Grips change at frame boundaries, from the state at the end of frame f - 1.
        let object_pose = world
            .bodies
            .get(object)
            .map(|b| *b.position())
            .unwrap_or(Pose::IDENTITY);
        let was_held = grips.any_active();
        grips.update(
            f - 1,
            &mut world,
            object,
            &part_bodies,
            &from_pose(&object_pose),
            model,
            prev,
        );
        if grips.any_active() || grips.reaching(f - 1) {
            separating = true;
            released_at = None;
        } else if separating {
            let opened = *released_at.get_or_insert(f - 1);
            if f > opened + config.release_open_frames
                && deepest_human_penetration(&world, object_collider, &part_bodies)
                    <= config.release_clearance_m
            {
                separating = false;
                released_at = None;
            }
        }
        let human_contacts = if separating { Group::NONE } else { HUMAN_GROUP };
        if let Some(c) = world.colliders.get_mut(object_collider) {
            c.set_solver_groups(groups(OBJECT_GROUP, human_contacts | GROUND_GROUP));
        }
        // The first step after the last grip lets go starts its contacts cold: warm-started,
        // they re-applied the impulses with which the floor had resisted the hands pressing the
        // object into it, and a pulled box jumped 3 cm and tipped over as it was let go.
        let let_go = was_held && !grips.any_active();
        for s in 1..=config.substeps {
            world.integration_parameters.warmstart_coefficient =
                if let_go && s == 1 { 0.0 } else { warmstart };
            let t = s as f32 / config.substeps as f32;
            for (j, handle) in part_bodies.iter().enumerate() {
                if let (Some(rb), Some(a), Some(b)) =
                    (world.bodies.get_mut(*handle), prev.get(j), next.get(j))
                {
                    rb.set_next_kinematic_position(lerp_pose(a, b, t));
                }
            }
            world.step();
        }
        let pose = world
            .bodies
            .get(object)
            .map(|b| from_pose(b.position()))
            .ok_or_else(|| SimError::Object("the object body vanished".into()))?;
        if !(pose.translation.is_finite() && pose.rotation.is_finite()) {
            return Err(SimError::Object(format!(
                "the simulation diverged at frame {f}"
            )));
        }
        world_from_object.push(pose);
        grasp_error_m.push(grips.error_m(&world, object));
        touching_parts.push(touching(&world, object_collider, &part_bodies));
    }
    Ok(SimOutput {
        world_from_object,
        grasps: grips.into_records(),
        grasp_error_m,
        touching_parts,
    })
}

/// The object collider's narrow-phase pairs with a human part, with that part's index in `parts`.
fn human_pairs<'a>(
    world: &'a PhysicsWorld,
    object_collider: ColliderHandle,
    parts: &'a [RigidBodyHandle],
) -> impl Iterator<Item = (usize, &'a ContactPair)> + 'a {
    world
        .narrow_phase
        .contact_pairs_with(object_collider)
        .filter_map(move |pair| {
            let other = if pair.collider1 == object_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            let parent = world.colliders.get(other).and_then(|c| c.parent())?;
            let j = parts.iter().position(|h| *h == parent)?;
            Some((j, pair))
        })
}

/// How deep (metres, 0 when apart) the deepest human collider is inside the object collider, from
/// the narrow phase of the last step (computed whether or not the solver uses the contacts).
fn deepest_human_penetration(
    world: &PhysicsWorld,
    object_collider: ColliderHandle,
    parts: &[RigidBodyHandle],
) -> f32 {
    human_pairs(world, object_collider, parts)
        .filter_map(|(_, pair)| pair.find_deepest_contact())
        .fold(0.0f32, |deepest, (_, contact)| deepest.max(-contact.dist))
}

/// Bit mask of the parts in active contact with the object collider.
fn touching(
    world: &PhysicsWorld,
    object_collider: ColliderHandle,
    parts: &[RigidBodyHandle],
) -> u32 {
    human_pairs(world, object_collider, parts)
        .filter(|(_, pair)| pair.has_any_active_contact())
        .fold(0u32, |mask, (j, _)| mask | (1 << j))
}
