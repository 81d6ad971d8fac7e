//! `interdreamer eval world-model`: the paper's interaction-prediction table (Table 1, right
//! half) for every world-model variant, on the test split of an interaction dataset.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;
use interdreamer_core::body::BodyModel;
use interdreamer_core::dataset::HoiSequence;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::world::eval::{
    EvalModel, Reference, ReferencePredictor, WindowScore, evaluate_sequence_with_truth,
};
use interdreamer_core::world::{ActionVariant, ModelShape};
use interdreamer_io::dataset::{SequenceDir, sequence_dirs};
use interdreamer_io::models::load_model;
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
    /// The folder of the models: per variant `world_<variant>_h4f12.onnx` (the model the
    /// product runs) and any further seeds of it, `world_<variant>_h4f12_seed<S>.onnx`. A
    /// variant's row is the mean over all of them.
    #[arg(long, default_value = "static/assets/models")]
    pub models: PathBuf,
    /// Score only each variant's `world_<variant>_h4f12.onnx`, not its other seeds.
    #[arg(long)]
    pub product_only: bool,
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
    /// Threads to score sequences on (default: the cores available); the report is the same
    /// for any number.
    #[arg(long)]
    pub threads: Option<usize>,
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

/// The mean of each of the three scores over `items` (zero when there are none), as
/// `[trans_err_mm, rot_err, pene_pct]` of each item, with `windows` windows.
fn mean_by<T>(items: &[T], score: impl Fn(&T) -> [f32; 3], windows: usize) -> Scores {
    let n = items.len().max(1) as f32;
    let mean = |k: usize| items.iter().map(|t| score(t)[k]).sum::<f32>() / n;
    Scores {
        trans_err_mm: mean(0),
        rot_err: mean(1),
        pene_pct: mean(2),
        windows,
    }
}

fn mean(scores: &[WindowScore]) -> Scores {
    mean_by(
        scores,
        |s| [s.trans_err_mm, s.rot_err, s.pene_pct],
        scores.len(),
    )
}

/// The sample standard deviation over seeds of each score.
#[derive(Debug, Clone, Copy, Default, Serialize, PartialEq)]
pub struct Spread {
    /// Of the translation error, mm.
    pub trans_err_mm: f32,
    /// Of the rotation error.
    pub rot_err: f32,
    /// Of the penetration, percent.
    pub pene_pct: f32,
}

/// One trained model's own scores.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SeedScores {
    /// The seed of its card (`null` when the product file has no card).
    pub seed: Option<u64>,
    /// Its file name.
    pub file: String,
    /// All windows.
    pub all: Scores,
    /// Windows of seen categories.
    pub seen: Scores,
    /// Windows of unseen categories.
    pub unseen: Scores,
}

