//! The per-frame refinement after each world-model step (paper section 3.4): the human and the
//! object of one frame are moved together so that the object stays near the world model's
//! prediction (E_fit), moves smoothly (E_vel), stays on the body vertices that touch it (E_cont)
//! and does not enter the body (E_pene).
//!
//! Variables (27): the object's small rotation (about its centre) and translation, the body's
//! root translation, and a small world-frame rotation at each shoulder, elbow and wrist. The
//! residuals are 3-vectors with analytic Jacobians (a rotation `ω` at joint `j` moves a point `p`
//! skinned to the joint's subtree with weight `w` by `w ω × (p − c_j)`), and the problem is solved
//! by damped Gauss-Newton (Levenberg–Marquardt), relinearised at every iteration. The object's
//! fit is robust (Huber, L1 beyond 1 cm), the rest is least squares.
//!
//! Contact vertices are held at anchors on the object: a candidate vertex (one of the parts the
//! motion says touch) that comes within [`OptimConfig::contact_radius_m`] of the object is
//! anchored where it is on the object, and stays there while its part is in contact, so a grasp
//! neither slides nor lags behind the hands.
//!
//! The frame is only optimised where it needs it (a contact vertex farther than
//! [`OptimConfig::skip_below_m`] from its anchor, or a body vertex deeper inside the object), as
//! the paper optimises only above a loss threshold. The object is always lifted out of the
//! floor.
//!
//! An object nothing touches is not the world model's to move ([`Refiner::untouched_step`], in
//! [`untouched`]): it falls under gravity, keeping its velocity and spin, and rests where it
//! lands; a ball rolls on until rolling resistance stops it.

pub mod untouched;

use glam::{DMat3, DVec3, Mat3, Quat, Vec3};

use crate::body::limits::{JointLimit, bone_axes, clamp, excess_deg, joint_limits};
use crate::body::skeleton::PARENTS;
use crate::body::{BodyModel, JOINT_COUNT, JointTransforms, Pose};
use crate::geometry::RigidTransform;
use crate::object::ObjectModel;

/// The joints whose rotation is optimised, in parent-first order: left shoulder, elbow, wrist,
/// then right shoulder, elbow, wrist (SMPL indices).
pub const ARM_JOINTS: [usize; 6] = [16, 18, 20, 17, 19, 21];
/// The joints whose positions are fitted to the preliminary motion: the pelvis, then each side's
/// elbow, wrist and hand.
pub const FIT_JOINTS: [usize; 7] = [0, 18, 20, 22, 19, 21, 23];
/// Vertices of a holding part pulled onto the surface when the part does not touch yet.
pub const GRASP_VERTICES: usize = 8;
/// How far from the surface a holding part's vertices may be pulled onto it (metres).
pub const GRASP_REACH_M: f32 = 0.12;
/// How far a closing grasp's anchors move onto the surface per frame (metres).
pub const GRASP_CLOSE_STEP_M: f32 = 0.04;
/// How deep inside the object (metres) a contact vertex may be anchored: a grip's fingertips
/// press a little into what they hold.
pub const GRASP_SINK_M: f32 = 0.01;
/// A holding part touches when its nearest vertex is this close to the surface (metres).
pub const GRASP_TOUCH_M: f32 = 0.005;
/// Number of optimisation variables.
pub const VARIABLES: usize = 9 + 3 * ARM_JOINTS.len();
/// Object surface samples used by the fit and velocity terms.
pub const OBJECT_FIT_SAMPLES: usize = 48;

const OBJECT_ROTATION: usize = 0;
const OBJECT_TRANSLATION: usize = 3;
const ROOT_TRANSLATION: usize = 6;
const FIRST_ARM: usize = 9;
/// Most Jacobian blocks of one residual: one per 3-variable group.
const MAX_BLOCKS: usize = VARIABLES / 3;

/// Errors of the refinement.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimError {
    /// A vertex id outside the contact mesh.
    #[error("contact vertex {0} is not in the body's contact mesh ({1} vertices)")]
    Vertex(u32, usize),
    /// An input pose or transform is not finite.
    #[error("non-finite input to the refinement: {0}")]
    NonFinite(&'static str),
    /// The optimisation produced a non-finite or exploding state.
    #[error("the refinement diverged at iteration {iteration}: {what}")]
    Diverged {
        /// The iteration (from 0).
        iteration: usize,
        /// What went wrong.
        what: String,
    },
}

