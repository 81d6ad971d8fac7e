//! Loading the body and object assets the page draws and generates with.

use super::fetch;
use crate::scene::{MeshData, Vertex};
use interdreamer_core::body::BodyModel;
use interdreamer_core::geometry::TriMesh;
use interdreamer_core::object::{self, ObjectModel};

/// A body mesh to upload from skinned vertices and the render mesh's triangles.
pub(super) fn scene_mesh(vertices: &[Vertex], indices: &[u32]) -> MeshData {
    MeshData {
        vertices: vertices.to_vec(),
        indices: indices.to_vec(),
    }
}

pub(super) async fn load_body() -> Result<BodyModel, String> {
    let bytes = fetch::bytes("/assets/body.bin").await?;
    BodyModel::from_bytes(&bytes).map_err(|e| format!("the body asset is invalid: {e}"))
}

pub(super) async fn load_object(id: &str) -> Result<TriMesh, String> {
    if object::by_id(id).is_none() {
        return Err(format!("unknown object `{id}`"));
    }
    let bytes = fetch::bytes(&format!("/assets/objects/{id}.idob")).await?;
    let asset =
        object::decode_asset(&bytes).map_err(|e| format!("the {id} asset is invalid: {e}"))?;
    if asset.id != id {
        return Err(format!("the {id} asset holds `{}`", asset.id));
    }
    Ok(asset.mesh)
}

/// The object of a stored sequence, `None` when it has none.
pub(super) async fn load_sequence_object(
    sequence: &interdreamer_core::sequence::Sequence,
) -> Result<Option<ObjectModel>, String> {
    match sequence.object.as_deref() {
        Some(id) => load_object_model(id).await.map(Some),
        None => Ok(None),
    }
}

/// A catalogue object with its exact SDF and surface samples, for the motion and the pipeline.
pub(super) async fn load_object_model(id: &str) -> Result<ObjectModel, String> {
    if object::by_id(id).is_none() {
        return Err(format!("unknown object `{id}`"));
    }
    let bytes = fetch::bytes(&format!("/assets/objects/{id}.idob")).await?;
    ObjectModel::builtin(id, &bytes).map_err(|e| format!("the {id} asset is invalid: {e}"))
}
