//! How natural motion is, measured against motion capture: the Fréchet distance between the
//! distributions of kinematic features of short windows (FMD, as FID is for images, with
//! hand-made features instead of a learned network, so it needs no model and no GPU).
//!
//! A window is [`WINDOW_FRAMES`] frames of the 22 HumanML3D joints (SMPL `0..22`, world metres,
//! Y up). Its features, in the heading frame of its middle frame (facing +Z, left +X):
//! - the pose at the middle frame: each joint relative to the pelvis, and the pelvis height;
//! - how much each joint moves relative to the pelvis (RMS speed) and how smoothly (RMS
//!   acceleration), over the window;
//! - the root: forward and sideways speed, the pelvis's vertical bob (RMS vertical speed), and
//!   how fast the heading turns;
//! - foot contact: the fraction of frames in which each foot is planted.
//!
//! Features are standardised by the reference set's mean and spread, so that metres and metres
//! per second weigh alike, and projected on the reference's [`COMPONENTS`] principal directions
//! ([`FeatureSpace`]). Each set is summarised there by its mean and covariance;
//! [`frechet_distance`] is `|μa − μb|² + tr(Σa + Σb − 2 (Σa Σb)^½)`.

use glam::Vec3;

use crate::body::HUMANML3D_JOINT_COUNT;
use crate::motion::FPS;
use crate::motion::targets::wrap_angle;

/// Frames per window (about one step at 30 fps).
pub const WINDOW_FRAMES: usize = 16;
/// Frames between the starts of consecutive windows.
pub const WINDOW_STRIDE: usize = 2;
/// The principal directions of the reference set that the distance is taken in: few enough to
/// estimate a covariance from a few hundred windows, enough to keep most of the variation.
pub const COMPONENTS: usize = 16;
/// A foot is planted when its ankle or its toe is within this height of where it stands at rest
/// (metres) and moves slower than [`PLANTED_SPEED_M_PER_S`].
pub const PLANTED_LIFT_M: f32 = 0.04;
pub const PLANTED_SPEED_M_PER_S: f32 = 0.5;
/// Length of one window's feature vector.
pub const FEATURES: usize = 3 * (HUMANML3D_JOINT_COUNT - 1)
    + 1
    + (HUMANML3D_JOINT_COUNT - 1)
    + HUMANML3D_JOINT_COUNT
    + 4
    + 2;

/// The features' layout: each group's name and its columns of a window's feature vector.
pub const FEATURE_GROUPS: [(&str, core::ops::Range<usize>); 6] = [
    ("pose", 0..63),
    ("pelvis_height", 63..64),
    ("joint_speeds", 64..85),
    ("accelerations", 85..107),
    ("root", 107..111),
    ("planted_feet", 111..113),
];

/// The columns `range` of every window.
pub fn columns(windows: &[Vec<f64>], range: core::ops::Range<usize>) -> Vec<Vec<f64>> {
    windows
        .iter()
        .map(|w| w.get(range.clone()).map_or_else(Vec::new, <[f64]>::to_vec))
        .collect()
}

/// One frame of joint positions (SMPL `0..22`).
pub type Joints = [Vec3; HUMANML3D_JOINT_COUNT];

/// Errors of the realism measure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RealismError {
    #[error("too few windows to estimate a distribution: {got} (at least {need})")]
    TooFewWindows { got: usize, need: usize },
    #[error("feature vectors of different lengths: {0} and {1}")]
    Length(usize, usize),
    #[error("a feature is not finite")]
    NonFinite,
    #[error("the windows have no features")]
    NoFeatures,
}

/// SMPL joint ids used here.
const PELVIS: usize = 0;
const HIPS: [usize; 2] = [1, 2];
const ANKLES: [usize; 2] = [7, 8];
const TOES: [usize; 2] = [10, 11];

/// The heading frame of `joints`: unit forward and left on the ground plane, from the hips.
fn heading(joints: &Joints) -> (Vec3, Vec3) {
    let across = joints[HIPS[0]] - joints[HIPS[1]];
    let left = Vec3::new(across.x, 0.0, across.z).normalize_or(Vec3::X);
    let forward = left.cross(Vec3::Y).normalize_or(Vec3::Z);
    (forward, left)
}

/// The yaw of a heading (radians about +Y, 0 facing +Z).
fn yaw(forward: Vec3) -> f32 {
    libm::atan2f(forward.x, forward.z)
}