/// Weights and limits of the refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimConfig {
    /// A body vertex within this distance of the object (metres) touches it.
    pub contact_radius_m: f32,
    /// Skip the optimisation when every contact vertex is within this distance of the surface
    /// and no body vertex is deeper than it inside the object (metres).
    pub skip_below_m: f32,
    /// Most Gauss-Newton iterations per frame.
    pub max_iterations: usize,
    /// E_fit of the object (per metre of mean sample offset beyond 1 cm).
    pub object_fit: f32,
    /// E_vel of the object (mean squared change of sample velocity, per frame).
    pub object_velocity: f32,
    /// E_fit of the arm joints (squared offset from the preliminary position, per joint).
    pub human_fit: f32,
    /// E_fit of the root (squared offset of the pelvis).
    pub root_fit: f32,
    /// E_vel of the human: change of the joints' offsets from the preliminary since last frame.
    pub human_velocity: f32,
    /// Keeps the joint rotations near the preliminary ones (squared radians).
    pub pose_prior: f32,
    /// E_cont: mean squared distance of the contact vertices to the object surface.
    pub contact: f32,
    /// E_pene: summed squared depth of body vertices inside the object.
    pub penetration: f32,
}

impl Default for OptimConfig {
    fn default() -> Self {
        OptimConfig {
            contact_radius_m: 0.02,
            skip_below_m: 0.003,
            max_iterations: 12,
            object_fit: 1.0,
            object_velocity: 20.0,
            human_fit: 400.0,
            root_fit: 4000.0,
            human_velocity: 20.0,
            pose_prior: 5.0,
            contact: 2000.0,
            penetration: 2000.0,
        }
    }
}

/// One frame to refine.
#[derive(Debug, Clone, Copy)]
pub struct FrameTarget<'a> {
    /// The motion's pose for the frame.
    pub preliminary_pose: &'a Pose,
    /// The world model's object pose for the frame.
    pub predicted_world_from_object: RigidTransform,
    /// Contact-mesh vertices allowed to hold contact in this frame (the parts of the motion's
    /// active contact intervals), ascending.
    pub contact_candidates: &'a [u32],
    /// Vertices that touched the object in the previous refined frame, ascending, each with its
    /// position in the object frame then: while they stay candidates they keep that position on
    /// the object (a grasp does not slide).
    pub kept_contacts: &'a [ContactAnchor],
    /// The vertices of each part that holds the object in this frame (a subset of the
    /// candidates, one list per part). A holding part that does not touch the object yet, and
    /// has nothing anchored, has its [`GRASP_VERTICES`] nearest vertices within
    /// [`GRASP_REACH_M`] anchored at the closest surface points: the grasp closes on the object.
    pub holding_parts: &'a [&'a [u32]],
    /// The refined object poses of the two previous frames, most recent first.
    pub previous_world_from_object: [Option<RigidTransform>; 2],
    /// The previous refined frame's [`FIT_JOINTS`] offsets from its preliminary positions.
    pub previous_joint_offsets: Option<[Vec3; FIT_JOINTS.len()]>,
}

/// A contact-mesh vertex held at a point of the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactAnchor {
    /// The contact-mesh vertex.
    pub vertex: u32,
    /// Where it is held, in the object frame.
    pub anchor_in_object: Vec3,
    /// Whether the anchor is still moving onto the surface (a grasp closing on the object,
    /// at most [`GRASP_CLOSE_STEP_M`] a frame).
    pub closing: bool,
}

/// What the refinement did to one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameReport {
    /// Whether the frame needed optimising.
    pub optimised: bool,
    /// Accepted Gauss-Newton iterations.
    pub iterations: usize,
    /// Loss at the preliminary state and after.
    pub loss_before: f32,
    pub loss_after: f32,
    /// Contact vertices used by E_cont.
    pub contact_vertices: usize,
    /// Largest distance of a contact vertex to the surface after refinement (metres).
    pub max_contact_gap_m: f32,
    /// Deepest body vertex inside the object after refinement (metres, 0 if none).
    pub max_penetration_m: f32,
    /// How far the object was lifted out of the floor (metres).
    pub floor_lift_m: f32,
}

/// The refined frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RefinedFrame {
    pub pose: Pose,
    pub world_from_object: RigidTransform,
    /// Candidate vertices within [`OptimConfig::contact_radius_m`] of the object, ascending,
    /// with their refined positions in the object frame (the next frame's kept contacts).
    pub contacts: Vec<ContactAnchor>,
    /// [`FIT_JOINTS`] offsets from the preliminary positions.
    pub joint_offsets: [Vec3; FIT_JOINTS.len()],
    pub report: FrameReport,
}

