//! The whole pipeline after planning, with the committed world models: multi-step prompts give
//! one coherent sequence, held objects stay in the hands, the result is reproducible, and the
//! refinement does what each of its terms says.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, BodyPart, Pose};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::metrics::InteractionMetrics;
use interdreamer_core::nn::OnnxModel;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::optim::{FrameTarget, OptimConfig, OptimError, Refiner};
use interdreamer_core::pipeline::{
    Generated, GenerationRun, Stage, WorldModels, generate, quality, score,
};
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::retrieval::ContactMapDb;
use interdreamer_core::world::{ActionVariant, ModelShape, StepPredictor};

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));
const INITIAL: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/models/world_contact_vertices_h1f15.onnx"
));
const ROLLOUT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/models/world_contact_vertices_h4f12.onnx"
));
const CONTACT_MAPS: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/retrieval/contact_maps.idcm"
));

fn contact_maps() -> ContactMapDb {
    ContactMapDb::decode(CONTACT_MAPS).expect("committed contact maps")
}

fn body() -> BodyModel {
    BodyModel::from_bytes(BODY).expect("body asset")
}

fn object(id: &str) -> ObjectModel {
    let path = format!(
        "{}/../static/assets/objects/{id}.idob",
        env!("CARGO_MANIFEST_DIR")
    );
    ObjectModel::builtin(id, &std::fs::read(path).expect("object asset")).expect("decodes")
}

struct Models {
    initial: OnnxModel,
    rollout: OnnxModel,
}

fn models() -> Models {
    Models {
        initial: OnnxModel::from_bytes(INITIAL, ModelShape::INITIAL).expect("initial model"),
        rollout: OnnxModel::from_bytes(ROLLOUT, ModelShape::ROLLOUT).expect("rollout model"),
    }
}

fn run(text: &str, seed: u64, body: &BodyModel, models: &Models) -> Generated {
    run_with(text, seed, body, models, Some(&contact_maps()))
}

fn run_with(
    text: &str,
    seed: u64,
    body: &BodyModel,
    models: &Models,
    maps: Option<&ContactMapDb>,
) -> Generated {
    let plan = plan_builtin(text).expect("plans");
    let object = object(plan.object_id());
    let mut stages = Vec::new();
    let generated = generate(
        text,
        seed,
        &plan,
        body,
        Some(&object),
        maps,
        WorldModels {
            variant: ActionVariant::ContactVertices,
            initial: Some(&models.initial as &dyn StepPredictor),
            rollout: &models.rollout,
        },
        OptimConfig::default(),
        &mut |s| stages.push(s),
    )
    .expect("generates");
    assert_eq!(
        stages,
        [
            Stage::Motion,
            Stage::Retrieval,
            Stage::Interaction,
            Stage::Sequence
        ]
    );
    generated
}

fn lowest_y(object: &ObjectModel, pose: &RigidTransform) -> f32 {
    object
        .mesh
        .positions()
        .iter()
        .map(|p| pose.transform_point(*p).y)
        .fold(f32::INFINITY, f32::min)
}