/// `v` in the heading frame (x left, y up, z forward).
fn local(v: Vec3, forward: Vec3, left: Vec3) -> Vec3 {
    Vec3::new(v.dot(left), v.y, v.dot(forward))
}

/// Where the feet stand at rest: the heights (metres) of the ankle and the toe joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootHeights {
    pub ankle_m: f32,
    pub toe_m: f32,
}

impl FootHeights {
    /// The rest heights of `skeleton`'s feet.
    pub fn of(skeleton: &crate::body::Skeleton) -> Self {
        let j = &skeleton.rest_joints;
        Self {
            ankle_m: 0.5 * (j[ANKLES[0]].y + j[ANKLES[1]].y),
            toe_m: 0.5 * (j[TOES[0]].y + j[TOES[1]].y),
        }
    }
}

/// Moves `frames` up or down so that the feet stand on the floor: the lower toe's height over
/// the motion, at its 5th percentile (the planted frames, whatever a few frames of noise do),
/// becomes the rest toe height. Imported motion keeps its recording's floor, which need not be
/// y = 0.
pub fn ground(frames: &mut [Joints], feet: FootHeights) {
    let lowest: Vec<f32> = frames
        .iter()
        .map(|j| j[TOES[0]].y.min(j[TOES[1]].y))
        .collect();
    if lowest.is_empty() {
        return;
    }
    let floor = super::interaction::quantile(&lowest, 0.05);
    let lift = feet.toe_m - floor;
    for j in frames.iter_mut() {
        for p in j.iter_mut() {
            p.y += lift;
        }
    }
}

/// No joint of a person moves this fast between two frames (m/s); a recording whose first frame
/// is that far from the next starts with a reference pose (the CMU BVH conversions open with a
/// T-pose).
pub const MAX_JOINT_SPEED_M_PER_S: f32 = 10.0;

/// How many leading frames of `frames` are a reference pose rather than motion: those from which
/// some joint would have to move faster than [`MAX_JOINT_SPEED_M_PER_S`] to reach the next.
pub fn leading_reference_frames(frames: &[Joints]) -> usize {
    frames
        .windows(2)
        .take_while(|w| jumps(&w[0], &w[1]))
        .count()
}

/// Whether some joint would move faster than [`MAX_JOINT_SPEED_M_PER_S`] from `a` to the next
/// frame `b`.
fn jumps(a: &Joints, b: &Joints) -> bool {
    let step_limit = MAX_JOINT_SPEED_M_PER_S / FPS as f32;
    a.iter().zip(b).any(|(p, q)| p.distance(*q) > step_limit)
}

/// Plain gait figures of one clip, to read beside the distance.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct GaitFigures {
    /// The elbows' mean bend (degrees; 0 is a straight arm).
    pub elbow_bend_deg: f32,
    /// How far the shoulder line turns against the hip line (degrees, 5th to 95th percentile).
    pub shoulder_hip_yaw_range_deg: f32,
    /// How far the left wrist swings forward and back relative to the pelvis (metres, 5th to
    /// 95th percentile).
    pub wrist_swing_m: f32,
}

/// The [`GaitFigures`] of `frames` (zero for none).
pub fn gait_figures(frames: &[Joints]) -> GaitFigures {
    if frames.is_empty() {
        return GaitFigures::default();
    }
    let mut bend = 0.0_f32;
    let mut yaw = Vec::with_capacity(frames.len());
    let mut swing = Vec::with_capacity(frames.len());
    for j in frames {
        for s in 0..2 {
            let upper = j[18 + s] - j[16 + s];
            let fore = j[20 + s] - j[18 + s];
            bend += upper.angle_between(fore).to_degrees() / (2 * frames.len()) as f32;
        }
        let line = |a: Vec3, b: Vec3| libm::atan2f((a - b).z, (a - b).x);
        let d = wrap_angle(line(j[16], j[17]) - line(j[HIPS[0]], j[HIPS[1]]));
        yaw.push(d.to_degrees());
        let (forward, _) = heading(j);
        swing.push((j[20] - j[PELVIS]).dot(forward));
    }
    let range =
        |v: &[f32]| super::interaction::quantile(v, 0.95) - super::interaction::quantile(v, 0.05);
    GaitFigures {
        elbow_bend_deg: bend,
        shoulder_hip_yaw_range_deg: range(&yaw),
        wrist_swing_m: range(&swing),
    }
}