/// The refinement of one body and one object, reused frame after frame.
#[derive(Debug)]
pub struct Refiner<'a> {
    body: &'a BodyModel,
    object: &'a ObjectModel,
    config: OptimConfig,
    fit_samples_in_object: Vec<Vec3>,
    hull_in_object: Vec<Vec3>,
    centre_in_object: Vec3,
    radius: f32,
    /// The object's bounding box (min, max), object frame.
    box_in_object: (Vec3, Vec3),
    /// Per contact vertex, the skinning weight of each [`ARM_JOINTS`] subtree.
    subtree_weight: Vec<[f32; ARM_JOINTS.len()]>,
    limits: [JointLimit; JOINT_COUNT],
    bone_axes: [Vec3; JOINT_COUNT],
    /// Whether joint `a` (row) is a strict ancestor of joint `b` (column).
    ancestor: [[bool; JOINT_COUNT]; JOINT_COUNT],
    skinned: Vec<Vec3>,
}

/// The state being optimised.
#[derive(Debug, Clone, Copy)]
struct State {
    pose: Pose,
    world_from_object: RigidTransform,
    /// Accumulated rotation vector applied at each arm joint since the preliminary pose.
    applied: [Vec3; ARM_JOINTS.len()],
}

/// Normal equations of one linearisation.
struct Normal {
    /// JᵀWJ, filled at and below the diagonal (the upper triangle is not kept up to date).
    h: [[f64; VARIABLES]; VARIABLES],
    g: [f64; VARIABLES],
}

impl Normal {
    fn new() -> Self {
        Normal {
            h: [[0.0; VARIABLES]; VARIABLES],
            g: [0.0; VARIABLES],
        }
    }

    /// Adds `weight · |r|²/2` with Jacobian blocks `(first variable, 3×3 matrix)`.
    /// The blocks' first variables must differ. Each pair is multiplied once: `h` holds only
    /// its lower triangle (with the diagonal), which is all [`solve_damped`] reads.
    fn add(&mut self, r: Vec3, weight: f32, blocks: &[(usize, Mat3)]) {
        let r = r.as_dvec3();
        let w = f64::from(weight);
        let mut wide = [(0usize, DMat3::ZERO); MAX_BLOCKS];
        let n = blocks.len().min(MAX_BLOCKS);
        for (slot, &(a, j)) in wide.iter_mut().zip(blocks) {
            *slot = (a, j.as_dmat3());
        }
        let wide = &wide[..n];
        for (x, &(a, ja)) in wide.iter().enumerate() {
            let jat = ja.transpose();
            let jtr = jat * r;
            for i in 0..3 {
                self.g[a + i] += w * jtr[i];
            }
            for &(b, jb) in &wide[x..] {
                // Element (a + i, b + k) of the pair is `jtj.col(k)[i]`; only the half at or
                // below the diagonal is stored.
                let jtj = jat * jb;
                if b > a {
                    for k in 0..3 {
                        let col = jtj.col(k).to_array();
                        for (h, c) in self.h[b + k][a..a + 3].iter_mut().zip(col) {
                            *h += w * c;
                        }
                    }
                } else {
                    let rows = jtj.transpose();
                    for i in 0..3 {
                        let row = rows.col(i).to_array();
                        for (h, c) in self.h[a + i][b..b + 3].iter_mut().zip(row) {
                            *h += w * c;
                        }
                    }
                }
            }
        }
    }
}

/// The Jacobian blocks of one residual, without a heap allocation.
struct Blocks {
    items: [(usize, Mat3); MAX_BLOCKS],
    len: usize,
}

impl Blocks {
    fn new(first: &[(usize, Mat3)]) -> Self {
        let mut blocks = Blocks {
            items: [(0, Mat3::ZERO); MAX_BLOCKS],
            len: 0,
        };
        for &b in first {
            blocks.push(b);
        }
        blocks
    }

    /// Adds a block; there is room for one per variable group.
    fn push(&mut self, block: (usize, Mat3)) {
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = block;
            self.len += 1;
        }
    }

    fn as_slice(&self) -> &[(usize, Mat3)] {
        &self.items[..self.len]
    }
}

/// The loss's residuals at one state, in the order they are added, with the loss: the normal
/// equations are formed from them only when a step will be solved from this state.
struct Terms {
    /// Each residual, its weight and its blocks' range in `blocks`.
    items: Vec<(Vec3, f32, std::ops::Range<usize>)>,
    blocks: Vec<(usize, Mat3)>,
    loss: f64,
}

impl Terms {
    /// Room for `residuals` residuals of up to three blocks each without growing.
    fn with_capacity(residuals: usize) -> Self {
        Terms {
            items: Vec::with_capacity(residuals),
            blocks: Vec::with_capacity(3 * residuals),
            loss: 0.0,
        }
    }

