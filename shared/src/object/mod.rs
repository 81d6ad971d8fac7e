//! The object catalogue: categories, sizes, physics properties and meshes.

pub mod catalogue;

pub use catalogue::{CATEGORIES, Category, Dataset, ObjectClass, by_id, index_of};
