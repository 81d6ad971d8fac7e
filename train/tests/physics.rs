//! The issue's physics sanity tests, on motions synthesised by the core.

use glam::Vec3;
use interdreamer_core::body::{BodyModel, BodyPart};
use interdreamer_core::motion::{
    ContactInterval, ContactKind, HumanMotion, ObjectSpec, Rig, kick_speed_mps, synthesize,
};
use interdreamer_core::object::{ObjectClass, ObjectModel};
use interdreamer_core::plan::{Action, Plan};
use interdreamer_train::assets::{default_assets_dir, load_body, load_object};
use interdreamer_train::sim::{BodyColliders, ObjectPhysics, SimConfig, SimOutput, simulate};

struct Case {
    body: BodyModel,
    object: ObjectModel,
    motion: HumanMotion,
    out: SimOutput,
}

fn plan(object: &str, actions: Vec<Action>) -> Plan {
    Plan::scripted(object, actions)
}

fn motion_for(body: &BodyModel, object: &ObjectModel, actions: &str, seed: u64) -> HumanMotion {
    let actions: Vec<Action> = serde_json::from_str(actions).unwrap();
    let rig = Rig::new(&body.skeleton).unwrap();
    synthesize(
        &plan(&object.id, actions),
        &rig,
        &ObjectSpec::from_model(object),
        seed,
    )
    .unwrap()
}

fn run(object_id: &str, actions: &str, edit: impl FnOnce(&mut HumanMotion)) -> Case {
    run_seeded(object_id, actions, 7, edit)
}

fn run_seeded(
    object_id: &str,
    actions: &str,
    seed: u64,
    edit: impl FnOnce(&mut HumanMotion),
) -> Case {
    let dir = default_assets_dir();
    let body = load_body(&dir).unwrap();
    let object = load_object(&dir.join("objects"), object_id).unwrap();
    let mut motion = motion_for(&body, &object, actions, seed);
    edit(&mut motion);
    let colliders = BodyColliders::new(&body).unwrap();
    let out = simulate_default(&body, &colliders, &object, &motion);
    Case {
        body,
        object,
        motion,
        out,
    }
}

/// `motion` simulated with the default settings.
fn simulate_default(
    body: &BodyModel,
    colliders: &BodyColliders,
    object: &ObjectModel,
    motion: &HumanMotion,
) -> SimOutput {
    let physics = ObjectPhysics::new(object).unwrap();
    let out = simulate(
        body,
        colliders,
        object,
        &physics,
        motion,
        &SimConfig::default(),
    )
    .unwrap();
    assert_eq!(out.world_from_object.len(), motion.frame_count());
    out
}

/// The motion's first contact interval of `kind`.
fn interval(case: &Case, kind: ContactKind) -> ContactInterval {
    case.motion
        .contacts
        .iter()
        .find(|c| c.kind == kind)
        .cloned()
        .unwrap_or_else(|| panic!("a {kind:?} interval"))
}

/// How high (metres) the object rose above its first frame's height over `frames`.
fn highest_lift(case: &Case, frames: std::ops::Range<usize>) -> f32 {
    let start = case.out.world_from_object[0].translation.y;
    case.out.world_from_object[frames]
        .iter()
        .map(|t| t.translation.y - start)
        .fold(f32::MIN, f32::max)
}

/// The object's speed (m/s) between frames `f - 1` and `f`.
fn speed(case: &Case, f: usize) -> f32 {
    let w = &case.out.world_from_object;
    w[f].translation.distance(w[f - 1].translation) * 30.0
}

/// The least vertical component of the object's up axis over `world_from_object` (1 upright).
fn lowest_up(world_from_object: &[interdreamer_core::geometry::RigidTransform]) -> f32 {
    world_from_object
        .iter()
        .map(|w| w.transform_vector(Vec3::Y).y)
        .fold(f32::INFINITY, f32::min)
}

/// Lowest point of the object's mesh in the world at frame `f`.
fn lowest_y(case: &Case, f: usize) -> f32 {
    let t = case.out.world_from_object[f];
    case.object
        .mesh
        .positions()
        .iter()
        .map(|p| t.transform_point(*p).y)
        .fold(f32::INFINITY, f32::min)
}

/// Deepest penetration (metres, >= 0) of the contact mesh into the object at frame `f`.
fn penetration(case: &Case, f: usize) -> f32 {
    penetration_outside(case, f, &[])
}

