//! `interdreamer generate`: text to a human-object interaction sequence, through the whole
//! pipeline (plan, motion, world-model rollout with refinement), with stage timings.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use interdreamer_core::body::BodyModel;
use interdreamer_core::body::JOINT_COUNT;
use interdreamer_core::metrics::InteractionMetrics;
use interdreamer_core::metrics::Quality;
use interdreamer_core::metrics::interaction::{
    ContactReference, contact_map_distance, part_contact_fractions,
};
use interdreamer_core::object::ObjectModel;
use interdreamer_core::optim::OptimConfig;
use interdreamer_core::pipeline::{Generated, Stage, generate, quality, score};
use interdreamer_core::plan::Plan;
use interdreamer_core::retrieval::ContactMapDb;
use interdreamer_core::world::ActionVariant;
use serde::Serialize;

pub use interdreamer_io::assets::ObjectCache;
pub use interdreamer_io::models::VariantModels;

use interdreamer_server::planning::{LlmConfig, Planner, PlannerChoice};

/// Arguments of `interdreamer generate`.
#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    /// The description.
    #[arg(long)]
    pub text: String,
    /// The seed of motion synthesis.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Which planner answers. `auto` uses the LLM when one is configured.
    #[arg(long, value_enum, default_value_t = PlannerChoice::Builtin)]
    pub planner: PlannerChoice,
    #[command(flatten)]
    pub llm: LlmConfig,
    /// The world-model variant.
    #[arg(long, default_value = "contact_vertices")]
    pub variant: String,
    /// Write the sequence JSON here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub assets: AssetArgs,
}

/// Where the models and objects are.
#[derive(Debug, Clone, clap::Args)]
pub struct AssetArgs {
    /// The folder of the world models (`world_<variant>_h4f12.onnx`, `..._h1f15.onnx`).
    #[arg(long, default_value = "static/assets/models")]
    pub models: PathBuf,
    /// The folder of the object assets (`<id>.idob`).
    #[arg(long, default_value = "static/assets/objects")]
    pub objects: PathBuf,
    /// The contact-map database of the interaction retrieval.
    #[arg(long, default_value = "static/assets/retrieval/contact_maps.idcm")]
    pub contact_maps: PathBuf,
    /// Skip the retrieval: the object's pose at first contact is the motion's placement.
    #[arg(long)]
    pub no_retrieval: bool,
}

impl AssetArgs {
    /// The contact maps, or `None` with `--no-retrieval`.
    pub fn load_contact_maps(&self) -> anyhow::Result<Option<ContactMapDb>> {
        if self.no_retrieval {
            return Ok(None);
        }
        interdreamer_io::assets::load_contact_maps(&self.contact_maps)
            .map(Some)
            .context("loading the contact maps (--no-retrieval skips the retrieval)")
    }
}

/// Milliseconds per stage, in order.
#[derive(Debug, Clone, Default, Serialize)]
pub struct StageTimes {
    pub plan_ms: f64,
    pub motion_ms: f64,
    pub retrieval_ms: f64,
    pub interaction_ms: f64,
    pub sequence_ms: f64,
    pub metrics_ms: f64,
}

impl StageTimes {
    /// Plan to sequence (the metrics are not part of generation).
    pub fn total_ms(&self) -> f64 {
        self.plan_ms + self.motion_ms + self.retrieval_ms + self.interaction_ms + self.sequence_ms
    }
}

/// Runs the core pipeline after planning, timing each stage.
#[allow(clippy::too_many_arguments)]
pub fn run_pipeline(
    text: &str,
    seed: u64,
    plan: &Plan,
    body: &BodyModel,
    object: Option<&ObjectModel>,
    maps: Option<&ContactMapDb>,
    models: &VariantModels,
    times: &mut StageTimes,
) -> anyhow::Result<Generated> {
    let mut last = Instant::now();
    let mut on_stage = |stage: Stage| {
        let now = Instant::now();
        let ms = now.duration_since(last).as_secs_f64() * 1e3;
        last = now;
        match stage {
            Stage::Motion => times.motion_ms = ms,
            Stage::Retrieval => times.retrieval_ms = ms,
            Stage::Interaction => times.interaction_ms = ms,
            Stage::Sequence => times.sequence_ms = ms,
        }
    };
    let generated = generate(
        text,
        seed,
        plan,
        body,
        object,
        maps,
        models.world_models(),
        OptimConfig::default(),
        &mut on_stage,
    )
    .with_context(|| format!("generating `{text}`"))?;
    Ok(generated)
}

