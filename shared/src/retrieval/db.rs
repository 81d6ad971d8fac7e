//! The contact-map database (`interdreamer-contact-maps`, binary, version 1).
//!
//! A record is what touched the object in one frame of one training sequence, the frame at which
//! the contact of that sequence was first established: up to [`MAX_PAIRS`] (human vertex, object
//! vertex) pairs. Records are grouped by object category and keyed by the coarse body parts that
//! touch (a [`BodyPart`] bitmask), so a lookup is (category, parts).
//!
//! A pair names a contact-mesh vertex of the body, an object surface sample
//! (`ObjectModel::surface_samples`, which are fixed per mesh) and that sample's position,
//! quantised to 8 bits per axis in the category's bounding box. The position lets a record be
//! moved onto another object of the same class ([`ContactMapDb::candidates`]); the sample id makes
//! it exact on its own category.
//!
//! Layout, little-endian:
//!
//! | field | type |
//! |---|---|
//! | magic | `b"IDCM"` |
//! | version | u16 (1) |
//! | reserved | u16 (0) |
//! | body contact-mesh vertex count | u32 |
//! | category count | u16 |
//! | per category: id length, id (UTF-8) | u8, bytes |
//! | class ([`CLASS_CODES`] index) | u8 |
//! | bounding box min, size (object frame, metres) | 6 × f32 |
//! | record count | u16 |
//! | per record: parts, source sequence, frame, pair count | u16, u32, u16, u16 |
//! | per pair: human vertex, object sample, position | u16, u16, 3 × u8 |
//! | FNV-1a 64 of every byte before it | u64 |

use glam::Vec3;

use crate::body::BodyPart;
use crate::object::{ObjectClass, ObjectModel};

/// The first four bytes.
pub const MAGIC: &[u8; 4] = b"IDCM";
/// The format version this build reads and writes.
pub const VERSION: u16 = 1;
/// Most pairs kept per record.
pub const MAX_PAIRS: usize = 32;
/// Classes in the order of their one-byte codes.
pub const CLASS_CODES: [ObjectClass; 6] = [
    ObjectClass::HandHeld,
    ObjectClass::TwoHanded,
    ObjectClass::Sittable,
    ObjectClass::Kickable,
    ObjectClass::Pushable,
    ObjectClass::Wearable,
];

/// Errors of the contact-map database.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DbError {
    /// The bytes are not a contact-map database of this version.
    #[error("contact maps: {0}")]
    Corrupt(String),
    /// A value does not fit the format.
    #[error("contact maps: cannot encode {0}")]
    Encode(String),
}

/// One (human vertex, object vertex) pair of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContactPair {
    /// Contact-mesh vertex of the body.
    pub human_vertex: u16,
    /// Surface sample of the category's object.
    pub object_sample: u16,
    /// The sample's position in the category's bounding box, 0..=255 per axis.
    pub position: [u8; 3],
}

/// What touched the object in one frame of one sequence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ContactMap {
    /// The coarse body parts that touch ([`BodyPart::bit`] mask).
    pub parts: u16,
    /// The source sequence (its number in the dataset).
    pub source: u32,
    /// The frame of the source sequence.
    pub frame: u16,
    pub pairs: Vec<ContactPair>,
}

/// The records of one category.
#[derive(Debug, Clone, PartialEq)]
pub struct CategoryMaps {
    /// The category id (`boxsmall`, ...).
    pub category: String,
    pub class: ObjectClass,
    /// The object's bounding box in its own frame: minimum corner and size, metres.
    pub aabb_min: Vec3,
    pub aabb_size: Vec3,
    pub records: Vec<ContactMap>,
}

impl CategoryMaps {
    /// The position of a quantised point, in this category's object frame.
    pub fn dequantise(&self, position: [u8; 3]) -> Vec3 {
        let u = Vec3::new(
            f32::from(position[0]),
            f32::from(position[1]),
            f32::from(position[2]),
        ) / 255.0;
        self.aabb_min + u * self.aabb_size
    }

