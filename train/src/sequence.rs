//! The per-sequence dataset format (`interdreamer-hoi-v1`), modelled on BEHAVE's
//! `behave-30fps-params-v1` layout. One folder per sequence:
//!
//! | file | arrays (little-endian, C order) | meaning |
//! |---|---|---|
//! | `smpl_fit_all.npz` | `poses` (T, 72) `f4`; `trans` (T, 3) `f4` | SMPL-24 local joint rotations as axis-angle (joint-major, SMPL joint order), and the root translation (SMPL `transl`: the pelvis is at `rest_joints[0] + trans`), world frame |
//! | `object_fit_all.npz` | `angles` (T, 3) `f4`; `trans` (T, 3) `f4` | `world_from_object` per frame: axis-angle rotation and translation of the object frame (the catalogue mesh frame: upright, bottom on y = 0) |
//! | `contacts.npz` | `human` (K, 2) `i4`; `object` (M, 2) `i4` | `[frame, contact-mesh vertex id]` for every body vertex within 2 cm of (or inside) the object, and `[frame, surface-sample id]` for every object surface sample (`ObjectModel::surface_samples`, 1024) within 2 cm of (or inside) the body |
//! | `info.json` | [`SequenceInfo`] | format, id, prompt, plan, category, action, seed, split, fps, frame count, source |
//!
//! World frame: metres, Y up, ground y = 0, 30 fps. BEHAVE's own frame differs; see
//! [`crate::behave`].

use std::path::Path;

use glam::{Quat, Vec3};
use interdreamer_core::body::{JOINT_COUNT, Pose};
use interdreamer_core::geometry::RigidTransform;
use serde::{Deserialize, Serialize};

use crate::npz::{NpyData, Npz, NpzError, encode_npz};

/// The format tag written to `info.json`.
pub const FORMAT: &str = "interdreamer-hoi-v1";

/// Errors from reading or writing a sequence folder.
#[derive(Debug, thiserror::Error)]
pub enum SequenceError {
    /// File access failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// An array file is malformed.
    #[error("{path}: {source}")]
    Npz {
        /// The file.
        path: String,
        /// The cause.
        source: NpzError,
    },
    /// `info.json` is malformed.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Where a sequence came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// The built-in synthesiser and the rapier3d simulation.
    Simulated,
    /// A BEHAVE sequence (`behave-30fps-params-v1`).
    Behave,
}

/// `info.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SequenceInfo {
    /// Always [`FORMAT`].
    pub format: String,
    /// Sequence id (the folder name).
    pub id: String,
    /// The prompt text (empty for BEHAVE).
    pub prompt: String,
    /// The plan as JSON (`null` for BEHAVE).
    pub plan: serde_json::Value,
    /// Object category id.
    pub category: String,
    /// Action family of the prompt grammar (`carry`, `push`, ...; `behave` for BEHAVE).
    pub action: String,
    /// Seed of the synthesiser.
    pub seed: u64,
    /// `train`, `val` or `test`.
    pub split: String,
    /// Why the sequence is held out: `combo` (its category × action is unseen in training),
    /// `seed` (the combination is seen but not this sequence), or `none`.
    pub holdout: String,
    /// Frames per second (30).
    pub fps: u32,
    /// Number of frames T.
    pub frames: usize,
    /// Where it came from.
    pub source: Source,
    /// Contact distance threshold, metres.
    pub contact_threshold_m: f32,
}

/// One human-object interaction sequence in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct HoiSequence {
    /// Metadata.
    pub info: SequenceInfo,
    /// Human pose per frame.
    pub poses: Vec<Pose>,
    /// `world_from_object` per frame.
    pub world_from_object: Vec<RigidTransform>,
    /// Per frame, contact-mesh vertex ids within the threshold of the object (ascending).
    pub human_contacts: Vec<Vec<u32>>,
    /// Per frame, object surface-sample ids within the threshold of the body (ascending).
    pub object_contacts: Vec<Vec<u32>>,
}

