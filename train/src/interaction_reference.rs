//! `interdreamer-train interaction-reference`: the physics-simulated reference of CMD for a
//! prompt list. For each prompt, the motion that `interdreamer generate` makes (built-in planner,
//! the same seed, the same retrieval of the object's pose at first contact) is simulated with
//! rapier3d, and the per-part contact fractions of the result are written as one
//! [`ContactReference`] JSON line. `interdreamer eval interaction` compares each generated
//! sequence with its reference.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use interdreamer_core::metrics::interaction::{ContactReference, part_contact_fractions};
use interdreamer_core::object::ObjectModel;
use interdreamer_core::pipeline::{
    initial_object_pose_label, retrieve_initial_pose, synthesize_motion,
};
use interdreamer_core::plan::plan_builtin;
use interdreamer_core::retrieval::ContactMapDb;

use crate::sim::{BodyColliders, ObjectPhysics, SimConfig, simulate};

/// The references of `prompts` at `seed`, with the contact maps `maps` (as the generation uses
/// them) and the body and objects of `assets`.
pub fn build(
    prompts: &[String],
    seed: u64,
    assets: &Path,
    maps: Option<&ContactMapDb>,
) -> anyhow::Result<Vec<ContactReference>> {
    let body = crate::assets::load_body(assets)?;
    let colliders = BodyColliders::new(&body)?;
    let mut objects: BTreeMap<String, (ObjectModel, ObjectPhysics)> = BTreeMap::new();
    let mut out = Vec::with_capacity(prompts.len());
    for text in prompts {
        let plan = plan_builtin(text).with_context(|| format!("planning `{text}`"))?;
        let Some(object) = plan.object.clone() else {
            anyhow::bail!("`{text}` touches no object: it has no contact reference");
        };
        if !objects.contains_key(&object) {
            let model = crate::assets::load_object(&assets.join("objects"), &object)?;
            let physics = ObjectPhysics::new(&model)?;
            objects.insert(object.clone(), (model, physics));
        }
        let Some((model, physics)) = objects.get(&object) else {
            continue;
        };
        let motion = synthesize_motion(&plan, &body, Some(model), seed)?;
        let prepared = retrieve_initial_pose(&body, model, maps, motion, seed)?;
        let sim = simulate(
            &body,
            &colliders,
            model,
            physics,
            &prepared.motion,
            &SimConfig::default(),
        )
        .with_context(|| format!("simulating `{text}`"))?;
        let fractions =
            part_contact_fractions(&body, model, &prepared.motion.poses, &sim.world_from_object)?;
        out.push(ContactReference {
            text: text.clone(),
            seed,
            object,
            motion_fingerprint: prepared.synthesis_fingerprint.clone(),
            initial_object_pose: initial_object_pose_label(prepared.retrieval.as_ref()),
            frames: prepared.motion.frame_count(),
            part_contact: fractions.to_vec(),
        });
    }
    Ok(out)
}