    /// `point_in_object` quantised in this category's bounding box (clamped to it).
    pub fn quantise(&self, point_in_object: Vec3) -> [u8; 3] {
        let size = self.aabb_size.max(Vec3::splat(1e-6));
        let u = ((point_in_object - self.aabb_min) / size).clamp(Vec3::ZERO, Vec3::ONE) * 255.0;
        // In 0..=255 after the clamp, so the casts are exact.
        [u.x.round() as u8, u.y.round() as u8, u.z.round() as u8]
    }
}

/// A candidate map for one object: pairs of (contact-mesh vertex, point on the object's surface
/// in its frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Where it came from: `category/source sequence/frame`.
    pub source: String,
    /// Whether it was moved from another category of the same class.
    pub transferred: bool,
    pub parts: u16,
    pub pairs: Vec<(u32, Vec3)>,
}

/// The whole database.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactMapDb {
    /// The contact-mesh vertex count of the body it was built on.
    pub body_vertices: u32,
    pub categories: Vec<CategoryMaps>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    crate::hash::fnv1a64(bytes.iter().copied())
}

/// The coarse parts in a mask, in [`BodyPart::ALL`] order.
pub fn parts_of(mask: u16) -> Vec<BodyPart> {
    BodyPart::ALL
        .into_iter()
        .filter(|p| mask & p.bit() != 0)
        .collect()
}

/// The mask of `parts`.
pub fn mask_of(parts: &[BodyPart]) -> u16 {
    parts.iter().fold(0, |m, p| m | p.bit())
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], DbError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| DbError::Corrupt(format!("truncated at {what} (byte {})", self.at)))?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }
    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], DbError> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N, what)?);
        Ok(out)
    }
    fn u8(&mut self, what: &str) -> Result<u8, DbError> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u16(&mut self, what: &str) -> Result<u16, DbError> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }
    fn u32(&mut self, what: &str) -> Result<u32, DbError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    fn vec3(&mut self, what: &str) -> Result<Vec3, DbError> {
        let mut v = [0f32; 3];
        for x in &mut v {
            *x = f32::from_le_bytes(self.array(what)?);
            if !x.is_finite() {
                return Err(DbError::Corrupt(format!("non-finite {what}")));
            }
        }
        Ok(Vec3::from_array(v))
    }
}

