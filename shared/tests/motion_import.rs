//! Importing external motion: HumanML3D `.npy` joint positions written by the test itself, CMU
//! motion-capture clips (BVH, cgspeed's Daz-friendly release) from `../shared/mocap/cmu/`, and
//! malformed inputs of both kinds.

use glam::{Quat, Vec3};
use interdreamer_core::body::{
    BodyModel, JOINT_COUNT, JOINT_NAMES, PARENTS, Pose, Skeleton, joint_index,
};
use interdreamer_core::motion::fit::{fit_error, fit_joint_positions};
use interdreamer_core::motion::import::bvh::{self, import_bvh_with_info};
use interdreamer_core::motion::import::{
    HUMANML3D_FPS, import_humanml3d_npy, read_npy, resample_joint_positions,
};
use interdreamer_core::motion::{FPS, HumanMotion, MAX_FRAMES, MotionError, MotionSource};

const ASSET: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

/// Two CMU clips (CMU Graphics Lab Motion Capture Database, mocap.cs.cmu.edu): a long
/// playground walk and a short walk, relative to the motion-capture folder.
const CMU_01_01: &str = "01/01_01.bvh";
const CMU_02_01: &str = "02/02_01.bvh";

/// The CMU clips' folder: `$INTERDREAMER_MOCAP_DIR`, else `../shared/mocap/cmu/` beside the
/// repository (`cargo xtask setup --check` lists it with the suite's other outside inputs).
fn mocap_dir() -> std::path::PathBuf {
    std::env::var_os("INTERDREAMER_MOCAP_DIR").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/mocap/cmu"),
        std::path::PathBuf::from,
    )
}

fn skeleton() -> Skeleton {
    BodyModel::from_bytes(ASSET)
        .expect("committed body asset decodes")
        .skeleton
}

fn j(name: &str) -> usize {
    joint_index(name).expect("SMPL joint name")
}

fn read_cmu(clip: &str) -> String {
    let path = mocap_dir().join(clip);
    std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; the CMU clips come from ../shared/mocap/cmu/ beside the repository (or set \
             INTERDREAMER_MOCAP_DIR); `cargo xtask setup --check` lists what the tests read",
            path.display()
        )
    })
}

/// A known motion: 90 frames of walking-like swings with bent knees and elbows, a turning,
/// bending torso and a moving root. Collars stay at rest (the 22 joints carry no collar twist).
fn known_poses() -> Vec<Pose> {
    (0..90)
        .map(|f| {
            let t = f as f32 / FPS as f32;
            let s = (t * 5.0).sin();
            let c = (t * 5.0).cos();
            let mut p = Pose::rest();
            p.root_translation = Vec3::new(0.3 * t, -0.05 + 0.02 * c, 1.1 * t);
            p.local_rotations[j("pelvis")] =
                Quat::from_rotation_y(0.8 * t) * Quat::from_rotation_x(0.1 * s);
            p.local_rotations[j("left_hip")] = Quat::from_rotation_x(-0.6 * s - 0.2)
                * Quat::from_rotation_z(-0.1)
                * Quat::from_rotation_y(0.2 * c);
            p.local_rotations[j("right_hip")] =
                Quat::from_rotation_x(0.6 * s - 0.2) * Quat::from_rotation_y(-0.15);
            p.local_rotations[j("left_knee")] = Quat::from_rotation_x(0.9 + 0.5 * c);
            p.local_rotations[j("right_knee")] = Quat::from_rotation_x(0.9 - 0.5 * c);
            p.local_rotations[j("left_ankle")] = Quat::from_rotation_x(0.2 * s);
            p.local_rotations[j("right_ankle")] = Quat::from_rotation_x(-0.2 * s);
            p.local_rotations[j("spine1")] = Quat::from_rotation_x(0.15 + 0.1 * s);
            p.local_rotations[j("spine2")] =
                Quat::from_rotation_y(0.2 * c) * Quat::from_rotation_z(0.1 * s);
            p.local_rotations[j("spine3")] = Quat::from_rotation_x(0.1);
            p.local_rotations[j("neck")] = Quat::from_rotation_x(-0.2 * s);
            p.local_rotations[j("left_shoulder")] =
                Quat::from_rotation_z(-1.1) * Quat::from_rotation_y(0.4 * s);
            p.local_rotations[j("right_shoulder")] =
                Quat::from_rotation_z(1.1) * Quat::from_rotation_y(-0.4 * s);
            p.local_rotations[j("left_elbow")] = Quat::from_rotation_y(-(1.0 + 0.4 * s));
            p.local_rotations[j("right_elbow")] = Quat::from_rotation_y(1.0 - 0.4 * s);
            p.local_rotations[j("left_wrist")] = Quat::from_rotation_z(0.3);
            p
        })
        .collect()
}

