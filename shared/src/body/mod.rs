//! The human body: skeleton, skinning, body parts and signed distance (SMPL-compatible).
//!
//! A [`BodyModel`] is SMPL's 24-joint skeleton with this body's rest (T-pose) joints and two
//! skinned meshes: a *render* mesh (about 12k vertices, with normals and UVs) and a *contact*
//! mesh (about 1.2k vertices, closed, for signed distances and contact features). The default
//! body is the CC0 MakeHuman mesh, decoded from the committed asset with
//! [`BodyModel::from_bytes`] (format in [`asset`]); a user's own SMPL/SMPL-H `.npz` loads into the
//! same structure with [`BodyModel::from_smpl_npz`].
//!
//! Frames: the body frame is metres, Y up, +Z forward, +X to the body's left, feet on y = 0,
//! pelvis at x = z = 0 (see [`skeleton`]).

pub mod asset;
pub mod limits;
pub mod mesh;
pub mod parts;
pub mod sdf;
pub mod skeleton;
pub mod smpl;

pub use mesh::{BodyMesh, BodyMeshParts, MAX_INFLUENCES, SkinInfluences};
pub use parts::BodyPart;
pub use sdf::BodySdf;
pub use skeleton::{
    HUMANML3D_JOINT_COUNT, JOINT_COUNT, JOINT_NAMES, JointTransforms, PARENTS, Pose, Skeleton,
    joint_index,
};
pub use smpl::{SmplGender, SmplOptions};

use glam::Vec3;

/// Errors from decoding, loading or using a body model.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BodyError {
    /// The asset bytes are not a body asset (bad magic).
    #[error("not a body asset (bad magic)")]
    BadMagic,
    /// The asset's format version is not supported.
    #[error("unsupported body asset version {0}")]
    UnsupportedVersion(u32),
    /// The bytes end before the data they announce.
    #[error("body asset truncated: {0}")]
    Truncated(&'static str),
    /// The checksum does not match: the bytes are corrupted.
    #[error("body asset corrupted (checksum mismatch)")]
    Checksum,
    /// The data is structurally invalid.
    #[error("invalid body data: {0}")]
    Invalid(String),
    /// An SMPL `.npz` could not be read.
    #[error("SMPL npz: {0}")]
    Npz(String),
    /// A caller buffer has the wrong length.
    #[error("buffer holds {actual} entries, mesh has {expected} vertices")]
    BufferSize {
        /// Vertex count of the mesh.
        expected: usize,
        /// Length of the buffer given.
        actual: usize,
    },
}

/// A complete body: skeleton, render mesh and contact mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyModel {
    /// Short description of the source (e.g. `makehuman-cc0 anny 0.6.2`).
    pub name: String,
    /// Vector added to source-model coordinates (after unit conversion) to reach the body
    /// frame: the shift that put the feet on y = 0 and the pelvis at x = z = 0.
    pub source_offset: Vec3,
    /// SMPL's tree with this body's rest joints.
    pub skeleton: Skeleton,
    /// The mesh to draw: normals and UVs kept.
    pub render: BodyMesh,
    /// The closed, coarse mesh for signed distances and contacts; its rest positions are the
    /// T-pose coordinates the world model uses as vertex features.
    pub contact: BodyMesh,
}

impl BodyModel {
    /// Decodes a body asset (see [`asset`] for the format).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, BodyError> {
        asset::decode(bytes)
    }

    /// Encodes the model in the asset format (deterministic: same model, same bytes).
    pub fn to_bytes(&self) -> Result<Vec<u8>, BodyError> {
        asset::encode(self)
    }

    /// Loads a user's SMPL or SMPL-H model file (`.npz` bytes) with shape coefficients.
    pub fn from_smpl_npz(bytes: &[u8], options: &SmplOptions) -> Result<Self, BodyError> {
        smpl::load_npz(bytes, options)
    }

    /// Forward kinematics for `pose` on this body's skeleton.
    pub fn forward_kinematics(&self, pose: &Pose) -> JointTransforms {
        self.skeleton.forward_kinematics(pose)
    }

    /// Signed distance field of the contact mesh posed by `joints` (negative inside).
    pub fn posed_sdf(&self, joints: &JointTransforms) -> Result<BodySdf, BodyError> {
        let mut positions = vec![Vec3::ZERO; self.contact.vertex_count()];
        self.contact.skin_positions_into(joints, &mut positions)?;
        BodySdf::new(positions, self.contact.indices())
    }
}
