//! Tests on the committed default body asset (static/assets/body.bin).

use glam::{Quat, Vec3};
use interdreamer_core::body::{
    BodyError, BodyModel, BodyPart, JOINT_COUNT, JOINT_NAMES, PARENTS, Pose, joint_index,
};
use interdreamer_core::rng::Rng;

const ASSET: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../static/assets/body.bin"
));

fn body() -> BodyModel {
    BodyModel::from_bytes(ASSET).expect("committed body asset decodes")
}

fn j(name: &str) -> usize {
    joint_index(name).expect("SMPL joint name")
}

fn random_pose(rng: &mut Rng, max_angle: f32) -> Pose {
    let mut pose = Pose::rest();
    for q in pose.local_rotations.iter_mut() {
        let axis = Vec3::new(
            rng.range_f32(-1.0, 1.0),
            rng.range_f32(-1.0, 1.0),
            rng.range_f32(-1.0, 1.0),
        )
        .try_normalize()
        .unwrap_or(Vec3::Y);
        *q = Quat::from_axis_angle(axis, rng.range_f32(-max_angle, max_angle));
    }
    pose.root_translation = Vec3::new(
        rng.range_f32(-2.0, 2.0),
        rng.range_f32(0.0, 1.0),
        rng.range_f32(-2.0, 2.0),
    );
    pose
}

#[test]
fn asset_has_expected_size_and_body_frame() {
    let b = body();
    assert!(
        (11_000..16_000).contains(&b.render.vertex_count()),
        "{}",
        b.render.vertex_count()
    );
    assert!((1_000..1_500).contains(&b.contact.vertex_count()));
    assert!(!b.render.uvs().is_empty());
    assert_eq!(b.render.rest_normals().len(), b.render.vertex_count());
    // Feet on the ground, a plausible adult height, pelvis on the vertical axis.
    let min_y = b
        .render
        .rest_positions()
        .iter()
        .map(|p| p.y)
        .fold(f32::MAX, f32::min);
    let max_y = b
        .render
        .rest_positions()
        .iter()
        .map(|p| p.y)
        .fold(f32::MIN, f32::max);
    assert!(min_y.abs() < 1e-3, "min y {min_y}");
    assert!((1.5..2.0).contains(&max_y), "height {max_y}");
    let pelvis = b.skeleton.rest_joints[0];
    assert!(pelvis.x.abs() < 1e-4 && pelvis.z.abs() < 1e-4);
    // Left is +X, the head is above the pelvis, the toes point +Z.
    assert!(b.skeleton.rest_joints[j("left_hip")].x > 0.03);
    assert!(b.skeleton.rest_joints[j("right_hip")].x < -0.03);
    assert!(b.skeleton.rest_joints[j("head")].y > pelvis.y + 0.4);
    assert!(b.skeleton.rest_joints[j("left_foot")].z > b.skeleton.rest_joints[j("left_ankle")].z);
}

#[test]
fn rest_pose_is_a_t_pose() {
    let b = body();
    let r = &b.skeleton.rest_joints;
    for (a, c) in [
        ("left_shoulder", "left_wrist"),
        ("right_shoulder", "right_wrist"),
    ] {
        let d = (r[j(c)] - r[j(a)]).normalize();
        assert!(
            d.x.abs() > 0.99,
            "{a}->{c} direction {d}: arms not horizontal"
        );
    }
    assert!(
        r[j("left_wrist")].x > r[j("left_elbow")].x
            && r[j("left_elbow")].x > r[j("left_shoulder")].x
    );
    // Legs point down.
    let leg = (r[j("left_ankle")] - r[j("left_hip")]).normalize();
    assert!(leg.y < -0.95, "leg direction {leg}");
}

#[test]
fn rest_pose_skins_to_rest_mesh_exactly() {
    let b = body();
    let fk = b.forward_kinematics(&Pose::rest());
    for (i, p) in fk.world_positions.iter().enumerate() {
        assert_eq!(*p, b.skeleton.rest_joints[i]);
    }
    for mesh in [&b.render, &b.contact] {
        let mut out = vec![Vec3::NAN; mesh.vertex_count()];
        mesh.skin_positions_into(&fk, &mut out).unwrap();
        assert_eq!(out.as_slice(), mesh.rest_positions());
        let mut normals = vec![Vec3::NAN; mesh.vertex_count()];
        mesh.skin_into(&fk, &mut out, &mut normals).unwrap();
        for (n, r) in normals.iter().zip(mesh.rest_normals()) {
            assert!((*n - *r).length() < 1e-6);
        }
    }
}

