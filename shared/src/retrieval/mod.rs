//! Interaction retrieval: the object's pose at first contact, from the contact maps of training
//! interactions (the paper's Sec. 3.2 and its appendix).
//!
//! At the motion's first contact frame, every candidate map of the object's category (or class,
//! see [`ContactMapDb::candidates`]) for the parts that touch is fitted: the object's 6-DoF pose
//! is optimised by Levenberg-Marquardt (analytic Jacobians) from the motion's intended placement
//! so that the map's object points meet its human vertices, with
//! - E_cont: the mean squared distance of each pair (skinned human vertex, object point);
//! - E_fit: the mean squared displacement of spread surface samples from the intended placement;
//! - E_pene: the squared depth of every body vertex inside the object beyond
//!   [`PENETRATION_TOLERANCE_M`].
//!
//! An object resting on the floor at first contact stays on it: only its yaw and its horizontal
//! position are free. Fits that move the object more than [`MAX_SHIFT_M`] or turn it more than
//! [`MAX_TURN_RAD`] are dropped (the motion reaches for the object where it placed it; with no
//! fit left the placement stays). One candidate is then drawn with the seeded RNG (`fork("retrieval")`) in
//! proportion to 1(E_pene = 0) / E_cont; when every candidate penetrates, the least penetrating
//! one is taken. The object's path up to first contact is moved by the same correction
//! ([`apply`]), so it rests where the retrieval put it.

pub mod db;

pub use db::{Candidate, CategoryMaps, ContactMap, ContactMapDb, ContactPair, DbError};

use glam::{DVec3, Quat, Vec3};

use crate::body::BodyModel;
use crate::geometry::RigidTransform;
use crate::motion::HumanMotion;
use crate::object::ObjectModel;
use crate::rng::Rng;

/// Body vertices up to this deep inside the object count as touching, not penetrating (the
/// refinement's own tolerance).
pub const PENETRATION_TOLERANCE_M: f32 = 0.003;
/// An object whose lowest point is this close to the floor rests on it.
pub const GROUNDED_M: f32 = 0.005;
/// Weights of the three energies.
pub const CONTACT_WEIGHT: f64 = 1.0;
pub const FIT_WEIGHT: f64 = 0.2;
/// The trust region: a fit that moves the object's centre farther than this, or turns it more
/// than [`MAX_TURN_RAD`], is not a pose of this motion (the motion reaches for the object where
/// it placed it) and is not drawn.
pub const MAX_SHIFT_M: f32 = 0.10;
pub const MAX_TURN_RAD: f32 = 0.35;
pub const PENETRATION_WEIGHT: f64 = 10.0;
/// Surface samples of E_fit.
const FIT_SAMPLES: usize = 32;
/// Levenberg-Marquardt iterations per candidate.
const ITERATIONS: usize = 20;
/// Most candidates fitted; more are thinned evenly (in database order).
pub const MAX_CANDIDATES: usize = 16;

/// Errors of the retrieval.
#[derive(Debug, thiserror::Error)]
pub enum RetrievalError {
    #[error(transparent)]
    Db(#[from] DbError),
    /// The motion's first contact frame has no pose, or the pose cannot be skinned.
    #[error("retrieval: {0}")]
    Motion(String),
}

/// The fitted pose of one candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    pub world_from_object: RigidTransform,
    /// Mean squared pair distance, m².
    pub contact_energy: f64,
    /// Sum of squared depths beyond the tolerance, m².
    pub penetration_energy: f64,
}

/// What the retrieval chose.
#[derive(Debug, Clone, PartialEq)]
pub struct Retrieved {
    /// The motion's first contact frame.
    pub frame: usize,
    /// The object's pose at that frame (and before it).
    pub world_from_object: RigidTransform,
    /// The chosen record (`category/source sequence/frame`).
    pub source: String,
    /// Whether the records came from another category of the same class.
    pub transferred: bool,
    /// Candidates fitted, how many of them stay within the trust region, and how many of those
    /// do not penetrate.
    pub candidates: usize,
    pub within_reach: usize,
    pub feasible: usize,
    /// The chosen candidate's energies.
    pub contact_energy: f64,
    pub penetration_energy: f64,
    /// E_pene of the motion's own placement (the body may already reach into the object there).
    pub intended_penetration_energy: f64,
    /// How far the object moved from the intended placement (centre, metres).
    pub moved_m: f32,
}

