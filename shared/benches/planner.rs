//! The built-in planner's speed: the target is under 1 ms per prompt, native.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use interdreamer_core::plan::{build_llm_prompt, parse_llm_response, plan_builtin};

const PROMPTS: &[&str] = &[
    "A person picks up the small box with the right hand and walks forward.",
    "Someone sits down on the yoga ball.",
    "With both hands, a person clutches a heavy backpack firmly and brings it close to their body, then steps to the left with their left leg.",
    "After sitting on the chair for 3 seconds, the man stands up and walks forward two metres.",
    "A man walks two steps forward, picks up the large box with both hands, turns 180 degrees, carries it 3 metres forward, puts it down, and then sits on it for five seconds.",
    "The man does not sit on the chair; instead he pushes it to the left with both hands.",
    "Somebody wheels the trolley luggage behind them using the right hand.",
    "hello",
];

fn bench(c: &mut Criterion) {
    // The first call builds the lexicon index; keep that out of the timing.
    let _ = plan_builtin(PROMPTS[0]);
    c.bench_function("plan_builtin/short", |b| {
        b.iter(|| plan_builtin(black_box(PROMPTS[0])))
    });
    c.bench_function("plan_builtin/long_multi_step", |b| {
        b.iter(|| plan_builtin(black_box(PROMPTS[4])))
    });
    c.bench_function("plan_builtin/all_8_prompts", |b| {
        b.iter(|| {
            for p in PROMPTS {
                let _ = black_box(plan_builtin(black_box(p)));
            }
        })
    });
    // Every line of the wide set: open vocabulary, sentences without an object, typing slips.
    let wide: Vec<String> = include_str!("../src/plan/eval_wide.jsonl")
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v["text"].as_str().map(str::to_string))
        .collect();
    c.bench_function("plan_builtin/wide_set_295_lines", |b| {
        b.iter(|| {
            for p in &wide {
                let _ = black_box(plan_builtin(black_box(p)));
            }
        })
    });
    let long: String = PROMPTS[4].repeat(10).chars().take(2000).collect();
    c.bench_function("plan_builtin/2000_chars", |b| {
        b.iter(|| plan_builtin(black_box(&long)))
    });
    let answer = r#"{"reasoning":["x"],"object":"boxlarge","body_parts":["left_hand","right_hand"],"rewritten":"a person picks up an object with both hands.","actions":[{"type":"approach"},{"type":"pick_up","hands":"both"}]}"#;
    c.bench_function("llm/build_prompt+parse_response", |b| {
        b.iter(|| {
            let m = build_llm_prompt(black_box(PROMPTS[2]));
            (m.len(), parse_llm_response(black_box(answer)))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