fn joints_of(skeleton: &Skeleton, poses: &[Pose]) -> Vec<[Vec3; 22]> {
    poses
        .iter()
        .map(|p| skeleton.forward_kinematics(p).humanml3d_positions())
        .collect()
}

/// A `.npy` (format 1.0) byte buffer, as `numpy.save` writes it.
fn npy_bytes(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn f32_data(joints: &[[Vec3; 22]]) -> Vec<u8> {
    joints
        .iter()
        .flat_map(|f| f.iter().flat_map(|p| p.to_array()))
        .flat_map(f32::to_le_bytes)
        .collect()
}

fn f64_data(joints: &[[Vec3; 22]]) -> Vec<u8> {
    joints
        .iter()
        .flat_map(|f| f.iter().flat_map(|p| p.to_array()))
        .flat_map(|v| f64::from(v).to_le_bytes())
        .collect()
}

fn import_err(bytes: &[u8]) -> String {
    match import_humanml3d_npy(&skeleton(), bytes, FPS as f32) {
        Err(MotionError::Import(msg)) => msg,
        other => panic!("expected an import error, got {other:?}"),
    }
}

#[test]
fn npy_round_trip_reproduces_joint_positions() {
    let skeleton = skeleton();
    let joints = joints_of(&skeleton, &known_poses());
    let shape = format!("({}, 22, 3)", joints.len());
    let bytes = npy_bytes("<f4", &shape, &f32_data(&joints));
    let motion = import_humanml3d_npy(&skeleton, &bytes, FPS as f32).expect("valid npy");
    assert_eq!(motion.frame_count(), joints.len());
    assert_eq!(motion.source, MotionSource::HumanMl3d);
    assert!(motion.steps.is_empty() && motion.contacts.is_empty());
    assert_eq!(motion.intended_world_from_object.len(), joints.len());
    let residual = fit_error(&skeleton, &joints, &motion).expect("same frame count");
    assert!(
        residual.max_m < 0.01 && residual.mean_m < 0.002,
        "{residual:?}"
    );
    // The hands copy the wrists' rotation.
    for pose in &motion.poses {
        assert!(pose.local_rotations[22].angle_between(Quat::IDENTITY) < 1e-4);
        assert!(pose.local_rotations[23].angle_between(Quat::IDENTITY) < 1e-4);
    }
}

#[test]
fn npy_flat_f64_and_mdm_layouts_read_the_same_joints() {
    let skeleton = skeleton();
    let joints = joints_of(&skeleton, &known_poses()[..20]);
    let t = joints.len();
    let flat = read_npy(&npy_bytes("<f8", &format!("({t}, 66)"), &f64_data(&joints))).unwrap();
    // MDM's per-sample layout (22, 3, T), with a batch axis of one in front.
    let mut mdm = Vec::new();
    for k in 0..22 {
        for a in 0..3 {
            for frame in &joints {
                mdm.extend_from_slice(&frame[k].to_array()[a].to_le_bytes());
            }
        }
    }
    let mdm = read_npy(&npy_bytes("<f4", &format!("(1, 22, 3, {t})"), &mdm)).unwrap();
    for ((a, b), c) in flat.iter().zip(&mdm).zip(&joints) {
        for k in 0..22 {
            assert!(a[k].distance(c[k]) < 1e-6);
            assert_eq!(b[k], c[k]);
        }
    }
}

#[test]
fn fit_recovers_knee_and_elbow_hinges() {
    let skeleton = skeleton();
    let poses = known_poses();
    let joints = joints_of(&skeleton, &poses);
    let motion = fit_joint_positions(&skeleton, &joints).unwrap();
    for (fitted, truth) in motion.poses.iter().zip(&poses) {
        let a = skeleton.forward_kinematics(fitted);
        let b = skeleton.forward_kinematics(truth);
        // Bent limbs: the whole thigh/upper-arm frame (twist included) comes back.
        for name in [
            "left_hip",
            "right_hip",
            "left_knee",
            "right_knee",
            "left_shoulder",
            "right_shoulder",
            "left_elbow",
            "right_elbow",
            "pelvis",
            "spine3",
        ] {
            let i = j(name);
            let angle = a.world_rotations[i].angle_between(b.world_rotations[i]);
            assert!(angle < 0.02, "{name}: {angle} rad off");
        }
    }
}

#[test]
fn fit_meets_the_targets_ground_with_one_constant_offset() {
    let skeleton = skeleton();
    let mut joints = joints_of(&skeleton, &known_poses());
    // A source with longer shins (ankles and toes 5 cm lower): tracking its pelvis as given,
    // our feet would float above its ground, so the whole clip is lowered by one constant.
    for frame in &mut joints {
        for name in ["left_ankle", "right_ankle", "left_foot", "right_foot"] {
            frame[j(name)].y -= 0.05;
        }
    }
    let motion = fit_joint_positions(&skeleton, &joints).unwrap();
    let low_target = joints
        .iter()
        .flat_map(|f| [f[7].y, f[8].y, f[10].y, f[11].y])
        .fold(f32::INFINITY, f32::min);
    let low_fitted = motion
        .poses
        .iter()
        .flat_map(|p| {
            let w = skeleton.forward_kinematics(p).world_positions;
            [w[7].y, w[8].y, w[10].y, w[11].y]
        })
        .fold(f32::INFINITY, f32::min);
    assert!((low_target - low_fitted).abs() < 1e-4);
    // x and z of the pelvis follow the target exactly; y by one constant for every frame.
    let lift: Vec<f32> = motion
        .poses
        .iter()
        .zip(&joints)
        .map(|(p, f)| skeleton.forward_kinematics(p).world_positions[0].y - f[0].y)
        .collect();
    for (p, f) in motion.poses.iter().zip(&joints) {
        let w = skeleton.forward_kinematics(p).world_positions[0];
        assert!((w.x - f[0].x).abs() < 1e-5 && (w.z - f[0].z).abs() < 1e-5);
    }
    assert!(lift.iter().all(|l| (l - lift[0]).abs() < 1e-5));
    assert!(lift[0] < -0.01, "lift {}", lift[0]);
}

#[test]
fn fit_is_deterministic() {
    let skeleton = skeleton();
    let joints = joints_of(&skeleton, &known_poses());
    let a = fit_joint_positions(&skeleton, &joints).unwrap();
    let b = fit_joint_positions(&skeleton, &joints).unwrap();
    assert_eq!(a, b);
}

#[test]
fn fit_rejects_empty_non_finite_and_too_long_input() {
    let skeleton = skeleton();
    assert!(matches!(
        fit_joint_positions(&skeleton, &[]),
        Err(MotionError::Fit(_))
    ));
    let mut joints = joints_of(&skeleton, &known_poses()[..3]);
    joints[1][5].x = f32::NAN;
    let err = fit_joint_positions(&skeleton, &joints).unwrap_err();
    assert!(err.to_string().contains("frame 1"), "{err}");
    joints[1][5].x = f32::INFINITY;
    assert!(fit_joint_positions(&skeleton, &joints).is_err());
    let long = vec![joints[0]; MAX_FRAMES + 1];
    assert_eq!(
        fit_joint_positions(&skeleton, &long),
        Err(MotionError::TooLong {
            frames: MAX_FRAMES + 1
        })
    );
}

#[test]
fn bad_npy_files_are_errors() {
    let skeleton = skeleton();
    let joints = joints_of(&skeleton, &known_poses()[..4]);
    let good = npy_bytes("<f4", "(4, 22, 3)", &f32_data(&joints));
    assert!(import_humanml3d_npy(&skeleton, &good, FPS as f32).is_ok());

    let mut bad_magic = good.clone();
    bad_magic[1] = b'X';
    assert!(import_err(&bad_magic).contains("magic"));

    let wrong_shape = npy_bytes("<f4", "(4, 21, 3)", &f32_data(&joints)[..4 * 21 * 3 * 4]);
    assert!(import_err(&wrong_shape).contains("shape"));
    let wrong_rank = npy_bytes("<f4", "(264,)", &f32_data(&joints));
    assert!(import_err(&wrong_rank).contains("shape"));

    let mut nan = joints.clone();
    nan[2][9].y = f32::NAN;
    let nan = npy_bytes("<f4", "(4, 22, 3)", &f32_data(&nan));
    assert!(import_err(&nan).contains("finite"));

    let truncated = &good[..good.len() - 5];
    assert!(import_err(truncated).contains("truncated"));
    assert!(import_err(&good[..40]).contains("truncated"));

    let ints: Vec<u8> = (0..4 * 66).flat_map(|v: i32| v.to_le_bytes()).collect();
    assert!(import_err(&npy_bytes("<i4", "(4, 66)", &ints)).contains("float"));

    assert!(import_err(&npy_bytes("<f4", "(0, 22, 3)", &[])).contains("no frames"));

    let too_long = vec![0u8; (MAX_FRAMES + 1) * 66 * 4];
    let too_long = npy_bytes("<f4", &format!("({}, 66)", MAX_FRAMES + 1), &too_long);
    assert_eq!(
        import_humanml3d_npy(&skeleton, &too_long, FPS as f32),
        Err(MotionError::TooLong {
            frames: MAX_FRAMES + 1
        })
    );
}

#[test]
fn resampling_keeps_times_and_interpolates() {
    let skeleton = skeleton();
    let joints = joints_of(&skeleton, &known_poses()[..21]);
    // 20 fps -> 30 fps: 1 s of motion, 31 frames; frame 3 (0.1 s) is source frame 2 exactly,
    // frame 1 (1/30 s) is 2/3 of the way from source frame 0 to 1.
    let out = resample_joint_positions(&joints, 20.0).unwrap();
    assert_eq!(out.len(), 31);
    assert_eq!(out[3], joints[2]);
    let expect = joints[0][15].lerp(joints[1][15], 2.0 / 3.0);
    assert!(out[1][15].distance(expect) < 1e-6);
    assert_eq!(resample_joint_positions(&joints, 30.0).unwrap(), joints);
    assert!(resample_joint_positions(&joints, 0.0).is_err());
    assert!(resample_joint_positions(&joints, f32::NAN).is_err());
    assert!(resample_joint_positions(&[], 20.0).is_err());
}

fn bone_lengths_kept(skeleton: &Skeleton, motion: &HumanMotion) {
    let rest = skeleton.rest_bone_offsets();
    for (f, pose) in motion.poses.iter().enumerate() {
        let w = skeleton.forward_kinematics(pose).world_positions;
        for i in 1..JOINT_COUNT {
            let p = PARENTS[i].unwrap();
            let d = w[i].distance(w[p]);
            assert!(
                (d - rest[i].length()).abs() < 1e-4,
                "frame {f}, joint {i}: bone {d} vs rest {}",
                rest[i].length()
            );
        }
    }
}

/// The root (Hips) position columns of a CMU BVH, read straight from the text: the first three
/// numbers of each frame row after `Frame Time`.
fn raw_hips_path(text: &str) -> Vec<Vec3> {
    let mut lines = text.lines().skip_while(|l| !l.starts_with("Frame Time"));
    lines.next();
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f32> = l
                .split_whitespace()
                .take(3)
                .map(|t| t.parse().unwrap())
                .collect();
            Vec3::new(v[0], v[1], v[2])
        })
        .collect()
}

