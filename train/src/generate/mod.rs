//! The dataset generator: `interdreamer-train gen --out DIR --sequences N --seed S`.
//!
//! Sequence `i` draws everything from `Rng::new(seed).fork("seq/<i>")`: its (category, action)
//! combination, the prompt's parameters and the synthesiser's seed. So the output does not depend
//! on the number of threads or on the order in which workers finish. Workers take the next index
//! from a shared counter (`std::thread::scope`); the statistics are folded in index order.
//!
//! Split ([`split_of`]): every sequence of the [`UNSEEN_CATEGORIES`] is `test` (holdout
//! `category`); one in twelve of the other (category × action) combinations, by a hash of their
//! ids, is `test` whole (`combo`); the rest go 85/10/5 to train/val/test by a hash of the seed and
//! index (holdout `none` for train, `seed` for val and test). `info.json` records the split and
//! the holdout reason.

pub mod grammar;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::Context;
use glam::Vec3;
use interdreamer_core::body::BodyModel;
use interdreamer_core::contact::{CONTACT_RADIUS_M, ContactLabeller};
use interdreamer_core::motion::{MotionSource, ObjectSpec, Rig, synthesize};
use interdreamer_core::object::{CATEGORIES, ObjectClass, ObjectModel};
use interdreamer_core::plan::Plan;
use interdreamer_core::rng::Rng;
use serde::Serialize;

use crate::sequence::{FORMAT, HoiSequence, SequenceDir, SequenceInfo, Source};
use crate::sim::{BodyColliders, ObjectPhysics, SimConfig, simulate};
use grammar::{ActionKind, combos, make};

/// Generator settings.
#[derive(Debug, Clone)]
pub struct GenConfig {
    /// Output folder.
    pub out: PathBuf,
    /// Number of sequences.
    pub sequences: usize,
    /// Base seed.
    pub seed: u64,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Longest sequence kept, frames (longer motions are cut).
    pub max_frames: usize,
    /// Simulation settings.
    pub sim: SimConfig,
}

/// What one generated sequence contributes to the statistics.
#[derive(Debug, Clone, Serialize)]
struct SeqStats {
    id: String,
    category: String,
    action: String,
    split: String,
    holdout: String,
    frames: usize,
    /// Its fields, in this order (`object_tilt_deg` null for objects that roll).
    #[serde(flatten)]
    outcome: Outcome,
    /// [`PlanCheck::id`] of [`plan_check`].
    plan_check: &'static str,
}

/// Whether the simulated sequence did what its plan says, as far as counts can tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanCheck {
    /// It did, or the plan makes no claim the counts can check (sitting).
    Met,
    /// The plan holds the object (carry, lift, put down, throw, hand over, rotate, pull), but
    /// no grip was made: the hand never came within the grasp distance.
    NoGrasp,
    /// The plan pushes or kicks the object, but it moved less than [`MIN_PUSHED_TRAVEL_M`].
    NotMoved,
    /// The plan pushes the object and it moved, but the human touched it in fewer than
    /// [`MIN_PUSH_CONTACT_FRAMES`] frames: it was knocked away, not pushed.
    Knocked,
    /// The plan pushes or pulls an object that does not roll, and it ended tilted by more than
    /// [`MAX_PUSHED_TILT_DEG`]: it was tipped over, not slid. (A pull is checked after its grip:
    /// a pulled box that tipped over as it was let go passed as `met`.)
    Toppled,
    /// The plan says "without touching it", but some frame carries contact labels.
    Touched,
    /// The plan says "without touching it", and nothing touched the object, but it travelled
    /// [`MIN_PUSHED_TRAVEL_M`] or more, or ended tilted by more than [`MAX_PUSHED_TILT_DEG`]: it
    /// moved or fell over on its own. (Until the suitcase and the floor lamp carried their mass
    /// low, 17 of the 20 walks past the suitcase and 11 of the 28 past the lamp left it lying on
    /// its side, and passed as `met`.)
    Disturbed,
    /// The plan throws the object, but it ended less than [`MIN_THROWN_DISTANCE_M`] from the
    /// thrower: it was dropped, not thrown.
    Dropped,
}

