//! `interdreamer import-body FILE`: converts a user's SMPL/SMPL-H `.npz` into a body asset
//! (the format of `static/assets/body.bin`, see `interdreamer_core::body::asset`).

use std::path::Path;

use anyhow::{Context, Result};
use interdreamer_core::body::{BodyModel, SmplGender, SmplOptions};

/// Reads `input` (an SMPL/SMPL-H `.npz`, mean shape) and writes the body asset to `output`.
/// The gender label is taken from the file name (`male`, `female`, else neutral).
pub fn run(input: &Path, output: &Path) -> Result<()> {
    run_with_betas(input, output, &[])
}

/// As [`run`], with shape coefficients `betas`.
pub fn run_with_betas(input: &Path, output: &Path, betas: &[f32]) -> Result<()> {
    let bytes = std::fs::read(input).with_context(|| format!("reading {}", input.display()))?;
    let name = input
        .file_name()
        .map(|n| n.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let gender = if name.contains("female") {
        SmplGender::Female
    } else if name.contains("male") {
        SmplGender::Male
    } else {
        SmplGender::Neutral
    };
    let options = SmplOptions {
        betas: betas.to_vec(),
        gender,
    };
    let model = BodyModel::from_smpl_npz(&bytes, &options)
        .with_context(|| format!("loading {}", input.display()))?;
    let asset = model.to_bytes().context("encoding the body asset")?;
    std::fs::write(output, &asset).with_context(|| format!("writing {}", output.display()))?;
    println!(
        "{}: {} vertices, {} triangles -> {} ({} bytes)",
        model.name,
        model.render.vertex_count(),
        model.render.indices().len() / 3,
        output.display(),
        asset.len()
    );
    Ok(())
}