#[test]
fn cmu_bvh_retargets_with_our_bone_lengths_and_its_root_path() {
    let skeleton = skeleton();
    let text = read_cmu(CMU_01_01);
    let (motion, info) = import_bvh_with_info(&skeleton, &text).expect("CMU clip imports");
    assert_eq!(info.source_frames, 2752);
    assert!((info.source_fps - 120.0).abs() < 0.01);
    // 120 fps -> 30 fps: one output frame per four source frames.
    let expected = [2752 / 4, 2752_usize.div_ceil(4)];
    assert!(
        expected.contains(&motion.frame_count()),
        "{} frames",
        motion.frame_count()
    );
    assert_eq!(motion.source, MotionSource::Bvh);
    bone_lengths_kept(&skeleton, &motion);

    // The Daz-friendly release is in centimetres of the recorded adult; the leg-length scale
    // onto our adult body must land near 0.01 m per unit.
    assert!(
        (0.008..0.013).contains(&info.scale_m_per_unit),
        "scale {}",
        info.scale_m_per_unit
    );
    let hips = raw_hips_path(&text);
    assert_eq!(hips.len(), 2752);
    let mut worst_xz: f32 = 0.0;
    let mut dy = Vec::new();
    for (k, pose) in motion.poses.iter().enumerate() {
        let pelvis = skeleton.forward_kinematics(pose).world_positions[0];
        let source = hips[(4 * k).min(hips.len() - 1)] * info.scale_m_per_unit;
        worst_xz = worst_xz.max(Vec3::new(pelvis.x - source.x, 0.0, pelvis.z - source.z).length());
        dy.push(pelvis.y - source.y);
    }
    assert!(
        worst_xz < 0.01,
        "root path off by {worst_xz} m horizontally"
    );
    // Vertically, one constant ground offset of a few centimetres at most.
    assert!(
        dy.iter().all(|d| (d - dy[0]).abs() < 1e-3),
        "ground offset varies"
    );
    assert!(dy[0].abs() < 0.08, "ground offset {} m", dy[0]);
    // The figure walks somewhere: the root path is not trivial.
    let first = skeleton
        .forward_kinematics(&motion.poses[0])
        .world_positions[0];
    let travelled = motion
        .poses
        .iter()
        .map(|p| skeleton.forward_kinematics(p).world_positions[0].distance(first))
        .fold(0.0f32, f32::max);
    assert!(travelled > 0.5, "travelled {travelled} m");

    // The CMU rest pose is a T-pose like ours, so the joints take the BVH's rotations from its
    // rest pose along our bones: frame 0, the T-pose the conversion opens with (its rotation
    // channels within 10° of zero), comes out as our rest pose, with no tilted pelvis or spine
    // bent back and forth to match where CMU places its hip and spine joints.
    let parsed = bvh::parse(&text).unwrap();
    let first = &motion.poses[0];
    for j in [0, 3, 6, 9, 12] {
        let angle = first.local_rotations[j]
            .angle_between(Quat::IDENTITY)
            .to_degrees();
        assert!(
            angle < 12.0,
            "{} turned {angle}° in the T-pose",
            JOINT_NAMES[j]
        );
    }
    // Every bone of the T-pose frame points within 12° of our rest bone (the arms' twist about
    // their own bones is not seen in a straight arm, so bones, not rotations, are compared).
    let t_pose = skeleton.forward_kinematics(first).world_positions;
    let rest = &skeleton.rest_joints;
    for c in 1..22 {
        let p = PARENTS[c].expect("a parent");
        let angle = (t_pose[c] - t_pose[p])
            .angle_between(rest[c] - rest[p])
            .to_degrees();
        assert!(
            angle < 12.0,
            "the bone to {} is {angle}° off our rest pose",
            JOINT_NAMES[c]
        );
    }
    // Retargeting keeps the shape of the motion: every limb bone of the fitted motion points
    // within a few degrees of where the BVH's own bone does (the two T-poses differ by that
    // much), and the hip line turns with the BVH's.
    let (targets, _) = bvh::bvh_joint_positions(&skeleton, &parsed).unwrap();
    let (source, _) = bvh::bvh_source_joint_positions(&skeleton, &parsed).unwrap();
    assert_eq!(targets.len(), motion.frame_count());
    assert_eq!(source.len(), motion.frame_count());
    let limbs = [
        (1, 4),
        (4, 7),
        (2, 5),
        (5, 8),
        (16, 18),
        (18, 20),
        (17, 19),
        (19, 21),
        (2, 1),
    ];
    let mut worst: f32 = 0.0;
    for (pose, theirs) in motion.poses.iter().zip(&source).skip(1) {
        let w = skeleton.forward_kinematics(pose).world_positions;
        for &(a, b) in &limbs {
            worst = worst.max((w[b] - w[a]).angle_between(theirs[b] - theirs[a]));
        }
    }
    assert!(
        worst < 0.35,
        "a limb bone is {worst} rad off the BVH's direction"
    );
    let residual = fit_error(&skeleton, &targets, &motion).unwrap();
    assert!(residual.mean_m < 0.01, "{residual:?}");
    // Twists are stable: no joint flips between consecutive frames (after frame 0, which the
    // CMU conversion fills with a T-pose before the recorded motion starts).
    let mut fastest: f32 = 0.0;
    for pair in motion.poses[1..].windows(2) {
        for (a, b) in pair[0].local_rotations.iter().zip(&pair[1].local_rotations) {
            fastest = fastest.max(a.angle_between(*b));
        }
    }
    assert!(fastest < 1.0, "a joint turns {fastest} rad in one frame");
}