/// Scores a generated sequence, timing it into `times.metrics_ms`.
pub fn run_score(
    body: &BodyModel,
    object: Option<&ObjectModel>,
    generated: &Generated,
    times: &mut StageTimes,
) -> anyhow::Result<InteractionMetrics> {
    let start = Instant::now();
    let metrics = score(body, object, generated)?;
    times.metrics_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(metrics)
}

#[derive(Serialize)]
struct RetrievalSummary {
    candidates: usize,
    /// Candidates within the trust region.
    within_reach: usize,
    /// Candidates whose fit does not penetrate the body.
    feasible: usize,
    /// How far the object moved from the motion's placement.
    moved_mm: f32,
    /// E_cont of the chosen map (mean squared pair distance, mm²).
    contact_mm2: f64,
    /// E_pene (sum of squared depths beyond the tolerance, mm²) at the motion's placement and
    /// at the chosen pose.
    penetration_intended_mm2: f64,
    penetration_mm2: f64,
}

#[derive(Serialize)]
struct Summary<'a> {
    /// The plan's object, `null` for none.
    object: Option<&'a str>,
    frames: usize,
    duration_s: f32,
    steps: Vec<&'static str>,
    times_ms: &'a StageTimes,
    total_ms: f64,
    hold_frames: usize,
    hold_gap_median_mm: f32,
    hold_gap_p95_mm: f32,
    pene_pct: f32,
    floor_penetration_mm: f32,
    floating_frames: usize,
    contact_frames: usize,
    optimised_frames: usize,
    /// The contact-map record of the object's pose at first contact, or `intended`.
    initial_object_pose: Option<String>,
    /// What the retrieval did.
    retrieval: Option<RetrievalSummary>,
    /// CMD's contact map of the sequence: per SMPL part in contact at all, the fraction of frames
    /// it is within 3 cm of the object.
    part_contact: std::collections::BTreeMap<&'static str, f32>,
    /// The per-sequence quality gates and every step's outcome on the object.
    quality: &'a Quality,
    /// The failed gates and outcomes, for people.
    quality_failures: Vec<String>,
    sequence_fingerprint: String,
}

