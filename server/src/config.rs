//! Server configuration, from command-line flags and `INTERDREAMER_*` environment variables.

use std::net::SocketAddr;
use std::path::PathBuf;

/// Settings for `interdreamer serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct ServeConfig {
    /// Address to listen on. Port 0 picks a free port (the bound address is printed).
    #[arg(long, env = "INTERDREAMER_ADDR", default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Folder with the built web app (index.html, pkg/, assets/), as written by `cargo xtask build-web`.
    #[arg(long, env = "INTERDREAMER_WEB_ROOT", default_value = "dist")]
    pub web_root: PathBuf,
    /// Log format: `text` for people, `json` for machines.
    #[arg(long, env = "INTERDREAMER_LOG_FORMAT", default_value = "text")]
    pub log_format: LogFormat,
    /// The share store: an SQLite file (`sqlite://PATH` or a path), created on first run.
    #[arg(
        long,
        env = "INTERDREAMER_DATABASE_URL",
        default_value = "sqlite://data/shares.db"
    )]
    pub database_url: String,
    /// The sentence encoder's folder (all-MiniLM-L6-v2: `model.safetensors`, `tokenizer.json`;
    /// `cargo xtask setup` unpacks it into `<target>/encoder/`). Unset: verbs the lexicon lacks
    /// are read through the distilled table, as in the page.
    #[arg(long, env = "INTERDREAMER_ENCODER_DIR")]
    pub encoder: Option<PathBuf>,
    #[command(flatten)]
    pub llm: crate::planning::LlmConfig,
    #[command(flatten)]
    pub t2m: crate::t2m::T2mConfig,
    #[command(flatten)]
    pub rate_limits: crate::rate_limit::RateLimitConfig,
    #[command(flatten)]
    pub connections: crate::listen::ConnectionConfig,
    #[command(flatten)]
    pub share_policy: crate::share::SharePolicy,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    Text,
    Json,
}
