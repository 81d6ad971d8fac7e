//! `interdreamer export SEQ.json --out FILE.{glb,bvh,npz}`: a sequence as a GLB (the skinned,
//! animated human and the animated object), a BVH of the human, or an SMPL-style `.npz`
//! (`interdreamer_core::export`); the format follows the extension, or `--format`.

use std::path::PathBuf;

use anyhow::Context;
use interdreamer_core::body::BodyModel;
use interdreamer_core::export::{sequence_to_bvh, sequence_to_glb, sequence_to_npz};
use interdreamer_core::sequence::Sequence;

use crate::generate::ObjectCache;

/// Arguments of `interdreamer export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The sequence JSON (`interdreamer generate --out`, a share, the page's download).
    pub sequence: PathBuf,
    /// The file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// `glb`, `bvh` or `npz`; by default the extension of `--out`.
    #[arg(long)]
    pub format: Option<String>,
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
    let format = match &args.format {
        Some(f) => f.to_ascii_lowercase(),
        None => args
            .out
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or_default()
            .to_ascii_lowercase(),
    };
    let bytes = match format.as_str() {
        "glb" => {
            let mut objects = ObjectCache::new(&args.objects);
            let object = objects.get_opt(sequence.object.as_deref())?;
            sequence_to_glb(&sequence, body, object)?
        }
        "bvh" => sequence_to_bvh(&sequence, body)?.into_bytes(),
        "npz" => sequence_to_npz(&sequence)?,
        other => anyhow::bail!("unknown export format `{other}` (glb, bvh or npz)"),
    };
    std::fs::write(&args.out, &bytes)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!(
        "{}",
        serde_json::json!({
            "frames": sequence.frame_count(),
            "object": sequence.object,
            "format": format,
            "bytes": bytes.len(),
            "out": args.out.display().to_string(),
        })
    );
    Ok(())
}
