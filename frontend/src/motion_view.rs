//! What the page shows about a synthesised motion besides the body: the box the camera frames,
//! the step under the playhead and the timeline readout.

use glam::Vec3;
use interdreamer_core::motion::{FPS, HumanMotion, ObjectSpec};

/// Half the width of the space a person takes around the pelvis, metres (arms and a stride).
const BODY_HALF_WIDTH: f32 = 0.6;
/// Height of the space a person takes above the ground, metres.
const BODY_HEIGHT: f32 = 1.9;

/// World-frame box holding the person over the whole motion and the object in every frame:
/// the pelvis track widened by a person's reach, and the object's bounding box corners at each
/// intended pose. `None` for an empty motion or non-finite poses.
pub fn motion_bounds(motion: &HumanMotion, object: &ObjectSpec) -> Option<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for pose in &motion.poses {
        let p = pose.root_translation;
        lo = lo.min(Vec3::new(p.x - BODY_HALF_WIDTH, 0.0, p.z - BODY_HALF_WIDTH));
        hi = hi.max(Vec3::new(
            p.x + BODY_HALF_WIDTH,
            BODY_HEIGHT.max(p.y + BODY_HEIGHT),
            p.z + BODY_HALF_WIDTH,
        ));
    }
    let (a, b) = (object.min_in_object, object.max_in_object);
    for world_from_object in &motion.intended_world_from_object {
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { a.x } else { b.x },
                if i & 2 == 0 { a.y } else { b.y },
                if i & 4 == 0 { a.z } else { b.z },
            );
            let p = world_from_object.transform_point(corner);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// The kind of the action step that `frame` belongs to (`"walk"`, `"sit_on"`, ...), if any.
pub fn step_at(motion: &HumanMotion, frame: usize) -> Option<&'static str> {
    motion
        .steps
        .iter()
        .find(|s| (s.start_frame..s.end_frame).contains(&frame))
        .map(|s| s.kind)
}

/// The step kinds in time order, comma separated (the page's `data-motion-steps`).
pub fn step_list(motion: &HumanMotion) -> String {
    motion
        .steps
        .iter()
        .map(|s| s.kind)
        .collect::<Vec<_>>()
        .join(",")
}

/// Each step's kind and frames, `kind:start-end` (end exclusive), comma separated (the page's
/// `data-motion-spans`, which lets tests pick moments inside a step).
pub fn span_list(motion: &HumanMotion) -> String {
    motion
        .steps
        .iter()
        .map(|s| format!("{}:{}-{}", s.kind, s.start_frame, s.end_frame))
        .collect::<Vec<_>>()
        .join(",")
}

/// The timeline readout: frame (1-based) of the total, time of the total, and the step.
pub fn readout(motion: &HumanMotion, frame: usize) -> String {
    let count = motion.frame_count();
    let fps = FPS as f32;
    let shown = if count == 0 {
        0
    } else {
        frame.min(count - 1) + 1
    };
    let mut text = format!(
        "frame {shown} / {count} · {:.2} s / {:.2} s",
        frame.min(count.saturating_sub(1)) as f32 / fps,
        motion.duration_s()
    );
    if let Some(kind) = step_at(motion, frame) {
        text.push_str(" · ");
        text.push_str(&kind.replace('_', " "));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use interdreamer_core::body::Pose;
    use interdreamer_core::geometry::RigidTransform;
    use interdreamer_core::motion::{MotionSource, StepSpan};
    use interdreamer_core::object::ObjectClass;

    fn walk_then_sit() -> HumanMotion {
        let poses: Vec<Pose> = (0..60)
            .map(|i| {
                let mut p = Pose::rest();
                p.root_translation = Vec3::new(0.0, 0.0, (i.min(40) as f32) * 0.05);
                p
            })
            .collect();
        let chair = RigidTransform::from_translation(Vec3::new(0.0, 0.0, 2.5));
        HumanMotion {
            steps: vec![
                StepSpan {
                    action_index: 0,
                    kind: "walk",
                    start_frame: 0,
                    end_frame: 40,
                },
                StepSpan {
                    action_index: 1,
                    kind: "sit_on",
                    start_frame: 40,
                    end_frame: 60,
                },
            ],
            contacts: Vec::new(),
            world_from_object_rest: chair,
            intended_world_from_object: vec![chair; poses.len()],
            poses,
            source: MotionSource::Builtin { seed: 1 },
        }
    }

    fn chair_spec() -> ObjectSpec {
        ObjectSpec::solid_box(
            ObjectClass::Sittable,
            Vec3::new(-0.25, 0.0, -0.25),
            Vec3::new(0.25, 0.9, 0.25),
            5.0,
        )
    }

    #[test]
    fn the_bounds_hold_the_whole_walk_and_the_chair() {
        let (lo, hi) = motion_bounds(&walk_then_sit(), &chair_spec()).unwrap();
        assert!((lo - Vec3::new(-0.6, 0.0, -0.6)).length() < 1e-5, "{lo}");
        // The walk ends at z = 2.0 (+0.6 reach); the chair's far side is at 2.75.
        assert!((hi - Vec3::new(0.6, 1.9, 2.75)).length() < 1e-5, "{hi}");
        let mut empty = walk_then_sit();
        empty.poses.clear();
        empty.intended_world_from_object.clear();
        assert_eq!(motion_bounds(&empty, &chair_spec()), None);
    }

    #[test]
    fn steps_and_readout_follow_the_frame() {
        let m = walk_then_sit();
        assert_eq!(step_list(&m), "walk,sit_on");
        assert_eq!(span_list(&m), "walk:0-40,sit_on:40-60");
        assert_eq!(step_at(&m, 0), Some("walk"));
        assert_eq!(step_at(&m, 39), Some("walk"));
        assert_eq!(step_at(&m, 40), Some("sit_on"));
        assert_eq!(step_at(&m, 60), None);
        assert_eq!(readout(&m, 45), "frame 46 / 60 · 1.50 s / 2.00 s · sit on");
        assert_eq!(readout(&m, 500), "frame 60 / 60 · 1.97 s / 2.00 s");
    }
}