/// Axis-angle (axis × angle, radians) of a unit quaternion.
pub fn axis_angle(q: Quat) -> Vec3 {
    let q = q.normalize();
    let q = if q.w < 0.0 { -q } else { q };
    let (axis, angle) = q.to_axis_angle();
    if angle.is_finite() && axis.is_finite() {
        axis * angle
    } else {
        Vec3::ZERO
    }
}

/// Unit quaternion of an axis-angle vector.
pub fn from_axis_angle(v: Vec3) -> Quat {
    let angle = v.length();
    match (v / angle).try_normalize() {
        Some(axis) if angle > 1e-12 => Quat::from_axis_angle(axis, angle),
        _ => Quat::IDENTITY,
    }
}

fn flat(v: Vec3) -> [f32; 3] {
    v.to_array()
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), SequenceError> {
    std::fs::write(path, bytes).map_err(|source| SequenceError::Io {
        path: path.display().to_string(),
        source,
    })
}

fn pairs(lists: &[Vec<u32>]) -> Vec<i32> {
    let mut out = Vec::new();
    for (f, ids) in lists.iter().enumerate() {
        for id in ids {
            out.push(f as i32);
            out.push(*id as i32);
        }
    }
    out
}

impl HoiSequence {
    /// Writes the sequence into folder `dir` (created if missing).
    pub fn write_dir(&self, dir: &Path) -> Result<(), SequenceError> {
        std::fs::create_dir_all(dir).map_err(|source| SequenceError::Io {
            path: dir.display().to_string(),
            source,
        })?;
        let t = self.poses.len();
        let npz = |name: &str, arrays: &[(&str, Vec<usize>, NpyData<'_>)]| {
            let path = dir.join(name);
            let bytes = encode_npz(arrays).map_err(|source| SequenceError::Npz {
                path: path.display().to_string(),
                source,
            })?;
            write_file(&path, &bytes)
        };
        let poses: Vec<f32> = self
            .poses
            .iter()
            .flat_map(|p| p.local_rotations.iter().flat_map(|q| flat(axis_angle(*q))))
            .collect();
        let trans: Vec<f32> = self
            .poses
            .iter()
            .flat_map(|p| flat(p.root_translation))
            .collect();
        npz(
            "smpl_fit_all.npz",
            &[
                ("poses", vec![t, 3 * JOINT_COUNT], NpyData::F32(&poses)),
                ("trans", vec![t, 3], NpyData::F32(&trans)),
            ],
        )?;
        let angles: Vec<f32> = self
            .world_from_object
            .iter()
            .flat_map(|w| flat(axis_angle(w.rotation)))
            .collect();
        let otrans: Vec<f32> = self
            .world_from_object
            .iter()
            .flat_map(|w| flat(w.translation))
            .collect();
        let n = self.world_from_object.len();
        npz(
            "object_fit_all.npz",
            &[
                ("angles", vec![n, 3], NpyData::F32(&angles)),
                ("trans", vec![n, 3], NpyData::F32(&otrans)),
            ],
        )?;
        let human = pairs(&self.human_contacts);
        let object = pairs(&self.object_contacts);
        npz(
            "contacts.npz",
            &[
                ("human", vec![human.len() / 2, 2], NpyData::I32(&human)),
                ("object", vec![object.len() / 2, 2], NpyData::I32(&object)),
            ],
        )?;
        let info =
            serde_json::to_string_pretty(&self.info).map_err(|e| SequenceError::Invalid {
                path: dir.join("info.json").display().to_string(),
                message: e.to_string(),
            })?;
        write_file(&dir.join("info.json"), info.as_bytes())
    }

    /// Reads a sequence folder written by [`Self::write_dir`].
    pub fn read_dir(dir: &Path) -> Result<Self, SequenceError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).map_err(|source| SequenceError::Io {
                path: path.display().to_string(),
                source,
            })
        };
        let info_path = dir.join("info.json").display().to_string();
        let info: SequenceInfo =
            serde_json::from_slice(&read("info.json")?).map_err(|e| SequenceError::Invalid {
                path: info_path.clone(),
                message: e.to_string(),
            })?;
        let invalid = |name: &str, message: String| SequenceError::Invalid {
            path: dir.join(name).display().to_string(),
            message,
        };
        let npz_err = |name: &str, source: NpzError| SequenceError::Npz {
            path: dir.join(name).display().to_string(),
            source,
        };
        let human_bytes = read("smpl_fit_all.npz")?;
        let mut human = Npz::new(&human_bytes).map_err(|e| npz_err("smpl_fit_all.npz", e))?;
        let poses = human
            .array("poses")
            .map_err(|e| npz_err("smpl_fit_all.npz", e))?;
        let trans = human
            .array("trans")
            .map_err(|e| npz_err("smpl_fit_all.npz", e))?;
        let t = info.frames;
        if poses.shape != [t, 3 * JOINT_COUNT] || trans.shape != [t, 3] {
            return Err(invalid(
                "smpl_fit_all.npz",
                format!(
                    "expected poses ({t}, 72) and trans ({t}, 3), got {:?} and {:?}",
                    poses.shape, trans.shape
                ),
            ));
        }
        let vec3 = |d: &[f64]| match d {
            [x, y, z] => Vec3::new(*x as f32, *y as f32, *z as f32),
            _ => Vec3::ZERO,
        };
        let poses = (0..t)
            .map(|f| {
                let row = poses.row(f).unwrap_or(&[]);
                let local_rotations = std::array::from_fn(|j| {
                    from_axis_angle(vec3(row.get(3 * j..3 * j + 3).unwrap_or(&[])))
                });
                Pose {
                    local_rotations,
                    root_translation: vec3(trans.row(f).unwrap_or(&[])),
                }
            })
            .collect();
        let object_bytes = read("object_fit_all.npz")?;
        let mut object = Npz::new(&object_bytes).map_err(|e| npz_err("object_fit_all.npz", e))?;
        let angles = object
            .array("angles")
            .map_err(|e| npz_err("object_fit_all.npz", e))?;
        let otrans = object
            .array("trans")
            .map_err(|e| npz_err("object_fit_all.npz", e))?;
        if angles.shape != [t, 3] || otrans.shape != [t, 3] {
            return Err(invalid(
                "object_fit_all.npz",
                format!("expected ({t}, 3) arrays, got {:?}", angles.shape),
            ));
        }
        let world_from_object = (0..t)
            .map(|f| {
                RigidTransform::new(
                    from_axis_angle(vec3(angles.row(f).unwrap_or(&[]))),
                    vec3(otrans.row(f).unwrap_or(&[])),
                )
            })
            .collect();
        let contact_bytes = read("contacts.npz")?;
        let mut contacts = Npz::new(&contact_bytes).map_err(|e| npz_err("contacts.npz", e))?;
        let mut lists = |key: &str| -> Result<Vec<Vec<u32>>, SequenceError> {
            let a = contacts
                .array(key)
                .map_err(|e| npz_err("contacts.npz", e))?;
            let mut out = vec![Vec::new(); t];
            for pair in a.data.chunks_exact(2) {
                let (f, id) = (pair[0], pair[1]);
                let slot = (f >= 0.0)
                    .then(|| out.get_mut(f as usize))
                    .flatten()
                    .ok_or_else(|| invalid("contacts.npz", format!("frame {f} out of range")))?;
                slot.push(id.max(0.0) as u32);
            }
            Ok(out)
        };
        let human_contacts = lists("human")?;
        let object_contacts = lists("object")?;
        Ok(Self {
            info,
            poses,
            world_from_object,
            human_contacts,
            object_contacts,
        })
    }
}
