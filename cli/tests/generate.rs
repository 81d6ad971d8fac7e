//! `interdreamer generate` and `interdreamer eval interaction` through the CLI binary: the
//! sequence file it writes is a valid, round-tripping sequence of the world model, the summary
//! line reports what the file holds, and the dev-set evaluation meets the contact targets.

use std::process::Command;

use interdreamer_core::sequence::Sequence;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_interdreamer"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .args(args)
        .output()
        .expect("runs the CLI")
}

fn stdout_of(out: &std::process::Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn generate_writes_the_sequence_it_summarises() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("seq.json");
    let text = "A person lifts the small box with both hands and carries it to the left.";
    let out = run(&[
        "generate",
        "--text",
        text,
        "--seed",
        "3",
        "--out",
        path.to_str().expect("utf-8 path"),
    ]);
    let stdout = stdout_of(&out);
    let summary: serde_json::Value =
        serde_json::from_str(stdout.trim().lines().last().expect("a line")).expect("JSON");
    let json = std::fs::read_to_string(&path).expect("sequence written");
    let seq = Sequence::from_json(&json).expect("a valid sequence");
    assert_eq!(seq.to_json(), json, "round-trips byte for byte");
    assert_eq!(seq.prompt, text);
    assert_eq!(seq.seed, 3);
    assert_eq!(seq.generator.object_motion, "world_model:contact_vertices");
    assert_eq!(summary["frames"].as_u64(), Some(seq.frame_count() as u64));
    assert_eq!(summary["object"].as_str(), seq.object.as_deref());
    let touching = seq
        .contacts
        .iter()
        .filter(|c| !c.human_vertices.is_empty())
        .count();
    assert_eq!(summary["contact_frames"].as_u64(), Some(touching as u64));
    assert!(
        touching > 30,
        "the box is held: {touching} frames of contact"
    );
    // The object's pose at first contact came from the committed contact maps.
    let initial = seq
        .generator
        .initial_object_pose
        .as_deref()
        .expect("initial pose");
    assert!(initial.starts_with("retrieval:boxsmall/"), "{initial}");
    assert_eq!(summary["initial_object_pose"].as_str(), Some(initial));
    let moved = summary["retrieval"]["moved_mm"].as_f64().expect("moved");
    assert!((0.0..=100.0).contains(&moved), "{moved}");
    // CMD's contact map: the hands touch the box (SMPL parts 22 and 23 are the hands).
    let parts = summary["part_contact"].as_object().expect("part contact");
    assert!(parts.keys().any(|k| k.ends_with("hand")), "{parts:?}");
    assert!(
        parts
            .values()
            .all(|v| (0.0..=1.0).contains(&v.as_f64().unwrap_or(-1.0)))
    );
    for key in ["motion_ms", "retrieval_ms", "interaction_ms", "sequence_ms"] {
        let ms = summary["times_ms"][key].as_f64().expect("a stage time");
        assert!(ms > 0.0, "{key} = {ms}");
    }
    assert!(summary["hold_gap_p95_mm"].as_f64().expect("gap") < 30.0);
    assert!(summary["pene_pct"].as_f64().expect("pene") < 5.0);
    // The quality gates of this one sequence, and the outcome of each step on the box.
    let quality = &summary["quality"];
    let gates: Vec<&str> = quality["gates"]
        .as_array()
        .expect("gates")
        .iter()
        .map(|g| g["name"].as_str().expect("a gate name"))
        .collect();
    assert_eq!(
        gates,
        [
            "hold_p95_mm",
            "hold_window_mm",
            "pene_pct",
            "body_in_object_mm",
            "grip_slide_mm",
            "floating_frames"
        ]
    );
    // The deepest body vertex inside the box is placed: its SMPL part and frame.
    let inside = quality["gates"]
        .as_array()
        .and_then(|g| g.iter().find(|g| g["name"] == "body_in_object_mm"))
        .expect("the body-in-object gate");
    if inside["value"].as_f64().expect("a value") > 0.0 {
        let at = inside["at"].as_str().expect("where the deepest vertex is");
        let (part, frame) = at.split_once(", frame ").expect("`<part>, frame <n>`");
        assert!(interdreamer_core::body::JOINT_NAMES.contains(&part), "{at}");
        let frame: usize = frame.parse().expect("a frame number");
        assert!(frame < seq.frame_count(), "{at}");
    }
    let outcomes: Vec<(&str, bool)> = quality["outcomes"]
        .as_array()
        .expect("outcomes")
        .iter()
        .map(|o| {
            (
                o["kind"].as_str().expect("kind"),
                o["ok"].as_bool().expect("ok"),
            )
        })
        .collect();
    assert_eq!(outcomes, [("pick_up", true), ("carry", true)], "{quality}");
    let failures = summary["quality_failures"].as_array().expect("failures");
    assert_eq!(
        quality["ok"].as_bool(),
        Some(failures.is_empty()),
        "{summary}"
    );
    // The object moves: it was carried.
    let first = seq.world_from_object(0).expect("pose").translation;
    let last = seq
        .world_from_object(seq.frame_count() - 1)
        .expect("pose")
        .translation;
    assert!(first.distance(last) > 0.3);
}

