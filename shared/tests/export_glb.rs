//! GLB export: a well-formed binary glTF whose skin, evaluated the way glTF viewers do (node
//! TRS from the animation, parent-first globals, joint matrix = global × inverse bind), puts the
//! body's vertices where the core's own skinning does, frame by frame, and whose object node
//! follows the object's path.

use glam::{Mat4, Quat, Vec3, Vec4};
use interdreamer_core::body::{BodyModel, JOINT_COUNT, PARENTS};
use interdreamer_core::export::{ExportError, sequence_to_glb};
use interdreamer_core::object::ObjectModel;
use interdreamer_core::pipeline::synthesize_motion;
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::sequence::{Generator, Sequence};
use serde_json::Value;

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn object(id: &str) -> ObjectModel {
    let path = format!(
        "{}/../static/assets/objects/{id}.idob",
        env!("CARGO_MANIFEST_DIR")
    );
    ObjectModel::builtin(id, &std::fs::read(path).unwrap()).unwrap()
}

fn sequence(body: &BodyModel, text: &str) -> (Sequence, ObjectModel) {
    let plan = plan_builtin(text).unwrap();
    let object = object(plan.object_id());
    let motion = synthesize_motion(&plan, body, Some(&object), 2).unwrap();
    let generator = Generator {
        name: "test".into(),
        version: "test".into(),
        object_motion: "intended".into(),
        initial_object_pose: None,
    };
    let seq = Sequence::from_motion(text, 2, &plan, &motion, &body.name, generator).unwrap();
    (seq, object)
}