/// [`penetration`] of the contact mesh's vertices outside the SMPL parts `skip` (joint indices).
fn penetration_outside(case: &Case, f: usize, skip: &[usize]) -> f32 {
    let labels = case.body.contact.part_labels();
    let joints = case.body.forward_kinematics(&case.motion.poses[f]);
    let mut skinned = vec![Vec3::ZERO; case.body.contact.vertex_count()];
    case.body
        .contact
        .skin_positions_into(&joints, &mut skinned)
        .unwrap();
    let object_from_world = case.out.world_from_object[f].inverse();
    skinned
        .iter()
        .zip(labels)
        .filter(|(_, l)| !skip.contains(&usize::from(**l)))
        .map(|(p, _)| {
            -case
                .object
                .sdf
                .signed_distance(object_from_world.transform_point(*p))
        })
        .fold(0.0, f32::max)
}

#[test]
fn released_box_falls_and_rests_on_the_ground_within_a_second() {
    // The box is let go 0.8 m up, tilted, while the person stands still 1 m away.
    let tilt = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.5, 0.3, 0.2);
    let case = run("boxmedium", r#"[{"type":"idle","duration_s":2.0}]"#, |m| {
        m.world_from_object_rest.translation += Vec3::new(0.0, 0.8, 1.0);
        m.world_from_object_rest.rotation = tilt * m.world_from_object_rest.rotation;
    });
    assert!(case.motion.frame_count() >= 45);
    assert!(lowest_y(&case, 0) > 0.5, "it starts in the air");
    let one_s = 30;
    for f in one_s..case.motion.frame_count() {
        let low = lowest_y(&case, f);
        assert!(low.abs() < 0.01, "frame {f}: lowest point at y = {low}");
        let moved = case.out.world_from_object[f]
            .translation
            .distance(case.out.world_from_object[f - 1].translation);
        assert!(moved < 0.002, "frame {f}: still moving ({moved} m/frame)");
    }
    // Upright or on a face: one of the box's axes points straight up.
    let last = case.out.world_from_object[case.motion.frame_count() - 1];
    let up = [Vec3::X, Vec3::Y, Vec3::Z]
        .iter()
        .map(|a| last.transform_vector(*a).y.abs())
        .fold(0.0, f32::max);
    assert!(up > 0.99, "resting on an edge or corner (best axis {up})");
}

#[test]
fn held_box_stays_with_the_grasp_while_carried() {
    let case = run(
        "boxsmall",
        r#"[{"type":"pick_up","hands":"both"},
            {"type":"carry","hands":"both","direction":"forward","distance_m":2.0},
            {"type":"put_down"}]"#,
        |_| {},
    );
    let holds: Vec<_> = case
        .motion
        .contacts
        .iter()
        .filter(|c| c.kind == ContactKind::Hold)
        .collect();
    assert!(!holds.is_empty(), "the motion holds the box");
    assert!(
        case.out.grasps.len() >= 2,
        "both hands grip: {:?}",
        case.out.grasps
    );
    for g in &case.out.grasps {
        assert!(g.distance_m <= 0.02, "grip made too far away: {g:?}");
        assert!(g.max_error_m < 0.01, "grip slipped: {g:?}");
    }
    let start = case.out.world_from_object[0].translation;
    let carried = case
        .out
        .world_from_object
        .iter()
        .map(|t| (t.translation - start).z)
        .fold(f32::MIN, f32::max);
    assert!(carried > 1.5, "the box travelled only {carried} m forward");
    let lifted = highest_lift(&case, 0..case.motion.frame_count());
    assert!(lifted > 0.3, "the box was lifted only {lifted} m");
}

