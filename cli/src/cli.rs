//! The command-line subcommands other than `serve`.

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use interdreamer_core::plan;
use serde::Serialize;

use interdreamer_server::meaning::EncoderMeanings;
use interdreamer_server::planning::{LlmConfig, Planner, PlannerChoice};

/// `interdreamer plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Which planner answers. `auto` uses the LLM when one is configured.
    #[arg(long, value_enum, default_value_t = PlannerChoice::Auto)]
    pub planner: PlannerChoice,
    #[command(flatten)]
    pub llm: LlmConfig,
    /// The sentence encoder's folder: `auto` then reads unknown verbs with it, as `serve` does.
    #[arg(long, env = "INTERDREAMER_ENCODER_DIR")]
    pub encoder: Option<PathBuf>,
    /// The description to plan. Without it, prompts are read from stdin, one a line, and one
    /// JSON line is printed for each.
    pub text: Option<String>,
}

#[derive(Serialize)]
struct ErrorLine {
    error: String,
}

/// The planner of `llm`, with the sentence encoder in `encoder` when given.
pub fn planner_with(llm: &LlmConfig, encoder: Option<&Path>) -> anyhow::Result<Planner> {
    let planner = Planner::new(llm)?;
    Ok(match encoder {
        Some(dir) => planner.with_encoder(Arc::new(EncoderMeanings::load(dir)?)),
        None => planner,
    })
}

pub async fn plan(args: PlanArgs) -> anyhow::Result<()> {
    let planner = planner_with(&args.llm, args.encoder.as_deref())?;
    if let Some(text) = args.text {
        let plan = planner.plan(&text, args.planner).await?;
        println!("{}", plan.to_json(true));
        return Ok(());
    }
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for line in stdin.lock().lines() {
        let line = line.context("cannot read stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        let json = match planner.plan(&line, args.planner).await {
            Ok(plan) => plan.to_json(false),
            Err(e) => serde_json::to_string(&ErrorLine {
                error: e.to_string(),
            })?,
        };
        writeln!(out, "{json}")?;
    }
    Ok(())
}

/// `interdreamer eval planner`.
#[derive(Debug, clap::Args)]
pub struct EvalPlannerArgs {
    /// A JSONL file in the format of the planner development set.
    #[arg(long)]
    pub data: PathBuf,
    /// Which planner to score.
    #[arg(long, value_enum, default_value_t = PlannerChoice::Builtin)]
    pub planner: PlannerChoice,
    #[command(flatten)]
    pub llm: LlmConfig,
    /// The sentence encoder's folder: `--planner auto` then reads unknown verbs with it.
    #[arg(long, env = "INTERDREAMER_ENCODER_DIR")]
    pub encoder: Option<PathBuf>,
    /// Print the scores as one JSON object on the last line.
    #[arg(long)]
    pub json: bool,
    /// Also list the lines answered wrongly.
    #[arg(long)]
    pub verbose: bool,
}

#[derive(Serialize)]
struct ScoresLine {
    n: usize,
    q1_acc: f64,
    q1_acc_star: f64,
    q2_acc: f64,
    q2_acc_star: f64,
    /// Lines answered with an error instead of a plan.
    hard_errors: usize,
}

pub async fn eval_planner(args: EvalPlannerArgs) -> anyhow::Result<()> {
    let data = std::fs::read_to_string(&args.data)
        .with_context(|| format!("cannot read {}", args.data.display()))?;
    let lines = plan::parse_eval_jsonl(&data)?;
    let planner = planner_with(&args.llm, args.encoder.as_deref())?;
    let mut plans = Vec::with_capacity(lines.len());
    for line in &lines {
        plans.push(planner.plan(&line.text, args.planner).await);
    }
    let mut answers = plans.into_iter();
    let report = plan::evaluate(&lines, |_| {
        answers.next().unwrap_or(Err(plan::PlanError::Empty))
    });
    let s = report.scores;
    println!(
        "planner evaluation on {} ({} lines, {} unambiguous)",
        args.data.display(),
        s.n,
        s.n_unambiguous
    );
    println!("  Q1 Acc   {:.3}", s.q1_acc);
    println!("  Q1 Acc*  {:.3}", s.q1_acc_star);
    println!("  Q2 Acc   {:.3}", s.q2_acc);
    println!("  Q2 Acc*  {:.3}", s.q2_acc_star);
    println!("  hard errors {}", s.hard_errors);
    if args.verbose {
        for line in report.lines.iter().filter(|l| !(l.q1_ok && l.q2_ok)) {
            println!(
                "  wrong: {:?} -> object {:?}, parts {:?}{}",
                line.text,
                line.predicted_object,
                line.predicted_parts,
                line.error
                    .as_deref()
                    .map(|e| format!(" (error: {e})"))
                    .unwrap_or_default()
            );
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&ScoresLine {
                n: s.n,
                q1_acc: s.q1_acc,
                q1_acc_star: s.q1_acc_star,
                q2_acc: s.q2_acc,
                q2_acc_star: s.q2_acc_star,
                hard_errors: s.hard_errors,
            })?
        );
    }
    Ok(())
}

/// `interdreamer eval motion`.
#[derive(Debug, clap::Args)]
pub struct EvalMotionArgs {
    /// A JSONL suite of action scripts (`name`, `object`, `actions` per line); the built-in suite
    /// of the core when absent.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// A body asset (`static/assets/body.bin` format, e.g. from `import-body`); the default
    /// MakeHuman body when absent.
    #[arg(long)]
    pub body: Option<PathBuf>,
    /// The synthesiser's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the whole report (every case's metrics and step checks) as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// List every case, not only those that miss a target.
    #[arg(long)]
    pub verbose: bool,
}

