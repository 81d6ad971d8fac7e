//! Scene geometry the renderer draws: indexed, lit triangle meshes with per-vertex colour.

use glam::Vec3;
use interdreamer_core::body::{BodyError, BodyModel, JOINT_COUNT, PARENTS, Pose};
use interdreamer_core::geometry::{RigidTransform, TriMesh};

/// A vertex as the GPU sees it: position, normal and linear RGB colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub color: [f32; 3],
}

/// An indexed triangle mesh ready to upload.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl MeshData {
    /// Axis-aligned bounds of the vertices, or `None` when empty.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = Vec3::from(self.vertices.first()?.position);
        Some(self.vertices.iter().fold((first, first), |(lo, hi), v| {
            let p = Vec3::from(v.position);
            (lo.min(p), hi.max(p))
        }))
    }

    /// Adds `other`'s triangles to this mesh (its indices shifted past this mesh's vertices).
    pub fn append(&mut self, other: &MeshData) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.indices.extend(other.indices.iter().map(|i| base + i));
    }
}

/// A UV sphere of `radius` at `centre`, `rings` × `segments` quads, one colour.
pub fn sphere(centre: Vec3, radius: f32, rings: u32, segments: u32, color: [f32; 3]) -> MeshData {
    let rings = rings.max(2);
    let segments = segments.max(3);
    let mut mesh = MeshData::default();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            mesh.vertices.push(Vertex {
                position: (centre + radius * n).into(),
                normal: n.into(),
                color,
            });
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            mesh.indices
                .extend_from_slice(&[a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    mesh
}

/// How the body is coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyColoring {
    /// One warm skin tone.
    Skin,
    /// The debug view: one colour per SMPL part (24 distinct hues).
    Parts,
}

/// Linear RGB skin tone of the body.
pub const SKIN: [f32; 3] = [0.80, 0.45, 0.30];

/// A distinct colour for each of the 24 SMPL parts (golden-angle hues, alternating lightness).
pub fn part_color(part: usize) -> [f32; 3] {
    let hue = (part as f32 * 0.618_034).fract() * 6.0;
    let value = if part.is_multiple_of(2) { 0.85 } else { 0.55 };
    let x = 1.0 - (hue % 2.0 - 1.0).abs();
    let (r, g, b) = match hue as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    let lift = 0.15;
    [
        value * (lift + (1.0 - lift) * r),
        value * (lift + (1.0 - lift) * g),
        value * (lift + (1.0 - lift) * b),
    ]
}

/// Per-vertex colours of the body's render mesh.
fn body_colors(model: &BodyModel, coloring: BodyColoring) -> Vec<[f32; 3]> {
    let labels = model.render.part_labels();
    (0..model.render.vertex_count())
        .map(|i| match coloring {
            BodyColoring::Skin => SKIN,
            BodyColoring::Parts => {
                part_color(labels.get(i).map_or(0, |&l| usize::from(l) % JOINT_COUNT))
            }
        })
        .collect()
}

/// Skins the body's render mesh into reusable buffers, once per displayed frame.
#[derive(Debug, Clone)]
pub struct BodySkinner {
    colors: Vec<[f32; 3]>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    vertices: Vec<Vertex>,
}

impl BodySkinner {
    /// Buffers sized for `model`'s render mesh, coloured by `coloring`.
    pub fn new(model: &BodyModel, coloring: BodyColoring) -> Self {
        let n = model.render.vertex_count();
        Self {
            colors: body_colors(model, coloring),
            positions: vec![Vec3::ZERO; n],
            normals: vec![Vec3::ZERO; n],
            vertices: Vec::with_capacity(n),
        }
    }

    /// The render mesh's vertices (world frame) in `pose`, in the mesh's vertex order.
    pub fn skin(&mut self, model: &BodyModel, pose: &Pose) -> Result<&[Vertex], BodyError> {
        let n = model.render.vertex_count();
        if self.colors.len() != n {
            return Err(BodyError::BufferSize {
                expected: n,
                actual: self.colors.len(),
            });
        }
        self.positions.resize(n, Vec3::ZERO);
        self.normals.resize(n, Vec3::ZERO);
        let joints = model.forward_kinematics(pose);
        model
            .render
            .skin_into(&joints, &mut self.positions, &mut self.normals)?;
        self.vertices.clear();
        self.vertices.extend(
            self.positions
                .iter()
                .zip(&self.normals)
                .zip(&self.colors)
                .map(|((p, nrm), color)| Vertex {
                    position: p.to_array(),
                    normal: nrm.to_array(),
                    color: *color,
                }),
        );
        Ok(&self.vertices)
    }
}

/// The body's render mesh skinned to `pose`, coloured.
pub fn body_mesh(
    model: &BodyModel,
    pose: &Pose,
    coloring: BodyColoring,
) -> Result<MeshData, BodyError> {
    let mut skinner = BodySkinner::new(model, coloring);
    let vertices = skinner.skin(model, pose)?.to_vec();
    Ok(MeshData {
        vertices,
        indices: model.render.indices().to_vec(),
    })
}

/// An object's flat-shaded triangles in the object frame, placed anew each displayed frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectShape {
    positions_in_object: Vec<Vec3>,
    normals_in_object: Vec<Vec3>,
    color: [f32; 3],
}

