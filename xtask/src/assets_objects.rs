//! `cargo xtask assets objects`: rebuilds `static/assets/objects/*.idob` (one per catalogue
//! category) from the Debian package `sweethome3d-furniture` and from procedural shapes.
//!
//! Every object goes through the same pipeline, so that each asset is a closed, 2-manifold,
//! consistently oriented surface whose exact SDF sign is right everywhere:
//! 1. a source: an OBJ model from the package (scaled per axis to the category size) or a
//!    procedural signed distance built from boxes, capsules, cylinders and spheres;
//! 2. a signed field on a grid (voxel = largest side / 192): for models, the unsigned distance
//!    to the triangles minus an offset (1 voxel, else 0.75 or 1.25, see [`MODEL_OFFSETS`]),
//!    negative also where a flood fill from outside cannot reach (so open or overlapping parts
//!    become one solid);
//! 3. the inside/outside grid made well-composed (no critical cell, see `critical_fix`) by
//!    moving the few grid points where parts nearly touch inside;
//! 4. surface nets, which on a well-composed grid are a closed 2-manifold (checked);
//! 5. meshoptimizer's edge-collapse simplification to at most [`TARGET_TRIANGLES`], then
//!    rescaling to the exact category size (centred on x/z, bottom on y = 0) and the core's
//!    16-bit encoding; the result is checked (topology, and the SDF sign against the winding
//!    number) and, where a collapse pinched the surface, repaired (back-to-back flaps dropped,
//!    vertices split) or redone with the region locked (see `simplify`);
//! 6. a last check of the bytes as written: the build fails on any defect.
//!
//! The output is deterministic: no threads, no hash-order iteration, fixed grid rules.

use std::collections::VecDeque;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use glam::{Quat, Vec3};
use interdreamer_core::geometry::{
    MeshSdf, TopologyReport, TriMesh, check_topology, check_triangles, defective_vertices,
    stratified_surface_samples,
};
use interdreamer_core::object::{CATEGORIES, Category, decode_asset, encode_asset, import_mesh};
use interdreamer_core::rng::Rng;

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

/// The solid field of a triangle soup: distance minus `offset_cells` voxels outside, negative wherever
/// a flood fill from the grid boundary cannot reach.
fn grid_from_mesh(mesh: &TriMesh, offset_cells: f32) -> Result<Grid> {
    let bb = mesh.aabb();
    let size = bb.size();
    let step = step_for(size);
    let sdf = MeshSdf::new(mesh).context("model distance structure")?;
    let mut g = Grid::new(bb.min, bb.max, step, 3);
    let band = 3.0 * step;
    let offset = offset_cells * step;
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

/// Corner offsets of a grid cell, in the bit order of [`cell_mask`].
const CELL_CORNERS: [[usize; 3]; 8] = [
    [0, 0, 0],
    [1, 0, 0],
    [0, 1, 0],
    [1, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [0, 1, 1],
    [1, 1, 1],
];
/// The six faces of a cell as corner bits in cyclic order (so corners 0 and 2 are diagonal).
const CELL_FACES: [[usize; 4]; 6] = [
    [0, 1, 3, 2],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 3, 7, 6],
    [0, 2, 6, 4],
    [1, 3, 7, 5],
];

/// Bit c set when corner c of cell (i, j, k) is inside (value < 0).
fn cell_mask(g: &Grid, i: usize, j: usize, k: usize) -> u8 {
    let mut mask = 0u8;
    for (bit, c) in CELL_CORNERS.iter().enumerate() {
        if g.values[g.idx(i + c[0], j + c[1], k + c[2])] < 0.0 {
            mask |= 1 << bit;
        }
    }
    mask
}

/// A corner (bit) of a cell with a critical configuration to move inside, or `None` if the
/// cell is not critical. Critical (Latecki's well-composedness): a face whose inside corners
/// are exactly one diagonal pair or whose outside corners are, or a cell whose inside or
/// outside corners are exactly one antipodal pair. Without critical cells, inside and outside
/// corners of every cell are each edge-connected, so each cell holds one disk of surface and
/// each face two crossing edges: the dual (surface nets) quad mesh is then a closed 2-manifold.
fn critical_fix(mask: u8) -> Option<usize> {
    let outside_corner = |bits: &[usize]| bits.iter().copied().find(|&b| mask & (1 << b) == 0);
    for f in CELL_FACES {
        let inside = f.map(|b| mask & (1 << b) != 0);
        if inside[0] == inside[2] && inside[1] == inside[3] && inside[0] != inside[1] {
            return outside_corner(&f);
        }
    }
    let count = mask.count_ones();
    for a in 0..4usize {
        let pair = (1u8 << a) | (1u8 << (7 - a));
        if (count == 2 && mask == pair) || (count == 6 && !mask == pair) {
            return outside_corner(&[0, 1, 2, 3, 4, 5, 6, 7]);
        }
    }
    None
}

/// Moves grid points inside (to a small negative value) until no cell is critical (see
/// [`critical_fix`]), so that surface nets give a closed 2-manifold. Only grows the solid, by
/// single points where parts nearly touch or sheets pinch. Returns how many points moved.
fn make_well_composed(g: &mut Grid) -> Result<usize> {
    let [nx, ny, nz] = g.n;
    let inside_value = -0.02 * g.step;
    let mut moved = 0;
    for pass in 0.. {
        if pass > 64 {
            bail!("the grid did not become well-composed in 64 passes");
        }
        let mut changed = 0;
        for k in 0..nz - 1 {
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    while let Some(bit) = critical_fix(cell_mask(g, i, j, k)) {
                        let c = CELL_CORNERS[bit];
                        let id = g.idx(i + c[0], j + c[1], k + c[2]);
                        g.values[id] = inside_value;
                        changed += 1;
                    }
                }
            }
        }
        if changed == 0 {
            break;
        }
        moved += changed;
    }
    Ok(moved)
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

