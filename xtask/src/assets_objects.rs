//! `cargo xtask assets objects`: rebuilds `static/assets/objects/*.idob` (one per catalogue
//! category) from the Debian package `sweethome3d-furniture` and from procedural shapes.
//!
//! Every object goes through the same pipeline, so that each asset is a closed surface with a
//! valid SDF sign:
//! 1. a source: an OBJ model from the package (scaled per axis to the category size) or a
//!    procedural signed distance built from boxes, capsules, cylinders and spheres;
//! 2. a signed field on a grid (voxel = largest side / 192): for models, the unsigned distance
//!    to the triangles minus 0.75 voxel, negative also where a flood fill from outside cannot
//!    reach (so open or overlapping parts become one solid);
//! 3. surface nets (a closed dual contour of the field);
//! 4. meshoptimizer's edge-collapse simplification to at most [`TARGET_TRIANGLES`];
//! 5. rescaling to the exact category size, centred on x/z, bottom on y = 0;
//! 6. the core's encoder (`interdreamer_core::object::encode_asset`, 16-bit positions).
//!
//! The output is deterministic: no threads, no hash-order iteration, fixed grid rules.

use std::collections::VecDeque;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use glam::{Quat, Vec3};
use interdreamer_core::geometry::{MeshSdf, TriMesh};
use interdreamer_core::object::{CATEGORIES, Category, encode_asset, import_mesh};

/// The most triangles an output mesh has.
pub const TARGET_TRIANGLES: usize = 2000;
/// Grid cells along an object's largest side.
const GRID_RESOLUTION: f32 = 192.0;

/// Where a category's shape comes from.
enum Source {
    Model(Model),
    Procedural(fn(Vec3) -> Box<dyn Fn(Vec3) -> f32>),
}

/// A model inside one of the package's `.sh3f` archives.
struct Model {
    /// Archive file stem under `usr/share/sweethome3d/furniture/`.
    pack: &'static str,
    /// OBJ entry inside the archive.
    entry: &'static str,
    title: &'static str,
    creator: &'static str,
    licence: &'static str,
    /// Rotation about z in degrees applied before scaling (to stand a model upright).
    rotate_z_deg: f32,
}

const CC0: &str = "CC0 1.0 (Blend Swap CC-0 pack)";
const CCBY: &str = "CC-BY 3.0 (Blend Swap CC-BY pack)";
const KATOR: &str = "CC-BY 3.0 US (Kator Legaz pack)";

fn model(
    pack: &'static str,
    entry: &'static str,
    title: &'static str,
    creator: &'static str,
    licence: &'static str,
) -> Source {
    Source::Model(Model {
        pack,
        entry,
        title,
        creator,
        licence,
        rotate_z_deg: 0.0,
    })
}

