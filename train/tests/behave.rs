//! The BEHAVE loader, on tiny synthetic files with BEHAVE's keys.

use glam::Vec3;
use interdreamer_train::behave::{BehaveOptions, load_sequence, load_sequence_with};
use interdreamer_train::npz::{NpyData, encode_npz};
use interdreamer_train::sequence::{HoiSequence, SequenceDir, Source, axis_angle};

fn write_behave(dir: &std::path::Path, frames: usize, pose_cols: usize, info: &str) {
    let mut poses = vec![0f32; frames * pose_cols];
    let mut trans = vec![0f32; frames * 3];
    let mut angles = vec![0f32; frames * 3];
    let mut otrans = vec![0f32; frames * 3];
    for f in 0..frames {
        // Left knee (joint 4) bends by 0.1 rad a frame about x; a finger joint (SMPL-H 30) too.
        poses[f * pose_cols + 3 * 4] = 0.1 * f as f32;
        if pose_cols == 156 {
            poses[f * pose_cols + 3 * 30] = 0.7;
        }
        trans[f * 3..f * 3 + 3].copy_from_slice(&[0.0, 0.9, 0.05 * f as f32]);
        angles[f * 3 + 1] = 0.2 * f as f32;
        otrans[f * 3..f * 3 + 3].copy_from_slice(&[0.5, 0.3, 1.0 + 0.01 * f as f32]);
    }
    let betas = vec![0f32; 10];
    std::fs::write(
        dir.join("smpl_fit_all.npz"),
        encode_npz(&[
            ("poses", vec![frames, pose_cols], NpyData::F32(&poses)),
            ("trans", vec![frames, 3], NpyData::F32(&trans)),
            ("betas", vec![10], NpyData::F32(&betas)),
        ])
        .unwrap(),
    )
    .unwrap();
    std::fs::write(
        dir.join("object_fit_all.npz"),
        encode_npz(&[
            ("angles", vec![frames, 3], NpyData::F32(&angles)),
            ("trans", vec![frames, 3], NpyData::F32(&otrans)),
        ])
        .unwrap(),
    )
    .unwrap();
    std::fs::write(dir.join("info.json"), info).unwrap();
}

#[test]
fn loads_behave_params_into_the_dataset_format_and_round_trips() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("Date01_Sub01_boxsmall_hand");
    std::fs::create_dir(&dir).unwrap();
    write_behave(&dir, 4, 156, r#"{"cat": "boxsmall", "gender": "male"}"#);
    let seq = load_sequence(&dir).unwrap();
    assert_eq!(seq.info.frames, 4);
    assert_eq!(seq.info.category, "boxsmall");
    assert_eq!(seq.info.source, Source::Behave);
    assert_eq!(seq.poses.len(), 4);
    for f in 0..4 {
        let knee = axis_angle(seq.poses[f].local_rotations[4]);
        assert!((knee - Vec3::new(0.1 * f as f32, 0.0, 0.0)).length() < 1e-5);
        // SMPL-24 hands have no SMPL-H counterpart: identity, and finger poses are not leaked.
        assert_eq!(seq.poses[f].local_rotations[22], glam::Quat::IDENTITY);
        assert_eq!(seq.poses[f].local_rotations[23], glam::Quat::IDENTITY);
        assert!((seq.poses[f].root_translation.z - 0.05 * f as f32).abs() < 1e-6);
        let obj = seq.world_from_object[f];
        assert!((axis_angle(obj.rotation).y - 0.2 * f as f32).abs() < 1e-5);
        assert!((obj.translation - Vec3::new(0.5, 0.3, 1.0 + 0.01 * f as f32)).length() < 1e-6);
    }
    // Into our format and back.
    let out = root.path().join("converted");
    seq.write_dir(&out).unwrap();
    let back = HoiSequence::read_dir(&out).unwrap();
    assert_eq!(back.info, seq.info);
    for f in 0..4 {
        assert!(
            back.poses[f].local_rotations[4]
                .dot(seq.poses[f].local_rotations[4])
                .abs()
                > 0.99999
        );
        assert!(
            (back.world_from_object[f].translation - seq.world_from_object[f].translation).length()
                < 1e-6
        );
    }
}

#[test]
fn category_falls_back_to_the_folder_name_and_options_map_the_frame() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("Date03_Sub04_yogaball_play");
    std::fs::create_dir(&dir).unwrap();
    write_behave(&dir, 2, 72, "{}");
    let flip = glam::Quat::from_rotation_x(std::f32::consts::PI);
    let seq = load_sequence_with(
        &dir,
        &BehaveOptions {
            world_from_behave: interdreamer_core::geometry::RigidTransform::new(flip, Vec3::ZERO),
        },
    )
    .unwrap();
    assert_eq!(seq.info.category, "yogaball");
    // y is flipped by the 180° turn about x.
    assert!((seq.poses[0].root_translation.y + 0.9).abs() < 1e-5);
    assert!((seq.world_from_object[1].translation.y + 0.3).abs() < 1e-5);
}

#[test]
fn malformed_behave_files_are_clear_errors() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("seq");
    std::fs::create_dir(&dir).unwrap();
    // Missing files.
    assert!(load_sequence(&dir).is_err());
    // Wrong pose width.
    write_behave(&dir, 3, 99, r#"{"cat":"stool"}"#);
    let err = load_sequence(&dir).unwrap_err().to_string();
    assert!(err.contains("poses has shape"), "{err}");
    // Object with fewer frames than the body.
    write_behave(&dir, 3, 156, r#"{"cat":"stool"}"#);
    std::fs::write(
        dir.join("object_fit_all.npz"),
        encode_npz(&[
            ("angles", vec![2, 3], NpyData::F32(&[0.0; 6])),
            ("trans", vec![2, 3], NpyData::F32(&[0.0; 6])),
        ])
        .unwrap(),
    )
    .unwrap();
    let err = load_sequence(&dir).unwrap_err().to_string();
    assert!(err.contains("object_fit_all"), "{err}");
    // Not a zip at all.
    std::fs::write(dir.join("smpl_fit_all.npz"), b"not a zip").unwrap();
    assert!(load_sequence(&dir).is_err());
}