#[test]
fn skinning_rejects_wrong_buffer() {
    let b = body();
    let fk = b.forward_kinematics(&Pose::rest());
    let mut out = vec![Vec3::ZERO; b.contact.vertex_count() - 1];
    assert!(matches!(
        b.contact.skin_positions_into(&fk, &mut out),
        Err(BodyError::BufferSize { .. })
    ));
}

#[test]
fn bone_lengths_constant_under_random_poses() {
    let b = body();
    let offsets = b.skeleton.rest_bone_offsets();
    let mut rng = Rng::new(11);
    for _ in 0..50 {
        let pose = random_pose(&mut rng, 2.5);
        let fk = b.forward_kinematics(&pose);
        assert!(
            (fk.world_positions[0] - (b.skeleton.rest_joints[0] + pose.root_translation)).length()
                < 1e-6
        );
        for (i, parent) in PARENTS.iter().enumerate() {
            if let Some(p) = parent {
                let len = fk.world_positions[i].distance(fk.world_positions[*p]);
                assert!(
                    (len - offsets[i].length()).abs() < 1e-5,
                    "bone {}",
                    JOINT_NAMES[i]
                );
            }
        }
    }
}

#[test]
fn humanml3d_subset_is_first_22_joints() {
    let b = body();
    let mut rng = Rng::new(3);
    let fk = b.forward_kinematics(&random_pose(&mut rng, 1.0));
    let h = fk.humanml3d_positions();
    assert_eq!(h.len(), 22);
    assert_eq!(&h[..], &fk.world_positions[..22]);
}

#[test]
fn left_hand_sits_at_the_wrist_end_and_moves_with_it() {
    let b = body();
    let r = &b.skeleton.rest_joints;
    let wrist = r[j("left_wrist")];
    let elbow = r[j("left_elbow")];
    let axis = (wrist - elbow).normalize();
    let hand = b.render.coarse_part_vertices(BodyPart::LeftHand);
    assert!(hand.len() > 200, "{} left-hand vertices", hand.len());
    for &v in &hand {
        let p = b.render.rest_positions()[v as usize];
        // Beyond the wrist (a little slack for the wrist crease), within a hand's length.
        assert!((p - wrist).dot(axis) > -0.03, "vertex {v} before the wrist");
        assert!(p.distance(wrist) < 0.25, "vertex {v} far from the wrist");
    }
    // Bend the left wrist and move the body: vertices bound (almost) only to the hand chain
    // follow the wrist's rigid transform.
    let mut pose = Pose::rest();
    pose.local_rotations[j("left_elbow")] = Quat::from_rotation_y(0.8);
    pose.local_rotations[j("left_wrist")] = Quat::from_rotation_z(0.9);
    pose.root_translation = Vec3::new(0.3, 0.0, -0.5);
    let fk = b.forward_kinematics(&pose);
    let mut out = vec![Vec3::ZERO; b.render.vertex_count()];
    b.render.skin_positions_into(&fk, &mut out).unwrap();
    let hand_chain = [j("left_wrist") as u8, j("left_hand") as u8];
    let mut rigid = 0;
    for &v in &hand {
        let s = b.render.skin()[v as usize];
        let rest = b.render.rest_positions()[v as usize];
        let mut in_chain = 0.0;
        for (jj, w) in s.joints.iter().zip(s.weights) {
            if hand_chain.contains(jj) {
                in_chain += w;
            }
        }
        // Left-hand vertices moved with the wrist: their distance to the posed wrist is kept.
        let d_rest = rest.distance(wrist);
        let d_posed = out[v as usize].distance(fk.world_positions[j("left_wrist")]);
        assert!(
            (d_rest - d_posed).abs() < 0.02,
            "vertex {v}: {d_rest} vs {d_posed}"
        );
        if in_chain > 0.999 && s.joints.contains(&(j("left_wrist") as u8)) && s.weights[0] > 0.999 {
            let expected = fk.transform_point(s.joints[0] as usize, rest).unwrap();
            assert!(out[v as usize].distance(expected) < 1e-5);
            rigid += 1;
        }
    }
    assert!(rigid > 20, "only {rigid} rigid palm vertices");
}

#[test]
fn part_labels_partition_both_meshes() {
    let b = body();
    for mesh in [&b.render, &b.contact] {
        let mut counts = [0usize; JOINT_COUNT];
        for &l in mesh.part_labels() {
            counts[l as usize] += 1;
        }
        assert_eq!(counts.iter().sum::<usize>(), mesh.vertex_count());
        // Every SMPL part is present on the render mesh; the label follows the dominant weight.
        if mesh.vertex_count() > 5000 {
            for (i, c) in counts.iter().enumerate() {
                assert!(*c > 0, "part {} empty", JOINT_NAMES[i]);
            }
        }
        for (l, s) in mesh.part_labels().iter().zip(mesh.skin()) {
            assert_eq!(*l, s.joints[0]);
        }
    }
}