/// Edge collapse (meshoptimizer) to at most [`TARGET_TRIANGLES`] with `locked` vertices kept
/// in place; returns the kept vertices' original indices and the triangles over them.
fn simplify_with(
    positions: &[Vec3],
    tris: &[[u32; 3]],
    locked: &[bool],
    target_triangles: usize,
) -> Result<(Vec<u32>, Vec<[u32; 3]>)> {
    let flat: Vec<u32> = tris.iter().flatten().copied().collect();
    let bytes: Vec<u8> = positions
        .iter()
        .flat_map(|p| p.to_array())
        .flat_map(f32::to_le_bytes)
        .collect();
    let adapter = meshopt::VertexDataAdapter::new(&bytes, 12, 0).context("vertex adapter")?;
    let target = target_triangles * 3;
    let mut error = 0.0;
    let mut out = Vec::new();
    for target_error in [0.05, 1.0] {
        out = meshopt::simplify_with_locks(
            &flat,
            &adapter,
            locked,
            target,
            target_error,
            meshopt::SimplifyOptions::None,
            Some(&mut error),
        );
        if out.len() <= target {
            break;
        }
    }
    if out.len() > target {
        bail!(
            "decimation stopped at {} triangles, above {target_triangles} ({} vertices locked)",
            out.len() / 3,
            locked.iter().filter(|l| **l).count()
        );
    }
    let mut remap = vec![u32::MAX; positions.len()];
    let mut kept = Vec::new();
    let mut new_tris = Vec::with_capacity(out.len() / 3);
    for t in out.chunks_exact(3) {
        let mut tri = [0u32; 3];
        for (slot, &v) in tri.iter_mut().zip(t) {
            if remap[v as usize] == u32::MAX {
                remap[v as usize] = kept.len() as u32;
                kept.push(v);
            }
            *slot = remap[v as usize];
        }
        new_tris.push(tri);
    }
    Ok((kept, new_tris))
}

/// Drops flaps: pairs of triangles on the same three vertices with opposite orientations
/// (back to back, enclosing nothing), which a decimation collapse can leave where a thin part
/// was squashed flat. Removing both keeps every edge's count of each direction balanced.
/// Gives `None` if a triangle is repeated with the same orientation (not repairable here).
fn without_flaps(tris: &[[u32; 3]]) -> Option<Vec<[u32; 3]>> {
    let canonical = |t: &[u32; 3]| {
        let mut k = *t;
        k.sort_unstable();
        k
    };
    // Even permutations of the sorted triple keep its orientation.
    let orientation = |t: &[u32; 3]| {
        let k = canonical(t);
        let r = [k[1], k[2], k[0]];
        let rr = [k[2], k[0], k[1]];
        *t == k || *t == r || *t == rr
    };
    let mut keyed: Vec<([u32; 3], usize)> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| (canonical(t), i))
        .collect();
    keyed.sort_unstable();
    let mut keep = vec![true; tris.len()];
    for group in keyed.chunk_by(|x, y| x.0 == y.0) {
        match group {
            [_] => {}
            [(_, a), (_, b)] if orientation(&tris[*a]) != orientation(&tris[*b]) => {
                keep[*a] = false;
                keep[*b] = false;
            }
            _ => return None,
        }
    }
    Some(
        tris.iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(t, _)| *t)
            .collect(),
    )
}

