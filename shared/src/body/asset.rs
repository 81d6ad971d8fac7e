//! The binary body asset: encoder and decoder.
//!
//! # Format, version 1
//! Little-endian throughout. Arrays are stored column by column (all x, then all y, ...), which
//! compresses well with brotli.
//!
//! | field | type | meaning |
//! | --- | --- | --- |
//! | magic | 8 bytes | `IDBODY\r\n` |
//! | version | u32 | `1` |
//! | name | u16 length + UTF-8 | source description |
//! | source_offset | 3 × f32 | see [`BodyModel::source_offset`] |
//! | rest_joints | 24 × 3 × f32 | joint-major (x, y, z per joint), body frame, metres |
//! | render mesh | mesh block | |
//! | contact mesh | mesh block | |
//! | checksum | u64 | FNV-1a 64 of every byte before it |
//!
//! A mesh block, for `n` vertices and `t` triangles:
//!
//! | field | type | meaning |
//! | --- | --- | --- |
//! | n, t | u32, u32 | counts (`n <= 65536`, `t >= 1`) |
//! | flags | u32 | bit 0: UVs present; other bits must be 0 |
//! | bbox_min, bbox_max | 3 × f32 each | box for position quantisation |
//! | positions | 3 columns × n × u16 | `min + q / 65535 * (max - min)` (step < 0.03 mm for 2 m) |
//! | normals | 2 columns × n × i16 | octahedral encoding, `q / 32767` |
//! | uvs | 2 columns × n × u16 | `q / 65535`, only with flag bit 0 |
//! | joints | 4 columns × n × u8 | joint ids of the 4 influences |
//! | weights | 4 columns × n × u16 | `q / 65535`, each vertex's four sum to 65535 |
//! | part labels | n × u8 | SMPL 24-part label |
//! | coarse masks | n × u16 | coarse-part bits |
//! | indices | 3t × u16 | triangle list |
//!
//! Decoding checks the magic, version, every length and the checksum, and validates the
//! result (see [`BodyMesh::new`]); truncated or corrupted bytes give an error, never a panic.

use glam::{Vec2, Vec3};

use super::mesh::{BodyMesh, BodyMeshParts, MAX_INFLUENCES, SkinInfluences};
use super::skeleton::{JOINT_COUNT, Skeleton};
use super::{BodyError, BodyModel};

/// Magic bytes at the start of a body asset.
pub const MAGIC: [u8; 8] = *b"IDBODY\r\n";
/// Current format version.
pub const VERSION: u32 = 1;
/// Largest vertex count a mesh block can hold (indices are u16).
pub const MAX_VERTICES: usize = 65536;

const FLAG_UVS: u32 = 1;

/// Encodes a model (deterministic), failing if a mesh has more than [`MAX_VERTICES`] vertices.
pub fn encode(model: &BodyModel) -> Result<Vec<u8>, BodyError> {
    let mut out = Vec::new();
    out.extend_from_slice(&MAGIC);
    put_u32(&mut out, VERSION);
    let name = model.name.as_bytes();
    let name_len = u16::try_from(name.len())
        .map_err(|_| BodyError::Invalid("name longer than 65535 bytes".into()))?;
    out.extend_from_slice(&name_len.to_le_bytes());
    out.extend_from_slice(name);
    put_vec3(&mut out, model.source_offset);
    for j in &model.skeleton.rest_joints {
        put_vec3(&mut out, *j);
    }
    encode_mesh(&mut out, &model.render)?;
    encode_mesh(&mut out, &model.contact)?;
    let checksum = fnv1a64(&out);
    out.extend_from_slice(&checksum.to_le_bytes());
    Ok(out)
}