impl PlanCheck {
    /// Its id in `index.jsonl` and `stats.json`.
    pub fn id(self) -> &'static str {
        match self {
            PlanCheck::Met => "met",
            PlanCheck::NoGrasp => "no_grasp",
            PlanCheck::NotMoved => "not_moved",
            PlanCheck::Knocked => "knocked",
            PlanCheck::Toppled => "toppled",
            PlanCheck::Touched => "touched",
            PlanCheck::Disturbed => "disturbed",
            PlanCheck::Dropped => "dropped",
        }
    }
}

/// A pushed or kicked object that travels less than this (start to end, metres) was not moved.
pub const MIN_PUSHED_TRAVEL_M: f32 = 0.1;

/// A pushed object touched in fewer frames than this (half a second) was knocked, not pushed.
pub const MIN_PUSH_CONTACT_FRAMES: usize = 15;

/// A pushed or pulled object (one that does not roll) whose up axis ends further than this from
/// the vertical (degrees) was tipped over.
pub const MAX_PUSHED_TILT_DEG: f32 = 30.0;

/// A thrown object that ends nearer the thrower's pelvis than this (horizontally, metres) was
/// dropped: the shortest planned throw is 1 m.
pub const MIN_THROWN_DISTANCE_M: f32 = 0.8;

/// What the simulation of one sequence did, as far as [`plan_check`] reads it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outcome {
    /// Grips made.
    pub grasps: usize,
    /// The object's travel, first frame to last, metres.
    pub object_travel_m: f32,
    /// Frames with contact labels.
    pub contact_frames: usize,
    /// Angle between the object's up axis at the last frame and the vertical, degrees (it starts
    /// upright); `None` for objects that roll (balls), whose orientation says nothing.
    pub object_tilt_deg: Option<f32>,
    /// Horizontal distance from the pelvis to the object at the last frame, metres.
    pub object_from_pelvis_m: f32,
}

/// The check of one sequence of family `kind` from what its simulation did.
pub fn plan_check(kind: ActionKind, o: &Outcome) -> PlanCheck {
    match kind {
        ActionKind::Carry
        | ActionKind::Lift
        | ActionKind::PutDown
        | ActionKind::Throw
        | ActionKind::HandOver
        | ActionKind::Rotate
        | ActionKind::Pull
            if o.grasps == 0 =>
        {
            PlanCheck::NoGrasp
        }
        ActionKind::Push | ActionKind::Kick
            if o.object_travel_m.is_nan() || o.object_travel_m < MIN_PUSHED_TRAVEL_M =>
        {
            PlanCheck::NotMoved
        }
        ActionKind::Push if o.contact_frames < MIN_PUSH_CONTACT_FRAMES => PlanCheck::Knocked,
        ActionKind::Push | ActionKind::Pull
            if o.object_tilt_deg
                .is_some_and(|t| t.is_nan() || t > MAX_PUSHED_TILT_DEG) =>
        {
            PlanCheck::Toppled
        }
        ActionKind::NoContact if o.contact_frames > 0 => PlanCheck::Touched,
        ActionKind::NoContact
            if o.object_travel_m.is_nan()
                || o.object_travel_m >= MIN_PUSHED_TRAVEL_M
                || o.object_tilt_deg
                    .is_some_and(|t| t.is_nan() || t > MAX_PUSHED_TILT_DEG) =>
        {
            PlanCheck::Disturbed
        }
        ActionKind::Throw
            if o.object_from_pelvis_m.is_nan()
                || o.object_from_pelvis_m < MIN_THROWN_DISTANCE_M =>
        {
            PlanCheck::Dropped
        }
        _ => PlanCheck::Met,
    }
}

#[derive(Debug, Default, Clone, Serialize)]
struct Group {
    sequences: usize,
    frames: usize,
    grasps: usize,
    contact_frames: usize,
    mean_object_travel_m: f32,
    /// Sequences per [`PlanCheck::id`] (only the outcomes seen).
    plan_check: BTreeMap<&'static str, usize>,
}

