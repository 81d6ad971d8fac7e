//! InterDreamer training data: physics-simulated human-object interactions ([`sim`], rapier3d),
//! the dataset generator ([`generate`], with the core's contact labels) and its per-sequence format
//! ([`sequence`]), a BEHAVE loader ([`behave`]), a text viewer ([`view`]) and the export to the
//! core's `Sequence` document ([`export`]), which the web app plays at a share link.
//!
//! Files are read and written through `interdreamer-io` ([`assets`], [`sequence`]).
//!
//! This crate is a shell: it reads and writes files and uses threads, and its physics dependency
//! stays out of the core, the server and the wasm build.

pub mod behave;
pub mod eval_subset;
pub mod export;
pub mod generate;
pub mod interaction_reference;
pub mod npz;
pub mod retrieval_db;
pub mod sim;
pub mod view;
pub mod world_data;
pub mod world_job;
pub mod world_model;

pub use interdreamer_io::assets;
pub use interdreamer_io::dataset as sequence;
