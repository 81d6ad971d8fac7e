//! The compact binary format of a processed object mesh (`static/assets/objects/<id>.idob`).
//!
//! Version 1, all numbers little-endian:
//!
//! | bytes | field |
//! | --- | --- |
//! | 4 | magic `IDOB` |
//! | 2 | version (u16, = 1) |
//! | 2 | flags (u16, = 0) |
//! | 1 + n | id length (u8, 1..=64) and the category id (ASCII) |
//! | 24 | quantisation box: min x, y, z and max x, y, z (f32, metres, object frame) |
//! | 8 | vertex count V (u32, 3..=65,536) and triangle count T (u32, 1..=[`MAX_ASSET_TRIANGLES`]) |
//! | 6V | positions: three u16 per vertex, `p = min + q / 65535 * (max - min)` |
//! | 6T | triangles: three u16 vertex indices, counter-clockwise from outside |
//! | 4 | FNV-1a 32-bit hash of every preceding byte |
//!
//! The object frame is Y up, centred on x and z, with its bottom on y = 0.

use glam::Vec3;
use thiserror::Error;

use crate::geometry::{GeometryError, TriMesh};

/// The file magic.
pub const ASSET_MAGIC: [u8; 4] = *b"IDOB";
/// The format version written and read.
pub const ASSET_VERSION: u16 = 1;
/// The most triangles an asset may hold.
pub const MAX_ASSET_TRIANGLES: usize = 65_536;
/// The most vertices an asset may hold (u16 indices).
pub const MAX_ASSET_VERTICES: usize = 65_536;

/// Why asset bytes were refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AssetError {
    #[error("not an object asset (bad magic)")]
    BadMagic,
    #[error("object asset version {0} is not supported (expected {ASSET_VERSION})")]
    UnsupportedVersion(u16),
    #[error("object asset is truncated: needed {needed} bytes, have {have}")]
    Truncated { needed: usize, have: usize },
    #[error("object asset has {0} trailing bytes")]
    TrailingBytes(usize),
    #[error("object asset checksum mismatch")]
    BadChecksum,
    #[error("object asset id is empty, too long or not ASCII")]
    BadId,
    #[error("object asset counts are out of range: {vertices} vertices, {triangles} triangles")]
    BadCounts { vertices: usize, triangles: usize },
    #[error("object asset quantisation box is invalid")]
    BadBounds,
    #[error("object asset mesh is invalid: {0}")]
    Mesh(#[from] GeometryError),
}

/// A decoded asset: the category id and the mesh in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedAsset {
    pub id: String,
    pub mesh: TriMesh,
}

/// FNV-1a, 32 bits.
fn fnv1a(bytes: &[u8]) -> u32 {
    let mut h: u32 = 0x811C_9DC5;
    for &b in bytes {
        h ^= u32::from(b);
        h = h.wrapping_mul(0x0100_0193);
    }
    h
}