#[test]
fn a_five_step_prompt_gives_one_coherent_sequence() {
    let body = body();
    let models = models();
    let text = "walk to the box, pick it up with both hands, carry it three steps to the left, put it down and sit on it";
    let g = run(text, 1, &body, &models);
    let kinds: Vec<&str> = g.motion.steps.iter().map(|s| s.kind).collect();
    assert_eq!(
        kinds,
        ["approach", "pick_up", "carry", "put_down", "sit_on"],
        "every step, in order"
    );
    let object = object(g.sequence.object.as_deref().unwrap_or(""));
    let seq = &g.sequence;
    let pose = |f: usize| seq.world_from_object(f).expect("object pose");
    let step = |k: &str| {
        g.motion
            .steps
            .iter()
            .find(|s| s.kind == k)
            .expect("step present")
    };
    // Before the pick-up the box rests where the retrieval put it (at its height on the floor).
    let rest = pose(0);
    let retrieved = g.retrieval.as_ref().expect("a contact map was retrieved");
    let offset = rest.translation - retrieved.world_from_object.translation;
    assert!(
        offset.x.abs() < 1e-3 && offset.z.abs() < 1e-3 && offset.y.abs() < 0.01,
        "{offset}"
    );
    for f in 0..step("pick_up").start_frame {
        assert!(pose(f).translation.distance(rest.translation) < 1e-4);
    }
    // Carried: it moves with the pelvis, to the left of where the person faced.
    let carry = step("carry");
    let a = carry.start_frame;
    let b = carry.end_frame - 1;
    let object_moved = pose(b).translation - pose(a).translation;
    let pelvis = |f: usize| seq.pose(f).expect("pose").root_translation;
    let pelvis_moved = pelvis(b) - pelvis(a);
    eprintln!("carry: object moved {object_moved:?}, pelvis {pelvis_moved:?}");
    assert!(pelvis_moved.length() > 0.5, "the carry walks");
    assert!(
        (object_moved - pelvis_moved).length() < 0.1 * pelvis_moved.length() + 0.03,
        "the box follows the walk: {object_moved:?} against {pelvis_moved:?}"
    );
    // Held in both hands.
    let m: InteractionMetrics = score(&body, Some(&object), &g).expect("scores");
    let m = &m;
    eprintln!(
        "holds: {} frames, median {:.1} mm, p95 {:.1} mm, max {:.1} mm; pene {:.2}%; floating {}",
        m.hold_gaps_m.len(),
        m.hold_gap_median_m * 1e3,
        m.hold_gap_p95_m * 1e3,
        m.hold_gaps_m.iter().copied().fold(0.0, f32::max) * 1e3,
        m.penetration_pct,
        m.floating_frames
    );
    assert!(m.hold_gaps_m.len() > 60);
    assert!(m.hold_gap_median_m < 0.01);
    assert!(m.hold_gap_p95_m < 0.03);
    assert!(m.max_floor_penetration_m < 0.005);
    // Put down: it ends on the floor and stays there while the person sits on it.
    let sit = step("sit_on");
    let put = pose(sit.start_frame);
    assert!(
        lowest_y(&object, &put).abs() < 0.02,
        "on the floor after the put-down: lowest point at {}",
        lowest_y(&object, &put)
    );
    for f in sit.start_frame..seq.frame_count() {
        let drift = pose(f).translation.distance(put.translation);
        assert!(
            drift < 0.05,
            "the box stays under the sitter: frame {f} moved {drift}"
        );
    }
    // Sitting on it: the pelvis ends above the box's top, near it.
    let last = seq.frame_count() - 1;
    let top = object
        .mesh
        .positions()
        .iter()
        .map(|p| pose(last).transform_point(*p).y)
        .fold(f32::NEG_INFINITY, f32::max);
    let hip = body
        .forward_kinematics(&seq.pose(last).expect("pose"))
        .world_positions[0]
        .y;
    assert!(
        hip > top && hip < top + 0.25,
        "pelvis {hip} over the box top {top}"
    );
}

#[test]
fn the_same_text_and_seed_give_the_same_bytes() {
    let body = body();
    let models = models();
    let text = "A person picks up the small box with the right hand and walks forward.";
    let a = run(text, 7, &body, &models).sequence.to_json();
    let b = run(text, 7, &body, &models).sequence.to_json();
    assert_eq!(a, b);
    let c = run(text, 8, &body, &models).sequence.to_json();
    assert_ne!(a, c, "another seed gives another sequence");
}