#[test]
fn second_cmu_clip_imports_at_30_fps() {
    let skeleton = skeleton();
    let text = read_cmu(CMU_02_01);
    let (motion, info) = import_bvh_with_info(&skeleton, &text).expect("CMU clip imports");
    assert_eq!(info.source_frames, 344);
    assert_eq!(motion.frame_count(), 343 / 4 + 1);
    bone_lengths_kept(&skeleton, &motion);
}

/// A two-joint BVH: root with six channels in `order`, one child one unit up.
fn tiny_bvh(order: &str, values: &str) -> String {
    format!(
        "HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 6 {order}\n  JOINT Chest\n  {{\n    OFFSET 0 1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {{\n      OFFSET 0 1 0\n    }}\n  }}\n}}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n{values}\n"
    )
}

#[test]
fn bvh_rotation_channels_apply_in_listed_order() {
    // Z then X (R = Rz * Rx): the X turn acts first on the child offset.
    let zx = bvh::parse(&tiny_bvh(
        "Xposition Yposition Zposition Zrotation Xrotation Yrotation",
        "1 2 3 90 90 0 0 0 0",
    ))
    .unwrap();
    let child = zx.world_positions(0).unwrap()[1];
    assert!(child.distance(Vec3::new(1.0, 2.0, 4.0)) < 1e-5, "{child}");
    // X then Z (R = Rx * Rz).
    let xz = bvh::parse(&tiny_bvh(
        "Xposition Yposition Zposition Xrotation Zrotation Yrotation",
        "1 2 3 90 90 0 0 0 0",
    ))
    .unwrap();
    let child = xz.world_positions(0).unwrap()[1];
    assert!(child.distance(Vec3::new(0.0, 2.0, 3.0)) < 1e-5, "{child}");
    assert_eq!(xz.joints[1].end_site, Some(Vec3::Y));
    assert_eq!(xz.channel_count, 9);
}