#[test]
fn coarse_parts_are_where_they_should_be() {
    let b = body();
    let m = &b.render;
    let r = &b.skeleton.rest_joints;
    let centroid = |part: BodyPart| {
        let v = m.coarse_part_vertices(part);
        assert!(!v.is_empty(), "{} empty", part.id());
        v.iter()
            .map(|&i| m.rest_positions()[i as usize])
            .sum::<Vec3>()
            / v.len() as f32
    };
    assert!(centroid(BodyPart::LeftHand).x > 0.6);
    assert!(centroid(BodyPart::RightHand).x < -0.6);
    assert!(centroid(BodyPart::LeftFoot).y < 0.12 && centroid(BodyPart::LeftFoot).x > 0.0);
    assert!(centroid(BodyPart::RightFoot).y < 0.12 && centroid(BodyPart::RightFoot).x < 0.0);
    assert!(centroid(BodyPart::Head).y > r[j("neck")].y);
    assert!(centroid(BodyPart::Back).z < r[j("spine2")].z);
    assert!((centroid(BodyPart::Pelvis) - r[0]).length() < 0.15);
    assert!(centroid(BodyPart::LeftShoulder).distance(r[j("left_shoulder")]) < 0.15);
    assert!(centroid(BodyPart::RightShoulder).distance(r[j("right_shoulder")]) < 0.15);
    // Hands and feet never overlap; some vertices (legs) are in no coarse part.
    let hands = BodyPart::LeftHand.bit() | BodyPart::RightHand.bit();
    let feet = BodyPart::LeftFoot.bit() | BodyPart::RightFoot.bit();
    assert!(
        m.coarse_masks()
            .iter()
            .all(|c| c & hands == 0 || c & feet == 0)
    );
    assert!(m.coarse_masks().contains(&0));
    // The contact mesh has every coarse part too.
    for p in BodyPart::ALL {
        assert!(
            !b.contact.coarse_part_vertices(p).is_empty(),
            "contact {}",
            p.id()
        );
        assert_eq!(BodyPart::from_id(p.id()), Some(p));
    }
}

#[test]
fn signed_distance_inside_torso_and_outside() {
    let b = body();
    let mut rng = Rng::new(5);
    let r = b.skeleton.rest_joints;
    for pose in [Pose::rest(), random_pose(&mut rng, 0.4)] {
        let fk = b.forward_kinematics(&pose);
        let sdf = b.posed_sdf(&fk).unwrap();
        for name in ["spine1", "spine2", "spine3", "pelvis"] {
            let p = fk.world_positions[j(name)];
            assert!(
                sdf.signed_distance(p) < -0.03,
                "{name}: {}",
                sdf.signed_distance(p)
            );
        }
        // 5 cm out along the outward normal from many contact-mesh vertices.
        let mut posed = vec![Vec3::ZERO; b.contact.vertex_count()];
        let mut normals = vec![Vec3::ZERO; b.contact.vertex_count()];
        b.contact.skin_into(&fk, &mut posed, &mut normals).unwrap();
        let mut checked = 0;
        let mut near_exact = 0;
        for (v, (p, n)) in posed.iter().zip(&normals).enumerate().step_by(3) {
            // Skip creases (armpits, crotch, between fingers), where 5 cm out meets another limb.
            let q = *p + *n * 0.05;
            let d = sdf.signed_distance(q);
            let label = b.contact.part_labels()[v] as usize;
            // The belly and lower back (spine1, spine2): away from the arms and thighs.
            let torso = ["spine1", "spine2"].iter().any(|t| j(t) == label);
            if torso && n.y.abs() < 0.5 {
                // Outside, and no farther than 5 cm (less in concave places: navel, lower back).
                assert!(d > 0.02 && d < 0.0501, "vertex {v}: {d}");
                checked += 1;
                if d > 0.045 {
                    near_exact += 1;
                }
            }
        }
        assert!(checked > 20, "{checked} torso points checked");
        assert!(
            near_exact * 10 > checked * 8,
            "{near_exact} of {checked} within 5 mm of 5 cm"
        );
        // Far away is positive and about right.
        let far = fk.world_positions[0] + Vec3::new(0.0, 0.0, 3.0);
        assert!(sdf.signed_distance(far) > 2.5);
    }
    // Rest-pose torso: a point in front of the belly, 5 cm outside.
    let sdf = b.posed_sdf(&b.forward_kinematics(&Pose::rest())).unwrap();
    let front = b
        .contact
        .rest_positions()
        .iter()
        .filter(|p| (p.y - r[j("spine1")].y).abs() < 0.03 && p.x.abs() < 0.03)
        .map(|p| p.z)
        .fold(f32::MIN, f32::max);
    let q = Vec3::new(0.0, r[j("spine1")].y, front + 0.05);
    let d = sdf.signed_distance(q);
    // The chosen vertex is within 3 cm of the query laterally, so the distance is 4-6 cm.
    assert!((0.035..0.06).contains(&d), "{d}");
}

