//! `interdreamer eval realism` on the CMU walks and runs (`../shared/mocap/cmu`, or
//! `$INTERDREAMER_MOCAP_DIR`): the report's JSON line, a split by trial spread over the subjects,
//! each class's distance by feature group, and a metric that tells real walks from the same walks
//! played at half speed.

use std::path::{Path, PathBuf};
use std::process::Command;

fn mocap_dir() -> PathBuf {
    std::env::var_os("INTERDREAMER_MOCAP_DIR").map_or_else(
        || {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("..")
                .join("..")
                .join("shared")
                .join("mocap")
                .join("cmu")
        },
        PathBuf::from,
    )
}

fn realism(mocap: &Path) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_interdreamer"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .args(["eval", "realism", "--seeds", "2", "--mocap"])
        .arg(mocap)
        .output()
        .expect("runs the CLI");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("FMD against CMU walks"), "{stdout}");
    let last = stdout.lines().last().expect("a JSON line");
    serde_json::from_str(last).expect("the last line is JSON")
}

fn number(report: &serde_json::Value, key: &str) -> f64 {
    let value = key
        .split('.')
        .fold(report, |v, k| &v[k])
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {report}"));
    assert!(value.is_finite() && value >= 0.0, "{key} = {value}");
    value
}

#[test]
fn real_walks_are_near_each_other_and_half_speed_walks_are_not() {
    let dir = mocap_dir();
    let report = realism(&dir);
    assert_eq!(report["reference"], "cmu");
    assert!(
        report["fmd"]["library_blend"].is_null(),
        "no library exists"
    );
    assert!(number(&report, "windows") > 300.0, "{report}");
    assert!(number(&report, "heldout_windows") > 100.0, "{report}");
    assert!(number(&report, "synthesiser_windows") > 100.0, "{report}");
    let floor = number(&report, "fmd.mocap_heldout");
    number(&report, "fmd.synthesiser_walk");
    let clips = report["clips"].as_array().expect("clips");
    assert!(
        clips.len() >= 20,
        "the level walks of subjects 2 to 8: {}",
        clips.len()
    );
    let held: Vec<&str> = clips
        .iter()
        .filter(|c| c["held_out"] == true)
        .filter_map(|c| c["trial"].as_str())
        .collect();
    // A quarter of the trials, from more than one subject.
    assert!(
        held.len() * 4 >= clips.len() && held.len() * 3 <= clips.len(),
        "{held:?}"
    );
    let subjects: std::collections::BTreeSet<&str> = held.iter().map(|t| &t[..2]).collect();
    assert!(subjects.len() >= 2, "{held:?}");
    for c in clips {
        // Retargeted by rotation onto our bones, the IK meets its targets.
        assert!(number(c, "fit_error_mm") < 1.0, "{c}");
        assert!(number(c, "source_offset_mm") < 200.0, "{c}");
    }
    // Walks and runs, each with its floor and its distance by feature group.
    let classes = report["classes"].as_array().expect("classes");
    let names: Vec<&str> = classes.iter().filter_map(|c| c["class"].as_str()).collect();
    assert_eq!(names, ["walk", "run"]);
    for class in classes {
        assert!(number(class, "heldout_windows") > 20.0, "{class}");
        assert!(number(class, "fmd_heldout") > 0.0, "{class}");
        number(class, "fmd_synthesiser");
        let groups = class["groups"].as_array().expect("groups");
        assert_eq!(groups.len(), 6, "{class}");
        for g in groups {
            number(g, "synthesiser");
            number(g, "heldout");
        }
    }
    assert_eq!(classes[0]["fmd_heldout"].as_f64(), Some(floor));
    // Plain gait figures beside the distance: people walk with their elbows bent and swing
    // their wrists several decimetres.
    let walk_gait = &classes[0]["gait_mocap"];
    let elbow = number(walk_gait, "elbow_bend_deg");
    assert!((10.0..70.0).contains(&elbow), "{walk_gait}");
    assert!(number(walk_gait, "wrist_swing_m") > 0.2, "{walk_gait}");
    for class in classes {
        number(&class["gait_synthesiser"], "shoulder_hip_yaw_range_deg");
    }

    // The same folder with the held-out clips played at half speed (their frame time doubled):
    // the held-out set moves away from the reference.
    let slowed = tempfile::tempdir().expect("temp dir");
    std::fs::copy(dir.join("CMU-INDEX.md"), slowed.path().join("CMU-INDEX.md")).expect("index");
    let runs = classes[1]["clips"].as_array().expect("run clips");
    for c in clips.iter().chain(runs) {
        let trial = c["trial"].as_str().expect("trial");
        let subject = &trial[..2];
        let from = dir.join(subject).join(format!("{trial}.bvh"));
        let to_dir = slowed.path().join(subject);
        std::fs::create_dir_all(&to_dir).expect("subject folder");
        let text = std::fs::read_to_string(&from).expect("reads the clip");
        let text = if held.contains(&trial) {
            text.lines()
                .map(|l| {
                    if l.starts_with("Frame Time:") {
                        "Frame Time: 0.0166667".to_string()
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n")
        } else {
            text
        };
        std::fs::write(to_dir.join(format!("{trial}.bvh")), text).expect("writes the clip");
    }
    let slow = realism(slowed.path());
    let slow_floor = number(&slow, "fmd.mocap_heldout");
    eprintln!("floor {floor:.1}, half-speed held-out {slow_floor:.1}");
    assert!(
        slow_floor > 2.5 * floor,
        "half-speed walks {slow_floor} against real walks {floor}"
    );
}