/// The report's JSON line.
#[derive(Debug, Serialize)]
pub struct Report {
    /// All test windows, per variant: the mean over the variant's seeds (`seeds`).
    pub variants: BTreeMap<String, Scores>,
    /// Windows of categories seen in training.
    pub seen: BTreeMap<String, Scores>,
    /// Windows of categories never seen in training.
    pub unseen: BTreeMap<String, Scores>,
    /// Per variant, each of its trained models alone: the product file first, then the other
    /// seeds. `variants`, `seen` and `unseen` are the means over these.
    pub seeds: BTreeMap<String, Vec<SeedScores>>,
    /// Per variant with two seeds or more, per group (`all`, `seen`, `unseen`): the sample
    /// standard deviation of the scores over its seeds.
    pub spread: BTreeMap<String, BTreeMap<String, Spread>>,
    /// The references (`still`, `constant_velocity`, `contact_prior`) on all windows: what a
    /// model must beat.
    pub reference: BTreeMap<String, Scores>,
    /// The true object poses scored like a prediction (`all`, `seen`, `unseen`): Trans. Err 0,
    /// and the Pene. of the data itself, the floor of what a model can score.
    pub truth: BTreeMap<String, Scores>,
    /// Per action family, every variant and reference on that family's windows, and the truth
    /// (`physics_truth`).
    pub per_action: BTreeMap<String, BTreeMap<String, Scores>>,
    /// Per object category, the same rows as `per_action`.
    pub per_category: BTreeMap<String, BTreeMap<String, Scores>>,
    /// The categories held out of training (their windows make up `unseen`).
    pub unseen_categories: Vec<String>,
    /// The split scored (`test` or `val`).
    pub split: String,
    /// Sequences scored.
    pub sequences: usize,
    /// Rollout length, frames.
    pub frames: usize,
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

/// One trained model of a variant: `world_<variant>_h4f12.onnx` (the one the product runs) or
/// `world_<variant>_h4f12_seed<S>.onnx` (another seed of the same recipe).
#[derive(Debug, Clone, PartialEq)]
pub struct SeedFile {
    /// The seed its model card names (for a `_seed<S>` file, `S`, which the card must agree
    /// with); `None` for the product file when it has no card.
    pub seed: Option<u64>,
    /// The ONNX file.
    pub path: PathBuf,
}

/// The models of `variant` in `dir`: the product file first (it must exist), then every
/// `_seed<S>` file in seed order. Two files of one seed, or a card naming another seed than its
/// file, are errors.
pub fn seed_files(
    dir: &Path,
    variant: ActionVariant,
    shape: ModelShape,
) -> anyhow::Result<Vec<SeedFile>> {
    let stem = variant.model_stem(shape);
    let product = dir.join(format!("{stem}.onnx"));
    if !product.is_file() {
        anyhow::bail!("cannot read {}: no such model file", product.display());
    }
    let mut files = vec![SeedFile {
        seed: card_seed(&product)?,
        path: product,
    }];
    let prefix = format!("{stem}_seed");
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    let mut extra = Vec::new();
    for entry in entries {
        let path = entry?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        let Some(number) = name
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".onnx"))
        else {
            continue;
        };
        let seed: u64 = number
            .parse()
            .with_context(|| format!("{}: `{number}` is not a seed", path.display()))?;
        if let Some(card) = card_seed(&path)?
            && card != seed
        {
            anyhow::bail!(
                "{}: the file name says seed {seed}, its card says seed {card}",
                path.display()
            );
        }
        extra.push(SeedFile {
            seed: Some(seed),
            path,
        });
    }
    extra.sort_by_key(|f| f.seed);
    files.extend(extra);
    for (i, a) in files.iter().enumerate() {
        if let Some(b) = files[i + 1..]
            .iter()
            .find(|b| a.seed.is_some() && b.seed == a.seed)
        {
            anyhow::bail!(
                "{} and {} are both seed {}",
                a.path.display(),
                b.path.display(),
                a.seed.unwrap_or_default()
            );
        }
    }
    Ok(files)
}

/// The `seed` of the model card beside `onnx` (`.json`), `None` when there is no card.
fn card_seed(onnx: &Path) -> anyhow::Result<Option<u64>> {
    let card = onnx.with_extension("json");
    if !card.is_file() {
        return Ok(None);
    }
    let value: serde_json::Value = serde_json::from_slice(
        &std::fs::read(&card).with_context(|| format!("cannot read {}", card.display()))?,
    )
    .with_context(|| format!("cannot parse {}", card.display()))?;
    value
        .get("seed")
        .map(|s| {
            s.as_u64()
                .with_context(|| format!("{}: `seed` is not a whole number", card.display()))
        })
        .transpose()
}

