//! SMPL-style `.npz` export for researchers, named as in AMASS and BEHAVE:
//!
//! | array | shape | meaning |
//! |---|---|---|
//! | `poses` | (T, 72) f4 | SMPL's 24 local joint rotations, axis-angle, joint-major (AMASS `poses` without the hand joints) |
//! | `trans` | (T, 3) f4 | SMPL `transl`: the pelvis is at its rest position plus this |
//! | `betas` | (10,) f4 | zeros: the default body is MakeHuman's, not an SMPL shape |
//! | `mocap_framerate` | () f4 | frames per second (30) |
//! | `obj_angles` | (T, 3) f4 | the object's rotation, axis-angle (`world_from_object`, BEHAVE's `angles`) |
//! | `obj_trans` | (T, 3) f4 | the object's translation (BEHAVE's `trans`) |
//!
//! World frame: metres, Y up. The object frame is the catalogue mesh's (upright, bottom on y = 0).

use crate::body::JOINT_COUNT;
use crate::dataset::hoi::axis_angle;
use crate::dataset::npz::{NpyData, encode_npz};
use crate::sequence::Sequence;

use super::ExportError;

/// The `.npz` bytes of `sequence`.
pub fn sequence_to_npz(sequence: &Sequence) -> Result<Vec<u8>, ExportError> {
    let frames = sequence.frame_count();
    let poses = sequence.poses();
    let path = sequence.object_path();
    if frames == 0 || poses.len() != frames || path.len() != frames {
        return Err(ExportError::Input("the sequence has no poses".into()));
    }
    let rotations: Vec<f32> = poses
        .iter()
        .flat_map(|p| {
            p.local_rotations
                .iter()
                .flat_map(|q| axis_angle(*q).to_array())
        })
        .collect();
    let trans: Vec<f32> = poses
        .iter()
        .flat_map(|p| p.root_translation.to_array())
        .collect();
    let obj_angles: Vec<f32> = path
        .iter()
        .flat_map(|x| axis_angle(x.rotation).to_array())
        .collect();
    let obj_trans: Vec<f32> = path.iter().flat_map(|x| x.translation.to_array()).collect();
    let betas = [0.0f32; 10];
    let fps = [sequence.fps as f32];
    encode_npz(&[
        (
            "poses",
            vec![frames, 3 * JOINT_COUNT],
            NpyData::F32(&rotations),
        ),
        ("trans", vec![frames, 3], NpyData::F32(&trans)),
        ("betas", vec![10], NpyData::F32(&betas)),
        ("mocap_framerate", vec![], NpyData::F32(&fps)),
        ("obj_angles", vec![frames, 3], NpyData::F32(&obj_angles)),
        ("obj_trans", vec![frames, 3], NpyData::F32(&obj_trans)),
    ])
    .map_err(|e| ExportError::Input(format!("npz: {e}")))
}