/// `interdreamer generate`.
pub async fn run(args: GenerateArgs, body: &BodyModel) -> anyhow::Result<()> {
    let variant = ActionVariant::from_id(&args.variant)
        .with_context(|| format!("unknown variant `{}`", args.variant))?;
    let models = VariantModels::load(&args.assets.models, variant)?;
    let mut objects = ObjectCache::new(&args.assets.objects);
    let maps = args.assets.load_contact_maps()?;
    let planner = Planner::new(&args.llm)?;
    let mut times = StageTimes::default();
    let start = Instant::now();
    let plan = planner.plan(&args.text, args.planner).await?;
    times.plan_ms = start.elapsed().as_secs_f64() * 1e3;
    let object = objects.get_opt(plan.object.as_deref())?;
    let generated = run_pipeline(
        &args.text,
        args.seed,
        &plan,
        body,
        object,
        maps.as_ref(),
        &models,
        &mut times,
    )?;
    if let Some(out) = &args.out {
        std::fs::write(out, generated.sequence.to_json())
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    let m = &run_score(body, object, &generated, &mut times)?;
    let quality = quality(body, object, &plan, &generated, m);
    let fractions = generated_contact_fractions(body, object, &generated)?;
    let part_contact = interdreamer_core::body::JOINT_NAMES
        .iter()
        .zip(fractions)
        .filter(|(_, f)| *f > 0.0)
        .map(|(n, f)| (*n, (f * 1000.0).round() / 1000.0))
        .collect();
    let summary = Summary {
        part_contact,
        object: plan.object.as_deref(),
        frames: generated.sequence.frame_count(),
        duration_s: generated.motion.duration_s(),
        steps: generated.motion.steps.iter().map(|s| s.kind).collect(),
        times_ms: &times,
        total_ms: times.total_ms(),
        hold_frames: m.hold_gaps_m.len(),
        hold_gap_median_mm: m.hold_gap_median_m * 1e3,
        hold_gap_p95_mm: m.hold_gap_p95_m * 1e3,
        pene_pct: m.penetration_pct,
        floor_penetration_mm: m.max_floor_penetration_m * 1e3,
        floating_frames: m.floating_frames,
        contact_frames: generated
            .sequence
            .contacts
            .iter()
            .filter(|c| !c.human_vertices.is_empty())
            .count(),
        optimised_frames: generated.interaction.report.optimised_frames,
        initial_object_pose: generated.sequence.generator.initial_object_pose.clone(),
        retrieval: generated.retrieval.as_ref().map(|r| RetrievalSummary {
            candidates: r.candidates,
            within_reach: r.within_reach,
            feasible: r.feasible,
            moved_mm: r.moved_m * 1e3,
            contact_mm2: r.contact_energy * 1e6,
            penetration_intended_mm2: r.intended_penetration_energy * 1e6,
            penetration_mm2: r.penetration_energy * 1e6,
        }),
        quality: &quality,
        quality_failures: quality.failures(),
        sequence_fingerprint: generated.sequence.fingerprint(),
    };
    println!("{}", serde_json::to_string(&summary)?);
    Ok(())
}

/// Arguments of `interdreamer eval interaction`.
#[derive(Debug, clap::Args)]
pub struct EvalInteractionArgs {
    /// Prompts: a JSONL file with a `text` field per line (the planner development set), or
    /// plain text, one prompt a line.
    #[arg(long, default_value = "../shared/eval/planner_dev.jsonl")]
    pub prompts: PathBuf,
    /// The variants to run (all by default).
    #[arg(long, value_delimiter = ',')]
    pub variants: Vec<String>,
    /// The motion seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The physics-simulated references of CMD (`interdreamer-train interaction-reference`).
    #[arg(long, default_value = "static/assets/eval/interaction_reference.jsonl")]
    pub reference: PathBuf,
    #[command(flatten)]
    pub assets: AssetArgs,
}

/// One variant's scores over a prompt list.
#[derive(Debug, Clone, Serialize)]
pub struct VariantScores {
    pub variant: String,
    pub prompts: usize,
    /// Prompts that failed to generate (with the first error).
    pub failed: usize,
    pub first_error: Option<String>,
    /// Hold frames over all prompts, and the hold contact distance over them (mm).
    pub hold_frames: usize,
    pub hold_gap_median_mm: f32,
    pub hold_gap_p95_mm: f32,
    /// Pene. (%), the mean over prompts.
    pub pene_pct: f32,
    /// Deepest object-floor penetration over all prompts (mm).
    pub max_floor_penetration_mm: f32,
    /// Floating frames, percent of all frames.
    pub floating_pct: f32,
    /// Median generation time per prompt, plan to sequence (ms, this build).
    pub median_generate_ms: f64,
    /// CMD against the physics-simulated reference, the mean over the prompts that have a
    /// reference of the same motion (`None` without any), and how many prompts had one.
    pub cmd: Option<f32>,
    pub cmd_prompts: usize,
    /// Each quality gate's distribution over the prompts that generated.
    pub gates: Vec<GateDistribution>,
    /// Step outcomes over all prompts, and how many failed.
    pub outcomes: usize,
    pub outcomes_failed: usize,
    /// The prompts whose sequence failed a gate or an outcome, with what failed.
    pub failing: Vec<FailingPrompt>,
}

/// One quality gate over a prompt list: the distribution of its per-sequence value.
#[derive(Debug, Clone, Serialize)]
pub struct GateDistribution {
    pub name: &'static str,
    pub limit: f32,
    pub median: f32,
    pub p95: f32,
    pub worst: f32,
    /// Sequences over the limit.
    pub failed: usize,
}

/// A prompt whose sequence failed its quality gates.
#[derive(Debug, Clone, Serialize)]
pub struct FailingPrompt {
    pub text: String,
    pub failures: Vec<String>,
}

/// The distribution of every gate over `qualities` (all of one variant's sequences).
pub fn gate_distributions(qualities: &[Quality]) -> Vec<GateDistribution> {
    use interdreamer_core::metrics::interaction::quantile;
    let Some(first) = qualities.first() else {
        return Vec::new();
    };
    first
        .gates
        .iter()
        .enumerate()
        .map(|(i, gate)| {
            let values: Vec<f32> = qualities
                .iter()
                .filter_map(|q| q.gates.get(i).map(|g| g.value))
                .collect();
            GateDistribution {
                name: gate.name,
                limit: gate.limit,
                median: quantile(&values, 0.5),
                p95: quantile(&values, 0.95),
                worst: values.iter().copied().fold(0.0, f32::max),
                failed: qualities
                    .iter()
                    .filter(|q| q.gates.get(i).is_some_and(|g| !g.ok))
                    .count(),
            }
        })
        .collect()
}

/// The CMD references of a file of [`ContactReference`] lines; none when the file is missing.
pub fn read_references(path: &Path) -> anyhow::Result<Vec<ContactReference>> {
    let data = match std::fs::read_to_string(path) {
        Ok(d) => d,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    data.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).with_context(|| format!("{}:{}", path.display(), i + 1))
        })
        .collect()
}

