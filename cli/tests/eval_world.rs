//! `interdreamer eval world-model` on the committed evaluation sequences and models: a table per
//! group and one JSON line with every variant's Trans. Err, Rot. Err and Pene., seen and unseen
//! categories reported apart, the true poses scored alike, and contact vertices beating no action
//! and raw motion on translation.

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_interdreamer"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .args(args)
        .output()
        .expect("runs the CLI")
}

#[test]
fn the_table_has_every_variant_and_contact_vertices_beat_no_action() {
    let out = run(&["eval", "world-model", "--json"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("unseen categories:"), "{stdout}");
    let last = stdout.lines().last().expect("a JSON line");
    let report: serde_json::Value = serde_json::from_str(last).expect("JSON");
    let metric = |group: &str, variant: &str, key: &str| {
        report[group][variant][key]
            .as_f64()
            .unwrap_or_else(|| panic!("{group}.{variant}.{key} missing in {last}"))
    };
    assert_eq!(report["split"], "test", "{last}");
    let variants = ["no_action", "markers", "raw_motion", "contact_vertices"];
    for group in ["variants", "seen", "unseen"] {
        for v in variants {
            for key in ["trans_err_mm", "rot_err", "pene_pct"] {
                let x = metric(group, v, key);
                assert!(x.is_finite() && x >= 0.0, "{group}.{v}.{key} = {x}");
            }
            assert!(
                metric(group, v, "windows") > 10.0,
                "{group}.{v}: few windows"
            );
        }
    }
    // Each variant's row is the mean over its committed seeds, each of which is also reported
    // alone: the product file (seed 0) first.
    for v in variants {
        let seeds = report["seeds"][v].as_array().expect("seeds");
        let numbers: Vec<u64> = seeds.iter().filter_map(|s| s["seed"].as_u64()).collect();
        assert_eq!(numbers, [0, 1, 2], "{v}: {last}");
        assert_eq!(seeds[0]["file"], format!("world_{v}_h4f12.onnx"));
        for (group, key) in [("variants", "all"), ("seen", "seen"), ("unseen", "unseen")] {
            for metric_key in ["trans_err_mm", "pene_pct"] {
                let each: Vec<f64> = seeds
                    .iter()
                    .map(|s| s[key][metric_key].as_f64().expect("a seed's score"))
                    .collect();
                let mean = each.iter().sum::<f64>() / each.len() as f64;
                let row = metric(group, v, metric_key);
                assert!(
                    (row - mean).abs() < 1e-3 * mean.max(1.0),
                    "{group}.{v}.{metric_key} = {row}, the seeds' mean {mean}"
                );
                // The spread is the seeds' sample standard deviation.
                let sd = (each.iter().map(|x| (x - mean).powi(2)).sum::<f64>()
                    / (each.len() - 1) as f64)
                    .sqrt();
                let reported = report["spread"][v][key][metric_key]
                    .as_f64()
                    .expect("a spread");
                assert!(
                    (reported - sd).abs() < 1e-3 * sd.max(1e-3),
                    "spread.{v}.{key}.{metric_key} = {reported}, expected {sd}"
                );
            }
        }
    }
    assert!(stdout.contains("per seed"), "{stdout}");
    // Per category: every window is in exactly one category, and the held-out categories' windows
    // are the unseen group's.
    let categories = report["per_category"].as_object().expect("per_category");
    let unseen: Vec<&str> = report["unseen_categories"]
        .as_array()
        .expect("unseen_categories")
        .iter()
        .filter_map(|c| c.as_str())
        .collect();
    assert!(
        !unseen.is_empty() && unseen.len() < categories.len(),
        "{unseen:?}"
    );
    let windows = |pick: &dyn Fn(&str) -> bool| -> f64 {
        categories
            .iter()
            .filter(|(c, _)| pick(c))
            .map(|(_, row)| {
                row["contact_vertices"]["windows"]
                    .as_f64()
                    .expect("windows")
            })
            .sum()
    };
    assert_eq!(
        windows(&|_| true),
        metric("variants", "contact_vertices", "windows")
    );
    assert_eq!(
        windows(&|c| unseen.contains(&c)),
        metric("unseen", "contact_vertices", "windows")
    );
    assert!(stdout.contains("per category"), "{stdout}");
    // The references score the same windows, and a learned model must beat leaving the object
    // where it was.
    for r in ["still", "constant_velocity", "contact_prior"] {
        let x = metric("reference", r, "trans_err_mm");
        assert!(x.is_finite() && x >= 0.0, "reference.{r} = {x}");
    }
    assert!(
        metric("variants", "contact_vertices", "trans_err_mm")
            < metric("reference", "still", "trans_err_mm"),
        "the contact-vertex model does no better than a still object"
    );
    // The network earns its keep over the kinematic prior it corrects.
    assert!(
        metric("variants", "contact_vertices", "trans_err_mm")
            < metric("reference", "contact_prior", "trans_err_mm"),
        "the contact-vertex model does no better than its prior alone"
    );
    // The true poses scored as a prediction: no error, on the same windows, and the data's own
    // penetration (the simulated hands close into what they grip, so it is not zero).
    for (group, of) in [("all", "variants"), ("seen", "seen"), ("unseen", "unseen")] {
        assert_eq!(metric("truth", group, "trans_err_mm"), 0.0);
        assert_eq!(
            metric("truth", group, "windows"),
            metric(of, "contact_vertices", "windows")
        );
        let pene = metric("truth", group, "pene_pct");
        assert!(pene > 0.0 && pene < 5.0, "truth.{group}.pene_pct = {pene}");
    }
    assert!(stdout.contains("physics_truth"), "{stdout}");
    let actions = report["per_action"].as_object().expect("per_action");
    assert!(actions.len() >= 6, "only {} action families", actions.len());
    for (action, row) in actions {
        for name in variants
            .iter()
            .chain(&["still", "constant_velocity", "contact_prior"])
        {
            assert!(
                row[name]["trans_err_mm"]
                    .as_f64()
                    .is_some_and(f64::is_finite),
                "per_action.{action}.{name}"
            );
        }
    }
    // What the human shows the model matters: the contact-vertex model beats the model that
    // sees no human at all on translation, overall and on categories it never saw.
    for group in ["variants", "unseen"] {
        let trans = |v| metric(group, v, "trans_err_mm");
        assert!(
            trans("contact_vertices") < trans("no_action"),
            "{group}: contact vertices {} mm vs no action {} mm",
            trans("contact_vertices"),
            trans("no_action")
        );
    }
    // And what it shows matters: on these sequences as a whole, the contact vertices beat the
    // joints and the body markers. Over three seeds of each (data ca1199794543d126), contact
    // vertices scored 30.3 to 33.6 mm here and markers 33.5 to 38.2 (means 31.8 and 35.5); on the
    // whole test split (5,836 windows) 34.5 to 34.7 against 35.1 to 38.1. docs/world-model.md has
    // the comparison. Pene. is not asserted: markers lead here by about one sd.
    let trans = |v| metric("variants", v, "trans_err_mm");
    for other in ["raw_motion", "markers"] {
        assert!(
            trans("contact_vertices") < trans(other),
            "contact vertices {} mm vs {other} {} mm",
            trans("contact_vertices"),
            trans(other)
        );
    }
}

/// `--product-only` scores each variant's product file alone, and gives what the full run reports
/// for that file.
#[test]
fn product_only_scores_the_product_model_alone() {
    let report = |extra: &[&str]| {
        let mut args = vec![
            "eval",
            "world-model",
            "--json",
            "--limit",
            "4",
            "--variants",
            "contact_vertices",
        ];
        args.extend_from_slice(extra);
        let out = run(&args);
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let last = stdout.lines().last().expect("a JSON line").to_string();
        serde_json::from_str::<serde_json::Value>(&last).expect("JSON")
    };
    let all = report(&[]);
    let product = report(&["--product-only"]);
    let v = "contact_vertices";
    assert_eq!(product["seeds"][v].as_array().map(Vec::len), Some(1));
    assert!(product["spread"].get(v).is_none());
    assert_eq!(all["seeds"][v][0], product["seeds"][v][0]);
    assert_eq!(product["variants"][v], product["seeds"][v][0]["all"]);
    // Over three seeds the mean is not the product model's score (the seeds differ).
    assert_ne!(all["variants"][v], product["variants"][v]);
}

/// The sequences are scored on several threads and merged in order: one thread or three give
/// the same report, to the last digit.
#[test]
fn the_report_does_not_depend_on_the_thread_count() {
    let json = |threads: &str| {
        let out = run(&[
            "eval",
            "world-model",
            "--json",
            "--limit",
            "5",
            "--variants",
            "markers",
            "--threads",
            threads,
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        stdout.lines().last().expect("a JSON line").to_string()
    };
    let one = json("1");
    assert!(one.contains("\"sequences\":5"), "{one}");
    assert_eq!(one, json("3"));
}

#[test]
fn missing_data_or_models_are_clear_errors() {
    let out = run(&["eval", "world-model", "--data", "no/such/dir"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/dir"));
    let out = run(&["eval", "world-model", "--models", "no/such/models"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/models"));
    let out = run(&["eval", "world-model", "--variants", "telepathy"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("telepathy"));
}

/// `--split val` scores the validation split instead of the test split: the committed evaluation
/// sequences are all test sequences, so it finds none and says so; a split that is neither is
/// refused.
#[test]
fn the_split_option_chooses_what_is_scored() {
    let out = run(&["eval", "world-model", "--split", "val", "--json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(stderr.contains("no val-split sequences"), "{stderr}");
    let out = run(&["eval", "world-model", "--split", "train"]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("invalid value 'train'"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
