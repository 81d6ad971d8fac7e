//! Contact labels: which contact-mesh vertices of the body and which surface samples of the
//! object touch in a frame. One rule serves training labels, generated sequences and metrics:
//! a body vertex touches when its signed distance to the object (negative inside) is at most the
//! radius, and an object sample touches when it is within the radius of a touching vertex (the
//! body's surface is taken at its contact-mesh vertices, so labelling needs no distance field of
//! the posed body).

use glam::Vec3;

use crate::body::{BodyError, BodyModel, Pose};
use crate::geometry::RigidTransform;
use crate::object::ObjectModel;
use crate::sequence::FrameContacts;

/// The radius of stored contact labels (training data and generated sequences), metres.
pub const CONTACT_RADIUS_M: f32 = 0.02;

/// Whether a point `signed_distance_m` from a surface (negative inside) touches it at `radius_m`.
pub fn touches(signed_distance_m: f32, radius_m: f32) -> bool {
    signed_distance_m <= radius_m
}

/// Labels the frames of one body and one object, with reusable buffers.
pub struct ContactLabeller<'a> {
    body: &'a BodyModel,
    object: &'a ObjectModel,
    radius_m: f32,
    /// The contact mesh of the last skinned frame (world frame).
    skinned: Vec<Vec3>,
    /// The object's bounding box grown by the radius (object frame): only vertices inside it
    /// can touch.
    lo_in_object: Vec3,
    hi_in_object: Vec3,
    samples: SampleGrid,
    /// Per surface sample, whether the frame being labelled touches it.
    marked: Vec<bool>,
}

/// The object's surface samples bucketed in a uniform grid (object frame), so that the samples
/// near a touching vertex are found without a scan of all of them.
struct SampleGrid {
    origin: Vec3,
    cell: f32,
    dims: [usize; 3],
    /// Samples of cell `c` are `ids[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    ids: Vec<u32>,
}

/// Most cells along one axis of a [`SampleGrid`].
const SAMPLE_GRID_CELLS: f32 = 16.0;

impl SampleGrid {
    fn new(points: &[Vec3], lo: Vec3, hi: Vec3, radius_m: f32) -> Self {
        let extent = (hi - lo).max(Vec3::splat(1e-3));
        let cell = radius_m
            .max(extent.max_element() / SAMPLE_GRID_CELLS)
            .max(1e-3);
        let dims = [0, 1, 2].map(|a| ((extent[a] / cell).ceil() as usize).clamp(1, 64));
        let mut grid = Self {
            origin: lo,
            cell,
            dims,
            start: Vec::new(),
            ids: Vec::new(),
        };
        let cells = dims[0] * dims[1] * dims[2];
        let keys: Vec<usize> = points.iter().map(|p| grid.key(grid.coords(*p))).collect();
        let mut counts = vec![0u32; cells + 1];
        for &k in &keys {
            counts[k + 1] += 1;
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        grid.ids = vec![0; points.len()];
        for (i, &k) in keys.iter().enumerate() {
            grid.ids[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        grid.start = counts;
        grid
    }

    /// The cell coordinates of `p`, clamped into the grid.
    fn coords(&self, p: Vec3) -> [usize; 3] {
        let u = (p - self.origin) / self.cell;
        [0, 1, 2].map(|a| (u[a].max(0.0) as usize).min(self.dims[a] - 1))
    }

    fn key(&self, [x, y, z]: [usize; 3]) -> usize {
        x + self.dims[0] * (y + self.dims[1] * z)
    }

    /// Calls `f` with every sample id in the cells that the box `p ± reach` overlaps.
    fn for_each_near(&self, p: Vec3, reach: f32, mut f: impl FnMut(u32)) {
        let lo = self.coords(p - Vec3::splat(reach));
        let hi = self.coords(p + Vec3::splat(reach));
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let k = self.key([x, y, z]);
                    let (Some(&from), Some(&to)) = (self.start.get(k), self.start.get(k + 1))
                    else {
                        continue;
                    };
                    for &id in self.ids.get(from as usize..to as usize).unwrap_or(&[]) {
                        f(id);
                    }
                }
            }
        }
    }
}

impl<'a> ContactLabeller<'a> {
    /// A labeller at [`CONTACT_RADIUS_M`].
    pub fn new(body: &'a BodyModel, object: &'a ObjectModel) -> Self {
        Self::with_radius(body, object, CONTACT_RADIUS_M)
    }

