//! World-model features, rollout and evaluation: exact target round trips, invariance of the
//! canonical frame to where the scene happens, the paper's contact-vertex selection, the rollout
//! loop (an oracle predictor reproduces the truth, a frozen one does not) and the metrics.

use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, Pose};
use interdreamer_core::dataset::{FORMAT, HoiSequence, SequenceInfo, Source};
use interdreamer_core::geometry::RigidTransform;
use interdreamer_core::motion::{HumanMotion, ObjectSpec, Rig, synthesize};
use interdreamer_core::object::{ObjectModel, by_id};
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::world::eval::{
    EvalModel, Reference, ReferencePredictor, centroid_in_object, evaluate_sequence,
    evaluate_sequence_with_truth, rotation_error, translation_error,
};
use interdreamer_core::world::points::MARKER_COUNT;
use interdreamer_core::world::{
    ActionPoints, ActionVariant, CONTACT_RADIUS, CONTACT_SPACING, MAX_CONTACT_VERTICES, ModelShape,
    RolloutError, StepInput, StepPredictor, TRANSLATION_SCALE, decode_future, encode_step,
    encode_target, rollout,
};

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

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

/// A carry: the synthesiser's intended object path serves as the "true" object motion.
fn carry(body: &BodyModel) -> HumanMotion {
    let plan = plan_builtin("a person picks up the small box and carries it forward 1 metre")
        .expect("plans");
    let rig = Rig::for_body(body).expect("rig");
    let spec = ObjectSpec::from_category(by_id("boxsmall").expect("category"));
    synthesize(&plan, &rig, &spec, 7).expect("synthesises")
}

fn sequence(motion: &HumanMotion) -> HoiSequence {
    let frames = motion.poses.len();
    HoiSequence {
        info: SequenceInfo {
            format: FORMAT.into(),
            id: "000000".into(),
            prompt: String::new(),
            plan: serde_json::Value::Null,
            category: "boxsmall".into(),
            action: "carry".into(),
            seed: 7,
            split: "test".into(),
            holdout: "none".into(),
            fps: 30,
            frames,
            source: Source::Simulated,
            contact_threshold_m: 0.02,
        },
        poses: motion.poses.clone(),
        world_from_object: motion.intended_world_from_object.clone(),
        human_contacts: (0..frames)
            .map(|f| {
                if motion
                    .contacts
                    .iter()
                    .any(|c| (c.start_frame..c.end_frame).contains(&f))
                {
                    vec![1]
                } else {
                    Vec::new()
                }
            })
            .collect(),
        object_contacts: vec![Vec::new(); frames],
    }
}

