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
    EvalModel, Reference, ReferencePredictor, WindowScore, evaluate_sequence,
};
use interdreamer_core::world::{ActionVariant, ModelShape};
use serde::Serialize;

/// Arguments of `eval world-model`.
#[derive(clap::Args, Debug)]
pub struct EvalWorldArgs {
    /// An interaction dataset (`interdreamer-train gen` output, or a BEHAVE conversion); its
    /// `test` split is scored.
    #[arg(long, default_value = "static/assets/eval/world")]
    pub data: PathBuf,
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
    /// The references (`still`, `constant_velocity`) on all windows: what a model must beat.
    pub reference: BTreeMap<String, Scores>,
    /// Per action family, every variant and reference on that family's windows.
    pub per_action: BTreeMap<String, BTreeMap<String, Scores>>,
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

/// The test-split sequence folders of `data`, in name order.
fn test_dirs(data: &Path) -> anyhow::Result<Vec<PathBuf>> {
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
        if value.get("split").and_then(|s| s.as_str()) == Some("test") {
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
    // Row names: the variants, then the references.
    let names: Vec<&str> = variants
        .iter()
        .map(|v| v.id())
        .chain(Reference::ALL.iter().map(|r| r.id()))
        .collect();
    let mut dirs = test_dirs(&args.data)?;
    if let Some(l) = args.limit {
        dirs.truncate(l);
    }
    if dirs.is_empty() {
        anyhow::bail!("no test-split sequences under {}", args.data.display());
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
        let scores = evaluate_sequence(&seq, body, object, &eval_models, args.frames)
            .with_context(|| format!("evaluating {}", dir.display()))?;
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
    let report = Report {
        variants: table(&all, learned.clone()),
        seen: table(&seen, learned.clone()),
        unseen: table(&unseen, learned),
        reference: table(&all, variants.len()..names.len()),
        per_action: by_action
            .iter()
            .map(|(a, groups)| (a.clone(), table(groups, 0..names.len())))
            .collect(),
        sequences: dirs.len(),
        frames: args.frames,
    };
    println!(
        "world-model evaluation: {} test sequences, {}-frame rollouts from {} true past frames",
        report.sequences, report.frames, shape.history
    );
    for (title, group) in [
        ("all", &report.variants),
        ("seen categories", &report.seen),
        ("unseen categories", &report.unseen),
        ("references, all", &report.reference),
    ] {
        println!("  {title}:");
        println!(
            "    {:<18} {:>14} {:>10} {:>9} {:>8}",
            "variant", "Trans. Err mm", "Rot. Err", "Pene. %", "windows"
        );
        for name in &names {
            if let Some(s) = group.get(*name) {
                println!(
                    "    {:<18} {:>14.1} {:>10.4} {:>9.3} {:>8}",
                    name, s.trans_err_mm, s.rot_err, s.pene_pct, s.windows
                );
            }
        }
    }
    println!("  Trans. Err mm per action (windows):");
    println!(
        "    {:<12}{}",
        "action",
        names
            .iter()
            .map(|n| format!(" {n:>17}"))
            .collect::<String>()
    );
    for (action, row) in &report.per_action {
        let windows = row.values().next().map_or(0, |s| s.windows);
        let cells: String = names
            .iter()
            .map(|n| row.get(*n).map_or(0.0, |s| s.trans_err_mm))
            .map(|v| format!(" {v:>17.1}"))
            .collect();
        println!("    {:<12}{cells}  ({windows})", action);
    }
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    }
    Ok(())
}
