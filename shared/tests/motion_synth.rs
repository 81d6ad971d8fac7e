//! The built-in motion synthesiser: the evaluation suite at the issue's thresholds, determinism,
//! seed variation, step and contact bookkeeping, bad input, and metrics that do catch bad motion.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, Pose};
use interdreamer_core::metrics::eval::{evaluate_motion, motion_suite};
use interdreamer_core::metrics::{MAX_JOINT_TURN_RAD_PER_S, check_steps, motion_metrics};
use interdreamer_core::motion::{
    HumanMotion, MotionError, MotionSource, ObjectSpec, Rig, synthesize,
};
use interdreamer_core::object::{ObjectClass, by_id};
use interdreamer_core::plan::{Action, Axis, Direction, Hands, Plan, Side};

const ASSET: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn body() -> BodyModel {
    BodyModel::from_bytes(ASSET).expect("committed body asset decodes")
}

fn plan(object: &str, actions: Vec<Action>) -> Plan {
    Plan::scripted(object, actions)
}

fn spec(id: &str) -> ObjectSpec {
    ObjectSpec::from_category(by_id(id).expect("catalogue id"))
}

fn walk(distance: f32) -> Action {
    Action::Walk {
        direction: Direction::Forward,
        pace: None,
        distance_m: Some(distance),
        steps: None,
        duration_s: None,
    }
}

#[test]
fn suite_meets_the_issue_thresholds_for_several_seeds() {
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    let cases = motion_suite().expect("suite parses");
    assert!(cases.len() >= 40, "{} cases", cases.len());
    assert!(cases.iter().filter(|c| c.actions.len() > 1).count() >= 10);
    for seed in [1u64, 2] {
        let report = evaluate_motion(&rig, Some(&body), &cases, seed).expect("suite runs");
        for case in &report.cases {
            let m = &case.metrics;
            assert!(
                m.foot_skating_ratio <= 0.02,
                "seed {seed} {}: skating {}",
                case.name,
                m.foot_skating_ratio
            );
            assert_eq!(
                m.frames_foot_below_1cm, 0,
                "seed {seed} {}: foot below ground by {} m",
                case.name, m.max_foot_penetration_m
            );
            assert_eq!(
                m.joint_limit_violations, 0,
                "seed {seed} {}: worst {}°",
                case.name, m.worst_limit_excess_deg
            );
            assert_eq!(
                case.checks.len(),
                case.steps,
                "{}: one check per step",
                case.name
            );
            for check in &case.checks {
                assert!(
                    check.passed,
                    "seed {seed} {} / {}: {}",
                    case.name, check.kind, check.detail
                );
            }
        }
    }
}

#[test]
fn same_seed_same_motion_other_seed_other_motion() {
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    let p = plan(
        "boxsmall",
        vec![
            Action::Approach { duration_s: None },
            Action::PickUp {
                hands: interdreamer_core::plan::Hands::Both,
                duration_s: None,
            },
            walk(2.0),
        ],
    );
    let a = synthesize(&p, &rig, &spec("boxsmall"), 11).expect("synthesises");
    let b = synthesize(&p, &rig, &spec("boxsmall"), 11).expect("synthesises");
    assert_eq!(a, b, "same seed must give identical motion");
    assert_eq!(a.source, MotionSource::Builtin { seed: 11 });
    let c = synthesize(&p, &rig, &spec("boxsmall"), 12).expect("synthesises");
    // Visibly different: timing (frame count) or joint paths differ by centimetres.
    let n = a.poses.len().min(c.poses.len());
    let mut max_diff = 0.0f32;
    for f in 0..n {
        let ja = rig.skeleton.forward_kinematics(&a.poses[f]);
        let jc = rig.skeleton.forward_kinematics(&c.poses[f]);
        for j in 0..24 {
            max_diff = max_diff.max((ja.world_positions[j] - jc.world_positions[j]).length());
        }
    }
    assert!(
        max_diff > 0.05,
        "seeds 11 and 12 gave near-identical motion: joint paths differ by only {max_diff} m"
    );
}