/// The frame in the middle of the first hold.
fn held_frame(motion: &HumanMotion) -> usize {
    let c = motion.contacts.first().expect("a contact");
    (c.start_frame + c.end_frame) / 2
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn targets_decode_to_the_poses_they_encode() {
    let shape = ModelShape::ROLLOUT;
    let canonical = RigidTransform::new(Quat::from_rotation_y(0.7), Vec3::new(1.0, 0.2, -2.0));
    let future: Vec<RigidTransform> = (0..shape.future)
        .map(|k| {
            let a = k as f32 * 0.1;
            RigidTransform::new(
                Quat::from_axis_angle(Vec3::new(0.3, 1.0, 0.1).normalize(), 0.7 + a),
                Vec3::new(1.0 + a, 0.2 + 0.5 * a, -2.0),
            )
        })
        .collect();
    // A prior that moves away from the canonical frame, as a held object's does.
    let prior: Vec<RigidTransform> = (0..shape.future)
        .map(|k| {
            RigidTransform::new(
                Quat::from_rotation_x(0.1 * k as f32),
                Vec3::Y * (0.02 * k as f32),
            )
            .mul(&canonical)
        })
        .collect();
    let target = encode_target(shape, &prior, &future).unwrap();
    assert_eq!(target.len(), shape.outputs());
    let back = decode_future(shape, &prior, &target).unwrap();
    for (a, b) in future.iter().zip(&back) {
        assert!(a.translation.distance(b.translation) < 1e-5);
        assert!(rotation_error(a.rotation, b.rotation) < 1e-5);
    }
    // Wrong lengths and degenerate outputs are errors, not panics.
    assert!(decode_future(shape, &prior, &target[1..]).is_err());
    assert!(decode_future(shape, &prior[1..], &target).is_err());
    assert!(decode_future(shape, &prior, &vec![0.0; shape.outputs()]).is_err());
    assert!(decode_future(shape, &prior, &vec![f32::NAN; shape.outputs()]).is_err());
    assert!(encode_target(shape, &prior, &future[1..]).is_err());
    assert!(encode_target(shape, &prior[1..], &future).is_err());
}

#[test]
fn reference_predictors_keep_the_last_pose_or_the_last_velocity() {
    let shape = ModelShape::ROLLOUT;
    let body = body();
    let object = object("boxsmall");
    let spin = Quat::from_axis_angle(Vec3::new(0.2, 1.0, -0.3).normalize(), 0.05);
    let truth: Vec<RigidTransform> = (0..shape.history + shape.future)
        .map(|k| {
            let k = k as f32;
            RigidTransform::new(
                Quat::from_axis_angle(spin.to_axis_angle().0, spin.to_axis_angle().1 * k)
                    * Quat::from_rotation_y(0.4),
                Vec3::new(0.5 + 0.03 * k, 0.2 + 0.01 * k, -1.0 - 0.02 * k),
            )
        })
        .collect();
    let points = ActionPoints::new(ActionVariant::NoAction, &body, &[]).unwrap();
    let t = shape.history - 1;
    let input = encode_step(shape, &object, &points, &truth[..shape.history], t).unwrap();
    let run = |reference| {
        let p = ReferencePredictor { reference, shape };
        decode_future(shape, &input.world_from_prior, &p.predict(&input).unwrap()).unwrap()
    };
    for (pose, want) in run(Reference::ConstantVelocity)
        .iter()
        .zip(&truth[shape.history..])
    {
        assert!(pose.translation.distance(want.translation) < 1e-4);
        assert!(rotation_error(pose.rotation, want.rotation) < 1e-4);
    }
    let last = truth[shape.history - 1];
    for pose in run(Reference::Still) {
        assert!(pose.translation.distance(last.translation) < 1e-5);
        assert!(rotation_error(pose.rotation, last.rotation) < 1e-5);
    }
}

/// Moves a pose by a world-frame rigid motion (rotation about the world origin, then shift).
fn move_pose(body: &BodyModel, pose: &Pose, world: &RigidTransform) -> Pose {
    let rest_pelvis = body.skeleton.rest_joints[0];
    let pelvis = rest_pelvis + pose.root_translation;
    let mut out = *pose;
    out.local_rotations[0] = world.rotation * pose.local_rotations[0];
    out.root_translation = world.transform_point(pelvis) - rest_pelvis;
    out
}

#[test]
fn features_do_not_depend_on_where_the_scene_is_or_which_way_it_faces() {
    let body = body();
    let motion = carry(&body);
    let object = object("boxsmall");
    let t = held_frame(&motion);
    let world = RigidTransform::new(Quat::from_rotation_y(2.1), Vec3::new(3.0, 0.0, -1.5));
    let moved_poses: Vec<Pose> = motion
        .poses
        .iter()
        .map(|p| move_pose(&body, p, &world))
        .collect();
    for shape in [ModelShape::INITIAL, ModelShape::ROLLOUT] {
        for variant in ActionVariant::ALL {
            let points = ActionPoints::new(variant, &body, &motion.poses).unwrap();
            let moved = ActionPoints::new(variant, &body, &moved_poses).unwrap();
            let past = &motion.intended_world_from_object[t + 1 - shape.history..=t];
            let moved_past: Vec<RigidTransform> = past.iter().map(|p| world.mul(p)).collect();
            let a = encode_step(shape, &object, &points, past, t).unwrap();
            let b = encode_step(shape, &object, &moved, &moved_past, t).unwrap();
            assert_eq!(a.object.len(), shape.object_features());
            assert_eq!(a.vertices.len(), a.n * shape.vertex_features());
            assert_eq!(a.point_ids, b.point_ids, "{variant:?}");
            assert!(max_abs_diff(&a.object, &b.object) < 1e-4, "{variant:?}");
            assert!(max_abs_diff(&a.vertices, &b.vertices) < 2e-3, "{variant:?}");
        }
    }
}

#[test]
fn each_variant_shows_its_own_points_and_contact_vertices_are_the_near_ones_kept_apart() {
    let body = body();
    let motion = carry(&body);
    let object = object("boxsmall");
    let shape = ModelShape::ROLLOUT;
    let t = held_frame(&motion);
    let past = &motion.intended_world_from_object[t + 1 - shape.history..=t];
    let count = |variant| {
        let points = ActionPoints::new(variant, &body, &motion.poses).unwrap();
        encode_step(shape, &object, &points, past, t).unwrap()
    };
    assert_eq!(count(ActionVariant::NoAction).n, 0);
    assert_eq!(count(ActionVariant::Markers).n, MARKER_COUNT);
    assert_eq!(count(ActionVariant::RawMotion).n, 24);

    let points = ActionPoints::new(ActionVariant::ContactVertices, &body, &motion.poses).unwrap();
    let step = encode_step(shape, &object, &points, past, t).unwrap();
    assert!(
        step.n >= 4 && step.n <= MAX_CONTACT_VERTICES,
        "{} contact vertices",
        step.n
    );
    let now = points.at(t as isize);
    let object_from_world = past[shape.history - 1].inverse();
    for (k, &i) in step.point_ids.iter().enumerate() {
        let d = object
            .signed_distance(object_from_world.transform_point(now[i]))
            .abs();
        // Near now or in an earlier past frame, or arriving: near the last known pose in a
        // future frame. The prior may attach only the first kind.
        let near_before = (0..shape.history).any(|h| {
            let p = points.at((t + 1 - shape.history + h) as isize)[i];
            object
                .signed_distance(past[h].inverse().transform_point(p))
                .abs()
                <= CONTACT_RADIUS
        });
        let arriving = (1..=shape.future).any(|f| {
            let p = points.at((t + f) as isize)[i];
            object
                .signed_distance(object_from_world.transform_point(p))
                .abs()
                <= CONTACT_RADIUS
        });
        assert!(d <= CONTACT_RADIUS || near_before || arriving);
        if step.prior_point_ids.contains(&i) {
            assert!(
                d <= CONTACT_RADIUS || near_before,
                "vertex {i} is only arriving"
            );
        }
        for &j in &step.point_ids[..k] {
            assert!(now[i].distance(now[j]) >= CONTACT_SPACING - 1e-6);
        }
        // The row's "vector to the surface" points from the vertex to the object.
        let row = &step.vertices[k * shape.vertex_features()..(k + 1) * shape.vertex_features()];
        let to_surface = Vec3::from_slice(&row[3 * (shape.history + shape.future) + 3..][..3]);
        assert!((to_surface.length() / TRANSLATION_SCALE - d).abs() < 2e-3);
    }
    // Before the approach nothing touches the box: no contact vertices (the no-contact case).
    let past0 = &motion.intended_world_from_object[0..shape.history];
    let step0 = encode_step(shape, &object, &points, past0, shape.history - 1).unwrap();
    assert_eq!(step0.n, 0);
    assert!(step0.vertices.is_empty());
    // Bad windows are errors.
    assert!(encode_step(shape, &object, &points, &past[1..], t).is_err());
    assert!(encode_step(shape, &object, &points, past, motion.poses.len() + 5).is_err());
}

/// Predicts the true future of `truth` (looked up by frame): rolling out with it must
/// reproduce the truth.
struct Oracle<'a> {
    shape: ModelShape,
    truth: &'a [RigidTransform],
}

