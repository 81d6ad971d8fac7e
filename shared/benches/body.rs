//! Body benchmarks on the committed body asset: skinning the contact mesh for 180 frames
//! (target < 5 ms), the render mesh (positions and normals) for one frame (target < 1 ms), and
//! the contact SDF, built and re-posed.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Quat, Vec3};
use interdreamer_core::body::{BodyModel, JOINT_COUNT, JointTransforms, Pose};
use interdreamer_core::rng::Rng;

const ASSET: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn random_pose(rng: &mut Rng) -> Pose {
    let mut pose = Pose::rest();
    for q in pose.local_rotations.iter_mut() {
        let axis = Vec3::new(
            rng.next_f32() - 0.5,
            rng.next_f32() - 0.5,
            rng.next_f32() - 0.5,
        )
        .try_normalize()
        .unwrap_or(Vec3::Y);
        *q = Quat::from_axis_angle(axis, rng.next_f32() - 0.5);
    }
    pose
}

fn bench(c: &mut Criterion) {
    let body = BodyModel::from_bytes(ASSET).expect("committed body asset decodes");
    let mut rng = Rng::new(7);
    let frames: Vec<JointTransforms> = (0..180)
        .map(|_| body.forward_kinematics(&random_pose(&mut rng)))
        .collect();
    assert_eq!(frames[0].world_positions.len(), JOINT_COUNT);

    let mut contact = vec![Vec3::ZERO; body.contact.vertex_count()];
    c.bench_function("skin contact mesh, 180 frames", |b| {
        b.iter(|| {
            for joints in &frames {
                body.contact
                    .skin_positions_into(black_box(joints), &mut contact)
                    .expect("buffer sized");
                black_box(&contact);
            }
        })
    });

    let mut positions = vec![Vec3::ZERO; body.render.vertex_count()];
    let mut normals = vec![Vec3::ZERO; body.render.vertex_count()];
    c.bench_function("skin render mesh (positions + normals), 1 frame", |b| {
        b.iter(|| {
            body.render
                .skin_into(black_box(&frames[1]), &mut positions, &mut normals)
                .expect("buffer sized");
            black_box(&positions);
        })
    });

    c.bench_function("forward kinematics + contact SDF build, 1 frame", |b| {
        b.iter(|| body.posed_sdf(black_box(&frames[2])).expect("sdf"))
    });

    // What scoring does per frame, in its heaviest case: re-pose the contact SDF built once,
    // then test 1,024 points in and in front of the chest (half of them inside the body).
    let mut sdf = body.posed_sdf(&frames[0]).expect("sdf");
    let mut posed = vec![Vec3::ZERO; body.contact.vertex_count()];
    body.contact
        .skin_positions_into(&frames[3], &mut posed)
        .expect("buffer sized");
    let chest = frames[3].world_positions[9];
    let points: Vec<Vec3> = (0..1024)
        .map(|_| {
            chest + Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32()) * 0.4
        })
        .collect();
    c.bench_function(
        "re-pose the contact SDF + 1,024 containment tests, 1 frame",
        |b| {
            b.iter(|| {
                sdf.update(black_box(&posed)).expect("same mesh");
                black_box(points.iter().filter(|p| sdf.contains(**p)).count())
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
