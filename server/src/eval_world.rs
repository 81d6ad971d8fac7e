//! `interdreamer eval world-model`: the paper's interaction-prediction table (Table 1, right
//! half) for every world-model variant, on the test split of an interaction dataset.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use interdreamer_core::body::BodyModel;
use interdreamer_core::dataset::{HoiFiles, HoiSequence};
use interdreamer_core::nn::OnnxModel;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::world::eval::{
    EvalModel, Reference, ReferencePredictor, WindowScore, evaluate_sequence_with_truth,
};
use interdreamer_core::world::{ActionVariant, ModelShape};
use serde::Serialize;

/// The row of the true object poses, scored like a prediction.
const TRUTH_ROW: &str = "physics_truth";

/// Arguments of `eval world-model`.
#[derive(clap::Args, Debug)]
pub struct EvalWorldArgs {
    /// An interaction dataset (`interdreamer-train gen` output, or a BEHAVE conversion); its
    /// `--split` is scored.
    #[arg(long, default_value = "static/assets/eval/world")]
    pub data: PathBuf,
    /// The split scored: `test` (the table), or `val` (to choose between trained models without
    /// looking at the test split).
    #[arg(long, default_value = "test", value_parser = ["test", "val"])]
    pub split: String,
    /// The folder of the models (`world_<variant>_h4f12.onnx`).
    #[arg(long, default_value = "static/assets/models")]
    pub models: PathBuf,
    /// The folder of the object assets (`<id>.idob`).
    #[arg(long, default_value = "static/assets/objects")]
    pub objects: PathBuf,
    /// Rollout length, frames (30 = 1 s).
    #[arg(long, default_value_t = 30)]
    pub frames: usize,
    /// Score at most this many sequences.
    #[arg(long)]
    pub limit: Option<usize>,
    /// Variants to score (comma-separated ids); all four when absent.
    #[arg(long, value_delimiter = ',')]
    pub variants: Vec<String>,
    /// Print the table, then one JSON line.
    #[arg(long)]
    pub json: bool,
}

/// Mean scores over windows.
#[derive(Debug, Clone, Copy, Default, Serialize, PartialEq)]
pub struct Scores {
    /// Translation error, mm.
    pub trans_err_mm: f32,
    /// Rotation error (quaternion L1).
    pub rot_err: f32,
    /// Penetration, percent.
    pub pene_pct: f32,
    /// Windows scored.
    pub windows: usize,
}

fn mean(scores: &[WindowScore]) -> Scores {
    let n = scores.len().max(1) as f32;
    Scores {
        trans_err_mm: scores.iter().map(|s| s.trans_err_mm).sum::<f32>() / n,
        rot_err: scores.iter().map(|s| s.rot_err).sum::<f32>() / n,
        pene_pct: scores.iter().map(|s| s.pene_pct).sum::<f32>() / n,
        windows: scores.len(),
    }
}

/// The report's JSON line.
#[derive(Debug, Serialize)]
pub struct Report {
    /// All test windows, per variant.
    pub variants: BTreeMap<String, Scores>,
    /// Windows of categories seen in training.
    pub seen: BTreeMap<String, Scores>,
    /// Windows of categories never seen in training.
    pub unseen: BTreeMap<String, Scores>,
    /// The references (`still`, `constant_velocity`, `contact_prior`) on all windows: what a
    /// model must beat.
    pub reference: BTreeMap<String, Scores>,
    /// The true object poses scored like a prediction (`all`, `seen`, `unseen`): Trans. Err 0,
    /// and the Pene. of the data itself, the floor of what a model can score.
    pub truth: BTreeMap<String, Scores>,
    /// Per action family, every variant and reference on that family's windows, and the truth
    /// (`physics_truth`).
    pub per_action: BTreeMap<String, BTreeMap<String, Scores>>,
    /// The split scored (`test` or `val`).
    pub split: String,
    /// Sequences scored.
    pub sequences: usize,
    /// Rollout length, frames.
    pub frames: usize,
}