/// What a host streams while the run goes on (the page plays settled frames before the run ends)
/// must be what the run ends with: a frame reported settled never changes afterwards.
#[test]
fn settled_frames_are_final_while_the_run_goes_on() {
    let body = body();
    let models = models();
    let maps = contact_maps();
    let text = "walk to the box, pick it up with both hands, carry it to the left and put it down";
    let plan = plan_builtin(text).expect("plans");
    let object = object(plan.object_id());
    let world = WorldModels {
        variant: ActionVariant::ContactVertices,
        initial: Some(&models.initial as &dyn StepPredictor),
        rollout: &models.rollout,
    };
    let mut run = GenerationRun::new(
        text,
        3,
        &plan,
        &body,
        Some(&object),
        Some(&maps),
        world,
        OptimConfig::default(),
    );
    assert!(run.frames_so_far().is_none(), "no frames before the motion");
    let mut seen: Vec<(Pose, RigidTransform)> = Vec::new();
    let mut snapshots = 0;
    while run.stage().is_some() {
        run.step().expect("steps");
        let settled = run.progress().settled_frames;
        let frames = run.frames_so_far().expect("frames once the motion exists");
        assert_eq!(frames.poses.len(), frames.world_from_object.len());
        assert!(settled <= frames.poses.len());
        assert!(settled >= seen.len(), "settled frames only grow");
        for (f, (pose, world_from_object)) in seen.iter().enumerate() {
            assert_eq!(&frames.poses[f], pose, "frame {f} changed after it settled");
            assert_eq!(&frames.world_from_object[f], world_from_object, "frame {f}");
        }
        for f in seen.len()..settled {
            seen.push((frames.poses[f], frames.world_from_object[f]));
        }
        snapshots += 1;
    }
    assert!(snapshots > 5, "the interaction ran in steps ({snapshots})");
    let generated = run.finish().expect("finishes");
    assert_eq!(seen.len(), generated.sequence.frame_count());
    for (f, (pose, world_from_object)) in seen.iter().enumerate() {
        assert_eq!(&generated.interaction.poses[f], pose, "frame {f}");
        assert_eq!(
            &generated.interaction.world_from_object[f], world_from_object,
            "frame {f}"
        );
        // The sequence stores them rounded to 5 decimals.
        let stored = generated.sequence.pose(f).expect("frame");
        let gap = (stored.root_translation - pose.root_translation).length();
        assert!(gap < 1e-5, "frame {f}: {gap}");
    }
    // The same run in one call gives the same bytes.
    assert_eq!(
        generated.sequence.to_json(),
        run_with(text, 3, &body, &models, Some(&maps))
            .sequence
            .to_json()
    );
}

fn hand_and_box() -> (BodyModel, ObjectModel, Pose, RigidTransform, Vec<u32>) {
    let body = body();
    let object = object("boxsmall");
    let pose = Pose::rest();
    let joints = body.forward_kinematics(&pose);
    let hand = joints.world_positions[23];
    // The right hand's vertices, and the box placed just beyond the hand's outermost vertex.
    let hand_vertices = body.contact.coarse_part_vertices(BodyPart::RightHand);
    let mut skinned = vec![Vec3::ZERO; body.contact.vertex_count()];
    body.contact
        .skin_positions_into(&joints, &mut skinned)
        .expect("skins");
    let tip = hand_vertices
        .iter()
        .map(|&v| skinned[v as usize])
        .fold(hand, |a, p| if p.x < a.x { p } else { a });
    let aabb = object.mesh.aabb();
    // Box face (its +x side) 5 mm beyond the fingertip (the right hand points to −x at rest).
    let face_x = tip.x - 0.005;
    let translation = Vec3::new(
        face_x - aabb.max.x,
        tip.y - aabb.center().y,
        tip.z - aabb.center().z,
    );
    (
        body,
        object,
        pose,
        RigidTransform::new(Quat::IDENTITY, translation),
        hand_vertices,
    )
}