/// Whether some joint of `frames` moves faster than [`MAX_JOINT_SPEED_M_PER_S`] between two of
/// them: a glitch of the recording (a marker swap, a flipped toe), not motion.
pub fn has_glitch(frames: &[Joints]) -> bool {
    frames.windows(2).any(|w| jumps(&w[0], &w[1]))
}

/// Every [`WINDOW_FRAMES`]-frame window of `frames`, [`WINDOW_STRIDE`] apart.
fn windows(frames: &[Joints]) -> impl Iterator<Item = &[Joints]> {
    let count = (frames.len() + WINDOW_STRIDE)
        .saturating_sub(WINDOW_FRAMES)
        .div_euclid(WINDOW_STRIDE);
    (0..count).map(move |k| &frames[k * WINDOW_STRIDE..k * WINDOW_STRIDE + WINDOW_FRAMES])
}

/// The features of the windows of a recording (see [`window_features`]), leaving out the
/// windows with a glitch ([`has_glitch`]); and how many were left out.
pub fn clean_window_features(frames: &[Joints], feet: FootHeights) -> (Vec<Vec<f64>>, usize) {
    let dt = 1.0 / FPS as f32;
    let (clean, glitchy): (Vec<&[Joints]>, Vec<&[Joints]>) =
        windows(frames).partition(|w| !has_glitch(w));
    let features = clean.into_iter().map(|w| one_window(w, dt, feet)).collect();
    (features, glitchy.len())
}

/// The features of every window of `frames` (see the module docs), for a body whose feet stand
/// at `feet`; none when the motion is shorter than a window.
pub fn window_features(frames: &[Joints], feet: FootHeights) -> Vec<Vec<f64>> {
    let dt = 1.0 / FPS as f32;
    windows(frames).map(|w| one_window(w, dt, feet)).collect()
}

fn one_window(w: &[Joints], dt: f32, feet: FootHeights) -> Vec<f64> {
    let mid = &w[w.len() / 2];
    let (forward, left) = heading(mid);
    let mut f: Vec<f64> = Vec::with_capacity(FEATURES);
    let pelvis = mid[PELVIS];
    for p in &mid[1..] {
        let v = local(*p - pelvis, forward, left);
        f.extend([v.x, v.y, v.z].map(f64::from));
    }
    f.push(f64::from(pelvis.y));
    // Per joint: RMS speed relative to the pelvis, and RMS acceleration.
    let relative = |k: usize, j: usize| w[k][j] - w[k][PELVIS];
    for j in 1..HUMANML3D_JOINT_COUNT {
        let speed = rms((1..w.len()).map(|k| (relative(k, j) - relative(k - 1, j)) / dt));
        f.push(f64::from(speed));
    }
    for j in 0..HUMANML3D_JOINT_COUNT {
        let accel =
            rms((1..w.len() - 1).map(|k| (w[k + 1][j] - 2.0 * w[k][j] + w[k - 1][j]) / (dt * dt)));
        f.push(f64::from(accel));
    }
    // Root: mean forward and sideways speed, vertical bob, turn rate.
    let span = (w.len() - 1) as f32 * dt;
    let travel = local(w[w.len() - 1][PELVIS] - w[0][PELVIS], forward, left) / span;
    f.push(f64::from(travel.z));
    f.push(f64::from(travel.x));
    let bob = rms((1..w.len()).map(|k| Vec3::Y * ((w[k][PELVIS].y - w[k - 1][PELVIS].y) / dt)));
    f.push(f64::from(bob));
    let turn = {
        let a = yaw(heading(&w[0]).0);
        let b = yaw(heading(&w[w.len() - 1]).0);
        wrap_angle(b - a) / span
    };
    f.push(f64::from(turn.abs()));
    // Foot contact: the fraction of frames in which each foot is planted.
    for s in 0..2 {
        let planted = (1..w.len())
            .filter(|&k| {
                [(ANKLES[s], feet.ankle_m), (TOES[s], feet.toe_m)]
                    .iter()
                    .any(|&(j, rest)| {
                        let low = w[k][j].y < rest + PLANTED_LIFT_M;
                        let still = (w[k][j] - w[k - 1][j]).length() / dt < PLANTED_SPEED_M_PER_S;
                        low && still
                    })
            })
            .count();
        f.push(planted as f64 / (w.len() - 1) as f64);
    }
    f
}