#[test]
fn generate_rejects_an_unknown_variant_and_an_empty_prompt() {
    let out = run(&["generate", "--text", "pick up the box", "--variant", "nope"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown variant"));
    let out = run(&["generate", "--text", "   "]);
    assert!(!out.status.success());
}

#[test]
fn the_dev_prompts_keep_held_objects_in_the_hands() {
    let out = run(&[
        "eval",
        "interaction",
        "--prompts",
        "../shared/eval/planner_dev.jsonl",
        "--variants",
        "contact_vertices,no_action",
        "--json",
    ]);
    let stdout = stdout_of(&out);
    let rows: serde_json::Value =
        serde_json::from_str(stdout.trim().lines().last().expect("a line")).expect("JSON");
    let rows = rows.as_array().expect("rows");
    assert_eq!(rows.len(), 2);
    for row in rows {
        let get = |k: &str| row[k].as_f64().unwrap_or_else(|| panic!("{k} in {row}"));
        assert_eq!(get("prompts"), 40.0);
        assert_eq!(get("failed"), 0.0, "{row}");
        assert!(get("hold_frames") > 1000.0, "{row}");
    }
    let cv = &rows[0];
    assert_eq!(cv["variant"], "contact_vertices");
    let get = |k: &str| cv[k].as_f64().unwrap_or_else(|| panic!("{k} in {cv}"));
    // The targets: hold contact distance median under 1 cm, p95 under 3 cm, Pene. < 1%.
    assert!(get("hold_gap_median_mm") < 10.0, "{cv}");
    assert!(get("hold_gap_p95_mm") < 30.0, "{cv}");
    assert!(get("pene_pct") < 1.0, "{cv}");
    assert!(get("max_floor_penetration_mm") < 5.0, "{cv}");
    // Per-sequence quality: each gate's distribution over the prompts, and the failing prompts
    // with what failed; the kicked basketballs roll (their outcome passes).
    let gates = cv["gates"].as_array().expect("gates");
    assert_eq!(gates.len(), 6, "{cv}");
    for g in gates {
        let (median, p95, worst) = (g["median"].as_f64(), g["p95"].as_f64(), g["worst"].as_f64());
        let (median, p95, worst) = (
            median.expect("median"),
            p95.expect("p95"),
            worst.expect("worst"),
        );
        assert!(median <= p95 && p95 <= worst, "{g}");
    }
    let failing = cv["failing"].as_array().expect("failing prompts");
    let failed_gates: u64 = gates
        .iter()
        .map(|g| g["failed"].as_u64().expect("failed"))
        .sum();
    assert!(
        failing.len() as u64 <= failed_gates + get("outcomes_failed") as u64,
        "{cv}"
    );
    assert!(get("outcomes") > 40.0, "{cv}");
    for f in failing {
        let text = f["text"].as_str().expect("text").to_lowercase();
        let failures = f["failures"].as_array().expect("failures");
        assert!(!failures.is_empty(), "{f}");
        // Only the yoga ball (heavy, slow off the foot) still rolls short.
        let kick_failed = failures
            .iter()
            .any(|x| x.as_str().is_some_and(|x| x.contains(" kick:")));
        assert!(!kick_failed || text.contains("yoga"), "a kick failed: {f}");
    }
    // CMD against the committed physics-simulated references (`interdreamer-train
    // interaction-reference`), all 40 of the same motion.
    for row in rows {
        assert_eq!(row["cmd_prompts"].as_u64(), Some(40), "{row}");
        let cmd = row["cmd"].as_f64().expect("cmd");
        assert!(cmd > 0.0 && cmd < 0.1, "{row}");
    }
}

#[test]
fn without_retrieval_the_motion_placement_stays_and_cmd_has_no_reference() {
    let out = run(&[
        "generate",
        "--text",
        "A person lifts the small box with both hands and carries it to the left.",
        "--no-retrieval",
    ]);
    let summary: serde_json::Value =
        serde_json::from_str(stdout_of(&out).trim().lines().last().expect("a line")).expect("JSON");
    assert_eq!(summary["initial_object_pose"].as_str(), Some("intended"));
    assert!(summary["retrieval"].is_null());
    let out = run(&[
        "generate",
        "--text",
        "pick up the box",
        "--contact-maps",
        "no/such/file.idcm",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("contact maps"));
}