#[test]
fn a_held_object_stays_in_the_hand_and_the_floor_holds_it_up() {
    let (body, object, pose, placed, hand) = hand_and_box();
    let mut refiner = Refiner::new(&body, &object, OptimConfig::default());
    // First frame of the hold: the world model put the box where the hand touches it.
    let first = FrameTarget {
        preliminary_pose: &pose,
        predicted_world_from_object: placed,
        contact_candidates: &hand,
        kept_contacts: &[],
        holding_parts: &[],
        previous_world_from_object: [None, None],
        previous_joint_offsets: None,
    };
    let touched = refiner.refine(&first).expect("refines");
    assert!(
        !touched.report.optimised,
        "nothing to fix: {:?}",
        touched.report
    );
    assert_eq!(touched.world_from_object, placed);
    assert!(touched.contacts.len() >= 3, "the fingertips touch");
    // Next frame the world model lets the box drop 4 cm: the grasp holds it.
    let mut dropped = placed;
    dropped.translation.y -= 0.04;
    let held = refiner
        .refine(&FrameTarget {
            predicted_world_from_object: dropped,
            kept_contacts: &touched.contacts,
            previous_world_from_object: [Some(placed), None],
            ..first
        })
        .expect("refines");
    eprintln!("{:?}", held.report);
    assert!(held.report.optimised);
    assert!(held.report.loss_after < held.report.loss_before);
    assert!(
        held.report.max_contact_gap_m < 0.005,
        "contact vertices within 5 mm of their anchors: {}",
        held.report.max_contact_gap_m
    );
    // The held patch of the box is back at the fingertips (the rest of the box may turn about
    // them: a fingertip grasp does not fix the box's tilt).
    for a in &touched.contacts {
        let was = placed.transform_point(a.anchor_in_object);
        let now = held.world_from_object.transform_point(a.anchor_in_object);
        assert!(
            was.distance(now) < 0.005,
            "anchor moved {}",
            was.distance(now)
        );
    }
    // The same drop without the grasp is left to the world model.
    let free = refiner
        .refine(&FrameTarget {
            predicted_world_from_object: dropped,
            contact_candidates: &[],
            ..first
        })
        .expect("refines");
    assert!(!free.report.optimised);
    assert_eq!(free.world_from_object, dropped);
    assert_eq!(free.pose, pose);
    // An object predicted under the floor is lifted onto it.
    let mut sunk = placed;
    sunk.translation.y = -0.3;
    let lifted = refiner
        .refine(&FrameTarget {
            predicted_world_from_object: sunk,
            contact_candidates: &[],
            ..first
        })
        .expect("refines");
    assert!(lowest_y(&object, &lifted.world_from_object).abs() < 1e-4);
    assert!(lifted.report.floor_lift_m > 0.0);
}

#[test]
fn an_untouched_object_falls_and_then_rests() {
    let (body, object, _, _, _) = hand_and_box();
    let refiner = Refiner::new(&body, &object, OptimConfig::default());
    let released = RigidTransform::new(Quat::IDENTITY, Vec3::new(0.0, 0.5, 0.0));
    let mut before = released;
    let mut last = released;
    let mut heights = Vec::new();
    for _ in 0..40 {
        let next = refiner.untouched_step(last, before);
        before = last;
        last = next;
        heights.push(lowest_y(&object, &last));
    }
    // Free fall from rest: after 5 frames (1/6 s) it has dropped about g t² / 2 = 13.6 cm.
    let base = lowest_y(&object, &released);
    let dropped = base - heights[4];
    assert!((dropped - 0.136).abs() < 0.03, "dropped {dropped}");
    assert!(
        heights.windows(2).all(|w| w[1] <= w[0] + 1e-6),
        "never rises"
    );
    let last_height = *heights.last().expect("frames");
    assert!(
        last_height.abs() < 1e-4,
        "rests on the floor: {last_height}"
    );
    assert_eq!(refiner.untouched_step(last, before), last, "and stays");
}

