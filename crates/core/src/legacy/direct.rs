//! The emulation switch's seam (C++ Hydra's `HD_ENABLE_SCENE_INDEX_EMULATION=0`): with
//! emulation off, a front render index hands its prims and dirty bits straight to a
//! [`DirectSink`], the render delegate's own render index, which syncs them from their legacy
//! `SceneDelegate`; no scene index, filter or translation stands between. The same legacy code
//! then drives the same render delegate both ways, so a porter can compare the two paths.
//!
//! The trait lives here, in the vocabulary both shims share, so that the frontend can feed the
//! backend without either depending on the other.

use super::scene_delegate::SceneDelegate;
use super::translator::PrimClass;
use crate::path::Path;
use crate::sync::Arc;
use crate::token::Token;

/// Receives a legacy render index's changes directly.
///
/// Called on the thread making the change, one call at a time per front render index; the
/// front render index has already checked the id (inserted once, removed or marked only when
/// inserted, with its own class).
pub trait DirectSink: Send + Sync {
    /// A prim of `class` and `ty` was inserted at `id`, served by `delegate`: all dirty.
    fn insert(&self, class: PrimClass, ty: Token, id: &Path, delegate: Arc<dyn SceneDelegate>);
    /// The prim at `id` was removed (sparsely: prims below it stay).
    fn remove(&self, id: &Path);
    /// The prim at `id` was marked dirty with `bits` of its class.
    fn mark_dirty(&self, id: &Path, bits: u32);
}
