//! `interdreamer eval realism`: how far the synthesiser's walking and running are from people's,
//! as the Fréchet distance of window features ([`interdreamer_core::metrics::realism`]) against
//! CMU motion capture, with the distance between two sets of real clips as the floor.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use interdreamer_core::body::{BodyModel, HUMANML3D_JOINT_COUNT};
use interdreamer_core::hash::fnv1a64;
use interdreamer_core::metrics::realism::{
    COMPONENTS, FEATURE_GROUPS, FeatureSpace, FootHeights, GaitFigures, Joints, WINDOW_FRAMES,
    clean_window_features, columns, fmd, gait_figures, ground, leading_reference_frames,
    window_features,
};
use interdreamer_core::motion::HumanMotion;
use interdreamer_core::motion::fit::{fit_error, fit_joint_positions};
use interdreamer_core::motion::import::bvh::{
    bvh_joint_positions, bvh_source_joint_positions, parse,
};
use serde::Serialize;

/// A kind of motion scored against the CMU clips of that kind.
pub struct MotionClass {
    pub name: &'static str,
    /// Whether CMU's description of a trial is this kind of motion.
    pub describes: fn(&str) -> bool,
    /// The prompts the synthesiser is scored on (each with every seed); the frames of their
    /// `walk` steps (a run is a walk at a running pace) are its windows.
    pub prompts: &'static [&'static str],
}

/// Walks on level ground, and runs.
pub const CLASSES: [MotionClass; 2] = [
    MotionClass {
        name: "walk",
        describes: is_level_walk,
        prompts: &[
            "a person walks forward ten steps",
            "a person walks slowly forward",
            "a person walks briskly forward",
            "someone walks forward and then walks back",
        ],
    },
    MotionClass {
        name: "run",
        describes: is_run,
        prompts: &[
            "a person runs forward",
            "a person jogs forward",
            "someone runs forward ten metres",
        ],
    },
];

/// Arguments of `interdreamer eval realism`.
#[derive(Debug, clap::Args)]
pub struct EvalRealismArgs {
    /// The CMU clips: a folder of `<subject>/<trial>.bvh` with CMU's descriptions in
    /// `CMU-INDEX.md`.
    #[arg(long, default_value = "../shared/mocap/cmu")]
    pub mocap: PathBuf,
    /// Seeds of the synthesiser's walks (1..=N).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Print one JSON object instead of the table (its last line).
    #[arg(long)]
    pub json: bool,
}

/// One motion-capture clip as scored.
#[derive(Debug, Clone, Serialize)]
pub struct ClipReport {
    pub trial: String,
    pub description: String,
    /// Held out from the reference (the floor compares these with the rest).
    pub held_out: bool,
    pub frames: usize,
    pub windows: usize,
    /// Windows left out for a glitch of the recording (a joint faster than 10 m/s).
    pub glitch_windows: usize,
    /// The IK fit's mean residual from the retargeted joint targets, mm.
    pub fit_error_mm: f32,
    /// Mean distance of the retargeted joints from the clip's own (scaled) joints, relative to
    /// the root, mm: the difference in proportions and joint placement of the two skeletons.
    pub source_offset_mm: f32,
}

/// FMD of one feature group alone (in its own principal directions).
#[derive(Debug, Clone, Serialize)]
pub struct GroupFmd {
    pub group: &'static str,
    pub synthesiser: f64,
    pub heldout: f64,
}

/// One motion class as scored.
#[derive(Debug, Clone, Serialize)]
pub struct ClassReport {
    pub class: &'static str,
    /// Windows of the reference set (the class's clips not held out).
    pub windows: usize,
    pub heldout_windows: usize,
    pub synthesiser_windows: usize,
    pub fmd_synthesiser: f64,
    /// The floor: held-out clips against the reference.
    pub fmd_heldout: f64,
    pub synthesiser_over_floor: f64,
    /// Which features differ: each group's own FMD.
    pub groups: Vec<GroupFmd>,
    /// Plain gait figures, the mean over the class's clips and over the synthesiser's steps.
    pub gait_mocap: GaitFigures,
    pub gait_synthesiser: GaitFigures,
    pub clips: Vec<ClipReport>,
}

