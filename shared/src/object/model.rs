//! A ready-to-use object: mesh, exact and grid SDFs and fixed surface samples, in the object frame
//! (Y up, centred on x and z, bottom on y = 0).

use std::sync::OnceLock;

use glam::Vec3;
use thiserror::Error;

use super::asset::{AssetError, decode_asset};
use super::catalogue::{CATEGORIES, ObjectClass, index_of};
use crate::geometry::{
    GeometryError, GridSdf, MeshSdf, PointProjection, RigidTransform, SurfaceSample, TriMesh,
    stratified_surface_samples,
};
use crate::rng::Rng;

/// How many surface samples every object carries.
pub const SURFACE_SAMPLE_COUNT: usize = 1024;
/// The seed of the surface sampler (fixed, so every object's samples never change).
pub const SURFACE_SAMPLE_SEED: u64 = 0x000B_1EC7_5A4D;

/// Why an object could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ObjectError {
    #[error(transparent)]
    Asset(#[from] AssetError),
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error("unknown object category {0:?}")]
    UnknownCategory(String),
    #[error("asset holds category {found:?}, expected {expected:?}")]
    WrongCategory { expected: String, found: String },
    #[error("mass {0} kg is not in (0, 1000]")]
    BadMass(f32),
}

/// An object ready for geometry queries, in its own frame (`point_in_object`).
#[derive(Debug, Clone)]
pub struct ObjectModel {
    /// The category id for built-ins, the user's name for custom objects.
    pub id: String,
    pub display_name: String,
    pub class: ObjectClass,
    /// Index into [`CATEGORIES`] for built-in objects, `None` for custom ones.
    pub category: Option<usize>,
    pub mass_kg: f32,
    pub friction: f32,
    /// The surface, object frame.
    pub mesh: TriMesh,
    /// Exact signed distance to `mesh` (negative inside): the reference, and the fallback
    /// outside `grid`.
    pub sdf: MeshSdf,
    /// The grid SDF of `mesh`, built on first use (see [`Self::grid`]).
    grid: OnceLock<GridSdf>,
    /// [`SURFACE_SAMPLE_COUNT`] stratified, area-weighted points with outward normals.
    pub surface_samples: Vec<SurfaceSample>,
}

impl ObjectModel {
    /// A built-in object from its asset bytes (`static/assets/objects/<id>.idob`); the
    /// category's class, mass and friction come from the catalogue.
    pub fn from_asset_bytes(bytes: &[u8]) -> Result<Self, ObjectError> {
        let decoded = decode_asset(bytes)?;
        let index = index_of(&decoded.id)
            .ok_or_else(|| ObjectError::UnknownCategory(decoded.id.clone()))?;
        let category = CATEGORIES
            .get(index)
            .ok_or_else(|| ObjectError::UnknownCategory(decoded.id.clone()))?;
        let mut model = Self::from_mesh(
            category.id,
            category.display_name,
            category.class,
            decoded.mesh,
            category.mass_kg,
            category.friction,
        )?;
        model.category = Some(index);
        Ok(model)
    }

    /// [`Self::from_asset_bytes`], also checking that the bytes hold `expected_id`.
    pub fn builtin(expected_id: &str, bytes: &[u8]) -> Result<Self, ObjectError> {
        let model = Self::from_asset_bytes(bytes)?;
        if model.id != expected_id {
            return Err(ObjectError::WrongCategory {
                expected: expected_id.to_string(),
                found: model.id,
            });
        }
        Ok(model)
    }

    /// An object from a mesh already in the object frame.
    pub fn from_mesh(
        id: &str,
        display_name: &str,
        class: ObjectClass,
        mesh: TriMesh,
        mass_kg: f32,
        friction: f32,
    ) -> Result<Self, ObjectError> {
        if mass_kg.is_nan() || mass_kg <= 0.0 || mass_kg > 1000.0 {
            return Err(ObjectError::BadMass(mass_kg));
        }
        let sdf = MeshSdf::new(&mesh)?;
        let mut rng = Rng::new(SURFACE_SAMPLE_SEED);
        let surface_samples = stratified_surface_samples(&mesh, SURFACE_SAMPLE_COUNT, &mut rng);
        Ok(Self {
            id: id.to_string(),
            display_name: display_name.to_string(),
            class,
            category: None,
            mass_kg,
            friction: friction.clamp(0.0, 2.0),
            mesh,
            sdf,
            grid: OnceLock::new(),
            surface_samples,
        })
    }

    /// The bounding-box size `[x, y, z]` in metres.
    pub fn size(&self) -> Vec3 {
        self.mesh.aabb().size()
    }

    /// The fast grid SDF of the mesh (object frame), built on the first call (about 0.1-0.4 s
    /// native, a few MB). It answers exactly like `sdf` (distance to the nearest of its candidate
    /// triangles, signed by pseudo-normals) within [`crate::geometry::GRID_PAD`] of the bounding
    /// box, about ten times faster; [`Self::project`] falls back to `sdf` farther out.
    pub fn grid(&self) -> &GridSdf {
        self.grid
            .get_or_init(|| GridSdf::new(&self.mesh, &self.sdf))
    }

    /// The closest surface point, outward normal and signed distance of `point_in_object`: from
    /// the grid where it covers the point, else from the exact SDF.
    pub fn project(&self, point_in_object: Vec3) -> PointProjection {
        match self.grid().sample(point_in_object) {
            Some(s) => PointProjection {
                point: s.closest,
                normal: s.gradient,
                distance: s.distance,
                is_inside: s.distance < 0.0,
            },
            None => self.sdf.project(point_in_object),
        }
    }

    /// The signed distance of `point_in_object` (metres, negative inside); see [`Self::project`].
    pub fn signed_distance(&self, point_in_object: Vec3) -> f32 {
        match self.grid().signed_distance(point_in_object) {
            Some(d) => d,
            None => self.sdf.signed_distance(point_in_object),
        }
    }

    /// The object at `world_from_object` lifted so that no mesh vertex is below the floor
    /// (y = 0); returns the lift (0 when none was needed).
    pub fn lift_out_of_floor(&self, world_from_object: &mut RigidTransform) -> f32 {
        let lowest = self
            .mesh
            .positions()
            .iter()
            .map(|p| world_from_object.transform_point(*p).y)
            .fold(f32::INFINITY, f32::min);
        if lowest.is_finite() && lowest < 0.0 {
            world_from_object.translation.y -= lowest;
            -lowest
        } else {
            0.0
        }
    }

    /// Surface sample points only (object frame).
    pub fn sample_points(&self) -> Vec<Vec3> {
        self.surface_samples.iter().map(|s| s.point).collect()
    }
}
