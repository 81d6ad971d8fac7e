//! `interdreamer eval realism` on the CMU walks (`../shared/mocap/cmu`, or
//! `$INTERDREAMER_MOCAP_DIR`): the report's JSON line, a split by trial spread over the subjects,
//! and a metric that tells real walks from the same walks played at half speed.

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
        let fit = number(c, "fit_error_mm");
        assert!(fit < 150.0, "{c}");
    }

    // The same folder with the held-out clips played at half speed (their frame time doubled):
    // the held-out set moves away from the reference.
    let slowed = tempfile::tempdir().expect("temp dir");
    std::fs::copy(dir.join("CMU-INDEX.md"), slowed.path().join("CMU-INDEX.md")).expect("index");
    for c in clips {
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
