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
//! the `train` crate's BEHAVE loader.

use crate::body::{JOINT_COUNT, Pose};
use crate::geometry::RigidTransform;
use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

use super::npz::{NpyData, Npz, NpzError, encode_npz};

/// The format tag written to `info.json`.
pub const FORMAT: &str = "interdreamer-hoi-v1";

/// Errors from encoding or decoding a sequence's files.
#[derive(Debug, thiserror::Error)]
pub enum HoiError {
    /// An array file is malformed.
    #[error("{file}: {source}")]
    Npz {
        /// The file name (`smpl_fit_all.npz`, ...).
        file: &'static str,
        /// The cause.
        source: NpzError,
    },
    /// `info.json` or an array's shape is wrong.
    #[error("{file}: {message}")]
    Invalid {
        /// The file name.
        file: &'static str,
        /// What is wrong.
        message: String,
    },
}

/// The four files of a sequence folder, as bytes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HoiFiles {
    /// `info.json`.
    pub info: Vec<u8>,
    /// `smpl_fit_all.npz`.
    pub smpl: Vec<u8>,
    /// `object_fit_all.npz`.
    pub object: Vec<u8>,
    /// `contacts.npz`.
    pub contacts: Vec<u8>,
}

impl HoiFiles {
    /// File names, in the order of [`Self::named`].
    pub const NAMES: [&'static str; 4] = [
        "info.json",
        "smpl_fit_all.npz",
        "object_fit_all.npz",
        "contacts.npz",
    ];

    /// `(file name, bytes)` pairs.
    pub fn named(&self) -> [(&'static str, &[u8]); 4] {
        [
            (Self::NAMES[0], &self.info),
            (Self::NAMES[1], &self.smpl),
            (Self::NAMES[2], &self.object),
            (Self::NAMES[3], &self.contacts),
        ]
    }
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
    /// Why the sequence is held out: `category` (its category is unseen in training), `combo`
    /// (its category × action is unseen in training),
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
    /// Encodes the sequence as its four files.
    pub fn to_files(&self) -> Result<HoiFiles, HoiError> {
        let t = self.poses.len();
        let npz = |file: &'static str, arrays: &[(&str, Vec<usize>, NpyData<'_>)]| {
            encode_npz(arrays).map_err(|source| HoiError::Npz { file, source })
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
        let smpl = npz(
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
        let object_file = npz(
            "object_fit_all.npz",
            &[
                ("angles", vec![n, 3], NpyData::F32(&angles)),
                ("trans", vec![n, 3], NpyData::F32(&otrans)),
            ],
        )?;
        let human = pairs(&self.human_contacts);
        let object = pairs(&self.object_contacts);
        let contacts = npz(
            "contacts.npz",
            &[
                ("human", vec![human.len() / 2, 2], NpyData::I32(&human)),
                ("object", vec![object.len() / 2, 2], NpyData::I32(&object)),
            ],
        )?;
        let info = serde_json::to_string_pretty(&self.info).map_err(|e| HoiError::Invalid {
            file: "info.json",
            message: e.to_string(),
        })?;
        Ok(HoiFiles {
            info: info.into_bytes(),
            smpl,
            object: object_file,
            contacts,
        })
    }

    /// Decodes a sequence from its four files (see [`Self::to_files`]).
    pub fn from_files(files: &HoiFiles) -> Result<Self, HoiError> {
        let info: SequenceInfo =
            serde_json::from_slice(&files.info).map_err(|e| HoiError::Invalid {
                file: "info.json",
                message: e.to_string(),
            })?;
        let invalid = |file: &'static str, message: String| HoiError::Invalid { file, message };
        let npz_err = |file: &'static str, source: NpzError| HoiError::Npz { file, source };
        let mut human = Npz::new(&files.smpl).map_err(|e| npz_err("smpl_fit_all.npz", e))?;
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
        let mut object = Npz::new(&files.object).map_err(|e| npz_err("object_fit_all.npz", e))?;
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
        let mut contacts = Npz::new(&files.contacts).map_err(|e| npz_err("contacts.npz", e))?;
        let mut lists = |key: &str| -> Result<Vec<Vec<u32>>, HoiError> {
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
