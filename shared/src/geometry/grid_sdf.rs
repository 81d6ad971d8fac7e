//! A precomputed signed distance field on two nested regular grids, for fast queries.
//!
//! Built once from a [`TriMesh`] (in the mesh's frame): a fine grid over the bounding box plus
//! [`FINE_PAD`] and a coarse grid over the bounding box plus [`COARSE_PAD`]. Values are signed
//! distances quantised to `i16`; queries interpolate trilinearly and the gradient is the analytic
//! gradient of that interpolant. Outside the coarse grid [`GridSdf::sample`] gives `None` (use the
//! exact [`super::MeshSdf`] there).
//!
//! Construction, per level: exact point–triangle distances for grid points near each triangle
//! (within two cells), then closest-triangle propagation by eight fast sweeps for the rest. The
//! sign of points within one cell of the surface comes from the exact [`MeshSdf`]; every other point is outside when a flood fill from the grid
//! boundary, blocked by those near-surface inside points, reaches it, and inside otherwise.

use glam::Vec3;

use super::mesh::TriMesh;
use super::sdf::MeshSdf;

/// Fine-grid margin around the bounding box (metres).
pub const FINE_PAD: f32 = 0.04;
/// Coarse-grid margin around the bounding box (metres): queries up to this far out are fast.
pub const COARSE_PAD: f32 = 0.22;
/// Fine cells per largest side of the bounding box (before the limits below).
const FINE_CELLS_PER_EXTENT: f32 = 96.0;
/// The fine cell size is kept within these limits (metres) where the point budget allows.
const FINE_CELL_MIN: f32 = 0.004;
const FINE_CELL_MAX: f32 = 0.01;
/// The coarse cell size (metres), where the point budget allows.
const COARSE_CELL: f32 = 0.025;
/// The most grid points per level (larger objects get larger cells).
const MAX_POINTS_PER_LEVEL: f32 = 2_000_000.0;

/// One regular grid of quantised signed distances.
#[derive(Clone)]
struct Level {
    /// Position of grid point (0, 0, 0), mesh frame.
    origin: Vec3,
    /// Cell size (metres) and its inverse.
    cell: f32,
    inv_cell: f32,
    /// Points per axis (each at least 2).
    dims: [usize; 3],
    /// Metres per quantisation step.
    quantum: f32,
    /// x fastest, then y, then z.
    values: Vec<i16>,
}

/// A signed distance field sampled on nested grids (fine near the object, coarse around it),
/// in the mesh's frame; negative inside.
#[derive(Clone)]
pub struct GridSdf {
    fine: Level,
    coarse: Level,
}

impl core::fmt::Debug for GridSdf {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("GridSdf")
            .field("fine_dims", &self.fine.dims)
            .field("fine_cell", &self.fine.cell)
            .field("coarse_dims", &self.coarse.dims)
            .field("coarse_cell", &self.coarse.cell)
            .finish()
    }
}

/// A grid query: signed distance, its gradient, and the closest-point estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSample {
    /// Interpolated signed distance (metres, negative inside).
    pub distance: f32,
    /// Gradient of the interpolant (not normalised; about unit length away from the medial axis).
    pub gradient: Vec3,
}

impl GridSample {
    /// The outward unit normal direction (the normalised gradient), `+Y` where it vanishes.
    pub fn normal(&self) -> Vec3 {
        self.gradient.try_normalize().unwrap_or(Vec3::Y)
    }
}

impl GridSdf {
    /// Builds both levels from a mesh and its exact SDF (which signs the points within one
    /// cell of the surface).
    pub fn new(mesh: &TriMesh, exact: &MeshSdf) -> Self {
        let bb = mesh.aabb();
        let size = bb.size();
        let extent = size.max_element().max(1e-4);
        let fine_size = size + Vec3::splat(2.0 * FINE_PAD);
        let fine_cell = (extent / FINE_CELLS_PER_EXTENT)
            .clamp(FINE_CELL_MIN, FINE_CELL_MAX)
            .max(budget_cell(fine_size));
        let coarse_size = size + Vec3::splat(2.0 * COARSE_PAD);
        let coarse_cell = COARSE_CELL
            .max(2.0 * fine_cell)
            .max(budget_cell(coarse_size));
        let features = Features::new(mesh);
        Self {
            fine: Level::build(
                &features,
                exact,
                bb.min - Vec3::splat(FINE_PAD),
                fine_size,
                fine_cell,
            ),
            coarse: Level::build(
                &features,
                exact,
                bb.min - Vec3::splat(COARSE_PAD),
                coarse_size,
                coarse_cell,
            ),
        }
    }