/// Decodes a model (see the module docs for the format).
pub fn decode(bytes: &[u8]) -> Result<BodyModel, BodyError> {
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(BodyError::BadMagic);
    }
    let body_len = bytes
        .len()
        .checked_sub(8)
        .ok_or(BodyError::Truncated("checksum"))?;
    let mut r = Reader {
        bytes,
        pos: MAGIC.len(),
    };
    let version = r.u32("version")?;
    if version != VERSION {
        return Err(BodyError::UnsupportedVersion(version));
    }
    if body_len < MAGIC.len() + 4 {
        return Err(BodyError::Truncated("checksum"));
    }
    let (body, tail) = bytes.split_at(body_len);
    let mut stored = [0u8; 8];
    stored.copy_from_slice(tail);
    if fnv1a64(body) != u64::from_le_bytes(stored) {
        // Tell truncation and corruption apart where we can: a short file fails the checksum
        // too, but a clear length error is more useful when the structure ends early.
        let mut probe = Reader {
            bytes: body,
            pos: r.pos,
        };
        decode_rest(&mut probe)?;
        return Err(BodyError::Checksum);
    }
    let mut r = Reader {
        bytes: body,
        pos: r.pos,
    };
    let model = decode_rest(&mut r)?;
    if r.pos != body.len() {
        return Err(BodyError::Invalid(
            "trailing bytes after the contact mesh".into(),
        ));
    }
    Ok(model)
}

fn decode_rest(r: &mut Reader<'_>) -> Result<BodyModel, BodyError> {
    let name_len = r.u16("name length")? as usize;
    let name = core::str::from_utf8(r.take(name_len, "name")?)
        .map_err(|_| BodyError::Invalid("name is not UTF-8".into()))?
        .to_owned();
    let source_offset = r.vec3("source offset")?;
    let mut rest_joints = [Vec3::ZERO; JOINT_COUNT];
    for j in &mut rest_joints {
        *j = r.vec3("rest joints")?;
        if !j.is_finite() {
            return Err(BodyError::Invalid("non-finite rest joint".into()));
        }
    }
    let render = decode_mesh(r)?;
    let contact = decode_mesh(r)?;
    Ok(BodyModel {
        name,
        source_offset,
        skeleton: Skeleton { rest_joints },
        render,
        contact,
    })
}

fn encode_mesh(out: &mut Vec<u8>, mesh: &BodyMesh) -> Result<(), BodyError> {
    let n = mesh.vertex_count();
    if n > MAX_VERTICES {
        return Err(BodyError::Invalid(format!(
            "mesh has {n} vertices, the format holds {MAX_VERTICES}"
        )));
    }
    let t = mesh.indices().len() / 3;
    put_u32(out, n as u32);
    put_u32(out, t as u32);
    let has_uvs = !mesh.uvs().is_empty();
    put_u32(out, if has_uvs { FLAG_UVS } else { 0 });
    let (min, max) = bbox(mesh.rest_positions());
    put_vec3(out, min);
    put_vec3(out, max);
    let extent = max - min;
    for axis in 0..3 {
        for p in mesh.rest_positions() {
            let e = extent[axis];
            let q = if e > 0.0 {
                (p[axis] - min[axis]) / e
            } else {
                0.0
            };
            put_u16(out, quantise_unit(q));
        }
    }
    let octs: Vec<[i16; 2]> = mesh.rest_normals().iter().map(|n| oct_encode(*n)).collect();
    for c in 0..2 {
        for o in &octs {
            out.extend_from_slice(&o[c].to_le_bytes());
        }
    }
    if has_uvs {
        for c in 0..2 {
            for uv in mesh.uvs() {
                put_u16(out, quantise_unit(uv[c]));
            }
        }
    }
    for k in 0..MAX_INFLUENCES {
        for s in mesh.skin() {
            out.push(s.joints[k]);
        }
    }
    let quantised: Vec<[u16; MAX_INFLUENCES]> = mesh
        .skin()
        .iter()
        .map(|s| quantise_weights(&s.weights))
        .collect();
    for k in 0..MAX_INFLUENCES {
        for q in &quantised {
            put_u16(out, q[k]);
        }
    }
    out.extend_from_slice(mesh.part_labels());
    for m in mesh.coarse_masks() {
        put_u16(out, *m);
    }
    for i in mesh.indices() {
        // n <= 65536, so every index fits.
        put_u16(out, *i as u16);
    }
    Ok(())
}

