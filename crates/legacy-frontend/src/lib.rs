//! Frontend emulation: code written for the old API — a [`SceneDelegate`] answering pull
//! queries, prims inserted into a render index, edits announced with dirty bits — appears,
//! unchanged, as a scene index of lazy data sources.
//!
//! ```
//! use hydra_core::sync::Arc;
//! use glam::{DMat4, DVec3};
//! use hydra_core::legacy::{DirtyBitsTranslator, RprimDirtyBits, SceneDelegate};
//! use hydra_core::path::Path;
//! use hydra_core::scene_index::SceneIndex;
//! use hydra_core::schema::XformSchema;
//! use hydra_core::tokens::tokens;
//! use hydra_legacy_frontend::FrontRenderIndex;
//!
//! /// An old-style delegate: it answers `transform` and nothing else.
//! struct Moving;
//! impl SceneDelegate for Moving {
//!     fn transform(&self, _id: &Path) -> DMat4 {
//!         DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0))
//!     }
//! }
//!
//! let index = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
//! let cube = Path::parse("/World/Cube")?;
//! index.insert_rprim(tokens().mesh, Arc::new(Moving), cube.clone())?;
//! index.mark_rprim_dirty(&cube, RprimDirtyBits::TRANSFORM)?;
//!
//! // The same prim, read the new way: a lazy data source that calls `transform` when read.
//! let scene = index.scene_index();
//! let data = scene.prim(&cube).data.unwrap();
//! let matrix = XformSchema::from_prim(&data).unwrap().matrix().unwrap().value(0.0)?;
//! assert_eq!(matrix.w_axis.truncate(), DVec3::new(1.0, 2.0, 3.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Incremental porting
//!
//! A delegate can port one field at a time. Insert the prim with
//! [`FrontRenderIndex::insert_rprim_with_data`] and a native container of what is already ported: it
//! is laid over the legacy data source, so it wins where it has data and everything else still
//! comes from the `SceneDelegate` methods. Ported data is dirtied the new way (its own locator,
//! through [`FrontRenderIndex::legacy_scene_index`]), the rest with dirty bits, side by side:
//!
//! ```
//! use hydra_core::sync::Arc;
//! use glam::{DMat4, DVec3};
//! use hydra_core::data_source::retained::RetainedContainer;
//! use hydra_core::legacy::{DirtyBitsTranslator, SceneDelegate};
//! use hydra_core::path::Path;
//! use hydra_core::scene_index::SceneIndex;
//! use hydra_core::schema::{VisibilitySchema, XformSchema};
//! use hydra_core::tokens::tokens;
//! use hydra_legacy_frontend::FrontRenderIndex;
//!
//! struct Old;
//! impl SceneDelegate for Old {
//!     fn transform(&self, _id: &Path) -> DMat4 { panic!("xform is ported: never asked") }
//!     fn visible(&self, _id: &Path) -> bool { false }
//! }
//!
//! let ported_xform = XformSchema::builder().matrix(DMat4::from_scale(DVec3::splat(2.0))).reset_xform_stack(true).build();
//! let native = RetainedContainer::handle([(tokens().xform, ported_xform.into())]);
//! let index = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
//! let id = Path::parse("/Ported")?;
//! index.insert_rprim_with_data(tokens().mesh, Arc::new(Old), id.clone(), native)?;
//!
//! let data = index.scene_index().prim(&id).data.unwrap();
//! let matrix = XformSchema::from_prim(&data).unwrap().matrix().unwrap().value(0.0)?;
//! assert_eq!(matrix.x_axis.x, 2.0, "the native container wins");
//! let visible = VisibilitySchema::from_prim(&data).unwrap().visibility().unwrap().value(0.0)?;
//! assert!(!visible, "the rest still comes from the delegate");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! | module | what |
//! |---|---|
//! | [`render_index`] | the front `FrontRenderIndex`: insert / remove / mark dirty, batching, typed errors |
//! | [`legacy_prim_scene_index`] | the scene index of legacy prims (sparse removal, cache invalidation, native overlays) |
//! | [`data_source`] | the lazy data sources that call the delegate, per prim type |
//!
//! This crate deliberately does not sync anything or know render delegates: that is the
//! backend's job.
//!
//! [`SceneDelegate`]: hydra_core::legacy::SceneDelegate

pub mod data_source;
pub mod legacy_prim_scene_index;
pub mod render_index;

pub use legacy_prim_scene_index::{LegacyPrim, LegacyPrimSceneIndex};
pub use render_index::{FrontRenderIndex, RenderIndexError};

#[cfg(test)]
mod tests;

const _: () = {
    const fn send_sync<T: Send + Sync + ?Sized>() {}
    send_sync::<FrontRenderIndex>();
    send_sync::<RenderIndexError>();
    send_sync::<LegacyPrimSceneIndex>();
    send_sync::<data_source::LegacyPrimDataSource>();
};