/// The physics alone, apart from the synthesiser's walk: this test keeps the synthesised
/// approach and reach, lowers the body so that the palms press the middle of the box's back face,
/// and glides it, frozen in that pose, 0.8 m forward (eased in and out over 2 s). The synthesised
/// push itself is tested by `synthesised_pushes_move_low_objects_with_the_hands`.
#[test]
fn pushed_box_moves_with_the_hands_without_deep_penetration() {
    let mut press_frame = 0;
    let glide = 60usize;
    let distance = 0.8f32;
    let case = run(
        "boxlarge",
        r#"[{"type":"approach"},
            {"type":"push","hands":"both","direction":"forward","distance_m":1.0}]"#,
        |m| {
            let press = m
                .contacts
                .iter()
                .find(|c| c.kind == ContactKind::Press)
                .cloned()
                .expect("a press interval");
            let s = press.start_frame + 3;
            let mut base = m.poses[s];
            let body = load_body(&default_assets_dir()).unwrap();
            let joints = body.forward_kinematics(&base);
            let palms_y = 0.5 * (joints.world_positions[22].y + joints.world_positions[23].y);
            let half_height = 0.5 * 0.46;
            base.root_translation.y -= palms_y - half_height;
            let to_box = m.world_from_object_rest.translation - base.root_translation;
            let dir = Vec3::new(to_box.x, 0.0, to_box.z).normalize();
            m.poses.truncate(s);
            // Ease the body down onto the middle of the face over 10 frames, then glide.
            let mut from = m.poses[s - 1];
            from.root_translation.y = base.root_translation.y;
            for i in 0..10 {
                let mut p = base;
                let u = i as f32 / 10.0;
                p.root_translation =
                    from.root_translation.lerp(base.root_translation, u) - dir * (0.05 * (1.0 - u));
                m.poses.push(p);
            }
            press_frame = m.poses.len();
            m.poses.push(base);
            for i in 1..=glide + 20 {
                let u = (i.min(glide) as f32) / glide as f32;
                let eased = u * u * (3.0 - 2.0 * u);
                let mut p = base;
                p.root_translation += dir * (distance * eased);
                m.poses.push(p);
            }
            m.contacts = vec![ContactInterval {
                parts: vec![BodyPart::LeftHand, BodyPart::RightHand],
                start_frame: press.start_frame,
                end_frame: m.poses.len(),
                kind: ContactKind::Press,
            }];
            m.intended_world_from_object.truncate(m.poses.len());
            while m.intended_world_from_object.len() < m.poses.len() {
                let last = *m.intended_world_from_object.last().unwrap();
                m.intended_world_from_object.push(last);
            }
        },
    );
    let s = press_frame;
    let e = case.motion.frame_count() - 1;
    let hand = |f: usize| {
        let joints = case.body.forward_kinematics(&case.motion.poses[f]);
        (joints.world_positions[22] + joints.world_positions[23]) * 0.5
    };
    let hands_moved = hand(e) - hand(s);
    let box_moved =
        case.out.world_from_object[e].translation - case.out.world_from_object[s].translation;
    let flat = Vec3::new(hands_moved.x, 0.0, hands_moved.z);
    let along_hands = flat.length();
    let along_box = box_moved.dot(flat.normalize());
    assert!(along_hands > 0.7, "the hands moved only {along_hands} m");
    assert!(
        (along_box - along_hands).abs() < 0.15 * along_hands,
        "box moved {along_box} m while the hands moved {along_hands} m"
    );
    // Still upright: it slid, it did not tip over.
    let up = case.out.world_from_object[e].transform_vector(Vec3::Y).y;
    assert!(up > 0.95, "the box tipped (up.y = {up})");
    let deepest = (0..case.motion.frame_count())
        .map(|f| penetration(&case, f))
        .fold(0.0, f32::max);
    assert!(deepest < 0.01, "body penetrates the box by {deepest} m");
}

#[test]
fn kicked_ball_travels_in_the_kick_direction() {
    let case = run(
        "basketball",
        r#"[{"type":"approach"},{"type":"kick","foot":"right"},{"type":"idle","duration_s":1.5}]"#,
        |_| {},
    );
    let strike = interval(&case, ContactKind::Strike);
    let s = strike.start_frame;
    let joints = case.body.forward_kinematics(&case.motion.poses[s]);
    let ball = case.out.world_from_object[s].translation;
    let kicker = joints.world_positions[0];
    let kick_dir = Vec3::new(ball.x - kicker.x, 0.0, ball.z - kicker.z).normalize();
    let before = case.out.world_from_object[s].translation;
    let after = case.out.world_from_object[case.motion.frame_count() - 1].translation;
    let travel = Vec3::new(after.x - before.x, 0.0, after.z - before.z);
    assert!(
        travel.length() > 0.5,
        "the ball rolled only {} m",
        travel.length()
    );
    let cos = travel.normalize().dot(kick_dir);
    assert!(
        cos > 0.8,
        "the ball went off at cos {cos} from the kick direction"
    );
    // It slows down as it rolls (rapier has no rolling resistance; the object's damping stands in).
    let end = case.motion.frame_count() - 1;
    let rolling = speed(&case, s + 15);
    let last = speed(&case, end);
    assert!(
        rolling > 0.3 && last < 0.85 * rolling,
        "the ball rolled at {rolling} m/s half a second after the kick and at {last} m/s at the end"
    );
}