#[test]
fn malformed_bvh_is_an_error() {
    let order = "Xposition Yposition Zposition Zrotation Yrotation Xrotation";
    let good = tiny_bvh(order, "0 0 0 0 0 0 0 0 0");
    assert!(bvh::parse(&good).is_ok());
    let cases: Vec<(String, &str)> = vec![
        (good.replace("HIERARCHY", "HIERARCHIE"), "HIERARCHY"),
        (
            good.replace("Zrotation Yrotation", "Zrotation Wrotation"),
            "unknown channel",
        ),
        (good.replace("CHANNELS 6", "CHANNELS 9"), "channel count"),
        (
            good.replace("Frames: 1", "Frames: 2"),
            "ends after 1 of 2 frames",
        ),
        (
            good.replace("0 0 0 0 0 0 0 0 0", "0 0 0 0 0 0 0 0 0 0"),
            "more motion data",
        ),
        (
            good.replace("0 0 0 0 0 0 0 0 0", "0 0 0 0 x 0 0 0 0"),
            "not a number",
        ),
        (
            good.replace("0 0 0 0 0 0 0 0 0", "0 0 0 0 NaN 0 0 0 0"),
            "not finite",
        ),
        (good.replace("Frames: 1", "Frames: 0"), "no frames"),
        (
            good.replace("Frame Time: 0.0333333", "Frame Time: 0"),
            "frame time",
        ),
        (
            good.replace("OFFSET 0 1 0\n    CHANNELS", "OFFSET 0 1\n    CHANNELS"),
            "not a number",
        ),
        (good.replace("MOTION", "ROOT Other"), "one ROOT"),
        (
            good.split("MOTION").next().unwrap().to_string(),
            "file ends",
        ),
        (String::new(), "file ends"),
    ];
    for (text, needle) in cases {
        match bvh::parse(&text) {
            Err(MotionError::Import(msg)) => assert!(msg.contains(needle), "{msg} / {needle}"),
            other => panic!("expected an error containing {needle:?}, got {other:?}"),
        }
    }
    // Deep nesting and too many joints are bounded.
    let mut deep = String::from("HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\n");
    for i in 1..600 {
        deep.push_str(&format!("JOINT J{i}\n{{\nOFFSET 0 1 0\n"));
    }
    assert!(bvh::parse(&deep).is_err());
    // A well-formed BVH without a human's joint names cannot be retargeted.
    let err = interdreamer_core::motion::import::import_bvh(&skeleton(), &good).unwrap_err();
    assert!(err.to_string().contains("LeftUpLeg"), "{err}");
}

