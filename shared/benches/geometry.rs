//! Geometry benchmarks (target: under 2 ms for 10,000 grid queries of each kind): 10,000 exact and grid signed-distance queries, 10,000 exact and grid
//! closest-point queries, and the grid build, on a real catalogue mesh (static/assets/objects/chairwood.idob, about 2k triangles), at
//! random points within 20 cm of its bounding box.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use interdreamer_core::geometry::GridSdf;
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
        let grid = model.grid();
        c.bench_function(&format!("{id}_grid_signed_distance_10k"), |b| {
            b.iter(|| {
                black_box(
                    points
                        .iter()
                        .map(|&p| grid.signed_distance(p).unwrap_or(f32::INFINITY))
                        .sum::<f32>(),
                )
            })
        });
        c.bench_function(&format!("{id}_grid_closest_point_10k"), |b| {
            b.iter(|| black_box(points.iter().filter_map(|&p| grid.closest_point(p)).count()))
        });
        let mut build = c.benchmark_group("grid_build");
        build.sample_size(10);
        build.bench_function(id, |b| {
            b.iter(|| black_box(GridSdf::new(&model.mesh, &model.sdf).memory_bytes()))
        });
        build.finish();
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
