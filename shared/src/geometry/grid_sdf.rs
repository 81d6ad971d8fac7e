//! A fast signed distance field: a regular grid that stores, at every grid point, the nearest
//! triangle of the mesh; a query projects exactly onto the nearest triangles of its cell's eight
//! corners and signs the result with the angle-weighted pseudo-normal of the closest feature
//! (face, edge or vertex), as the exact [`super::MeshSdf`] does.
//!
//! The answer is the exact distance to one of those candidate triangles, so it is never smaller
//! than the true distance, and equal to it whenever the true nearest triangle is a candidate (it
//! is, except within a few millimetres of where two triangles are equally near, where the two
//! distances nearly agree anyway). The sign needs no flood fill, so thin parts cannot leak.
//! Outside the grid ([`GRID_PAD`] around the bounding box) [`GridSdf::sample`] gives `None`: use
//! the exact SDF there.
//!
//! Construction: exact point–triangle distances for grid points within two cells of each
//! triangle, then closest-triangle propagation by raster sweeps for the rest.

use glam::Vec3;

use super::closest::{Feature, closest_feature};
use super::mesh::TriMesh;
use super::sdf::MeshSdf;

/// Grid margin around the bounding box (metres): queries up to this far out are fast.
pub const GRID_PAD: f32 = 0.22;
/// The target cell size (metres).
const CELL: f32 = 0.012;
/// Queries closer to the surface than this many cells also try every triangle near their cell.
const BAND_CELLS: f32 = 1.0;
/// The most grid points (larger objects get larger cells).
const MAX_POINTS: f32 = 600_000.0;

/// What every query reads of a candidate triangle, in one 64-byte cache line: its corners, unit
/// face normal (also the face pseudo-normal) and a bounding sphere, to skip triangles that cannot
/// beat the best so far.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Candidate {
    a: Vec3,
    b: Vec3,
    c: Vec3,
    face: Vec3,
    centre: Vec3,
    radius: f32,
}

/// The pseudo-normals only the winning triangle needs: edges (`ab`, `bc`, `ca`), then vertices
/// (`a`, `b`, `c`).
type EdgeVertexNormals = [Vec3; 6];

/// Triangle ids, narrow (`u16`) when every id fits so that the grid takes half the cache, with
/// [`NO_TRIANGLE`] for none.
#[derive(Clone)]
enum TriangleIds {
    Narrow(Vec<u16>),
    Wide(Vec<u32>),
}

impl TriangleIds {
    /// Narrow when there are fewer than `u16::MAX` triangles (`u16::MAX` then means none).
    fn new(ids: Vec<u32>, triangles: usize) -> Self {
        if triangles < usize::from(u16::MAX) {
            Self::Narrow(
                ids.into_iter()
                    .map(|t| u16::try_from(t).unwrap_or(u16::MAX))
                    .collect(),
            )
        } else {
            Self::Wide(ids)
        }
    }

    fn bytes(&self) -> usize {
        match self {
            Self::Narrow(v) => v.len() * core::mem::size_of::<u16>(),
            Self::Wide(v) => v.len() * core::mem::size_of::<u32>(),
        }
    }

    /// Calls `f` with each id in `range` (none past the end).
    #[inline]
    fn for_each(&self, range: core::ops::Range<usize>, mut f: impl FnMut(u32)) {
        match self {
            Self::Narrow(v) => v
                .get(range)
                .unwrap_or(&[])
                .iter()
                .for_each(|&t| f(widen(t))),
            Self::Wide(v) => v.get(range).unwrap_or(&[]).iter().for_each(|&t| f(t)),
        }
    }
}

/// 32 grid points' ids: a brick of 4 × 4 × 2 points (x fastest, then y, then z), one 64-byte
/// cache line for narrow ids, so that a cell's eight corners usually span two lines, not four.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Brick<T>([T; 32]);

