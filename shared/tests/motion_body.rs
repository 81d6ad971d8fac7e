//! Movements of the body alone: every movement is synthesised and passes its own check (the
//! check fails on motion that does not do it), joins the steps around it, gets up from the floor,
//! and walking paces change the speed.

use interdreamer_core::body::BodyModel;
use interdreamer_core::metrics::{MAX_JOINT_TURN_RAD_PER_S, check_steps, motion_metrics};
use interdreamer_core::motion::{HumanMotion, ObjectSpec, Rig, synthesize};
use interdreamer_core::plan::{Action, Direction, Movement, Pace, Plan, Side, plan_builtin};

const ASSET: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn rig() -> Rig {
    let body = BodyModel::from_bytes(ASSET).expect("body asset");
    Rig::for_body(&body).expect("rig")
}

fn body_plan(actions: Vec<Action>) -> Plan {
    Plan {
        object: None,
        ..Plan::scripted("boxsmall", actions)
    }
}

fn movement(movement: Movement) -> Action {
    Action::Move {
        movement,
        side: None,
        direction: None,
        count: None,
        duration_s: None,
    }
}

fn motion(rig: &Rig, plan: &Plan, seed: u64) -> HumanMotion {
    synthesize(plan, rig, &ObjectSpec::body_only(), seed).expect("synthesises")
}

/// The feet stay at most 2 cm under the floor and no joint turns faster than a pop.
fn on_the_floor_without_pops(rig: &Rig, motion: &HumanMotion, m: Movement) {
    let metrics = motion_metrics(rig, None, motion);
    assert!(
        metrics.max_foot_penetration_m <= 0.02,
        "{m:?}: a foot {:.3} m under the floor",
        metrics.max_foot_penetration_m
    );
    assert!(
        metrics.max_joint_turn_rad_per_s < MAX_JOINT_TURN_RAD_PER_S,
        "{m:?}: a joint turns at {:.1} rad/s (a pop)",
        metrics.max_joint_turn_rad_per_s
    );
}

#[test]
fn every_movement_does_what_it_says_and_stays_on_the_floor() {
    let rig = rig();
    for m in Movement::ALL {
        for seed in [1, 7] {
            let plan = body_plan(vec![movement(m)]);
            let motion = motion(&rig, &plan, seed);
            assert!(motion.frame_count() > 10, "{m:?}");
            let checks = check_steps(&rig, &plan, &ObjectSpec::body_only(), &motion);
            assert_eq!(checks.len(), 1, "{m:?}");
            assert!(checks[0].passed, "{m:?} seed {seed}: {}", checks[0].detail);
            on_the_floor_without_pops(&rig, &motion, m);
        }
    }
}

#[test]
fn a_movement_that_is_not_done_fails_its_check() {
    let rig = rig();
    // Standing still is checked as each movement: none passes.
    let still = body_plan(vec![Action::Idle { duration_s: 2.0 }]);
    let idle = motion(&rig, &still, 1);
    for m in Movement::ALL {
        let claimed = body_plan(vec![movement(m)]);
        let checks = check_steps(&rig, &claimed, &ObjectSpec::body_only(), &idle);
        assert!(
            checks.iter().all(|c| !c.passed),
            "{m:?} passes on standing still: {checks:?}"
        );
    }
}

#[test]
fn sides_and_directions_are_followed() {
    let rig = rig();
    let wave = |side| {
        body_plan(vec![Action::Move {
            movement: Movement::Wave,
            side: Some(side),
            direction: None,
            count: Some(2),
            duration_s: None,
        }])
    };
    for side in [Side::Left, Side::Right] {
        let plan = wave(side);
        let m = motion(&rig, &plan, 3);
        let checks = check_steps(&rig, &plan, &ObjectSpec::body_only(), &m);
        assert!(checks[0].passed, "{side:?}: {}", checks[0].detail);
        // The other hand did not wave.
        let other = wave(side.other());
        let checks = check_steps(&rig, &other, &ObjectSpec::body_only(), &m);
        assert!(
            !checks[0].passed,
            "{side:?} wave passes as the other hand's"
        );
    }
    let jump = body_plan(vec![Action::Move {
        movement: Movement::Jump,
        side: None,
        direction: Some(Direction::Forward),
        count: Some(2),
        duration_s: None,
    }]);
    let m = motion(&rig, &jump, 2);
    let checks = check_steps(&rig, &jump, &ObjectSpec::body_only(), &m);
    assert!(checks[0].passed, "{}", checks[0].detail);
}

