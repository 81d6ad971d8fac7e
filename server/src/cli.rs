//! The command-line subcommands other than `serve`.

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::Context;
use interdreamer_core::plan;
use serde::Serialize;

use interdreamer_server::planning::{LlmConfig, Planner, PlannerChoice};

/// `interdreamer plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Which planner answers. `auto` uses the LLM when one is configured.
    #[arg(long, value_enum, default_value_t = PlannerChoice::Auto)]
    pub planner: PlannerChoice,
    #[command(flatten)]
    pub llm: LlmConfig,
    /// The description to plan. Without it, prompts are read from stdin, one a line, and one
    /// JSON line is printed for each.
    pub text: Option<String>,
}

#[derive(Serialize)]
struct ErrorLine {
    error: String,
}

pub async fn plan(args: PlanArgs) -> anyhow::Result<()> {
    let planner = Planner::new(&args.llm)?;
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
}

pub async fn eval_planner(args: EvalPlannerArgs) -> anyhow::Result<()> {
    let data = std::fs::read_to_string(&args.data)
        .with_context(|| format!("cannot read {}", args.data.display()))?;
    let lines = plan::parse_eval_jsonl(&data)?;
    let planner = Planner::new(&args.llm)?;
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
            })?
        );
    }
    Ok(())
}
