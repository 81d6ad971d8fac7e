//! `interdreamer export SEQ.json --out FILE.glb`: a sequence as a GLB (the skinned, animated
//! human and the animated object; `interdreamer_core::export::glb`).

use std::path::PathBuf;

use anyhow::Context;
use interdreamer_core::body::BodyModel;
use interdreamer_core::export::sequence_to_glb;
use interdreamer_core::sequence::Sequence;

use crate::generate::ObjectCache;

/// Arguments of `interdreamer export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The sequence JSON (`interdreamer generate --out`, a share, the page's download).
    pub sequence: PathBuf,
    /// The GLB to write.
    #[arg(long)]
    pub out: PathBuf,
    /// The folder of the object assets (`<id>.idob`).
    #[arg(long, default_value = "static/assets/objects")]
    pub objects: PathBuf,
}

/// Runs `interdreamer export`; prints one JSON line (frames, bytes).
pub fn run(args: ExportArgs, body: &BodyModel) -> anyhow::Result<()> {
    let json = std::fs::read_to_string(&args.sequence)
        .with_context(|| format!("cannot read {}", args.sequence.display()))?;
    let sequence = Sequence::from_json(&json)
        .with_context(|| format!("{} is not a valid sequence", args.sequence.display()))?;
    let mut objects = ObjectCache::new(&args.objects);
    let object = objects.get(&sequence.object)?;
    let glb = sequence_to_glb(&sequence, body, object)?;
    std::fs::write(&args.out, &glb)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!(
        "{}",
        serde_json::json!({
            "frames": sequence.frame_count(),
            "object": sequence.object,
            "bytes": glb.len(),
            "out": args.out.display().to_string(),
        })
    );
    Ok(())
}