fn decode_mesh(r: &mut Reader<'_>) -> Result<BodyMesh, BodyError> {
    let n = r.u32("vertex count")? as usize;
    let t = r.u32("triangle count")? as usize;
    let flags = r.u32("mesh flags")?;
    if n == 0 || n > MAX_VERTICES || t == 0 {
        return Err(BodyError::Invalid(format!(
            "mesh counts {n} vertices, {t} triangles"
        )));
    }
    if flags & !FLAG_UVS != 0 {
        return Err(BodyError::Invalid(format!("unknown mesh flags {flags:#x}")));
    }
    // Check the whole block length up front, so a corrupt count cannot make us allocate a lot.
    let has_uvs = flags & FLAG_UVS != 0;
    let per_vertex = 6 + 4 + if has_uvs { 4 } else { 0 } + 4 + 8 + 1 + 2;
    let need = n
        .checked_mul(per_vertex)
        .and_then(|v| t.checked_mul(6).and_then(|i| v.checked_add(i)))
        .and_then(|v| v.checked_add(24))
        .ok_or(BodyError::Truncated("mesh block"))?;
    if r.remaining() < need {
        return Err(BodyError::Truncated("mesh block"));
    }
    let min = r.vec3("bbox")?;
    let max = r.vec3("bbox")?;
    if !min.is_finite() || !max.is_finite() {
        return Err(BodyError::Invalid("non-finite bounding box".into()));
    }
    let extent = max - min;
    let mut positions = vec![Vec3::ZERO; n];
    for axis in 0..3 {
        for p in &mut positions {
            let q = r.u16("positions")?;
            p[axis] = min[axis] + dequantise_unit(q) * extent[axis];
        }
    }
    let mut octs = vec![[0i16; 2]; n];
    for c in 0..2 {
        for o in &mut octs {
            o[c] = r.u16("normals")? as i16;
        }
    }
    let normals = octs.iter().map(|o| oct_decode(*o)).collect();
    let mut uvs = Vec::new();
    if has_uvs {
        uvs = vec![Vec2::ZERO; n];
        for c in 0..2 {
            for uv in &mut uvs {
                uv[c] = dequantise_unit(r.u16("uvs")?);
            }
        }
    }
    let mut skin = vec![SkinInfluences::default(); n];
    for k in 0..MAX_INFLUENCES {
        for s in &mut skin {
            s.joints[k] = r.u8("joints")?;
        }
    }
    let mut qw = vec![[0u16; MAX_INFLUENCES]; n];
    for k in 0..MAX_INFLUENCES {
        for q in &mut qw {
            q[k] = r.u16("weights")?;
        }
    }
    for (s, q) in skin.iter_mut().zip(&qw) {
        let total: u32 = q.iter().map(|&v| v as u32).sum();
        if total != u16::MAX as u32 {
            return Err(BodyError::Invalid(
                "quantised skin weights do not sum to 65535".into(),
            ));
        }
        for (w, &v) in s.weights.iter_mut().zip(q) {
            *w = v as f32 / u16::MAX as f32;
        }
    }
    let part_labels = r.take(n, "part labels")?.to_vec();
    let mut coarse_masks = vec![0u16; n];
    for m in &mut coarse_masks {
        *m = r.u16("coarse masks")?;
    }
    let mut indices = vec![0u32; t * 3];
    for i in &mut indices {
        *i = r.u16("indices")? as u32;
    }
    BodyMesh::new(BodyMeshParts {
        rest_positions: positions,
        rest_normals: normals,
        uvs,
        indices,
        skin,
        part_labels,
        coarse_masks,
    })
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.pos)
    }
    fn take(&mut self, len: usize, what: &'static str) -> Result<&'a [u8], BodyError> {
        let end = self
            .pos
            .checked_add(len)
            .ok_or(BodyError::Truncated(what))?;
        let out = self
            .bytes
            .get(self.pos..end)
            .ok_or(BodyError::Truncated(what))?;
        self.pos = end;
        Ok(out)
    }
    fn array<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], BodyError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }
    fn u8(&mut self, what: &'static str) -> Result<u8, BodyError> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u16(&mut self, what: &'static str) -> Result<u16, BodyError> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }
    fn u32(&mut self, what: &'static str) -> Result<u32, BodyError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    fn f32(&mut self, what: &'static str) -> Result<f32, BodyError> {
        Ok(f32::from_le_bytes(self.array(what)?))
    }
    fn vec3(&mut self, what: &'static str) -> Result<Vec3, BodyError> {
        Ok(Vec3::new(self.f32(what)?, self.f32(what)?, self.f32(what)?))
    }
}

fn put_u16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_vec3(out: &mut Vec<u8>, v: Vec3) {
    for c in v.to_array() {
        out.extend_from_slice(&c.to_le_bytes());
    }
}