/// The real HumanML3D sample handed to tests in `../shared/eval/humanml3d_sample` (170 frames at
/// 20 fps, MIT-licensed HumanML3D data; read here, never shipped).
#[test]
fn real_humanml3d_sample_imports_at_20_fps_onto_our_skeleton() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/eval/humanml3d_sample/012314_joints.npy"
    );
    let bytes = std::fs::read(path).expect("the HumanML3D sample beside the project");
    let source = read_npy(&bytes).expect("a (170, 22, 3) float32 array");
    assert_eq!(source.len(), 170);
    let skeleton = skeleton();
    let motion = import_humanml3d_npy(&skeleton, &bytes, HUMANML3D_FPS).expect("imports");
    // 170 frames at 20 fps last 8.45 s from first to last frame: 254 frames at 30 fps.
    let expected = resample_joint_positions(&source, HUMANML3D_FPS).expect("resamples");
    assert!(
        (motion.frame_count() as i64 - 254).abs() <= 1,
        "{} frames",
        motion.frame_count()
    );
    assert_eq!(motion.frame_count(), expected.len());
    let rest_bones = skeleton.rest_bone_offsets();
    let mut max_pelvis_xz = 0.0f32;
    let mut lowest = f32::INFINITY;
    for (f, pose) in motion.poses.iter().enumerate() {
        let joints = skeleton.forward_kinematics(pose);
        // Bone lengths are ours in every frame.
        for (i, parent) in PARENTS.iter().enumerate() {
            if let Some(p) = parent {
                let len = (joints.world_positions[i] - joints.world_positions[*p]).length();
                assert!(
                    (len - rest_bones[i].length()).abs() < 1e-4,
                    "frame {f} joint {i}"
                );
            }
        }
        let d = joints.world_positions[0] - expected[f][0];
        max_pelvis_xz = max_pelvis_xz.max(Vec3::new(d.x, 0.0, d.z).length());
        for j in [7, 8, 10, 11] {
            lowest = lowest.min(joints.world_positions[j].y);
        }
    }
    assert!(
        max_pelvis_xz < 0.01,
        "pelvis strays {max_pelvis_xz} m from the source's"
    );
    // Feet reach the ground (the toe joints sit about 2 cm up at rest) and do not sink through it.
    assert!(
        (-0.03..0.06).contains(&lowest),
        "lowest foot joint at {lowest} m"
    );
    // Our proportions differ from the source body's, so joints sit centimetres apart; what the
    // fit must keep is where each bone points.
    let mut worst = 0.0f32;
    let mut sum = 0.0f32;
    let mut n = 0usize;
    for (f, pose) in motion.poses.iter().enumerate() {
        let joints = skeleton.forward_kinematics(pose);
        for i in 1..22 {
            let Some(p) = PARENTS[i] else { continue };
            let ours = (joints.world_positions[i] - joints.world_positions[p]).normalize_or_zero();
            let theirs = (expected[f][i] - expected[f][p]).normalize_or_zero();
            // Bones that are fixed offsets of the pelvis and the chest (hips, collars, shoulders)
            // leave them at different angles in the two skeletons; the limbs and spine must agree.
            if [1, 2, 13, 14, 16, 17].contains(&i) {
                continue;
            }
            let angle = ours.dot(theirs).clamp(-1.0, 1.0).acos();
            worst = worst.max(angle);
            sum += angle;
            n += 1;
        }
    }
    let mean = sum / n as f32;

    assert!(
        mean < 0.01 && worst < 0.1,
        "bone directions off by {mean} rad on average, {worst} at worst"
    );
    let residual = fit_error(&skeleton, &expected, &motion).expect("same frame count");
    assert!(residual.mean_m < 0.2, "{residual:?}");
}