/// The JSON and BIN chunks of a GLB, checking its framing.
fn chunks(glb: &[u8]) -> (Value, &[u8]) {
    let u32_at = |o: usize| u32::from_le_bytes(glb[o..o + 4].try_into().unwrap()) as usize;
    assert_eq!(&glb[..4], b"glTF");
    assert_eq!(u32_at(4), 2);
    assert_eq!(u32_at(8), glb.len());
    let json_len = u32_at(12);
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let json: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin_len = u32_at(bin_at);
    assert_eq!(&glb[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(bin_at + 8 + bin_len, glb.len());
    (json, &glb[bin_at + 8..])
}

/// The floats of accessor `i`.
fn floats(doc: &Value, bin: &[u8], i: usize) -> Vec<f32> {
    let a = &doc["accessors"][i];
    assert_eq!(a["componentType"], 5126);
    let view = &doc["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let offset = view["byteOffset"].as_u64().unwrap() as usize;
    let len = view["byteLength"].as_u64().unwrap() as usize;
    bin[offset..offset + len]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn sampled(doc: &Value, bin: &[u8], node: usize, path: &str, frame: usize) -> Vec<f32> {
    let anim = &doc["animations"][0];
    let channel = anim["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["target"]["node"] == node && c["target"]["path"] == path)
        .unwrap_or_else(|| panic!("no {path} channel for node {node}"));
    let sampler = &anim["samplers"][channel["sampler"].as_u64().unwrap() as usize];
    let output = floats(doc, bin, sampler["output"].as_u64().unwrap() as usize);
    let width = if path == "rotation" { 4 } else { 3 };
    output[frame * width..(frame + 1) * width].to_vec()
}

#[test]
fn the_glb_skin_and_animation_reproduce_the_sequence() {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let (seq, object) = sequence(
        &body,
        "A person picks up the small box with both hands and puts it down.",
    );
    let glb = sequence_to_glb(&seq, &body, Some(&object)).unwrap();
    let (doc, bin) = chunks(&glb);
    assert_eq!(doc["asset"]["version"], "2.0");
    assert_eq!(
        doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
        bin.len()
    );
    for view in doc["bufferViews"].as_array().unwrap() {
        let offset = view["byteOffset"].as_u64().unwrap() as usize;
        assert_eq!(offset % 4, 0);
        assert!(offset + view["byteLength"].as_u64().unwrap() as usize <= bin.len());
    }
    assert_eq!(doc["nodes"].as_array().unwrap().len(), JOINT_COUNT + 2);
    assert_eq!(
        doc["skins"][0]["joints"].as_array().unwrap().len(),
        JOINT_COUNT
    );
    let anim = &doc["animations"][0];
    assert_eq!(anim["channels"].as_array().unwrap().len(), JOINT_COUNT + 3);
    let times = floats(
        &doc,
        bin,
        anim["samplers"][0]["input"].as_u64().unwrap() as usize,
    );
    assert_eq!(times.len(), seq.frame_count());
    assert!(times.windows(2).all(|w| w[1] > w[0]), "strictly increasing");
    assert!((times[30] - 1.0).abs() < 1e-6, "30 fps");

    // Evaluate the skin as a glTF viewer does, at a few frames, against the core's skinning.
    let prim = &doc["meshes"][0]["primitives"][0];
    let positions = floats(
        &doc,
        bin,
        prim["attributes"]["POSITION"].as_u64().unwrap() as usize,
    );
    let weights = floats(
        &doc,
        bin,
        prim["attributes"]["WEIGHTS_0"].as_u64().unwrap() as usize,
    );
    let joints_view = &doc["bufferViews"][doc["accessors"]
        [prim["attributes"]["JOINTS_0"].as_u64().unwrap() as usize]["bufferView"]
        .as_u64()
        .unwrap() as usize];
    let jo = joints_view["byteOffset"].as_u64().unwrap() as usize;
    let joints = &bin[jo..jo + joints_view["byteLength"].as_u64().unwrap() as usize];
    let ibms = floats(
        &doc,
        bin,
        doc["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize,
    );
    let count = body.render.vertex_count();
    assert_eq!(positions.len(), count * 3);
    for f in [0, seq.frame_count() / 2, seq.frame_count() - 1] {
        let mut globals = [Mat4::IDENTITY; JOINT_COUNT];
        for j in 0..JOINT_COUNT {
            let node = &doc["nodes"][j];
            let t: Vec<f32> = if j == 0 {
                sampled(&doc, bin, 0, "translation", f)
            } else {
                node["translation"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap() as f32)
                    .collect()
            };
            let r = sampled(&doc, bin, j, "rotation", f);
            let local = Mat4::from_rotation_translation(
                Quat::from_xyzw(r[0], r[1], r[2], r[3]),
                Vec3::new(t[0], t[1], t[2]),
            );
            globals[j] = match PARENTS[j] {
                None => local,
                Some(p) => globals[p] * local,
            };
        }
        let matrices: Vec<Mat4> = (0..JOINT_COUNT)
            .map(|j| {
                globals[j] * Mat4::from_cols_array(ibms[j * 16..(j + 1) * 16].try_into().unwrap())
            })
            .collect();
        let pose = seq.pose(f).unwrap();
        let core_joints = body.forward_kinematics(&pose);
        let mut worst: f32 = 0.0;
        for v in (0..count).step_by(97) {
            let p = Vec4::new(
                positions[v * 3],
                positions[v * 3 + 1],
                positions[v * 3 + 2],
                1.0,
            );
            let mut q = Vec4::ZERO;
            for k in 0..4 {
                q += weights[v * 4 + k] * (matrices[joints[v * 4 + k] as usize] * p);
            }
            let expected = body.render.skin_vertex(&core_joints, v).unwrap();
            worst = worst.max(q.truncate().distance(expected));
        }
        assert!(worst < 1e-4, "frame {f}: a vertex is {worst} m off");
        // The object node follows the path.
        let t = sampled(&doc, bin, JOINT_COUNT + 1, "translation", f);
        let path = seq.world_from_object(f).unwrap();
        assert!(Vec3::new(t[0], t[1], t[2]).distance(path.translation) < 1e-6);
        let r = sampled(&doc, bin, JOINT_COUNT + 1, "rotation", f);
        assert!(
            (Quat::from_xyzw(r[0], r[1], r[2], r[3]).dot(path.rotation.normalize())).abs()
                > 0.99999
        );
    }
    // Weights are normalised and rotations unit length (the validator checks both).
    for w in weights.chunks_exact(4) {
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
}

#[test]
fn a_sequence_of_another_object_is_refused() {
    let body = BodyModel::from_bytes(BODY).unwrap();
    let (seq, _) = sequence(&body, "A person picks up the small box with both hands.");
    let other = object("basketball");
    assert!(matches!(
        sequence_to_glb(&seq, &body, Some(&other)),
        Err(ExportError::Input(m)) if m.contains("basketball")
    ));
}

#[test]
fn the_bvh_plays_back_the_same_joint_positions() {
    use interdreamer_core::export::sequence_to_bvh;
    use interdreamer_core::motion::import::bvh;
    let body = BodyModel::from_bytes(BODY).unwrap();
    let (seq, _) = sequence(
        &body,
        "A person picks up the small box with both hands and puts it down.",
    );
    let text = sequence_to_bvh(&seq, &body).unwrap();
    // Our own BVH parser (which follows the format's rules) reads it back.
    let parsed = bvh::parse(&text).unwrap();
    assert_eq!(parsed.frame_count(), seq.frame_count());
    let mut worst: f32 = 0.0;
    for f in [0, seq.frame_count() / 3, seq.frame_count() - 1] {
        let positions = parsed.world_positions(f).unwrap();
        let joints = body.forward_kinematics(&seq.pose(f).unwrap());
        for (j, name) in interdreamer_core::body::JOINT_NAMES.iter().enumerate() {
            let i = parsed
                .joint_index(name)
                .unwrap_or_else(|| panic!("{name} in the BVH"));
            worst = worst.max((positions[i] / 100.0).distance(joints.world_positions[j]));
        }
    }
    assert!(worst < 1e-4, "a joint is {worst} m off");
}

#[test]
fn the_npz_holds_the_poses_translation_and_object_path_by_amass_and_behave_names() {
    use interdreamer_core::dataset::hoi::from_axis_angle;
    use interdreamer_core::dataset::npz::Npz;
    use interdreamer_core::export::sequence_to_npz;
    let body = BodyModel::from_bytes(BODY).unwrap();
    let (seq, _) = sequence(
        &body,
        "A person lifts the small box and carries it to the left.",
    );
    let bytes = sequence_to_npz(&seq).unwrap();
    let mut npz = Npz::new(&bytes).unwrap();
    let poses = npz.array("poses").unwrap();
    let trans = npz.array("trans").unwrap();
    let angles = npz.array("obj_angles").unwrap();
    let obj_trans = npz.array("obj_trans").unwrap();
    let t = seq.frame_count();
    assert_eq!(poses.shape, [t, 72]);
    assert_eq!(trans.shape, [t, 3]);
    assert_eq!(angles.shape, [t, 3]);
    assert_eq!(obj_trans.shape, [t, 3]);
    assert_eq!(npz.array("betas").unwrap().shape, [10]);
    let fps = npz.array("mocap_framerate").unwrap();
    assert_eq!(fps.data, [30.0]);
    for f in [0, t / 2, t - 1] {
        let pose = seq.pose(f).unwrap();
        let row = poses.row(f).unwrap();
        for j in 0..JOINT_COUNT {
            let v = Vec3::new(
                row[3 * j] as f32,
                row[3 * j + 1] as f32,
                row[3 * j + 2] as f32,
            );
            assert!(
                from_axis_angle(v)
                    .dot(pose.local_rotations[j].normalize())
                    .abs()
                    > 0.99999
            );
        }
        let tr = trans.row(f).unwrap();
        assert!(
            Vec3::new(tr[0] as f32, tr[1] as f32, tr[2] as f32).distance(pose.root_translation)
                < 1e-6
        );
        let path = seq.world_from_object(f).unwrap();
        let a = angles.row(f).unwrap();
        let q = from_axis_angle(Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32));
        assert!(q.dot(path.rotation.normalize()).abs() > 0.99999);
        let o = obj_trans.row(f).unwrap();
        assert!(Vec3::new(o[0] as f32, o[1] as f32, o[2] as f32).distance(path.translation) < 1e-6);
    }
}