fn read_sequence(dir: &Path) -> anyhow::Result<HoiSequence> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))
    };
    let files = HoiFiles {
        info: read(HoiFiles::NAMES[0])?,
        smpl: read(HoiFiles::NAMES[1])?,
        object: read(HoiFiles::NAMES[2])?,
        contacts: read(HoiFiles::NAMES[3])?,
    };
    HoiSequence::from_files(&files).with_context(|| format!("in {}", dir.display()))
}

/// The sequence folders of `data` in `split`, in name order.
fn split_dirs(data: &Path, split: &str) -> anyhow::Result<Vec<PathBuf>> {
    let mut dirs = Vec::new();
    let entries =
        std::fs::read_dir(data).with_context(|| format!("cannot read {}", data.display()))?;
    for entry in entries {
        let path = entry?.path();
        let info = path.join("info.json");
        if !info.is_file() {
            continue;
        }
        let value: serde_json::Value = serde_json::from_slice(&std::fs::read(&info)?)
            .with_context(|| format!("cannot parse {}", info.display()))?;
        if value.get("split").and_then(|s| s.as_str()) == Some(split) {
            dirs.push(path);
        }
    }
    dirs.sort();
    Ok(dirs)
}

/// The variants named by `ids` (`contact_vertices`, ...), or all of them when none is named.
pub fn parse_variants(ids: &[String]) -> anyhow::Result<Vec<ActionVariant>> {
    if ids.is_empty() {
        return Ok(ActionVariant::ALL.to_vec());
    }
    ids.iter()
        .map(|v| ActionVariant::from_id(v).with_context(|| format!("unknown variant `{v}`")))
        .collect()
}

