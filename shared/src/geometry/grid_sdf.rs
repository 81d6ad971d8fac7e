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

/// A triangle with what its queries need: corners and the pseudo-normals of its face, edges
/// (`ab`, `bc`, `ca`) and vertices (`a`, `b`, `c`).
#[derive(Clone, Copy, Debug)]
struct Candidate {
    corners: [Vec3; 3],
    /// A bounding sphere, to skip triangles that cannot beat the best so far.
    centre: Vec3,
    radius: f32,
    face: Vec3,
    edges: [Vec3; 3],
    vertices: [Vec3; 3],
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
    nearest: Vec<u32>,
    /// Distance from the surface within which a query also tries its cell's triangle list.
    band: f32,
    /// Per cell (x fastest), where its list starts in `cell_triangles` (one more entry at the end).
    cell_start: Vec<u32>,
    /// The triangles whose bounding box, grown by `band`, overlaps each cell.
    cell_triangles: Vec<u32>,
    triangles: Vec<Candidate>,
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

/// Which feature of a triangle a closest point lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Feature {
    Face,
    /// Edge `i`: 0 = ab, 1 = bc, 2 = ca.
    Edge(usize),
    /// Vertex `i`: 0 = a, 1 = b, 2 = c.
    Vertex(usize),
}

impl GridSdf {
    /// Builds the grid for `mesh` using the triangles and pseudo-normals of its exact SDF.
    pub fn new(mesh: &TriMesh, exact: &MeshSdf) -> Self {
        let triangles: Vec<Candidate> = exact
            .triangles_with_pseudo_normals()
            .into_iter()
            .map(|(corners, face, edges, vertices)| {
                let centre = (corners[0] + corners[1] + corners[2]) / 3.0;
                let radius = corners
                    .iter()
                    .map(|c| c.distance(centre))
                    .fold(0.0f32, f32::max);
                Candidate {
                    corners,
                    centre,
                    radius,
                    face,
                    edges,
                    vertices,
                }
            })
            .collect();
        let bb = mesh.aabb();
        let size = bb.size() + Vec3::splat(2.0 * GRID_PAD);
        let cell = CELL.max(libm::cbrtf(size.x * size.y * size.z / MAX_POINTS));
        let n = |s: f32| ((s / cell).ceil() as usize + 1).max(2);
        let dims = [n(size.x), n(size.y), n(size.z)];
        let origin = bb.min - Vec3::splat(GRID_PAD);
        let features = Features {
            corners: triangles.iter().map(|t| t.corners).collect(),
            face_normals: triangles.iter().map(|t| t.face).collect(),
        };
        let nearest = nearest_triangles(&features, origin, cell, dims);
        let band = BAND_CELLS * cell;
        let (cell_start, cell_triangles) = cell_lists(&triangles, origin, cell, dims, band);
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
        if !(u.cmpge(Vec3::ZERO).all() && u.cmple(hi).all()) {
            return None;
        }
        let ix = (u.x as usize).min(nx - 2);
        let iy = (u.y as usize).min(ny - 2);
        let iz = (u.z as usize).min(nz - 2);
        let base = ix + nx * (iy + ny * iz);
        let (sy, sz) = (nx, nx * ny);
        let mut seen = [NO_TRIANGLE; 8];
        let mut count = 0;
        let mut best: Option<(f32, Vec3, usize, Feature)> = None;
        // The corner nearest the query first: its triangle is the likeliest answer, and the
        // bounds in `try_triangle` then skip most of the others.
        let f = u - Vec3::new(ix as f32, iy as f32, iz as f32);
        let near =
            usize::from(f.x > 0.5) + sy * usize::from(f.y > 0.5) + sz * usize::from(f.z > 0.5);
        let first = self
            .nearest
            .get(base + near)
            .copied()
            .unwrap_or(NO_TRIANGLE);
        self.try_candidate(point, first, &mut seen, &mut count, &mut best);
        for off in [0, 1, sy, sy + 1, sz, sz + 1, sz + sy, sz + sy + 1] {
            let t = self.nearest.get(base + off).copied().unwrap_or(NO_TRIANGLE);
            self.try_candidate(point, t, &mut seen, &mut count, &mut best);
        }
        // Near the surface, small or thin parts can be nearest to the query without being the
        // nearest triangle of any corner: try every triangle that comes within the band of the cell.
        if best.is_some_and(|(d2, ..)| d2 < self.band * self.band) {
            let cell = ix + (nx - 1) * (iy + (ny - 1) * iz);
            if let (Some(&from), Some(&to)) =
                (self.cell_start.get(cell), self.cell_start.get(cell + 1))
            {
                for &t in self
                    .cell_triangles
                    .get(from as usize..to as usize)
                    .unwrap_or(&[])
                {
                    self.try_triangle(point, t, &mut best);
                }
            }
        }
        let (d2, closest, t, feature) = best?;
        let tri = self.triangles.get(t)?;
        let pseudo = match feature {
            Feature::Face => tri.face,
            Feature::Edge(i) => tri.edges.get(i).copied().unwrap_or(tri.face),
            Feature::Vertex(i) => tri.vertices.get(i).copied().unwrap_or(tri.face),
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

    /// [`Self::try_triangle`] once per distinct corner triangle.
    #[inline]
    fn try_candidate(
        &self,
        point: Vec3,
        t: u32,
        seen: &mut [u32; 8],
        count: &mut usize,
        best: &mut Option<(f32, Vec3, usize, Feature)>,
    ) {
        if t == NO_TRIANGLE || seen[..*count].contains(&t) {
            return;
        }
        if let Some(slot) = seen.get_mut(*count) {
            *slot = t;
            *count += 1;
        }
        self.try_triangle(point, t, best);
    }

    /// Projects `point` onto triangle `t` and keeps it when it is the nearest so far.
    #[inline]
    fn try_triangle(&self, point: Vec3, t: u32, best: &mut Option<(f32, Vec3, usize, Feature)>) {
        let Some(tri) = self.triangles.get(t as usize) else {
            return;
        };
        if let Some((bd, ..)) = *best {
            // Two lower bounds on the distance: to the bounding sphere and to the plane.
            let sphere = point.distance(tri.centre) - tri.radius;
            let plane = (point - tri.corners[0]).dot(tri.face).abs();
            let lower = sphere.max(plane);
            if lower * lower >= bd {
                return;
            }
        }
        let [a, b, c] = tri.corners;
        let (q, feature) = closest_feature(point, a, b, c);
        let d2 = point.distance_squared(q);
        if best.is_none_or(|(bd, ..)| d2 < bd) {
            *best = Some((d2, q, t as usize, feature));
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
        (self.nearest.len() + self.cell_start.len() + self.cell_triangles.len())
            * core::mem::size_of::<u32>()
            + self.triangles.len() * core::mem::size_of::<Candidate>()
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
        let [a, b, c] = t.corners;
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

/// The closest point on triangle `abc` to `p` and the feature it lies on (Ericson, Real-Time
/// Collision Detection, 5.1.5).
fn closest_feature(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, Feature::Edge(1));
    }
    let denom = va + vb + vc;
    if denom.abs() < 1e-30 {
        return (a, Feature::Vertex(0));
    }
    let v = vb / denom;
    let w = vc / denom;
    (a + ab * v + ac * w, Feature::Face)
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
