//! A loader for BEHAVE sequences in the `behave-30fps-params-v1` layout, into [`HoiSequence`].
//!
//! Per sequence folder: `object_fit_all.npz` (`angles` (T, 3) axis-angle, `trans` (T, 3)),
//! `smpl_fit_all.npz` (`poses` (T, 156) SMPL-H axis-angle, `trans` (T, 3), `betas`) and
//! `info.json` with the object category (key `cat`, `category`, `obj_name` or `object`; else the
//! third `_`-separated part of the folder name, as in `Date01_Sub01_boxsmall_hand`).
//!
//! What is converted, and what is not:
//! - Body: SMPL-H joints 0..22 are SMPL-24 joints 0..22. SMPL-24's `left_hand` / `right_hand`
//!   (22, 23) have no SMPL-H counterpart (SMPL-H has fingers there) and are set to identity.
//!   `trans` keeps SMPL's `transl` meaning. `betas` are not applied: the poses drive our body.
//! - Object: `world_from_object` of BEHAVE's own object template, whose frame is not the
//!   catalogue mesh's frame (BEHAVE templates are centred on their centroid).
//! - Frame: BEHAVE fits live in the first Kinect's camera frame; [`BehaveOptions::world_from_behave`]
//!   maps them into ours (identity by default: pass the rotation that suits your copy).
//! - Contacts: BEHAVE parameters carry none; the contact lists are empty.

use std::path::Path;

use glam::Vec3;
use interdreamer_core::body::{JOINT_COUNT, Pose};
use interdreamer_core::contact::CONTACT_RADIUS_M;
use interdreamer_core::geometry::RigidTransform;

use crate::npz::{NpyArray, Npz};
use crate::sequence::{FORMAT, HoiSequence, SequenceInfo, Source, from_axis_angle};

/// SMPL-H body joints shared with SMPL-24 (all but the two hand joints).
const SHARED_JOINTS: usize = 22;
/// Values per frame in SMPL-H `poses` (52 joints × 3).
const SMPLH_POSE_VALUES: usize = 156;

/// Errors from loading a BEHAVE sequence.
#[derive(Debug, thiserror::Error)]
pub enum BehaveError {
    /// A file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is malformed.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Loader options.
#[derive(Debug, Clone, PartialEq)]
pub struct BehaveOptions {
    /// Maps BEHAVE's frame into ours (applied to the root and to the object).
    pub world_from_behave: RigidTransform,
}

impl Default for BehaveOptions {
    fn default() -> Self {
        Self {
            world_from_behave: RigidTransform::IDENTITY,
        }
    }
}

fn read(dir: &Path, name: &str) -> Result<Vec<u8>, BehaveError> {
    let path = dir.join(name);
    std::fs::read(&path).map_err(|source| BehaveError::Io {
        path: path.display().to_string(),
        source,
    })
}

fn arrays(dir: &Path, name: &str, keys: &[&str]) -> Result<Vec<NpyArray>, BehaveError> {
    let bytes = read(dir, name)?;
    let invalid = |message: String| BehaveError::Invalid {
        path: dir.join(name).display().to_string(),
        message,
    };
    let mut npz = Npz::new(&bytes).map_err(|e| invalid(e.to_string()))?;
    keys.iter()
        .map(|k| npz.array(k).map_err(|e| invalid(e.to_string())))
        .collect()
}

fn vec3(row: Option<&[f64]>) -> Vec3 {
    match row {
        Some([x, y, z, ..]) => Vec3::new(*x as f32, *y as f32, *z as f32),
        _ => Vec3::ZERO,
    }
}

fn category(dir: &Path, info: &serde_json::Value) -> String {
    for key in ["cat", "category", "obj_name", "object"] {
        if let Some(s) = info.get(key).and_then(|v| v.as_str()) {
            return s.to_string();
        }
    }
    dir.file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.split('_').nth(2))
        .unwrap_or("unknown")
        .to_string()
}

/// Loads one BEHAVE sequence folder with default options.
pub fn load_sequence(dir: &Path) -> Result<HoiSequence, BehaveError> {
    load_sequence_with(dir, &BehaveOptions::default())
}