impl StepPredictor for Oracle<'_> {
    fn shape(&self) -> ModelShape {
        self.shape
    }
    fn predict(&self, input: &StepInput) -> Result<Vec<f32>, RolloutError> {
        let last = self.truth.len() - 1;
        let future: Vec<RigidTransform> = (1..=self.shape.future)
            .map(|k| self.truth[(input.frame + k).min(last)])
            .collect();
        Ok(encode_target(self.shape, &input.world_from_prior, &future)?)
    }
}

/// Predicts that the object stays where it is.
struct Frozen(ModelShape);

impl StepPredictor for Frozen {
    fn shape(&self) -> ModelShape {
        self.0
    }
    fn predict(&self, input: &StepInput) -> Result<Vec<f32>, RolloutError> {
        let here = vec![input.world_from_canonical; self.0.future];
        Ok(encode_target(self.0, &input.world_from_prior, &here)?)
    }
}

/// Trans. Err measures the object's centroid, as InterDiff's does on BEHAVE's centred templates:
/// a ball turned about its centre has not moved, though its bottom origin has.
#[test]
fn translation_error_is_measured_at_the_centroid() {
    let ball = object("yogaball");
    let c = centroid_in_object(&ball);
    assert!(
        c.x.abs() < 0.01 && c.z.abs() < 0.01 && (c.y - 0.325).abs() < 0.02,
        "the yoga ball's centroid is at {c}"
    );
    let truth = RigidTransform::new(Quat::from_rotation_y(0.3), Vec3::new(1.0, 0.0, 2.0));
    let turn = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
    // Turned a quarter about its centre: the same centroid, an origin 0.46 m away.
    let about_centre = RigidTransform::new(truth.rotation * turn, Vec3::ZERO);
    let about_centre = RigidTransform::new(
        about_centre.rotation,
        truth.transform_point(c) - about_centre.rotation * c,
    );
    assert!(translation_error(&about_centre, &truth, c) < 1e-5);
    assert!(about_centre.translation.distance(truth.translation) > 0.4);
    // Moved 5 cm: 5 cm wherever it is measured.
    let moved = RigidTransform::new(
        truth.rotation,
        truth.translation + Vec3::new(0.0, 0.0, 0.05),
    );
    assert!((translation_error(&moved, &truth, c) - 0.05).abs() < 1e-5);
}