/// The root mean square length of `vs`.
fn rms(vs: impl Iterator<Item = Vec3>) -> f32 {
    let (sum, n) = vs.fold((0.0_f32, 0usize), |(s, n), v| {
        (s + v.length_squared(), n + 1)
    });
    if n == 0 { 0.0 } else { (sum / n as f32).sqrt() }
}

/// Where sets of windows are compared: the reference's per-feature mean and spread, and its
/// principal directions in those standard units.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureSpace {
    mean: Vec<f64>,
    scale: Vec<f64>,
    /// Unit directions, the largest variance first.
    directions: Vec<Vec<f64>>,
}

impl FeatureSpace {
    /// The space of `reference` windows with at most `components` directions (a feature
    /// without spread keeps scale 1).
    pub fn fit(reference: &[Vec<f64>], components: usize) -> Result<Self, RealismError> {
        let stats = Gaussian::fit(reference)?;
        let n = stats.mean.len();
        if n == 0 {
            return Err(RealismError::NoFeatures);
        }
        let scale: Vec<f64> = (0..n)
            .map(|i| {
                let sd = stats.cov[i * n + i].sqrt();
                if sd > 1e-9 { sd } else { 1.0 }
            })
            .collect();
        // The correlation matrix: the covariance in standard units.
        let mut corr = stats.cov.clone();
        for i in 0..n {
            for j in 0..n {
                corr[i * n + j] /= scale[i] * scale[j];
            }
        }
        let (values, vectors) = jacobi_eigen(&corr, n);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| values[b].total_cmp(&values[a]).then(a.cmp(&b)));
        let directions = order
            .into_iter()
            .take(components.clamp(1, n))
            .map(|k| {
                let v: Vec<f64> = (0..n).map(|i| vectors[i * n + k]).collect();
                // A fixed sign, so that the space does not depend on the solver's choice.
                let sign = v
                    .iter()
                    .copied()
                    .find(|x| x.abs() > 1e-12)
                    .map_or(1.0, f64::signum);
                v.into_iter().map(|x| x * sign).collect()
            })
            .collect();
        Ok(Self {
            mean: stats.mean,
            scale,
            directions,
        })
    }

    /// `windows` in this space.
    pub fn apply(&self, windows: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, RealismError> {
        windows
            .iter()
            .map(|w| {
                if w.len() != self.mean.len() {
                    return Err(RealismError::Length(w.len(), self.mean.len()));
                }
                let z: Vec<f64> = w
                    .iter()
                    .zip(&self.mean)
                    .zip(&self.scale)
                    .map(|((x, m), s)| (x - m) / s)
                    .collect();
                Ok(self
                    .directions
                    .iter()
                    .map(|d| d.iter().zip(&z).map(|(a, b)| a * b).sum())
                    .collect())
            })
            .collect()
    }
}

/// The mean and covariance (row-major, `n × n`) of a set of feature vectors.
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    pub mean: Vec<f64>,
    pub cov: Vec<f64>,
}

impl Gaussian {
    /// The sample mean and covariance of `samples` (at least two, all of one length).
    pub fn fit(samples: &[Vec<f64>]) -> Result<Self, RealismError> {
        if samples.len() < 2 {
            return Err(RealismError::TooFewWindows {
                got: samples.len(),
                need: 2,
            });
        }
        let n = samples[0].len();
        for s in samples {
            if s.len() != n {
                return Err(RealismError::Length(s.len(), n));
            }
            if s.iter().any(|x| !x.is_finite()) {
                return Err(RealismError::NonFinite);
            }
        }
        let count = samples.len() as f64;
        let mut mean = vec![0.0; n];
        for s in samples {
            for (m, x) in mean.iter_mut().zip(s) {
                *m += x / count;
            }
        }
        let mut cov = vec![0.0; n * n];
        for s in samples {
            for i in 0..n {
                let di = s[i] - mean[i];
                for j in i..n {
                    cov[i * n + j] += di * (s[j] - mean[j]);
                }
            }
        }
        for i in 0..n {
            for j in i..n {
                let v = cov[i * n + j] / (count - 1.0);
                cov[i * n + j] = v;
                cov[j * n + i] = v;
            }
        }
        Ok(Self { mean, cov })
    }
}

