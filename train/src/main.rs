//! `interdreamer-train`: generate simulated human-object interaction data, load BEHAVE, view.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};
use interdreamer_train::generate::{GenConfig, generate};
use interdreamer_train::sequence::HoiSequence;
use interdreamer_train::sim::SimConfig;

#[derive(Parser)]
#[command(name = "interdreamer-train", about = "InterDreamer training data")]
struct Cli {
    /// Asset folder (body.bin, objects/); defaults to this checkout's static/assets.
    #[arg(long, global = true)]
    assets: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate a simulated dataset.
    Gen {
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 100)]
        sequences: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Longest sequence kept, frames.
        #[arg(long, default_value_t = 300)]
        max_frames: usize,
    },
    /// Convert one BEHAVE sequence folder (behave-30fps-params-v1) into the dataset format.
    Behave {
        /// The BEHAVE sequence folder.
        input: PathBuf,
        /// Output sequence folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write a sequence folder as a `Sequence` JSON document (docs/sequence.md); share it with
    /// `curl -d @FILE http://127.0.0.1:8080/api/share` and open the returned `/s/{id}` link.
    Export {
        /// The sequence folder.
        dir: PathBuf,
        /// The JSON file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Print a per-frame summary of a sequence folder.
    View {
        /// The sequence folder.
        dir: PathBuf,
        /// Print every n-th frame.
        #[arg(long, default_value_t = 10)]
        every: usize,
    },
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let assets = cli
        .assets
        .unwrap_or_else(interdreamer_train::assets::default_assets_dir);
    match cli.command {
        Command::Gen {
            out,
            sequences,
            seed,
            threads,
            max_frames,
        } => {
            let cfg = GenConfig {
                out,
                sequences,
                seed,
                threads,
                max_frames,
                sim: SimConfig::default(),
            };
            generate(&assets, &cfg)?;
        }
        Command::Behave { input, out } => {
            let seq = interdreamer_train::behave::load_sequence(&input)
                .with_context(|| format!("loading {}", input.display()))?;
            seq.write_dir(&out)?;
            eprintln!(
                "behave: wrote {} frames to {}",
                seq.info.frames,
                out.display()
            );
        }
        Command::Export { dir, out } => {
            let seq = HoiSequence::read_dir(&dir)?;
            let body = interdreamer_train::assets::load_body(&assets)?;
            let doc = interdreamer_train::export::to_sequence(&seq, &body)
                .with_context(|| format!("exporting {}", dir.display()))?;
            std::fs::write(&out, doc.to_json())
                .with_context(|| format!("cannot write {}", out.display()))?;
            eprintln!(
                "export: wrote {} frames to {}",
                doc.frame_count(),
                out.display()
            );
        }
        Command::View { dir, every } => {
            let seq = HoiSequence::read_dir(&dir)?;
            print!("{}", interdreamer_train::view::summary(&seq, every.max(1)));
        }
    }
    Ok(())
}