/// The motion's first contact frame and the parts touching then (a [`crate::body::BodyPart`]
/// mask): the union of the parts of every interval that starts there.
pub fn first_contact(motion: &HumanMotion) -> Option<(usize, u16)> {
    let frame = motion.contacts.iter().map(|c| c.start_frame).min()?;
    if frame + 1 >= motion.frame_count() {
        return None;
    }
    let parts = motion
        .contacts
        .iter()
        .filter(|c| c.start_frame == frame)
        .fold(0u16, |m, c| m | db::mask_of(&c.parts));
    Some((frame, parts))
}

/// Fits the object's pose to candidates and draws one (see the module doc). `None` when the
/// motion never touches the object or the database has nothing for it.
pub fn retrieve(
    body: &BodyModel,
    object: &ObjectModel,
    maps: &ContactMapDb,
    motion: &HumanMotion,
    seed: u64,
) -> Result<Option<Retrieved>, RetrievalError> {
    let Some((frame, parts)) = first_contact(motion) else {
        return Ok(None);
    };
    let mut candidates = maps.candidates(object, parts, body.contact.coarse_masks())?;
    if candidates.len() > MAX_CANDIDATES {
        let n = candidates.len();
        candidates = (0..MAX_CANDIDATES)
            .filter_map(|i| candidates.get(i * n / MAX_CANDIDATES).cloned())
            .collect();
    }
    if candidates.is_empty() {
        return Ok(None);
    }
    let pose = motion
        .poses
        .get(frame)
        .ok_or_else(|| RetrievalError::Motion(format!("no pose at frame {frame}")))?;
    let intended = *motion
        .intended_world_from_object
        .get(frame)
        .ok_or_else(|| RetrievalError::Motion(format!("no object pose at frame {frame}")))?;
    let joints = body.forward_kinematics(pose);
    let mut skinned = vec![Vec3::ZERO; body.contact.vertex_count()];
    body.contact
        .skin_positions_into(&joints, &mut skinned)
        .map_err(|e| RetrievalError::Motion(e.to_string()))?;
    let fitter = Fitter::new(object, &skinned, intended);
    let fitted: Vec<Fitted> = candidates.iter().map(|c| fitter.fit(&c.pairs)).collect();
    let centre = object.mesh.aabb().center();
    let intended_centre = intended.transform_point(centre);
    let within = |f: &Fitted| {
        let x = f.world_from_object;
        x.transform_point(centre).distance(intended_centre) <= MAX_SHIFT_M
            && (x.rotation * intended.rotation.inverse())
                .normalize()
                .to_axis_angle()
                .1
                .abs()
                <= MAX_TURN_RAD
    };
    let kept: Vec<usize> = (0..fitted.len()).filter(|&i| within(&fitted[i])).collect();
    if kept.is_empty() {
        return Ok(None);
    }

    let kept_fits: Vec<Fitted> = kept.iter().map(|&i| fitted[i].clone()).collect();
    let mut rng = Rng::new(seed).fork("retrieval");
    let chosen = kept.get(choose(&kept_fits, &mut rng)).copied().unwrap_or(0);
    let feasible = kept_fits
        .iter()
        .filter(|f| f.penetration_energy == 0.0)
        .count();
    let (Some(best), Some(candidate)) = (fitted.get(chosen), candidates.get(chosen)) else {
        return Ok(None);
    };
    Ok(Some(Retrieved {
        frame,
        world_from_object: best.world_from_object,
        source: candidate.source.clone(),
        transferred: candidate.transferred,
        candidates: fitted.len(),
        within_reach: kept.len(),
        feasible,
        contact_energy: best.contact_energy,
        penetration_energy: best.penetration_energy,
        intended_penetration_energy: fitter.energies(&intended, &[]).penetration_energy,
        moved_m: best
            .world_from_object
            .transform_point(centre)
            .distance(intended.transform_point(centre)),
    }))
}

