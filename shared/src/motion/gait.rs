//! Footstep-planned locomotion: given a root path, where and when each foot steps, and the
//! smooth pelvis, feet and heel-toe roll in every frame in between.
//!
//! Feet are planted while in stance (they never slide), lift mostly vertically at toe-off and set
//! down mostly vertically at heel strike, and roll heel-to-toe through the ball of the foot and the
//! heel. The pelvis follows the average progress of the two feet, smoothed, with a sideways sway
//! towards the standing foot.

use glam::Vec3;

use super::targets::{FootTarget, left, wrap_angle};

/// A root path: positions on the ground and headings, sampled uniformly in a progress parameter
/// `u` in `[0, 1]`.
#[derive(Debug, Clone)]
pub(crate) struct RootPath {
    samples: Vec<(Vec3, f32)>,
}

impl RootPath {
    /// A path from samples (at least one).
    pub fn new(samples: Vec<(Vec3, f32)>) -> Self {
        let samples = if samples.is_empty() {
            vec![(Vec3::ZERO, 0.0)]
        } else {
            samples
        };
        Self { samples }
    }

    /// The ground position and heading at progress `u`.
    pub fn at(&self, u: f32) -> (Vec3, f32) {
        let n = self.samples.len();
        if n == 1 {
            return self.samples[0];
        }
        let x = u.clamp(0.0, 1.0) * (n - 1) as f32;
        let i = (x as usize).min(n - 2);
        let f = x - i as f32;
        let (p0, h0) = self.samples[i];
        let (p1, h1) = self.samples[i + 1];
        (p0.lerp(p1, f), h0 + (h1 - h0) * f)
    }

    /// The path's length on the ground.
    pub fn length(&self) -> f32 {
        self.samples
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).length())
            .sum()
    }
}

/// How the feet take turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pattern {
    /// Walking: the feet alternate, starting with `first` (0 = left).
    Alternate { first: usize },
    /// Side steps and turns on the spot: `lead` steps, then the other foot closes up.
    StepTogether { lead: usize },
}

/// Timing and shape of the steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GaitParams {
    /// Number of path divisions (steps of the leading pattern).
    pub divisions: usize,
    /// Frames per step.
    pub step_frames: usize,
    /// Fraction of a step spent swinging (the rest is double support).
    pub swing_fraction: f32,
    /// Peak lift of the swinging foot's ground point, metres.
    pub clearance: f32,
    /// Heel pitch at toe-off (radians, positive = heel up).
    pub toe_off_pitch: f32,
    /// Foot pitch at touch-down (negative = heel strike, positive = toe first).
    pub strike_pitch: f32,
    /// Half the distance between the feet.
    pub half_width: f32,
    /// Toe-out of each foot, radians.
    pub toe_out: f32,
    /// Sideways pelvis sway towards the standing foot, metres.
    pub sway: f32,
}

/// One frame of locomotion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GaitFrame {
    pub feet: [FootTarget; 2],
    /// Pelvis ground position (y = 0) including sway.
    pub pelvis_ground: Vec3,
    pub heading: f32,
    /// Vertical bob of the pelvis, metres (negative in double support).
    pub bob: f32,
}

/// A foot plant: which foot, and where on the path (progress `u`).
#[derive(Debug, Clone, Copy)]
struct Plant {
    foot: usize,
    target: FootTarget,
}

/// The planted target of `foot` at path progress `u`.
fn plant_at(path: &RootPath, params: &GaitParams, foot: usize, u: f32) -> FootTarget {
    let (p, h) = path.at(u);
    let side = if foot == 0 { 1.0 } else { -1.0 };
    FootTarget {
        ground: p + left(h) * (side * params.half_width),
        yaw: h + side * params.toe_out,
        pitch: 0.0,
    }
}

/// Smootherstep on `[0, 1]`.
fn smoother(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (x * 6.0 - 15.0) + 10.0)
}

/// The swing of a foot from `a` to `b` at swing phase `s` in `[0, 1]`: vertical first and last,
/// with the pitch going from `pitch_a` to `pitch_b`.
pub(crate) fn swing_foot(
    a: &FootTarget,
    b: &FootTarget,
    s: f32,
    clearance: f32,
    pitch_a: f32,
    pitch_b: f32,
) -> FootTarget {
    let s = s.clamp(0.0, 1.0);
    let e = smoother((s - 0.12) / 0.76);
    let lift = clearance * libm::powf(libm::sinf(core::f32::consts::PI * s).max(0.0), 0.6);
    let mut ground = a.ground.lerp(b.ground, e);
    ground.y = a.ground.y + (b.ground.y - a.ground.y) * smoother((s - 0.05) / 0.9) + lift;
    let dyaw = wrap_angle(b.yaw - a.yaw);
    FootTarget {
        ground,
        yaw: a.yaw + dyaw * e,
        pitch: pitch_a + (pitch_b - pitch_a) * smoother(s),
    }
}