/// The local index in its brick of grid point `(i, j, k)`.
#[inline]
fn in_brick(i: usize, j: usize, k: usize) -> usize {
    (i & 3) | (j & 3) << 2 | (k & 1) << 4
}

/// Bricks of ids, narrow (`u16`, `u16::MAX` for none) when every id fits.
#[derive(Clone)]
enum BrickIds {
    Narrow(Vec<Brick<u16>>),
    Wide(Vec<Brick<u32>>),
}

/// The nearest triangle of every grid point, stored in bricks.
#[derive(Clone)]
struct NearestGrid {
    /// Bricks along x, and in each xy layer.
    bricks_x: usize,
    bricks_xy: usize,
    ids: BrickIds,
}

impl NearestGrid {
    /// Bricks the ids of a `dims` grid stored x fastest, then y, then z.
    fn new(linear: &[u32], dims: [usize; 3], triangles: usize) -> Self {
        let [nx, ny, nz] = dims;
        let (bricks_x, bricks_y) = (nx.div_ceil(4), ny.div_ceil(4));
        let bricks_xy = bricks_x * bricks_y;
        let count = bricks_xy * nz.div_ceil(2);
        fn fill<T: Copy>(
            linear: &[u32],
            dims: [usize; 3],
            bricks: &mut [Brick<T>],
            [bricks_x, bricks_xy]: [usize; 2],
            narrow: impl Fn(u32) -> T,
        ) {
            let [nx, ny, nz] = dims;
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        let brick = (i >> 2) + bricks_x * (j >> 2) + bricks_xy * (k >> 1);
                        if let (Some(&t), Some(slot)) = (
                            linear.get(i + nx * (j + ny * k)),
                            bricks
                                .get_mut(brick)
                                .and_then(|b| b.0.get_mut(in_brick(i, j, k))),
                        ) {
                            *slot = narrow(t);
                        }
                    }
                }
            }
        }
        let shape = [bricks_x, bricks_xy];
        let ids = if triangles < usize::from(u16::MAX) {
            let mut bricks = vec![Brick([u16::MAX; 32]); count];
            fill(linear, dims, &mut bricks, shape, |t| {
                u16::try_from(t).unwrap_or(u16::MAX)
            });
            BrickIds::Narrow(bricks)
        } else {
            let mut bricks = vec![Brick([NO_TRIANGLE; 32]); count];
            fill(linear, dims, &mut bricks, shape, |t| t);
            BrickIds::Wide(bricks)
        };
        Self {
            bricks_x,
            bricks_xy,
            ids,
        }
    }

    fn bytes(&self) -> usize {
        match &self.ids {
            BrickIds::Narrow(v) => v.len() * core::mem::size_of::<Brick<u16>>(),
            BrickIds::Wide(v) => v.len() * core::mem::size_of::<Brick<u32>>(),
        }
    }

    /// The ids of the eight corners of the cell at grid point `(ix, iy, iz)` ([`NO_TRIANGLE`]
    /// past the end): corner `c` is offset by bit 0 of `c` in x, bit 1 in y and bit 2 in z. All
    /// are loaded before any is used, so that their cache misses overlap.
    #[inline]
    fn corners(&self, ix: usize, iy: usize, iz: usize) -> [u32; 8] {
        let (bx0, bx1) = (ix >> 2, (ix + 1) >> 2);
        let (lx0, lx1) = (ix & 3, (ix + 1) & 3);
        let (by0, by1) = (self.bricks_x * (iy >> 2), self.bricks_x * ((iy + 1) >> 2));
        let (ly0, ly1) = ((iy & 3) << 2, ((iy + 1) & 3) << 2);
        let (bz0, bz1) = (self.bricks_xy * (iz >> 1), self.bricks_xy * ((iz + 1) >> 1));
        let (lz0, lz1) = ((iz & 1) << 4, ((iz + 1) & 1) << 4);
        let at = [
            (bx0 + by0 + bz0, lx0 | ly0 | lz0),
            (bx1 + by0 + bz0, lx1 | ly0 | lz0),
            (bx0 + by1 + bz0, lx0 | ly1 | lz0),
            (bx1 + by1 + bz0, lx1 | ly1 | lz0),
            (bx0 + by0 + bz1, lx0 | ly0 | lz1),
            (bx1 + by0 + bz1, lx1 | ly0 | lz1),
            (bx0 + by1 + bz1, lx0 | ly1 | lz1),
            (bx1 + by1 + bz1, lx1 | ly1 | lz1),
        ];
        match &self.ids {
            BrickIds::Narrow(v) => {
                let get = |(b, l): (usize, usize)| {
                    v.get(b)
                        .and_then(|b| b.0.get(l))
                        .map_or(NO_TRIANGLE, |&t| widen(t))
                };
                let [c0, c1, c2, c3, c4, c5, c6, c7] = at;
                [
                    get(c0),
                    get(c1),
                    get(c2),
                    get(c3),
                    get(c4),
                    get(c5),
                    get(c6),
                    get(c7),
                ]
            }
            BrickIds::Wide(v) => {
                let get = |(b, l): (usize, usize)| {
                    v.get(b)
                        .and_then(|b| b.0.get(l))
                        .copied()
                        .unwrap_or(NO_TRIANGLE)
                };
                let [c0, c1, c2, c3, c4, c5, c6, c7] = at;
                [
                    get(c0),
                    get(c1),
                    get(c2),
                    get(c3),
                    get(c4),
                    get(c5),
                    get(c6),
                    get(c7),
                ]
            }
        }
    }
}