/// Floating counts the frames an object neither touched nor on the floor does not fall, judged
/// over free frames only: a box hanging still in mid-air floats in every frame between its first
/// and last, and a box that falls and lands floats in none (the frame before it lands, whose
/// second difference takes in the floor's push, included).
#[test]
fn floating_counts_an_object_hanging_in_the_air_but_not_one_that_falls_and_lands() {
    let (body, object, _, _, _) = hand_and_box();
    let refiner = Refiner::new(&body, &object, OptimConfig::default());
    // Far from the body at rest, so nothing touches it.
    let away = Vec3::new(4.0, 0.0, 0.0);
    let frames = 40;
    let poses = vec![Pose::rest(); frames];
    let hanging = vec![RigidTransform::new(Quat::IDENTITY, away + Vec3::Y * 1.0); frames];
    let m = interdreamer_core::metrics::interaction::interaction_metrics(
        &body,
        &object,
        &poses,
        &hanging,
        &[],
    )
    .expect("metrics");
    assert_eq!(m.floating_frames, frames - 2);
    let released = RigidTransform::new(Quat::IDENTITY, away + Vec3::Y * 0.6);
    let (mut before, mut last) = (released, released);
    let mut falling = vec![released];
    for _ in 1..frames {
        let next = refiner.untouched_step(last, before);
        (before, last) = (last, next);
        falling.push(last);
    }
    assert!(lowest_y(&object, &last).abs() < 1e-3, "it lands");
    let m = interdreamer_core::metrics::interaction::interaction_metrics(
        &body,
        &object,
        &poses,
        &falling,
        &[],
    )
    .expect("metrics");
    assert_eq!(m.floating_frames, 0);
}

/// `object` upright with its lowest point on the floor.
fn resting_on_floor(object: &ObjectModel) -> RigidTransform {
    RigidTransform::new(
        Quat::IDENTITY,
        Vec3::new(0.0, -lowest_y(object, &RigidTransform::IDENTITY), 0.0),
    )
}

/// Steps an object nothing touches for `frames` frames from `start`, moving at `speed_mps`
/// along +Z in the frame before; returns every pose.
fn coast(
    object: &ObjectModel,
    start: RigidTransform,
    speed_mps: f32,
    frames: usize,
) -> Vec<RigidTransform> {
    let body = body();
    let refiner = Refiner::new(&body, object, OptimConfig::default());
    let mut before = start;
    before.translation.z -= speed_mps / 30.0;
    let mut last = start;
    let mut out = Vec::new();
    for _ in 0..frames {
        let next = refiner.untouched_step(last, before);
        before = last;
        last = next;
        out.push(next);
    }
    out
}

#[test]
fn a_kicked_ball_rolls_on_after_the_foot_leaves_it() {
    let body = body();
    let models = models();
    for text in [
        "a person kicks the basketball forward",
        "someone kicks the basketball with the right foot",
    ] {
        let g = run(text, 1, &body, &models);
        let plan = plan_builtin(text).expect("plans");
        let object = object(g.sequence.object.as_deref().unwrap_or(""));
        let metrics = score(&body, Some(&object), &g).expect("scores");
        let q = quality(&body, Some(&object), &plan, &g, &metrics);
        let kick = q
            .outcomes
            .iter()
            .find(|o| o.kind == "kick")
            .unwrap_or_else(|| panic!("{text}: no kick outcome in {:?}", q.outcomes));
        assert!(kick.ok, "{text}: {kick:?}");
    }
}

#[test]
fn a_ball_let_go_on_the_floor_rolls_on_and_slows_to_a_stop() {
    let ball = object("basketball");
    let on_floor = resting_on_floor(&ball);
    // 3 m/s, as a kick leaves it: v² / (2 a) = 9 / 3.2 = 2.8 m of rolling.
    let path = coast(&ball, on_floor, 3.0, 150);
    let centre = ball.mesh.aabb().center();
    let start = on_floor.transform_point(centre);
    let travelled = path.last().expect("frames").transform_point(centre).z - start.z;
    assert!((2.3..3.3).contains(&travelled), "rolled {travelled} m");
    assert!(
        path.iter()
            .all(|p| (p.transform_point(centre).x - start.x).abs() < 1e-4),
        "straight"
    );
    // Slowing down, frame by frame, to a stop, and always on the floor.
    let steps: Vec<f32> = path
        .windows(2)
        .map(|w| w[1].transform_point(centre).z - w[0].transform_point(centre).z)
        .collect();
    assert!(
        steps.windows(2).all(|w| w[1] <= w[0] + 1e-5),
        "never speeds up"
    );
    assert!(steps.last().copied().unwrap_or(1.0) < 1e-6, "comes to rest");
    for p in &path {
        assert!(
            lowest_y(&ball, p).abs() < 1e-3,
            "off the floor: {}",
            lowest_y(&ball, p)
        );
    }
    // It rolls: it turns about the axis across its heading, by the distance over its radius.
    let turned = path
        .last()
        .expect("frames")
        .rotation
        .angle_between(Quat::IDENTITY);
    assert!(turned > 0.1, "turned {turned} rad");
}

