//! The data sources the frontend hands out for legacy prims.

mod leaf;
pub mod legacy_prim;
mod sampled;

pub use legacy_prim::LegacyPrimDataSource;