/// A kick launches the object at about the speed the synthesiser plans for its mass (a casual
/// kick), and a box slides a plausible distance. The strike used to be timed by the plan's
/// duration alone: the foot met the object at about 10 m/s, and generated kicks sent a 3 kg box
/// 8 m and a yoga ball off at 6.8 m/s.
#[test]
fn kicks_launch_objects_at_the_planned_speed() {
    for object in ["basketball", "yogaball", "boxmedium", "largebox"] {
        let case = run(
            object,
            r#"[{"type":"approach"},{"type":"kick","foot":"right"},{"type":"idle","duration_s":2.0}]"#,
            |_| {},
        );
        let s = interval(&case, ContactKind::Strike).start_frame;
        let end = case.motion.frame_count() - 1;
        // The fastest horizontal speed in the 10 frames after the strike begins.
        let w = &case.out.world_from_object;
        let launch = (s + 1..(s + 10).min(end))
            .map(|f| {
                let d = w[f].translation - w[f - 1].translation;
                Vec3::new(d.x, 0.0, d.z).length() * 30.0
            })
            .fold(0.0f32, f32::max);
        let planned = kick_speed_mps(case.object.mass_kg);
        assert!(
            launch > 0.6 * planned && launch < 1.4 * planned,
            "{object}: launched at {launch} m/s, planned {planned} m/s"
        );
        let travel = w[end].translation - w[s].translation;
        let travel = Vec3::new(travel.x, 0.0, travel.z).length();
        if case.object.class == ObjectClass::Kickable {
            assert!(travel > 1.0, "{object} rolled only {travel} m");
        } else {
            assert!(
                travel > 0.15 && travel < 1.5,
                "{object} slid {travel} m after a kick"
            );
        }
    }
}

/// A throw lets go of the object while the hands still move fast, so it flies on in the throw's
/// direction. The grip used to last one frame past the hold interval, into the first frame of
/// the release, where the hands had stopped: the joint stopped the object dead in the air and
/// it dropped at the thrower's feet (the generated throws of the small box went 0.1 m).
#[test]
fn thrown_objects_fly_off_in_the_throw_direction() {
    for (object, hands) in [
        ("boxsmall", "both"),
        ("basketball", "both"),
        ("boxsmall", "right"),
    ] {
        for seed in 0..3 {
            let actions = format!(
                r#"[{{"type":"pick_up","hands":"{hands}"}},
                    {{"type":"throw","hands":"{hands}","direction":"right","distance_m":2.5}},
                    {{"type":"idle","duration_s":1.5}}]"#
            );
            let case = run_seeded(object, &actions, seed, |_| {});
            let release = case
                .motion
                .contacts
                .iter()
                .filter(|c| c.kind == ContactKind::Hold)
                .map(|c| c.end_frame)
                .max()
                .expect("a hold");
            assert!(
                !case.out.grasps.is_empty(),
                "{object} {hands} seed {seed}: no grip"
            );
            let w = &case.out.world_from_object;
            let at_release = w[release - 1].translation;
            let end = w[w.len() - 1].translation;
            // The plan's "right": to the right of the way the person faced at the start (across
            // the hips, turned a quarter).
            let joints = case.body.forward_kinematics(&case.motion.poses[0]);
            let across = joints.world_positions[1] - joints.world_positions[2];
            let facing = Vec3::new(across.x, 0.0, across.z)
                .cross(Vec3::Y)
                .normalize();
            let right = facing.cross(Vec3::Y);
            let flight = Vec3::new(end.x - at_release.x, 0.0, end.z - at_release.z);
            let flew = flight.length();
            let cos = flight.normalize().dot(right);
            assert!(
                flew > 1.0 && cos > 0.7,
                "{object} {hands} seed {seed}: the object went {flew} m from the release, at cos {cos} from the person's right"
            );
            let launch = speed(&case, release);
            assert!(
                launch > 2.0,
                "{object} {hands} seed {seed}: the object left the hands at {launch} m/s"
            );
        }
    }
}

/// Releases used to turn contacts back on while the hands were still inside the object, and the
/// solver flung it out at up to 70 m/s. On the plan of such a generated sequence, over several
/// synthesis seeds, a released object drops out of the hands and ends up on the ground nearby.
/// (These seeds did not fling it before the fix either; the dataset statistics in issue 7's note
/// show the fix. A regression guard, not a reproduction.)
/// (A mop passed from hand to hand still flips over the hand mid-hold: a separate solver
/// failure, open in issue 7.)
#[test]
fn released_objects_drop_out_of_the_hands_instead_of_flying_off() {
    let cases = [(
        "trashcan",
        r#"[{"type":"pick_up","hands":"both"},
                {"type":"rotate","axis":"sideways","angle_deg":165.0,"clockwise":true},
                {"type":"put_down"}]"#,
    )];
    for (object, actions) in cases {
        for seed in 0..4 {
            let case = run_seeded(object, actions, seed, |_| {});
            let frames = case.motion.frame_count();
            let (fastest, at) = (1..frames)
                .map(|f| (speed(&case, f), f))
                .fold((0.0f32, 0), |a, b| if b.0 > a.0 { b } else { a });
            assert!(
                fastest < 6.0,
                "{object} seed {seed}: the object moved at {fastest} m/s at frame {at}"
            );
            let end = case.out.world_from_object[frames - 1].translation;
            let pelvis = case
                .body
                .forward_kinematics(&case.motion.poses[frames - 1])
                .world_positions[0];
            let away = Vec3::new(end.x - pelvis.x, 0.0, end.z - pelvis.z).length();
            assert!(
                away < 2.0 && lowest_y(&case, frames - 1) > -0.02,
                "{object} seed {seed}: the object ended {away} m from the person, lowest point at {} m",
                lowest_y(&case, frames - 1)
            );
        }
    }
}