/// Draws one fitted candidate with `rng`, in proportion to 1(E_pene = 0) / E_cont; when every
/// candidate penetrates, the least penetrating one (then the best fitting) is taken. `fitted`
/// must not be empty (0 is returned for an empty slice).
pub fn choose(fitted: &[Fitted], rng: &mut Rng) -> usize {
    let weights: Vec<f64> = fitted
        .iter()
        .map(|f| {
            if f.penetration_energy == 0.0 {
                1.0 / f.contact_energy.max(1e-10)
            } else {
                0.0
            }
        })
        .collect();
    let total: f64 = weights.iter().sum();
    if total > 0.0 {
        let mut x = f64::from(rng.next_f32()) * total;
        let mut last_feasible = 0;
        for (i, w) in weights.iter().enumerate() {
            if *w > 0.0 {
                if x < *w {
                    return i;
                }
                last_feasible = i;
            }
            x -= w;
        }
        // Only rounding reaches here.
        return last_feasible;
    }
    (0..fitted.len())
        .min_by(|&a, &b| {
            fitted[a]
                .penetration_energy
                .total_cmp(&fitted[b].penetration_energy)
                .then(
                    fitted[a]
                        .contact_energy
                        .total_cmp(&fitted[b].contact_energy),
                )
        })
        .unwrap_or(0)
}

/// Moves the object's rest pose and its path up to first contact by the retrieval's correction (the retrieved pose
/// times the inverse of the placement at first contact), so that it rests where the retrieval put
/// it, at the height the motion gave each frame, and is at the retrieved pose at first contact.
pub fn apply(motion: &mut HumanMotion, retrieved: &Retrieved, object: &ObjectModel) {
    let Some(at_contact) = motion
        .intended_world_from_object
        .get(retrieved.frame)
        .copied()
    else {
        return;
    };
    let correction = retrieved.world_from_object.mul(&at_contact.inverse());
    // Moved by the correction, and lifted out of the floor: where the placement at first contact
    // is not the rest pose (a box tipped by the reaching hand), the correction took the resting
    // box 5 mm into the floor.
    let moved = |pose: &RigidTransform| {
        let moved = correction.mul(pose);
        let mut out = RigidTransform {
            rotation: moved.rotation.normalize(),
            translation: moved.translation,
        };
        object.lift_out_of_floor(&mut out);
        out
    };
    motion.world_from_object_rest = moved(&motion.world_from_object_rest);
    for pose in motion
        .intended_world_from_object
        .iter_mut()
        .take(retrieved.frame + 1)
    {
        *pose = moved(pose);
    }
}

/// The 6-DoF fit of candidate maps against one posed body.
pub struct Fitter<'a> {
    object: &'a ObjectModel,
    body_vertices: &'a [Vec3],
    intended: RigidTransform,
    grounded: bool,
    fit_samples: Vec<Vec3>,
    fit_targets: Vec<Vec3>,
    centre_in_object: Vec3,
    /// The object's bounding box, object frame, grown by the tolerance: body vertices outside it
    /// cannot penetrate.
    box_min: Vec3,
    box_max: Vec3,
}

/// Normal equations over the six variables (rotation about the object's centre, translation).
struct Normal {
    h: [[f64; 6]; 6],
    g: [f64; 6],
    loss: f64,
}

impl Normal {
    fn new() -> Self {
        Normal {
            h: [[0.0; 6]; 6],
            g: [0.0; 6],
            loss: 0.0,
        }
    }
    fn row(&mut self, r: f64, j: [f64; 6], w: f64) {
        self.loss += 0.5 * w * r * r;
        for a in 0..6 {
            self.g[a] += w * j[a] * r;
            for b in 0..6 {
                self.h[a][b] += w * j[a] * j[b];
            }
        }
    }
    /// A point residual `p − target` where the point moves with the object: ∂p/∂ω = −[p − c]×,
    /// ∂p/∂t = I.
    fn point(&mut self, p: DVec3, target: DVec3, c: DVec3, w: f64) {
        let r = p - target;
        let a = p - c;
        // Row k of −[a]×.
        let rot = [[0.0, a.z, -a.y], [-a.z, 0.0, a.x], [a.y, -a.x, 0.0]];
        for k in 0..3 {
            let mut j = [0.0; 6];
            j[..3].copy_from_slice(&rot[k]);
            j[3 + k] = 1.0;
            self.row(r[k], j, w);
        }
    }
}