/// The source of each category.
fn source(id: &str) -> Result<Source> {
    use Source::Procedural as P;
    Ok(match id {
        "backpack" => model(
            "BlendSwap-CC-BY",
            "blendswap-cc-by/backpack/backpack.obj",
            "Backpack",
            "Jo.3D",
            CCBY,
        ),
        "basketball" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/basketball/basketball.obj",
            "Basketball",
            "SEspider",
            CC0,
        ),
        "chairblack" => model(
            "KatorLegaz",
            "katorlegaz/office-chair/office-chair.obj",
            "Office chair",
            "Kator Legaz",
            KATOR,
        ),
        "chairwood" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/chair/chair.obj",
            "Chair",
            "JeffJeffer",
            CC0,
        ),
        "monitor" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/led_tv/led_tv.obj",
            "TV",
            "Nhumrod",
            CC0,
        ),
        "stool" => model(
            "BlendSwap-CC-BY",
            "blendswap-cc-by/green_stool/green_stool.obj",
            "Stool",
            "Dalenryder",
            CCBY,
        ),
        "suitcase" => Source::Model(Model {
            pack: "BlendSwap-CC-BY",
            entry: "blendswap-cc-by/suitcase/suitcase.obj",
            title: "Suitcase",
            creator: "Pyrophorus",
            licence: CCBY,
            rotate_z_deg: 90.0,
        }),
        "tablesmall" => model(
            "BlendSwap-CC-BY",
            "blendswap-cc-by/cafe_set_tonon_table/cafe_set_tonon_table.obj",
            "Table",
            "Voodoc",
            CCBY,
        ),
        "tablesquare" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/oakTable/oakTable.obj",
            "Oak table",
            "Doug C",
            CC0,
        ),
        "toolbox" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/ammoBox/ammoBox.obj",
            "Box (ammo box)",
            "Mahesh",
            CC0,
        ),
        "trashbin" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/dustbin/dustbin.obj",
            "Dustbin",
            "Ndakasha",
            CC0,
        ),
        "largetable" => model(
            "KatorLegaz",
            "katorlegaz/cafe-table/cafe-table.obj",
            "Cafe table",
            "Kator Legaz",
            KATOR,
        ),
        "smalltable" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/bedsideTable2/bedsideTable2.obj",
            "Bedside table",
            "Nhumrod",
            CC0,
        ),
        "trashcan" => model(
            "KatorLegaz",
            "katorlegaz/recycling-bin/recycling-bin.obj",
            "Recycling bin",
            "Kator Legaz",
            KATOR,
        ),
        "whitechair" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/sillaBlanca/sillaBlanca.obj",
            "Chair",
            "Jviersalas",
            CC0,
        ),
        "woodchair" => model(
            "BlendSwap-CC-0",
            "blendswap-cc-0/chair2/chair2.obj",
            "Chair",
            "Ingoenius",
            CC0,
        ),
        "boxlarge" | "boxlong" | "boxmedium" | "boxsmall" | "boxtiny" | "largebox" | "smallbox" => {
            P(carton)
        }
        "plasticcontainer" => P(lidded_container),
        "plasticbox" => P(open_tub),
        "keyboard" => P(keyboard),
        "yogaball" => P(yoga_ball),
        "yogamat" => P(rolled_mat),
        "tripod" => P(tripod),
        "mop" => P(mop),
        "vacuum" => P(vacuum),
        "clothesstand" => P(clothes_stand),
        "floorlamp" => P(floor_lamp),
        other => bail!("no source for category {other}"),
    })
}

// ----- signed distance primitives (metres, negative inside) -----

fn sd_box(p: Vec3, center: Vec3, half: Vec3, radius: f32) -> f32 {
    let q = (p - center).abs() - (half - Vec3::splat(radius));
    q.max(Vec3::ZERO).length() + q.max_element().min(0.0) - radius
}

fn sd_capsule(p: Vec3, a: Vec3, b: Vec3, r: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.length_squared()).clamp(0.0, 1.0);
    (pa - ba * h).length() - r
}

/// A capped cylinder around the y axis through `center`.
fn sd_cyl_y(p: Vec3, center: Vec3, half_height: f32, r: f32) -> f32 {
    let q = p - center;
    let d = Vec3::new(q.x.hypot(q.z) - r, q.y.abs() - half_height, 0.0);
    d.x.max(d.y).min(0.0) + d.max(Vec3::ZERO).length()
}

/// A capped cylinder around the x axis through `center`.
fn sd_cyl_x(p: Vec3, center: Vec3, half_length: f32, r: f32) -> f32 {
    let q = p - center;
    sd_cyl_y(Vec3::new(q.y, q.x, q.z), Vec3::ZERO, half_length, r)
}

fn sd_sphere(p: Vec3, center: Vec3, r: f32) -> f32 {
    (p - center).length() - r
}

/// A capped cone around the y axis: radius `r0` at `y0`, `r1` at `y1` (y0 < y1).
fn sd_cone_y(p: Vec3, y0: f32, y1: f32, r0: f32, r1: f32) -> f32 {
    let h = 0.5 * (y1 - y0);
    let qx = p.x.hypot(p.z);
    let qy = p.y - 0.5 * (y0 + y1);
    // Inigo Quilez's capped cone, with ra at -h and rb at +h.
    let (ra, rb) = (r0, r1);
    let k1 = glam::Vec2::new(rb, h);
    let k2 = glam::Vec2::new(rb - ra, 2.0 * h);
    let q = glam::Vec2::new(qx, qy);
    let ca = glam::Vec2::new(
        q.x - q.x.min(if q.y < 0.0 { ra } else { rb }),
        q.y.abs() - h,
    );
    let cb = q - k1 + k2 * ((k1 - q).dot(k2) / k2.length_squared()).clamp(0.0, 1.0);
    let s = if cb.x < 0.0 && ca.y < 0.0 { -1.0 } else { 1.0 };
    s * ca.length_squared().min(cb.length_squared()).sqrt()
}

