//! The action table: one module per action family, each holding what the planner needs to
//! recognise its steps (verb lemmas and the script it writes for an event), how the motion
//! synthesiser performs them, and how the metrics check them. Adding an action means a variant of
//! [`crate::plan::Action`], its arms in one family module, and its name in that family's entry.

// Left and right (hands, feet) index parallel arrays, as in `motion`.
#![allow(clippy::needless_range_loop)]

use crate::metrics::outcomes::OutcomeFrames;
use crate::metrics::steps::StepFrames;
use crate::motion::synth::Builder;
use crate::plan::Action;
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::script::{Said, ScriptBuilder};

pub(crate) mod body;
pub(crate) mod gesture;
pub(crate) mod hold;
pub(crate) mod obstacle;
pub(crate) mod posture;
pub(crate) mod push;
pub(crate) mod seat;
pub(crate) mod strike;
pub(crate) mod wear;

/// What a step asked of the object, what it did, and whether that is enough.
pub(crate) type OutcomeText = (String, String, bool);

/// One action family: its steps, its verbs, and the functions that plan, synthesise and check them.
pub(crate) struct Family {
    /// The step types ([`Action::kind`]) the family synthesises and checks.
    pub kinds: &'static [&'static str],
    /// The planner's event kinds the family writes steps for.
    pub plans: &'static [K],
    /// Verb lemmas and what they mean.
    pub verbs: &'static [(&'static str, V)],
    /// Appends the steps for one event to the planner's script.
    pub script: fn(&mut ScriptBuilder, &Said),
    /// Appends the frames of one step to the motion.
    pub synthesize: fn(&mut Builder, &Action),
    /// Did the motion do what the step says? `None` for steps of other families.
    pub check: fn(&StepFrames, &Action) -> Option<(bool, String)>,
    /// What the step did to the object in the result (expected, measured, ok), for steps that act
    /// on it.
    pub outcome: fn(&OutcomeFrames, &Action) -> Option<OutcomeText>,
}

/// Every action family.
pub(crate) const FAMILIES: &[Family] = &[
    posture::FAMILY,
    hold::FAMILY,
    seat::FAMILY,
    push::FAMILY,
    strike::FAMILY,
    obstacle::FAMILY,
    wear::FAMILY,
    gesture::FAMILY,
    body::FAMILY,
];

/// The family of a step.
pub(crate) fn family_of(action: &Action) -> Option<&'static Family> {
    let kind = action.kind();
    FAMILIES.iter().find(|f| f.kinds.contains(&kind))
}

/// The family that writes the steps of a planner event kind. Kinds are matched by variant, so a
/// family that lists `K::Body(_)` with any movement plans every movement.
pub(crate) fn family_planning(k: K) -> Option<&'static Family> {
    FAMILIES.iter().find(|f| plans(f, k))
}

/// Whether `family` writes the steps of kind `k` (by variant, whatever its payload).
fn plans(family: &Family, k: K) -> bool {
    family
        .plans
        .iter()
        .any(|p| core::mem::discriminant(p) == core::mem::discriminant(&k))
}

/// Every verb lemma of every family, with its meaning.
pub(crate) fn verbs() -> impl Iterator<Item = (&'static str, V)> {
    FAMILIES.iter().flat_map(|f| f.verbs.iter().copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every step type the LLM is told about: each `"type":"…"` of its schema, and the kinds it
    /// names in prose (`also "pull" and "drag"`).
    fn schema_kinds() -> Vec<String> {
        let schema = crate::plan::llm::ACTION_SCHEMA;
        let mut kinds: Vec<String> = schema
            .split("\"type\":\"")
            .skip(1)
            .chain(schema.split("also \"").skip(1))
            .chain(schema.split("\" and \"").skip(1))
            .filter_map(|rest| rest.split('"').next())
            .map(str::to_string)
            .collect();
        kinds.sort();
        kinds.dedup();
        kinds
    }

    #[test]
    fn every_step_type_belongs_to_exactly_one_family() {
        let kinds = schema_kinds();
        assert!(kinds.len() >= 30, "schema lists {kinds:?}");
        for kind in &kinds {
            let owners: Vec<usize> = (0..FAMILIES.len())
                .filter(|&i| FAMILIES[i].kinds.contains(&kind.as_str()))
                .collect();
            assert_eq!(owners.len(), 1, "{kind} is in families {owners:?}");
        }
        let listed: usize = FAMILIES.iter().map(|f| f.kinds.len()).sum();
        assert_eq!(
            listed,
            kinds.len(),
            "a family lists a step type the schema lacks"
        );
    }

    #[test]
    fn every_verb_and_event_kind_has_one_meaning() {
        let mut lemmas: Vec<(&str, V)> = verbs().collect();
        lemmas.sort_by_key(|(w, _)| *w);
        for pair in lemmas.windows(2) {
            if pair[0].0 == pair[1].0 {
                assert_eq!(pair[0].1, pair[1].1, "{} has two meanings", pair[0].0);
            }
        }
        for f in FAMILIES {
            for k in f.plans {
                let owners = FAMILIES.iter().filter(|g| plans(g, *k)).count();
                assert_eq!(owners, 1, "{k:?} is planned by {owners} families");
            }
        }
    }
}
