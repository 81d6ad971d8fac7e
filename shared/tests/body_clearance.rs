//! The synthesised motion keeps the body out of the object where it only meant to touch it: the
//! deepest contact-mesh vertex inside the object, over every frame of the motion and its intended
//! object path, stays within the per-sequence gate (`body_in_object_mm`, 20 mm). Each prompt is
//! one that went through the object before, and the comment says where.

use glam::Vec3;
use interdreamer_core::body::{BodyModel, JOINT_NAMES};
use interdreamer_core::motion::{ObjectSpec, Rig, synthesize};
use interdreamer_core::object::ObjectModel;
use interdreamer_core::plan::plan_builtin;

const BODY: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

/// The gate's limit (metres).
const BODY_IN_OBJECT_M: f32 = 0.020;

/// Which vertices and frames a check looks at.
#[derive(Clone, Copy)]
struct Scope<'a> {
    /// SMPL parts by name prefix (`"left_hand"`, `"head"`): every part when empty.
    parts: &'a [&'a str],
    /// The kind of the step whose frames count: every frame when `None`.
    step: Option<&'a str>,
}

const EVERYWHERE: Scope<'static> = Scope {
    parts: &[],
    step: None,
};

const HANDS: &[&str] = &["left_hand", "right_hand", "left_wrist", "right_wrist"];

/// The deepest contact-mesh vertex inside the object over the synthesised motion of `text` and
/// its intended object path, within `scope`, with the SMPL part and frame where it is.
fn deepest(text: &str, scope: Scope<'_>) -> (f32, String) {
    let body = BodyModel::from_bytes(BODY).expect("body asset");
    let plan = plan_builtin(text).expect("plans");
    let path = format!(
        "{}/../static/assets/objects/{}.idob",
        env!("CARGO_MANIFEST_DIR"),
        plan.object_id()
    );
    let object = ObjectModel::builtin(plan.object_id(), &std::fs::read(path).expect("asset"))
        .expect("decodes");
    let rig = Rig::for_body(&body).expect("rig");
    let motion = synthesize(&plan, &rig, &ObjectSpec::from_model(&object), 1).expect("synthesises");
    let frames = match scope.step {
        Some(kind) => {
            let s = motion
                .steps
                .iter()
                .find(|s| s.kind == kind)
                .unwrap_or_else(|| panic!("`{text}` has no {kind} step"));
            s.start_frame..s.end_frame
        }
        None => 0..motion.poses.len(),
    };
    let labels = body.contact.part_labels();
    let aabb = object.mesh.aabb();
    let mut skinned = vec![Vec3::ZERO; body.contact.vertex_count()];
    let mut worst = (0.0f32, String::from("nowhere"));
    for f in frames {
        let joints = body.forward_kinematics(&motion.poses[f]);
        body.contact
            .skin_positions_into(&joints, &mut skinned)
            .expect("skins");
        let object_from_world = motion.intended_world_from_object[f].inverse();
        for (p, &label) in skinned.iter().zip(labels) {
            let part = JOINT_NAMES.get(usize::from(label)).copied().unwrap_or("-");
            if !scope.parts.is_empty() && !scope.parts.iter().any(|w| part.starts_with(w)) {
                continue;
            }
            let q = object_from_world.transform_point(*p);
            if q.cmplt(aabb.min).any() || q.cmpgt(aabb.max).any() {
                continue;
            }
            let depth = -object.signed_distance(q);
            if depth > worst.0 {
                worst = (depth, format!("{part}, frame {f}"));
            }
        }
    }
    worst
}

fn assert_clear(text: &str, scope: Scope<'_>) {
    let (depth, at) = deepest(text, scope);
    assert!(
        depth <= BODY_IN_OBJECT_M,
        "`{text}`: {:.1} mm inside the object ({at})",
        depth * 1e3
    );
}

/// Held by its sides, out of reach in the crouch: the hands were pulled towards the shoulders,
/// 56 mm into the box, and the thumb hung 22 mm into it for the whole carry.
#[test]
fn a_large_box_is_lifted_and_carried_with_the_hands_on_its_faces() {
    let hands = Scope {
        parts: HANDS,
        step: None,
    };
    assert_clear(
        "walk up to the large box, pick it up with both hands and carry it five steps forward",
        hands,
    );
}

/// Pressed low on its near face with the fingers up, the wrist bent past its limit and the
/// fingers went 8 to 9 cm into the carton.
#[test]
fn a_low_push_presses_the_palms_flat_on_the_face() {
    let hands = Scope {
        parts: HANDS,
        step: Some("push"),
    };
    assert_clear(
        "someone pushes the large carton forward along the floor",
        hands,
    );
}

/// A seat above the knees: sat on its middle, the sloping thighs went 5 cm through its front
/// edge; and turning round 29 cm from the edge swept the knees through it.
#[test]
fn a_high_seat_is_sat_on_near_its_edge_and_turned_at_clear_of_it() {
    assert_clear("A person sits on the white chair.", EVERYWHERE);
    assert_clear(
        "a person sits down on the wooden chair, waits a moment and gets up",
        EVERYWHERE,
    );
}

/// Lifted straight up from the chest, the small box went 11 cm through the head.
#[test]
fn an_object_lifted_overhead_passes_in_front_of_the_face() {
    let head = Scope {
        parts: &["head", "neck"],
        step: None,
    };
    assert_clear(
        "lift the small box with both hands, raise it above your head and put it down",
        head,
    );
}

/// Walking on after walking up to the box went straight through it.
#[test]
fn walking_on_past_the_object_goes_round_it() {
    let walk = Scope {
        parts: &[],
        step: Some("walk"),
    };
    assert_clear(
        "a person walks up to the large box, then walks forward three metres",
        walk,
    );
    assert_clear("kick the basketball forward and then walk after it", walk);
}