/// Encodes a mesh as asset bytes (deterministic: same mesh, same bytes). Positions are
/// quantised to 16 bits over the mesh's bounding box.
pub fn encode_asset(id: &str, mesh: &TriMesh) -> Result<Vec<u8>, AssetError> {
    if id.is_empty() || id.len() > 64 || !id.is_ascii() {
        return Err(AssetError::BadId);
    }
    let v = mesh.positions().len();
    let t = mesh.triangles().len();
    if !(3..=MAX_ASSET_VERTICES).contains(&v) || t > MAX_ASSET_TRIANGLES {
        return Err(AssetError::BadCounts {
            vertices: v,
            triangles: t,
        });
    }
    let bb = mesh.aabb();
    let extent = bb.size().max(Vec3::splat(1e-6));
    let mut out = Vec::with_capacity(48 + id.len() + 6 * (v + t));
    out.extend_from_slice(&ASSET_MAGIC);
    out.extend_from_slice(&ASSET_VERSION.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.push(id.len() as u8);
    out.extend_from_slice(id.as_bytes());
    for f in bb
        .min
        .to_array()
        .into_iter()
        .chain((bb.min + extent).to_array())
    {
        out.extend_from_slice(&f.to_le_bytes());
    }
    out.extend_from_slice(&(v as u32).to_le_bytes());
    out.extend_from_slice(&(t as u32).to_le_bytes());
    for p in mesh.positions() {
        let q = ((*p - bb.min) / extent * 65535.0)
            .round()
            .clamp(Vec3::ZERO, Vec3::splat(65535.0));
        for c in q.to_array() {
            out.extend_from_slice(&(c as u16).to_le_bytes());
        }
    }
    for tri in mesh.triangles() {
        for &i in tri {
            out.extend_from_slice(&(i as u16).to_le_bytes());
        }
    }
    let h = fnv1a(&out);
    out.extend_from_slice(&h.to_le_bytes());
    Ok(out)
}

/// A bounds-checked little-endian reader.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], AssetError> {
        let end = self.pos.checked_add(n).ok_or(AssetError::Truncated {
            needed: usize::MAX,
            have: self.bytes.len(),
        })?;
        let s = self.bytes.get(self.pos..end).ok_or(AssetError::Truncated {
            needed: end,
            have: self.bytes.len(),
        })?;
        self.pos = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, AssetError> {
        Ok(self.take(1)?.first().copied().unwrap_or(0))
    }
    fn u16(&mut self) -> Result<u16, AssetError> {
        let s = self.take(2)?;
        Ok(u16::from_le_bytes([s[0], s[1]]))
    }
    fn u32(&mut self) -> Result<u32, AssetError> {
        let s = self.take(4)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn f32(&mut self) -> Result<f32, AssetError> {
        Ok(f32::from_bits(self.u32()?))
    }
}

/// Decodes asset bytes. Any truncation, corruption or out-of-range value is an error.
pub fn decode_asset(bytes: &[u8]) -> Result<DecodedAsset, AssetError> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(4)? != ASSET_MAGIC {
        return Err(AssetError::BadMagic);
    }
    let version = r.u16()?;
    if version != ASSET_VERSION {
        return Err(AssetError::UnsupportedVersion(version));
    }
    let _flags = r.u16()?;
    let id_len = r.u8()? as usize;
    let id_bytes = r.take(id_len)?;
    if id_len == 0 || id_len > 64 || !id_bytes.is_ascii() {
        return Err(AssetError::BadId);
    }
    let id = String::from_utf8_lossy(id_bytes).into_owned();
    let min = Vec3::new(r.f32()?, r.f32()?, r.f32()?);
    let max = Vec3::new(r.f32()?, r.f32()?, r.f32()?);
    if !min.is_finite() || !max.is_finite() || (max - min).min_element() <= 0.0 {
        return Err(AssetError::BadBounds);
    }
    let v = r.u32()? as usize;
    let t = r.u32()? as usize;
    if !(3..=MAX_ASSET_VERTICES).contains(&v) || !(1..=MAX_ASSET_TRIANGLES).contains(&t) {
        return Err(AssetError::BadCounts {
            vertices: v,
            triangles: t,
        });
    }
    let body_len = 6 * v + 6 * t + 4;
    let have = bytes.len().saturating_sub(r.pos);
    if have < body_len {
        return Err(AssetError::Truncated {
            needed: r.pos + body_len,
            have: bytes.len(),
        });
    }
    if have > body_len {
        return Err(AssetError::TrailingBytes(have - body_len));
    }
    let checked_len = bytes.len() - 4;
    let stored = bytes
        .get(checked_len..)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
        .unwrap_or(0);
    if fnv1a(bytes.get(..checked_len).unwrap_or(&[])) != stored {
        return Err(AssetError::BadChecksum);
    }
    let scale = (max - min) / 65535.0;
    let mut positions = Vec::with_capacity(v);
    for _ in 0..v {
        let q = Vec3::new(
            f32::from(r.u16()?),
            f32::from(r.u16()?),
            f32::from(r.u16()?),
        );
        positions.push(min + q * scale);
    }
    let mut triangles = Vec::with_capacity(t);
    for _ in 0..t {
        triangles.push([
            u32::from(r.u16()?),
            u32::from(r.u16()?),
            u32::from(r.u16()?),
        ]);
    }
    let mesh = TriMesh::new(positions, triangles)?;
    Ok(DecodedAsset { id, mesh })
}
