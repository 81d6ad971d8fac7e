//! Quality measures computed on results: motion quality and per-step checks for human motion
//! ([`motion`], [`steps`]). Interaction metrics (penetration, contact, errors against ground
//! truth) join them with the pipeline; [`outcomes`] measures what each step did to the object
//! and [`quality`] gates one sequence on all of them.

// Left and right are indexed together across parallel per-side arrays (`0..2`).
#![allow(clippy::needless_range_loop)]

pub mod eval;
pub mod interaction;
pub mod motion;
pub mod outcomes;
pub mod quality;
pub mod realism;
pub mod steps;

pub use interaction::{
    CMD_CONTACT_M, InteractionMetrics, contact_map_distance, interaction_metrics,
    part_contact_fractions,
};
pub use motion::{
    FOOT_GROUND_M, FOOT_SKATE_M_PER_FRAME, MAX_JOINT_TURN_RAD_PER_S, MotionMetrics, motion_metrics,
};
pub use outcomes::{Outcome, check_outcomes};
pub use quality::{Gate, Quality};
pub use steps::{StepCheck, check_steps};