/// Loads one BEHAVE sequence folder.
pub fn load_sequence_with(dir: &Path, options: &BehaveOptions) -> Result<HoiSequence, BehaveError> {
    let info_bytes = read(dir, "info.json")?;
    let info: serde_json::Value =
        serde_json::from_slice(&info_bytes).map_err(|e| BehaveError::Invalid {
            path: dir.join("info.json").display().to_string(),
            message: e.to_string(),
        })?;
    let human = arrays(dir, "smpl_fit_all.npz", &["poses", "trans"])?;
    let object = arrays(dir, "object_fit_all.npz", &["angles", "trans"])?;
    let (poses, trans) = match human.as_slice() {
        [p, t] => (p, t),
        _ => unreachable_arrays(dir, "smpl_fit_all.npz")?,
    };
    let (angles, otrans) = match object.as_slice() {
        [a, t] => (a, t),
        _ => unreachable_arrays(dir, "object_fit_all.npz")?,
    };
    let t = poses.shape.first().copied().unwrap_or(0);
    let bad = |name: &str, message: String| BehaveError::Invalid {
        path: dir.join(name).display().to_string(),
        message,
    };
    if poses.shape != [t, SMPLH_POSE_VALUES] && poses.shape != [t, 3 * JOINT_COUNT] {
        return Err(bad(
            "smpl_fit_all.npz",
            format!(
                "poses has shape {:?}, expected (T, 156) or (T, 72)",
                poses.shape
            ),
        ));
    }
    if trans.shape != [t, 3] {
        return Err(bad(
            "smpl_fit_all.npz",
            format!("trans has shape {:?}, expected ({t}, 3)", trans.shape),
        ));
    }
    if angles.shape != [t, 3] || otrans.shape != [t, 3] {
        return Err(bad(
            "object_fit_all.npz",
            format!(
                "angles {:?} and trans {:?}, expected ({t}, 3) each (as many frames as the body)",
                angles.shape, otrans.shape
            ),
        ));
    }
    if t == 0 {
        return Err(bad("smpl_fit_all.npz", "no frames".into()));
    }
    let w = &options.world_from_behave;
    let mut out_poses = Vec::with_capacity(t);
    let mut out_object = Vec::with_capacity(t);
    for f in 0..t {
        let row = poses.row(f).unwrap_or(&[]);
        if row.iter().any(|v| !v.is_finite()) {
            return Err(bad("smpl_fit_all.npz", format!("frame {f} is not finite")));
        }
        let mut local_rotations = [glam::Quat::IDENTITY; JOINT_COUNT];
        for (j, q) in local_rotations.iter_mut().enumerate().take(SHARED_JOINTS) {
            *q = from_axis_angle(vec3(row.get(3 * j..3 * j + 3)));
        }
        local_rotations[0] = (w.rotation * local_rotations[0]).normalize();
        out_poses.push(Pose {
            local_rotations,
            root_translation: w.transform_point(vec3(trans.row(f))),
        });
        let rotation = from_axis_angle(vec3(angles.row(f)));
        let world_from_object = w.mul(&RigidTransform::new(rotation, vec3(otrans.row(f))));
        if !world_from_object.translation.is_finite() {
            return Err(bad(
                "object_fit_all.npz",
                format!("frame {f} is not finite"),
            ));
        }
        out_object.push(world_from_object);
    }
    let id = dir
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("behave")
        .to_string();
    Ok(HoiSequence {
        info: SequenceInfo {
            format: FORMAT.to_string(),
            id,
            prompt: String::new(),
            plan: serde_json::Value::Null,
            category: category(dir, &info),
            action: "behave".into(),
            seed: 0,
            split: "test".into(),
            holdout: "none".into(),
            fps: 30,
            frames: t,
            source: Source::Behave,
            contact_threshold_m: CONTACT_RADIUS_M,
        },
        poses: out_poses,
        world_from_object: out_object,
        human_contacts: vec![Vec::new(); t],
        object_contacts: vec![Vec::new(); t],
    })
}

fn unreachable_arrays<T>(dir: &Path, name: &str) -> Result<T, BehaveError> {
    Err(BehaveError::Invalid {
        path: dir.join(name).display().to_string(),
        message: "missing arrays".into(),
    })
}