/// How far (metres) [`split_non_manifold`] moves split vertex copies into their own solid.
const SPLIT_INSET: f32 = 5e-4;

/// Makes an edge-paired mesh 2-manifold by splitting vertices: around every edge used by
/// more than two triangles, the triangles are paired (in angular order about the edge, each
/// with its neighbour across a solid wedge, so orientations are opposite), and then every
/// vertex whose corners form several fans through paired edges becomes one vertex per fan.
/// Where the pairing is impossible (odd or non-alternating orientations) gives `None`.
/// Each copy of a split vertex then moves [`SPLIT_INSET`] into its own solid, so the sheets
/// that touched are slightly apart.
fn split_non_manifold(mesh: &TriMesh) -> Result<Option<TriMesh>> {
    let pos = mesh.positions();
    let Some(tris) = without_flaps(mesh.triangles()) else {
        return Ok(None);
    };
    let tris = &tris[..];
    let half = |h: usize| {
        let t = tris[h / 3];
        (t[h % 3], t[(h + 1) % 3])
    };
    let mut by_edge: Vec<((u32, u32), usize)> = (0..tris.len() * 3)
        .map(|h| {
            let (a, b) = half(h);
            ((a.min(b), a.max(b)), h)
        })
        .collect();
    by_edge.sort_unstable();
    let mut twin = vec![usize::MAX; tris.len() * 3];
    for group in by_edge.chunk_by(|x, y| x.0 == y.0) {
        let ((lo, hi), _) = group[0];
        if group.len() % 2 == 1 {
            return Ok(None);
        }
        if group.len() == 2 {
            let (h0, h1) = (group[0].1, group[1].1);
            if half(h0).0 == half(h1).0 {
                return Ok(None);
            }
            twin[h0] = h1;
            twin[h1] = h0;
            continue;
        }
        // Angular order of the triangles about the axis lo -> hi.
        let axis = (pos[hi as usize] - pos[lo as usize]).normalize_or_zero();
        let e0 = axis.any_orthonormal_vector();
        let e1 = axis.cross(e0);
        let mut around: Vec<(f32, usize)> = group
            .iter()
            .map(|&(_, h)| {
                let t = tris[h / 3];
                let third = t[(h % 3 + 2) % 3];
                let d = pos[third as usize] - pos[lo as usize];
                (d.dot(e1).atan2(d.dot(e0)), h)
            })
            .collect();
        around.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let n = around.len();
        let forward = |h: usize| half(h).0 == lo;
        for w in 0..n {
            if forward(around[w].1) == forward(around[(w + 1) % n].1) {
                return Ok(None);
            }
        }
        // Sweeping from triangle 0 to triangle 1 (increasing angle): is that wedge solid?
        let h0 = around[0].1;
        let t0 = tris[h0 / 3];
        let [a, b, c] = t0.map(|v| pos[v as usize]);
        let normal = (b - a).cross(c - a);
        let third = pos[t0[(h0 % 3 + 2) % 3] as usize] - pos[lo as usize];
        let radial = third - axis * third.dot(axis);
        let sweep = axis.cross(radial);
        let first = usize::from(sweep.dot(normal) >= 0.0);
        for w in (first..first + n).step_by(2) {
            let (x, y) = (around[w % n].1, around[(w + 1) % n].1);
            twin[x] = y;
            twin[y] = x;
        }
    }
    // Union corners around each vertex through paired edges.
    let mut parent: Vec<usize> = (0..tris.len() * 3).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for (h, &tw) in twin.iter().enumerate() {
        // Corner h (vertex tris[h/3][h%3]) owns outgoing half-edge h; its twin (next -> v)
        // lies in triangle t' with v at the following corner.
        if tw == usize::MAX {
            return Ok(None);
        }
        let other = tw / 3 * 3 + (tw % 3 + 1) % 3;
        let (ra, rb) = (find(&mut parent, h), find(&mut parent, other));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut positions = pos.to_vec();
    let mut root_vertex: Vec<u32> = vec![u32::MAX; tris.len() * 3];
    let mut vertex_used = vec![false; pos.len()];
    let mut out = tris.to_vec();
    for h in 0..tris.len() * 3 {
        let r = find(&mut parent, h);
        if root_vertex[r] == u32::MAX {
            let v = tris[h / 3][h % 3] as usize;
            root_vertex[r] = if vertex_used[v] {
                positions.push(pos[v]);
                (positions.len() - 1) as u32
            } else {
                vertex_used[v] = true;
                v as u32
            };
        }
        out[h / 3][h % 3] = root_vertex[r];
    }
    // Pull every copy of a split vertex into its own solid by SPLIT_INSET along its fan's
    // normal, so that the sheets that touched are apart and each copy's pseudo-normal is the
    // only one near the former contact.
    let split_from: Vec<bool> = {
        let mut copies = vec![0u32; pos.len()];
        let mut seen = vec![false; positions.len()];
        for (t, o) in out.iter().flatten().zip(tris.iter().flatten()) {
            if !seen[*t as usize] {
                seen[*t as usize] = true;
                copies[*o as usize] += 1;
            }
        }
        let mut from = vec![false; positions.len()];
        for (t, o) in out.iter().flatten().zip(tris.iter().flatten()) {
            from[*t as usize] = copies[*o as usize] > 1;
        }
        from
    };
    let mut fan_normal = vec![Vec3::ZERO; positions.len()];
    for t in &out {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let n = (b - a).cross(c - a);
        for v in t {
            fan_normal[*v as usize] += n;
        }
    }
    for (v, p) in positions.iter_mut().enumerate() {
        if split_from[v] {
            *p -= fan_normal[v].normalize_or_zero() * SPLIT_INSET;
        }
    }
    // Drop vertices only flaps used.
    let mut remap = vec![u32::MAX; positions.len()];
    let mut compact = Vec::new();
    for v in out.iter_mut().flatten() {
        if remap[*v as usize] == u32::MAX {
            remap[*v as usize] = compact.len() as u32;
            compact.push(positions[*v as usize]);
        }
        *v = remap[*v as usize];
    }
    Ok(Some(TriMesh::new(compact, out)?))
}

/// The generalised winding number of `mesh` at `p` (1 inside a closed surface, 0 outside).
fn winding_number(mesh: &TriMesh, p: Vec3) -> f64 {
    let mut total = 0.0f64;
    for [a, b, c] in mesh.corners() {
        let (a, b, c) = ((a - p).as_dvec3(), (b - p).as_dvec3(), (c - p).as_dvec3());
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        total += 2.0 * num.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

/// Surface points the build's sign check probes around.
const SIGN_CHECK_SAMPLES: usize = 6144;

/// The build's sign check: probes 3 mm and 1 cm out and in along the normal at [`SIGN_CHECK_SAMPLES`]
/// stratified surface points; returns the closest surface points of probes where the exact
/// SDF's sign disagrees with the winding number (an independent oracle).
fn wrong_sign_points(mesh: &TriMesh) -> Result<Vec<Vec3>> {
    let sdf = MeshSdf::new(mesh)?;
    let mut rng = Rng::new(0x5d_f5);
    let mut wrong = Vec::new();
    for s in stratified_surface_samples(mesh, SIGN_CHECK_SAMPLES, &mut rng) {
        for offset in [0.003, -0.003, 0.01, -0.01] {
            let probe = s.point + s.normal * offset;
            let w = winding_number(mesh, probe);
            if (w - 0.5).abs() < 0.25 {
                continue;
            }
            let pr = sdf.project(probe);
            if (pr.distance < 0.0) != (w > 0.5) {
                wrong.push(pr.point);
            }
        }
    }
    Ok(wrong)
}

/// Distance from `p` to the segment `a`-`b`.
fn segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// How many lock-and-retry rounds [`simplify`] makes before giving up.
const SIMPLIFY_ATTEMPTS: usize = 48;
/// Lock-and-retry rounds per decimation target.
const ROUNDS_PER_TARGET: usize = 4;

/// Decimates a closed manifold to at most [`TARGET_TRIANGLES`] and keeps it one. Meshoptimizer
/// does not guarantee that: a collapse can pinch two nearby sheets (a thin groove or two parts
/// a voxel apart) into a non-manifold edge. Each result is checked after the final fit and
/// quantisation (`finish`); where it is defective, the input vertices within a growing radius
/// (2 grid cells, growing by one cell each time a defect recurs there) of the defective vertices are locked and
/// the decimation redone, so that the region keeps its fine surface-nets triangles. Deterministic.
/// Returns the mesh, the rounds made and the vertices locked.
fn simplify(
    positions: &[Vec3],
    tris: &[[u32; 3]],
    step: f32,
    finish: &dyn Fn(Vec<Vec3>, Vec<[u32; 3]>) -> Result<TriMesh>,
) -> Result<(TriMesh, usize, usize)> {
    let mut locked = vec![false; positions.len()];
    // Lock regions: capsules (segment ends and radius).
    let mut regions: Vec<(Vec3, Vec3, f32)> = Vec::new();
    let add = |regions: &mut Vec<(Vec3, Vec3, f32)>, a: Vec3, b: Vec3| {
        // A defect again inside (or next to) a locked region grows that region.
        match regions.iter_mut().find(|(ra, rb, rr)| {
            segment_distance(a, *ra, *rb).min(segment_distance(b, *ra, *rb)) <= *rr + step
        }) {
            Some(region) => region.2 += step,
            None => regions.push((a, b, 2.0 * step)),
        }
    };
    let lock = |locked: &mut [bool], regions: &[(Vec3, Vec3, f32)]| {
        for (l, p) in locked.iter_mut().zip(positions) {
            if !*l
                && regions
                    .iter()
                    .any(|(a, b, r)| segment_distance(*p, *a, *b) <= *r)
            {
                *l = true;
            }
        }
    };
    for round in 0..SIMPLIFY_ATTEMPTS {
        // Every ROUNDS_PER_TARGET rounds, start over with no locks and a target 10 triangles
        // lower (a different collapse order).
        if round % ROUNDS_PER_TARGET == 0 {
            locked.iter_mut().for_each(|l| *l = false);
            regions.clear();
        }
        let target = TARGET_TRIANGLES - 10 * (round / ROUNDS_PER_TARGET);
        let Ok((kept, t)) = simplify_with(positions, tris, &locked, target) else {
            continue;
        };
        let p: Vec<Vec3> = kept.iter().map(|&v| positions[v as usize]).collect();
        let mesh = finish(p, t)?;
        let bad = defective_vertices(mesh.positions(), mesh.triangles());
        if bad.is_empty() {
            let wrong = wrong_sign_points(&mesh)?;
            if wrong.is_empty() {
                return Ok((mesh, round + 1, locked.iter().filter(|l| **l).count()));
            }
            // Manifold, but the SDF sign disagrees with the winding number somewhere (a
            // decimation that made two nearby sheets cross): lock there and redo.
            for c in wrong {
                add(&mut regions, c, c);
            }
            lock(&mut locked, &regions);
            continue;
        }
        let split = split_non_manifold(&mesh)?;
        if let Some(split) = split
            && check_topology(&split).is_closed_manifold()
            && wrong_sign_points(&split)?.is_empty()
        {
            return Ok((split, round + 1, locked.iter().filter(|l| **l).count()));
        }
        for &v in &bad {
            let c = positions[kept[v as usize] as usize];
            add(&mut regions, c, c);
        }
        lock(&mut locked, &regions);
    }
    bail!("decimation was not a closed manifold after {SIMPLIFY_ATTEMPTS} lock-and-retry rounds")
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

/// What [`build`] made for one category.
struct Built {
    mesh: TriMesh,
    model: Option<Model>,
    /// Grid points moved inside to make the grid well-composed.
    moved: usize,
    /// Decimation rounds made before one was manifold.
    attempts: usize,
    /// Surface-nets vertices locked against decimation.
    locked: usize,
}

/// Offsets (grid cells) of a model's solid from its triangles, tried in turn until the
/// decimation is a closed manifold with the right sign: a thicker offset keeps thin parts from
/// being squashed flat, but a different one can suit a model's near-touching parts better.
const MODEL_OFFSETS: [f32; 3] = [1.0, 0.75, 1.25];

fn build(category: &Category, dir: &Path) -> Result<Built> {
    let size = Vec3::from_array(category.size);
    match source(category.id)? {
        Source::Model(m) => {
            let mesh = read_model(dir, &m)?;
            let (positions, tris) = mesh.into_parts();
            let scaled = TriMesh::new(fit_to_size(&positions, size), tris)?;
            let mut errors = Vec::new();
            for offset in MODEL_OFFSETS {
                match build_from_grid(category, grid_from_mesh(&scaled, offset)?) {
                    Ok(mut built) => {
                        built.model = Some(m);
                        return Ok(built);
                    }
                    Err(e) => errors.push(format!("offset {offset}: {e:#}")),
                }
            }
            bail!("{}", errors.join("; "))
        }
        Source::Procedural(f) => build_from_grid(category, grid_from_sdf(size, &*f(size))),
    }
}

fn build_from_grid(category: &Category, mut grid: Grid) -> Result<Built> {
    let size = Vec3::from_array(category.size);
    let moved = make_well_composed(&mut grid)?;
    let (positions, tris) = surface_nets(&grid);
    if tris.is_empty() {
        bail!("{}: empty surface", category.id);
    }
    // Topology only: zero-area triangles (coincident cell vertices) go in the decimation, and
    // the final mesh is checked for them.
    let report = TopologyReport {
        degenerate_triangles: 0,
        folded_edges: 0,
        ..check_triangles(&positions, &tris)
    };
    if !report.is_closed_manifold() {
        bail!("surface nets gave a surface that is not a closed manifold: {report}");
    }
    // The mesh as the product will see it: fitted, encoded (16-bit positions) and decoded.
    let finish = |p: Vec<Vec3>, t: Vec<[u32; 3]>| -> Result<TriMesh> {
        let fitted = TriMesh::new(fit_to_size(&p, size), t)?;
        let bytes = encode_asset(category.id, &fitted)?;
        Ok(decode_asset(&bytes)?.mesh)
    };
    let (mesh, attempts, locked) = simplify(&positions, &tris, grid.step, &finish)?;
    Ok(Built {
        mesh,
        model: None,
        moved,
        attempts,
        locked,
    })
}

/// Rebuilds every object asset and `static/assets/objects/SOURCES.md`.
pub fn run(workspace_root: &Path) -> Result<()> {
    let dir = furniture_dir()?;
    let out = workspace_root.join("static/assets/objects");
    fs::create_dir_all(&out)?;
    let mut sources = String::from(
        "# Object asset sources\n\nGenerated by `cargo xtask assets objects`.\n\nEvery mesh is checked to be closed, 2-manifold and consistently oriented, with no degenerate or inverted sliver triangle, and its exact SDF sign is checked against the winding number at 24,576 probes; the build fails otherwise. *Grid points moved* made the grid well-composed (manifold surface nets); *locked* surface-nets vertices were kept out of the decimation where it had pinched the surface.\n\n| category | source | creator | licence | triangles | open or non-manifold edges | grid points moved | vertices locked |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for category in &CATEGORIES {
        let Built {
            mesh,
            model,
            moved,
            attempts,
            locked,
        } = build(category, &dir).with_context(|| format!("category {}", category.id))?;
        let bytes = encode_asset(category.id, &mesh)?;
        // The importer check: the bytes as written must decode to a closed manifold.
        let report = check_topology(&decode_asset(&bytes)?.mesh);
        if !report.is_closed_manifold() {
            bail!(
                "{}: the encoded mesh is not a closed manifold: {report}",
                category.id
            );
        }
        let wrong = wrong_sign_points(&decode_asset(&bytes)?.mesh)?.len();
        if wrong > 0 {
            bail!(
                "{}: the encoded mesh's SDF sign is wrong at {wrong} probes",
                category.id
            );
        }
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
            "| {} | {} | {} | {} | {} | {} | {moved} | {locked} |\n",
            category.id,
            src,
            creator,
            licence,
            mesh.triangles().len(),
            report.boundary_edges + report.non_manifold_edges
        ));
        println!(
            "{:18} {:5} triangles {:6} bytes, {moved} grid points moved inside, {attempts} decimation rounds, {locked} vertices locked",
            category.id,
            mesh.triangles().len(),
            bytes.len(),
        );
    }
    fs::write(out.join("SOURCES.md"), sources)?;
    Ok(())
}
