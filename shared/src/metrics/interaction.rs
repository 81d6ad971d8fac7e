//! Interaction quality of a generated sequence:
//! - **hold contact distance**: in every frame of an intended hold, for each holding part the
//!   distance from its nearest contact-mesh vertex to the object's surface (0 when touching or
//!   inside); the frame's value is the largest over the parts (both hands must touch);
//! - **Pene.** (InterDiff's definition, as in the world-model evaluation): the percentage of
//!   object surface samples inside the posed body, averaged over all frames;
//! - **object-floor penetration**: the deepest object mesh vertex below the floor (y = 0);
//! - **floating**: frames in which the object touches neither the body (no contact-mesh vertex
//!   within [`SUPPORT_RADIUS_M`]) nor the floor (lowest vertex above [`SUPPORT_RADIUS_M`]) and is
//!   not falling (vertical acceleration above −g/2, over it and its two neighbouring frames, all
//!   free of both: at a release or a landing the difference takes in the hand's or floor's push);
//! - per sequence, the worst of them: the worst [`HOLD_WINDOW_FRAMES`]-frame window of hold
//!   contact distance, the worst frame's Pene., the deepest contact-mesh vertex inside the object
//!   (an object through the head shows here) and how far a holding part's grip slides over the
//!   object during a hold (the part's centre in the object's frame, from where the hold began).

use glam::Vec3;

use crate::body::{BodyError, BodyModel, BodyPart, BodySdf, Pose};
use crate::contact::{ContactLabeller, touches};
use crate::geometry::RigidTransform;
use crate::motion::{ContactInterval, ContactKind, FPS};
use crate::object::ObjectModel;
use crate::world::eval::penetration_pct;

/// Contact with the body or the floor counts within this distance (metres).
pub const SUPPORT_RADIUS_M: f32 = 0.02;
/// Gravity (m/s²).
const GRAVITY: f32 = 9.81;
/// Frames of the window over which the worst hold contact distance is averaged (a third of a
/// second: long enough that a one-frame graze does not count, short enough to catch a slip).
pub const HOLD_WINDOW_FRAMES: usize = 10;

/// Interaction metrics of one sequence.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct InteractionMetrics {
    /// Per hold frame, the hold contact distance (metres), in frame order.
    pub hold_gaps_m: Vec<f32>,
    /// Median and 95th percentile of `hold_gaps_m` (0 without holds).
    pub hold_gap_median_m: f32,
    pub hold_gap_p95_m: f32,
    /// Pene.: mean percentage of object samples inside the body.
    pub penetration_pct: f32,
    /// Deepest object vertex below the floor (metres, 0 if none).
    pub max_floor_penetration_m: f32,
    /// Frames in which the object floats, and their share of all frames (percent).
    pub floating_frames: usize,
    pub floating_pct: f32,
    /// The frame of each entry of `hold_gaps_m`.
    #[serde(skip)]
    pub hold_gap_frames: Vec<usize>,
    /// The worst mean hold contact distance over [`HOLD_WINDOW_FRAMES`] consecutive hold frames
    /// (over a shorter run of hold frames, its mean), metres.
    pub worst_hold_window_m: f32,
    /// The largest Pene. of a single frame (percent).
    pub worst_frame_penetration_pct: f32,
    /// How deep the deepest contact-mesh vertex is inside the object (metres, 0 if none).
    pub max_body_in_object_m: f32,
    /// Where that vertex is: its SMPL part ([`crate::body::JOINT_NAMES`] index) and frame.
    pub body_in_object_part: Option<usize>,
    pub body_in_object_frame: Option<usize>,
    /// How far a holding part's centre moved over the object's surface during a hold, the
    /// largest over the holds and their parts (metres, in the object's frame).
    pub max_grip_slide_m: f32,
}

/// The worst mean of `window` consecutive values of `gaps` whose `frames` follow each other
/// (a run shorter than `window` counts with its own mean); 0 for none.
pub fn worst_window_mean(gaps: &[f32], frames: &[usize], window: usize) -> f32 {
    let window = window.max(1);
    let mut worst: f32 = 0.0;
    let mut run_start = 0;
    for i in 0..=gaps.len().min(frames.len()) {
        let run_ends =
            i == gaps.len().min(frames.len()) || (i > run_start && frames[i] != frames[i - 1] + 1);
        if !run_ends {
            continue;
        }
        let run = &gaps[run_start..i];
        if !run.is_empty() {
            let width = window.min(run.len());
            for w in run.windows(width) {
                worst = worst.max(w.iter().sum::<f32>() / width as f32);
            }
        }
        run_start = i;
    }
    worst
}