    /// Adds the residual `r` (see [`Normal::add`]); `loss` is the term's true value (it differs
    /// from `weight · |r|²/2` for robust terms).
    fn add(&mut self, r: Vec3, weight: f32, blocks: &[(usize, Mat3)], loss: f64) {
        self.loss += loss;
        let start = self.blocks.len();
        self.blocks
            .extend_from_slice(&blocks[..blocks.len().min(MAX_BLOCKS)]);
        self.items.push((r, weight, start..self.blocks.len()));
    }

    /// The normal equations of these residuals.
    fn normal(&self) -> Normal {
        let mut normal = Normal::new();
        for (r, weight, range) in &self.items {
            if let Some(blocks) = self.blocks.get(range.clone()) {
                normal.add(*r, *weight, blocks);
            }
        }
        normal
    }
}

/// The cross-product matrix of `a`: `[a]× v = a × v`.
fn skew(a: Vec3) -> Mat3 {
    Mat3::from_cols(
        Vec3::new(0.0, a.z, -a.y),
        Vec3::new(-a.z, 0.0, a.x),
        Vec3::new(a.y, -a.x, 0.0),
    )
}

/// The rotation of `v` by a small rotation `ω` moves `p` by `ω × (p − c) = −[p − c]× ω`.
fn rotation_block(p: Vec3, c: Vec3, scale: f32) -> Mat3 {
    skew(p - c) * -scale
}

fn finite_pose(pose: &Pose) -> bool {
    pose.root_translation.is_finite() && pose.local_rotations.iter().all(|q| q.is_finite())
}

fn finite_transform(t: &RigidTransform) -> bool {
    t.rotation.is_finite() && t.translation.is_finite()
}