impl Group {
    fn add(&mut self, s: &SeqStats) {
        let n = self.sequences as f32;
        let o = &s.outcome;
        self.mean_object_travel_m = (self.mean_object_travel_m * n + o.object_travel_m) / (n + 1.0);
        self.sequences += 1;
        self.frames += s.frames;
        self.grasps += o.grasps;
        self.contact_frames += o.contact_frames;
        *self.plan_check.entry(s.plan_check).or_default() += 1;
    }
}

/// `stats.json`.
#[derive(Debug, Default, Serialize)]
struct Stats {
    format: &'static str,
    seed: u64,
    sequences: usize,
    failed: usize,
    /// Sequences whose [`plan_check`] is not [`PlanCheck::Met`].
    plan_not_met: usize,
    frames: usize,
    mean_duration_s: f32,
    combos: usize,
    held_out_combos: Vec<String>,
    per_category: BTreeMap<String, Group>,
    per_action: BTreeMap<String, Group>,
    per_split: BTreeMap<String, Group>,
}

fn hash(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Categories never seen in training: every one of their sequences is in the test split, so
/// that the world model's evaluation can report unseen objects separately. One per class that
/// has a sibling in training (a box, a chair, a table, a hand-held object, a ball).
pub const UNSEEN_CATEGORIES: [&str; 5] = [
    "boxmedium",
    "woodchair",
    "smalltable",
    "toolbox",
    "yogaball",
];

/// The split of a combination held out whole, if it is: `Some("test")` for every combination
/// of an [`UNSEEN_CATEGORIES`] entry and for one in twelve of the others, else `None`.
pub fn combo_split(category: &str, action: &str) -> Option<&'static str> {
    if UNSEEN_CATEGORIES.contains(&category) {
        return Some("test");
    }
    hash(&format!("{category}x{action}"))
        .is_multiple_of(12)
        .then_some("test")
}

/// (split, holdout reason) of sequence `index`: `category` (an unseen category), `combo` (an
/// unseen category × action), `seed` (a seen combination, another sequence), or `none`.
pub fn split_of(
    category: &str,
    action: &str,
    seed: u64,
    index: usize,
) -> (&'static str, &'static str) {
    if UNSEEN_CATEGORIES.contains(&category) {
        return ("test", "category");
    }
    if let Some(s) = combo_split(category, action) {
        return (s, "combo");
    }
    match hash(&format!("{seed}/{index}")) % 20 {
        0 => ("test", "seed"),
        1 | 2 => ("val", "seed"),
        _ => ("train", "none"),
    }
}

struct Shared<'a> {
    body: &'a BodyModel,
    rig: Rig,
    colliders: BodyColliders,
    objects: Vec<(ObjectModel, ObjectPhysics)>,
    combos: Vec<(usize, ActionKind)>,
}