/// The Fréchet distance between two Gaussians of one dimension.
pub fn frechet_distance(a: &Gaussian, b: &Gaussian) -> Result<f64, RealismError> {
    let n = a.mean.len();
    if b.mean.len() != n {
        return Err(RealismError::Length(n, b.mean.len()));
    }
    let mean_term: f64 = a
        .mean
        .iter()
        .zip(&b.mean)
        .map(|(x, y)| (x - y).powi(2))
        .sum();
    let trace = |m: &[f64]| (0..n).map(|i| m[i * n + i]).sum::<f64>();
    // tr (Σa Σb)^½ = tr (Σa^½ Σb Σa^½)^½, whose argument is symmetric positive semi-definite.
    let root_a = symmetric_sqrt(&a.cov, n);
    let inner = multiply(&multiply(&root_a, &b.cov, n), &root_a, n);
    let cross: f64 = symmetric_eigenvalues(&inner, n)
        .iter()
        .map(|l| l.max(0.0).sqrt())
        .sum();
    Ok((mean_term + trace(&a.cov) + trace(&b.cov) - 2.0 * cross).max(0.0))
}

fn multiply(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            let aik = a[i * n + k];
            if aik == 0.0 {
                continue;
            }
            for j in 0..n {
                out[i * n + j] += aik * b[k * n + j];
            }
        }
    }
    out
}

/// The square root of a symmetric positive semi-definite matrix (negative eigenvalues from
/// rounding count as 0).
fn symmetric_sqrt(m: &[f64], n: usize) -> Vec<f64> {
    let (values, vectors) = jacobi_eigen(m, n);
    let mut out = vec![0.0; n * n];
    for (k, l) in values.iter().enumerate() {
        let r = l.max(0.0).sqrt();
        for i in 0..n {
            let vik = vectors[i * n + k] * r;
            for j in 0..n {
                out[i * n + j] += vik * vectors[j * n + k];
            }
        }
    }
    out
}

fn symmetric_eigenvalues(m: &[f64], n: usize) -> Vec<f64> {
    jacobi_eigen(m, n).0
}

/// Eigenvalues and eigenvectors (columns, row-major `n × n`) of a symmetric matrix by cyclic
/// Jacobi rotations.
fn jacobi_eigen(m: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = m.to_vec();
    // Symmetrise against rounding in the products that made `m`.
    for i in 0..n {
        for j in i + 1..n {
            let v = 0.5 * (a[i * n + j] + a[j * n + i]);
            a[i * n + j] = v;
            a[j * n + i] = v;
        }
    }
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    let norm: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    for _sweep in 0..60 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum::<f64>()
            .sqrt();
        if off <= 1e-13 * norm {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = a[k * n + p];
                    let akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = a[p * n + k];
                    let aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| a[i * n + i]).collect(), v)
}