#[test]
fn steps_tile_the_motion_and_contacts_and_object_path_fit_it() {
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    for case in motion_suite().expect("suite") {
        let m = synthesize(&case.plan(), &rig, &spec(&case.object), 3).expect("synthesises");
        assert_eq!(m.steps.len(), case.actions.len(), "{}", case.name);
        let mut next = 0;
        for (i, s) in m.steps.iter().enumerate() {
            assert_eq!(s.action_index, i);
            assert_eq!(s.kind, case.actions[i].kind());
            assert_eq!(s.start_frame, next, "{}: steps are contiguous", case.name);
            assert!(
                s.end_frame > s.start_frame,
                "{}: step {} is empty",
                case.name,
                s.kind
            );
            next = s.end_frame;
        }
        assert!(m.frame_count() >= next);
        assert_eq!(m.intended_world_from_object.len(), m.frame_count());
        for c in &m.contacts {
            assert!(
                c.start_frame < c.end_frame && c.end_frame <= m.frame_count(),
                "{}: {c:?}",
                case.name
            );
            assert!(!c.parts.is_empty());
        }
        // Before the first contact the object rests where the motion says (a caught object is
        // thrown in from its rest pose instead).
        let first = m
            .contacts
            .iter()
            .map(|c| c.start_frame)
            .min()
            .unwrap_or(m.frame_count());
        let thrown_in = matches!(case.actions.first(), Some(Action::Catch { .. }));
        let resting = if thrown_in {
            0
        } else {
            first.min(m.frame_count())
        };
        for f in 0..resting {
            assert_eq!(
                m.intended_world_from_object[f], m.world_from_object_rest,
                "{} frame {f}",
                case.name
            );
        }
        let lowest = {
            let s = spec(&case.object);
            m.world_from_object_rest
                .transform_point(Vec3::new(0.0, s.min_in_object.y, 0.0))
                .y
        };
        assert!(
            lowest > -0.01,
            "{}: the object rests below the floor",
            case.name
        );
    }
}

#[test]
fn sitting_puts_the_pelvis_on_the_seat_and_the_contact_on_the_pelvis() {
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    let p = plan("stool", vec![walk(1.5), Action::SitOn { duration_s: None }]);
    let m = synthesize(&p, &rig, &spec("stool"), 5).expect("synthesises");
    let last = rig
        .skeleton
        .forward_kinematics(m.poses.last().expect("frames"));
    let seat = 0.46; // the stool's height
    let pelvis = last.world_positions[0].y;
    assert!(pelvis > seat && pelvis < seat + 0.2, "pelvis at {pelvis}");
    let sit = m
        .contacts
        .iter()
        .find(|c| c.parts == vec![interdreamer_core::body::BodyPart::Pelvis])
        .expect("pelvis contact");
    assert!(sit.start_frame >= m.steps[1].start_frame);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    let empty = plan("boxsmall", Vec::new());
    assert!(matches!(
        synthesize(&empty, &rig, &spec("boxsmall"), 1),
        Err(MotionError::Plan(_))
    ));
    let bad = plan("boxsmall", vec![walk(f32::NAN)]);
    assert!(matches!(
        synthesize(&bad, &rig, &spec("boxsmall"), 1),
        Err(MotionError::Plan(_))
    ));
    let mut huge = spec("boxsmall");
    huge.max_in_object = Vec3::splat(f32::INFINITY);
    assert!(synthesize(&plan("boxsmall", vec![walk(1.0)]), &rig, &huge, 1).is_err());
    let too_long = plan(
        "boxsmall",
        (0..64)
            .map(|_| Action::Idle { duration_s: 300.0 })
            .collect(),
    );
    assert!(matches!(
        synthesize(&too_long, &rig, &spec("boxsmall"), 1),
        Err(MotionError::Plan(_) | MotionError::TooLong { .. })
    ));
    // A custom object with an odd class and shape still synthesises.
    let odd = ObjectSpec::solid_box(
        ObjectClass::Wearable,
        Vec3::new(-0.05, 0.0, -0.3),
        Vec3::new(0.05, 0.02, 0.3),
        0.1,
    );
    let p = plan(
        "boxsmall",
        vec![
            Action::Wear { duration_s: None },
            walk(1.0),
            Action::TakeOff { duration_s: None },
        ],
    );
    assert!(synthesize(&p, &rig, &odd, 1).is_ok());
    // A skeleton that is not a T-pose human is refused.
    let mut sk = body.skeleton.clone();
    sk.rest_joints[15].y = -1.0;
    assert!(Rig::new(&sk).is_err());
}