#[test]
fn encode_decode_is_deterministic() {
    let b = body();
    let bytes = b.to_bytes().unwrap();
    let again = BodyModel::from_bytes(&bytes).unwrap();
    assert_eq!(again.to_bytes().unwrap(), bytes);
    for (a, c) in again
        .render
        .rest_positions()
        .iter()
        .zip(b.render.rest_positions())
    {
        assert!(a.distance(*c) < 1e-4);
    }
}

#[test]
fn decoder_rejects_truncated_and_corrupted_bytes() {
    assert!(BodyModel::from_bytes(&[]).is_err());
    assert_eq!(
        BodyModel::from_bytes(b"NOTABODYxxxxxxxx"),
        Err(BodyError::BadMagic)
    );
    let mut rng = Rng::new(99);
    for _ in 0..60 {
        let cut = rng.below(ASSET.len());
        assert!(
            BodyModel::from_bytes(&ASSET[..cut]).is_err(),
            "truncated at {cut}"
        );
    }
    for _ in 0..60 {
        let mut bad = ASSET.to_vec();
        let at = rng.below(bad.len());
        bad[at] ^= 1 << rng.below(8);
        assert!(BodyModel::from_bytes(&bad).is_err(), "bit flip at {at}");
    }
    let mut version = ASSET.to_vec();
    version[8] = 9;
    assert!(matches!(
        BodyModel::from_bytes(&version),
        Err(BodyError::UnsupportedVersion(9))
    ));
    let mut extra = ASSET.to_vec();
    extra.push(0);
    assert!(BodyModel::from_bytes(&extra).is_err());
}

/// The posed-body SDF, re-posed frame after frame with `update`, agrees with an independent
/// build of the same posed mesh (parry3d's oriented `TriMesh`, the same pseudo-normal rule) on
/// distance and on inside/outside, for points near and inside the surface.
#[test]
fn reposed_body_sdf_agrees_with_parry_on_distance_and_sign() {
    use parry3d::query::PointQuery;
    use parry3d::shape::{TriMesh, TriMeshFlags};
    let b = body();
    let mut rng = Rng::new(11);
    let tris: Vec<[u32; 3]> = b
        .contact
        .indices()
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let mut posed = vec![Vec3::ZERO; b.contact.vertex_count()];
    let mut sdf: Option<interdreamer_core::body::BodySdf> = None;
    let (mut compared, mut inside, mut sign_differs) = (0usize, 0usize, 0usize);
    for frame in 0..6 {
        let pose = if frame == 0 {
            Pose::rest()
        } else {
            random_pose(&mut rng, 0.5)
        };
        let fk = b.forward_kinematics(&pose);
        b.contact.skin_positions_into(&fk, &mut posed).unwrap();
        let sdf = match sdf.as_mut() {
            Some(s) => {
                s.update(&posed).unwrap();
                s
            }
            None => sdf.insert(
                interdreamer_core::body::BodySdf::new(posed.clone(), b.contact.indices()).unwrap(),
            ),
        };
        let reference =
            TriMesh::with_flags(posed.clone(), tris.clone(), TriMeshFlags::ORIENTED).unwrap();
        for _ in 0..400 {
            // A point within 6 cm of a random posed vertex: near, on and inside the surface.
            let v = posed[rng.below(posed.len())];
            let p = v + Vec3::new(
                rng.range_f32(-0.06, 0.06),
                rng.range_f32(-0.06, 0.06),
                rng.range_f32(-0.06, 0.06),
            );
            let proj = reference.project_local_point(p, false);
            let want = proj.point.distance(p);
            let got = sdf.signed_distance(p);
            assert!(
                (got.abs() - want).abs() < 1e-5,
                "frame {frame}, {p}: {got} against {want}"
            );
            compared += 1;
            inside += usize::from(proj.is_inside);
            if sdf.contains(p) != proj.is_inside {
                sign_differs += 1;
            }
        }
    }
    // Only points within rounding of a tie between two features, or in a fold of the skin
    // (where the winding test of `contains` is the right answer), may disagree.
    assert!(
        sign_differs <= compared / 500,
        "{sign_differs} of {compared} signs differ"
    );
    assert!(
        inside > compared / 10,
        "only {inside} of {compared} points inside"
    );
}
