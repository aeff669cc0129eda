//! The data sources the frontend hands out for legacy prims.
//!
//! | module | what |
//! |---|---|
//! | `prim` | the legacy prim: id, type, class, delegate, the primvar-descriptor cache, the handle its data sources hold |
//! | `descriptors` | primvar descriptor sets shared between prims (interned) |
//! | [`legacy_prim`] | what each prim type lists and what each name calls (the container) |
//! | `listing` | the names a prim lists, decided from its class and type at insertion |
//! | `view` | `xform`, `visibility`, `purpose`, `materialBindings`, `primvars`: views of the prim |
//! | `mesh` | the `mesh` container and its topology fields |
//! | `params` | camera and light parameters |
//! | `sampled` | sampled data sources that call the delegate on read |

mod descriptors;
pub mod legacy_prim;
mod listing;
mod mesh;
mod params;
mod prim;
mod sampled;
mod view;

pub use params::{camera_param_names, light_param_names};
pub use prim::LegacyPrimDataSource;
