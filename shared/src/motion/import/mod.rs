//! Importers for motion made elsewhere, fitted onto our skeleton with [`super::fit`]:
//! HumanML3D joint positions ([`humanml3d`], `.npy` as MDM/MoMask save them) and BVH
//! motion capture ([`bvh`], e.g. the CMU database).

pub mod bvh;
pub mod humanml3d;

pub use bvh::import_bvh;
pub use humanml3d::{HUMANML3D_FPS, import_humanml3d_npy, read_npy, resample_joint_positions};