#[test]
fn rollout_follows_its_predictor_and_evaluation_scores_it() {
    let body = body();
    let motion = carry(&body);
    let object = object("boxsmall");
    let truth = &motion.intended_world_from_object;
    let points = ActionPoints::new(ActionVariant::ContactVertices, &body, &motion.poses).unwrap();
    let t0 = held_frame(&motion);
    let initial = Oracle {
        shape: ModelShape::INITIAL,
        truth,
    };
    let model = Oracle {
        shape: ModelShape::ROLLOUT,
        truth,
    };
    // From a single known pose: the initial model runs first, then the rollout model.
    let out = rollout(
        Some(&initial),
        &model,
        &object,
        &points,
        &truth[t0..=t0],
        t0,
        30,
    )
    .unwrap();
    assert_eq!(out.len(), 30);
    for (k, p) in out.iter().enumerate() {
        assert!(p.translation.distance(truth[t0 + 1 + k].translation) < 1e-4);
    }
    // Without an initial model a single pose is not enough.
    assert!(rollout(None, &model, &object, &points, &truth[t0..=t0], t0, 30).is_err());

    let seq = sequence(&motion);
    let frozen = Frozen(ModelShape::ROLLOUT);
    let models = [
        EvalModel {
            variant: ActionVariant::ContactVertices,
            model: &model,
        },
        EvalModel {
            variant: ActionVariant::NoAction,
            model: &frozen,
        },
    ];
    let scores = evaluate_sequence(&seq, &body, &object, &models, 30).unwrap();
    assert_eq!(scores.len(), 2);
    assert!(!scores[0].is_empty() && scores[0].len() == scores[1].len());
    let mean = |s: &[interdreamer_core::world::eval::WindowScore]| {
        s.iter().map(|w| w.trans_err_mm).sum::<f32>() / s.len() as f32
    };
    assert!(
        mean(&scores[0]) < 0.1,
        "oracle error {} mm",
        mean(&scores[0])
    );
    assert!(
        mean(&scores[1]) > 50.0,
        "frozen error {} mm",
        mean(&scores[1])
    );
    assert!(
        scores[0]
            .iter()
            .all(|w| w.rot_err < 1e-3 && w.pene_pct >= 0.0)
    );
    // The truth scored as a prediction: the same windows, no error, and the oracle's Pene.
    let (again, truth_scores) =
        evaluate_sequence_with_truth(&seq, &body, &object, &models, 30).unwrap();
    assert_eq!(again, scores);
    assert_eq!(truth_scores.len(), scores[0].len());
    for (t, o) in truth_scores.iter().zip(&scores[0]) {
        assert_eq!((t.trans_err_mm, t.rot_err), (0.0, 0.0));
        assert!(
            (t.pene_pct - o.pene_pct).abs() < 0.5,
            "truth {} % vs oracle {} %",
            t.pene_pct,
            o.pene_pct
        );
    }
}

