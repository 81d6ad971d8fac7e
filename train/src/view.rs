//! A text summary of a sequence, one line per shown frame.

use std::fmt::Write;

use crate::sequence::HoiSequence;

/// The summary: a header, then every `every`-th frame's pelvis translation, object position and
/// height, object tilt from upright (degrees) and contact counts.
pub fn summary(seq: &HoiSequence, every: usize) -> String {
    let mut s = String::new();
    let i = &seq.info;
    let _ = writeln!(
        s,
        "{} [{}] {} × {} · split {} ({}) · {} frames at {} fps\nprompt: {}",
        i.id, i.format, i.category, i.action, i.split, i.holdout, i.frames, i.fps, i.prompt
    );
    let _ = writeln!(
        s,
        "frame   root_x  root_y  root_z    obj_x   obj_y   obj_z  tilt°  human_v  obj_pts"
    );
    for f in (0..seq.poses.len()).step_by(every.max(1)) {
        let (Some(p), Some(o)) = (seq.poses.get(f), seq.world_from_object.get(f)) else {
            break;
        };
        let up = o.transform_vector(glam::Vec3::Y).y.clamp(-1.0, 1.0);
        let tilt = libm::acosf(up).to_degrees();
        let hv = seq.human_contacts.get(f).map_or(0, Vec::len);
        let op = seq.object_contacts.get(f).map_or(0, Vec::len);
        let r = p.root_translation;
        let t = o.translation;
        let _ = writeln!(
            s,
            "{f:5} {:8.3}{:8.3}{:8.3} {:8.3}{:8.3}{:8.3} {tilt:6.1} {hv:8} {op:8}",
            r.x, r.y, r.z, t.x, t.y, t.z
        );
    }
    s
}