fn one(
    shared: &Shared<'_>,
    cfg: &GenConfig,
    index: usize,
) -> anyhow::Result<(HoiSequence, SeqStats)> {
    let base = Rng::new(cfg.seed).fork(&format!("seq/{index}"));
    let mut last_err = None;
    for attempt in 0..4 {
        let mut rng = base.fork(&format!("attempt/{attempt}"));
        let pick = rng.below(shared.combos.len());
        let Some(&(ci, kind)) = shared.combos.get(pick) else {
            anyhow::bail!("no combinations");
        };
        let (Some(category), Some((model, physics))) = (CATEGORIES.get(ci), shared.objects.get(ci))
        else {
            anyhow::bail!("category {ci} missing");
        };
        let (prompt, actions) = make(kind, category, &mut rng);
        let plan = Plan {
            rewritten: prompt.clone(),
            ..Plan::scripted(category.id, actions)
        };
        // Within 53 bits, so the seed survives JavaScript numbers in shared sequences.
        let motion_seed = rng.next_u64() & interdreamer_core::sequence::MAX_SEED;
        let mut motion = match synthesize(
            &plan,
            &shared.rig,
            &ObjectSpec::from_model(model),
            motion_seed,
        ) {
            Ok(m) => m,
            Err(e) => {
                last_err = Some(anyhow::anyhow!("{}: {e}", plan.rewritten));
                continue;
            }
        };
        motion.poses.truncate(cfg.max_frames);
        motion.intended_world_from_object.truncate(cfg.max_frames);
        motion.source = MotionSource::Builtin { seed: motion_seed };
        let out = match simulate(
            shared.body,
            &shared.colliders,
            model,
            physics,
            &motion,
            &cfg.sim,
        ) {
            Ok(o) => o,
            Err(e) => {
                last_err = Some(anyhow::anyhow!("{}: {e}", plan.rewritten));
                continue;
            }
        };
        let mut labeller = ContactLabeller::new(shared.body, model);
        let mut human_contacts = Vec::with_capacity(motion.poses.len());
        let mut object_contacts = Vec::with_capacity(motion.poses.len());
        for (pose, w) in motion.poses.iter().zip(&out.world_from_object) {
            let labels = labeller.label(pose, w);
            human_contacts.push(labels.human_vertices);
            object_contacts.push(labels.object_points);
        }
        let (split, holdout) = split_of(category.id, kind.id(), cfg.seed, index);
        let id = format!("{index:06}");
        let frames = motion.poses.len();
        let travel = match (out.world_from_object.first(), out.world_from_object.last()) {
            (Some(a), Some(b)) => a.translation.distance(b.translation),
            _ => 0.0,
        };
        let contact_frames = human_contacts.iter().filter(|c| !c.is_empty()).count();
        let object_tilt_deg = match (model.class, out.world_from_object.last()) {
            (ObjectClass::Kickable, _) | (_, None) => None,
            (_, Some(w)) => Some(
                w.transform_vector(Vec3::Y)
                    .y
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees(),
            ),
        };
        let object_from_pelvis_m = match (motion.poses.last(), out.world_from_object.last()) {
            (Some(pose), Some(w)) => {
                let pelvis = shared.body.forward_kinematics(pose).world_positions[0];
                let d = w.translation - pelvis;
                (d.x * d.x + d.z * d.z).sqrt()
            }
            _ => f32::NAN,
        };
        let outcome = Outcome {
            grasps: out.grasps.len(),
            object_travel_m: travel,
            contact_frames,
            object_tilt_deg,
            object_from_pelvis_m,
        };
        let stats = SeqStats {
            id: id.clone(),
            category: category.id.to_string(),
            action: kind.id().to_string(),
            split: split.to_string(),
            holdout: holdout.to_string(),
            frames,
            outcome,
            plan_check: plan_check(kind, &outcome).id(),
        };
        let plan_json: serde_json::Value =
            serde_json::from_str(&plan.to_json(false)).unwrap_or(serde_json::Value::Null);
        let seq = HoiSequence {
            info: SequenceInfo {
                format: FORMAT.to_string(),
                id,
                prompt,
                plan: plan_json,
                category: category.id.to_string(),
                action: kind.id().to_string(),
                seed: motion_seed,
                split: split.to_string(),
                holdout: holdout.to_string(),
                fps: 30,
                frames,
                source: Source::Simulated,
                contact_threshold_m: CONTACT_RADIUS_M,
            },
            poses: motion.poses,
            world_from_object: out.world_from_object,
            human_contacts,
            object_contacts,
        };
        return Ok((seq, stats));
    }
    Err(last_err.unwrap_or_else(|| anyhow::anyhow!("sequence {index} failed")))
}

