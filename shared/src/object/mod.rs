//! The object catalogue: categories, sizes, physics properties and meshes.

pub mod asset;
pub mod catalogue;
pub mod import;
pub mod model;

pub use asset::{AssetError, DecodedAsset, decode_asset, encode_asset};
pub use catalogue::{CATEGORIES, Category, Dataset, ObjectClass, by_id, index_of};
pub use import::{ImportError, ImportFormat, MAX_IMPORT_BYTES, import_mesh, import_object};
pub use model::{ObjectError, ObjectModel, SURFACE_SAMPLE_COUNT, SURFACE_SAMPLE_SEED};