/// CMD of a generated sequence against the reference of the same text, seed and motion, if any.
pub fn cmd_against(
    references: &[ContactReference],
    text: &str,
    seed: u64,
    body: &BodyModel,
    object: Option<&ObjectModel>,
    generated: &Generated,
) -> anyhow::Result<Option<f32>> {
    let Some(reference) = references.iter().find(|r| {
        r.text == text
            && r.seed == seed
            && r.motion_fingerprint == generated.synthesis_fingerprint
            && Some(r.initial_object_pose.as_str())
                == generated.sequence.generator.initial_object_pose.as_deref()
    }) else {
        return Ok(None);
    };
    let Ok(expected) = <[f32; JOINT_COUNT]>::try_from(reference.part_contact.as_slice()) else {
        anyhow::bail!(
            "the reference of `{text}` has {} parts",
            reference.part_contact.len()
        );
    };
    let got = generated_contact_fractions(body, object, generated)?;
    Ok(Some(contact_map_distance(&got, &expected)))
}

/// [`part_contact_fractions`] of a generated sequence, on what is stored.
pub fn generated_contact_fractions(
    body: &BodyModel,
    object: Option<&ObjectModel>,
    generated: &Generated,
) -> anyhow::Result<[f32; JOINT_COUNT]> {
    let Some(object) = object else {
        return Ok([0.0; JOINT_COUNT]);
    };
    let seq = &generated.sequence;
    Ok(part_contact_fractions(
        body,
        object,
        &seq.poses(),
        &seq.object_path(),
    )?)
}

/// Reads prompts from JSONL (`{"text": ...}`) or plain lines.
pub fn read_prompts(path: &Path) -> anyhow::Result<Vec<String>> {
    let data =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    interdreamer_core::metrics::interaction::parse_prompt_list(&data)
        .with_context(|| format!("prompts {}", path.display()))
}

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Scores one variant on `prompts` with the built-in planner.
#[allow(clippy::too_many_arguments)]
pub fn score_variant(
    prompts: &[String],
    seed: u64,
    body: &BodyModel,
    maps: Option<&ContactMapDb>,
    references: &[ContactReference],
    models: &VariantModels,
    objects: &mut ObjectCache,
) -> anyhow::Result<VariantScores> {
    use interdreamer_core::metrics::interaction::quantile;
    let mut gaps = Vec::new();
    let mut pene = Vec::new();
    let mut floor: f32 = 0.0;
    let mut floating = 0usize;
    let mut frames = 0usize;
    let mut failed = 0;
    let mut first_error = None;
    let mut times = Vec::new();
    let mut cmds = Vec::new();
    let mut qualities = Vec::new();
    let mut failing = Vec::new();
    for text in prompts {
        let start = Instant::now();
        let result = (|| -> anyhow::Result<(Generated, InteractionMetrics, f64, Quality)> {
            let plan = interdreamer_core::plan::plan_builtin(text)?;
            let plan_ms = start.elapsed().as_secs_f64() * 1e3;
            let object = objects.get_opt(plan.object.as_deref())?;
            let mut t = StageTimes {
                plan_ms,
                ..StageTimes::default()
            };
            let g = run_pipeline(text, seed, &plan, body, object, maps, models, &mut t)?;
            let m = run_score(body, object, &g, &mut t)?;
            if let Some(cmd) = cmd_against(references, text, seed, body, object, &g)? {
                cmds.push(cmd);
            }
            let q = quality(body, object, &plan, &g, &m);
            Ok((g, m, t.total_ms(), q))
        })();
        match result {
            Ok((g, m, ms, q)) => {
                if !q.ok {
                    failing.push(FailingPrompt {
                        text: text.clone(),
                        failures: q.failures(),
                    });
                }
                qualities.push(q);
                times.push(ms);
                let m = &m;
                gaps.extend_from_slice(&m.hold_gaps_m);
                pene.push(m.penetration_pct);
                floor = floor.max(m.max_floor_penetration_m);
                floating += m.floating_frames;
                frames += g.sequence.frame_count();
            }
            Err(e) => {
                failed += 1;
                if first_error.is_none() {
                    first_error = Some(format!("{text}: {e:#}"));
                }
            }
        }
    }
    Ok(VariantScores {
        variant: models.variant.id().to_string(),
        prompts: prompts.len(),
        failed,
        first_error,
        hold_frames: gaps.len(),
        hold_gap_median_mm: quantile(&gaps, 0.5) * 1e3,
        hold_gap_p95_mm: quantile(&gaps, 0.95) * 1e3,
        pene_pct: if pene.is_empty() {
            0.0
        } else {
            pene.iter().sum::<f32>() / pene.len() as f32
        },
        max_floor_penetration_mm: floor * 1e3,
        floating_pct: if frames == 0 {
            0.0
        } else {
            100.0 * floating as f32 / frames as f32
        },
        median_generate_ms: median(&mut times),
        cmd: (!cmds.is_empty()).then(|| cmds.iter().sum::<f32>() / cmds.len() as f32),
        cmd_prompts: cmds.len(),
        gates: gate_distributions(&qualities),
        outcomes: qualities.iter().map(|q| q.outcomes.len()).sum(),
        outcomes_failed: qualities
            .iter()
            .flat_map(|q| &q.outcomes)
            .filter(|o| !o.ok)
            .count(),
        failing,
    })
}

