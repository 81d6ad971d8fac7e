//! Motion synthesis benchmarks (target: 10 s of motion in under 5 ms native): a 10 s walk, and a
//! 10 s multi-step script (approach, pick up, carry, put down, sit).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use interdreamer_core::body::BodyModel;
use interdreamer_core::motion::{FPS, ObjectSpec, Rig, synthesize};
use interdreamer_core::object::by_id;
use interdreamer_core::plan::{Action, Direction, Hands, Plan};

const ASSET: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn plan(object: &str, actions: Vec<Action>) -> Plan {
    Plan::scripted(object, actions)
}

fn bench(c: &mut Criterion) {
    let body = BodyModel::from_bytes(ASSET).expect("body asset");
    let rig = Rig::for_body(&body).expect("rig");
    let walk = |d: f32| Action::Walk {
        direction: Direction::Forward,
        pace: None,
        distance_m: Some(d),
        steps: None,
        duration_s: None,
    };
    let cases = [
        ("walk_10s", plan("boxmedium", vec![walk(13.0)]), "boxmedium"),
        (
            "script_10s",
            plan(
                "chairwood",
                vec![
                    Action::Approach { duration_s: None },
                    Action::PickUp {
                        hands: Hands::Both,
                        duration_s: None,
                    },
                    Action::Carry {
                        hands: Hands::Both,
                        direction: Direction::Forward,
                        distance_m: Some(2.0),
                        steps: None,
                        duration_s: None,
                    },
                    Action::PutDown { duration_s: None },
                    Action::SitOn { duration_s: None },
                ],
            ),
            "chairwood",
        ),
    ];
    for (name, p, object) in cases {
        let spec = ObjectSpec::from_category(by_id(object).expect("category"));
        let frames = synthesize(&p, &rig, &spec, 1)
            .expect("synthesises")
            .frame_count();
        let seconds = frames as f32 / FPS as f32;
        c.bench_function(
            &format!("synthesize {name} ({seconds:.1} s, {frames} frames)"),
            |b| b.iter(|| synthesize(black_box(&p), &rig, &spec, 1).map(|m| m.frame_count())),
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