#[test]
fn penetration_counts_object_points_inside_the_body() {
    use interdreamer_core::world::eval::penetration_pct;
    let body = body();
    let object = object("boxsmall");
    let joints = body.forward_kinematics(&Pose::rest());
    let sdf = body.posed_sdf(&joints).unwrap();
    let samples = object.sample_points();
    let pelvis = body.skeleton.rest_joints[0];
    // A small box centred on the pelvis: its lower half is inside the torso.
    let size = object.size();
    let at_pelvis = RigidTransform::from_translation(pelvis - Vec3::new(0.0, size.y / 2.0, 0.0));
    let inside = penetration_pct(&sdf, &at_pelvis, &samples);
    assert!(inside > 5.0, "{inside}% inside");
    // The same points agree with the signed distance.
    let by_distance = samples
        .iter()
        .filter(|p| sdf.signed_distance(at_pelvis.transform_point(**p)) < 0.0)
        .count() as f32
        * 100.0
        / samples.len() as f32;
    assert!((inside - by_distance).abs() < 1e-3);
    let away = RigidTransform::from_translation(Vec3::new(2.0, 0.0, 0.0));
    assert_eq!(penetration_pct(&sdf, &away, &samples), 0.0);
}

/// The body, the small box, the carry and the carry's contact-mesh vertices.
struct CarryScene {
    body: BodyModel,
    object: ObjectModel,
    motion: HumanMotion,
    points: ActionPoints,
}

fn carry_scene() -> CarryScene {
    let body = body();
    let motion = carry(&body);
    let points = ActionPoints::new(ActionVariant::ContactVertices, &body, &motion.poses).unwrap();
    CarryScene {
        body,
        object: object("boxsmall"),
        motion,
        points,
    }
}

/// Just before the hands reach the box, the step already shows the network the hand vertices
/// its known future motion brings to the box, while the prior, which attaches only vertices that
/// touched the box in the past, keeps it where it is; once the hands are on it, the prior has
/// candidates and the step shows vertices.
#[test]
fn contact_vertices_include_the_arriving_hand_but_the_prior_attaches_only_past_contacts() {
    let shape = ModelShape::ROLLOUT;
    let CarryScene {
        object,
        motion,
        points,
        ..
    } = carry_scene();
    let truth = &motion.intended_world_from_object;
    let step_at = |t: usize| {
        encode_step(
            shape,
            &object,
            &points,
            &truth[t + 1 - shape.history..=t],
            t,
        )
        .unwrap()
    };
    let first_contact = (shape.history - 1..held_frame(&motion))
        .find(|&t| !step_at(t).prior_point_ids.is_empty())
        .expect("the hands reach the box before it is held");
    let before = step_at(first_contact - 1);
    assert!(before.prior_point_ids.is_empty());
    assert!(before.n > 0, "no arriving vertex one frame before contact");
    let now_from_world = truth[first_contact - 1].inverse();
    for &i in &before.point_ids {
        let nearest = (1..=shape.future)
            .map(|f| {
                let p = points.at((first_contact - 1 + f) as isize)[i];
                object
                    .signed_distance(now_from_world.transform_point(p))
                    .abs()
            })
            .fold(f32::INFINITY, f32::min);
        assert!(
            nearest <= CONTACT_RADIUS,
            "vertex {i} never comes near: {nearest} m"
        );
    }
    for prior in &before.world_from_prior {
        assert!(
            prior
                .translation
                .distance(before.world_from_canonical.translation)
                < 1e-6
        );
        assert!(rotation_error(prior.rotation, before.world_from_canonical.rotation) < 1e-6);
    }
    let held = step_at(held_frame(&motion));
    assert!(!held.prior_point_ids.is_empty());
    let shown = held.point_ids.len();
    assert!(shown <= MAX_CONTACT_VERTICES && shown >= held.prior_point_ids.len().min(4));
}

