//! `cargo xtask`: the one place that knows how InterDreamer's pieces are assembled.
//!
//! - `cargo xtask serve [--addr A]`  build the web app and start the server (default 127.0.0.1:8080)
//! - `cargo xtask build-web`         build the wasm frontend into `dist/` (release, hashed, br + gzip)
//! - `cargo xtask test`              everything CI runs: fmt, clippy (native + wasm32), tests, wasm
//!   build and the browser end-to-end tests
//! - `cargo xtask e2e`               only the browser end-to-end tests (after `build-web`)
//! - `cargo xtask setup [--check]`   install (or only list) what the tests read from outside the
//!   repository: apt packages, rustup parts, the e2e node packages, the onnxruntime venv, data
//! - `cargo xtask assets body|objects|verbs|activities|all`  rebuild the committed processed assets from their
//!   registry packages (the anny wheel from PyPI, Debian's sweethome3d-furniture)

mod assets_body;
mod assets_objects;
mod assets_verbs;
mod setup;
mod tools;
mod web;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};

fn workspace_root() -> PathBuf {
    // xtask lives in <root>/xtask.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn usage() -> &'static str {
    "usage: cargo xtask <serve [--addr ADDR] | build-web | test | e2e | setup [--check] | assets body|objects|verbs|activities|all>"
}

fn main() -> anyhow::Result<()> {
    let root = workspace_root();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(command) = args.first() else {
        bail!("{}", usage());
    };
    let rest = &args[1..];
    match command.as_str() {
        "build-web" => {
            web::build_web(&root)?;
        }
        "serve" => serve(&root, rest)?,
        "test" => test(&root)?,
        "e2e" => e2e(&root)?,
        "setup" => match rest.first().map(String::as_str) {
            None => setup::ensure(&root)?,
            Some("--check") => setup::check(&root)?,
            Some(other) => bail!("unknown setup option `{other}`: cargo xtask setup [--check]"),
        },
        "assets" => match rest.first().map(String::as_str) {
            Some("body") => assets_body::run(&root)?,
            Some("objects") => assets_objects::run(&root)?,
            Some("verbs") => assets_verbs::run(&root, assets_verbs::Table::Verbs)?,
            Some("activities") => assets_verbs::run(&root, assets_verbs::Table::Activities)?,
            Some("all") => {
                assets_body::run(&root)?;
                assets_objects::run(&root)?;
                assets_verbs::run(&root, assets_verbs::Table::Verbs)?;
                assets_verbs::run(&root, assets_verbs::Table::Activities)?;
            }
            _ => bail!("usage: cargo xtask assets body|objects|verbs|activities|all"),
        },
        other => bail!("unknown command `{other}`\n{}", usage()),
    }
    Ok(())
}

fn serve(root: &Path, rest: &[String]) -> anyhow::Result<()> {
    let dist = web::build_web(root)?;
    let server = tools::build_server(root)?;
    let mut args = vec!["serve".to_string()];
    if !rest.iter().any(|a| a == "--addr") {
        args.extend(["--addr".into(), "127.0.0.1:8080".into()]);
    }
    args.extend(["--web-root".into(), dist.display().to_string()]);
    // The sentence encoder, when `cargo xtask setup` fetched it, reads unknown verbs live.
    let encoder = tools::encoder_dir(root);
    if !rest.iter().any(|a| a == "--encoder") && encoder.join("model.safetensors").is_file() {
        args.extend(["--encoder".into(), encoder.display().to_string()]);
    }
    args.extend(rest.iter().cloned());
    println!("starting the server; open the URL it prints");
    tools::run(
        std::process::Command::new(server)
            .args(&args)
            .current_dir(root),
    )
}

fn step(name: &str, f: impl FnOnce() -> anyhow::Result<()>) -> anyhow::Result<()> {
    println!("\n==> {name}");
    let start = Instant::now();
    f().with_context(|| format!("step failed: {name}"))?;
    println!("<== {name}: ok in {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}

fn test(root: &Path) -> anyhow::Result<()> {
    let start = Instant::now();
    step(
        "set-up: what the tests read from outside the repository",
        || setup::ensure(root),
    )?;
    step("cargo fmt --check", || {
        tools::cargo(root, &["fmt", "--all", "--", "--check"])
    })?;
    step("clippy (native)", || {
        tools::cargo(
            root,
            &[
                "clippy",
                "--workspace",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ],
        )
    })?;
    step("clippy (wasm32)", || {
        tools::ensure_wasm_target()?;
        tools::cargo(
            root,
            &[
                "clippy",
                "-p",
                "interdreamer-core",
                "-p",
                "interdreamer-web",
                "--target",
                "wasm32-unknown-unknown",
                "--lib",
                "--",
                "-D",
                "warnings",
            ],
        )
    })?;
    let python = tools::ensure_onnxruntime(root)?;
    step("workspace tests", || {
        tools::run(
            std::process::Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
                .args(["test", "--workspace"])
                .env("INTERDREAMER_PYTHON", &python)
                .current_dir(root),
        )
    })?;
    step("wasm build", || web::build_web(root).map(|_| ()))?;
    step("browser end-to-end tests", || e2e(root))?;
    println!(
        "\nall checks passed in {:.1} min",
        start.elapsed().as_secs_f64() / 60.0
    );
    Ok(())
}

fn e2e(root: &Path) -> anyhow::Result<()> {
    let dist = root.join("dist");
    if !dist.join("index.html").is_file() {
        bail!("no dist/index.html: run `cargo xtask build-web` first");
    }
    let chromium = tools::ensure_chromium()?;
    tools::ensure_node_modules(&root.join("tests/e2e"))?;
    let (server, train) = tools::build_suite_bins(root)?;
    let artifacts = root.join("target/e2e-artifacts");
    std::fs::create_dir_all(&artifacts)?;
    tools::run(
        std::process::Command::new("node")
            .args(["--test", "--test-concurrency=1", "tests/e2e/"])
            .env("INTERDREAMER_BIN", &server)
            .env("INTERDREAMER_TRAIN_BIN", &train)
            .env("INTERDREAMER_WEB_ROOT", &dist)
            .env("CHROMIUM_PATH", &chromium)
            .env("E2E_ARTIFACTS", &artifacts)
            .current_dir(root),
    )
}