/// The mean of `figures` (zero for none).
fn mean_gait(figures: &[GaitFigures]) -> GaitFigures {
    let n = figures.len().max(1) as f32;
    GaitFigures {
        elbow_bend_deg: figures.iter().map(|g| g.elbow_bend_deg).sum::<f32>() / n,
        shoulder_hip_yaw_range_deg: figures
            .iter()
            .map(|g| g.shoulder_hip_yaw_range_deg)
            .sum::<f32>()
            / n,
        wrist_swing_m: figures.iter().map(|g| g.wrist_swing_m).sum::<f32>() / n,
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Fmd {
    pub synthesiser_walk: f64,
    /// Blends of motion-library clips: none exists yet.
    pub library_blend: Option<f64>,
    pub mocap_heldout: f64,
}

/// The report; its JSON form is the command's last line. The top-level figures are the walks'.
#[derive(Debug, Clone, Serialize)]
pub struct RealismReport {
    pub reference: &'static str,
    /// Windows of the reference set (walk clips not held out).
    pub windows: usize,
    pub heldout_windows: usize,
    pub synthesiser_windows: usize,
    pub fmd: Fmd,
    /// `fmd.synthesiser_walk / fmd.mocap_heldout` (the target is at most 2).
    pub synthesiser_over_floor: f64,
    /// The walk clips.
    pub clips: Vec<ClipReport>,
    /// Every class, walks first.
    pub classes: Vec<ClassReport>,
}

/// CMU's description of every trial, from the lines `NN_MM  description` of `CMU-INDEX.md`.
pub fn read_descriptions(index: &str) -> BTreeMap<String, String> {
    index
        .lines()
        .filter_map(|line| {
            let line = line.trim();
            let (trial, rest) = line.split_once(char::is_whitespace)?;
            let ok = trial.len() == 5
                && trial.as_bytes()[2] == b'_'
                && trial.chars().filter(|c| c.is_ascii_digit()).count() == 4;
            ok.then(|| (trial.to_string(), rest.trim().to_string()))
        })
        .collect()
}

/// Whether CMU's description names a walk on level ground ("walk", "slow walk", "brisk walk",
/// "walk/stride", "walk, exaggerated stride"), not a walk among other things.
pub fn is_level_walk(description: &str) -> bool {
    let d = description.to_ascii_lowercase();
    let d = d
        .strip_prefix("slow ")
        .or_else(|| d.strip_prefix("brisk "))
        .unwrap_or(&d);
    d.starts_with("walk") && !d.contains("terrain") && !d.contains(" - ")
}

/// Whether CMU's description names a run ("run", "run/jog").
pub fn is_run(description: &str) -> bool {
    description.to_ascii_lowercase().starts_with("run")
}

/// The trials held out from the reference: of each subject with two trials or more (the
/// `NN` of `NN_MM`), a quarter of them rounded up, the first in the order of their names' hash.
/// The split is by trial, spread over the subjects, and does not depend on the order the files
/// are listed in.
pub fn held_out(trials: &[String]) -> Vec<String> {
    let mut by_subject: BTreeMap<&str, Vec<&String>> = BTreeMap::new();
    for t in trials {
        by_subject
            .entry(t.get(..2).unwrap_or(t))
            .or_default()
            .push(t);
    }
    let mut out = Vec::new();
    for (_, mut group) in by_subject {
        if group.len() < 2 {
            continue;
        }
        group.sort_by_key(|t| (fnv1a64(t.bytes()), (*t).clone()));
        let n = group.len().div_ceil(4);
        out.extend(group.into_iter().take(n).cloned());
    }
    out.sort();
    out
}

/// The 22 joints of every frame of `motion` on `body`.
fn joint_frames(
    body: &BodyModel,
    motion: &HumanMotion,
    frames: std::ops::Range<usize>,
) -> Vec<Joints> {
    frames
        .filter_map(|f| motion.poses.get(f))
        .map(|pose| {
            let joints = body.forward_kinematics(pose);
            std::array::from_fn(|j| joints.world_positions[j])
        })
        .collect()
}

/// A clip on our skeleton.
struct Retargeted {
    /// Joints per frame, the leading reference pose dropped, grounded.
    frames: Vec<Joints>,
    /// The IK fit's mean residual from its targets, mm.
    fit_error_mm: f32,
    /// How far the joints are from the clip's own, relative to the root, mm.
    source_offset_mm: f32,
}

/// Retargets one BVH clip onto `body`.
fn retarget(body: &BodyModel, path: &Path, feet: FootHeights) -> anyhow::Result<Retargeted> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let bvh = parse(&text).with_context(|| format!("{}", path.display()))?;
    let (targets, _) = bvh_joint_positions(&body.skeleton, &bvh)?;
    let (source, _) = bvh_source_joint_positions(&body.skeleton, &bvh)?;
    let motion = fit_joint_positions(&body.skeleton, &targets)?;
    let fit = fit_error(&body.skeleton, &targets, &motion)?;
    let frames = joint_frames(body, &motion, 0..motion.poses.len());
    let skip = leading_reference_frames(&frames);
    let mut error = 0.0_f64;
    let mut count = 0usize;
    for (fitted, theirs) in frames.iter().zip(&source).skip(skip) {
        for j in 1..HUMANML3D_JOINT_COUNT {
            let ours = fitted[j] - fitted[0];
            error += f64::from(ours.distance(theirs[j] - theirs[0]));
            count += 1;
        }
    }
    let mut frames = frames[skip..].to_vec();
    ground(&mut frames, feet);
    Ok(Retargeted {
        frames,
        fit_error_mm: 1e3 * fit.mean_m,
        source_offset_mm: (1e3 * error / count.max(1) as f64) as f32,
    })
}

/// The synthesiser's motion of a class: the frames of every `walk` step of its prompts.
fn synthesised(
    body: &BodyModel,
    class: &MotionClass,
    seeds: u64,
) -> anyhow::Result<Vec<Vec<Joints>>> {
    let mut out = Vec::new();
    for text in class.prompts {
        let plan = interdreamer_core::plan::plan_builtin(text)?;
        for seed in 1..=seeds.max(1) {
            let motion = interdreamer_core::pipeline::synthesize_motion(&plan, body, None, seed)?;
            for step in motion.steps.iter().filter(|s| s.kind == "walk") {
                if step.end_frame - step.start_frame >= WINDOW_FRAMES {
                    out.push(joint_frames(
                        body,
                        &motion,
                        step.start_frame..step.end_frame,
                    ));
                }
            }
        }
    }
    anyhow::ensure!(
        !out.is_empty(),
        "the synthesiser produced no walk steps for the {} prompts",
        class.name
    );
    Ok(out)
}

/// Every BVH clip in `dir` (`<subject>/<trial>.bvh`), sorted by trial.
fn list_clips(dir: &Path) -> anyhow::Result<Vec<(String, PathBuf)>> {
    let mut clips = Vec::new();
    let subjects =
        std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
    for subject in subjects {
        let subject = subject?.path();
        if !subject.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(&subject)? {
            let file = file?.path();
            let Some(trial) = file
                .file_stem()
                .and_then(|s| s.to_str())
                .filter(|_| file.extension().is_some_and(|e| e == "bvh"))
            else {
                continue;
            };
            clips.push((trial.to_string(), file.clone()));
        }
    }
    clips.sort();
    Ok(clips)
}

/// Scores one class: its clips split by trial, the synthesiser's motion against the reference,
/// and the held-out clips against it (the floor), overall and by feature group.
fn score_class(
    class: &MotionClass,
    all_clips: &[(String, PathBuf)],
    descriptions: &BTreeMap<String, String>,
    body: &BodyModel,
    seeds: u64,
) -> anyhow::Result<ClassReport> {
    let clips: Vec<&(String, PathBuf)> = all_clips
        .iter()
        .filter(|(t, _)| descriptions.get(t).is_some_and(|d| (class.describes)(d)))
        .collect();
    anyhow::ensure!(
        clips.len() >= 4,
        "{} {} clips; at least 4 are needed to hold some out",
        clips.len(),
        class.name
    );
    let trials: Vec<String> = clips.iter().map(|(t, _)| t.clone()).collect();
    let held = held_out(&trials);
    let feet = FootHeights::of(&body.skeleton);
    let mut reference = Vec::new();
    let mut heldout = Vec::new();
    let mut reports = Vec::new();
    let mut gait_mocap = Vec::new();
    for (trial, path) in clips {
        let Retargeted {
            frames,
            fit_error_mm,
            source_offset_mm,
        } = retarget(body, path, feet)?;
        let (windows, glitches) = clean_window_features(&frames, feet);
        gait_mocap.push(gait_figures(&frames));
        let is_held = held.contains(trial);
        reports.push(ClipReport {
            trial: trial.clone(),
            description: descriptions.get(trial).cloned().unwrap_or_default(),
            held_out: is_held,
            frames: frames.len(),
            windows: windows.len(),
            glitch_windows: glitches,
            fit_error_mm,
            source_offset_mm,
        });
        if is_held {
            heldout.extend(windows);
        } else {
            reference.extend(windows);
        }
    }
    let synthesised = synthesised(body, class, seeds)?;
    let gait_synthesiser: Vec<GaitFigures> = synthesised.iter().map(|f| gait_figures(f)).collect();
    let synthesiser: Vec<Vec<f64>> = synthesised
        .iter()
        .flat_map(|frames| window_features(frames, feet))
        .collect();
    let distance = |reference: &[Vec<f64>], heldout: &[Vec<f64>], synth: &[Vec<f64>]| {
        let width = reference.first().map_or(0, Vec::len);
        let space = FeatureSpace::fit(reference, COMPONENTS.min(width))?;
        anyhow::Ok((
            fmd(&space, synth, reference)?,
            fmd(&space, heldout, reference)?,
        ))
    };
    let (fmd_synthesiser, fmd_heldout) = distance(&reference, &heldout, &synthesiser)?;
    let groups = FEATURE_GROUPS
        .iter()
        .map(|(group, range)| {
            let (synthesiser, heldout) = distance(
                &columns(&reference, range.clone()),
                &columns(&heldout, range.clone()),
                &columns(&synthesiser, range.clone()),
            )?;
            anyhow::Ok(GroupFmd {
                group,
                synthesiser,
                heldout,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(ClassReport {
        class: class.name,
        windows: reference.len(),
        heldout_windows: heldout.len(),
        synthesiser_windows: synthesiser.len(),
        fmd_synthesiser,
        fmd_heldout,
        synthesiser_over_floor: fmd_synthesiser / fmd_heldout.max(1e-12),
        groups,
        gait_mocap: mean_gait(&gait_mocap),
        gait_synthesiser: mean_gait(&gait_synthesiser),
        clips: reports,
    })
}

/// Scores the synthesiser's walking and running against the CMU clips in `args.mocap`.
pub fn realism_report(args: &EvalRealismArgs, body: &BodyModel) -> anyhow::Result<RealismReport> {
    let index_path = args.mocap.join("CMU-INDEX.md");
    let index = std::fs::read_to_string(&index_path)
        .with_context(|| format!("cannot read {}", index_path.display()))?;
    let descriptions = read_descriptions(&index);
    let clips = list_clips(&args.mocap)?;
    let classes = CLASSES
        .iter()
        .map(|c| {
            score_class(c, &clips, &descriptions, body, args.seeds)
                .with_context(|| format!("{} in {}", c.name, args.mocap.display()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let walk = classes.first().context("no motion classes")?.clone();
    Ok(RealismReport {
        reference: "cmu",
        windows: walk.windows,
        heldout_windows: walk.heldout_windows,
        synthesiser_windows: walk.synthesiser_windows,
        fmd: Fmd {
            synthesiser_walk: walk.fmd_synthesiser,
            library_blend: None,
            mocap_heldout: walk.fmd_heldout,
        },
        synthesiser_over_floor: walk.synthesiser_over_floor,
        clips: walk.clips,
        classes,
    })
}

/// `interdreamer eval realism`.
pub fn eval_realism(args: EvalRealismArgs, body: &BodyModel) -> anyhow::Result<()> {
    let report = realism_report(&args, body)?;
    if !args.json {
        for class in &report.classes {
            println!(
                "{:<7} {:<28} {:>8} {:>7} {:>8} {:>8} {:>11} {:>14}",
                "trial",
                "description",
                "held out",
                "frames",
                "windows",
                "glitchy",
                "fit err mm",
                "vs source mm"
            );
            for c in &class.clips {
                println!(
                    "{:<7} {:<28} {:>8} {:>7} {:>8} {:>8} {:>11.1} {:>14.1}",
                    c.trial,
                    c.description,
                    if c.held_out { "yes" } else { "" },
                    c.frames,
                    c.windows,
                    c.glitch_windows,
                    c.fit_error_mm,
                    c.source_offset_mm
                );
            }
            println!(
                "FMD against CMU {}s: synthesiser {:.2} ({} windows), held-out mocap {:.2} ({} windows, the floor), {:.1}x the floor; reference {} windows",
                class.class,
                class.fmd_synthesiser,
                class.synthesiser_windows,
                class.fmd_heldout,
                class.heldout_windows,
                class.synthesiser_over_floor,
                class.windows
            );
            let groups: Vec<String> = class
                .groups
                .iter()
                .map(|g| format!("{} {:.1} ({:.1})", g.group, g.synthesiser, g.heldout))
                .collect();
            println!(
                "  by feature group, synthesiser (floor): {}",
                groups.join(", ")
            );
            for (who, g) in [
                ("mocap", &class.gait_mocap),
                ("synthesiser", &class.gait_synthesiser),
            ] {
                println!(
                    "  {who}: elbow bend {:.0} deg, shoulders against hips {:.1} deg, wrist swing {:.0} mm",
                    g.elbow_bend_deg,
                    g.shoulder_hip_yaw_range_deg,
                    1e3 * g.wrist_swing_m
                );
            }
        }
    }
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walks_are_read_from_cmu_descriptions() {
        let index = "# CMU\n\n02_01  walk\n02_03  run/jog\n03_01  walk on uneven terrain\n\
                     07_04  slow walk\n07_12  brisk walk\n08_07  walk, exaggerated stride\n\
                     09_12  navigate - walk forward, backward, sideways\nnot a trial line\n";
        let d = read_descriptions(index);
        assert_eq!(d.len(), 7, "{d:?}");
        let walks: Vec<&str> = d
            .iter()
            .filter(|(_, v)| is_level_walk(v))
            .map(|(k, _)| k.as_str())
            .collect();
        assert_eq!(walks, ["02_01", "07_04", "07_12", "08_07"]);
    }

    #[test]
    fn the_split_is_by_trial_spread_over_subjects_and_order_free() {
        let trials: Vec<String> = [
            "02_01", "02_02", "05_01", "07_01", "07_02", "07_03", "07_04", "07_05",
        ]
        .map(String::from)
        .to_vec();
        let held = held_out(&trials);
        // Subject 02: 1 of 2; 05 has one trial and stays whole; 07: 2 of 5.
        assert_eq!(held.iter().filter(|t| t.starts_with("02")).count(), 1);
        assert_eq!(held.iter().filter(|t| t.starts_with("05")).count(), 0);
        assert_eq!(held.iter().filter(|t| t.starts_with("07")).count(), 2);
        let mut reversed = trials.clone();
        reversed.reverse();
        assert_eq!(held_out(&reversed), held);
    }
}