impl<'a> Refiner<'a> {
    /// A refiner for `body` and `object`.
    pub fn new(body: &'a BodyModel, object: &'a ObjectModel, config: OptimConfig) -> Self {
        let samples = object.sample_points();
        let stride = (samples.len() / OBJECT_FIT_SAMPLES).max(1);
        let fit_samples_in_object: Vec<Vec3> = samples
            .iter()
            .step_by(stride)
            .take(OBJECT_FIT_SAMPLES)
            .copied()
            .collect();
        let hull_in_object = object.mesh.positions().to_vec();
        let aabb = object.mesh.aabb();
        let centre_in_object = aabb.center();
        let radius = aabb.size().length() * 0.5;
        let mut ancestor = [[false; JOINT_COUNT]; JOINT_COUNT];
        for (b, row) in (0..JOINT_COUNT).map(|b| (b, PARENTS[b])) {
            let mut p = row;
            while let Some(a) = p {
                ancestor[a][b] = true;
                p = PARENTS[a];
            }
        }
        let in_subtree = |root: usize, j: usize| j == root || ancestor[root][j];
        let subtree_weight = body
            .contact
            .skin()
            .iter()
            .map(|s| {
                let mut w = [0.0; ARM_JOINTS.len()];
                for (slot, &root) in w.iter_mut().zip(&ARM_JOINTS) {
                    *slot = s
                        .joints
                        .iter()
                        .zip(&s.weights)
                        .filter(|(j, _)| in_subtree(root, usize::from(**j)))
                        .map(|(_, w)| *w)
                        .sum();
                }
                w
            })
            .collect();
        Refiner {
            body,
            object,
            config,
            fit_samples_in_object,
            hull_in_object,
            centre_in_object,
            box_in_object: (aabb.min, aabb.max),
            radius,
            subtree_weight,
            limits: joint_limits(),
            bone_axes: bone_axes(&body.skeleton),
            ancestor,
            skinned: vec![Vec3::ZERO; body.contact.vertex_count()],
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &OptimConfig {
        &self.config
    }

    /// The object lifted so that no hull vertex is below the floor (y = 0); returns the lift.
    pub fn lift_out_of_floor(&self, world_from_object: &mut RigidTransform) -> f32 {
        self.object.lift_out_of_floor(world_from_object)
    }

    /// `point_in_object` moved towards its closest surface point by at most
    /// [`GRASP_CLOSE_STEP_M`]; and whether it got there.
    fn close_onto_surface(&self, point_in_object: Vec3) -> (Vec3, bool) {
        let target = self.object.project(point_in_object).point;
        let gap = target - point_in_object;
        let d = gap.length();
        if d <= GRASP_CLOSE_STEP_M {
            (target, true)
        } else {
            (point_in_object + gap * (GRASP_CLOSE_STEP_M / d), false)
        }
    }

    /// Where a candidate vertex at `point_in_object` is anchored when it comes into contact:
    /// where it is, when within the contact radius outside the object or at most
    /// [`GRASP_SINK_M`] inside it (fingertips pressing in); `None` when it is farther out, or
    /// deeper, where the penetration term pushes it out (a vertex anchored deep inside was held
    /// there for the whole hold).
    fn contact_anchor(&self, point_in_object: Vec3) -> Option<Vec3> {
        let distance = self.object.signed_distance(point_in_object);
        (-GRASP_SINK_M..self.config.contact_radius_m)
            .contains(&distance)
            .then_some(point_in_object)
    }

    /// Refines one frame.
    pub fn refine(&mut self, target: &FrameTarget<'_>) -> Result<RefinedFrame, OptimError> {
        let n = self.body.contact.vertex_count();
        if !finite_pose(target.preliminary_pose) {
            return Err(OptimError::NonFinite("preliminary pose"));
        }
        if !finite_transform(&target.predicted_world_from_object) {
            return Err(OptimError::NonFinite("predicted object pose"));
        }
        let kept = target.kept_contacts.iter().map(|a| &a.vertex);
        let holding = target.holding_parts.iter().flat_map(|p| p.iter());
        for &v in target.contact_candidates.iter().chain(kept).chain(holding) {
            if v as usize >= n {
                return Err(OptimError::Vertex(v, n));
            }
        }
        let preliminary_joints = self.body.forward_kinematics(target.preliminary_pose);
        self.body
            .contact
            .skin_positions_into(&preliminary_joints, &mut self.skinned)
            .map_err(|_| OptimError::Vertex(0, n))?;
        let predicted = target.predicted_world_from_object;
        let centre = predicted.transform_point(self.centre_in_object);
        let object_from_world = predicted.inverse();
        // Vertices near enough to matter: the object's bounding sphere plus 10 cm.
        let reach = self.radius + 0.1;
        let near: Vec<u32> = (0u32..)
            .zip(&self.skinned)
            .filter(|(_, p)| p.distance_squared(centre) < reach * reach)
            .map(|(i, _)| i)
            .collect();
        // Contact vertices: the kept ones at their anchors, and new ones (candidates within the
        // contact radius outside the predicted object) where they are.
        let mut contact: Vec<(u32, Vec3)> = Vec::new();
        let mut closing: Vec<u32> = Vec::new();
        for &v in target.contact_candidates {
            let kept = target
                .kept_contacts
                .binary_search_by_key(&v, |a| a.vertex)
                .ok()
                .and_then(|i| target.kept_contacts.get(i));
            if let Some(anchor) = kept {
                let mut at = anchor.anchor_in_object;
                if anchor.closing {
                    let (moved, reached) = self.close_onto_surface(at);
                    at = moved;
                    if !reached {
                        closing.push(v);
                    }
                }
                contact.push((v, at));
            } else {
                let p_in_object = object_from_world.transform_point(self.skinned[v as usize]);
                if let Some(at) = self.contact_anchor(p_in_object) {
                    contact.push((v, at));
                }
            }
        }
        // A holding part that neither touches nor has anchors closes on the object.
        for part in target.holding_parts {
            let anchored = part.iter().any(|v| {
                target
                    .kept_contacts
                    .binary_search_by_key(v, |a| a.vertex)
                    .is_ok()
            });
            if anchored {
                continue;
            }
            let mut nearest: Vec<(f32, u32, Vec3)> = part
                .iter()
                .filter_map(|&v| {
                    let p = self.skinned.get(v as usize)?;
                    let projection = self.object.project(object_from_world.transform_point(*p));
                    Some((projection.distance, v, projection.point))
                })
                .filter(|(d, _, _)| *d < GRASP_REACH_M)
                .collect();
            nearest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            if nearest.first().is_none_or(|n| n.0 <= GRASP_TOUCH_M) {
                continue;
            }
            for &(_, v, _) in nearest.iter().take(GRASP_VERTICES) {
                let Some(p) = self.skinned.get(v as usize) else {
                    continue;
                };
                let (at, reached) = self.close_onto_surface(object_from_world.transform_point(*p));
                match contact.binary_search_by_key(&v, |c| c.0) {
                    Ok(i) => contact[i].1 = at,
                    Err(i) => contact.insert(i, (v, at)),
                }
                if !reached && let Err(i) = closing.binary_search(&v) {
                    closing.insert(i, v);
                }
            }
        }
        let fit_targets: Vec<Vec3> = self
            .fit_samples_in_object
            .iter()
            .map(|s| predicted.transform_point(*s))
            .collect();
        let preliminary_fit: [Vec3; FIT_JOINTS.len()] =
            FIT_JOINTS.map(|j| preliminary_joints.world_positions[j]);
        let context = Context {
            target,
            near: &near,
            contact: &contact,
            fit_targets: &fit_targets,
            preliminary_fit,
        };
        let mut state = State {
            pose: *target.preliminary_pose,
            world_from_object: predicted,
            applied: [Vec3::ZERO; ARM_JOINTS.len()],
        };
        let (gap, depth) = self.gaps(&state, &context);
        let mut report = FrameReport {
            contact_vertices: contact.len(),
            ..FrameReport::default()
        };
        let needs = gap > self.config.skip_below_m || depth > self.config.skip_below_m;
        let mut terms = self.assemble(&state, &context);
        report.loss_before = terms.loss as f32;
        if needs {
            report.optimised = true;
            let mut normal = terms.normal();
            let mut lambda = 1e-3;
            for iteration in 0..self.config.max_iterations {
                let step = solve_damped(&normal, lambda).ok_or_else(|| OptimError::Diverged {
                    iteration,
                    what: "singular normal equations".into(),
                })?;
                let candidate = self.apply(&state, &step);
                if !finite_pose(&candidate.pose) || !finite_transform(&candidate.world_from_object)
                {
                    return Err(OptimError::Diverged {
                        iteration,
                        what: "non-finite state".into(),
                    });
                }
                let next = self.assemble(&candidate, &context);
                if !next.loss.is_finite() {
                    return Err(OptimError::Diverged {
                        iteration,
                        what: "non-finite loss".into(),
                    });
                }
                if next.loss < terms.loss {
                    let gain = (terms.loss - next.loss) / terms.loss.max(1e-12);
                    state = candidate;
                    terms = next;
                    report.iterations += 1;
                    lambda = (lambda * 0.3).max(1e-7);
                    if gain < 1e-4 {
                        break;
                    }
                    if iteration + 1 < self.config.max_iterations {
                        normal = terms.normal();
                    }
                } else {
                    lambda *= 10.0;
                    if lambda > 1e4 {
                        break;
                    }
                }
            }
            let moved = state
                .world_from_object
                .translation
                .distance(predicted.translation);
            if moved > 10.0 * self.radius.max(0.1) {
                return Err(OptimError::Diverged {
                    iteration: report.iterations,
                    what: format!("the object moved {moved:.2} m in one frame"),
                });
            }
        }
        report.loss_after = terms.loss as f32;
        report.floor_lift_m = self.lift_out_of_floor(&mut state.world_from_object);
        let (gap, depth) = self.gaps(&state, &context);
        report.max_contact_gap_m = gap;
        report.max_penetration_m = depth;
        let joints = self.body.forward_kinematics(&state.pose);
        let object_from_world = state.world_from_object.inverse();
        // The next frame's kept contacts: the anchored ones keep their anchors, new ones are
        // anchored where they are now.
        let contacts: Vec<ContactAnchor> = target
            .contact_candidates
            .iter()
            .filter_map(|&v| {
                if let Ok(i) = context.contact.binary_search_by_key(&v, |c| c.0) {
                    return context.contact.get(i).map(|&(vertex, anchor_in_object)| {
                        ContactAnchor {
                            vertex,
                            anchor_in_object,
                            closing: closing.binary_search(&vertex).is_ok(),
                        }
                    });
                }
                let p = self.body.contact.skin_vertex(&joints, v as usize)?;
                let p_in_object = object_from_world.transform_point(p);
                self.contact_anchor(p_in_object)
                    .map(|anchor_in_object| ContactAnchor {
                        vertex: v,
                        anchor_in_object,
                        closing: false,
                    })
            })
            .collect();
        let joint_offsets: [Vec3; FIT_JOINTS.len()] = std::array::from_fn(|k| {
            joints.world_positions[FIT_JOINTS[k]] - context.preliminary_fit[k]
        });
        Ok(RefinedFrame {
            pose: state.pose,
            world_from_object: state.world_from_object,
            contacts,
            joint_offsets,
            report,
        })
    }

    /// The largest contact gap and the deepest penetration of the near vertices at `state`.
    fn gaps(&self, state: &State, context: &Context<'_>) -> (f32, f32) {
        let joints = self.body.forward_kinematics(&state.pose);
        let object_from_world = state.world_from_object.inverse();
        let mut gap: f32 = 0.0;
        let mut depth: f32 = 0.0;
        for &(v, anchor) in context.contact {
            if let Some(p) = self.body.contact.skin_vertex(&joints, v as usize) {
                let q = state.world_from_object.transform_point(anchor);
                gap = gap.max(p.distance(q));
            }
        }
        for &v in context.near {
            let Some(p) = self.body.contact.skin_vertex(&joints, v as usize) else {
                continue;
            };
            let q = object_from_world.transform_point(p);
            // A vertex outside the object's box is not inside it, so it adds no depth.
            if !self.outside_box(q) {
                depth = depth.max(-self.object.signed_distance(q));
            }
        }
        (gap, depth)
    }

    /// Whether `point_in_object` lies outside the object's bounding box.
    fn outside_box(&self, point_in_object: Vec3) -> bool {
        point_in_object.cmplt(self.box_in_object.0).any()
            || point_in_object.cmpgt(self.box_in_object.1).any()
    }

    /// The loss and its residuals at `state`.
    fn assemble(&self, state: &State, context: &Context<'_>) -> Terms {
        let c = &self.config;
        let mut terms = Terms::with_capacity(
            2 * (self.fit_samples_in_object.len() + FIT_JOINTS.len())
                + ARM_JOINTS.len()
                + context.contact.len()
                + context.near.len(),
        );
        let joints = self.body.forward_kinematics(&state.pose);
        let world_from_object = state.world_from_object;
        let object_from_world = world_from_object.inverse();
        let centre = world_from_object.transform_point(self.centre_in_object);
        let k = self.fit_samples_in_object.len().max(1) as f32;
        // Object E_fit (Huber, δ = 1 cm, scaled to cost `object_fit` per metre beyond it) and
        // E_vel.
        let delta = 0.01_f32;
        for (s, target) in self.fit_samples_in_object.iter().zip(context.fit_targets) {
            let p = world_from_object.transform_point(*s);
            let blocks = [
                (OBJECT_ROTATION, rotation_block(p, centre, 1.0)),
                (OBJECT_TRANSLATION, Mat3::IDENTITY),
            ];
            let r = p - *target;
            let d = r.length();
            let scale = c.object_fit / (k * delta);
            let (weight, loss) = if d <= delta {
                (scale, 0.5 * scale * d * d)
            } else {
                (scale * delta / d, scale * delta * (d - 0.5 * delta))
            };
            terms.add(r, weight, &blocks, f64::from(loss));
            if let [Some(t1), Some(t2)] = context.target.previous_world_from_object {
                let p1 = t1.transform_point(*s);
                let p2 = t2.transform_point(*s);
                let r = p - (2.0 * p1 - p2);
                let w = c.object_velocity / k;
                terms.add(r, w, &blocks, f64::from(0.5 * w * r.length_squared()));
            }
        }
        // Human E_fit and E_vel on the fitted joints.
        for (slot, &j) in FIT_JOINTS.iter().enumerate() {
            let x = joints.world_positions[j];
            let mut blocks = Blocks::new(&[(ROOT_TRANSLATION, Mat3::IDENTITY)]);
            for (a, &arm) in ARM_JOINTS.iter().enumerate() {
                if self.ancestor[arm][j] {
                    blocks.push((
                        FIRST_ARM + 3 * a,
                        rotation_block(x, joints.world_positions[arm], 1.0),
                    ));
                }
            }
            let offset = x - context.preliminary_fit[slot];
            let w = if j == 0 { c.root_fit } else { c.human_fit };
            terms.add(
                offset,
                w,
                blocks.as_slice(),
                f64::from(0.5 * w * offset.length_squared()),
            );
            if let Some(previous) = context.target.previous_joint_offsets {
                let r = offset - previous[slot];
                let w = c.human_velocity;
                terms.add(
                    r,
                    w,
                    blocks.as_slice(),
                    f64::from(0.5 * w * r.length_squared()),
                );
            }
        }
        // Pose prior on the accumulated arm rotations.
        for (a, applied) in state.applied.iter().enumerate() {
            let w = c.pose_prior;
            terms.add(
                *applied,
                w,
                &[(FIRST_ARM + 3 * a, Mat3::IDENTITY)],
                f64::from(0.5 * w * applied.length_squared()),
            );
        }
        // E_cont and E_pene: body vertex to its closest object surface point.
        let contact_weight = c.contact / context.contact.len().max(1) as f32;
        // `anchor`: where a contact vertex is held on the object; `None` for the other near
        // vertices, pushed out to the closest surface point when inside.
        let add_vertex = |terms: &mut Terms, v: u32, anchor: Option<Vec3>| {
            let Some(p) = self.body.contact.skin_vertex(&joints, v as usize) else {
                return;
            };
            let in_contact = anchor.is_some();
            let q_in_object = match anchor {
                Some(a) => a,
                None => {
                    let q = object_from_world.transform_point(p);
                    // A vertex outside the object's box cannot be inside the object.
                    if self.outside_box(q) {
                        return;
                    }
                    let projection = self.object.project(q);
                    if projection.distance >= 0.0 {
                        return;
                    }
                    projection.point
                }
            };
            let q = world_from_object.transform_point(q_in_object);
            let r = p - q;
            let weights = self
                .subtree_weight
                .get(v as usize)
                .copied()
                .unwrap_or_default();
            let mut blocks = Blocks::new(&[
                (ROOT_TRANSLATION, Mat3::IDENTITY),
                (OBJECT_ROTATION, -rotation_block(q, centre, 1.0)),
                (OBJECT_TRANSLATION, -Mat3::IDENTITY),
            ]);
            for (a, &arm) in ARM_JOINTS.iter().enumerate() {
                if weights[a] > 0.0 {
                    blocks.push((
                        FIRST_ARM + 3 * a,
                        rotation_block(p, joints.world_positions[arm], weights[a]),
                    ));
                }
            }
            let w = if in_contact {
                contact_weight
            } else {
                c.penetration
            };
            terms.add(
                r,
                w,
                blocks.as_slice(),
                f64::from(0.5 * w * r.length_squared()),
            );
        };
        for &(v, anchor) in context.contact {
            add_vertex(&mut terms, v, Some(anchor));
        }
        for &v in context.near {
            if context.contact.binary_search_by_key(&v, |c| c.0).is_err() {
                add_vertex(&mut terms, v, None);
            }
        }
        terms
    }

    /// `state` moved by the step `x`.
    fn apply(&self, state: &State, x: &[f64; VARIABLES]) -> State {
        let v = |i: usize| DVec3::new(x[i], x[i + 1], x[i + 2]).as_vec3();
        let mut next = *state;
        let joints: JointTransforms = self.body.forward_kinematics(&state.pose);
        // Object: rotate about its centre, then translate.
        let centre = state
            .world_from_object
            .transform_point(self.centre_in_object);
        let omega = v(OBJECT_ROTATION);
        let rotation = Quat::from_scaled_axis(omega);
        let t = state.world_from_object;
        next.world_from_object = RigidTransform::new(
            (rotation * t.rotation).normalize(),
            rotation * (t.translation - centre) + centre + v(OBJECT_TRANSLATION),
        );
        next.pose.root_translation += v(ROOT_TRANSLATION);
        // Arms, parents first: the local rotation that turns the joint's world rotation by ω.
        let mut world = joints.world_rotations;
        for (a, &j) in ARM_JOINTS.iter().enumerate() {
            let omega = v(FIRST_ARM + 3 * a);
            let Some(parent) = PARENTS[j] else { continue };
            let parent_world = world[parent];
            let turn = Quat::from_scaled_axis(omega);
            let mut local =
                (parent_world.inverse() * turn * parent_world * state.pose.local_rotations[j])
                    .normalize();
            let limit = &self.limits[j];
            let axis = self.bone_axes[j];
            if excess_deg(limit, axis, local) > 0.0 {
                local = clamp(limit, axis, local, 0.0);
            }
            next.pose.local_rotations[j] = local;
            next.applied[a] = state.applied[a] + omega;
            // The next arm joint's parent is this one (or on the other side, untouched).
            world[j] = (parent_world * local).normalize();
        }
        next
    }
}

/// Per-frame data shared by the loss evaluations.
struct Context<'a> {
    target: &'a FrameTarget<'a>,
    near: &'a [u32],
    /// Contact vertices, ascending, with their anchors in the object frame.
    contact: &'a [(u32, Vec3)],
    fit_targets: &'a [Vec3],
    preliminary_fit: [Vec3; FIT_JOINTS.len()],
}

/// Solves `(H + λ diag(H) + μ I) x = −g` by Cholesky; `None` if it is not positive definite.
// Dense linear algebra on a fixed-size matrix reads best with indices.
#[allow(clippy::needless_range_loop)]
fn solve_damped(normal: &Normal, lambda: f64) -> Option<[f64; VARIABLES]> {
    let mut a = normal.h;
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += lambda * row[i] + 1e-6;
    }
    // In-place Cholesky: a = L Lᵀ (lower triangle).
    for j in 0..VARIABLES {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..VARIABLES {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    let mut y = [0.0; VARIABLES];
    for i in 0..VARIABLES {
        let mut s = -normal.g[i];
        for k in 0..i {
            s -= a[i][k] * y[k];
        }
        y[i] = s / a[i][i];
    }
    let mut x = [0.0; VARIABLES];
    for i in (0..VARIABLES).rev() {
        let mut s = y[i];
        for k in i + 1..VARIABLES {
            s -= a[k][i] * x[k];
        }
        x[i] = s / a[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