/// FMD of `windows` against `reference` windows, both in `space`.
pub fn fmd(
    space: &FeatureSpace,
    windows: &[Vec<f64>],
    reference: &[Vec<f64>],
) -> Result<f64, RealismError> {
    let need = 2;
    for set in [windows, reference] {
        if set.len() < need {
            return Err(RealismError::TooFewWindows {
                got: set.len(),
                need,
            });
        }
    }
    let a = Gaussian::fit(&space.apply(windows)?)?;
    let b = Gaussian::fit(&space.apply(reference)?)?;
    frechet_distance(&a, &b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gaussian(mean: &[f64], cov: &[f64]) -> Gaussian {
        Gaussian {
            mean: mean.to_vec(),
            cov: cov.to_vec(),
        }
    }

    #[test]
    fn the_distance_matches_closed_forms() {
        // One dimension: (μa − μb)² + (σa − σb)².
        let a = gaussian(&[0.0], &[1.0]);
        let b = gaussian(&[1.0], &[4.0]);
        let d = frechet_distance(&a, &b).expect("same dimension");
        assert!((d - 2.0).abs() < 1e-9, "{d}");
        // Itself: 0. Diagonal covariances: the sum of the per-axis distances.
        let c = gaussian(
            &[1.0, -2.0, 0.5],
            &[4.0, 0.0, 0.0, 0.0, 9.0, 0.0, 0.0, 0.0, 0.25],
        );
        assert!(frechet_distance(&c, &c).expect("dim") < 1e-9);
        let e = gaussian(
            &[0.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        );
        let expected = (1.0 + 4.0 + 0.25) + (1.0 + 4.0 + 0.25);
        let d = frechet_distance(&c, &e).expect("dim");
        assert!((d - expected).abs() < 1e-9, "{d} against {expected}");
        // A rotated (non-diagonal) pair: the distance does not depend on the axes.
        let (s, k) = (0.6_f64, 0.8_f64);
        let rot = |d0: f64, d1: f64| {
            vec![
                k * k * d0 + s * s * d1,
                k * s * (d0 - d1),
                k * s * (d0 - d1),
                s * s * d0 + k * k * d1,
            ]
        };
        let f = gaussian(&[0.0, 0.0], &rot(4.0, 1.0));
        let g = gaussian(&[0.0, 0.0], &rot(1.0, 9.0));
        // Not co-diagonal, so no closed form by axes; symmetric and positive.
        let fg = frechet_distance(&f, &g).expect("dim");
        let gf = frechet_distance(&g, &f).expect("dim");
        assert!((fg - gf).abs() < 1e-9 && fg > 0.0, "{fg} {gf}");
        assert!(frechet_distance(&a, &c).is_err());
    }

    #[test]
    fn sample_statistics_and_standardising() {
        let samples = vec![vec![1.0, 10.0], vec![3.0, 30.0], vec![5.0, 50.0]];
        let g = Gaussian::fit(&samples).expect("fits");
        assert_eq!(g.mean, vec![3.0, 30.0]);
        assert!((g.cov[0] - 4.0).abs() < 1e-12 && (g.cov[3] - 400.0).abs() < 1e-9);
        // Both features standardise to (−1, 0, 1) and move together: one direction, along
        // (1, 1)/√2, holds all of it.
        let space = FeatureSpace::fit(&samples, 2).expect("fits");
        let z = space.apply(&samples).expect("same length");
        let r2 = core::f64::consts::SQRT_2;
        assert!((z[2][0] - r2).abs() < 1e-9 && z[2][1].abs() < 1e-9, "{z:?}");
        assert!((z[0][0] + r2).abs() < 1e-9 && z[1][0].abs() < 1e-9, "{z:?}");
        let st = FeatureSpace::fit(&samples, 1).expect("fits");
        assert_eq!(st.apply(&samples).expect("same length")[0].len(), 1);
        assert!(Gaussian::fit(&samples[..1]).is_err());
        assert!(st.apply(&[vec![1.0]]).is_err());
        assert!(Gaussian::fit(&[vec![f64::NAN, 0.0], vec![0.0, 0.0]]).is_err());
        assert_eq!(
            FeatureSpace::fit(&[Vec::new(), Vec::new()], 4),
            Err(RealismError::NoFeatures)
        );
    }

    /// A figure walking forward at `speed` with a step of `cadence` Hz, arms swinging by `swing`.
    fn walker(frames: usize, speed: f32, cadence: f32, swing: f32) -> Vec<Joints> {
        (0..frames)
            .map(|k| {
                let t = k as f32 / FPS as f32;
                let phase = core::f32::consts::TAU * cadence * t;
                let mut j = [Vec3::ZERO; HUMANML3D_JOINT_COUNT];
                let root = Vec3::new(0.0, 0.9 + 0.02 * (2.0 * phase).cos(), speed * t);
                for (i, p) in j.iter_mut().enumerate() {
                    let side = if i % 2 == 1 { 1.0 } else { -1.0 };
                    let height = 0.9 - 0.04 * i as f32;
                    *p = root + Vec3::new(0.1 * side, height - 0.9, 0.0);
                }
                j[1] = root + Vec3::new(0.1, -0.05, 0.0);
                j[2] = root + Vec3::new(-0.1, -0.05, 0.0);
                for s in 0..2 {
                    let sign = if s == 0 { 1.0 } else { -1.0 };
                    let step = sign * phase.sin();
                    j[ANKLES[s]] =
                        Vec3::new(0.1 * sign, 0.08 + 0.05 * step.max(0.0), root.z + 0.3 * step);
                    j[TOES[s]] = j[ANKLES[s]] + Vec3::new(0.0, -0.06, 0.12);
                    j[20 + s] = root + Vec3::new(0.25 * sign, -0.2, -swing * step);
                }
                j
            })
            .collect()
    }

    const FEET: FootHeights = FootHeights {
        ankle_m: 0.08,
        toe_m: 0.02,
    };

    #[test]
    fn a_different_gait_is_farther_than_the_same_gait() {
        let reference = window_features(&walker(400, 1.2, 0.9, 0.2), FEET);
        assert!(reference.iter().all(|w| w.len() == FEATURES));
        assert_eq!(reference.len(), (400 - WINDOW_FRAMES) / WINDOW_STRIDE + 1);
        let st = FeatureSpace::fit(&reference, COMPONENTS).expect("fits");
        let same = window_features(&walker(300, 1.2, 0.9, 0.2)[37..], FEET);
        let stiff = window_features(&walker(300, 1.2, 0.9, 0.0), FEET);
        let slow = window_features(&walker(300, 0.6, 0.7, 0.2), FEET);
        let d_same = fmd(&st, &same, &reference).expect("enough windows");
        let d_stiff = fmd(&st, &stiff, &reference).expect("enough windows");
        let d_slow = fmd(&st, &slow, &reference).expect("enough windows");
        assert!(
            d_same < 0.1 * d_stiff && d_same < 0.1 * d_slow,
            "{d_same} {d_stiff} {d_slow}"
        );
        assert!(window_features(&walker(WINDOW_FRAMES - 1, 1.0, 1.0, 0.1), FEET).is_empty());
    }

    #[test]
    fn a_leading_reference_pose_is_found() {
        let mut frames = walker(60, 1.0, 1.0, 0.1);
        assert_eq!(leading_reference_frames(&frames), 0);
        // A T-pose-like first frame: the wrists half a metre from where the walk has them.
        frames[0][20].x += 0.5;
        frames[0][21].x -= 0.5;
        assert_eq!(leading_reference_frames(&frames), 1);
        assert_eq!(leading_reference_frames(&frames[..1]), 0);
        // A glitch in the middle: the windows that hold it are left out, the others kept.
        let mut frames = walker(60, 1.0, 1.0, 0.1);
        frames[30][10].z += 0.6;
        assert!(has_glitch(&frames) && !has_glitch(&frames[..30]));
        let (kept, dropped) = clean_window_features(&frames, FEET);
        let all = window_features(&frames, FEET);
        assert_eq!(kept.len() + dropped, all.len());
        assert!(
            dropped >= WINDOW_FRAMES / WINDOW_STRIDE && !kept.is_empty(),
            "{dropped}"
        );
    }

    #[test]
    fn the_groups_cover_every_feature_once() {
        let mut next = 0;
        for (_, range) in FEATURE_GROUPS {
            assert_eq!(range.start, next);
            next = range.end;
        }
        assert_eq!(next, FEATURES);
        let w = window_features(&walker(40, 1.0, 1.0, 0.1), FEET);
        let feet = columns(&w, FEATURE_GROUPS[5].1.clone());
        assert!(
            feet.iter()
                .all(|f| f.len() == 2 && f.iter().all(|x| (0.0..=1.0).contains(x)))
        );
    }

    #[test]
    fn gait_figures_read_the_arm_swing() {
        let still = gait_figures(&walker(60, 1.0, 1.0, 0.0));
        let swinging = gait_figures(&walker(60, 1.0, 1.0, 0.2));
        assert!(still.wrist_swing_m < 0.01, "{still:?}");
        // The walker's wrist swings ±0.2 m: a range of nearly 0.4 m.
        assert!(
            (0.3..0.41).contains(&swinging.wrist_swing_m),
            "{swinging:?}"
        );
        assert_eq!(gait_figures(&[]), GaitFigures::default());
    }

    #[test]
    fn grounding_puts_the_planted_toe_at_its_rest_height() {
        let mut frames = walker(120, 1.0, 1.0, 0.1);
        let before: Vec<f32> = frames
            .iter()
            .map(|j| j[TOES[0]].y.min(j[TOES[1]].y))
            .collect();
        for j in frames.iter_mut() {
            for p in j.iter_mut() {
                p.y += 0.37;
            }
        }
        ground(&mut frames, FEET);
        let after: Vec<f32> = frames
            .iter()
            .map(|j| j[TOES[0]].y.min(j[TOES[1]].y))
            .collect();
        let floor = super::super::interaction::quantile(&after, 0.05);
        assert!((floor - FEET.toe_m).abs() < 1e-5, "{floor}");
        // A rigid shift: the motion is unchanged but for the height.
        let shift = after[0] - before[0];
        assert!(
            after
                .iter()
                .zip(&before)
                .all(|(a, b)| ((a - b) - shift).abs() < 1e-5)
        );
    }
}