pub fn eval_world_model(args: EvalWorldArgs, body: &BodyModel) -> anyhow::Result<()> {
    let variants = parse_variants(&args.variants)?;
    let shape = ModelShape::ROLLOUT;
    let mut models = Vec::new();
    for v in &variants {
        let path = args.models.join(format!(
            "world_{}_h{}f{}.onnx",
            v.id(),
            shape.history,
            shape.future
        ));
        let bytes =
            std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
        models.push(
            OnnxModel::from_bytes(&bytes, shape)
                .with_context(|| format!("loading {}", path.display()))?,
        );
    }
    let references: Vec<ReferencePredictor> = Reference::ALL
        .iter()
        .map(|&reference| ReferencePredictor { reference, shape })
        .collect();
    let mut eval_models: Vec<EvalModel<'_>> = variants
        .iter()
        .zip(&models)
        .map(|(v, m)| EvalModel {
            variant: *v,
            model: m,
        })
        .collect();
    eval_models.extend(references.iter().map(|r| EvalModel {
        variant: r.reference.variant(),
        model: r,
    }));
    // Row names: the variants, then the references, then the truth.
    let names: Vec<&str> = variants
        .iter()
        .map(|v| v.id())
        .chain(Reference::ALL.iter().map(|r| r.id()))
        .chain([TRUTH_ROW])
        .collect();
    let mut dirs = split_dirs(&args.data, &args.split)?;
    if let Some(l) = args.limit {
        dirs.truncate(l);
    }
    if dirs.is_empty() {
        anyhow::bail!(
            "no {}-split sequences under {}",
            args.split,
            args.data.display()
        );
    }
    let mut objects: BTreeMap<String, ObjectModel> = BTreeMap::new();
    let mut all = vec![Vec::new(); names.len()];
    let mut seen = vec![Vec::new(); names.len()];
    let mut unseen = vec![Vec::new(); names.len()];
    let mut by_action: BTreeMap<String, Vec<Vec<WindowScore>>> = BTreeMap::new();
    for (i, dir) in dirs.iter().enumerate() {
        let seq = read_sequence(dir)?;
        let id = seq.info.category.clone();
        if !objects.contains_key(&id) {
            let path = args.objects.join(format!("{id}.idob"));
            let bytes =
                std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
            objects.insert(id.clone(), ObjectModel::builtin(&id, &bytes)?);
        }
        let object = objects
            .get(&id)
            .with_context(|| format!("object {id} missing"))?;
        let (mut scores, truth) =
            evaluate_sequence_with_truth(&seq, body, object, &eval_models, args.frames)
                .with_context(|| format!("evaluating {}", dir.display()))?;
        scores.push(truth);
        let is_unseen = seq.info.holdout == "category";
        let action = by_action
            .entry(seq.info.action.clone())
            .or_insert_with(|| vec![Vec::new(); names.len()]);
        for (k, s) in scores.into_iter().enumerate() {
            if let Some(a) = action.get_mut(k) {
                a.extend_from_slice(&s);
            }
            if is_unseen {
                unseen[k].extend_from_slice(&s);
            } else {
                seen[k].extend_from_slice(&s);
            }
            all[k].extend(s);
        }
        if !args.json && (i + 1) % 20 == 0 {
            eprintln!("eval world-model: {}/{} sequences", i + 1, dirs.len());
        }
    }
    let table = |groups: &[Vec<WindowScore>], rows: std::ops::Range<usize>| {
        names[rows.clone()]
            .iter()
            .zip(&groups[rows])
            .map(|(name, s)| (name.to_string(), mean(s)))
            .collect::<BTreeMap<String, Scores>>()
    };
    let learned = 0..variants.len();
    let truth_row = names.len() - 1;
    let truth_of = |groups: &[Vec<WindowScore>]| mean(&groups[truth_row]);
    let report = Report {
        variants: table(&all, learned.clone()),
        seen: table(&seen, learned.clone()),
        unseen: table(&unseen, learned),
        reference: table(&all, variants.len()..truth_row),
        truth: [
            ("all", truth_of(&all)),
            ("seen", truth_of(&seen)),
            ("unseen", truth_of(&unseen)),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
        per_action: by_action
            .iter()
            .map(|(a, groups)| (a.clone(), table(groups, 0..names.len())))
            .collect(),
        split: args.split.clone(),
        sequences: dirs.len(),
        frames: args.frames,
    };
    println!(
        "world-model evaluation: {} {} sequences, {}-frame rollouts from {} true past frames",
        report.sequences, report.split, report.frames, shape.history
    );
    for (title, group, truth) in [
        ("all", &report.variants, report.truth.get("all")),
        ("seen categories", &report.seen, report.truth.get("seen")),
        (
            "unseen categories",
            &report.unseen,
            report.truth.get("unseen"),
        ),
        ("references, all", &report.reference, None),
    ] {
        println!("  {title}:");
        println!(
            "    {:<18} {:>14} {:>10} {:>9} {:>8}",
            "variant", "Trans. Err mm", "Rot. Err", "Pene. %", "windows"
        );
        let rows = names
            .iter()
            .filter_map(|name| group.get(*name).map(|s| (*name, s)))
            .chain(truth.map(|s| (TRUTH_ROW, s)));
        for (name, s) in rows {
            println!(
                "    {:<18} {:>14.1} {:>10.4} {:>9.3} {:>8}",
                name, s.trans_err_mm, s.rot_err, s.pene_pct, s.windows
            );
        }
    }
    // Per action: Trans. Err of the predictors, then Pene. with the truth's beside them.
    let per_action = |title: &str, columns: &[&str], value: fn(&Scores) -> f32, digits: usize| {
        println!("  {title} per action (windows):");
        let header: String = columns.iter().map(|n| format!(" {n:>17}")).collect();
        println!("    {:<12}{header}", "action");
        for (action, row) in &report.per_action {
            let windows = row.values().next().map_or(0, |s| s.windows);
            let cells: String = columns
                .iter()
                .map(|n| row.get(*n).map_or(0.0, value))
                .map(|v| format!(" {v:>17.digits$}"))
                .collect();
            println!("    {:<12}{cells}  ({windows})", action);
        }
    };
    per_action("Trans. Err mm", &names[..truth_row], |s| s.trans_err_mm, 1);
    per_action("Pene. %", &names, |s| s.pene_pct, 3);
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    }
    Ok(())
}