/// Plans and interpolates a walk along `path`, starting from the planted feet `start`.
/// Returns one frame per output frame (the first is the first frame *after* the start state).
pub(crate) fn walk(
    path: &RootPath,
    start: [FootTarget; 2],
    pattern: Pattern,
    params: &GaitParams,
) -> Vec<GaitFrame> {
    let n = params.divisions.max(1);
    let mut plants = Vec::new();
    match pattern {
        Pattern::Alternate { first } => {
            let mut foot = first.min(1);
            for i in 1..=n {
                let u = i as f32 / n as f32;
                plants.push(Plant {
                    foot,
                    target: plant_at(path, params, foot, u),
                });
                foot = 1 - foot;
            }
            plants.push(Plant {
                foot,
                target: plant_at(path, params, foot, 1.0),
            });
        }
        Pattern::StepTogether { lead } => {
            let lead = lead.min(1);
            for i in 1..=n {
                let u = i as f32 / n as f32;
                for foot in [lead, 1 - lead] {
                    plants.push(Plant {
                        foot,
                        target: plant_at(path, params, foot, u),
                    });
                }
            }
        }
    }
    let step = params.step_frames.max(4);
    let swing = ((step as f32 * params.swing_fraction).round() as usize).clamp(3, step - 1);
    let support = step - swing;
    // Trailing settle so the last touch-down finishes its roll.
    let total = plants.len() * step + support + 4;

    // Per foot: a timeline of (frame, target) keys.
    let mut feet = [start[0], start[1]];
    let mut per_frame: Vec<[FootTarget; 2]> = vec![start; total];
    let mut swinging: Vec<Option<usize>> = vec![None; total];
    // Progress of each foot along the path (for the pelvis).
    let mut foot_u = [0.0f32, 0.0];
    let mut u_track: Vec<[f32; 2]> = vec![[0.0, 0.0]; total];
    let mut plant_u = Vec::new();
    match pattern {
        Pattern::Alternate { .. } => {
            for i in 1..=n {
                plant_u.push(i as f32 / n as f32);
            }
            plant_u.push(1.0);
        }
        Pattern::StepTogether { .. } => {
            for i in 1..=n {
                let u = i as f32 / n as f32;
                plant_u.push(u);
                plant_u.push(u);
            }
        }
    }
    let roll = 4usize;
    for (k, plant) in plants.iter().enumerate() {
        let f = plant.foot;
        let lift = k * step + support;
        let land = lift + swing;
        let from = feet[f];
        let to = plant.target;
        let from_u = foot_u[f];
        let to_u = plant_u.get(k).copied().unwrap_or(1.0);
        // Heel rise before toe-off, over the support phase (and a little before).
        let rise = (support + 3).min(lift);
        for fr in (lift - rise)..lift {
            let x = (fr + 1 - (lift - rise)) as f32 / rise as f32;
            let mut t = from;
            t.pitch = params.toe_off_pitch.max(0.0) * smoother(x);
            if let Some(slot) = per_frame.get_mut(fr) {
                slot[f] = t;
            }
        }
        for fr in lift..land {
            let s = (fr + 1 - lift) as f32 / swing as f32;
            let t = swing_foot(
                &from,
                &to,
                s,
                params.clearance,
                params.toe_off_pitch.max(0.0),
                params.strike_pitch,
            );
            if let Some(slot) = per_frame.get_mut(fr) {
                slot[f] = t;
            }
            if let Some(slot) = swinging.get_mut(fr) {
                *slot = Some(f);
            }
            if let Some(slot) = u_track.get_mut(fr) {
                slot[f] = from_u + (to_u - from_u) * smoother(s);
            }
        }
        // Roll flat after touch-down, then stand.
        for fr in land..total {
            let x = (fr + 1 - land) as f32 / roll as f32;
            let mut t = to;
            t.pitch = params.strike_pitch * (1.0 - smoother(x));
            if let Some(slot) = per_frame.get_mut(fr) {
                slot[f] = t;
            }
            if let Some(slot) = u_track.get_mut(fr) {
                slot[f] = to_u;
            }
        }
        feet[f] = to;
        foot_u[f] = to_u;
    }
    // Pelvis progress: mean of the feet, smoothed twice with a box filter of a step's width.
    let raw: Vec<f32> = u_track.iter().map(|u| 0.5 * (u[0] + u[1])).collect();
    let smooth_u = box_smooth(&box_smooth(&raw, step), step / 2 + 1);
    // Sway: towards the standing foot while the other swings.
    let mut sway_raw = vec![0.0f32; total];
    for fr in 0..total {
        if let Some(f) = swinging[fr] {
            // Left foot swinging: shift right (negative along `left`).
            sway_raw[fr] = if f == 0 { -1.0 } else { 1.0 };
        }
    }
    let sway = box_smooth(&sway_raw, step / 2 + 1);
    let mut out = Vec::with_capacity(total);
    for fr in 0..total {
        let (p, h) = path.at(smooth_u[fr]);
        let bob = if swinging[fr].is_some() { 0.0 } else { -1.0 };
        out.push(GaitFrame {
            feet: per_frame[fr],
            pelvis_ground: p + left(h) * (params.sway * sway[fr]),
            heading: h,
            bob,
        });
    }
    // Smooth the bob.
    let bob: Vec<f32> = box_smooth(&out.iter().map(|g| g.bob).collect::<Vec<_>>(), step / 2 + 1);
    for (g, b) in out.iter_mut().zip(bob) {
        g.bob = b;
    }
    out
}

/// A centred moving average of width `w` (edges padded with the end values).
pub(crate) fn box_smooth(x: &[f32], w: usize) -> Vec<f32> {
    let n = x.len();
    if n == 0 || w <= 1 {
        return x.to_vec();
    }
    let half = w / 2;
    let get = |i: isize| -> f32 {
        let i = i.clamp(0, n as isize - 1) as usize;
        x[i]
    };
    (0..n as isize)
        .map(|i| {
            let mut s = 0.0;
            for k in -(half as isize)..=(half as isize) {
                s += get(i + k);
            }
            s / (2 * half + 1) as f32
        })
        .collect()
}