impl ContactMapDb {
    /// Decodes a database, checking its magic, version, checksum and every count.
    pub fn decode(bytes: &[u8]) -> Result<Self, DbError> {
        if bytes.len() < 4 + 2 + 2 + 4 + 2 + 8 {
            return Err(DbError::Corrupt(format!(
                "{} bytes is too short",
                bytes.len()
            )));
        }
        if &bytes[..4] != MAGIC {
            return Err(DbError::Corrupt(
                "not a contact-map database (bad magic)".into(),
            ));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let mut sum = [0u8; 8];
        sum.copy_from_slice(tail);
        if u64::from_le_bytes(sum) != fnv1a(body) {
            return Err(DbError::Corrupt("checksum mismatch".into()));
        }
        let mut r = Reader { bytes: body, at: 4 };
        let version = r.u16("version")?;
        if version != VERSION {
            return Err(DbError::Corrupt(format!(
                "version {version}; this build reads version {VERSION}"
            )));
        }
        let _reserved = r.u16("reserved")?;
        let body_vertices = r.u32("body vertex count")?;
        let category_count = r.u16("category count")?;
        let mut categories = Vec::new();
        for _ in 0..category_count {
            let len = usize::from(r.u8("id length")?);
            let id = std::str::from_utf8(r.take(len, "category id")?)
                .map_err(|_| DbError::Corrupt("category id is not UTF-8".into()))?
                .to_string();
            let code = usize::from(r.u8("class")?);
            let class = *CLASS_CODES
                .get(code)
                .ok_or_else(|| DbError::Corrupt(format!("{id}: unknown class code {code}")))?;
            let aabb_min = r.vec3("bounding box")?;
            let aabb_size = r.vec3("bounding box")?;
            let record_count = r.u16("record count")?;
            let mut records = Vec::new();
            for _ in 0..record_count {
                let parts = r.u16("parts")?;
                let source = r.u32("source")?;
                let frame = r.u16("frame")?;
                let pair_count = usize::from(r.u16("pair count")?);
                if pair_count > MAX_PAIRS {
                    return Err(DbError::Corrupt(format!(
                        "{id}: record with {pair_count} pairs (at most {MAX_PAIRS})"
                    )));
                }
                let mut pairs = Vec::with_capacity(pair_count);
                for _ in 0..pair_count {
                    let human_vertex = r.u16("human vertex")?;
                    if u32::from(human_vertex) >= body_vertices {
                        return Err(DbError::Corrupt(format!(
                            "{id}: human vertex {human_vertex} of a {body_vertices}-vertex body"
                        )));
                    }
                    pairs.push(ContactPair {
                        human_vertex,
                        object_sample: r.u16("object sample")?,
                        position: r.array("position")?,
                    });
                }
                records.push(ContactMap {
                    parts,
                    source,
                    frame,
                    pairs,
                });
            }
            categories.push(CategoryMaps {
                category: id,
                class,
                aabb_min,
                aabb_size,
                records,
            });
        }
        if r.at != body.len() {
            return Err(DbError::Corrupt(format!(
                "{} trailing bytes",
                body.len() - r.at
            )));
        }
        Ok(ContactMapDb {
            body_vertices,
            categories,
        })
    }

    /// Encodes the database (the inverse of [`Self::decode`]).
    pub fn encode(&self) -> Result<Vec<u8>, DbError> {
        fn count<T: TryFrom<usize>>(n: usize, what: &str) -> Result<T, DbError> {
            T::try_from(n).map_err(|_| DbError::Encode(format!("{n} {what}")))
        }
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out.extend_from_slice(&self.body_vertices.to_le_bytes());
        out.extend_from_slice(&count::<u16>(self.categories.len(), "categories")?.to_le_bytes());
        for c in &self.categories {
            out.push(count::<u8>(c.category.len(), "bytes of category id")?);
            out.extend_from_slice(c.category.as_bytes());
            let code = CLASS_CODES
                .iter()
                .position(|k| *k == c.class)
                .ok_or_else(|| DbError::Encode(format!("class {:?}", c.class)))?;
            out.push(count::<u8>(code, "class code")?);
            for v in [c.aabb_min, c.aabb_size] {
                for x in v.to_array() {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
            out.extend_from_slice(&count::<u16>(c.records.len(), "records")?.to_le_bytes());
            for m in &c.records {
                if m.pairs.len() > MAX_PAIRS {
                    return Err(DbError::Encode(format!(
                        "a record of {} pairs",
                        m.pairs.len()
                    )));
                }
                out.extend_from_slice(&m.parts.to_le_bytes());
                out.extend_from_slice(&m.source.to_le_bytes());
                out.extend_from_slice(&m.frame.to_le_bytes());
                out.extend_from_slice(&count::<u16>(m.pairs.len(), "pairs")?.to_le_bytes());
                for p in &m.pairs {
                    out.extend_from_slice(&p.human_vertex.to_le_bytes());
                    out.extend_from_slice(&p.object_sample.to_le_bytes());
                    out.extend_from_slice(&p.position);
                }
            }
        }
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        Ok(out)
    }

    /// A short identifier of the content (hex FNV-1a of its encoding), for sequences' provenance.
    pub fn fingerprint(&self) -> Result<String, DbError> {
        let bytes = self.encode()?;
        Ok(format!("{:016x}", fnv1a(&bytes)))
    }

    /// The maps of `category`, if it has any records.
    pub fn category(&self, category: &str) -> Option<&CategoryMaps> {
        self.categories
            .iter()
            .find(|c| c.category == category && !c.records.is_empty())
    }

    /// What a client needs for an object of `category` (or, with `None`, a custom object) of
    /// `class`: that category's records when it has any, otherwise those of every category of
    /// the class. This is what `GET /api/retrieval/{category}` serves.
    pub fn subset_for(&self, category: Option<&str>, class: ObjectClass) -> ContactMapDb {
        let own = category.and_then(|c| self.category(c));
        let categories = match own {
            Some(c) => vec![c.clone()],
            None => self
                .categories
                .iter()
                .filter(|c| c.class == class && !c.records.is_empty())
                .cloned()
                .collect(),
        };
        ContactMapDb {
            body_vertices: self.body_vertices,
            categories,
        }
    }

    /// Total records.
    pub fn record_count(&self) -> usize {
        self.categories.iter().map(|c| c.records.len()).sum()
    }

    /// The candidate maps for `object` touched by the parts in `parts` (a mask):
    /// - its own category's records when it has any; otherwise the records of every category of
    ///   its class, each pair moved onto `object` by scaling its position from the source's
    ///   bounding box to the object's and taking the nearest point of the object's surface;
    /// - among those, the records whose parts are exactly `parts`, else those that share a part,
    ///   else all of them;
    /// - of each record, the pairs on the parts asked for (all of them when none is).
    ///
    /// Records whose vertices are not on a body of `body_masks.len()` vertices, or whose samples
    /// are not on `object`, are an error: the database was built for another body or mesh.
    pub fn candidates(
        &self,
        object: &ObjectModel,
        parts: u16,
        body_masks: &[u16],
    ) -> Result<Vec<Candidate>, DbError> {
        if usize::try_from(self.body_vertices).ok() != Some(body_masks.len()) {
            return Err(DbError::Corrupt(format!(
                "built for a body of {} contact vertices, this body has {}",
                self.body_vertices,
                body_masks.len()
            )));
        }
        let own = object
            .category
            .and(self.category(&object.id))
            .into_iter()
            .collect::<Vec<_>>();
        let (sources, transferred) = if own.is_empty() {
            (
                self.categories
                    .iter()
                    .filter(|c| c.class == object.class && !c.records.is_empty())
                    .collect::<Vec<_>>(),
                true,
            )
        } else {
            (own, false)
        };
        let records: Vec<(&CategoryMaps, &ContactMap)> = sources
            .iter()
            .flat_map(|c| c.records.iter().map(move |m| (*c, m)))
            .collect();
        let exact: Vec<_> = records.iter().filter(|(_, m)| m.parts == parts).collect();
        let shared: Vec<_> = records
            .iter()
            .filter(|(_, m)| m.parts & parts != 0)
            .collect();
        let chosen = if !exact.is_empty() {
            exact
        } else if !shared.is_empty() {
            shared
        } else {
            records.iter().collect()
        };
        let bb = object.mesh.aabb();
        let mut out = Vec::with_capacity(chosen.len());
        for (c, m) in chosen {
            let on_parts: Vec<&ContactPair> = m
                .pairs
                .iter()
                .filter(|p| {
                    parts == 0
                        || body_masks
                            .get(usize::from(p.human_vertex))
                            .is_some_and(|mask| mask & parts != 0)
                })
                .collect();
            let use_pairs: Vec<&ContactPair> = if on_parts.len() >= 3 {
                on_parts
            } else {
                m.pairs.iter().collect()
            };
            let mut pairs = Vec::with_capacity(use_pairs.len());
            for p in use_pairs {
                let point = if transferred {
                    let u = (c.dequantise(p.position) - c.aabb_min)
                        / c.aabb_size.max(Vec3::splat(1e-6));
                    object.project(bb.min + u * bb.size()).point
                } else {
                    object
                        .surface_samples
                        .get(usize::from(p.object_sample))
                        .ok_or_else(|| {
                            DbError::Corrupt(format!(
                                "{}: sample {} of a {}-sample object",
                                c.category,
                                p.object_sample,
                                object.surface_samples.len()
                            ))
                        })?
                        .point
                };
                pairs.push((u32::from(p.human_vertex), point));
            }
            out.push(Candidate {
                source: format!("{}/{}/{}", c.category, m.source, m.frame),
                transferred,
                parts: m.parts,
                pairs,
            });
        }
        Ok(out)
    }
}