#[test]
fn stool_under_a_sitter_stays_put() {
    let case = run(
        "stool",
        r#"[{"type":"approach"},{"type":"sit_on"},{"type":"idle","duration_s":2.0}]"#,
        |_| {},
    );
    assert!(
        case.motion
            .contacts
            .iter()
            .any(|c| c.kind == ContactKind::Support),
        "the motion sits"
    );
    let rest = case.out.world_from_object[0].translation;
    let worst = case
        .out
        .world_from_object
        .iter()
        .map(|t| t.translation.distance(rest))
        .fold(0.0, f32::max);
    assert!(worst < 0.02, "the stool moved {worst} m");
}

/// Why the synthesised `action` ("push" or "pull", both hands, 0.8 m, the generator's
/// directions) on `object` failed to slide it along with the hands, upright, through a contact
/// of `kind`; `None` when it did.
fn slide_failure(object: &str, action: &str, kind: ContactKind) -> Option<String> {
    let direction = if action == "pull" {
        "backward"
    } else {
        "forward"
    };
    let case = run(
        object,
        &format!(
            r#"[{{"type":"approach"}},
                {{"type":"{action}","hands":"both","direction":"{direction}","distance_m":0.8}}]"#
        ),
        |_| {},
    );
    let Some(contact) = case
        .motion
        .contacts
        .iter()
        .find(|c| c.kind == ContactKind::Press || c.kind == ContactKind::Hold)
        .cloned()
    else {
        return Some(format!("{object} {action}: no press or hold"));
    };
    let (s, e) = (
        contact.start_frame,
        contact.end_frame.min(case.motion.frame_count() - 1),
    );
    let hand = |f: usize| {
        let joints = case.body.forward_kinematics(&case.motion.poses[f]);
        (joints.world_positions[22] + joints.world_positions[23]) * 0.5
    };
    let hands_moved = hand(e) - hand(s);
    let flat = Vec3::new(hands_moved.x, 0.0, hands_moved.z);
    let moved =
        case.out.world_from_object[e].translation - case.out.world_from_object[s].translation;
    let along = moved.dot(flat.normalize_or_zero());
    // Upright from the approach on, through the contact and after it (the hands letting go
    // flipped a table, and walking up to it knocked a floor lamp over).
    let lowest_up = lowest_up(&case.out.world_from_object);
    // A gripping hand closes into what it holds (10 cm into the vacuum cleaner's handle: the
    // hand mesh does not curl its fingers); the rest of the body must keep out, during the
    // contact and after it.
    let hands_closing_in: &[usize] = if kind == ContactKind::Hold {
        &[20, 21, 22, 23]
    } else {
        &[]
    };
    let deepest = (s..case.motion.frame_count())
        .map(|f| penetration_outside(&case, f, hands_closing_in))
        .fold(0.0, f32::max);
    // Over the 0.65 m yoga ball the forearms graze its top (4.6 cm measured; 27 cm before the
    // stooped push walk, when the body walked into it). Pulling the floor lamp the stooped head
    // is under the edge of its 54 cm shade, 2 to 3 cm into it and 5 cm where the lamp leans
    // towards it (nearer than `POLE_STANDOFF_M` it went 11 cm in; further, the hands missed
    // the pole).
    let max_penetration = match object {
        "yogaball" => 0.05,
        "floorlamp" => 0.06,
        _ => 0.04,
    };
    let summary = format!(
        "{object} {action}: {:?}, hands {:.3} m, object {along:.3} m, lowest up {lowest_up:.3}, deepest {deepest:.3} m, grips {}",
        contact.kind,
        flat.length(),
        case.out.grasps.len(),
    );
    eprintln!("{summary}");
    let rolls = case.object.class == ObjectClass::Kickable;
    let failed = contact.kind != kind
        || flat.length() < 0.6
        || along < 0.75 * flat.length()
        || (lowest_up < 0.9 && !rolls)
        || deepest > max_penetration
        || (kind == ContactKind::Hold && case.out.grasps.is_empty());
    failed.then_some(summary)
}