// ----- procedural categories (size = [w, h, d]; bottom on y = 0, centred on x/z) -----

/// A closed cardboard carton with slightly rounded edges and a shallow flap seam on top.
fn carton(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let half = s * 0.5;
    let r = 0.004 + 0.01 * s.min_element();
    Box::new(move |p| {
        let body = sd_box(p, Vec3::new(0.0, half.y, 0.0), half, r);
        let seam = sd_box(
            p,
            Vec3::new(0.0, s.y, 0.0),
            Vec3::new(half.x + 0.01, 0.003, 0.0025),
            0.0,
        );
        body.max(-seam)
    })
}

/// A storage container with a closed lid that overhangs the slightly tapered body.
fn lidded_container(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let lid_h = 0.12 * s.y;
    Box::new(move |p| {
        let taper = 1.0 - 0.06 * (1.0 - (p.y / s.y).clamp(0.0, 1.0));
        let q = Vec3::new(p.x / taper, p.y, p.z / taper);
        let body = sd_box(
            q,
            Vec3::new(0.0, 0.5 * (s.y - lid_h), 0.0),
            Vec3::new(0.47 * s.x, 0.5 * (s.y - lid_h), 0.47 * s.z),
            0.012,
        ) * taper;
        let lid = sd_box(
            p,
            Vec3::new(0.0, s.y - 0.5 * lid_h, 0.0),
            Vec3::new(0.5 * s.x, 0.5 * lid_h, 0.5 * s.z),
            0.008,
        );
        body.min(lid)
    })
}

/// An open storage tub: walls and floor 1.2 cm thick and a rim lip.
fn open_tub(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let wall = 0.012;
    Box::new(move |p| {
        let outer = sd_box(
            p,
            Vec3::new(0.0, 0.5 * s.y, 0.0),
            Vec3::new(0.48 * s.x, 0.5 * s.y, 0.48 * s.z),
            0.015,
        );
        let inner = sd_box(
            p,
            Vec3::new(0.0, 0.5 * s.y + wall, 0.0),
            Vec3::new(0.48 * s.x - wall, 0.5 * s.y, 0.48 * s.z - wall),
            0.01,
        );
        let rim = sd_box(
            p,
            Vec3::new(0.0, s.y - 0.01, 0.0),
            Vec3::new(0.5 * s.x, 0.01, 0.5 * s.z),
            0.004,
        );
        let rim_hole = sd_box(
            p,
            Vec3::new(0.0, s.y, 0.0),
            Vec3::new(0.48 * s.x - wall, 0.05, 0.48 * s.z - wall),
            0.01,
        );
        outer.max(-inner).min(rim.max(-rim_hole))
    })
}

/// A computer keyboard: a low, slightly wedged base with rows of keys.
fn keyboard(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let base_h = 0.55 * s.y;
    Box::new(move |p| {
        let base = sd_box(
            p,
            Vec3::new(0.0, 0.5 * base_h, 0.0),
            Vec3::new(0.5 * s.x, 0.5 * base_h, 0.5 * s.z),
            0.004,
        );
        // Keys: a 15 x 5 lattice, folded into one cell with a modulo.
        let pitch_x = 0.92 * s.x / 15.0;
        let pitch_z = 0.8 * s.z / 5.0;
        let kx = ((p.x / pitch_x + 7.5).floor().clamp(0.0, 14.0) - 7.0) * pitch_x;
        let kz = ((p.z / pitch_z + 2.5).floor().clamp(0.0, 4.0) - 2.0) * pitch_z;
        let key = sd_box(
            p,
            Vec3::new(kx, base_h + 0.5 * (s.y - base_h), kz),
            Vec3::new(0.4 * pitch_x, 0.5 * (s.y - base_h) + 0.002, 0.4 * pitch_z),
            0.002,
        );
        base.min(key)
    })
}