/// The default body, compiled in.
pub const DEFAULT_BODY: &[u8] = include_bytes!("../../static/assets/body.bin");

pub fn eval_motion(args: EvalMotionArgs) -> anyhow::Result<()> {
    use interdreamer_core::body::BodyModel;
    use interdreamer_core::metrics::eval;
    use interdreamer_core::motion::Rig;

    let body = match &args.body {
        Some(path) => {
            let bytes =
                std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
            BodyModel::from_bytes(&bytes)
                .with_context(|| format!("{} is not a body asset", path.display()))?
        }
        None => BodyModel::from_bytes(DEFAULT_BODY).context("the built-in body asset")?,
    };
    let cases = match &args.data {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            eval::parse_suite(&text)?
        }
        None => eval::motion_suite()?,
    };
    let rig = Rig::for_body(&body)?;
    let report = eval::evaluate_motion(&rig, Some(&body), &cases, args.seed)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    let s = &report.summary;
    println!(
        "motion evaluation: {} cases ({} multi-step), {} frames, seed {}",
        s.cases, s.multi_step_cases, s.frames, report.seed
    );
    println!(
        "  foot skating ratio   {:.4} (worst case {:.4}; target <= 0.02)",
        s.foot_skating_ratio, s.worst_case_skating_ratio
    );
    println!(
        "  foot penetration     {:.4} m max, {} frames below 1 cm (target 0)",
        s.max_foot_penetration_m, s.frames_foot_below_1cm
    );
    println!(
        "  joint-limit violations {} (target 0)",
        s.joint_limit_violations
    );
    println!("  mean jerk            {:.1} m/s^3", s.mean_jerk);
    println!(
        "  fastest joint turn   {:.1} rad/s (target <= {:.0})",
        s.max_joint_turn_rad_per_s,
        interdreamer_core::metrics::MAX_JOINT_TURN_RAD_PER_S
    );
    println!(
        "  step checks          {}/{} passed",
        s.step_checks_passed, s.step_checks
    );
    for case in &report.cases {
        let m = &case.metrics;
        let failed: Vec<_> = case.checks.iter().filter(|c| !c.passed).collect();
        let off = m.foot_skating_ratio > 0.02
            || m.frames_foot_below_1cm > 0
            || m.joint_limit_violations > 0
            || !failed.is_empty();
        if off || args.verbose {
            println!(
                "  {} {:?} [{}]: {} frames, skating {:.4}, below-1cm {}, limit violations {}",
                if off { "MISS" } else { "ok  " },
                case.name,
                case.object,
                m.frames,
                m.foot_skating_ratio,
                m.frames_foot_below_1cm,
                m.joint_limit_violations
            );
            for c in &case.checks {
                if !c.passed || args.verbose {
                    println!(
                        "      {} {}: {}",
                        if c.passed { "ok" } else { "FAIL" },
                        c.kind,
                        c.detail
                    );
                }
            }
        }
    }
    Ok(())
}

/// `interdreamer motion`.
#[derive(Debug, clap::Args)]
pub struct MotionArgs {
    /// The synthesiser's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The folder of the object assets (`<id>.idob`).
    #[arg(long, default_value = "static/assets/objects")]
    pub objects: PathBuf,
    /// Also write the result as a `Sequence` JSON document (docs/sequence.md) to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The description to animate (planned by the built-in planner).
    pub text: String,
}

#[derive(Serialize)]
struct MotionLine {
    object: Option<String>,
    steps: Vec<&'static str>,
    frames: usize,
    duration_s: f32,
    fingerprint: String,
}

/// Plans `text` with the built-in planner and synthesises its motion on the default body, exactly
/// as the web app does; prints a JSON summary with the motion's fingerprint.
pub fn motion(args: MotionArgs) -> anyhow::Result<()> {
    use interdreamer_core::body::BodyModel;
    use interdreamer_core::motion::{ObjectSpec, Rig, synthesize};
    use interdreamer_core::object::ObjectModel;

    let plan = plan::plan_builtin(&args.text)?;
    let spec = match &plan.object {
        Some(id) => {
            let path = args.objects.join(format!("{id}.idob"));
            let bytes =
                std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
            ObjectSpec::from_model(&ObjectModel::builtin(id, &bytes)?)
        }
        None => ObjectSpec::body_only(),
    };
    let body = BodyModel::from_bytes(DEFAULT_BODY).context("the built-in body asset")?;
    let rig = Rig::for_body(&body)?;
    let motion = synthesize(&plan, &rig, &spec, args.seed)?;
    if let Some(out) = &args.out {
        use interdreamer_core::sequence::{Generator, Sequence};
        let generator = Generator {
            name: "interdreamer".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            object_motion: "intended".into(),
            initial_object_pose: None,
        };
        let sequence =
            Sequence::from_motion(&args.text, args.seed, &plan, &motion, &body.name, generator)?;
        std::fs::write(out, sequence.to_json())
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    let line = MotionLine {
        object: plan.object.clone(),
        steps: motion.steps.iter().map(|s| s.kind).collect(),
        frames: motion.frame_count(),
        duration_s: motion.duration_s(),
        fingerprint: motion.fingerprint(),
    };
    println!("{}", serde_json::to_string(&line)?);
    Ok(())
}
