//! The human body: skeleton, skinning, body parts and signed distance (SMPL-compatible).