pub fn eval_world_model(args: EvalWorldArgs, body: &BodyModel) -> anyhow::Result<()> {
    let variants = parse_variants(&args.variants)?;
    let shape = ModelShape::ROLLOUT;
    // One row per trained model: (index into `variants`, its file), the variants in order.
    let mut rows: Vec<(usize, SeedFile)> = Vec::new();
    let mut models = Vec::new();
    for (vi, v) in variants.iter().enumerate() {
        let mut files = seed_files(&args.models, *v, shape)?;
        if args.product_only {
            files.truncate(1);
        }
        for file in files {
            models.push(load_model(&file.path, shape)?);
            rows.push((vi, file));
        }
    }
    let references: Vec<ReferencePredictor> = Reference::ALL
        .iter()
        .map(|&reference| ReferencePredictor { reference, shape })
        .collect();
    // Score groups: one per trained model (`rows`), then the references, then the truth.
    let reference_names: Vec<&str> = Reference::ALL.iter().map(|r| r.id()).collect();
    let groups = rows.len() + reference_names.len() + 1;
    let truth_row = groups - 1;
    let mut dirs = sequence_dirs(&args.data, &args.split)?;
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
    // Sequences are scored on `threads` threads, then merged in name order, so the report does
    // not depend on how many ran.
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, dirs.len());
    let done = AtomicUsize::new(0);
    let per_thread: Vec<anyhow::Result<Vec<(usize, ScoredSequence)>>> =
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|first| {
                    let (dirs, models, references, rows, variants, done) =
                        (&dirs, &models, &references, &rows, &variants, &done);
                    let (objects_dir, frames, quiet) = (&args.objects, args.frames, args.json);
                    scope.spawn(move || {
                        let mut eval_models: Vec<EvalModel<'_>> = rows
                            .iter()
                            .zip(models)
                            .map(|((vi, _), m)| EvalModel {
                                variant: variants[*vi],
                                model: m,
                            })
                            .collect();
                        eval_models.extend(references.iter().map(|r| EvalModel {
                            variant: r.reference.variant(),
                            model: r,
                        }));
                        let mut objects: BTreeMap<String, ObjectModel> = BTreeMap::new();
                        let mut out = Vec::new();
                        for i in (first..dirs.len()).step_by(threads) {
                            let scored = score_sequence(
                                &dirs[i],
                                body,
                                objects_dir,
                                &mut objects,
                                &eval_models,
                                frames,
                            )?;
                            out.push((i, scored));
                            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                            if !quiet && n % 20 == 0 {
                                eprintln!("eval world-model: {n}/{} sequences", dirs.len());
                            }
                        }
                        Ok(out)
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(anyhow::anyhow!("an evaluation thread panicked")))
                })
                .collect()
        });
    let mut scored = Vec::with_capacity(dirs.len());
    for part in per_thread {
        scored.extend(part?);
    }
    scored.sort_by_key(|(i, _)| *i);
    let mut all = vec![Vec::new(); groups];
    let mut seen = vec![Vec::new(); groups];
    let mut unseen = vec![Vec::new(); groups];
    let mut by_action: BTreeMap<String, Vec<Vec<WindowScore>>> = BTreeMap::new();
    let mut by_category: BTreeMap<String, Vec<Vec<WindowScore>>> = BTreeMap::new();
    let mut unseen_categories = std::collections::BTreeSet::new();
    for (_, sequence) in scored {
        if sequence.unseen {
            unseen_categories.insert(sequence.category.clone());
        }
        let action = by_action
            .entry(sequence.action)
            .or_insert_with(|| vec![Vec::new(); groups]);
        let category = by_category
            .entry(sequence.category)
            .or_insert_with(|| vec![Vec::new(); groups]);
        for (k, s) in sequence.scores.into_iter().enumerate() {
            if let Some(a) = action.get_mut(k) {
                a.extend_from_slice(&s);
            }
            if let Some(c) = category.get_mut(k) {
                c.extend_from_slice(&s);
            }
            if sequence.unseen {
                unseen[k].extend_from_slice(&s);
            } else {
                seen[k].extend_from_slice(&s);
            }
            all[k].extend(s);
        }
    }
    // Each variant's rows (its seeds), in `rows` order.
    let rows_of =
        |vi: usize| -> Vec<usize> { (0..rows.len()).filter(|&k| rows[k].0 == vi).collect() };
    // A variant's score is the mean over its seeds of each seed's mean; the seeds score the
    // same windows.
    let learned = |groups: &[Vec<WindowScore>]| {
        variants
            .iter()
            .enumerate()
            .map(|(vi, v)| {
                let per_seed: Vec<Scores> = rows_of(vi).iter().map(|&k| mean(&groups[k])).collect();
                (v.id().to_string(), seed_mean(&per_seed))
            })
            .collect::<BTreeMap<String, Scores>>()
    };
    let others = |groups: &[Vec<WindowScore>], with_truth: bool| {
        let mut out: BTreeMap<String, Scores> = reference_names
            .iter()
            .enumerate()
            .map(|(r, name)| (name.to_string(), mean(&groups[rows.len() + r])))
            .collect();
        if with_truth {
            out.insert(TRUTH_ROW.to_string(), mean(&groups[truth_row]));
        }
        out
    };
    let truth_of = |groups: &[Vec<WindowScore>]| mean(&groups[truth_row]);
    // Every variant, reference and the truth per key (action family or category); a key whose
    // sequences had no window scores nothing and is left out.
    let breakdown = |by: &BTreeMap<String, Vec<Vec<WindowScore>>>| {
        by.iter()
            .filter(|(_, groups)| !groups[truth_row].is_empty())
            .map(|(key, groups)| {
                let mut row = learned(groups);
                row.extend(others(groups, true));
                (key.clone(), row)
            })
            .collect::<BTreeMap<String, BTreeMap<String, Scores>>>()
    };
    let mut seeds = BTreeMap::new();
    let mut spread = BTreeMap::new();
    for (vi, v) in variants.iter().enumerate() {
        let ks = rows_of(vi);
        let per_seed: Vec<SeedScores> = ks
            .iter()
            .map(|&k| SeedScores {
                seed: rows[k].1.seed,
                file: rows[k]
                    .1
                    .path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                all: mean(&all[k]),
                seen: mean(&seen[k]),
                unseen: mean(&unseen[k]),
            })
            .collect();
        if per_seed.len() > 1 {
            let sd = |pick: fn(&SeedScores) -> Scores| {
                seed_sd(&per_seed.iter().map(pick).collect::<Vec<_>>())
            };
            spread.insert(
                v.id().to_string(),
                BTreeMap::from([
                    ("all".to_string(), sd(|s| s.all)),
                    ("seen".to_string(), sd(|s| s.seen)),
                    ("unseen".to_string(), sd(|s| s.unseen)),
                ]),
            );
        }
        seeds.insert(v.id().to_string(), per_seed);
    }
    let report = Report {
        variants: learned(&all),
        seen: learned(&seen),
        unseen: learned(&unseen),
        seeds,
        spread,
        reference: others(&all, false),
        truth: [
            ("all", truth_of(&all)),
            ("seen", truth_of(&seen)),
            ("unseen", truth_of(&unseen)),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
        per_action: breakdown(&by_action),
        per_category: breakdown(&by_category),
        unseen_categories: unseen_categories.into_iter().collect(),
        split: args.split.clone(),
        sequences: dirs.len(),
        frames: args.frames,
    };
    print_report(&report, &variants, &reference_names, shape);
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    }
    Ok(())
}

