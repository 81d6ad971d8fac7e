//! InterDreamer core.
//!
//! One module per pipeline stage (`plan`, `motion`, `retrieval`, `world`, `optim`) plus the shared
//! bases (`body`, `object`, `geometry`, `sequence`, `metrics`, `export`). The core takes bytes and
//! returns values: no files, no network, no threads, no clocks. It builds for native and wasm32.

pub(crate) mod actions;
pub mod body;
pub mod contact;
pub mod dataset;
pub mod export;
pub mod geometry;
pub mod hash;
pub mod metrics;
pub mod motion;
#[cfg(feature = "nn")]
pub mod nn;
pub mod object;
pub mod optim;
pub mod pipeline;
pub mod plan;
pub mod retrieval;
pub mod rng;
pub mod sequence;
pub mod world;