#[test]
fn a_box_let_go_on_the_floor_stays_and_a_slow_ball_does_not_roll() {
    // Pushes, pulls and drags are planned with the object stopping where the hands let go.
    let boxed = object("boxmedium");
    let on_floor = resting_on_floor(&boxed);
    let path = coast(&boxed, on_floor, 1.0, 30);
    assert!(path.iter().all(|p| *p == on_floor), "the box moved");
    // A ball below the rest speed does not move either.
    let ball = object("basketball");
    let ball_on_floor = resting_on_floor(&ball);
    let still = coast(&ball, ball_on_floor, 0.02, 10);
    assert!(still.iter().all(|p| *p == ball_on_floor), "the ball rolled");
}

#[test]
fn penetration_pushes_the_object_out_of_the_body() {
    let (body, object, pose, mut predicted, _) = hand_and_box();
    // 3 cm into the hand.
    predicted.translation.x += 0.035;
    let mut refiner = Refiner::new(&body, &object, OptimConfig::default());
    let target = FrameTarget {
        preliminary_pose: &pose,
        predicted_world_from_object: predicted,
        contact_candidates: &[],
        kept_contacts: &[],
        holding_parts: &[],
        previous_world_from_object: [None, None],
        previous_joint_offsets: None,
    };
    let before = refiner.refine(&target);
    let refined = before.expect("refines");
    eprintln!("{:?}", refined.report);
    assert!(refined.report.optimised);
    assert!(
        refined.report.max_penetration_m < 0.005,
        "{}",
        refined.report.max_penetration_m
    );
}

#[test]
fn bad_inputs_are_errors() {
    let (body, object, pose, predicted, _) = hand_and_box();
    let mut refiner = Refiner::new(&body, &object, OptimConfig::default());
    let bad = [u32::MAX];
    let target = FrameTarget {
        preliminary_pose: &pose,
        predicted_world_from_object: predicted,
        contact_candidates: &bad,
        kept_contacts: &[],
        holding_parts: &[],
        previous_world_from_object: [None, None],
        previous_joint_offsets: None,
    };
    assert!(matches!(
        refiner.refine(&target),
        Err(OptimError::Vertex(..))
    ));
    let mut nan = predicted;
    nan.translation.x = f32::NAN;
    assert!(matches!(
        refiner.refine(&FrameTarget {
            predicted_world_from_object: nan,
            contact_candidates: &[],
            ..target
        }),
        Err(OptimError::NonFinite(_))
    ));
}

