//! `interdreamer`: the server and the command-line tool.

mod activities;
mod bench_world;
mod cli;
mod eval_world;
mod export;
mod generate;
mod import_body;
mod realism;
mod verbs;

use anyhow::Context;
use clap::{Parser, Subcommand};
use interdreamer_server::config::{LogFormat, ServeConfig};
use interdreamer_server::listen;
use interdreamer_server::meaning::EncoderMeanings;
use interdreamer_server::planning::Planner;
use interdreamer_server::t2m::T2mService;
use interdreamer_server::{AppState, app_with_limits};
use tracing_subscriber::EnvFilter;

#[derive(Parser)]
#[command(
    name = "interdreamer",
    version,
    about = "Text to 3D human-object interaction"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Serve the web app and the API.
    Serve(ServeConfig),
    /// Plan one description (or one per stdin line) and print the JSON plan.
    Plan(cli::PlanArgs),
    /// Text to interaction through the whole pipeline (plan, motion, world model with
    /// refinement); writes the sequence JSON and prints a one-line JSON summary.
    Generate(generate::GenerateArgs),
    /// Write a sequence as a GLB (the skinned, animated human and the animated object), a BVH
    /// of the human or an SMPL-style `.npz`.
    Export(export::ExportArgs),
    /// Plan a description with the built-in planner and synthesise its motion; print a JSON
    /// summary (object, steps, frames, fingerprint).
    Motion(cli::MotionArgs),
    /// Evaluations.
    #[command(subcommand)]
    Eval(EvalCommand),
    /// Benchmarks that need no browser (the browser's twins are in the e2e tests); without a
    /// subcommand, `bench generate`.
    Bench(BenchArgs),
    /// Distil the sentence encoder into the page's verb table: every WordNet verb with the known
    /// verb nearest to it in meaning (`cargo xtask assets verbs` fetches both and runs this).
    DistilVerbs(verbs::DistilArgs),
    /// Distil the sentence encoder into the page's table of activity nouns ("does a
    /// cartwheel"): every WordNet noun of an act close to a known verb (`cargo xtask assets
    /// activities` fetches both and runs this).
    DistilActivities(activities::DistilArgs),
    /// Convert your own SMPL or SMPL-H model (`.npz` as distributed) into a body asset.
    ImportBody {
        /// The SMPL/SMPL-H `.npz` file.
        file: std::path::PathBuf,
        /// Where to write the body asset.
        #[arg(long, default_value = "body-smpl.bin")]
        out: std::path::PathBuf,
        /// Shape coefficients (betas), comma-separated.
        #[arg(long, value_delimiter = ',')]
        betas: Vec<f32>,
    },
}

#[derive(Subcommand)]
enum EvalCommand {
    /// Score a planner on a JSONL file (Q1/Q2 accuracy, the paper's Table 2).
    Planner(cli::EvalPlannerArgs),
    /// Run the motion synthesiser on a suite of action scripts and report motion quality (foot
    /// skating, ground penetration, joint limits, jerk) and per-step checks.
    Motion(cli::EvalMotionArgs),
    /// Roll the object forward with each world-model variant on a dataset's test split and
    /// report Trans. Err, Rot. Err and Pene. (the paper's interaction prediction, Table 1).
    WorldModel(eval_world::EvalWorldArgs),
    /// Generate every prompt of a list with each world-model variant and report the hold
    /// contact distance, Pene., floor penetration and floating (the paper's Table 1, left half).
    Interaction(generate::EvalInteractionArgs),
    /// Compare the synthesiser's walking and running with CMU motion-capture walks and runs: the
    /// Fréchet distance of kinematic window features (FMD), with held-out real clips as the floor.
    Realism(realism::EvalRealismArgs),
}

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
struct BenchArgs {
    #[command(subcommand)]
    command: Option<BenchCommand>,
    #[command(flatten)]
    generate: generate::BenchGenerateArgs,
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Time one world-model rollout step (N = 64) on fixed inputs; print its median time and a
    /// fingerprint of its output (compared with the browser's by the e2e test).
    WorldStep(bench_world::WorldStepArgs),
    /// Generate a 6 s and a 20 s sequence from fixed prompts; print the median time of each
    /// stage and end to end.
    Generate(generate::BenchGenerateArgs),
    /// Time the sentence encoder: one verb phrase, one sentence, one plan with an unknown verb.
    Encoder(verbs::BenchEncoderArgs),
}