    /// A labeller at `radius_m` (CMD, for one, counts contacts at the paper's 3 cm).
    pub fn with_radius(body: &'a BodyModel, object: &'a ObjectModel, radius_m: f32) -> Self {
        let aabb = object.mesh.aabb();
        let points: Vec<Vec3> = object.surface_samples.iter().map(|s| s.point).collect();
        Self {
            body,
            object,
            radius_m,
            skinned: vec![Vec3::ZERO; body.contact.vertex_count()],
            lo_in_object: aabb.min - Vec3::splat(radius_m),
            hi_in_object: aabb.max + Vec3::splat(radius_m),
            samples: SampleGrid::new(&points, aabb.min, aabb.max, radius_m),
            marked: vec![false; points.len()],
        }
    }

    /// Skins the contact mesh at `pose` into the labeller's buffer.
    pub fn skin(&mut self, pose: &Pose) -> Result<(), BodyError> {
        let joints = self.body.forward_kinematics(pose);
        self.body
            .contact
            .skin_positions_into(&joints, &mut self.skinned)
    }

    /// The contact mesh as last skinned by [`Self::skin`] (world frame).
    pub fn skinned(&self) -> &[Vec3] {
        &self.skinned
    }

    /// Whether the body point `p_in_world` touches the object at `world_from_object`'s inverse.
    pub fn point_touches(&self, p_in_world: Vec3, object_from_world: &RigidTransform) -> bool {
        let q = object_from_world.transform_point(p_in_world);
        if q.cmplt(self.lo_in_object).any() || q.cmpgt(self.hi_in_object).any() {
            return false;
        }
        touches(self.object.signed_distance(q), self.radius_m)
    }

    /// The touching contact-mesh vertices of the last skinned frame, ascending.
    pub fn touching_vertices(&self, world_from_object: &RigidTransform) -> Vec<u32> {
        self.touching_vertices_from(&world_from_object.inverse())
    }

    fn touching_vertices_from(&self, object_from_world: &RigidTransform) -> Vec<u32> {
        (0u32..)
            .zip(&self.skinned)
            .filter(|(_, p)| self.point_touches(**p, object_from_world))
            .map(|(i, _)| i)
            .collect()
    }

    /// The contact labels of one frame.
    pub fn label(&mut self, pose: &Pose, world_from_object: &RigidTransform) -> FrameContacts {
        if self.skin(pose).is_err() {
            return FrameContacts::default();
        }
        self.label_skinned_buffer(world_from_object)
    }

    /// [`Self::label`] for a frame whose contact mesh is already skinned (`skinned`, world frame,
    /// as [`Self::skin`] makes it): the same labels without skinning again. A buffer of another
    /// length gives no contacts.
    pub fn label_skinned(
        &mut self,
        skinned: &[Vec3],
        world_from_object: &RigidTransform,
    ) -> FrameContacts {
        if skinned.len() != self.skinned.len() {
            return FrameContacts::default();
        }
        self.skinned.copy_from_slice(skinned);
        self.label_skinned_buffer(world_from_object)
    }

    /// The labels of the contact mesh in the labeller's buffer.
    fn label_skinned_buffer(&mut self, world_from_object: &RigidTransform) -> FrameContacts {
        let object_from_world = world_from_object.inverse();
        let human_vertices = self.touching_vertices_from(&object_from_world);
        let touching_in_object: Vec<Vec3> = human_vertices
            .iter()
            .filter_map(|&v| self.skinned.get(v as usize))
            .map(|p| object_from_world.transform_point(*p))
            .collect();
        let r2 = self.radius_m * self.radius_m;
        // The cells are searched a little beyond the radius, so rounding in the cell index
        // never hides a sample that is within it.
        let reach = self.radius_m * 1.01 + 1e-5;
        self.marked.fill(false);
        for p in &touching_in_object {
            let (samples, marked) = (&self.object.surface_samples, &mut self.marked);
            self.samples.for_each_near(*p, reach, |i| {
                if let (Some(s), Some(m)) = (samples.get(i as usize), marked.get_mut(i as usize))
                    && !*m
                    && p.distance_squared(s.point) <= r2
                {
                    *m = true;
                }
            });
        }
        let object_points = (0u32..)
            .zip(&self.marked)
            .filter(|(_, m)| **m)
            .map(|(i, _)| i)
            .collect();
        FrameContacts {
            human_vertices,
            object_points,
        }
    }
}