/// A motion whose feet slide: the whole rest body translated 4 cm a frame along the floor.
fn sliding(frames: usize, step: f32, height: f32) -> HumanMotion {
    let poses = (0..frames)
        .map(|f| Pose {
            local_rotations: [Quat::IDENTITY; 24],
            root_translation: Vec3::new(0.0, height, step * f as f32),
        })
        .collect::<Vec<_>>();
    HumanMotion {
        intended_world_from_object: vec![Default::default(); frames],
        poses,
        steps: Vec::new(),
        contacts: Vec::new(),
        world_from_object_rest: Default::default(),
        source: MotionSource::HumanMl3d,
    }
}

#[test]
fn metrics_catch_skating_sinking_limits_and_failed_steps() {
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    let m = motion_metrics(&rig, Some(&body), &sliding(30, 0.04, 0.0));
    assert!(m.foot_skating_ratio > 0.99, "{m:?}");
    let m = motion_metrics(&rig, Some(&body), &sliding(30, 0.0, 0.0));
    assert_eq!(m.foot_skating_ratio, 0.0);
    assert_eq!(m.frames_foot_below_1cm, 0);
    let m = motion_metrics(&rig, Some(&body), &sliding(10, 0.0, -0.03));
    assert_eq!(m.frames_foot_below_1cm, 10);
    assert!((m.max_foot_penetration_m - 0.03).abs() < 0.005, "{m:?}");
    // A knee bent backwards (hyperextension) and an elbow past its range.
    let mut motion = sliding(3, 0.0, 0.0);
    motion.poses[1].local_rotations[4] = Quat::from_rotation_x(-0.6);
    motion.poses[2].local_rotations[18] = Quat::from_rotation_y(-3.0);
    let m = motion_metrics(&rig, None, &motion);
    assert_eq!(m.joint_limit_violations, 2, "{m:?}");
    // Standing still does not walk 2 m, and a sliding body is not sitting.
    let still = sliding(60, 0.0, 0.0);
    let mut still = still;
    still.steps = vec![interdreamer_core::motion::StepSpan {
        action_index: 0,
        kind: "walk",
        start_frame: 0,
        end_frame: 60,
    }];
    let checks = check_steps(
        &rig,
        &plan("boxsmall", vec![walk(2.0)]),
        &spec("boxsmall"),
        &still,
    );
    assert!(!checks[0].passed, "{checks:?}");
    let checks = check_steps(
        &rig,
        &plan("stool", vec![Action::SitOn { duration_s: None }]),
        &spec("stool"),
        &{
            let mut s = still.clone();
            s.steps[0].kind = "sit_on";
            s
        },
    );
    assert!(!checks[0].passed, "{checks:?}");
}

