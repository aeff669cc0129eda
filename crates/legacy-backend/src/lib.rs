//! Backend emulation: any scene index, native or emulated, drives old-style render delegates
//! through a [`SceneDelegate`](hydra_core::legacy::SceneDelegate).
//!
//! ```
//! use hydra_core::sync::Arc;
//! use hydra_core::legacy::DirtyBitsTranslator;
//! use hydra_core::path::Path;
//! use hydra_core::scene_index::{PrimEntry, RetainedSceneIndex};
//! use hydra_core::tokens::tokens;
//! use hydra_legacy_backend::{ReferenceRenderDelegate, BackRenderIndex};
//!
//! let scene = RetainedSceneIndex::new();
//! let delegate = ReferenceRenderDelegate::new();
//! let index = BackRenderIndex::new(scene.clone(), Arc::new(delegate.clone()), Arc::new(DirtyBitsTranslator::new()));
//! scene.add_prims(vec![PrimEntry::new(Path::parse("/Cube")?, tokens().mesh, None)]);
//! let stats = index.sync_all();
//! assert_eq!(stats.rprims, 1);
//! assert!(delegate.snapshot().geometry.contains_key(&Path::parse("/Cube")?));
//! # Ok::<(), hydra_core::path::PathError>(())
//! ```
//!
//! | module | what |
//! |---|---|
//! | [`adapter`] | `SceneIndexAdapterSceneDelegate`: the `SceneDelegate` API over schemas |
//! | [`render_index`] | the back `BackRenderIndex`: notices → prims and dirty bits; parallel `sync_all` |
//! | [`render_delegate`] | the `RenderDelegate`, `Rprim`, `Sprim`, `Bprim` traits |
//! | [`reference`](mod@reference) | a reference render delegate that keeps what it is given and logs syncs |
//! | [`raster`] | a rasterizer over what the reference render delegate holds |
//! | `testing` | render delegates for tests (feature `test-util`): a no-op and a recording one |

pub mod adapter;
pub mod raster;
pub mod reference;
pub mod render_delegate;
pub mod render_index;
#[cfg(any(test, feature = "test-util"))]
pub mod testing;

pub use adapter::SceneIndexAdapterSceneDelegate;
pub use reference::{ReferenceRenderDelegate, ReferenceScene};
pub use render_delegate::{Bprim, IgnoredPrim, RenderDelegate, Rprim, Sprim};
pub use render_index::{BackRenderIndex, SyncFailure, SyncStats};

#[cfg(test)]
mod tests;

const _: () = {
    const fn send_sync<T: Send + Sync + ?Sized>() {}
    send_sync::<BackRenderIndex>();
    send_sync::<SceneIndexAdapterSceneDelegate<'static>>();
    send_sync::<ReferenceRenderDelegate>();
    send_sync::<dyn RenderDelegate>();
};