/// The `q`-quantile (0..=1) of `values` by nearest rank; 0 for none.
pub fn quantile(values: &[f32], q: f32) -> f32 {
    let mut sorted: Vec<f32> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if sorted.is_empty() {
        return 0.0;
    }
    sorted.sort_by(f32::total_cmp);
    let rank = (q.clamp(0.0, 1.0) * (sorted.len() - 1) as f32).round() as usize;
    sorted[rank.min(sorted.len() - 1)]
}

/// Computes the metrics of `poses` and `world_from_object` (one per frame), with the motion's
/// contact intervals saying where holds are intended.
pub fn interaction_metrics(
    body: &BodyModel,
    object: &ObjectModel,
    poses: &[Pose],
    world_from_object: &[RigidTransform],
    intervals: &[ContactInterval],
) -> Result<InteractionMetrics, BodyError> {
    let frames = poses.len().min(world_from_object.len());
    let part_vertices: Vec<(BodyPart, Vec<u32>)> = BodyPart::ALL
        .iter()
        .map(|&p| (p, body.contact.coarse_part_vertices(p)))
        .collect();
    let part_labels = body.contact.part_labels();
    let samples = object.sample_points();
    let hull = object.mesh.positions();
    let aabb = object.mesh.aabb();
    let radius = aabb.size().length() * 0.5;
    let mut skinned = vec![Vec3::ZERO; body.contact.vertex_count()];
    let mut metrics = InteractionMetrics::default();
    let mut penetration_sum = 0.0;
    let mut heights = Vec::with_capacity(frames);
    let mut touched = Vec::with_capacity(frames);
    // Where each holding part's centre sat on the object (object frame) when its hold began,
    // keyed by (interval, part).
    let mut grip_origin: Vec<((usize, BodyPart), Vec3)> = Vec::new();
    // The posed body's SDF, built at the first frame that needs it and re-posed after.
    let mut body_sdf: Option<BodySdf> = None;
    for f in 0..frames {
        let joints = body.forward_kinematics(&poses[f]);
        body.contact.skin_positions_into(&joints, &mut skinned)?;
        let pose = world_from_object[f];
        let object_from_world = pose.inverse();
        let centre = pose.transform_point(aabb.center());
        // Far from the object, the distance to its bounding sphere (a lower bound that stays
        // finite, so that a hand that lost the object counts in every quantile).
        let distance = |v: usize| -> f32 {
            skinned
                .get(v)
                .map(|p| {
                    let from_centre = p.distance(centre);
                    if from_centre > radius + 0.5 {
                        from_centre - radius
                    } else {
                        object.signed_distance(object_from_world.transform_point(*p))
                    }
                })
                .unwrap_or(f32::INFINITY)
        };
        // A lower bound on `distance`: far away the same bound, near the distance to the
        // object's bounding box less a margin for rounding.
        let distance_at_least = |v: usize| -> f32 {
            skinned.get(v).map_or(f32::INFINITY, |p| {
                let from_centre = p.distance(centre);
                if from_centre > radius + 0.5 {
                    return from_centre - radius;
                }
                let q = object_from_world.transform_point(*p);
                (aabb.min - q).max(q - aabb.max).max(Vec3::ZERO).length() - 1e-4
            })
        };
        // Hold contact distance.
        let holding: Vec<BodyPart> = intervals
            .iter()
            .filter(|c| c.kind == ContactKind::Hold && c.start_frame <= f && f < c.end_frame)
            .flat_map(|c| c.parts.iter().copied())
            .collect();
        if !holding.is_empty() {
            let mut gap: f32 = 0.0;
            for part in &holding {
                if let Some((_, vertices)) = part_vertices.iter().find(|(p, _)| p == part) {
                    let mut nearest = f32::INFINITY;
                    for &v in vertices {
                        if distance_at_least(v as usize) < nearest {
                            nearest = nearest.min(distance(v as usize).max(0.0));
                        }
                    }
                    gap = gap.max(nearest);
                }
            }
            metrics.hold_gaps_m.push(gap);
            metrics.hold_gap_frames.push(f);
        }
        // Grip slide: each holding part's centre, in the object's frame.
        for (k, interval) in intervals.iter().enumerate() {
            if interval.kind != ContactKind::Hold
                || f < interval.start_frame
                || f >= interval.end_frame
            {
                continue;
            }
            for &part in &interval.parts {
                let Some((_, vertices)) = part_vertices.iter().find(|(p, _)| *p == part) else {
                    continue;
                };
                let (sum, count) = vertices
                    .iter()
                    .filter_map(|&v| skinned.get(v as usize))
                    .fold((Vec3::ZERO, 0usize), |(sum, n), p| (sum + *p, n + 1));
                if count == 0 {
                    continue;
                }
                let centre_in_world = sum / count as f32;
                let centre_in_object = object_from_world.transform_point(centre_in_world);
                match grip_origin.iter().find(|(key, _)| *key == (k, part)) {
                    Some((_, origin)) => {
                        metrics.max_grip_slide_m = metrics
                            .max_grip_slide_m
                            .max(origin.distance(centre_in_object));
                    }
                    None => grip_origin.push(((k, part), centre_in_object)),
                }
            }
        }
        // The deepest body vertex inside the object (only those inside its bounding box can be).
        for (v, p) in skinned.iter().enumerate() {
            let q = object_from_world.transform_point(*p);
            if q.cmplt(aabb.min).any() || q.cmpgt(aabb.max).any() {
                continue;
            }
            let d = object.signed_distance(q);
            if d < 0.0 && -d > metrics.max_body_in_object_m {
                metrics.max_body_in_object_m = -d;
                metrics.body_in_object_part = part_labels.get(v).map(|&l| usize::from(l));
                metrics.body_in_object_frame = Some(f);
            }
        }
        // Pene.: only where the object is within reach of the body.
        let near_body = skinned
            .iter()
            .any(|p| p.distance_squared(centre) < (radius + 0.05) * (radius + 0.05));
        // A sample outside the posed body's bounding box cannot be inside the body, so the
        // body's SDF (a BVH build per frame) is only built when some sample is in the box.
        let in_body_box = || {
            let (lo, hi) = skinned.iter().fold(
                (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |(lo, hi), p| (lo.min(*p), hi.max(*p)),
            );
            samples.iter().any(|s| {
                let p = pose.transform_point(*s);
                p.cmpge(lo).all() && p.cmple(hi).all()
            })
        };
        if near_body && in_body_box() {
            let sdf = match body_sdf.as_mut() {
                Some(sdf) => {
                    sdf.update(&skinned)?;
                    sdf
                }
                None => body_sdf.insert(BodySdf::new(skinned.clone(), body.contact.indices())?),
            };
            let pct = penetration_pct(sdf, &pose, &samples);
            penetration_sum += pct;
            metrics.worst_frame_penetration_pct = metrics.worst_frame_penetration_pct.max(pct);
        }
        let lowest = hull
            .iter()
            .map(|p| pose.transform_point(*p).y)
            .fold(f32::INFINITY, f32::min);
        if lowest.is_finite() {
            metrics.max_floor_penetration_m = metrics.max_floor_penetration_m.max(-lowest);
        }
        heights.push((lowest, pose.translation.y));
        touched.push(
            near_body
                && (0..skinned.len()).any(|v| {
                    distance_at_least(v) <= SUPPORT_RADIUS_M
                        && touches(distance(v), SUPPORT_RADIUS_M)
                }),
        );
    }
    if frames > 0 {
        metrics.penetration_pct = penetration_sum / frames as f32;
    }
    let dt2 = 1.0 / (FPS * FPS) as f32;
    // Free: touching neither the body nor the floor. A free frame floats when it does not fall,
    // judged over it and its free neighbours only: at a release, a landing or the sequence's
    // ends the second difference takes in the hand's or the floor's push (a tossed box "floated"
    // in the frame before it landed, at +107 m/s²).
    let free = |f: usize| !touched[f] && heights[f].0 > SUPPORT_RADIUS_M;
    for f in 1..frames.saturating_sub(1) {
        if !(free(f - 1) && free(f) && free(f + 1)) {
            continue;
        }
        let y = |k: usize| heights[k].1;
        let accel = (y(f + 1) - 2.0 * y(f) + y(f - 1)) / dt2;
        if accel > -0.5 * GRAVITY {
            metrics.floating_frames += 1;
        }
    }
    if frames > 0 {
        metrics.floating_pct = 100.0 * metrics.floating_frames as f32 / frames as f32;
    }
    metrics.hold_gap_median_m = quantile(&metrics.hold_gaps_m, 0.5);
    metrics.hold_gap_p95_m = quantile(&metrics.hold_gaps_m, 0.95);
    metrics.worst_hold_window_m = worst_window_mean(
        &metrics.hold_gaps_m,
        &metrics.hold_gap_frames,
        HOLD_WINDOW_FRAMES,
    );
    Ok(metrics)
}

/// CMD's contact radius (the paper's 0.03 m).
pub const CMD_CONTACT_M: f32 = 0.03;

/// The contact map of a sequence as CMD sees it: per SMPL part (24, [`crate::body::JOINT_COUNT`]
/// order), the fraction of frames in which some contact-mesh vertex of the part is within
/// [`CMD_CONTACT_M`] of the object's surface or inside it.
pub fn part_contact_fractions(
    body: &BodyModel,
    object: &ObjectModel,
    poses: &[Pose],
    world_from_object: &[RigidTransform],
) -> Result<[f32; crate::body::JOINT_COUNT], BodyError> {
    let frames = poses.len().min(world_from_object.len());
    let labels = body.contact.part_labels();
    let mut labeller = ContactLabeller::with_radius(body, object, CMD_CONTACT_M);
    let mut counts = [0usize; crate::body::JOINT_COUNT];
    for f in 0..frames {
        labeller.skin(&poses[f])?;
        let object_from_world = world_from_object[f].inverse();
        let mut touching = [false; crate::body::JOINT_COUNT];
        for (p, &label) in labeller.skinned().iter().zip(labels) {
            let part = usize::from(label);
            if part >= touching.len() || touching[part] {
                continue;
            }
            if labeller.point_touches(*p, &object_from_world) {
                touching[part] = true;
            }
        }
        for (c, t) in counts.iter_mut().zip(touching) {
            *c += usize::from(t);
        }
    }
    let mut out = [0.0; crate::body::JOINT_COUNT];
    if frames > 0 {
        for (o, c) in out.iter_mut().zip(counts) {
            *o = c as f32 / frames as f32;
        }
    }
    Ok(out)
}

/// CMD: the mean over the 24 parts of the difference of their contact fractions.
pub fn contact_map_distance(
    a: &[f32; crate::body::JOINT_COUNT],
    b: &[f32; crate::body::JOINT_COUNT],
) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32
}