/// Planner and synthesiser together: every prompt of the planner development set and of the
/// extra planner prompts plans, then synthesises motion that meets the same thresholds and step checks as the scripted suite.
#[test]
fn every_planner_prompt_becomes_clean_motion() {
    let dev = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/eval/planner_dev.jsonl"
    );
    let extra = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/planner_extra.jsonl"
    );
    let text = std::fs::read_to_string(dev)
        .expect("the planner development set beside the project")
        + &std::fs::read_to_string(extra).expect("the extra planner prompts");
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    let mut prompts = 0;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let value: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        let prompt = value["text"].as_str().expect("a text field");
        let plan = interdreamer_core::plan::plan_builtin(prompt).expect("plans");
        let object = spec(plan.object_id());
        let motion = synthesize(&plan, &rig, &object, 1).expect("synthesises");
        let m = motion_metrics(&rig, Some(&body), &motion);
        assert!(
            m.foot_skating_ratio <= 0.02,
            "{prompt}: skating {}",
            m.foot_skating_ratio
        );
        assert_eq!(m.frames_foot_below_1cm, 0, "{prompt}");
        assert_eq!(m.joint_limit_violations, 0, "{prompt}");
        for check in check_steps(&rig, &plan, &object, &motion) {
            assert!(check.passed, "{prompt} / {}: {}", check.kind, check.detail);
        }
        prompts += 1;
    }
    assert!(prompts >= 160, "{prompts} prompts");
}

/// Turning a held object further than the wrist can twist used to snap the wrist through half a
/// turn in one frame (the clamp jumped from +90° to -90° of twist), and the simulated object flew
/// off with it at 30 m/s. The wrist now stays on the side it came from.
#[test]
fn wrists_never_snap_when_a_held_object_turns_past_their_twist_limit() {
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    let pick = |hands| Action::PickUp {
        hands,
        duration_s: None,
    };
    let mut cases = Vec::new();
    for (object, axis, angle) in [
        ("smallbox", Axis::Sideways, 120.0),
        ("suitcase", Axis::Forward, 135.0),
        ("boxlarge", Axis::Vertical, 165.0),
        ("basketball", Axis::Sideways, 165.0),
    ] {
        for clockwise in [true, false] {
            cases.push(plan(
                object,
                vec![
                    pick(Hands::Both),
                    Action::Rotate {
                        axis,
                        angle_deg: angle,
                        clockwise,
                        duration_s: None,
                    },
                    Action::PutDown { duration_s: None },
                ],
            ));
        }
    }
    for (from, to) in [(Side::Left, Side::Right), (Side::Right, Side::Left)] {
        cases.push(plan(
            "mop",
            vec![
                pick(if from == Side::Left {
                    Hands::Left
                } else {
                    Hands::Right
                }),
                Action::HandOver {
                    from,
                    to,
                    duration_s: None,
                },
                Action::PutDown { duration_s: None },
            ],
        ));
    }
    let mut worst = 0.0f32;
    for p in &cases {
        for seed in 0..6u64 {
            let motion = synthesize(p, &rig, &spec(p.object_id()), seed).expect("synthesises");
            let m = motion_metrics(&rig, Some(&body), &motion);
            assert!(
                m.max_joint_turn_rad_per_s <= MAX_JOINT_TURN_RAD_PER_S,
                "{:?} seed {seed}: joint {:?} turns at {} rad/s",
                p.actions,
                m.fastest_turn_at,
                m.max_joint_turn_rad_per_s
            );
            assert_eq!(m.joint_limit_violations, 0, "{:?} seed {seed}", p.actions);
            worst = worst.max(m.max_joint_turn_rad_per_s);
        }
    }
    assert!(
        worst > 0.5,
        "the held object never made the arms move: {worst}"
    );
}

/// Smallest distance from the posed contact mesh to the object's box over the motion (every
/// third frame), metres.
fn clearance_to_object_box(body: &BodyModel, motion: &HumanMotion, object: &ObjectSpec) -> f32 {
    let mut skinned = vec![Vec3::ZERO; body.contact.vertex_count()];
    let mut nearest = f32::INFINITY;
    for (pose, world_from_object) in motion
        .poses
        .iter()
        .zip(&motion.intended_world_from_object)
        .step_by(3)
    {
        let joints = body.forward_kinematics(pose);
        body.contact
            .skin_positions_into(&joints, &mut skinned)
            .expect("skinning");
        let object_from_world = world_from_object.inverse();
        for &v in &skinned {
            let p = object_from_world.transform_point(v);
            let outside = (object.min_in_object - p)
                .max(p - object.max_in_object)
                .max(Vec3::ZERO);
            nearest = nearest.min(outside.length());
        }
    }
    nearest
}