#[test]
fn getting_down_to_the_floor_and_up_again_ends_standing() {
    let rig = rig();
    for m in [
        Movement::SitOnFloor,
        Movement::LieOnFloor,
        Movement::Kneel,
        Movement::Crouch,
    ] {
        let plan = body_plan(vec![
            movement(m),
            Action::StandUp { duration_s: None },
            Action::Walk {
                direction: Direction::Forward,
                pace: None,
                distance_m: Some(1.0),
                steps: None,
                duration_s: None,
            },
        ]);
        let motion = motion(&rig, &plan, 4);
        let checks = check_steps(&rig, &plan, &ObjectSpec::body_only(), &motion);
        assert!(checks.iter().all(|c| c.passed), "{m:?}: {checks:?}");
        on_the_floor_without_pops(&rig, &motion, m);
    }
}

#[test]
fn a_run_covers_the_same_ground_faster_than_a_slow_walk() {
    let rig = rig();
    let walk = |pace| {
        body_plan(vec![Action::Walk {
            direction: Direction::Forward,
            pace,
            distance_m: Some(4.0),
            steps: None,
            duration_s: None,
        }])
    };
    let frames = |pace| motion(&rig, &walk(pace), 5).frame_count();
    let (slow, plain, run) = (
        frames(Some(Pace::Slow)),
        frames(None),
        frames(Some(Pace::Run)),
    );
    assert!(
        slow > plain && plain > run,
        "slow {slow}, walk {plain}, run {run} frames"
    );
}

#[test]
fn planned_sentences_of_the_body_alone_synthesise_deterministically() {
    let rig = rig();
    for text in [
        "a person dances for five seconds and then bows",
        "someone does jumping jacks, then sits on the floor and gets up",
        "a man jogs forward, turns around and waves with his right hand",
    ] {
        let plan = plan_builtin(text).expect(text);
        assert_eq!(plan.object, None, "{text}");
        let a = motion(&rig, &plan, 11);
        let b = motion(&rig, &plan, 11);
        assert_eq!(a.fingerprint(), b.fingerprint(), "{text}");
        let checks = check_steps(&rig, &plan, &ObjectSpec::body_only(), &a);
        assert!(checks.iter().all(|c| c.passed), "{text}: {checks:?}");
    }
}

#[test]
fn arm_movements_are_done_where_the_person_is_sitting() {
    let rig = rig();
    let plan = plan_builtin("a person sits on the wooden chair and then waves with the right hand")
        .expect("plans");
    assert_eq!(plan.object.as_deref(), Some("chairwood"));
    assert!(
        plan.actions.iter().all(|a| a.kind() != "stand_up"),
        "{:?}",
        plan.actions
    );
    let spec = ObjectSpec::from_category(
        interdreamer_core::object::by_id("chairwood").expect("catalogue"),
    );
    let motion = synthesize(&plan, &rig, &spec, 2).expect("synthesises");
    let wave = motion
        .steps
        .iter()
        .find(|s| s.kind == "move")
        .expect("a wave step");
    let body = BodyModel::from_bytes(ASSET).expect("body asset");
    let pelvis = |f: usize| {
        body.skeleton
            .forward_kinematics(&motion.poses[f])
            .world_positions[0]
            .y
    };
    let standing = pelvis(0);
    for f in wave.start_frame..wave.end_frame {
        assert!(
            pelvis(f) < standing - 0.2,
            "frame {f}: the person stood up to wave"
        );
    }
    let checks = check_steps(&rig, &plan, &spec, &motion);
    assert!(checks.iter().all(|c| c.passed), "{checks:?}");
}