/// A narrow id as a wide one (`u16::MAX` is [`NO_TRIANGLE`]).
#[inline]
fn widen(t: u16) -> u32 {
    if t == u16::MAX {
        NO_TRIANGLE
    } else {
        u32::from(t)
    }
}

/// The nearest-triangle grid of a closed mesh, in the mesh's frame; negative inside.
#[derive(Clone)]
pub struct GridSdf {
    origin: Vec3,
    cell: f32,
    inv_cell: f32,
    /// Points per axis (each at least 2).
    dims: [usize; 3],
    /// Nearest triangle per grid point, x fastest, then y, then z.
    nearest: NearestGrid,
    /// Distance from the surface within which a query also tries its cell's triangle list.
    band: f32,
    /// Per cell (x fastest), where its list starts in `cell_triangles` (one more entry at the end).
    cell_start: Vec<u32>,
    /// The triangles whose bounding box, grown by `band`, overlaps each cell.
    cell_triangles: TriangleIds,
    triangles: Vec<Candidate>,
    /// Per triangle, the edge and vertex pseudo-normals.
    normals: Vec<EdgeVertexNormals>,
}

impl core::fmt::Debug for GridSdf {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("GridSdf")
            .field("dims", &self.dims)
            .field("cell", &self.cell)
            .field("triangles", &self.triangles.len())
            .finish()
    }
}

/// A grid query: signed distance, gradient (the outward unit normal direction) and the closest
/// surface point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSample {
    /// Signed distance (metres, negative inside).
    pub distance: f32,
    /// Unit gradient of the signed distance (the outward normal direction).
    pub gradient: Vec3,
    /// The closest surface point found.
    pub closest: Vec3,
}

impl GridSample {
    /// The outward unit normal direction.
    pub fn normal(&self) -> Vec3 {
        self.gradient
    }
}

/// The nearest candidate of a query so far.
#[derive(Clone, Copy)]
struct Best {
    /// Squared distance.
    d2: f32,
    closest: Vec3,
    /// The triangle, [`NO_TRIANGLE`] before the first.
    t: u32,
    feature: Feature,
}

impl Best {
    const NONE: Self = Self {
        d2: f32::INFINITY,
        closest: Vec3::ZERO,
        t: NO_TRIANGLE,
        feature: Feature::Face,
    };
}

