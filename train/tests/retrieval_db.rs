//! `interdreamer-train retrieval-db`: records taken where contact is established, pairs that
//! really touch, keys from the parts that touch, and the same bytes for the same data.

use interdreamer_core::body::BodyPart;
use interdreamer_core::retrieval::ContactMapDb;
use interdreamer_train::assets::{default_assets_dir, load_body, load_object};
use interdreamer_train::generate::{GenConfig, generate};
use interdreamer_train::retrieval_db::{MIN_PART_VERTICES, SETTLE_FRAMES, build};
use interdreamer_train::sequence::{HoiSequence, SequenceDir};
use interdreamer_train::sim::SimConfig;

#[test]
fn records_pair_touching_vertices_at_the_established_contact() {
    let data = tempfile::tempdir().unwrap();
    let assets = default_assets_dir();
    let cfg = GenConfig {
        out: data.path().to_path_buf(),
        sequences: 8,
        seed: 7,
        threads: 1,
        max_frames: 150,
        sim: SimConfig::default(),
    };
    assert_eq!(generate(&assets, &cfg).unwrap(), 8);
    let (db, stats) = build(data.path(), &assets, "all", 12).unwrap();
    assert_eq!(stats.sequences, 8);
    assert_eq!(stats.records + stats.skipped + stats.over_cap, 8);
    assert!(stats.records >= 3, "{stats:?}");
    assert_eq!(db.record_count(), stats.records);

    let body = load_body(&assets).unwrap();
    let masks = body.contact.coarse_masks();
    for c in &db.categories {
        let object = load_object(&assets.join("objects"), &c.category).unwrap();
        for r in &c.records {
            let seq = HoiSequence::read_dir(&data.path().join(format!("{:06}", r.source))).unwrap();
            assert_eq!(seq.info.category, c.category);
            let frame = usize::from(r.frame);
            // The fullest contact within the first frames of contact.
            let first = seq
                .human_contacts
                .iter()
                .position(|h| !h.is_empty())
                .unwrap();
            assert!(frame >= first && frame < first + SETTLE_FRAMES);
            let labelled = &seq.human_contacts[frame];
            let joints = body.forward_kinematics(&seq.poses[frame]);
            let object_from_world = seq.world_from_object[frame].inverse();
            for p in &r.pairs {
                assert!(labelled.contains(&u32::from(p.human_vertex)));
                // The pair touches: the sample is near the vertex (labels use 2 cm; samples are
                // about 1.5 cm apart on these objects).
                let v = body
                    .contact
                    .skin_vertex(&joints, usize::from(p.human_vertex))
                    .unwrap();
                let q = object_from_world.transform_point(v);
                let s = object.surface_samples[usize::from(p.object_sample)].point;
                // It is the object's nearest sample to the vertex.
                let nearest = object
                    .surface_samples
                    .iter()
                    .map(|t| q.distance(t.point))
                    .fold(f32::INFINITY, f32::min);
                assert!(q.distance(s) <= nearest + 1e-5, "not the nearest sample");
                assert!(q.distance(s) < 0.06, "{} apart", q.distance(s));
            }
            // The key: every part with enough labelled vertices, and only those.
            for part in BodyPart::ALL {
                let n = labelled
                    .iter()
                    .filter(|&&v| masks[v as usize] & part.bit() != 0)
                    .count();
                assert_eq!(
                    r.parts & part.bit() != 0,
                    n >= MIN_PART_VERTICES,
                    "{part:?}"
                );
            }
        }
    }
    // Deterministic, and the bytes decode to the same database.
    let (again, _) = build(data.path(), &assets, "all", 12).unwrap();
    let bytes = db.encode().unwrap();
    assert_eq!(again.encode().unwrap(), bytes);
    assert_eq!(ContactMapDb::decode(&bytes).unwrap(), db);
    // The cap per (category, parts) holds.
    let (capped, capped_stats) = build(data.path(), &assets, "all", 1).unwrap();
    for c in &capped.categories {
        let mut keys: Vec<u16> = c.records.iter().map(|r| r.parts).collect();
        let n = keys.len();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), n, "one record per key");
    }
    assert_eq!(
        capped_stats.records + capped_stats.over_cap,
        stats.records + stats.over_cap
    );
}
