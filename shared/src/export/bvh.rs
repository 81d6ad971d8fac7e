//! BVH export of a sequence's human: SMPL's 24 joints as a BVH hierarchy (names as SMPL's,
//! offsets from the body's rest joints), centimetres, Y up, the root with position and rotation
//! channels and every joint with `Zrotation Xrotation Yrotation` (the local rotation is
//! Rz · Rx · Ry, degrees), one frame per sequence frame.

use std::fmt::Write;

use glam::{EulerRot, Vec3};

use crate::body::{BodyModel, JOINT_COUNT, JOINT_NAMES, PARENTS};
use crate::sequence::Sequence;

use super::ExportError;

/// Centimetres per metre (BVH tools expect centimetres).
const CM: f32 = 100.0;

fn children(j: usize) -> Vec<usize> {
    (0..JOINT_COUNT)
        .filter(|&c| PARENTS[c] == Some(j))
        .collect()
}

fn write_joint(
    out: &mut String,
    rest: &[Vec3; JOINT_COUNT],
    j: usize,
    depth: usize,
    order: &mut Vec<usize>,
) {
    let pad = "  ".repeat(depth);
    order.push(j);
    let offset = match PARENTS[j] {
        None => Vec3::ZERO,
        Some(p) => (rest[j] - rest[p]) * CM,
    };
    if PARENTS[j].is_none() {
        let _ = writeln!(out, "ROOT {}", JOINT_NAMES[j]);
    } else {
        let _ = writeln!(out, "{pad}JOINT {}", JOINT_NAMES[j]);
    }
    let _ = writeln!(out, "{pad}{{");
    let _ = writeln!(
        out,
        "{pad}  OFFSET {:.6} {:.6} {:.6}",
        offset.x, offset.y, offset.z
    );
    if PARENTS[j].is_none() {
        let _ = writeln!(
            out,
            "{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        );
    } else {
        let _ = writeln!(out, "{pad}  CHANNELS 3 Zrotation Xrotation Yrotation");
    }
    let kids = children(j);
    if kids.is_empty() {
        // An end site a quarter of the bone on, so that tools draw the last bone.
        let end = offset * 0.25;
        let _ = writeln!(out, "{pad}  End Site");
        let _ = writeln!(out, "{pad}  {{");
        let _ = writeln!(
            out,
            "{pad}    OFFSET {:.6} {:.6} {:.6}",
            end.x, end.y, end.z
        );
        let _ = writeln!(out, "{pad}  }}");
    }
    for c in kids {
        write_joint(out, rest, c, depth + 1, order);
    }
    let _ = writeln!(out, "{pad}}}");
}

/// The BVH text of `sequence`'s human on `body`'s skeleton.
pub fn sequence_to_bvh(sequence: &Sequence, body: &BodyModel) -> Result<String, ExportError> {
    let frames = sequence.frame_count();
    let poses = sequence.poses();
    if frames == 0 || poses.len() != frames {
        return Err(ExportError::Input("the sequence has no poses".into()));
    }
    let rest = &body.skeleton.rest_joints;
    let mut out = String::from("HIERARCHY\n");
    let mut order = Vec::with_capacity(JOINT_COUNT);
    write_joint(&mut out, rest, 0, 0, &mut order);
    let _ = writeln!(out, "MOTION");
    let _ = writeln!(out, "Frames: {frames}");
    let _ = writeln!(
        out,
        "Frame Time: {:.8}",
        1.0 / f64::from(sequence.fps.max(1))
    );
    for pose in &poses {
        let mut row = Vec::with_capacity(3 + 3 * JOINT_COUNT);
        let root = (rest[0] + pose.root_translation) * CM;
        row.extend([root.x, root.y, root.z]);
        for &j in &order {
            let (z, x, y) = pose.local_rotations[j].normalize().to_euler(EulerRot::ZXY);
            row.extend([z.to_degrees(), x.to_degrees(), y.to_degrees()]);
        }
        let line: Vec<String> = row.iter().map(|v| format!("{v:.6}")).collect();
        let _ = writeln!(out, "{}", line.join(" "));
    }
    Ok(out)
}