fn bbox(points: &[Vec3]) -> (Vec3, Vec3) {
    let mut min = Vec3::splat(f32::MAX);
    let mut max = Vec3::splat(f32::MIN);
    for p in points {
        min = min.min(*p);
        max = max.max(*p);
    }
    if points.is_empty() {
        (Vec3::ZERO, Vec3::ZERO)
    } else {
        (min, max)
    }
}

/// `[0, 1]` → `0..=65535`, rounded to nearest.
fn quantise_unit(x: f32) -> u16 {
    let q = libm::roundf(x.clamp(0.0, 1.0) * u16::MAX as f32);
    q as u16
}

fn dequantise_unit(q: u16) -> f32 {
    q as f32 / u16::MAX as f32
}

/// Weights (summing to 1) → u16 values summing exactly to 65535 (largest remainder).
fn quantise_weights(w: &[f32; MAX_INFLUENCES]) -> [u16; MAX_INFLUENCES] {
    let total = u16::MAX as u32;
    let scaled: [f64; MAX_INFLUENCES] =
        core::array::from_fn(|k| w[k].max(0.0) as f64 * total as f64);
    let mut q: [u32; MAX_INFLUENCES] = core::array::from_fn(|k| scaled[k].floor() as u32);
    let sum: u32 = q.iter().sum();
    let mut missing = total.saturating_sub(sum);
    // Hand the remaining units to the largest fractional parts (ties: lower slot first).
    let mut order: [usize; MAX_INFLUENCES] = core::array::from_fn(|k| k);
    order.sort_by(|&a, &b| {
        let fa = scaled[a] - scaled[a].floor();
        let fb = scaled[b] - scaled[b].floor();
        fb.total_cmp(&fa)
    });
    let mut i = 0;
    while missing > 0 {
        q[order[i % MAX_INFLUENCES]] += 1;
        missing -= 1;
        i += 1;
    }
    let mut out = [0u16; MAX_INFLUENCES];
    let mut sum = 0u32;
    for (o, v) in out.iter_mut().zip(q) {
        *o = v.min(total - sum) as u16;
        sum += *o as u32;
    }
    out
}

/// Octahedral encoding of a unit vector into two snorm16 values.
fn oct_encode(n: Vec3) -> [i16; 2] {
    let n = n.try_normalize().unwrap_or(Vec3::Y);
    let l1 = n.x.abs() + n.y.abs() + n.z.abs();
    let (mut x, mut y) = (n.x / l1, n.y / l1);
    if n.z < 0.0 {
        let (ox, oy) = (x, y);
        x = (1.0 - oy.abs()) * sign(ox);
        y = (1.0 - ox.abs()) * sign(oy);
    }
    let q = |v: f32| libm::roundf(v.clamp(-1.0, 1.0) * 32767.0) as i16;
    [q(x), q(y)]
}

fn oct_decode(o: [i16; 2]) -> Vec3 {
    let x = (o[0] as f32 / 32767.0).clamp(-1.0, 1.0);
    let y = (o[1] as f32 / 32767.0).clamp(-1.0, 1.0);
    let z = 1.0 - x.abs() - y.abs();
    let (mut vx, mut vy) = (x, y);
    if z < 0.0 {
        vx = (1.0 - y.abs()) * sign(x);
        vy = (1.0 - x.abs()) * sign(y);
    }
    Vec3::new(vx, vy, z).try_normalize().unwrap_or(Vec3::Y)
}

fn sign(v: f32) -> f32 {
    if v >= 0.0 { 1.0 } else { -1.0 }
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    crate::hash::fnv1a64(bytes.iter().copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_quantise_to_exact_total() {
        for w in [
            [1.0, 0.0, 0.0, 0.0],
            [0.3333, 0.3333, 0.3334, 0.0],
            [0.1, 0.2, 0.3, 0.4],
        ] {
            let q = quantise_weights(&w);
            assert_eq!(q.iter().map(|&v| v as u32).sum::<u32>(), 65535);
            for (a, b) in q.iter().zip(w) {
                assert!((*a as f32 / 65535.0 - b).abs() < 2e-5);
            }
        }
    }

    #[test]
    fn octahedral_normals_round_trip() {
        for n in [
            Vec3::X,
            -Vec3::Y,
            Vec3::new(0.3, -0.5, -0.8),
            Vec3::new(-0.7, 0.1, 0.2),
        ] {
            let n = n.normalize();
            let d = oct_decode(oct_encode(n));
            assert!(d.angle_between(n) < 1e-3, "{n} -> {d}");
        }
    }
}
