//! Export of a dataset sequence as the core's `Sequence` document (docs/sequence.md), so that it
//! can be shared (`POST /api/share`) and played in the web app at `/s/{id}`.

use interdreamer_core::body::{BodyModel, BodyPart};
use interdreamer_core::motion::{HumanMotion, MotionSource};
use interdreamer_core::plan::Plan;
use interdreamer_core::sequence::{FrameContacts, Generator, Sequence, SequenceError};

use crate::sequence::{HoiSequence, Source};

/// The named part whose masked vertex lies nearest (on the rest body) to one of `contact`'s.
fn nearest_named_part(body: &BodyModel, contact: &[u32]) -> Option<BodyPart> {
    let rest = body.contact.rest_positions();
    let masks = body.contact.coarse_masks();
    let mut best: Option<(f32, u16)> = None;
    for &v in contact {
        let Some(&p) = rest.get(v as usize) else {
            continue;
        };
        for (q, &mask) in rest.iter().zip(masks) {
            if mask == 0 {
                continue;
            }
            let d = p.distance_squared(*q);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, mask));
            }
        }
    }
    let (_, mask) = best?;
    BodyPart::ALL.into_iter().find(|p| mask & p.bit() != 0)
}

/// The dataset sequence as a `Sequence`: its poses, the simulated (or captured) object poses,
/// and its per-frame contact labels. A plan without first-contact parts (the generator's) gets
/// the parts of the first labelled contact; a sequence with no contact at all cannot be exported.
pub fn to_sequence(seq: &HoiSequence, body: &BodyModel) -> Result<Sequence, SequenceError> {
    let mut plan: Plan = serde_json::from_value(seq.info.plan.clone())
        .map_err(|e| SequenceError::Invalid(format!("the sequence's plan: {e}")))?;
    if plan.body_parts.is_empty() {
        if seq.human_contacts.iter().all(Vec::is_empty) {
            return Err(SequenceError::Invalid(
                "the sequence has no contact, so no first-contact body parts for its plan".into(),
            ));
        }
        // The first labelled contact that touches a named part: a body brushing the object on
        // the way in (a thigh, the belly) comes before the hands close on it.
        let masks = body.contact.coarse_masks();
        let parts_of = |contact: &[u32]| -> Vec<BodyPart> {
            BodyPart::ALL
                .into_iter()
                .filter(|p| {
                    contact
                        .iter()
                        .any(|&v| masks.get(v as usize).is_some_and(|m| m & p.bit() != 0))
                })
                .collect()
        };
        plan.body_parts = match seq
            .human_contacts
            .iter()
            .map(|c| parts_of(c))
            .find(|parts| !parts.is_empty())
        {
            Some(parts) => parts,
            // Only vertices outside the nine parts' masks touch it (the backs of the thighs of
            // someone sitting on a stool's edge): name the part nearest to those vertices on
            // the rest body.
            None => seq
                .human_contacts
                .iter()
                .find(|c| !c.is_empty())
                .and_then(|c| nearest_named_part(body, c))
                .map(|p| vec![p])
                .ok_or_else(|| {
                    SequenceError::Invalid(
                        "no contact of the sequence is near any of the nine named body parts"
                            .into(),
                    )
                })?,
        };
    }
    let body_id = body.name.as_str();
    let motion = HumanMotion {
        poses: seq.poses.clone(),
        steps: Vec::new(),
        contacts: Vec::new(),
        world_from_object_rest: seq.world_from_object.first().copied().unwrap_or_default(),
        intended_world_from_object: seq.world_from_object.clone(),
        source: MotionSource::Sequence,
    };
    let generator = Generator {
        name: "interdreamer-train".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        object_motion: match seq.info.source {
            Source::Simulated => "physics".into(),
            Source::Behave => "captured".into(),
        },
        initial_object_pose: None,
    };
    let mut out = Sequence::from_motion(
        &seq.info.prompt,
        seq.info.seed,
        &plan,
        &motion,
        body_id,
        generator,
    )?;
    out.object = Some(seq.info.category.clone());
    let n = out.frame_count();
    out.contacts = (0..n)
        .map(|f| {
            let sorted = |v: Option<&Vec<u32>>| {
                let mut v = v.cloned().unwrap_or_default();
                v.sort_unstable();
                v.dedup();
                v
            };
            FrameContacts {
                human_vertices: sorted(seq.human_contacts.get(f)),
                object_points: sorted(seq.object_contacts.get(f)),
            }
        })
        .collect();
    out.validate()?;
    Ok(out)
}