fn yoga_ball(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let r = 0.5 * s.min_element();
    Box::new(move |p| sd_sphere(p, Vec3::new(0.0, r, 0.0), r))
}

/// A rolled yoga mat: a cylinder along x with a hollow core.
fn rolled_mat(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let r = 0.5 * s.y.min(s.z);
    Box::new(move |p| {
        let c = Vec3::new(0.0, r, 0.0);
        let outer = sd_cyl_x(p, c, 0.5 * s.x, r) - 0.0;
        let core = sd_cyl_x(p, c, 0.5 * s.x + 0.01, 0.25 * r);
        outer.max(-core)
    })
}

/// A camera tripod: three splayed legs, a centre column and a head.
fn tripod(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let apex = Vec3::new(0.0, 0.78 * s.y, 0.0);
    let spread = 0.5 * s.x.min(s.z) - 0.015;
    let feet: Vec<Vec3> = (0..3)
        .map(|i| {
            let a = std::f32::consts::TAU * i as f32 / 3.0;
            Vec3::new(spread * a.cos(), 0.012, spread * a.sin())
        })
        .collect();
    Box::new(move |p| {
        let mut d = sd_cyl_y(p, Vec3::new(0.0, 0.86 * s.y, 0.0), 0.1 * s.y, 0.016);
        d = d.min(sd_box(
            p,
            Vec3::new(0.0, 0.965 * s.y, 0.0),
            Vec3::new(0.045, 0.035 * s.y, 0.045),
            0.008,
        ));
        d = d.min(sd_cyl_y(p, apex, 0.02, 0.04));
        for f in &feet {
            d = d.min(sd_capsule(p, apex, *f, 0.012));
        }
        d
    })
}

/// A flat mop: a long handle on a rectangular head.
fn mop(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    Box::new(move |p| {
        let head = sd_box(
            p,
            Vec3::new(0.0, 0.025, 0.0),
            Vec3::new(0.5 * s.x, 0.025, 0.5 * s.z),
            0.01,
        );
        let joint = sd_box(
            p,
            Vec3::new(0.0, 0.06, 0.0),
            Vec3::new(0.03, 0.02, 0.02),
            0.005,
        );
        let handle = sd_capsule(
            p,
            Vec3::new(0.0, 0.06, 0.0),
            Vec3::new(0.0, s.y - 0.013, 0.0),
            0.013,
        );
        head.min(joint).min(handle)
    })
}

/// An upright vacuum cleaner: floor head, body canister, handle with a grip.
fn vacuum(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    Box::new(move |p| {
        let head = sd_box(
            p,
            Vec3::new(0.0, 0.04, 0.08 * s.z),
            Vec3::new(0.5 * s.x, 0.04, 0.42 * s.z),
            0.02,
        );
        let body = sd_cyl_y(
            p,
            Vec3::new(0.0, 0.40 * s.y, -0.12 * s.z),
            0.28 * s.y,
            0.36 * s.x.min(s.z),
        );
        let cap = sd_sphere(
            p,
            Vec3::new(0.0, 0.68 * s.y, -0.12 * s.z),
            0.3 * s.x.min(s.z),
        );
        let handle = sd_capsule(
            p,
            Vec3::new(0.0, 0.6 * s.y, -0.12 * s.z),
            Vec3::new(0.0, s.y - 0.05, -0.2 * s.z),
            0.016,
        );
        let grip = sd_capsule(
            p,
            Vec3::new(-0.09, s.y - 0.016, -0.2 * s.z),
            Vec3::new(0.09, s.y - 0.016, -0.2 * s.z),
            0.016,
        );
        let grip_post = sd_capsule(
            p,
            Vec3::new(0.0, s.y - 0.05, -0.2 * s.z),
            Vec3::new(0.0, s.y - 0.016, -0.2 * s.z),
            0.016,
        );
        head.min(body).min(cap).min(handle).min(grip).min(grip_post)
    })
}