#[test]
fn a_holding_hand_that_misses_the_object_closes_on_it_over_a_few_frames() {
    let (body, object, pose, placed, hand) = hand_and_box();
    // The box 6 cm beyond the fingertips: nothing within the contact radius.
    let mut away = placed;
    away.translation.x -= 0.06;
    let mut refiner = Refiner::new(&body, &object, OptimConfig::default());
    let holding: [&[u32]; 1] = [&hand];
    let mut kept = Vec::new();
    let mut previous = away;
    let mut steps = Vec::new();
    for _ in 0..4 {
        let refined = refiner
            .refine(&FrameTarget {
                preliminary_pose: &pose,
                predicted_world_from_object: previous,
                contact_candidates: &hand,
                kept_contacts: &kept,
                holding_parts: &holding,
                previous_world_from_object: [Some(previous), None],
                previous_joint_offsets: None,
            })
            .expect("refines");
        steps.push(
            refined
                .world_from_object
                .translation
                .distance(previous.translation),
        );
        previous = refined.world_from_object;
        kept = refined.contacts;
    }
    eprintln!("moves per frame {steps:?}");
    // It closes at most 4 cm a frame (plus what the solver leaves), and ends at the hand.
    assert!(steps.iter().all(|s| *s < 0.05), "{steps:?}");
    let moved = away.translation.distance(previous.translation);
    assert!(moved > 0.045, "the box came to the hand: moved {moved}");
    assert!(kept.iter().all(|a| !a.closing), "the grasp closed");
    // Without a holding part the same box is left where it is.
    let alone = refiner
        .refine(&FrameTarget {
            preliminary_pose: &pose,
            predicted_world_from_object: away,
            contact_candidates: &hand,
            kept_contacts: &[],
            holding_parts: &[],
            previous_world_from_object: [None, None],
            previous_joint_offsets: None,
        })
        .expect("refines");
    assert_eq!(alone.world_from_object, away);
    assert!(alone.contacts.is_empty());
}

#[test]
fn the_interaction_stage_runs_step_by_step_to_the_same_result() {
    use interdreamer_core::pipeline::{InteractionRun, simulate_interaction, synthesize_motion};
    let body = body();
    let models = models();
    let text = "A person picks up the small box with both hands and puts it down.";
    let plan = plan_builtin(text).expect("plans");
    let object = object(plan.object_id());
    let motion = synthesize_motion(&plan, &body, Some(&object), 2).expect("synthesises");
    let motion = interdreamer_core::pipeline::retrieve_initial_pose(
        &body,
        &object,
        Some(&contact_maps()),
        motion,
        2,
    )
    .expect("retrieves")
    .motion;
    let world = WorldModels {
        variant: ActionVariant::ContactVertices,
        initial: Some(&models.initial as &dyn StepPredictor),
        rollout: &models.rollout,
    };
    let whole =
        simulate_interaction(&body, &object, &motion, world, OptimConfig::default()).expect("runs");
    let mut run =
        InteractionRun::new(&body, &object, &motion, world, OptimConfig::default()).expect("new");
    let first = whole
        .report
        .first_contact_frame
        .expect("the box is touched");
    assert_eq!(run.progress(), (first + 1, motion.frame_count()));
    let mut steps = 0;
    let mut last = run.progress().0;
    while !run.step().expect("steps") {
        steps += 1;
        let (done, total) = run.progress();
        assert!(done > last && done - last <= 4, "progress {last} -> {done}");
        assert_eq!(total, motion.frame_count());
        last = done;
    }
    assert!(run.is_done());
    assert_eq!(run.progress(), (motion.frame_count(), motion.frame_count()));
    assert!(steps + 1 >= (motion.frame_count() - first - 1) / 4);
    let stepped = run.finish();
    assert_eq!(stepped, whole, "stepping changes nothing");
    assert!(whole.report.world_steps > 0);
}