impl GridSdf {
    /// Builds the grid for `mesh` using the triangles and pseudo-normals of its exact SDF.
    pub fn new(mesh: &TriMesh, exact: &MeshSdf) -> Self {
        let (triangles, normals): (Vec<Candidate>, Vec<EdgeVertexNormals>) = exact
            .triangles_with_pseudo_normals()
            .into_iter()
            .map(|(corners, face, edges, vertices)| {
                let [a, b, c] = corners;
                let centre = (a + b + c) / 3.0;
                let radius = corners
                    .iter()
                    .map(|c| c.distance(centre))
                    .fold(0.0f32, f32::max);
                let [e0, e1, e2] = edges;
                let [v0, v1, v2] = vertices;
                (
                    Candidate {
                        a,
                        b,
                        c,
                        face,
                        centre,
                        radius,
                    },
                    [e0, e1, e2, v0, v1, v2],
                )
            })
            .unzip();
        let bb = mesh.aabb();
        let size = bb.size() + Vec3::splat(2.0 * GRID_PAD);
        let cell = CELL.max(libm::cbrtf(size.x * size.y * size.z / MAX_POINTS));
        let n = |s: f32| ((s / cell).ceil() as usize + 1).max(2);
        let dims = [n(size.x), n(size.y), n(size.z)];
        let origin = bb.min - Vec3::splat(GRID_PAD);
        let features = Features {
            corners: triangles.iter().map(|t| [t.a, t.b, t.c]).collect(),
            face_normals: triangles.iter().map(|t| t.face).collect(),
        };
        let nearest = NearestGrid::new(
            &nearest_triangles(&features, origin, cell, dims),
            dims,
            triangles.len(),
        );
        let band = BAND_CELLS * cell;
        let (cell_start, cell_triangles) = cell_lists(&triangles, origin, cell, dims, band);
        let cell_triangles = TriangleIds::new(cell_triangles, triangles.len());
        Self {
            origin,
            cell,
            inv_cell: 1.0 / cell,
            dims,
            nearest,
            band,
            cell_start,
            cell_triangles,
            triangles,
            normals,
        }
    }

    /// The signed distance, gradient and closest point at `point`, or `None` outside the grid
    /// (or for a non-finite point).
    #[inline]
    pub fn sample(&self, point: Vec3) -> Option<GridSample> {
        let u = (point - self.origin) * self.inv_cell;
        let [nx, ny, nz] = self.dims;
        let hi = Vec3::new((nx - 1) as f32, (ny - 1) as f32, (nz - 1) as f32);
        // Also refuses NaN.
        let inside =
            u.x >= 0.0 && u.y >= 0.0 && u.z >= 0.0 && u.x <= hi.x && u.y <= hi.y && u.z <= hi.z;
        if !inside {
            return None;
        }
        let ix = (u.x as usize).min(nx - 2);
        let iy = (u.y as usize).min(ny - 2);
        let iz = (u.z as usize).min(nz - 2);
        // The corner nearest the query first: its triangle is the likeliest answer, and the
        // bounds in `try_triangle` then skip most of the others.
        let f = u - Vec3::new(ix as f32, iy as f32, iz as f32);
        let near =
            usize::from(f.x > 0.5) | usize::from(f.y > 0.5) << 1 | usize::from(f.z > 0.5) << 2;
        let corners = self.nearest.corners(ix, iy, iz);
        let mut best = Best::NONE;
        let first = corners.get(near).copied().unwrap_or(NO_TRIANGLE);
        if first != NO_TRIANGLE {
            self.try_triangle(point, first, &mut best);
        }
        // Then each other distinct corner triangle, in corner order.
        for i in 0..corners.len() {
            let t = corners[i];
            if t == NO_TRIANGLE || t == first {
                continue;
            }
            let mut seen = false;
            for &s in &corners[..i] {
                seen |= s == t;
            }
            if !seen {
                self.try_triangle(point, t, &mut best);
            }
        }
        // Near the surface, small or thin parts can be nearest to the query without being the
        // nearest triangle of any corner: try every triangle that comes within the band of the
        // cell. The corner triangles were tried already and cannot beat the best again.
        if best.t != NO_TRIANGLE && best.d2 < self.band * self.band {
            let cell = ix + (nx - 1) * (iy + (ny - 1) * iz);
            if let (Some(&from), Some(&to)) =
                (self.cell_start.get(cell), self.cell_start.get(cell + 1))
            {
                self.cell_triangles
                    .for_each(from as usize..to as usize, |t| {
                        if !corners.contains(&t) {
                            self.try_triangle(point, t, &mut best);
                        }
                    });
            }
        }
        let Best {
            d2,
            closest,
            t,
            feature,
        } = best;
        let face = self.triangles.get(t as usize)?.face;
        let normals = self.normals.get(t as usize)?;
        let pseudo = match feature {
            Feature::Face => face,
            Feature::Edge(i) => normals.get(i).copied().unwrap_or(face),
            Feature::Vertex(i) => normals.get(3 + i).copied().unwrap_or(face),
        };
        let delta = point - closest;
        let inside = delta.dot(pseudo) < 0.0;
        let dist = libm::sqrtf(d2);
        let sign = if inside { -1.0 } else { 1.0 };
        let gradient = if dist > 1e-5 {
            delta * (sign / dist)
        } else {
            pseudo
        };
        Some(GridSample {
            distance: sign * dist,
            gradient,
            closest,
        })
    }

