//! Interaction datasets in memory: the `interdreamer-hoi-v1` sequence format (BEHAVE-like; see
//! [`hoi`]) and the `.npy` / `.npz` arrays it is stored in ([`npz`]). Everything here works on
//! bytes; reading and writing folders is the caller's job (the `train` crate, the CLI).

pub mod hoi;
pub mod npz;

pub use hoi::{FORMAT, HoiError, HoiFiles, HoiSequence, SequenceInfo, Source};