/// A clothes rail: two uprights on feet with casters, a top rail and a low bar.
fn clothes_stand(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let r = 0.014;
    let x = 0.5 * s.x - 0.03;
    Box::new(move |p| {
        let mut d = f32::INFINITY;
        for sx in [-x, x] {
            d = d.min(sd_capsule(
                p,
                Vec3::new(sx, 0.06, 0.0),
                Vec3::new(sx, s.y - r, 0.0),
                r,
            ));
            d = d.min(sd_capsule(
                p,
                Vec3::new(sx, 0.05, -0.5 * s.z + 0.03),
                Vec3::new(sx, 0.05, 0.5 * s.z - 0.03),
                0.018,
            ));
            for sz in [-0.5 * s.z + 0.03, 0.5 * s.z - 0.03] {
                d = d.min(sd_sphere(p, Vec3::new(sx, 0.028, sz), 0.028));
            }
        }
        d = d.min(sd_capsule(
            p,
            Vec3::new(-x, s.y - r, 0.0),
            Vec3::new(x, s.y - r, 0.0),
            r,
        ));
        d = d.min(sd_capsule(
            p,
            Vec3::new(-x, 0.2, 0.0),
            Vec3::new(x, 0.2, 0.0),
            0.012,
        ));
        d
    })
}

/// A floor lamp: a weighted disc base, a pole and a conical shade.
fn floor_lamp(s: Vec3) -> Box<dyn Fn(Vec3) -> f32> {
    let shade_h = 0.2 * s.y;
    Box::new(move |p| {
        let base = sd_cyl_y(p, Vec3::new(0.0, 0.015, 0.0), 0.015, 0.3 * s.x.min(s.z));
        let pole = sd_capsule(
            p,
            Vec3::new(0.0, 0.03, 0.0),
            Vec3::new(0.0, s.y - 0.5 * shade_h, 0.0),
            0.013,
        );
        let shade = sd_cone_y(
            p,
            s.y - shade_h,
            s.y,
            0.5 * s.x.min(s.z),
            0.3 * s.x.min(s.z),
        );
        base.min(pole).min(shade)
    })
}

// ----- the pipeline -----

/// A scalar field sampled on a regular grid.
struct Grid {
    origin: Vec3,
    step: f32,
    n: [usize; 3],
    values: Vec<f32>,
}

impl Grid {
    fn new(lo: Vec3, hi: Vec3, step: f32, pad_cells: usize) -> Self {
        let origin = lo - Vec3::splat(step * pad_cells as f32);
        let span = hi - lo + Vec3::splat(2.0 * step * pad_cells as f32);
        let n = [0, 1, 2].map(|a| (span[a] / step).ceil() as usize + 1);
        Self {
            origin,
            step,
            n,
            values: vec![0.0; n[0] * n[1] * n[2]],
        }
    }
    fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n[1] + j) * self.n[0] + i
    }
    fn point(&self, i: usize, j: usize, k: usize) -> Vec3 {
        self.origin + Vec3::new(i as f32, j as f32, k as f32) * self.step
    }
}

fn step_for(size: Vec3) -> f32 {
    (size.max_element() / GRID_RESOLUTION).min(size.min_element() / 8.0)
}

/// Samples a procedural SDF.
fn grid_from_sdf(size: Vec3, f: &dyn Fn(Vec3) -> f32) -> Grid {
    let step = step_for(size);
    let lo = Vec3::new(-0.5 * size.x, 0.0, -0.5 * size.z);
    let mut g = Grid::new(lo, lo + size, step, 3);
    for k in 0..g.n[2] {
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                let v = f(g.point(i, j, k));
                let id = g.idx(i, j, k);
                g.values[id] = v;
            }
        }
    }
    g
}