impl ObjectShape {
    /// The flat-shaded triangles of `mesh` (object frame), all in `color`.
    pub fn new(mesh: &TriMesh, color: [f32; 3]) -> Self {
        let (positions_in_object, normals_in_object) = mesh.flat_shaded();
        Self {
            positions_in_object,
            normals_in_object,
            color,
        }
    }

    /// Number of vertices (three a triangle).
    pub fn vertex_count(&self) -> usize {
        self.positions_in_object.len()
    }

    /// The vertices in the world frame when the object is at `world_from_object`.
    pub fn vertices_at(&self, world_from_object: &RigidTransform) -> Vec<Vertex> {
        self.positions_in_object
            .iter()
            .zip(&self.normals_in_object)
            .map(|(p, n)| Vertex {
                position: world_from_object.transform_point(*p).to_array(),
                normal: world_from_object.transform_vector(*n).to_array(),
                color: self.color,
            })
            .collect()
    }

    /// The mesh to upload when the object is at `world_from_object`.
    pub fn mesh_at(&self, world_from_object: &RigidTransform) -> MeshData {
        let vertices = self.vertices_at(world_from_object);
        let indices = (0..vertices.len() as u32).collect();
        MeshData { vertices, indices }
    }
}

/// An object mesh, flat shaded, placed by `world_from_object`.
pub fn object_mesh(
    mesh: &TriMesh,
    world_from_object: &RigidTransform,
    color: [f32; 3],
) -> MeshData {
    ObjectShape::new(mesh, color).mesh_at(world_from_object)
}

/// Linear RGB of the skeleton overlay (drawn unlit, over the body).
pub const SKELETON_COLOR: [f32; 3] = [0.05, 0.85, 0.15];
/// Linear RGB of the pelvis trajectory strip on the ground.
pub const TRAJECTORY_COLOR: [f32; 3] = [0.95, 0.75, 0.05];
/// Linear RGB of the object's centre path on the ground (beside the pelvis trajectory).
pub const OBJECT_TRAJECTORY_COLOR: [f32; 3] = [0.10, 0.75, 0.85];
/// Linear RGB of the body's contact vertices (red, as in the paper's figures).
pub const HUMAN_CONTACT_COLOR: [f32; 3] = [1.0, 0.02, 0.02];
/// Linear RGB of the object's contact points (blue, as in the paper's figures).
pub const OBJECT_CONTACT_COLOR: [f32; 3] = [0.0, 0.08, 1.0];
/// Half the edge of the cube drawn at each contact point, metres.
const CONTACT_POINT_HALF_SIZE: f32 = 0.007;
/// Half the edge of the cube drawn at each joint, metres.
const JOINT_HALF_SIZE: f32 = 0.022;
/// Half the thickness of the bar drawn along each bone, metres.
const BONE_HALF_WIDTH: f32 = 0.009;
/// Vertices of one box of [`oriented_box`] (four per face, flat normals).
const BOX_VERTICES: usize = 24;

