//! InterDreamer training data: physics-simulated human-object interactions ([`sim`], rapier3d),
//! the dataset generator ([`generate`]) and its per-sequence format ([`sequence`]), per-frame contact
//! labels ([`labels`]), a BEHAVE loader ([`behave`]) and a text viewer ([`view`]).
//!
//! This crate is a shell: it reads and writes files and uses threads, and its physics dependency
//! stays out of the core, the server and the wasm build.

pub mod assets;
pub mod behave;
pub mod generate;
pub mod labels;
pub mod npz;
pub mod sequence;
pub mod sim;
pub mod view;