fn init_logging(format: LogFormat) {
    let filter = EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| EnvFilter::new("info,tower_http=info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    match format {
        LogFormat::Text => builder.init(),
        LogFormat::Json => builder.json().init(),
    }
}

async fn serve(config: ServeConfig) -> anyhow::Result<()> {
    init_logging(config.log_format);
    if !config.web_root.join("index.html").is_file() {
        tracing::warn!(
            web_root = %config.web_root.display(),
            "no index.html in the web root; build the web app with `cargo xtask build-web`"
        );
    }
    let mut planner = Planner::new(&config.llm)?;
    if let Some(dir) = &config.encoder {
        let start = std::time::Instant::now();
        let meanings = EncoderMeanings::load(dir)?;
        tracing::info!(
            dir = %dir.display(),
            load_s = start.elapsed().as_secs_f64(),
            "sentence encoder loaded"
        );
        planner = planner.with_encoder(std::sync::Arc::new(meanings));
    }
    let t2m = T2mService::new(&config.t2m)?;
    let db_path = interdreamer_server::share::database_path(&config.database_url);
    let shares = interdreamer_server::share::ShareStore::open(&db_path)
        .with_context(|| format!("cannot open the share store {}", db_path.display()))?
        .with_policy(config.share_policy);
    if config.share_policy.share_max_age_days > 0 {
        // Expire at start, then every hour.
        let store = shares.clone();
        tokio::spawn(async move {
            let mut hourly = tokio::time::interval(std::time::Duration::from_secs(3600));
            loop {
                hourly.tick().await;
                let store = store.clone();
                let now = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_secs() as i64);
                match tokio::task::spawn_blocking(move || store.expire(now)).await {
                    Ok(Ok(gone)) if gone > 0 => tracing::info!(gone, "expired shares deleted"),
                    Ok(Ok(_)) => {}
                    Ok(Err(e)) => tracing::warn!(error = %e, "share expiry failed"),
                    Err(e) => tracing::warn!(error = %e, "share expiry task failed"),
                }
            }
        });
    }
    let listener = tokio::net::TcpListener::bind(config.addr)
        .await
        .with_context(|| format!("cannot listen on {}", config.addr))?;
    let local = listener.local_addr()?;
    // The e2e harness reads this line to find the port.
    println!("interdreamer listening on http://{local}/");
    tracing::info!(
        addr = %local,
        web_root = %config.web_root.display(),
        llm_planner = planner.llm_configured(),
        encoder = planner.encoder_loaded(),
        t2m = t2m.is_some(),
        "serving"
    );
    let limits = interdreamer_server::rate_limit::RateLimits::from_config(&config.rate_limits);
    let app = app_with_limits(
        AppState::with_all(config.web_root, planner, t2m, Some(shares)),
        limits,
    );
    let mut connections = config.connections.clone();
    let open_files = raise_open_file_limit();
    connections.max_connections =
        listen::cap_for_open_files(connections.max_connections, open_files);
    tracing::info!(
        max_connections = connections.max_connections,
        open_files,
        header_timeout_s = connections.header_timeout_s,
        "connection limits"
    );
    listen::serve(listener, app, &connections, listen::shutdown_signal()).await;
    tracing::info!("stopped");
    Ok(())
}