    /// Projects `point` onto triangle `t` and keeps it when it is the nearest so far.
    #[inline]
    fn try_triangle(&self, point: Vec3, t: u32, best: &mut Best) {
        let Some(tri) = self.triangles.get(t as usize) else {
            return;
        };
        if best.t != NO_TRIANGLE {
            let bd = best.d2;
            // Two lower bounds on the distance: to the plane (the cheaper, first) and to the
            // bounding sphere.
            let plane = (point - tri.a).dot(tri.face).abs();
            if plane * plane >= bd {
                return;
            }
            let sphere = point.distance(tri.centre) - tri.radius;
            if sphere > 0.0 && sphere * sphere >= bd {
                return;
            }
        }
        let (q, feature) = closest_feature(point, tri.a, tri.b, tri.c);
        let d2 = point.distance_squared(q);
        if best.t == NO_TRIANGLE || d2 < best.d2 {
            *best = Best {
                d2,
                closest: q,
                t,
                feature,
            };
        }
    }

    /// The signed distance at `point`, `None` outside the grid.
    #[inline]
    pub fn signed_distance(&self, point: Vec3) -> Option<f32> {
        self.sample(point).map(|s| s.distance)
    }

    /// The closest surface point, the outward normal and the signed distance.
    #[inline]
    pub fn closest_point(&self, point: Vec3) -> Option<(Vec3, Vec3, f32)> {
        let s = self.sample(point)?;
        Some((s.closest, s.gradient, s.distance))
    }

    /// The cell size (metres).
    pub fn cell_size(&self) -> f32 {
        self.cell
    }

    /// Bytes held by the grid and its triangles.
    pub fn memory_bytes(&self) -> usize {
        self.nearest.bytes()
            + self.cell_start.len() * core::mem::size_of::<u32>()
            + self.cell_triangles.bytes()
            + self.triangles.len()
                * (core::mem::size_of::<Candidate>() + core::mem::size_of::<EdgeVertexNormals>())
    }
}

