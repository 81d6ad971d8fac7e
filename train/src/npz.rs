//! `.npy` / `.npz` arrays: the core's reader and writer ([`interdreamer_core::dataset::npz`]).

pub use interdreamer_core::dataset::npz::*;