/// `interdreamer eval interaction`.
pub fn eval_interaction(args: EvalInteractionArgs, body: &BodyModel) -> anyhow::Result<()> {
    let prompts = read_prompts(&args.prompts)?;
    let variants = crate::eval_world::parse_variants(&args.variants)?;
    let mut objects = ObjectCache::new(&args.assets.objects);
    let maps = args.assets.load_contact_maps()?;
    let references = read_references(&args.reference)?;
    let mut rows = Vec::new();
    for variant in variants {
        let models = VariantModels::load(&args.assets.models, variant)?;
        rows.push(score_variant(
            &prompts,
            args.seed,
            body,
            maps.as_ref(),
            &references,
            &models,
            &mut objects,
        )?);
    }
    if args.json {
        println!("{}", serde_json::to_string(&rows)?);
        return Ok(());
    }
    println!(
        "text-to-interaction on {} ({} prompts, seed {}, {})",
        args.prompts.display(),
        prompts.len(),
        args.seed,
        if maps.is_some() {
            "with retrieval"
        } else {
            "without retrieval"
        }
    );
    println!(
        "  {:<17} {:>6} {:>7} {:>11} {:>11} {:>7} {:>9} {:>9} {:>7}",
        "variant",
        "failed",
        "CMD",
        "hold med mm",
        "hold p95 mm",
        "Pene %",
        "floor mm",
        "float %",
        "ms"
    );
    for r in &rows {
        println!(
            "  {:<17} {:>6} {:>7} {:>11.2} {:>11.2} {:>7.2} {:>9.2} {:>9.2} {:>7.1}",
            r.variant,
            r.failed,
            r.cmd
                .map_or_else(|| "n/a".to_string(), |c| format!("{c:.4}")),
            r.hold_gap_median_mm,
            r.hold_gap_p95_mm,
            r.pene_pct,
            r.max_floor_penetration_mm,
            r.floating_pct,
            r.median_generate_ms
        );
        if let Some(e) = &r.first_error {
            println!("    first failure: {e}");
        }
    }
    for r in &rows {
        println!(
            "  {}: per-sequence quality gates ({} of {} sequences pass; {} of {} step outcomes failed)",
            r.variant,
            r.prompts - r.failed - r.failing.len(),
            r.prompts - r.failed,
            r.outcomes_failed,
            r.outcomes
        );
        println!(
            "    {:<18} {:>8} {:>8} {:>8} {:>8} {:>7}",
            "gate", "limit", "median", "p95", "worst", "failed"
        );
        for g in &r.gates {
            println!(
                "    {:<18} {:>8.1} {:>8.2} {:>8.2} {:>8.2} {:>7}",
                g.name, g.limit, g.median, g.p95, g.worst, g.failed
            );
        }
        for f in &r.failing {
            println!("    FAIL {}: {}", f.text, f.failures.join("; "));
        }
    }
    if let Some(r) = rows.first() {
        println!(
            "  CMD against the physics-simulated reference on {} of {} prompts ({}; build it with `interdreamer-train interaction-reference`)",
            r.cmd_prompts,
            prompts.len(),
            args.reference.display()
        );
    }
    Ok(())
}