/// The synthesised push itself, unedited: the object slides along with the hands, upright,
/// instead of the body walking into it.
/// - Low, stable objects are pressed on their near face (the hands stay down while the person
///   walks). The yoga ball rolls.
/// - Furniture on legs, tall objects on a pole or rail, and objects a press would tip over their
///   footprint's far edge are gripped and walked along. Pressed, every one of these failed in
///   the generated data: the tables were missed (the hands went between the legs) or flipped
///   when the hands rose under their tops, and the monitor, the recycling bin, the vacuum
///   cleaner, the floor lamp, the clothes rack and the rolled mat tipped over or were knocked
///   away: in `gen --seed 0`, 264 of the 382 pushes of the objects now gripped were `not_moved`,
///   `toppled` or `knocked` (15 after the fix).
#[test]
fn synthesised_pushes_slide_objects_with_the_hands() {
    use ContactKind::{Hold, Press};
    let failures: Vec<String> = [
        ("boxlarge", Press),
        ("boxmedium", Press),
        ("plasticbox", Press),
        ("trashbin", Press),
        ("boxsmall", Press),
        ("smallbox", Press),
        ("yogaball", Press),
        ("stool", Hold),
        ("trashcan", Hold),
        ("monitor", Hold),
        ("yogamat", Hold),
        ("chairwood", Hold),
        ("chairblack", Hold),
        ("whitechair", Hold),
        ("tablesmall", Hold),
        ("tablesquare", Hold),
        ("largetable", Hold),
        ("vacuum", Hold),
        ("floorlamp", Hold),
        ("clothesstand", Hold),
    ]
    .into_iter()
    .filter_map(|(object, kind)| slide_failure(object, "push", kind))
    .collect();
    assert!(failures.is_empty(), "pushes that failed: {failures:#?}");
}

/// Every category the dataset grammar pulls ([`ActionKind::Pull`]) is reached, gripped and dragged
/// along with the hands, upright, the body kept out of it. Stood 0.4 m off, the person squatting
/// at a basketball's sides kept its hands 7 to 12 cm short of the ball: all 34 basketball pulls
/// of `gen --seed 0` were `no_grasp`, the ball never touched. Balls are now pulled from 0.3 m.
///
/// The objects held by a pole or a rail are among them. The clothes rack was gripped at its
/// centre, where it has nothing (`no_grasp` in 42 of the 60 pulls of it and the floor lamp in
/// the generated data). From the side of its 54 cm shade the hands fell 7 to 13 cm short of the
/// lamp's pole; gripped there by fixed joints, it leant with the hands' rotation (19 to 32
/// degrees), rocked back 13 to 18 degrees when let go, and its shade, at head height, went 9 cm
/// into the head. Two hands on its pole now hold it by their positions (spherical joints on its
/// axis).
#[test]
fn every_pullable_category_is_gripped_and_dragged() {
    use interdreamer_core::object::CATEGORIES;
    use interdreamer_train::generate::grammar::ActionKind;
    let pulled: Vec<&str> = CATEGORIES
        .iter()
        .filter(|c| ActionKind::Pull.fits(c))
        .map(|c| c.id)
        .collect();
    for expected in ["basketball", "clothesstand", "vacuum", "floorlamp"] {
        assert!(pulled.contains(&expected), "{pulled:?}");
    }
    let failures: Vec<String> = pulled
        .into_iter()
        .filter_map(|object| slide_failure(object, "pull", ContactKind::Hold))
        .collect();
    assert!(failures.is_empty(), "pulls that failed: {failures:#?}");
}

/// Picking up thin or top-heavy objects from generated sequences that all failed to grip: the
/// hand reaching in knocked the mop and the tripod out of its 2 cm grasp distance (contacts were
/// meant to be off then, but the human colliders' solver groups let them through), and the
/// backpack fell over on its own before the hands arrived. Each is now gripped and lifted.
#[test]
fn thin_and_top_heavy_objects_are_gripped_not_knocked_away() {
    let cases = [
        (
            "mop",
            r#"[{"type":"pick_up","hands":"left"},
                {"type":"carry","hands":"left","direction":"left","distance_m":2.0}]"#,
            4291645357366977u64,
        ),
        (
            "mop",
            r#"[{"type":"pick_up","hands":"left"},
                {"type":"walk","direction":"forward","distance_m":1.0},{"type":"put_down"}]"#,
            6204813199462104,
        ),
        (
            "tripod",
            r#"[{"type":"pick_up","hands":"both"},
                {"type":"walk","direction":"left","distance_m":1.7},{"type":"put_down"}]"#,
            6369766660197714,
        ),
        (
            "backpack",
            r#"[{"type":"pick_up","hands":"both"},
                {"type":"carry","hands":"both","direction":"right","distance_m":1.0}]"#,
            8501581767982918,
        ),
    ];
    for (object, actions, seed) in cases {
        let case = run_seeded(object, actions, seed, |_| {});
        let hold = interval(&case, ContactKind::Hold);
        assert!(!case.out.grasps.is_empty(), "{object} seed {seed}: no grip");
        let start = case.out.world_from_object[0];
        let at_grip = case.out.world_from_object[hold.start_frame];
        assert!(
            at_grip.translation.distance(start.translation) < 0.01
                && at_grip.transform_vector(Vec3::Y).y > 0.95,
            "{object} seed {seed}: moved {} m before the grip",
            at_grip.translation.distance(start.translation)
        );
        let lifted = highest_lift(&case, hold.start_frame..hold.end_frame);
        assert!(lifted > 0.2, "{object} seed {seed}: lifted only {lifted} m");
    }
}