/// Raises the soft open-file limit to the hard one (every connection is a descriptor) and
/// returns the limit in force.
#[cfg(unix)]
fn raise_open_file_limit() -> u64 {
    use rustix::process::{Resource, Rlimit, getrlimit, setrlimit};
    let limit = getrlimit(Resource::Nofile);
    let current = limit.current.unwrap_or(u64::MAX);
    // An unlimited hard limit still meets the kernel's own cap; ask for a generous number.
    let wanted = limit.maximum.unwrap_or(1 << 20);
    if current < wanted {
        let raised = Rlimit {
            current: Some(wanted),
            maximum: limit.maximum,
        };
        match setrlimit(Resource::Nofile, raised) {
            Ok(()) => return wanted,
            Err(e) => tracing::warn!(error = %e, "cannot raise the open-file limit"),
        }
    }
    current
}

#[cfg(not(unix))]
fn raise_open_file_limit() -> u64 {
    u64::MAX
}

fn main() -> anyhow::Result<()> {
    // Portable world-model kernels, so that native sequences are bit-identical to the
    // browser's (see `interdreamer_core::nn::portable_cpu_isa`); a value set by the user wins.
    if std::env::var_os(interdreamer_core::nn::CPU_ISA_VAR).is_none()
        && let Some(spec) = interdreamer_core::nn::portable_cpu_isa()
    {
        // SAFETY: no other thread exists yet (the runtime starts below), so nothing reads the
        // environment concurrently.
        unsafe { std::env::set_var(interdreamer_core::nn::CPU_ISA_VAR, spec) };
    }
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?
        .block_on(run())
}

async fn run() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Serve(config) => serve(config).await,
        Command::Plan(args) => cli::plan(args).await,
        Command::Eval(EvalCommand::Planner(args)) => cli::eval_planner(args).await,
        Command::Eval(EvalCommand::Motion(args)) => cli::eval_motion(args),
        Command::Eval(EvalCommand::WorldModel(args)) => {
            let body = interdreamer_core::body::BodyModel::from_bytes(cli::DEFAULT_BODY)?;
            eval_world::eval_world_model(args, &body)
        }
        Command::Eval(EvalCommand::Interaction(args)) => {
            let body = interdreamer_core::body::BodyModel::from_bytes(cli::DEFAULT_BODY)?;
            generate::eval_interaction(args, &body)
        }
        Command::Eval(EvalCommand::Realism(args)) => {
            let body = interdreamer_core::body::BodyModel::from_bytes(cli::DEFAULT_BODY)?;
            realism::eval_realism(args, &body)
        }
        Command::Bench(BenchArgs {
            command: Some(BenchCommand::WorldStep(args)),
            ..
        }) => bench_world::world_step(args),
        Command::Bench(BenchArgs {
            command: Some(BenchCommand::Encoder(args)),
            ..
        }) => verbs::bench_encoder(args),
        Command::DistilVerbs(args) => verbs::distil(args),
        Command::DistilActivities(args) => activities::distil(args),
        Command::Bench(BenchArgs { command, generate }) => {
            let args = match command {
                Some(BenchCommand::Generate(args)) => args,
                _ => generate,
            };
            let body = interdreamer_core::body::BodyModel::from_bytes(cli::DEFAULT_BODY)?;
            generate::bench_generate(args, &body)
        }
        Command::Motion(args) => cli::motion(args),
        Command::Export(args) => {
            let body = interdreamer_core::body::BodyModel::from_bytes(cli::DEFAULT_BODY)?;
            export::run(args, &body)
        }
        Command::Generate(args) => {
            let body = interdreamer_core::body::BodyModel::from_bytes(cli::DEFAULT_BODY)?;
            generate::run(args, &body).await
        }
        Command::ImportBody { file, out, betas } => {
            if betas.is_empty() {
                import_body::run(&file, &out)?;
            } else {
                import_body::run_with_betas(&file, &out, &betas)?;
            }
            println!("wrote {}", out.display());
            Ok(())
        }
    }
}
