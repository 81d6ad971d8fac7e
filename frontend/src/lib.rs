//! The InterDreamer browser app.
//!
//! The platform-free parts (camera, scene geometry, motion playback) compile and are tested
//! natively; everything that touches the browser or the GPU lives in [`web`] and is built for
//! wasm32 only.

pub mod camera;
pub mod frame_stats;
pub mod history_policy;
pub mod motion_view;
pub mod plan_view;
pub mod playback;
pub mod quality_view;
pub mod regenerate;
pub mod scene;
pub mod seed;
pub mod stages;
pub mod worker_wire;

#[cfg(target_arch = "wasm32")]
mod web;