/// For every cell of the grid, the triangles whose bounding box grown by `band` overlaps it, as
/// compressed rows (`start[cell]..start[cell + 1]` index the list).
fn cell_lists(
    triangles: &[Candidate],
    origin: Vec3,
    cell: f32,
    dims: [usize; 3],
    band: f32,
) -> (Vec<u32>, Vec<u32>) {
    let (cx, cy, cz) = (dims[0] - 1, dims[1] - 1, dims[2] - 1);
    let cells = cx * cy * cz;
    let range = |t: &Candidate| {
        let (a, b, c) = (t.a, t.b, t.c);
        let lo = (a.min(b).min(c) - Vec3::splat(band) - origin) / cell;
        let hi = (a.max(b).max(c) + Vec3::splat(band) - origin) / cell;
        let clamp = |x: f32, n: usize| (x.max(0.0) as usize).min(n - 1);
        (
            [clamp(lo.x, cx), clamp(lo.y, cy), clamp(lo.z, cz)],
            [clamp(hi.x, cx), clamp(hi.y, cy), clamp(hi.z, cz)],
        )
    };
    let mut counts = vec![0u32; cells + 1];
    for t in triangles {
        let (lo, hi) = range(t);
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    if let Some(c) = counts.get_mut(i + cx * (j + cy * k)) {
                        *c += 1;
                    }
                }
            }
        }
    }
    let mut start = Vec::with_capacity(cells + 1);
    let mut total = 0u32;
    for c in &counts {
        start.push(total);
        total = total.saturating_add(*c);
    }
    let mut fill = start.clone();
    let mut list = vec![NO_TRIANGLE; total as usize];
    for (ti, t) in triangles.iter().enumerate() {
        let (lo, hi) = range(t);
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    if let Some(f) = fill.get_mut(i + cx * (j + cy * k))
                        && let Some(slot) = list.get_mut(*f as usize)
                    {
                        *slot = ti as u32;
                        *f += 1;
                    }
                }
            }
        }
    }
    (start, list)
}

/// Triangle corners and unit face normals (zero for degenerate triangles, which are skipped).
struct Features {
    corners: Vec<[Vec3; 3]>,
    face_normals: Vec<Vec3>,
}

impl Features {
    /// Distance from `p` to triangle `t`.
    fn distance(&self, p: Vec3, t: usize) -> f32 {
        let Some(&[a, b, c]) = self.corners.get(t) else {
            return f32::INFINITY;
        };
        p.distance(closest_feature(p, a, b, c).0)
    }
}

const NO_TRIANGLE: u32 = u32::MAX;

