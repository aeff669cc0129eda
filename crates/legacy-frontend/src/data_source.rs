//! The data sources the frontend hands out for legacy prims.

pub mod legacy_prim;
mod mesh;
mod sampled;
mod view;

pub use legacy_prim::{LegacyPrimDataSource, camera_param_names, light_param_names};
