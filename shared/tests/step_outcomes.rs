//! The step outcomes (`metrics::check_outcomes`) on synthesised motions: the object path the script
//! intends passes each rule, and a path that does not do what the step says fails it.

use glam::Vec3;
use interdreamer_core::body::BodyModel;
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::metrics::{Outcome, check_outcomes, check_steps};
use interdreamer_core::motion::{HumanMotion, ObjectSpec, Rig, synthesize};
use interdreamer_core::object::ObjectModel;
use interdreamer_core::plan::{Action, Plan, plan_builtin};

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

struct Case {
    body: BodyModel,
    plan: Plan,
    object: ObjectModel,
    spec: ObjectSpec,
    motion: HumanMotion,
}

fn case(text: &str) -> Case {
    let body = BodyModel::from_bytes(BODY).expect("body asset");
    let plan = plan_builtin(text).expect("plans");
    let path = format!(
        "{}/../static/assets/objects/{}.idob",
        env!("CARGO_MANIFEST_DIR"),
        plan.object_id()
    );
    let object = ObjectModel::builtin(plan.object_id(), &std::fs::read(path).expect("asset"))
        .expect("decodes");
    let spec = ObjectSpec::from_model(&object);
    let rig = Rig::for_body(&body).expect("rig");
    let motion = synthesize(&plan, &rig, &spec, 1).expect("synthesises");
    Case {
        body,
        plan,
        object,
        spec,
        motion,
    }
}

impl Case {
    fn outcomes(&self, world_from_object: &[RigidTransform]) -> Vec<Outcome> {
        check_outcomes(
            &self.body.skeleton,
            &self.plan,
            &self.spec,
            &self.motion,
            &self.motion.poses,
            world_from_object,
        )
    }

    fn intended(&self) -> Vec<RigidTransform> {
        self.motion.intended_world_from_object.clone()
    }

    /// The first and last frame of the first step of `kind`.
    fn span(&self, kind: &str) -> (usize, usize) {
        let span = self
            .motion
            .steps
            .iter()
            .find(|s| self.plan.actions[s.action_index].kind() == kind)
            .unwrap_or_else(|| panic!("no {kind} step in {:?}", self.plan.actions));
        (span.start_frame, span.end_frame.saturating_sub(1))
    }

    /// The intended path with the object held where it is at `frame` from then on.
    fn frozen_from(&self, frame: usize) -> Vec<RigidTransform> {
        let mut path = self.intended();
        let still = path[frame];
        for p in path.iter_mut().skip(frame) {
            *p = still;
        }
        path
    }
}

fn outcome<'a>(outcomes: &'a [Outcome], kind: &str) -> &'a Outcome {
    outcomes
        .iter()
        .find(|o| o.kind == kind)
        .unwrap_or_else(|| panic!("no {kind} outcome in {outcomes:?}"))
}

fn moved(path: &[RigidTransform], by: Vec3, from: usize) -> Vec<RigidTransform> {
    path.iter()
        .enumerate()
        .map(|(f, p)| {
            if f >= from {
                RigidTransform::new(p.rotation, p.translation + by)
            } else {
                *p
            }
        })
        .collect()
}

#[test]
fn a_push_must_move_the_object_the_stated_way_and_distance() {
    let c = case("a person pushes the large box forward 1.5 metres");
    let ok = c.outcomes(&c.intended());
    assert!(outcome(&ok, "push").ok, "{:?}", outcome(&ok, "push"));
    let (a, _) = c.span("push");
    let stayed = c.outcomes(&c.frozen_from(a));
    let push = outcome(&stayed, "push");
    assert!(!push.ok, "an object that stays put passed: {push:?}");
    assert!(push.measured.contains("0.00 m forward"), "{push:?}");
}

#[test]
fn a_pick_up_must_lift_the_object_and_a_put_down_must_rest_it() {
    let c = case("a person picks up the small box and puts it down");
    let ok = c.outcomes(&c.intended());
    assert!(outcome(&ok, "pick_up").ok, "{ok:?}");
    assert!(outcome(&ok, "put_down").ok, "{ok:?}");
    // Never lifted: the object stays where it rested.
    let never = c.outcomes(&c.frozen_from(0));
    assert!(!outcome(&never, "pick_up").ok, "{never:?}");
    // Put down 30 cm above the floor: it does not rest on it.
    let (a, _) = c.span("put_down");
    let hovering = c.outcomes(&moved(&c.intended(), Vec3::Y * 0.3, a));
    let put_down = outcome(&hovering, "put_down");
    assert!(!put_down.ok, "a hovering object passed: {put_down:?}");
}