/// Both hands grip the tripod: its column leans 9 cm off the centre of its legs' bounding box,
/// and grips aimed at that centre were 4 to 7 cm from the column, so one hand or none gripped
/// (47 `no_grasp` sequences in the generated data). They are aimed at the column now
/// (`ObjectSpec::pole_centre`).
#[test]
fn both_hands_grip_the_tripod_by_its_column() {
    for seed in [1u64, 2, 3, 7] {
        let case = run_seeded(
            "tripod",
            r#"[{"type":"pick_up","hands":"both"},
                {"type":"carry","hands":"both","direction":"left","distance_m":1.5}]"#,
            seed,
            |_| {},
        );
        let hands: std::collections::BTreeSet<_> = case
            .out
            .grasps
            .iter()
            .map(|g| format!("{:?}", g.hand))
            .collect();
        assert_eq!(hands.len(), 2, "seed {seed}: gripped by {hands:?}");
        let lifted = highest_lift(&case, 0..case.motion.frame_count());
        assert!(lifted > 0.2, "seed {seed}: lifted only {lifted} m");
    }
}

/// An object carried by its handle at the side is passed to the other hand in front of the body,
/// clear of it: moved straight across from the side, 32 cm ahead whatever its depth, the suitcase
/// went 12 cm through the thigh and the toolbox 8 cm, and in the generated data the hand-overs of
/// hanging objects held the most penetration (the world models' worst windows).
#[test]
fn hand_overs_pass_the_object_clear_of_the_body() {
    for object in ["suitcase", "toolbox"] {
        let case = run(
            object,
            r#"[{"type":"pick_up","hands":"left"},{"type":"hand_over","from":"left","to":"right"},
                {"type":"put_down"}]"#,
            |_| {},
        );
        let hands = [20, 21, 22, 23];
        let deepest = (0..case.motion.frame_count())
            .map(|f| penetration_outside(&case, f, &hands))
            .fold(0.0, f32::max);
        assert!(deepest < 0.03, "{object}: the body {deepest} m inside it");
        assert_eq!(case.out.grasps.len(), 2, "{object}: {:?}", case.out.grasps);
    }
}

/// An object carried by its handle hangs from the hand where the motion carries it, with either
/// hand: the carry pose turned it a quarter turn to the left for both hands, the right hand's grip
/// turned with it past what the wrist follows, and the simulated suitcase, toolbox and backpack
/// came out of a right-handed lift turned 144 to 164 degrees from the motion's, 0.5 to 1.4 m away
/// (hanging upside down over the hand). Now the two hands mirror each other.
#[test]
fn objects_carried_by_a_handle_hang_from_either_hand() {
    for object in ["suitcase", "toolbox", "backpack"] {
        let mut worst = Vec::new();
        for hand in ["left", "right"] {
            let case = run(
                object,
                &format!(
                    r#"[{{"type":"pick_up","hands":"{hand}"}},
                        {{"type":"carry","hands":"{hand}","direction":"forward","distance_m":2.0}}]"#
                ),
                |_| {},
            );
            assert_eq!(
                case.out.grasps.len(),
                1,
                "{object} {hand}: {:?}",
                case.out.grasps
            );
            let grip = &case.out.grasps[0];
            // From a third of a second after the grip (the lift lags the hand at first) to the end.
            let (turned, off) = (grip.start_frame + 10
                ..grip.end_frame.min(case.motion.frame_count()))
                .map(|f| {
                    let (sim, motion) = (
                        case.out.world_from_object[f],
                        case.motion.intended_world_from_object[f],
                    );
                    (
                        sim.rotation.angle_between(motion.rotation).to_degrees(),
                        sim.translation.distance(motion.translation),
                    )
                })
                .fold((0.0f32, 0.0f32), |(r, d), (a, b)| (r.max(a), d.max(b)));
            assert!(
                turned < 70.0 && off < 0.35,
                "{object} {hand}: {turned} degrees and {off} m from the motion's"
            );
            worst.push(turned);
        }
        // The hands mirror each other.
        assert!((worst[0] - worst[1]).abs() < 15.0, "{object}: {worst:?}");
    }
}