/// Solves `(H + λ diag(H)) x = −g` over the free variables (Gaussian elimination with partial
/// pivoting on at most 6 unknowns); `None` if singular.
fn solve(n: &Normal, lambda: f64, free: &[bool; 6]) -> Option<[f64; 6]> {
    let idx: Vec<usize> = (0..6).filter(|&i| free[i]).collect();
    let m = idx.len();
    let mut a = vec![vec![0.0f64; m + 1]; m];
    for (r, &i) in idx.iter().enumerate() {
        for (c, &k) in idx.iter().enumerate() {
            a[r][c] = n.h[i][k];
        }
        a[r][r] += lambda * n.h[i][i].max(1e-9);
        a[r][m] = -n.g[i];
    }
    for col in 0..m {
        let pivot = (col..m).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[pivot][col].abs() < 1e-14 {
            return None;
        }
        a.swap(col, pivot);
        let pivot_row = a[col].clone();
        for (row, values) in a.iter_mut().enumerate() {
            if row != col {
                let f = values[col] / pivot_row[col];
                for (v, p) in values.iter_mut().zip(&pivot_row).skip(col) {
                    *v -= f * p;
                }
            }
        }
    }
    let mut x = [0.0; 6];
    for (r, &i) in idx.iter().enumerate() {
        x[i] = a[r][m] / a[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

impl<'a> Fitter<'a> {
    /// A fitter for `object` against the skinned contact-mesh `body_vertices` (world frame),
    /// starting from (and fitted to) the `intended` placement.
    pub fn new(
        object: &'a ObjectModel,
        body_vertices: &'a [Vec3],
        intended: RigidTransform,
    ) -> Self {
        let lowest = object
            .mesh
            .positions()
            .iter()
            .map(|p| intended.transform_point(*p).y)
            .fold(f32::INFINITY, f32::min);
        let step = (object.surface_samples.len() / FIT_SAMPLES).max(1);
        let fit_samples: Vec<Vec3> = object
            .surface_samples
            .iter()
            .step_by(step)
            .map(|s| s.point)
            .collect();
        let fit_targets = fit_samples
            .iter()
            .map(|p| intended.transform_point(*p))
            .collect();
        let bb = object.mesh.aabb();
        Fitter {
            object,
            body_vertices,
            intended,
            grounded: lowest.is_finite() && lowest < GROUNDED_M,
            fit_samples,
            fit_targets,
            centre_in_object: bb.center(),
            box_min: bb.min,
            box_max: bb.max,
        }
    }

    /// Whether the object rests on the floor at the intended placement (then only yaw and the
    /// horizontal position are free).
    pub fn grounded(&self) -> bool {
        self.grounded
    }

    /// The energies at `x` and, with `normal`, their linearisation.
    fn evaluate(
        &self,
        x: &RigidTransform,
        pairs: &[(u32, Vec3)],
        mut normal: Option<&mut Normal>,
        penetration: bool,
    ) -> (f64, f64, f64) {
        let c = x.transform_point(self.centre_in_object).as_dvec3();
        let mut e_cont = 0.0;
        let w_cont = CONTACT_WEIGHT / pairs.len().max(1) as f64;
        for &(v, o) in pairs {
            let Some(h) = self.body_vertices.get(v as usize) else {
                continue;
            };
            let p = x.transform_point(o).as_dvec3();
            e_cont += (p - h.as_dvec3()).length_squared();
            if let Some(n) = normal.as_deref_mut() {
                n.point(p, h.as_dvec3(), c, 2.0 * w_cont);
            }
        }
        let e_cont = e_cont / pairs.len().max(1) as f64;
        let mut e_fit = 0.0;
        let w_fit = FIT_WEIGHT / self.fit_samples.len().max(1) as f64;
        for (s, t) in self.fit_samples.iter().zip(&self.fit_targets) {
            let p = x.transform_point(*s).as_dvec3();
            e_fit += (p - t.as_dvec3()).length_squared();
            if let Some(n) = normal.as_deref_mut() {
                n.point(p, t.as_dvec3(), c, 2.0 * w_fit);
            }
        }
        let e_fit = e_fit / self.fit_samples.len().max(1) as f64;
        let object_from_world = x.inverse();
        let mut e_pene = 0.0;
        let vertices = if penetration { self.body_vertices } else { &[] };
        for v in vertices {
            let q = object_from_world.transform_point(*v);
            // Outside the bounding box is outside the object.
            if q.cmplt(self.box_min).any() || q.cmpgt(self.box_max).any() {
                continue;
            }
            let proj = self.object.project(q);
            let depth = -proj.distance - PENETRATION_TOLERANCE_M;
            if depth <= 0.0 {
                continue;
            }
            e_pene += f64::from(depth) * f64::from(depth);
            if let Some(n) = normal.as_deref_mut() {
                // d' ≈ d − n_w·(ω × (v − c)) − n_w·δt, so ∂d/∂ω = n_w × (v − c), ∂d/∂t = −n_w.
                let n_w = x.rotation.mul_vec3(proj.normal).as_dvec3();
                let a = v.as_dvec3() - c;
                let dw = n_w.cross(a);
                let j = [dw.x, dw.y, dw.z, -n_w.x, -n_w.y, -n_w.z];
                // The residual is the depth (−d − tol), so its Jacobian is −∂d.
                n.row(f64::from(depth), j.map(|v| -v), 2.0 * PENETRATION_WEIGHT);
            }
        }
        (e_cont, e_fit, e_pene)
    }

    /// The energies of the object at `x` with `pairs`, without fitting.
    pub fn energies(&self, x: &RigidTransform, pairs: &[(u32, Vec3)]) -> Fitted {
        let e = self.evaluate(x, pairs, None, true);
        Fitted {
            world_from_object: *x,
            contact_energy: e.0,
            penetration_energy: e.2,
        }
    }

    fn total(e: (f64, f64, f64)) -> f64 {
        CONTACT_WEIGHT * e.0 + FIT_WEIGHT * e.1 + PENETRATION_WEIGHT * e.2
    }

    /// Levenberg-Marquardt from `start` over the `free` variables.
    fn descend(
        &self,
        start: RigidTransform,
        pairs: &[(u32, Vec3)],
        free: &[bool; 6],
        penetration: bool,
    ) -> RigidTransform {
        let mut x = start;
        let mut n = Normal::new();
        let mut e = self.evaluate(&x, pairs, Some(&mut n), penetration);
        let mut lambda = 1e-3;
        for _ in 0..ITERATIONS {
            let Some(step) = solve(&n, lambda, free) else {
                break;
            };
            let omega = DVec3::new(step[0], step[1], step[2]).as_vec3();
            let delta = DVec3::new(step[3], step[4], step[5]).as_vec3();
            let c = x.transform_point(self.centre_in_object);
            let rotation = Quat::from_scaled_axis(omega);
            let candidate = RigidTransform {
                rotation: (rotation * x.rotation).normalize(),
                translation: c + rotation.mul_vec3(x.translation - c) + delta,
            };
            // The trial's linearisation is the next iteration's when the step is taken.
            let mut trial = Normal::new();
            let e_new = self.evaluate(&candidate, pairs, Some(&mut trial), penetration);
            if Self::total(e_new) < Self::total(e) {
                let gain = Self::total(e) - Self::total(e_new);
                x = candidate;
                e = e_new;
                n = trial;
                lambda = (lambda * 0.3).max(1e-7);
                if gain < 1e-12 || (omega.length() < 1e-5 && delta.length() < 1e-5) {
                    break;
                }
            } else {
                lambda *= 10.0;
                if lambda > 1e6 {
                    break;
                }
            }
        }
        x
    }

    /// The pose of the object fitted to one candidate's pairs, from the intended placement: first
    /// with E_cont and E_fit alone (the penetration term's gradient would trap the pose in local
    /// minima where vertices cross the surface), then with all three from there.
    pub fn fit(&self, pairs: &[(u32, Vec3)]) -> Fitted {
        let free = if self.grounded {
            [false, true, false, true, false, true]
        } else {
            [true; 6]
        };
        let x = self.descend(self.intended, pairs, &free, false);
        let mut x = self.descend(x, pairs, &free, true);
        // The object never goes below the floor.
        self.object.lift_out_of_floor(&mut x);
        let e = self.evaluate(&x, pairs, None, true);
        Fitted {
            world_from_object: x,
            contact_energy: e.0,
            penetration_energy: e.2,
        }
    }
}