#[test]
fn a_carried_object_must_arrive_with_the_person() {
    let c = case("a person picks up the small box and carries it 3 metres to the left");
    let ok = c.outcomes(&c.intended());
    assert!(outcome(&ok, "carry").ok, "{ok:?}");
    let (a, _) = c.span("carry");
    let left_behind = c.outcomes(&c.frozen_from(a));
    let carry = outcome(&left_behind, "carry");
    assert!(!carry.ok, "an object left behind passed: {carry:?}");
}

#[test]
fn a_touched_or_sat_on_object_must_stay_where_it_was() {
    for (text, kind) in [
        ("a person touches the monitor with the right hand", "touch"),
        ("a person sits on the stool", "sit_on"),
    ] {
        let c = case(text);
        let ok = c.outcomes(&c.intended());
        assert!(outcome(&ok, kind).ok, "{text}: {ok:?}");
        let (a, b) = c.span(kind);
        let shoved = c.outcomes(&moved(&c.intended(), Vec3::X * 0.3, (a + b) / 2));
        let step = outcome(&shoved, kind);
        assert!(!step.ok, "{text}: an object moved 0.3 m passed: {step:?}");
    }
}

#[test]
fn a_thrown_object_must_land_ahead() {
    let c = case("a person picks up the basketball and throws it forward");
    let ok = c.outcomes(&c.intended());
    assert!(outcome(&ok, "throw").ok, "{ok:?}");
    // Never let go: the object stays in the hand where the throw began.
    let (a, _) = c.span("throw");
    let dropped = c.frozen_from(a);
    let throw = outcome(&c.outcomes(&dropped), "throw").clone();
    assert!(!throw.ok, "an object never let go passed: {throw:?}");
}

#[test]
fn a_jump_over_a_low_object_clears_it_and_leaves_it_where_it_was() {
    for text in [
        "a person jumps over the small box",
        "someone leaps over the stool",
        "a person hurdles the basketball",
        "the man jumps over the large box",
    ] {
        let c = case(text);
        assert_eq!(
            c.plan.actions,
            [Action::JumpOver { duration_s: None }],
            "{text}"
        );
        assert!(c.plan.body_parts.is_empty(), "{text}: nothing touches it");
        let rig = Rig::for_body(&c.body).expect("rig");
        let checks = check_steps(&rig, &c.plan, &c.spec, &c.motion);
        assert!(checks[0].passed, "{text}: {}", checks[0].detail);
        assert!(
            outcome(&c.outcomes(&c.intended()), "jump_over").ok,
            "{text}"
        );
        // No vertex of the body ever comes inside the object (1 cm of slack for the mesh).
        let mut skinned = vec![Vec3::ZERO; c.body.contact.vertex_count()];
        let mut deepest = f32::INFINITY;
        for (pose, world_from_object) in c
            .motion
            .poses
            .iter()
            .zip(&c.motion.intended_world_from_object)
        {
            let joints = c.body.forward_kinematics(pose);
            c.body
                .contact
                .skin_positions_into(&joints, &mut skinned)
                .expect("skins");
            let object_from_world = world_from_object.inverse();
            for p in &skinned {
                let d = c
                    .object
                    .signed_distance(object_from_world.transform_point(*p));
                deepest = deepest.min(d);
            }
        }
        assert!(
            deepest >= -0.01,
            "{text}: a body vertex {:.3} m inside the object",
            -deepest
        );
        // The person ends on the far side: the pelvis passes the object's centre.
        let centre = c.motion.intended_world_from_object[0].translation;
        let first = c.motion.poses.first().unwrap().root_translation;
        let last = c.motion.poses.last().unwrap().root_translation;
        let way = (centre - first).with_y(0.0).normalize();
        assert!(
            (last - centre).dot(way) > 0.2,
            "{text}: ended {:.2} m past the centre",
            (last - centre).dot(way)
        );
    }
}

#[test]
fn a_jump_check_fails_on_a_walk_up_that_does_not_jump() {
    let c = case("a person jumps over the small box");
    let walk = case("a person walks up to the small box");
    let rig = Rig::for_body(&c.body).expect("rig");
    // The jump's step checked on a motion that only walks up to the box.
    let checks = check_steps(&rig, &c.plan, &walk.spec, &walk.motion);
    assert!(!checks[0].passed, "{}", checks[0].detail);
}
