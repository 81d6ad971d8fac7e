//! The SMPL `.npz` loader on a small synthetic model written by the test (no licensed file).
#![allow(clippy::needless_range_loop)] // index loops mirror the formulas being checked

use std::io::{Cursor, Write};

use glam::{DMat3, DQuat, DVec3, Quat, Vec3};
use interdreamer_core::body::{BodyError, BodyModel, Pose, SmplGender, SmplOptions};
use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

const NJ: usize = 24;
const SMPL_PARENTS: [i64; NJ] = [
    -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21,
];

enum Data {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I64(Vec<i64>),
    U32(Vec<u32>),
}

fn npy(shape: &[usize], data: &Data) -> Vec<u8> {
    let descr = match data {
        Data::F64(_) => "<f8",
        Data::F32(_) => "<f4",
        Data::I64(_) => "<i8",
        Data::U32(_) => "<u4",
    };
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_text = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_text}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    match data {
        Data::F64(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        Data::F32(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        Data::I64(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        Data::U32(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
    }
    out
}

struct Synthetic {
    v_template: Vec<DVec3>,
    shapedirs: Vec<f64>, // nv × 3 × 2
    weights: Vec<f64>,   // nv × 24
    faces: Vec<u32>,
}

const NV: usize = NJ + 3;

/// 24 vertices that double as joints (identity regressor), plus 3 skinned to several joints.
fn synthetic() -> Synthetic {
    let mut v_template: Vec<DVec3> = (0..NJ)
        .map(|j| {
            DVec3::new(
                0.05 * j as f64 - 0.4,
                -1.0 + 0.07 * j as f64,
                0.01 * (j % 3) as f64,
            )
        })
        .collect();
    v_template.push(DVec3::new(0.5, 0.4, 0.05));
    v_template.push(DVec3::new(0.7, 0.42, -0.03));
    v_template.push(DVec3::new(0.1, -1.2, 0.2));
    let shapedirs = (0..NV * 3 * 2)
        .map(|i| 0.001 * ((i * 37 % 11) as f64 - 5.0))
        .collect();
    let mut weights = vec![0.0; NV * NJ];
    for v in 0..NJ {
        weights[v * NJ + v] = 1.0;
    }
    let w = |weights: &mut Vec<f64>, v: usize, j: usize, x: f64| weights[v * NJ + j] = x;
    w(&mut weights, NJ, 16, 0.25);
    w(&mut weights, NJ, 18, 0.75);
    w(&mut weights, NJ + 1, 16, 0.1);
    w(&mut weights, NJ + 1, 18, 0.2);
    w(&mut weights, NJ + 1, 20, 0.3);
    w(&mut weights, NJ + 1, 13, 0.4);
    w(&mut weights, NJ + 2, 0, 0.5);
    w(&mut weights, NJ + 2, 1, 0.5);
    let faces = vec![0, 1, 2, 24, 25, 26, 3, 4, 5];
    Synthetic {
        v_template,
        shapedirs,
        weights,
        faces,
    }
}

fn write_npz(s: &Synthetic, kintree_u32: bool, skip: Option<&str>) -> Vec<u8> {
    let mut zw = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
    let deflated = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let mut regressor = vec![0.0f32; NJ * NV];
    for j in 0..NJ {
        regressor[j * NV + j] = 1.0;
    }
    let vt: Vec<f64> = s.v_template.iter().flat_map(|p| p.to_array()).collect();
    let kintree: Vec<i64> = SMPL_PARENTS.iter().copied().chain(0..NJ as i64).collect();
    let entries: Vec<(&str, Vec<u8>, SimpleFileOptions)> = vec![
        ("v_template", npy(&[NV, 3], &Data::F64(vt)), deflated),
        (
            "shapedirs",
            npy(&[NV, 3, 2], &Data::F64(s.shapedirs.clone())),
            stored,
        ),
        (
            "J_regressor",
            npy(&[NJ, NV], &Data::F32(regressor)),
            deflated,
        ),
        (
            "weights",
            npy(&[NV, NJ], &Data::F64(s.weights.clone())),
            stored,
        ),
        (
            "kintree_table",
            if kintree_u32 {
                npy(
                    &[2, NJ],
                    &Data::U32(kintree.iter().map(|&k| k as u32).collect()),
                )
            } else {
                npy(&[2, NJ], &Data::I64(kintree))
            },
            stored,
        ),
        ("f", npy(&[3, 3], &Data::U32(s.faces.clone())), stored),
        (
            "posedirs",
            npy(&[NV, 3, 1], &Data::F64(vec![0.0; NV * 3])),
            stored,
        ),
    ];
    for (name, bytes, opts) in entries {
        if Some(name) == skip {
            continue;
        }
        zw.start_file(format!("{name}.npy"), opts).unwrap();
        zw.write_all(&bytes).unwrap();
    }
    zw.finish().unwrap().into_inner()
}

#[test]
fn smpl_npz_reproduces_hand_computed_skinning() {
    let s = synthetic();
    let betas = [0.5f32, -1.0];
    let npz = write_npz(&s, true, None);
    let opts = SmplOptions {
        betas: betas.to_vec(),
        gender: SmplGender::Female,
    };
    let body = BodyModel::from_smpl_npz(&npz, &opts).unwrap();
    assert_eq!(body.render.vertex_count(), NV);
    assert!(body.name.contains("female"));

    // By hand: shaped template, joints = first 24 shaped vertices, body-frame shift.
    let shaped: Vec<DVec3> = (0..NV)
        .map(|v| {
            let mut p = s.v_template[v];
            for c in 0..3 {
                for (b, beta) in betas.iter().enumerate() {
                    p[c] += s.shapedirs[(v * 3 + c) * 2 + b] * *beta as f64;
                }
            }
            p
        })
        .collect();
    let joints: Vec<DVec3> = shaped[..NJ].to_vec();
    let min_y = shaped.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let offset = DVec3::new(-joints[0].x, -min_y, -joints[0].z);
    assert!((body.source_offset.as_dvec3() - offset).length() < 1e-6);
    for j in 0..NJ {
        assert!((body.skeleton.rest_joints[j].as_dvec3() - (joints[j] + offset)).length() < 1e-6);
    }

    // A pose: shoulder, elbow and collar rotated, body translated.
    let q16 = DQuat::from_rotation_z(0.7);
    let q18 = DQuat::from_rotation_x(-0.4);
    let q13 = DQuat::from_rotation_y(0.3);
    let t = DVec3::new(0.2, 0.1, -0.3);
    let mut pose = Pose::rest();
    pose.local_rotations[16] = q16.as_quat();
    pose.local_rotations[18] = q18.as_quat();
    pose.local_rotations[13] = q13.as_quat();
    pose.root_translation = t.as_vec3();
    let fk = body.forward_kinematics(&pose);
    let mut out = vec![Vec3::ZERO; NV];
    body.render.skin_positions_into(&fk, &mut out).unwrap();

    // Hand-computed world transforms (source frame), chain 0 -> 3 -> 6 -> 9 -> 13 -> 16 -> 18 -> 20.
    let mut world_rot = vec![DQuat::IDENTITY; NJ];
    let mut world_pos = vec![DVec3::ZERO; NJ];
    for j in 0..NJ {
        let local = match j {
            13 => q13,
            16 => q16,
            18 => q18,
            _ => DQuat::IDENTITY,
        };
        if SMPL_PARENTS[j] < 0 {
            world_rot[j] = local;
            world_pos[j] = joints[j] + t;
        } else {
            let p = SMPL_PARENTS[j] as usize;
            world_rot[j] = world_rot[p] * local;
            world_pos[j] = world_pos[p] + DMat3::from_quat(world_rot[p]) * (joints[j] - joints[p]);
        }
    }
    for v in 0..NV {
        let mut expected = DVec3::ZERO;
        for j in 0..NJ {
            let w = s.weights[v * NJ + j];
            if w > 0.0 {
                expected +=
                    w * (DMat3::from_quat(world_rot[j]) * (shaped[v] - joints[j]) + world_pos[j]);
            }
        }
        let got = out[v].as_dvec3() - offset;
        assert!(
            (got - expected).length() < 1e-5,
            "vertex {v}: {got} vs {expected}"
        );
    }
    // The multi-joint vertices really moved (the test is not trivially satisfied).
    assert!((out[NJ].as_dvec3() - offset - shaped[NJ]).length() > 0.05);
    // Rest pose reproduces the shaped mesh.
    let mut rest = vec![Vec3::ZERO; NV];
    body.render
        .skin_positions_into(&body.forward_kinematics(&Pose::rest()), &mut rest)
        .unwrap();
    assert_eq!(rest.as_slice(), body.render.rest_positions());
    // Part labels follow the dominant weight.
    assert_eq!(body.render.part_labels()[NJ], 18);
    assert_eq!(body.render.part_labels()[NJ + 1], 13);
    // The result converts to the asset format and back.
    let again = BodyModel::from_bytes(&body.to_bytes().unwrap()).unwrap();
    assert_eq!(again.render.vertex_count(), NV);
    let _ = Quat::IDENTITY;
}

#[test]
fn smpl_npz_int64_kintree_and_no_betas() {
    let s = synthetic();
    let body =
        BodyModel::from_smpl_npz(&write_npz(&s, false, None), &SmplOptions::default()).unwrap();
    let min_y = s
        .v_template
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    assert!((body.source_offset.y as f64 + min_y).abs() < 1e-6);
}

#[test]
fn smpl_npz_errors_are_clear() {
    let s = synthetic();
    let missing = BodyModel::from_smpl_npz(
        &write_npz(&s, true, Some("weights")),
        &SmplOptions::default(),
    );
    assert!(
        matches!(&missing, Err(BodyError::Npz(m)) if m.contains("weights")),
        "{missing:?}"
    );
    let too_many = SmplOptions {
        betas: vec![0.0; 3],
        ..Default::default()
    };
    assert!(matches!(
        BodyModel::from_smpl_npz(&write_npz(&s, true, None), &too_many),
        Err(BodyError::Npz(_))
    ));
    assert!(matches!(
        BodyModel::from_smpl_npz(b"not a zip", &SmplOptions::default()),
        Err(BodyError::Npz(_))
    ));
    // Truncated archive.
    let npz = write_npz(&s, true, None);
    assert!(BodyModel::from_smpl_npz(&npz[..npz.len() / 2], &SmplOptions::default()).is_err());
}