/// A Mixamo-named figure (centimetres) whose arms at rest point out along ±X (`arm_drop` = 0,
/// a T-pose) or down by `arm_drop` radians, with every channel zero in both frames.
fn figure_bvh(arm_drop: f32) -> String {
    let (c, s) = (arm_drop.cos(), arm_drop.sin());
    let arm = |side: f32, len: f32| format!("{} {} 0", side * len * c, -len * s);
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 95 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n",
    );
    let limb = |name: &str, offset: String, rest: &str| {
        format!(
            "JOINT {name}\n{{\nOFFSET {offset}\nCHANNELS 3 Zrotation Xrotation Yrotation\n{rest}}}\n"
        )
    };
    let end = "End Site\n{\nOFFSET 0 -5 10\n}\n";
    for (side, prefix) in [(1.0, "Left"), (-1.0, "Right")] {
        let foot = limb(&format!("{prefix}Foot"), "0 -42 0".into(), end);
        let leg = limb(&format!("{prefix}Leg"), "0 -42 0".into(), &foot);
        text += &limb(
            &format!("{prefix}UpLeg"),
            format!("{} -8 0", side * 9.0),
            &leg,
        );
    }
    let mut arms = String::new();
    for (side, prefix) in [(1.0, "Left"), (-1.0, "Right")] {
        let hand = limb(
            &format!("{prefix}Hand"),
            arm(side, 26.0),
            "End Site\n{\nOFFSET 0 0 0\n}\n",
        );
        let fore = limb(&format!("{prefix}ForeArm"), arm(side, 28.0), &hand);
        arms += &limb(
            &format!("{prefix}Arm"),
            format!("{} 0 0", side * 18.0),
            &fore,
        );
    }
    let head = limb("Head", "0 20 0".into(), "End Site\n{\nOFFSET 0 10 0\n}\n");
    text += &limb(
        "Spine",
        "0 10 0".into(),
        &limb("Neck", "0 40 0".into(), &(head + &arms)),
    );
    text += "}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n";
    let channels = 6 + 3 * 15;
    for _ in 0..2 {
        text += &vec!["0"; channels].join(" ");
        text += "\n";
    }
    text
}

