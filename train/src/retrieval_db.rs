//! `interdreamer-train retrieval-db`: the contact-map database of the interaction retrieval
//! ([`interdreamer_core::retrieval::db`]) from a dataset's sequences.
//!
//! For each sequence of the chosen split that touches its object:
//! - the record's frame is where the contact is established: the frame with the most labelled
//!   body vertices among the first [`SETTLE_FRAMES`] frames of contact;
//! - each labelled body vertex there is paired with the object's nearest surface sample;
//! - at most [`MAX_PAIRS`] pairs are kept, spread over the object by farthest-point sampling;
//! - its key is the coarse parts with at least [`MIN_PART_VERTICES`] of those vertices.
//!
//! At most `per_key` records are kept per (category, parts), in sequence order, so the output is
//! the same for the same data.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use glam::Vec3;
use interdreamer_core::body::{BodyModel, BodyPart};
use interdreamer_core::object::{CATEGORIES, ObjectModel};
use interdreamer_core::retrieval::db::{
    CategoryMaps, ContactMap, ContactMapDb, ContactPair, MAX_PAIRS,
};

use crate::sequence::{HoiSequence, SequenceDir};

/// Frames after the first contact searched for the fullest contact.
pub const SETTLE_FRAMES: usize = 6;
/// Fewest contact vertices of a part for it to be in a record's key.
pub const MIN_PART_VERTICES: usize = 3;

/// What [`build`] did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BuildStats {
    pub sequences: usize,
    /// Sequences with no contact, or none on a coarse part.
    pub skipped: usize,
    /// Records dropped because their key already had `per_key`.
    pub over_cap: usize,
    pub records: usize,
}

/// The record of one sequence, `None` if nothing touches its object on a coarse part.
pub fn record_of(
    seq: &HoiSequence,
    source: u32,
    body: &BodyModel,
    object: &ObjectModel,
) -> Option<ContactMap> {
    let first = seq.human_contacts.iter().position(|c| !c.is_empty())?;
    let last = (first + SETTLE_FRAMES).min(seq.human_contacts.len());
    let mut frame = first;
    for f in first..last {
        if seq.human_contacts[f].len() > seq.human_contacts[frame].len() {
            frame = f;
        }
    }
    let pose = seq.poses.get(frame)?;
    let world_from_object = seq.world_from_object.get(frame)?;
    let object_from_world = world_from_object.inverse();
    let joints = body.forward_kinematics(pose);
    let masks = body.contact.coarse_masks();
    let mut parts = 0u16;
    for part in BodyPart::ALL {
        let n = seq.human_contacts[frame]
            .iter()
            .filter(|&&v| masks.get(v as usize).is_some_and(|m| m & part.bit() != 0))
            .count();
        if n >= MIN_PART_VERTICES {
            parts |= part.bit();
        }
    }
    if parts == 0 {
        return None;
    }
    // (vertex, sample, point in object) for every labelled vertex.
    let mut all: Vec<(u16, u16, Vec3)> = Vec::new();
    for &v in &seq.human_contacts[frame] {
        let Some(p) = body.contact.skin_vertex(&joints, v as usize) else {
            continue;
        };
        let q = object_from_world.transform_point(p);
        let nearest = object.surface_samples.iter().enumerate().min_by(|a, b| {
            a.1.point
                .distance_squared(q)
                .total_cmp(&b.1.point.distance_squared(q))
        });
        if let (Some((sample, s)), Ok(vertex)) = (nearest, u16::try_from(v))
            && let Ok(sample) = u16::try_from(sample)
        {
            all.push((vertex, sample, s.point));
        }
    }
    if all.is_empty() {
        return None;
    }
    // Farthest-point sampling over the object points, from the first pair.
    let mut chosen = vec![0usize];
    let mut gap: Vec<f32> = all.iter().map(|a| a.2.distance_squared(all[0].2)).collect();
    while chosen.len() < MAX_PAIRS.min(all.len()) {
        let Some((next, _)) = gap
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
        else {
            break;
        };
        chosen.push(next);
        for (g, a) in gap.iter_mut().zip(&all) {
            *g = g.min(a.2.distance_squared(all[next].2));
        }
    }
    chosen.sort_unstable();
    let bb = object.mesh.aabb();
    let quantiser = CategoryMaps {
        category: String::new(),
        class: object.class,
        aabb_min: bb.min,
        aabb_size: bb.size(),
        records: Vec::new(),
    };
    Some(ContactMap {
        parts,
        source,
        frame: u16::try_from(frame).unwrap_or(u16::MAX),
        pairs: chosen
            .into_iter()
            .map(|i| ContactPair {
                human_vertex: all[i].0,
                object_sample: all[i].1,
                position: quantiser.quantise(all[i].2),
            })
            .collect(),
    })
}

/// Builds the database from the sequences of `split` (`train`, `val`, `test`, or `all`) in
/// dataset folder `data`, with the body and objects of `assets`.
pub fn build(
    data: &Path,
    assets: &Path,
    split: &str,
    per_key: usize,
) -> anyhow::Result<(ContactMapDb, BuildStats)> {
    let body = crate::assets::load_body(assets)?;
    let dirs = if split == "all" {
        let mut all = Vec::new();
        for s in ["train", "val", "test"] {
            all.extend(crate::sequence::sequence_dirs(data, s)?);
        }
        all.sort();
        all
    } else {
        crate::sequence::sequence_dirs(data, split)?
    };
    let mut objects: BTreeMap<String, ObjectModel> = BTreeMap::new();
    let mut by_category: BTreeMap<String, Vec<ContactMap>> = BTreeMap::new();
    let mut stats = BuildStats::default();
    for (n, dir) in dirs.iter().enumerate() {
        let seq = HoiSequence::read_dir(dir)?;
        stats.sequences += 1;
        let category = seq.info.category.clone();
        if !objects.contains_key(&category) {
            let object = crate::assets::load_object(&assets.join("objects"), &category)
                .with_context(|| format!("object of {}", dir.display()))?;
            objects.insert(category.clone(), object);
        }
        let Some(object) = objects.get(&category) else {
            continue;
        };
        let source = seq
            .info
            .id
            .parse::<u32>()
            .unwrap_or_else(|_| u32::try_from(n).unwrap_or(u32::MAX));
        let Some(record) = record_of(&seq, source, &body, object) else {
            stats.skipped += 1;
            continue;
        };
        let records = by_category.entry(category).or_default();
        if records.iter().filter(|r| r.parts == record.parts).count() >= per_key {
            stats.over_cap += 1;
            continue;
        }
        records.push(record);
        stats.records += 1;
    }
    // Catalogue order, then any other category (a BEHAVE conversion's own names).
    let mut categories = Vec::new();
    let order: Vec<String> = CATEGORIES
        .iter()
        .map(|c| c.id.to_string())
        .chain(by_category.keys().cloned())
        .collect();
    for id in order {
        let Some(records) = by_category.remove(&id) else {
            continue;
        };
        let Some(object) = objects.get(&id) else {
            continue;
        };
        let bb = object.mesh.aabb();
        categories.push(CategoryMaps {
            category: id,
            class: object.class,
            aabb_min: bb.min,
            aabb_size: bb.size(),
            records,
        });
    }
    let db = ContactMapDb {
        body_vertices: u32::try_from(body.contact.vertex_count())
            .context("body contact mesh too large")?,
        categories,
    };
    Ok((db, stats))
}