#[test]
fn retrieval_places_the_object_at_first_contact_from_a_contact_map() {
    let body = body();
    let models = models();
    let maps = contact_maps();
    let text = "A person picks up the small box with both hands and puts it down.";
    let with = run_with(text, 3, &body, &models, Some(&maps));
    let without = run_with(text, 3, &body, &models, None);
    let r = with.retrieval.as_ref().expect("boxsmall has contact maps");
    // The record is boxsmall's own, for both hands, and the sequence says so.
    assert!(r.source.starts_with("boxsmall/"), "{}", r.source);
    assert!(!r.transferred);
    assert_eq!(
        with.sequence.generator.initial_object_pose.as_deref(),
        Some(format!("retrieval:{}", r.source).as_str())
    );
    assert_eq!(
        without.sequence.generator.initial_object_pose.as_deref(),
        Some("intended")
    );
    assert!(without.retrieval.is_none());
    assert!(r.candidates >= 2, "{r:?}");
    assert!(
        r.contact_energy.is_finite() && r.contact_energy < 0.01,
        "{r:?}"
    );
    let first = with
        .motion
        .contacts
        .iter()
        .map(|c| c.start_frame)
        .min()
        .expect("contacts");
    assert_eq!(r.frame, first);
    // Up to first contact the object's path is the motion's moved by the retrieval's correction:
    // at the retrieved pose at first contact, and at the motion's height in every frame (it rests
    // on the floor, so only its yaw and floor position change).
    let object = object("boxsmall");
    let at_contact = with.sequence.world_from_object(first).expect("pose");
    assert!(
        at_contact
            .translation
            .distance(r.world_from_object.translation)
            < 1e-3
    );
    let shift_at_contact = at_contact.translation
        - without
            .sequence
            .world_from_object(first)
            .expect("pose")
            .translation;
    for f in 0..=first {
        let pose = with.sequence.world_from_object(f).expect("pose");
        let before = without.sequence.world_from_object(f).expect("pose");
        let shift = pose.translation - before.translation;
        assert!(
            shift.distance(shift_at_contact) < 2e-3,
            "frame {f}: the same correction"
        );
        let (lowest, placed) = (lowest_y(&object, &pose), lowest_y(&object, &before));
        assert!(
            (lowest - placed).abs() < 1e-3 && lowest >= -1e-4,
            "frame {f}: lowest point {lowest}, placed at {placed}"
        );
    }
    // It moved from the motion's placement, by a plausible amount.
    let intended = without.sequence.world_from_object(0).expect("pose");
    let moved = intended.translation.distance(
        with.sequence
            .world_from_object(0)
            .expect("pose")
            .translation,
    );
    assert!(moved > 1e-4 && moved < 0.2, "moved {moved} m");
    // The grasp still holds.
    let m = score(&body, Some(&object), &with).expect("scores");
    assert!(m.hold_gap_p95_m < 0.01, "hold p95 {}", m.hold_gap_p95_m);
}

#[test]
fn a_category_without_records_borrows_its_class_records() {
    let body = body();
    let models = models();
    let maps = contact_maps();
    // boxmedium is held out of training whole (an unseen category), so it has no records.
    assert!(maps.category("boxmedium").is_none());
    let g = run_with(
        "pick up the medium box with both hands",
        1,
        &body,
        &models,
        Some(&maps),
    );
    assert_eq!(g.sequence.object.as_deref(), Some("boxmedium"));
    let r = g.retrieval.as_ref().expect("class records");
    assert!(r.transferred, "{r:?}");
    assert!(!r.source.starts_with("boxmedium/"));
    assert!(
        g.sequence
            .generator
            .initial_object_pose
            .as_deref()
            .is_some_and(|s| s.ends_with(" transferred"))
    );
}

/// The model version names the assets it was built with: recomputed here from the committed
/// files, it matches the fingerprint compiled into `MODEL_VERSION` (so new weights, contact maps
/// or meshes give regenerate links a new version).
#[test]
fn model_version_carries_the_committed_assets_fingerprint() {
    use interdreamer_core::pipeline::MODEL_VERSION;
    use interdreamer_core::pipeline::assets_fingerprint::{
        OBJECTS_DIR, fingerprint, versioned_names,
    };
    let assets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../static/assets");
    let names = versioned_names(
        std::fs::read_dir(assets.join(OBJECTS_DIR))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned()),
    );
    assert!(names.len() > 30, "{names:?}");
    assert!(
        names
            .iter()
            .any(|n| n == "models/world_contact_vertices_h4f12.onnx")
    );
    let files: Vec<(String, Vec<u8>)> = names
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(assets.join(&n)).unwrap();
            (n, bytes)
        })
        .collect();
    let expected = fingerprint(files.iter().map(|(n, b)| (n.as_str(), Some(b.as_slice()))));
    assert_eq!(
        MODEL_VERSION,
        format!("{}+assets.{expected:016x}", env!("CARGO_PKG_VERSION"))
    );
}