/// The kinematic prior: mid-carry the hands' contact vertices are attached and carry the box
/// where the synthesiser's path takes it (within a few millimetres over the whole future window);
/// before any contact nothing is attached and the prior is the box staying put. The
/// contact-prior reference, which always outputs "no correction", rolls the carry out far better
/// than the box standing still.
#[test]
fn the_prior_carries_a_held_object_with_its_contact_vertices() {
    let shape = ModelShape::ROLLOUT;
    let CarryScene {
        body,
        object,
        motion,
        points,
    } = carry_scene();
    let truth = &motion.intended_world_from_object;
    let t = held_frame(&motion);
    let past = &truth[t + 1 - shape.history..=t];
    let step = encode_step(shape, &object, &points, past, t).unwrap();
    assert!(step.n > 0, "no contact vertices mid-carry");
    let attached = interdreamer_core::world::prior::attached_points(
        &object,
        &points,
        &step.prior_point_ids,
        past,
        t,
    );
    assert!(attached.len() >= 3, "{} attached points", attached.len());
    let moved = truth[t]
        .translation
        .distance(truth[t + shape.future].translation);
    assert!(moved > 0.05, "the box moves only {moved} m in the window");
    for (k, prior) in step.world_from_prior.iter().enumerate() {
        let want = truth[t + 1 + k];
        assert!(
            prior.translation.distance(want.translation) < 0.005,
            "frame +{}: prior {:?} vs path {:?}",
            k + 1,
            prior.translation,
            want.translation
        );
        assert!(
            // 0.015 rad turns the box's corners, 0.2 m from its centre, by 3 mm.
            rotation_error(prior.rotation, want.rotation) < 0.015,
            "frame +{}: rotation error {}",
            k + 1,
            rotation_error(prior.rotation, want.rotation)
        );
    }

    // Before the reach: nothing attached, so the prior is the last known pose.
    let early = shape.history + 2;
    let step = encode_step(
        shape,
        &object,
        &points,
        &truth[early + 1 - shape.history..=early],
        early,
    )
    .unwrap();
    assert!(step.world_from_prior.iter().all(|p| *p == truth[early]));

    // The contact prior alone against standing still, over the same rollout.
    let seq = sequence(&motion);
    let still = ReferencePredictor {
        reference: Reference::Still,
        shape,
    };
    let prior = ReferencePredictor {
        reference: Reference::ContactPrior,
        shape,
    };
    let scores = evaluate_sequence(
        &seq,
        &body,
        &object,
        &[
            EvalModel {
                variant: Reference::Still.variant(),
                model: &still,
            },
            EvalModel {
                variant: Reference::ContactPrior.variant(),
                model: &prior,
            },
        ],
        30,
    )
    .unwrap();
    let mean = |k: usize| {
        let s = &scores[k];
        s.iter().map(|w| w.trans_err_mm).sum::<f32>() / s.len() as f32
    };
    assert!(
        mean(1) < 0.5 * mean(0),
        "contact prior {} mm vs still {} mm",
        mean(1),
        mean(0)
    );
}
