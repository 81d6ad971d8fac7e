//! The committed world-model evaluation set: `interdreamer-train eval-subset --data DIR --out DIR`
//! picks a small, balanced part of a dataset's test split (`static/assets/eval/world/`).
//!
//! Half of the picks come from the categories never trained on (`holdout: "category"`) and half
//! from seen categories (`combo` or `seed`). Within each half the picks go round-robin over the
//! actions (in name order), taking each action's sequences in id order, so the set covers every
//! action family and is a pure function of the dataset.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;

use crate::sequence::{HoiSequence, SequenceDir, sequence_dirs};

/// One test sequence, as far as the selection needs it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Candidate {
    /// Sequence id (its folder name).
    pub id: String,
    /// Action family.
    pub action: String,
    /// Whether its category is one never trained on.
    pub unseen: bool,
}

/// Picks up to `per_group` unseen and `per_group` seen candidates, round-robin over actions.
/// Returns the ids, unseen picks first, each group in pick order.
pub fn pick(candidates: &[Candidate], per_group: usize) -> Vec<String> {
    let mut out = Vec::with_capacity(2 * per_group);
    for unseen in [true, false] {
        let mut by_action: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
        let mut group: Vec<&Candidate> = candidates.iter().filter(|c| c.unseen == unseen).collect();
        group.sort_by(|a, b| a.id.cmp(&b.id));
        for c in group {
            by_action.entry(&c.action).or_default().push(&c.id);
        }
        let mut taken = 0;
        let mut round = 0;
        while taken < per_group {
            let mut any = false;
            for ids in by_action.values() {
                if taken == per_group {
                    break;
                }
                if let Some(id) = ids.get(round) {
                    out.push((*id).to_string());
                    taken += 1;
                    any = true;
                }
            }
            if !any {
                break;
            }
            round += 1;
        }
    }
    out
}

/// Copies the picked test sequences of `data` into `out` (which must not hold sequences yet).
/// Returns how many were copied.
pub fn write_subset(data: &Path, out: &Path, per_group: usize) -> anyhow::Result<usize> {
    let mut candidates = Vec::new();
    let mut sequences = BTreeMap::new();
    for dir in sequence_dirs(data, "test")? {
        let seq =
            HoiSequence::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))?;
        let id = dir
            .file_name()
            .and_then(|n| n.to_str())
            .with_context(|| format!("{} has no usable name", dir.display()))?
            .to_string();
        candidates.push(Candidate {
            id: id.clone(),
            action: seq.info.action.clone(),
            unseen: seq.info.holdout == "category",
        });
        sequences.insert(id, seq);
    }
    if !sequence_dirs(out, "test").unwrap_or_default().is_empty() {
        anyhow::bail!("{} already holds test sequences", out.display());
    }
    let picked = pick(&candidates, per_group);
    for id in &picked {
        if let Some(seq) = sequences.get(id) {
            seq.write_dir(&out.join(id))?;
        }
    }
    Ok(picked.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(id: &str, action: &str, unseen: bool) -> Candidate {
        Candidate {
            id: id.into(),
            action: action.into(),
            unseen,
        }
    }

    #[test]
    fn picks_round_robin_over_actions_per_group() {
        let all = vec![
            c("05", "kick", true),
            c("01", "carry", true),
            c("02", "carry", true),
            c("03", "carry", true),
            c("04", "lift", false),
            c("06", "lift", false),
            c("07", "sit", false),
        ];
        // Unseen: carry, kick, then carry again; seen: lift, sit, lift.
        assert_eq!(pick(&all, 3), ["01", "05", "02", "04", "07", "06"]);
        // A group with too few sequences gives what it has.
        assert_eq!(pick(&all, 5), ["01", "05", "02", "03", "04", "07", "06"]);
        assert!(pick(&[], 4).is_empty());
    }
}