/// The solid field of a triangle soup: distance minus 0.75 voxel outside, negative wherever
/// a flood fill from the grid boundary cannot reach.
fn grid_from_mesh(mesh: &TriMesh) -> Result<Grid> {
    let bb = mesh.aabb();
    let size = bb.size();
    let step = step_for(size);
    let sdf = MeshSdf::new(mesh).context("model distance structure")?;
    let mut g = Grid::new(bb.min, bb.max, step, 3);
    let band = 3.0 * step;
    let offset = 0.75 * step;
    for k in 0..g.n[2] {
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                let p = g.point(i, j, k);
                let d = sdf
                    .project_within(p, band)
                    .map_or(band, |pr| pr.distance.abs());
                let id = g.idx(i, j, k);
                g.values[id] = d;
            }
        }
    }
    // Flood fill the outside through points farther than `offset` from the surface.
    let [nx, ny, nz] = g.n;
    let mut outside = vec![false; g.values.len()];
    let mut queue = VecDeque::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                if i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1 {
                    let id = g.idx(i, j, k);
                    if g.values[id] >= offset {
                        outside[id] = true;
                        queue.push_back((i, j, k));
                    }
                }
            }
        }
    }
    while let Some((i, j, k)) = queue.pop_front() {
        let mut visit = |i: usize, j: usize, k: usize| {
            let id = g.idx(i, j, k);
            if !outside[id] && g.values[id] >= offset {
                outside[id] = true;
                queue.push_back((i, j, k));
            }
        };
        if i > 0 {
            visit(i - 1, j, k);
        }
        if i + 1 < nx {
            visit(i + 1, j, k);
        }
        if j > 0 {
            visit(i, j - 1, k);
        }
        if j + 1 < ny {
            visit(i, j + 1, k);
        }
        if k > 0 {
            visit(i, j, k - 1);
        }
        if k + 1 < nz {
            visit(i, j, k + 1);
        }
    }
    for (v, out) in g.values.iter_mut().zip(&outside) {
        let d = *v;
        *v = if *out || d < offset { d - offset } else { -d };
    }
    Ok(g)
}

/// Surface nets: one vertex per sign-changing cell (the mean of its edge crossings), one quad
/// per sign-changing grid edge, oriented so normals point to positive values.
fn surface_nets(g: &Grid) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let [nx, ny, nz] = g.n;
    let cell_id = |i: usize, j: usize, k: usize| (k * (ny - 1) + j) * (nx - 1) + i;
    let mut cell_vertex = vec![u32::MAX; (nx - 1) * (ny - 1) * (nz - 1)];
    let mut positions = Vec::new();
    const CORNERS: [[usize; 3]; 8] = [
        [0, 0, 0],
        [1, 0, 0],
        [0, 1, 0],
        [1, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [0, 1, 1],
        [1, 1, 1],
    ];
    const EDGES: [[usize; 2]; 12] = [
        [0, 1],
        [2, 3],
        [4, 5],
        [6, 7],
        [0, 2],
        [1, 3],
        [4, 6],
        [5, 7],
        [0, 4],
        [1, 5],
        [2, 6],
        [3, 7],
    ];
    for k in 0..nz - 1 {
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let vals = CORNERS.map(|c| g.values[g.idx(i + c[0], j + c[1], k + c[2])]);
                let inside = vals.iter().filter(|v| **v < 0.0).count();
                if inside == 0 || inside == 8 {
                    continue;
                }
                let mut sum = Vec3::ZERO;
                let mut count = 0.0;
                for [a, b] in EDGES {
                    let (va, vb) = (vals[a], vals[b]);
                    if (va < 0.0) != (vb < 0.0) {
                        let t = va / (va - vb);
                        let ca = Vec3::new(
                            CORNERS[a][0] as f32,
                            CORNERS[a][1] as f32,
                            CORNERS[a][2] as f32,
                        );
                        let cb = Vec3::new(
                            CORNERS[b][0] as f32,
                            CORNERS[b][1] as f32,
                            CORNERS[b][2] as f32,
                        );
                        sum += ca + (cb - ca) * t;
                        count += 1.0;
                    }
                }
                cell_vertex[cell_id(i, j, k)] = positions.len() as u32;
                positions.push(g.point(i, j, k) + sum / count * g.step);
            }
        }
    }
    let mut tris = Vec::new();
    for k in 1..nz - 1 {
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                let v0 = g.values[g.idx(i, j, k)];
                for axis in 0..3 {
                    let mut e = [i, j, k];
                    e[axis] += 1;
                    if e[axis] >= g.n[axis] {
                        continue;
                    }
                    let v1 = g.values[g.idx(e[0], e[1], e[2])];
                    if (v0 < 0.0) == (v1 < 0.0) {
                        continue;
                    }
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    let cell = |du: usize, dv: usize| {
                        let mut c = [i, j, k];
                        c[u] = c[u] + du - 1;
                        c[v] = c[v] + dv - 1;
                        cell_vertex[cell_id(c[0], c[1], c[2])]
                    };
                    let mut quad = [cell(0, 0), cell(1, 0), cell(1, 1), cell(0, 1)];
                    if quad.contains(&u32::MAX) {
                        continue;
                    }
                    if v0 >= 0.0 {
                        quad.reverse();
                    }
                    let p = quad.map(|q| positions[q as usize]);
                    if (p[0] - p[2]).length_squared() <= (p[1] - p[3]).length_squared() {
                        tris.push([quad[0], quad[1], quad[2]]);
                        tris.push([quad[0], quad[2], quad[3]]);
                    } else {
                        tris.push([quad[0], quad[1], quad[3]]);
                        tris.push([quad[1], quad[2], quad[3]]);
                    }
                }
            }
        }
    }
    (positions, tris)
}