/// The physics-simulated reference of one prompt for CMD (`interdreamer-train
/// interaction-reference` writes one JSON line per prompt; `interdreamer eval interaction` reads
/// them).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactReference {
    pub text: String,
    pub seed: u64,
    pub object: String,
    /// [`crate::motion::HumanMotion::fingerprint`] of the synthesised motion the reference
    /// simulated: a reference is only compared with a generation of the same motion.
    pub motion_fingerprint: String,
    /// Where the object's pose at first contact came from (the sequence's
    /// `generator.initial_object_pose`), so that both start from the same state.
    pub initial_object_pose: String,
    pub frames: usize,
    /// [`part_contact_fractions`] of the simulated sequence.
    pub part_contact: Vec<f32>,
}

/// Errors of a prompt list.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PromptListError {
    #[error("line {line}: {message}")]
    Line { line: usize, message: String },
    #[error("no prompts")]
    Empty,
}

/// A prompt list: JSON lines with a `text` field (the planner development set), or plain text,
/// one prompt a line; blank lines are skipped.
pub fn parse_prompt_list(data: &str) -> Result<Vec<String>, PromptListError> {
    let mut prompts = Vec::new();
    for (i, line) in data.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('{') {
            let value: serde_json::Value =
                serde_json::from_str(line).map_err(|e| PromptListError::Line {
                    line: i + 1,
                    message: format!("not JSON: {e}"),
                })?;
            let text = value.get("text").and_then(|t| t.as_str()).ok_or_else(|| {
                PromptListError::Line {
                    line: i + 1,
                    message: "no `text` field".into(),
                }
            })?;
            prompts.push(text.to_string());
        } else {
            prompts.push(line.to_string());
        }
    }
    if prompts.is_empty() {
        return Err(PromptListError::Empty);
    }
    Ok(prompts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_worst_window_is_taken_within_runs_of_consecutive_hold_frames() {
        // Two holds: frames 0..12 clean but for one 30 mm graze, frames 20..25 slipping.
        let mut gaps = vec![0.0; 12];
        gaps[5] = 0.03;
        let mut frames: Vec<usize> = (0..12).collect();
        gaps.extend([0.01, 0.02, 0.03, 0.04, 0.05]);
        frames.extend(20..25);
        let worst = worst_window_mean(&gaps, &frames, 10);
        // The short run counts with its own mean (30 mm); the graze averages to 3 mm.
        assert!((worst - 0.03).abs() < 1e-6, "{worst}");
        // Windows do not bridge the gap between the runs: joined, 10 frames would mix both.
        let joined: Vec<usize> = (0..17).collect();
        let bridged = worst_window_mean(&gaps, &joined, 10);
        assert!(bridged < worst, "{bridged}");
        assert_eq!(worst_window_mean(&[], &[], 10), 0.0);
    }
}