/// One sequence's window scores: per model, then the references, then the truth.
struct ScoredSequence {
    /// Of a category held out of training.
    unseen: bool,
    /// Its object category.
    category: String,
    /// Its action family.
    action: String,
    scores: Vec<Vec<WindowScore>>,
}

/// Reads and scores the sequence in `dir`, loading its object into `objects` once.
fn score_sequence(
    dir: &Path,
    body: &BodyModel,
    objects_dir: &Path,
    objects: &mut BTreeMap<String, ObjectModel>,
    eval_models: &[EvalModel<'_>],
    frames: usize,
) -> anyhow::Result<ScoredSequence> {
    let seq = HoiSequence::read_dir(dir)?;
    let id = seq.info.category.clone();
    if !objects.contains_key(&id) {
        let path = objects_dir.join(format!("{id}.idob"));
        let bytes =
            std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
        objects.insert(id.clone(), ObjectModel::builtin(&id, &bytes)?);
    }
    let object = objects
        .get(&id)
        .with_context(|| format!("object {id} missing"))?;
    let (mut scores, truth) = evaluate_sequence_with_truth(&seq, body, object, eval_models, frames)
        .with_context(|| format!("evaluating {}", dir.display()))?;
    scores.push(truth);
    Ok(ScoredSequence {
        unseen: seq.info.holdout == "category",
        category: id,
        action: seq.info.action.clone(),
        scores,
    })
}

/// The mean over seeds of their scores (the windows are the first seed's: all seeds score the
/// same ones).
fn seed_mean(per_seed: &[Scores]) -> Scores {
    mean_by(
        per_seed,
        |s| [s.trans_err_mm, s.rot_err, s.pene_pct],
        per_seed.first().map_or(0, |s| s.windows),
    )
}

/// The sample standard deviation over seeds (n - 1 in the denominator) of each score; zero for
/// fewer than two seeds.
fn seed_sd(per_seed: &[Scores]) -> Spread {
    let m = seed_mean(per_seed);
    let n = per_seed.len();
    let sd = |value: fn(&Scores) -> f32, centre: f32| {
        if n < 2 {
            return 0.0;
        }
        let ss: f32 = per_seed.iter().map(|s| (value(s) - centre).powi(2)).sum();
        (ss / (n - 1) as f32).sqrt()
    };
    Spread {
        trans_err_mm: sd(|s| s.trans_err_mm, m.trans_err_mm),
        rot_err: sd(|s| s.rot_err, m.rot_err),
        pene_pct: sd(|s| s.pene_pct, m.pene_pct),
    }
}

fn print_report(
    report: &Report,
    variants: &[ActionVariant],
    reference_names: &[&str],
    shape: ModelShape,
) {
    println!(
        "world-model evaluation: {} {} sequences, {}-frame rollouts from {} true past frames",
        report.sequences, report.split, report.frames, shape.history
    );
    let seed_count = |v: &str| report.seeds.get(v).map_or(0, Vec::len);
    if report.seeds.values().any(|s| s.len() > 1) {
        println!(
            "  each variant's row is the mean over its seeds (sd: their sample standard deviation)"
        );
    }
    let variant_names: Vec<&str> = variants.iter().map(|v| v.id()).collect();
    for (title, key, group, truth) in [
        ("all", "all", &report.variants, report.truth.get("all")),
        (
            "seen categories",
            "seen",
            &report.seen,
            report.truth.get("seen"),
        ),
        (
            "unseen categories",
            "unseen",
            &report.unseen,
            report.truth.get("unseen"),
        ),
        ("references, all", "", &report.reference, None),
    ] {
        println!("  {title}:");
        println!(
            "    {:<18} {:>14} {:>10} {:>9} {:>8} {:>6} {:>12} {:>9}",
            "variant",
            "Trans. Err mm",
            "Rot. Err",
            "Pene. %",
            "windows",
            "seeds",
            "sd: Trans.",
            "Pene."
        );
        let rows = variant_names
            .iter()
            .chain(reference_names)
            .filter_map(|name| group.get(*name).map(|s| (*name, s)))
            .chain(truth.map(|s| (TRUTH_ROW, s)));
        for (name, s) in rows {
            let seeds = seed_count(name);
            let spread = report.spread.get(name).and_then(|g| g.get(key));
            let (seeds, sd_trans, sd_pene) = match (seeds, spread) {
                (0, _) => (String::new(), String::new(), String::new()),
                (n, Some(sd)) => (
                    n.to_string(),
                    format!("{:.1}", sd.trans_err_mm),
                    format!("{:.3}", sd.pene_pct),
                ),
                (n, None) => (n.to_string(), String::new(), String::new()),
            };
            println!(
                "    {:<18} {:>14.1} {:>10.4} {:>9.3} {:>8} {:>6} {:>12} {:>9}",
                name, s.trans_err_mm, s.rot_err, s.pene_pct, s.windows, seeds, sd_trans, sd_pene
            );
        }
    }
    println!("  per seed (Trans. Err mm, Pene. %: all | seen | unseen):");
    for name in &variant_names {
        for s in report.seeds.get(*name).into_iter().flatten() {
            let seed = s.seed.map_or_else(|| "?".to_string(), |n| n.to_string());
            println!(
                "    {:<18} seed {:<3} {:>6.1} {:>6.3} | {:>6.1} {:>6.3} | {:>6.1} {:>6.3}  {}",
                name,
                seed,
                s.all.trans_err_mm,
                s.all.pene_pct,
                s.seen.trans_err_mm,
                s.seen.pene_pct,
                s.unseen.trans_err_mm,
                s.unseen.pene_pct,
                s.file
            );
        }
    }
    // Per action: Trans. Err of the predictors, then Pene. with the truth's beside them.
    let predictors: Vec<&str> = variant_names
        .iter()
        .chain(reference_names)
        .copied()
        .collect();
    let mut with_truth = predictors.clone();
    with_truth.push(TRUTH_ROW);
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
    per_action("Trans. Err mm", &predictors, |s| s.trans_err_mm, 1);
    per_action("Pene. %", &with_truth, |s| s.pene_pct, 3);
    // Per category, the learned variants only: Trans. Err, then Pene. with the truth's.
    let mut learned_with_truth: Vec<&str> = variant_names.clone();
    learned_with_truth.push(TRUTH_ROW);
    println!("  per category, Trans. Err mm then Pene. % (* never seen in training; windows):");
    let header: String = variant_names
        .iter()
        .map(|n| format!(" {n:>17}"))
        .chain(learned_with_truth.iter().map(|n| format!(" {n:>17}")))
        .collect();
    println!("    {:<20}{header}", "category");
    for (category, row) in &report.per_category {
        let windows = row.values().next().map_or(0, |s| s.windows);
        let trans: String = variant_names
            .iter()
            .map(|n| format!(" {:>17.1}", row.get(*n).map_or(0.0, |s| s.trans_err_mm)))
            .collect();
        let pene: String = learned_with_truth
            .iter()
            .map(|n| format!(" {:>17.3}", row.get(*n).map_or(0.0, |s| s.pene_pct)))
            .collect();
        let mark = if report.unseen_categories.contains(category) {
            "*"
        } else {
            " "
        };
        println!("    {category:<19}{mark}{trans}{pene}  ({windows})");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, bytes: &[u8]) {
        std::fs::write(dir.join(name), bytes).unwrap();
    }

    fn card(seed: u64) -> Vec<u8> {
        format!("{{\"seed\": {seed}}}").into_bytes()
    }

    #[test]
    fn seed_files_are_the_product_model_then_the_other_seeds_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let v = ActionVariant::Markers;
        let shape = ModelShape::ROLLOUT;
        // No product file: an error naming it, even with seed files present.
        write(d, "world_markers_h4f12_seed2.onnx", b"x");
        let err = seed_files(d, v, shape).unwrap_err().to_string();
        assert!(err.contains("world_markers_h4f12.onnx"), "{err}");
        write(d, "world_markers_h4f12.onnx", b"x");
        write(d, "world_markers_h4f12.json", &card(0));
        write(d, "world_markers_h4f12_seed10.onnx", b"x");
        write(d, "world_markers_h4f12_seed10.json", &card(10));
        // Other variants, other windows and cards are not models of this one.
        write(d, "world_raw_motion_h4f12_seed1.onnx", b"x");
        write(d, "world_markers_h1f15_seed1.onnx", b"x");
        let files = seed_files(d, v, shape).unwrap();
        let seeds: Vec<Option<u64>> = files.iter().map(|f| f.seed).collect();
        assert_eq!(seeds, [Some(0), Some(2), Some(10)]);
        assert!(files[0].path.ends_with("world_markers_h4f12.onnx"));
        assert!(files[1].path.ends_with("world_markers_h4f12_seed2.onnx"));
    }

    #[test]
    fn seed_files_refuse_names_and_cards_that_disagree() {
        let shape = ModelShape::ROLLOUT;
        let v = ActionVariant::ContactVertices;
        let setup = |extra: &[(&str, Vec<u8>)]| {
            let dir = tempfile::tempdir().unwrap();
            write(dir.path(), "world_contact_vertices_h4f12.onnx", b"x");
            for (name, bytes) in extra {
                write(dir.path(), name, bytes);
            }
            dir
        };
        // A card naming another seed than its file.
        let dir = setup(&[
            ("world_contact_vertices_h4f12_seed1.onnx", b"x".to_vec()),
            ("world_contact_vertices_h4f12_seed1.json", card(3)),
        ]);
        let err = seed_files(dir.path(), v, shape).unwrap_err().to_string();
        assert!(err.contains("seed 1") && err.contains("seed 3"), "{err}");
        // Two files of one seed.
        let dir = setup(&[
            ("world_contact_vertices_h4f12.json", card(1)),
            ("world_contact_vertices_h4f12_seed1.onnx", b"x".to_vec()),
        ]);
        let err = seed_files(dir.path(), v, shape).unwrap_err().to_string();
        assert!(err.contains("both seed 1"), "{err}");
        // A suffix that is not a number.
        let dir = setup(&[("world_contact_vertices_h4f12_seedX.onnx", b"x".to_vec())]);
        let err = seed_files(dir.path(), v, shape).unwrap_err().to_string();
        assert!(err.contains("not a seed"), "{err}");
        // A card that is not JSON, or whose seed is not a whole number.
        let dir = setup(&[("world_contact_vertices_h4f12.json", b"{".to_vec())]);
        assert!(seed_files(dir.path(), v, shape).is_err());
        let dir = setup(&[(
            "world_contact_vertices_h4f12.json",
            b"{\"seed\": -1}".to_vec(),
        )]);
        assert!(seed_files(dir.path(), v, shape).is_err());
        // Without a card the product file has no known seed, and that is allowed.
        let dir = setup(&[]);
        assert_eq!(seed_files(dir.path(), v, shape).unwrap()[0].seed, None);
    }

    #[test]
    fn seed_means_and_spreads() {
        let scores = |t: f32, p: f32| Scores {
            trans_err_mm: t,
            rot_err: 0.1,
            pene_pct: p,
            windows: 7,
        };
        let per_seed = [scores(36.0, 0.5), scores(40.0, 0.7), scores(38.0, 0.9)];
        let m = seed_mean(&per_seed);
        assert!((m.trans_err_mm - 38.0).abs() < 1e-5);
        assert!((m.pene_pct - 0.7).abs() < 1e-6);
        assert_eq!(m.windows, 7);
        let sd = seed_sd(&per_seed);
        assert!((sd.trans_err_mm - 2.0).abs() < 1e-5, "{sd:?}");
        assert!((sd.pene_pct - 0.2).abs() < 1e-6, "{sd:?}");
        assert!(sd.rot_err.abs() < 1e-6);
        assert_eq!(seed_sd(&per_seed[..1]), Spread::default());
        assert_eq!(seed_mean(&per_seed[..1]), per_seed[0]);
    }
}