/// Edge collapse down to [`TARGET_TRIANGLES`] (meshoptimizer), then drops unused vertices.
fn simplify(positions: &[Vec3], tris: &[[u32; 3]]) -> Result<(Vec<Vec3>, Vec<[u32; 3]>)> {
    let flat: Vec<u32> = tris.iter().flatten().copied().collect();
    let bytes: Vec<u8> = positions
        .iter()
        .flat_map(|p| p.to_array())
        .flat_map(f32::to_le_bytes)
        .collect();
    let adapter = meshopt::VertexDataAdapter::new(&bytes, 12, 0).context("vertex adapter")?;
    let mut error = 0.0;
    let mut out = meshopt::simplify(
        &flat,
        &adapter,
        TARGET_TRIANGLES * 3,
        0.05,
        meshopt::SimplifyOptions::None,
        Some(&mut error),
    );
    if out.len() > TARGET_TRIANGLES * 3 {
        out = meshopt::simplify(
            &flat,
            &adapter,
            TARGET_TRIANGLES * 3,
            1.0,
            meshopt::SimplifyOptions::None,
            Some(&mut error),
        );
    }
    let mut remap = vec![u32::MAX; positions.len()];
    let mut new_positions = Vec::new();
    let mut new_tris = Vec::with_capacity(out.len() / 3);
    for t in out.chunks_exact(3) {
        let mut tri = [0u32; 3];
        for (slot, &v) in tri.iter_mut().zip(t) {
            if remap[v as usize] == u32::MAX {
                remap[v as usize] = new_positions.len() as u32;
                new_positions.push(positions[v as usize]);
            }
            *slot = remap[v as usize];
        }
        new_tris.push(tri);
    }
    Ok((new_positions, new_tris))
}

/// Counts edges not shared by exactly two triangles (0 for a closed manifold mesh).
fn open_edges(tris: &[[u32; 3]]) -> usize {
    let mut edges: Vec<(u32, u32)> = tris
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    edges.sort_unstable();
    let mut bad = 0;
    let mut i = 0;
    while i < edges.len() {
        let mut j = i;
        while j < edges.len() && edges[j] == edges[i] {
            j += 1;
        }
        if j - i != 2 {
            bad += 1;
        }
        i = j;
    }
    bad
}

/// Fits a mesh's bounding box exactly to `size`, centred on x/z with its bottom on y = 0.
fn fit_to_size(positions: &[Vec3], size: Vec3) -> Vec<Vec3> {
    let (lo, hi) = positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let scale = size / (hi - lo).max(Vec3::splat(1e-9));
    let target_lo = Vec3::new(-0.5 * size.x, 0.0, -0.5 * size.z);
    positions
        .iter()
        .map(|p| target_lo + (*p - lo) * scale)
        .collect()
}