    /// The signed distance and gradient at `point`, or `None` outside the coarse grid (or for a
    /// non-finite point).
    #[inline]
    pub fn sample(&self, point: Vec3) -> Option<GridSample> {
        self.fine
            .sample(point)
            .or_else(|| self.coarse.sample(point))
    }

    /// The signed distance at `point`, `None` outside the grids.
    #[inline]
    pub fn signed_distance(&self, point: Vec3) -> Option<f32> {
        self.sample(point).map(|s| s.distance)
    }

    /// The closest surface point estimate `point - d * n` and the outward normal `n`.
    #[inline]
    pub fn closest_point(&self, point: Vec3) -> Option<(Vec3, Vec3, f32)> {
        let s = self.sample(point)?;
        let n = s.normal();
        Some((point - s.distance * n, n, s.distance))
    }

    /// Fine and coarse cell sizes (metres).
    pub fn cell_sizes(&self) -> (f32, f32) {
        (self.fine.cell, self.coarse.cell)
    }

    /// Bytes held by the grid values.
    pub fn memory_bytes(&self) -> usize {
        (self.fine.values.len() + self.coarse.values.len()) * core::mem::size_of::<i16>()
    }
}

/// The smallest cell size that keeps a box of `size` within the point budget.
fn budget_cell(size: Vec3) -> f32 {
    libm::cbrtf(size.x * size.y * size.z / MAX_POINTS_PER_LEVEL)
}

impl Level {
    fn build(features: &Features, exact: &MeshSdf, origin: Vec3, size: Vec3, cell: f32) -> Self {
        let n = |s: f32| ((s / cell).ceil() as usize + 1).max(2);
        let dims = [n(size.x), n(size.y), n(size.z)];
        let raw = signed_field(features, exact, origin, cell, dims);
        let max_abs = raw.iter().fold(0.0f32, |m, d| m.max(d.abs()));
        let quantum = (max_abs / 32_000.0).max(1e-7);
        let values = raw
            .iter()
            .map(|d| (d / quantum).round().clamp(-32_767.0, 32_767.0) as i16)
            .collect();
        Self {
            origin,
            cell,
            inv_cell: 1.0 / cell,
            dims,
            quantum,
            values,
        }
    }

    #[inline]
    fn sample(&self, point: Vec3) -> Option<GridSample> {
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
        let t = u - Vec3::new(ix as f32, iy as f32, iz as f32);
        let base = ix + nx * (iy + ny * iz);
        let (sy, sz) = (nx, nx * ny);
        let v = self.values.get(base..=base + sz + sy + 1)?;
        let q = |o: usize| f32::from(v.get(o).copied().unwrap_or(0));
        let (c000, c100, c010, c110) = (q(0), q(1), q(sy), q(sy + 1));
        let (c001, c101, c011, c111) = (q(sz), q(sz + 1), q(sz + sy), q(sz + sy + 1));
        // Along x, then y, then z, with the derivatives of each stage.
        let c00 = c000 + t.x * (c100 - c000);
        let c10 = c010 + t.x * (c110 - c010);
        let c01 = c001 + t.x * (c101 - c001);
        let c11 = c011 + t.x * (c111 - c011);
        let c0 = c00 + t.y * (c10 - c00);
        let c1 = c01 + t.y * (c11 - c01);
        let d = c0 + t.z * (c1 - c0);
        let dx0 = (c100 - c000) + t.y * ((c110 - c010) - (c100 - c000));
        let dx1 = (c101 - c001) + t.y * ((c111 - c011) - (c101 - c001));
        let gx = dx0 + t.z * (dx1 - dx0);
        let gy = (c10 - c00) + t.z * ((c11 - c01) - (c10 - c00));
        let gz = c1 - c0;
        let scale = self.quantum * self.inv_cell;
        Some(GridSample {
            distance: d * self.quantum,
            gradient: Vec3::new(gx, gy, gz) * scale,
        })
    }
}