/// Generates the dataset into `cfg.out`: one folder per sequence (see [`crate::sequence`]),
/// `index.jsonl` (one line per sequence) and `stats.json`. Progress goes to stderr. Returns the
/// number of sequences written.
pub fn generate(assets: &Path, cfg: &GenConfig) -> anyhow::Result<usize> {
    let started = Instant::now();
    let body = crate::assets::load_body(assets)?;
    // The skeleton's grips, which the simulated hands grip with (`Rig::surface_grips`).
    let rig = Rig::new(&body.skeleton).context("building the rig")?;
    let colliders = BodyColliders::new(&body)?;
    let mut objects = Vec::with_capacity(CATEGORIES.len());
    for c in CATEGORIES.iter() {
        let model = crate::assets::load_object(&assets.join("objects"), c.id)?;
        let physics = ObjectPhysics::new(&model)?;
        objects.push((model, physics));
    }
    let shared = Shared {
        body: &body,
        rig,
        colliders,
        objects,
        combos: combos(),
    };
    eprintln!(
        "gen: {} combinations, assets ready in {:.1} s",
        shared.combos.len(),
        started.elapsed().as_secs_f32()
    );
    std::fs::create_dir_all(&cfg.out).with_context(|| format!("creating {}", cfg.out.display()))?;
    let threads = if cfg.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        cfg.threads
    };
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<SeqStats>>> = Mutex::new(vec![None; cfg.sequences]);
    let errors: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let last_report = Mutex::new(Instant::now());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= cfg.sequences {
                        break;
                    }
                    let outcome = one(&shared, cfg, i).and_then(|(seq, stats)| {
                        seq.write_dir(&cfg.out.join(&seq.info.id))?;
                        Ok(stats)
                    });
                    match outcome {
                        Ok(stats) => {
                            if let Ok(mut r) = results.lock()
                                && let Some(slot) = r.get_mut(i)
                            {
                                *slot = Some(stats);
                            }
                        }
                        Err(e) => {
                            if let Ok(mut errs) = errors.lock() {
                                errs.push(format!("sequence {i}: {e:#}"));
                            }
                        }
                    }
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Ok(mut last) = last_report.lock()
                        && (last.elapsed().as_secs_f32() >= 2.0 || n == cfg.sequences)
                    {
                        *last = Instant::now();
                        let t = started.elapsed().as_secs_f32();
                        let rate = n as f32 / t.max(1e-3);
                        eprintln!(
                            "gen: {n}/{} ({:.1}%), {rate:.1} seq/s, elapsed {t:.0} s, eta {:.0} s",
                            cfg.sequences,
                            100.0 * n as f32 / cfg.sequences.max(1) as f32,
                            (cfg.sequences - n) as f32 / rate.max(1e-3)
                        );
                    }
                }
            });
        }
    });
    let results = results.into_inner().unwrap_or_default();
    let errors = errors.into_inner().unwrap_or_default();
    for e in errors.iter().take(10) {
        eprintln!("gen: failed: {e}");
    }
    let mut stats = Stats {
        format: FORMAT,
        seed: cfg.seed,
        combos: shared.combos.len(),
        ..Stats::default()
    };
    stats.held_out_combos = shared
        .combos
        .iter()
        .filter_map(|(ci, k)| {
            let c = CATEGORIES.get(*ci)?;
            combo_split(c.id, k.id()).map(|s| format!("{}x{} ({s})", c.id, k.id()))
        })
        .collect();
    let mut index = String::new();
    for s in results.iter().flatten() {
        stats.sequences += 1;
        stats.frames += s.frames;
        if s.plan_check != PlanCheck::Met.id() {
            stats.plan_not_met += 1;
        }
        stats
            .per_category
            .entry(s.category.clone())
            .or_default()
            .add(s);
        stats.per_action.entry(s.action.clone()).or_default().add(s);
        stats.per_split.entry(s.split.clone()).or_default().add(s);
        index.push_str(&serde_json::to_string(s)?);
        index.push('\n');
    }
    stats.failed = cfg.sequences - stats.sequences;
    stats.mean_duration_s = stats.frames as f32 / 30.0 / stats.sequences.max(1) as f32;
    std::fs::write(cfg.out.join("index.jsonl"), index)?;
    std::fs::write(
        cfg.out.join("stats.json"),
        serde_json::to_string_pretty(&stats)?,
    )?;
    eprintln!(
        "gen: wrote {} sequences ({} failed, mean {:.1} s) in {:.1} s with {threads} threads",
        stats.sequences,
        stats.failed,
        stats.mean_duration_s,
        started.elapsed().as_secs_f32()
    );
    Ok(stats.sequences)
}