#[test]
fn a_t_pose_rest_retargets_by_rotation_and_another_rest_by_position() {
    let skeleton = skeleton();
    let rest = &skeleton.rest_joints;
    for (drop, t_pose) in [(0.0_f32, true), (0.8, false)] {
        let parsed = bvh::parse(&figure_bvh(drop)).expect("parses");
        let (targets, _) = bvh::bvh_joint_positions(&skeleton, &parsed).expect("maps");
        let (source, _) = bvh::bvh_source_joint_positions(&skeleton, &parsed).expect("maps");
        let differ = targets[0]
            .iter()
            .zip(&source[0])
            .any(|(a, b)| a.distance(*b) > 1e-3);
        if t_pose {
            // Nothing turns from the rest pose: the targets are our rest pose at the hips.
            assert!(differ, "a T-pose rest is retargeted by rotation");
            for j in 1..22 {
                let ours = targets[0][j] - targets[0][0];
                let want = rest[j] - rest[0];
                assert!(
                    ours.distance(want) < 1e-4,
                    "{}: {ours} {want}",
                    JOINT_NAMES[j]
                );
            }
        } else {
            // Arms 46° down at rest is not our rest pose: the BVH's own joints are the targets.
            assert!(!differ, "another rest pose keeps the positional mapping");
        }
    }
}
