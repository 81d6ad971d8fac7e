//! The object's physical description: shape, mass and friction.

use glam::Vec3;
use interdreamer_core::object::{CATEGORIES, ObjectClass, ObjectModel};
use rapier3d::parry::transformation::vhacd::VHACDParameters;
use rapier3d::prelude::{MassProperties, SharedShape};

use super::SimError;

/// How the object's collision shape is made from its mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    /// The convex hull of the mesh vertices (exact for boxes and balls).
    Hull,
    /// A convex decomposition (V-HACD) of the mesh: a compound of hulls (chairs, tables).
    Decomposition,
}

impl ShapeKind {
    /// The default for an object class: hulls for the shapes that are nearly convex (boxes,
    /// balls, hand-held and worn things), a decomposition for furniture one sits on or pushes.
    pub fn for_class(class: ObjectClass) -> Self {
        match class {
            ObjectClass::Sittable | ObjectClass::Pushable => ShapeKind::Decomposition,
            _ => ShapeKind::Hull,
        }
    }
}

/// The object as the simulator sees it. Shape in the object frame (the mesh frame of
/// [`ObjectModel::mesh`]: upright, resting on y = 0).
#[derive(Clone)]
pub struct ObjectPhysics {
    /// Catalogue id.
    pub id: String,
    /// Collision shape in the object frame.
    pub shape: SharedShape,
    /// How [`Self::shape`] was built.
    pub kind: ShapeKind,
    /// Mass, kilograms.
    pub mass_kg: f32,
    /// Coulomb friction coefficient.
    pub friction: f32,
    /// Centre of mass in the object frame when it is not the shape's centroid: the categories
    /// with a [`interdreamer_core::object::Category::com_height`] (the backpack, the suitcase,
    /// the floor lamp).
    pub ballast_com_in_object: Option<Vec3>,
}

/// The height of `model`'s centre of mass as a fraction of its height, from its category
/// ([`interdreamer_core::object::Category::com_height`]); `None` for uniform density and for
/// objects outside the catalogue.
fn ballast_height(model: &ObjectModel) -> Option<f32> {
    model
        .category
        .and_then(|i| CATEGORIES.get(i))
        .and_then(|c| c.com_height)
}

impl ObjectPhysics {
    /// Builds the shape of `model` with [`ShapeKind::for_class`].
    pub fn new(model: &ObjectModel) -> Result<Self, SimError> {
        Self::with_kind(model, ShapeKind::for_class(model.class))
    }

    /// Builds the shape of `model` as `kind`. A decomposition that yields nothing falls back to
    /// the hull.
    pub fn with_kind(model: &ObjectModel, kind: ShapeKind) -> Result<Self, SimError> {
        let points: Vec<Vec3> = model.mesh.positions().to_vec();
        let hull = || {
            SharedShape::convex_hull(&points)
                .ok_or_else(|| SimError::Object(format!("{}: no convex hull", model.id)))
        };
        let (shape, kind) = match kind {
            ShapeKind::Hull => (hull()?, ShapeKind::Hull),
            ShapeKind::Decomposition => {
                let params = VHACDParameters {
                    resolution: 32,
                    concavity: 0.02,
                    max_convex_hulls: 16,
                    ..VHACDParameters::default()
                };
                let shape = SharedShape::convex_decomposition_with_params(
                    &points,
                    model.mesh.triangles(),
                    &params,
                );
                let parts = shape.as_compound().map_or(0, |c| c.shapes().len());
                if parts == 0 {
                    (hull()?, ShapeKind::Hull)
                } else {
                    (shape, ShapeKind::Decomposition)
                }
            }
        };
        if !(model.mass_kg.is_finite() && model.mass_kg > 0.0) {
            return Err(SimError::Object(format!(
                "{}: mass {} kg is not positive",
                model.id, model.mass_kg
            )));
        }
        let ballast_com_in_object = ballast_height(model).map(|fraction| {
            let aabb = model.mesh.aabb();
            let mut com = shape.mass_properties(1.0).local_com;
            com.y = com.y.min(aabb.min.y + fraction * (aabb.max.y - aabb.min.y));
            com
        });
        Ok(Self {
            id: model.id.clone(),
            shape,
            kind,
            mass_kg: model.mass_kg,
            friction: model.friction.max(0.0),
            ballast_com_in_object,
        })
    }

    /// The ballasted rigid body's mass properties: [`Self::mass_kg`] at
    /// [`Self::ballast_com_in_object`], with the shape's inertia at uniform density scaled to the
    /// mass; `None` for an object without ballast (its mass is spread over its shape).
    pub fn ballast_mass_properties(&self) -> Option<MassProperties> {
        let com = self.ballast_com_in_object?;
        let unit = self.shape.mass_properties(1.0);
        let scale = if unit.mass() > 0.0 {
            self.mass_kg / unit.mass()
        } else {
            0.0
        };
        Some(MassProperties::with_principal_inertia_frame(
            com,
            self.mass_kg,
            unit.principal_inertia() * scale,
            unit.principal_inertia_local_frame,
        ))
    }
}
