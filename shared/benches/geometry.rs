//! Geometry benchmarks: 10,000 exact signed-distance queries and 10,000 closest-point queries
//! on a real catalogue mesh (static/assets/objects/chairwood.idob, about 2k triangles), at
//! random points within 20 cm of its bounding box.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::rng::Rng;

fn bench(c: &mut Criterion) {
    for id in ["chairwood", "boxsmall"] {
        let path = format!(
            "{}/../static/assets/objects/{id}.idob",
            env!("CARGO_MANIFEST_DIR")
        );
        let bytes = std::fs::read(&path).expect("object asset");
        let model = ObjectModel::builtin(id, &bytes).expect("object");
        let bb = model.mesh.aabb();
        let (lo, hi) = (bb.min - Vec3::splat(0.2), bb.max + Vec3::splat(0.2));
        let mut rng = Rng::new(7);
        let points: Vec<Vec3> = (0..10_000)
            .map(|_| {
                Vec3::new(
                    rng.range_f32(lo.x, hi.x),
                    rng.range_f32(lo.y, hi.y),
                    rng.range_f32(lo.z, hi.z),
                )
            })
            .collect();
        c.bench_function(&format!("{id}_signed_distance_10k"), |b| {
            b.iter(|| black_box(model.sdf.signed_distances(black_box(&points))))
        });
        c.bench_function(&format!("{id}_closest_point_10k"), |b| {
            b.iter(|| black_box(model.sdf.project_many(black_box(&points))))
        });
        c.bench_function(&format!("{id}_contact_query_2cm_10k"), |b| {
            b.iter(|| {
                black_box(
                    points
                        .iter()
                        .filter_map(|&p| model.sdf.project_within(p, 0.02))
                        .count(),
                )
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