/// The package's furniture folder, downloading and extracting the .deb into the cache if needed.
fn furniture_dir() -> Result<PathBuf> {
    let home = std::env::var_os("HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp"));
    let cache = home.join(".cache/interdreamer/debs");
    let dir = cache.join("ext/usr/share/sweethome3d/furniture");
    if dir.join("BlendSwap-CC-0.sh3f").exists() {
        return Ok(dir);
    }
    fs::create_dir_all(&cache)?;
    let has_deb = |c: &Path| -> Result<Option<PathBuf>> {
        Ok(fs::read_dir(c)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .find(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("sweethome3d-furniture_") && n.ends_with(".deb"))
            }))
    };
    let deb = match has_deb(&cache)? {
        Some(d) => d,
        None => {
            let ok = Command::new("apt-get")
                .args(["download", "sweethome3d-furniture"])
                .current_dir(&cache)
                .status()?
                .success();
            if !ok {
                bail!(
                    "`apt-get download sweethome3d-furniture` failed (run `apt-get update` first?)"
                );
            }
            has_deb(&cache)?.context("the .deb did not appear after apt-get download")?
        }
    };
    let ok = Command::new("dpkg-deb")
        .arg("-x")
        .arg(&deb)
        .arg(cache.join("ext"))
        .status()?
        .success();
    if !ok {
        bail!("dpkg-deb -x {} failed", deb.display());
    }
    Ok(dir)
}

fn read_model(dir: &Path, m: &Model) -> Result<TriMesh> {
    let path = dir.join(format!("{}.sh3f", m.pack));
    let file = fs::File::open(&path).with_context(|| format!("open {}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).with_context(|| format!("read {}", path.display()))?;
    let mut entry = zip
        .by_name(m.entry)
        .with_context(|| format!("{} in {}", m.entry, path.display()))?;
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes)?;
    let (mesh, _) = import_mesh(&bytes).with_context(|| format!("parse {}", m.entry))?;
    let rot = Quat::from_rotation_z(m.rotate_z_deg.to_radians());
    let (positions, tris) = mesh.into_parts();
    Ok(TriMesh::new(
        positions.into_iter().map(|p| rot * p).collect(),
        tris,
    )?)
}

fn build(category: &Category, dir: &Path) -> Result<(TriMesh, usize, Option<Model>)> {
    let size = Vec3::from_array(category.size);
    let (grid, model) = match source(category.id)? {
        Source::Model(m) => {
            let mesh = read_model(dir, &m)?;
            let (positions, tris) = mesh.into_parts();
            let scaled = TriMesh::new(fit_to_size(&positions, size), tris)?;
            (grid_from_mesh(&scaled)?, Some(m))
        }
        Source::Procedural(f) => (grid_from_sdf(size, &*f(size)), None),
    };
    let (positions, tris) = surface_nets(&grid);
    if tris.is_empty() {
        bail!("{}: empty surface", category.id);
    }
    let (positions, tris) = simplify(&positions, &tris)?;
    let open = open_edges(&tris);
    let mesh = TriMesh::new(fit_to_size(&positions, size), tris)?;
    Ok((mesh, open, model))
}

/// Rebuilds every object asset and `static/assets/objects/SOURCES.md`.
pub fn run(workspace_root: &Path) -> Result<()> {
    let dir = furniture_dir()?;
    let out = workspace_root.join("static/assets/objects");
    fs::create_dir_all(&out)?;
    let mut sources = String::from(
        "# Object asset sources\n\nGenerated by `cargo xtask assets objects`.\n\n| category | source | creator | licence | triangles | open edges |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for category in &CATEGORIES {
        let (mesh, open, model) =
            build(category, &dir).with_context(|| format!("category {}", category.id))?;
        let bytes = encode_asset(category.id, &mesh)?;
        fs::write(out.join(format!("{}.idob", category.id)), &bytes)?;
        let (src, creator, licence) = match &model {
            Some(m) => (
                format!(
                    "sweethome3d-furniture {} `{}` ({})",
                    m.pack, m.entry, m.title
                ),
                m.creator,
                m.licence,
            ),
            None => (
                "procedural (xtask/src/assets_objects.rs)".to_string(),
                "InterDreamer",
                "Apache-2.0 (project)",
            ),
        };
        sources.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            category.id,
            src,
            creator,
            licence,
            mesh.triangles().len(),
            open
        ));
        println!(
            "{:18} {:5} triangles {:6} bytes, {} open edges",
            category.id,
            mesh.triangles().len(),
            bytes.len(),
            open
        );
    }
    fs::write(out.join("SOURCES.md"), sources)?;
    Ok(())
}