/// An object carried by its handle hangs clear of the legs, with either hand. Only the gripping
/// hand collides with it (`ContactParts::Intended`), so a thigh would walk through it: hung 20 cm
/// out, the simulated objects did (0.4 to 1.3% of their surface inside the body on a carry, the
/// toolbox's test split 2.4%), from 25 cm they do not: at most 0.12% (the suitcase in the left
/// hand, the knee grazing it by 11 mm; 0.02% before its centre of mass went low), and the
/// toolbox 0.10%.
#[test]
fn objects_carried_by_a_handle_hang_clear_of_the_legs() {
    for object in ["suitcase", "toolbox", "backpack"] {
        for hand in ["left", "right"] {
            let case = run(
                object,
                &format!(
                    r#"[{{"type":"approach"}},{{"type":"pick_up","hands":"{hand}"}},
                        {{"type":"carry","hands":"{hand}","direction":"forward","distance_m":2.0}}]"#
                ),
                |_| {},
            );
            let grip = case.out.grasps.first().cloned();
            let grip = grip.unwrap_or_else(|| panic!("{object} {hand}: no grip"));
            let samples = case.object.sample_points();
            let (mut inside, mut total) = (0usize, 0usize);
            for f in grip.start_frame..grip.end_frame.min(case.motion.frame_count()) {
                let joints = case.body.forward_kinematics(&case.motion.poses[f]);
                let sdf = case.body.posed_sdf(&joints).unwrap();
                let world_from_object = case.out.world_from_object[f];
                inside += samples
                    .iter()
                    .filter(|p| sdf.contains(world_from_object.transform_point(**p)))
                    .count();
                total += samples.len();
            }
            let pct = 100.0 * inside as f32 / total.max(1) as f32;
            assert!(
                pct < 0.2,
                "{object} {hand}: {pct:.3}% of it inside the body"
            );
        }
    }
}

/// Every catalogue object left alone on the floor for 10 s, the longest sequence, stays where it
/// is and upright at every frame: the data's objects only move when the human moves them.
/// - The backpack, with its rounded bottom, fell over until its centre of mass was put near the
///   bottom, where a bag's load settles (it settles 12° off upright, rocking to 17° first).
/// - The suitcase's bottom bulges, and at uniform density it rocked by up to 11° and fell over
///   after 6 s (17 of the 20 walks past it in `gen --seed 0`); the floor lamp, its mass in its
///   shade, crept over and fell (11 of its 28). Both now carry their mass low.
///
/// Left: objects resting on a convex decomposition creep (solver jitter): here the white chair
/// 4.5 cm in the 10 s; in the data, walked past, the recycling bin up to 10.5 cm (`disturbed`).
#[test]
fn every_object_left_alone_stays_put() {
    let dir = default_assets_dir();
    let body = load_body(&dir).unwrap();
    let colliders = BodyColliders::new(&body).unwrap();
    let mut failures = Vec::new();
    for category in interdreamer_core::object::CATEGORIES.iter() {
        let object = load_object(&dir.join("objects"), category.id).unwrap();
        let motion = motion_for(&body, &object, r#"[{"type":"idle","duration_s":10.0}]"#, 3);
        let out = simulate_default(&body, &colliders, &object, &motion);
        let first = out.world_from_object[0];
        let moved = |f: usize| {
            first
                .translation
                .distance(out.world_from_object[f].translation)
        };
        let (after_3s, after_10s) = (moved(90), moved(motion.frame_count() - 1));
        let lowest_up = lowest_up(&out.world_from_object);
        if after_3s > 0.03 || after_10s > 0.05 || lowest_up < 20f32.to_radians().cos() {
            failures.push(format!(
                "{}: moved {after_3s:.3} m in 3 s, {after_10s:.3} m in 10 s, lowest up {lowest_up:.3}",
                category.id
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// A keyboard (3 cm tall) and a rolled yoga mat (14 cm) lie on the floor, below where squatting
/// and bending bring the hands: every generated pick-up of a keyboard failed to grip. The reach
/// now tilts the pelvis forward, and the object is gripped and lifted.
#[test]
fn objects_on_the_floor_are_reached_and_gripped() {
    for object in ["keyboard", "yogamat"] {
        for seed in [1u64, 7] {
            let case = run_seeded(
                object,
                r#"[{"type":"approach"},{"type":"pick_up","hands":"both"},
                    {"type":"carry","hands":"both","direction":"forward","distance_m":1.0}]"#,
                seed,
                |_| {},
            );
            assert!(!case.out.grasps.is_empty(), "{object} seed {seed}: no grip");
            let lifted = highest_lift(&case, 0..case.motion.frame_count());
            assert!(lifted > 0.3, "{object} seed {seed}: lifted only {lifted} m");
        }
    }
}