/// The closest point on triangle `abc` to `p` (Ericson, Real-Time Collision
/// Detection, 5.1.5).
fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return a + ab * v;
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return a + ac * w;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + (c - b) * w;
    }
    let denom = va + vb + vc;
    if denom.abs() < 1e-30 {
        // Degenerate triangle: the nearest of its corners.
        return [a, b, c]
            .into_iter()
            .min_by(|x, y| p.distance_squared(*x).total_cmp(&p.distance_squared(*y)))
            .unwrap_or(a);
    }
    let v = vb / denom;
    let w = vc / denom;
    a + ab * v + ac * w
}

/// Triangle corners and unit face normals (zero for degenerate triangles, which are skipped).
struct Features {
    corners: Vec<[Vec3; 3]>,
    face_normals: Vec<Vec3>,
}

impl Features {
    fn new(mesh: &TriMesh) -> Self {
        let corners: Vec<[Vec3; 3]> = mesh.corners().collect();
        let face_normals = corners
            .iter()
            .map(|[a, b, c]| (*b - *a).cross(*c - *a).normalize_or_zero())
            .collect();
        Self {
            corners,
            face_normals,
        }
    }

    /// Distance from `p` to triangle `t`.
    fn distance(&self, p: Vec3, t: usize) -> f32 {
        let Some(&[a, b, c]) = self.corners.get(t) else {
            return f32::INFINITY;
        };
        p.distance(closest_on_triangle(p, a, b, c))
    }
}

const NO_TRIANGLE: u32 = u32::MAX;

/// Signed distances at every point of a grid (see the module docs).
fn signed_field(
    features: &Features,
    exact: &MeshSdf,
    origin: Vec3,
    cell: f32,
    dims: [usize; 3],
) -> Vec<f32> {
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
    let mut dist = vec![f32::INFINITY; count];
    let mut tri = vec![NO_TRIANGLE; count];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let (id, pid) = (index(i, j, k), padded(i, j, k));
                if let (Some(d), Some(t)) = (dist.get_mut(id), tri.get_mut(id)) {
                    *d = pdist.get(pid).copied().unwrap_or(f32::INFINITY);
                    *t = ptri.get(pid).copied().unwrap_or(NO_TRIANGLE);
                }
            }
        }
    }
    drop((pdist, ptri));

    // 3. Sign: pseudo-normals within one cell of the surface, a flood fill elsewhere.
    #[derive(Clone, Copy, PartialEq)]
    enum Side {
        Unknown,
        NearInside,
        NearOutside,
        Outside,
    }
    let mut side = vec![Side::Unknown; count];
    for (id, s) in side.iter_mut().enumerate() {
        let d = dist.get(id).copied().unwrap_or(f32::INFINITY);
        let t = tri.get(id).copied().unwrap_or(NO_TRIANGLE);
        if d < cell && t != NO_TRIANGLE {
            let (i, j, k) = (id % nx, (id / nx) % ny, id / (nx * ny));
            *s = if exact.contains(at(i, j, k)) {
                Side::NearInside
            } else {
                Side::NearOutside
            };
        }
    }
    let mut stack: Vec<usize> = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let boundary =
                    i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1;
                if boundary {
                    stack.push(index(i, j, k));
                }
            }
        }
    }
    while let Some(id) = stack.pop() {
        match side.get(id) {
            Some(Side::Unknown) | Some(Side::NearOutside) => {}
            _ => continue,
        }
        if let Some(s) = side.get_mut(id) {
            *s = Side::Outside;
        }
        let (i, j, k) = (id % nx, (id / nx) % ny, id / (nx * ny));
        if i > 0 {
            stack.push(id - 1);
        }
        if i + 1 < nx {
            stack.push(id + 1);
        }
        if j > 0 {
            stack.push(id - nx);
        }
        if j + 1 < ny {
            stack.push(id + nx);
        }
        if k > 0 {
            stack.push(id - nx * ny);
        }
        if k + 1 < nz {
            stack.push(id + nx * ny);
        }
    }
    dist.iter()
        .zip(&side)
        .map(|(&d, s)| {
            let d = if d.is_finite() { d } else { 0.0 };
            match s {
                Side::Outside | Side::NearOutside => d,
                Side::NearInside | Side::Unknown => -d,
            }
        })
        .collect()
}