/// Appends a box of square cross-section `2 * half_width` whose axis runs from `a` to `b`
/// (world frame), flat shaded in `color`. A zero-length axis gives a box along y.
fn oriented_box(mesh: &mut MeshData, a: Vec3, b: Vec3, half_width: f32, color: [f32; 3]) {
    let axis = (b - a).try_normalize().unwrap_or(Vec3::Y);
    let helper = if axis.y.abs() < 0.9 { Vec3::Y } else { Vec3::X };
    let u = axis.cross(helper).try_normalize().unwrap_or(Vec3::X) * half_width;
    let v = axis.cross(u).try_normalize().unwrap_or(Vec3::Z) * half_width;
    // Corner k: bit 0 picks the end (a or b), bit 1 the sign of u, bit 2 the sign of v.
    let corner = |k: u32| {
        let end = if k & 1 == 0 { a } else { b };
        let su = if k & 2 == 0 { -1.0 } else { 1.0 };
        let sv = if k & 4 == 0 { -1.0 } else { 1.0 };
        end + su * u + sv * v
    };
    let unit = |w: Vec3| w.try_normalize().unwrap_or(Vec3::Y);
    // Each face: its four corners in order around it, and its outward normal.
    let faces: [([u32; 4], Vec3); 6] = [
        ([0, 4, 6, 2], -axis),
        ([1, 3, 7, 5], axis),
        ([0, 1, 5, 4], unit(-u)),
        ([2, 6, 7, 3], unit(u)),
        ([0, 2, 3, 1], unit(-v)),
        ([4, 5, 7, 6], unit(v)),
    ];
    for (corners, normal) in faces {
        let base = mesh.vertices.len() as u32;
        for k in corners {
            mesh.vertices.push(Vertex {
                position: corner(k).to_array(),
                normal: normal.to_array(),
                color,
            });
        }
        mesh.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
}

/// The skeleton overlay for world-frame joint positions: a small cube at each of the 24 joints
/// and a thin bar along each of the 23 bones. The vertex count never changes, so the page can
/// move it with a buffer write each frame.
pub fn skeleton_mesh(joints_in_world: &[Vec3; JOINT_COUNT], color: [f32; 3]) -> MeshData {
    let mut mesh = MeshData::default();
    for p in joints_in_world {
        let h = Vec3::Y * JOINT_HALF_SIZE;
        oriented_box(&mut mesh, *p - h, *p + h, JOINT_HALF_SIZE, color);
    }
    for (child, parent) in PARENTS.iter().enumerate() {
        if let (Some(parent), Some(c)) = (parent, joints_in_world.get(child))
            && let Some(p) = joints_in_world.get(*parent)
        {
            oriented_box(&mut mesh, *p, *c, BONE_HALF_WIDTH, color);
        }
    }
    mesh
}

/// The contact overlay of one frame: a small cube at each touching body vertex (in
/// [`HUMAN_CONTACT_COLOR`]) and at each touching object point (in [`OBJECT_CONTACT_COLOR`]),
/// all in the world frame. Non-finite points are skipped.
pub fn contact_points_mesh(human_in_world: &[Vec3], object_in_world: &[Vec3]) -> MeshData {
    let mut mesh = MeshData::default();
    let h = Vec3::Y * CONTACT_POINT_HALF_SIZE;
    for (points, color) in [
        (human_in_world, HUMAN_CONTACT_COLOR),
        (object_in_world, OBJECT_CONTACT_COLOR),
    ] {
        for p in points.iter().filter(|p| p.is_finite()) {
            oriented_box(&mut mesh, *p - h, *p + h, CONTACT_POINT_HALF_SIZE, color);
        }
    }
    mesh
}

/// Number of vertices of every [`skeleton_mesh`].
pub const SKELETON_VERTEX_COUNT: usize = (2 * JOINT_COUNT - 1) * BOX_VERTICES;

/// Points closer than this to the last kept one are dropped from a trajectory, metres.
const TRAJECTORY_MIN_SPACING: f32 = 0.01;

/// A flat strip `width` wide on the ground (at height `lift`) along the ground projection of
/// `path_in_world` (e.g. the pelvis in each frame). Standing still adds nothing; fewer than
/// two distinct ground points give an empty mesh.
pub fn trajectory_strip(
    path_in_world: &[Vec3],
    width: f32,
    lift: f32,
    color: [f32; 3],
) -> MeshData {
    let mut points: Vec<Vec3> = Vec::new();
    for p in path_in_world.iter().filter(|p| p.is_finite()) {
        let ground = Vec3::new(p.x, lift, p.z);
        if points
            .last()
            .is_none_or(|last| last.distance(ground) >= TRAJECTORY_MIN_SPACING)
        {
            points.push(ground);
        }
    }
    let mut mesh = MeshData::default();
    if points.len() < 2 {
        return mesh;
    }
    let half = 0.5 * width.abs();
    let mut side = Vec3::X;
    for (i, p) in points.iter().enumerate() {
        let before = points.get(i.wrapping_sub(1)).unwrap_or(p);
        let after = points.get(i + 1).unwrap_or(p);
        if let Some(dir) = (*after - *before).try_normalize() {
            side = Vec3::new(-dir.z, 0.0, dir.x);
        }
        for s in [-1.0, 1.0] {
            mesh.vertices.push(Vertex {
                position: (*p + s * half * side).to_array(),
                normal: Vec3::Y.to_array(),
                color,
            });
        }
    }
    for i in 0..points.len() as u32 - 1 {
        let a = 2 * i;
        mesh.indices
            .extend_from_slice(&[a, a + 1, a + 2, a + 1, a + 3, a + 2]);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body() -> BodyModel {
        BodyModel::from_bytes(include_bytes!("../../static/assets/body.bin")).unwrap()
    }

    #[test]
    fn the_rest_body_stands_on_the_ground_and_is_person_sized() {
        let mesh = body_mesh(&body(), &Pose::rest(), BodyColoring::Skin).unwrap();
        let (lo, hi) = mesh.bounds().unwrap();
        assert!(lo.y.abs() < 0.02, "{lo}");
        assert!(hi.y > 1.5 && hi.y < 2.0, "{hi}");
        // T-pose: the arm span is about the height.
        assert!(hi.x - lo.x > 1.2, "{lo} {hi}");
        assert!(mesh.vertices.iter().all(|v| v.color == SKIN));
        assert!(
            mesh.indices
                .iter()
                .all(|&i| (i as usize) < mesh.vertices.len())
        );
    }

    #[test]
    fn the_parts_view_uses_many_distinct_colours() {
        let mesh = body_mesh(&body(), &Pose::rest(), BodyColoring::Parts).unwrap();
        let mut colours: Vec<[u32; 3]> = mesh
            .vertices
            .iter()
            .map(|v| v.color.map(|c| (c * 1000.0) as u32))
            .collect();
        colours.sort_unstable();
        colours.dedup();
        assert_eq!(colours.len(), JOINT_COUNT);
        let distinct: std::collections::HashSet<[u32; 3]> = (0..JOINT_COUNT)
            .map(|p| part_color(p).map(|c| (c * 1000.0) as u32))
            .collect();
        assert_eq!(distinct.len(), JOINT_COUNT);
    }

    #[test]
    fn the_skinner_follows_the_pose_and_reuses_its_buffers() {
        let model = body();
        let mut skinner = BodySkinner::new(&model, BodyColoring::Skin);
        let rest = skinner.skin(&model, &Pose::rest()).unwrap().to_vec();
        assert_eq!(
            rest,
            body_mesh(&model, &Pose::rest(), BodyColoring::Skin)
                .unwrap()
                .vertices
        );
        let mut moved = Pose::rest();
        moved.root_translation = Vec3::new(0.0, 0.0, 1.5);
        let shifted = skinner.skin(&model, &moved).unwrap();
        assert_eq!(shifted.len(), rest.len());
        for (a, b) in rest.iter().zip(shifted) {
            let d = Vec3::from(b.position) - Vec3::from(a.position);
            assert!((d - Vec3::new(0.0, 0.0, 1.5)).length() < 1e-4, "{d}");
            assert_eq!(a.normal, b.normal);
        }
        // A bent knee moves the shin and foot but not the head.
        let mut bent = Pose::rest();
        bent.local_rotations[4] = glam::Quat::from_rotation_x(1.2);
        let bent = skinner.skin(&model, &bent).unwrap();
        let moved_count = rest
            .iter()
            .zip(bent)
            .filter(|(a, b)| (Vec3::from(a.position) - Vec3::from(b.position)).length() > 0.05)
            .count();
        assert!(
            moved_count > 100 && moved_count < rest.len() / 4,
            "{moved_count}"
        );
        let top = |v: &[Vertex]| v.iter().map(|v| v.position[1]).fold(f32::MIN, f32::max);
        assert!((top(&rest) - top(bent)).abs() < 1e-4);
    }

    #[test]
    fn an_object_shape_is_placed_anew_by_each_transform() {
        let tri = TriMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]).unwrap();
        let shape = ObjectShape::new(&tri, [0.0, 0.0, 1.0]);
        assert_eq!(shape.vertex_count(), 3);
        let turned = RigidTransform {
            rotation: glam::Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            translation: Vec3::new(0.0, 0.0, 2.0),
        };
        let v = shape.vertices_at(&turned);
        // x turns into -z about y.
        assert!((Vec3::from(v[1].position) - Vec3::new(0.0, 0.0, 1.0)).length() < 1e-6);
        assert!((Vec3::from(v[0].normal) - Vec3::X).length() < 1e-6);
        let again = shape.vertices_at(&RigidTransform::IDENTITY);
        assert_eq!(again[1].position, [1.0, 0.0, 0.0]);
    }

    #[test]
    fn objects_are_placed_by_their_transform() {
        let tri = TriMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]).unwrap();
        let world_from_object = RigidTransform::from_translation(Vec3::new(2.0, 0.0, 0.0));
        let m = object_mesh(&tri, &world_from_object, [1.0, 0.0, 0.0]);
        assert_eq!(m.vertices.len(), 3);
        assert_eq!(m.vertices[1].position, [3.0, 0.0, 0.0]);
        assert!((Vec3::from(m.vertices[0].normal) - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn sphere_is_closed_and_unit_normals_point_outwards() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        let m = sphere(c, 0.5, 8, 12, [1.0; 3]);
        assert_eq!(m.indices.len(), 8 * 12 * 6);
        assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
        for v in &m.vertices {
            let p = Vec3::from(v.position);
            let n = Vec3::from(v.normal);
            assert!((n.length() - 1.0).abs() < 1e-5);
            assert!(((p - c).length() - 0.5).abs() < 1e-5);
            assert!((p - c).normalize().dot(n) > 0.999);
        }
    }

    #[test]
    fn the_skeleton_has_a_box_per_joint_and_bone_around_the_joints() {
        let model = body();
        let joints = model.forward_kinematics(&Pose::rest()).world_positions;
        let mesh = skeleton_mesh(&joints, SKELETON_COLOR);
        assert_eq!(mesh.vertices.len(), SKELETON_VERTEX_COUNT);
        assert_eq!(mesh.indices.len(), (2 * JOINT_COUNT - 1) * 36);
        assert!(
            mesh.indices
                .iter()
                .all(|&i| (i as usize) < mesh.vertices.len())
        );
        let (lo, hi) = mesh.bounds().unwrap();
        for j in &joints {
            assert!(
                j.cmpge(lo).all() && j.cmple(hi).all(),
                "{j} outside {lo}..{hi}"
            );
        }
        // Every vertex is within a box's reach of some joint or bone: nothing is flung away.
        let reach = JOINT_HALF_SIZE * 2.0;
        for v in &mesh.vertices {
            let p = Vec3::from(v.position);
            let near = PARENTS.iter().enumerate().any(|(c, parent)| {
                let a = joints[parent.unwrap_or(c)];
                let b = joints[c];
                let t = ((p - a).dot(b - a) / (b - a).length_squared().max(1e-12)).clamp(0.0, 1.0);
                (a + t * (b - a)).distance(p) < reach
            });
            assert!(near, "{p}");
            assert!((Vec3::from(v.normal).length() - 1.0).abs() < 1e-4);
        }
        // Moving the body moves the skeleton with it; the vertex count stays.
        let mut moved = Pose::rest();
        moved.root_translation = Vec3::new(1.0, 0.0, 2.0);
        let joints2 = model.forward_kinematics(&moved).world_positions;
        let mesh2 = skeleton_mesh(&joints2, SKELETON_COLOR);
        assert_eq!(mesh2.vertices.len(), mesh.vertices.len());
        let d = Vec3::from(mesh2.vertices[0].position) - Vec3::from(mesh.vertices[0].position);
        assert!((d - Vec3::new(1.0, 0.0, 2.0)).length() < 1e-4, "{d}");
    }

    #[test]
    fn a_box_faces_point_outwards() {
        let mut mesh = MeshData::default();
        let (a, b) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0));
        oriented_box(&mut mesh, a, b, 0.1, [1.0; 3]);
        assert_eq!(mesh.vertices.len(), BOX_VERTICES);
        let centre = 0.5 * (a + b);
        for tri in mesh.indices.chunks(3) {
            let [p0, p1, p2] =
                [0, 1, 2].map(|k| Vec3::from(mesh.vertices[tri[k] as usize].position));
            let n = Vec3::from(mesh.vertices[tri[0] as usize].normal);
            assert!(n.dot((p0 + p1 + p2) / 3.0 - centre) > 0.0);
            // Winding agrees with the normal (counter-clockwise seen from outside).
            assert!((p1 - p0).cross(p2 - p0).dot(n) > 0.0, "{tri:?}");
        }
    }

    #[test]
    fn contact_points_are_red_cubes_on_the_body_and_blue_cubes_on_the_object() {
        let human = [Vec3::new(0.1, 1.0, 0.2), Vec3::new(0.3, 1.1, 0.2)];
        let object = [Vec3::new(0.2, 1.0, 0.4), Vec3::NAN];
        let mesh = contact_points_mesh(&human, &object);
        // Three finite points, one box each.
        assert_eq!(mesh.vertices.len(), 3 * BOX_VERTICES);
        assert_eq!(mesh.indices.len(), 3 * 36);
        assert!(
            mesh.indices
                .iter()
                .all(|&i| (i as usize) < mesh.vertices.len())
        );
        for (k, centre) in human.iter().chain(&object[..1]).enumerate() {
            let cube = &mesh.vertices[k * BOX_VERTICES..(k + 1) * BOX_VERTICES];
            let color = if k < 2 {
                HUMAN_CONTACT_COLOR
            } else {
                OBJECT_CONTACT_COLOR
            };
            assert!(cube.iter().all(|v| v.color == color), "cube {k}");
            for v in cube {
                let d = Vec3::from(v.position) - *centre;
                assert!(
                    d.abs().max_element() <= CONTACT_POINT_HALF_SIZE + 1e-6,
                    "{d}"
                );
            }
        }
        assert!(contact_points_mesh(&[], &[]).vertices.is_empty());
    }

    #[test]
    fn appending_meshes_keeps_each_triangle_on_its_own_vertices() {
        let mut a = sphere(Vec3::ZERO, 1.0, 2, 3, [1.0; 3]);
        let b = sphere(Vec3::X * 5.0, 1.0, 2, 3, [0.0; 3]);
        let (na, ia) = (a.vertices.len(), a.indices.len());
        a.append(&b);
        assert_eq!(a.vertices.len(), na + b.vertices.len());
        for (k, i) in a.indices[ia..].iter().enumerate() {
            assert_eq!(a.vertices[*i as usize], b.vertices[b.indices[k] as usize]);
        }
    }

    #[test]
    fn the_trajectory_strip_lies_on_the_ground_along_the_path() {
        let path: Vec<Vec3> = (0..50)
            .map(|i| Vec3::new(0.0, 0.9, (i.min(40) as f32) * 0.05))
            .collect();
        let strip = trajectory_strip(&path, 0.04, 0.01, TRAJECTORY_COLOR);
        // Standing still at the end adds no points: 41 distinct points, 2 vertices each.
        assert_eq!(strip.vertices.len(), 82);
        assert_eq!(strip.indices.len(), 40 * 6);
        assert!(
            strip
                .indices
                .iter()
                .all(|&i| (i as usize) < strip.vertices.len())
        );
        for pair in strip.vertices.chunks(2) {
            let (a, b) = (Vec3::from(pair[0].position), Vec3::from(pair[1].position));
            assert!((a.y - 0.01).abs() < 1e-6 && (b.y - 0.01).abs() < 1e-6);
            assert!((a.distance(b) - 0.04).abs() < 1e-5);
            // Across the walk (along z): the strip's width is along x, centred on the path.
            assert!((a.x + b.x).abs() < 1e-6 && (a.z - b.z).abs() < 1e-6);
        }
        let (lo, hi) = strip.bounds().unwrap();
        assert!(lo.z.abs() < 1e-6 && (hi.z - 2.0).abs() < 1e-5, "{lo} {hi}");
        // Upward faces, so the ground-lit shader shows them.
        for tri in strip.indices.chunks(3) {
            let [p0, p1, p2] =
                [0, 1, 2].map(|k| Vec3::from(strip.vertices[tri[k] as usize].position));
            assert!((p1 - p0).cross(p2 - p0).y > 0.0, "{tri:?}");
        }
        assert!(
            trajectory_strip(&[Vec3::ONE; 10], 0.04, 0.0, TRAJECTORY_COLOR)
                .vertices
                .is_empty()
        );
        assert!(
            trajectory_strip(&[Vec3::NAN, Vec3::ZERO], 0.04, 0.0, TRAJECTORY_COLOR)
                .vertices
                .is_empty()
        );
    }
}