/// The (approximately) nearest triangle of every grid point: exact within two cells of each
/// triangle, then closest-triangle propagation.
fn nearest_triangles(features: &Features, origin: Vec3, cell: f32, dims: [usize; 3]) -> Vec<u32> {
    let [nx, ny, nz] = dims;
    let count = nx * ny * nz;
    let index = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
    let at = |i: usize, j: usize, k: usize| origin + Vec3::new(i as f32, j as f32, k as f32) * cell;
    // Scratch arrays with one layer of padding (never filled) so neighbours need no bounds logic.
    let (px, py, pz) = (nx + 2, ny + 2, nz + 2);
    let padded = |i: usize, j: usize, k: usize| (i + 1) + px * ((j + 1) + py * (k + 1));
    let mut pdist = vec![f32::INFINITY; px * py * pz];
    let mut ptri = vec![NO_TRIANGLE; px * py * pz];

    // 1. Exact distances within two cells of each (non-degenerate) triangle.
    let band = 2.0 * cell;
    let to_index = |x: f32, n: usize| -> usize { (x.max(0.0) as usize).min(n - 1) };
    for (t, [a, b, c]) in features.corners.iter().enumerate() {
        if features
            .face_normals
            .get(t)
            .is_none_or(|n| *n == Vec3::ZERO)
        {
            continue;
        }
        let lo = (a.min(*b).min(*c) - Vec3::splat(band) - origin) / cell;
        let hi = (a.max(*b).max(*c) + Vec3::splat(band) - origin) / cell;
        let (i0, i1) = (to_index(lo.x.ceil(), nx), to_index(hi.x.floor(), nx));
        let (j0, j1) = (to_index(lo.y.ceil(), ny), to_index(hi.y.floor(), ny));
        let (k0, k1) = (to_index(lo.z.ceil(), nz), to_index(hi.z.floor(), nz));
        for k in k0..=k1 {
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let id = padded(i, j, k);
                    let d = features.distance(at(i, j, k), t);
                    if let (Some(slot), Some(ts)) = (pdist.get_mut(id), ptri.get_mut(id))
                        && d < *slot
                    {
                        *slot = d;
                        *ts = t as u32;
                    }
                }
            }
        }
    }

    // 2. Closest-triangle propagation: raster passes forward and backward, each trying the
    // closest triangles of the 13 neighbours already visited in that pass.
    let mut offsets = Vec::with_capacity(13);
    for dk in -1isize..=1 {
        for dj in -1isize..=1 {
            for di in -1isize..=1 {
                let off = di + px as isize * (dj + py as isize * dk);
                if off < 0 {
                    offsets.push(off.unsigned_abs());
                }
            }
        }
    }
    for pass in 0..4 {
        let forward = pass % 2 == 0;
        for kk in 0..nz {
            let k = if forward { kk } else { nz - 1 - kk };
            for jj in 0..ny {
                let j = if forward { jj } else { ny - 1 - jj };
                for ii in 0..nx {
                    let i = if forward { ii } else { nx - 1 - ii };
                    let id = padded(i, j, k);
                    let (mut best, mut best_t) = (
                        pdist.get(id).copied().unwrap_or(f32::INFINITY),
                        ptri.get(id).copied().unwrap_or(NO_TRIANGLE),
                    );
                    let mut tried = NO_TRIANGLE;
                    let p = at(i, j, k);
                    for &off in &offsets {
                        let nid = if forward { id - off } else { id + off };
                        let nt = ptri.get(nid).copied().unwrap_or(NO_TRIANGLE);
                        if nt == NO_TRIANGLE || nt == best_t || nt == tried {
                            continue;
                        }
                        tried = nt;
                        let d = features.distance(p, nt as usize);
                        if d < best {
                            best = d;
                            best_t = nt;
                        }
                    }
                    if let (Some(slot), Some(ts)) = (pdist.get_mut(id), ptri.get_mut(id)) {
                        *slot = best;
                        *ts = best_t;
                    }
                }
            }
        }
    }
    let mut tri = vec![NO_TRIANGLE; count];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                if let Some(t) = tri.get_mut(index(i, j, k)) {
                    *t = ptri.get(padded(i, j, k)).copied().unwrap_or(NO_TRIANGLE);
                }
            }
        }
    }
    tri
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bricked grid gives every cell the same eight corner ids as the plain x-fastest grid,
    /// for narrow and wide ids, on dims that are not whole bricks.
    #[test]
    fn bricked_corners_match_the_linear_grid_for_narrow_and_wide_ids() {
        let [nx, ny, nz] = [7, 6, 5];
        let linear: Vec<u32> = (0..(nx * ny * nz) as u32)
            .map(|i| {
                if i % 11 == 3 {
                    NO_TRIANGLE
                } else {
                    (i * 7919) % 1000
                }
            })
            .collect();
        for triangles in [1000, 70_000] {
            let grid = NearestGrid::new(&linear, [nx, ny, nz], triangles);
            assert_eq!(matches!(grid.ids, BrickIds::Narrow(_)), triangles < 65_535);
            for iz in 0..nz - 1 {
                for iy in 0..ny - 1 {
                    for ix in 0..nx - 1 {
                        let base = ix + nx * (iy + ny * iz);
                        let (sy, sz) = (nx, nx * ny);
                        let want = [0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1]
                            .map(|o| linear[base + o]);
                        assert_eq!(grid.corners(ix, iy, iz), want, "cell {ix} {iy} {iz}");
                    }
                }
            }
        }
    }
}