#[test]
fn walking_past_an_object_in_any_direction_keeps_clear_of_it() {
    // "A person walks 2.5 m backward past the box without touching it": the script never
    // touches the object, so the synthesiser places it, and it must not be in the way.
    let body = body();
    let rig = Rig::for_body(&body).expect("rig");
    for id in ["boxlarge", "largetable", "whitechair", "yogamat"] {
        let object = spec(id);
        for direction in [
            Direction::Forward,
            Direction::Backward,
            Direction::Left,
            Direction::Right,
        ] {
            for distance in [1.5f32, 2.5, 3.5] {
                let p = plan(
                    id,
                    vec![Action::Walk {
                        direction,
                        pace: None,
                        distance_m: Some(distance),
                        steps: None,
                        duration_s: None,
                    }],
                );
                let motion = synthesize(&p, &rig, &object, 3).expect("walk synthesises");
                assert!(motion.contacts.is_empty(), "{id}: no contact intervals");
                let first = motion.intended_world_from_object[0];
                assert!(
                    motion
                        .intended_world_from_object
                        .iter()
                        .all(|w| *w == first),
                    "{id}: an untouched object stays put"
                );
                let gap = clearance_to_object_box(&body, &motion, &object);
                assert!(
                    gap > 0.1,
                    "{id} {direction:?} {distance} m: the body passes {gap:.3} m from the object"
                );
                // Still near enough to be walked past, not parked far away.
                let last = motion.poses.last().expect("frames");
                let pelvis_end = body.forward_kinematics(last).world_positions[0];
                let at = first.translation;
                let d = Vec3::new(pelvis_end.x - at.x, 0.0, pelvis_end.z - at.z).length();
                assert!(d < 3.5, "{id} {direction:?}: object {d:.2} m from the end");
            }
        }
    }
}

/// The footprint an object stands on comes from its mesh: a table's feet stand inside its top's
/// outline, a recycling bin's base is narrower than its rim, and a box stands on its whole
/// bottom. Pushes decide from it whether a press would tip the object.
#[test]
fn object_specs_measure_the_footprint_the_object_stands_on() {
    use interdreamer_core::object::ObjectModel;
    let model = |id: &str| {
        let path = format!(
            "{}/../static/assets/objects/{id}.idob",
            env!("CARGO_MANIFEST_DIR")
        );
        let bytes = std::fs::read(&path).expect("committed object asset");
        ObjectModel::builtin(id, &bytes).expect("decodes")
    };
    for (id, narrower) in [
        ("tablesmall", true),
        ("trashcan", true),
        ("boxlarge", false),
    ] {
        let spec = ObjectSpec::from_model(&model(id));
        let half = 0.5 * spec.size();
        let support = spec.support_half_extent;
        assert!(
            support.x > 0.05 && support.y > 0.05,
            "{id}: footprint {support}"
        );
        assert!(
            support.x <= half.x + 1e-4 && support.y <= half.z + 1e-4,
            "{id}: footprint {support} outside the box {half}"
        );
        let inset = (half.x - support.x).max(half.z - support.y);
        assert_eq!(
            inset > 0.02,
            narrower,
            "{id}: footprint {support}, box {half}"
        );
    }
    // The catalogue's nominal boxes stand on their whole bottom.
    let nominal = spec("tablesmall");
    let half = 0.5 * nominal.size();
    assert_eq!(nominal.support_half_extent, glam::Vec2::new(half.x, half.z));
}