/// The benchmark's fixed prompts: about 6 s and about 20 s of motion with the built-in planner.
pub const BENCH_PROMPTS: [(&str, &str); 2] = [
    (
        "6s",
        "A person picks up the small box with both hands and puts it down.",
    ),
    (
        "20s",
        "walk to the box, pick it up with both hands, carry it six steps to the left, put it down, sit on it and stand up",
    ),
];

/// Arguments of `interdreamer bench generate`.
#[derive(Debug, clap::Args)]
pub struct BenchGenerateArgs {
    /// Timed runs per prompt (after one untimed run).
    #[arg(long, default_value_t = 7)]
    pub runs: usize,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub assets: AssetArgs,
}

/// Median stage times of one benchmark prompt.
#[derive(Debug, Serialize)]
pub struct BenchRow {
    pub name: &'static str,
    pub prompt: &'static str,
    pub frames: usize,
    pub duration_s: f32,
    pub runs: usize,
    pub plan_ms: f64,
    pub motion_ms: f64,
    pub retrieval_ms: f64,
    pub interaction_ms: f64,
    pub sequence_ms: f64,
    /// Plan to sequence.
    pub total_ms: f64,
    /// The metrics, not part of generation.
    pub metrics_ms: f64,
    pub fingerprint: String,
}

/// `interdreamer bench generate`: single-threaded (the pipeline uses one thread; tract is built
/// without its multithreading here).
pub fn bench_generate(args: BenchGenerateArgs, body: &BodyModel) -> anyhow::Result<()> {
    let models = VariantModels::load(&args.assets.models, ActionVariant::ContactVertices)?;
    let mut objects = ObjectCache::new(&args.assets.objects);
    let maps = args.assets.load_contact_maps()?;
    let mut rows = Vec::new();
    for (name, prompt) in BENCH_PROMPTS {
        let mut samples: Vec<StageTimes> = Vec::new();
        let mut last = None;
        for run in 0..=args.runs.max(1) {
            let start = Instant::now();
            let plan = interdreamer_core::plan::plan_builtin(prompt)?;
            let mut t = StageTimes {
                plan_ms: start.elapsed().as_secs_f64() * 1e3,
                ..StageTimes::default()
            };
            let object = objects.get_opt(plan.object.as_deref())?;
            let g = run_pipeline(
                prompt,
                1,
                &plan,
                body,
                object,
                maps.as_ref(),
                &models,
                &mut t,
            )?;
            run_score(body, object, &g, &mut t)?;
            if run > 0 {
                samples.push(t);
            }
            last = Some(g);
        }
        let g = last.context("no run")?;
        let med =
            |f: fn(&StageTimes) -> f64| median(&mut samples.iter().map(f).collect::<Vec<_>>());
        rows.push(BenchRow {
            name,
            prompt,
            frames: g.sequence.frame_count(),
            duration_s: g.motion.duration_s(),
            runs: samples.len(),
            plan_ms: med(|t| t.plan_ms),
            motion_ms: med(|t| t.motion_ms),
            retrieval_ms: med(|t| t.retrieval_ms),
            interaction_ms: med(|t| t.interaction_ms),
            sequence_ms: med(|t| t.sequence_ms),
            total_ms: med(StageTimes::total_ms),
            metrics_ms: med(|t| t.metrics_ms),
            fingerprint: g.sequence.fingerprint(),
        });
    }
    if args.json {
        println!("{}", serde_json::to_string(&rows)?);
        return Ok(());
    }
    for r in &rows {
        println!(
            "{} ({} frames, {:.1} s): plan {:.2} ms, motion {:.2} ms, retrieval {:.2} ms, interaction {:.2} ms, sequence {:.2} ms, total {:.2} ms (metrics {:.2} ms), median of {} runs; sequence {}",
            r.name,
            r.frames,
            r.duration_s,
            r.plan_ms,
            r.motion_ms,
            r.retrieval_ms,
            r.interaction_ms,
            r.sequence_ms,
            r.total_ms,
            r.metrics_ms,
            r.runs,
            r.fingerprint
        );
    }
    Ok(())
}
