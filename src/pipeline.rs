//! Ready-made mixed pipelines: old and new code in one scene.
//!
//! [`MixedPipeline`] is construction (a) of the backend issue: a legacy `SceneDelegate` (through
//! the frontend `RenderIndex`) merged with a native retained scene index, flattened, passed
//! through dependency forwarding, and synced into a legacy render delegate (the reference one)
//! through the backend. Construction (b) — one terminal scene index observed at once by the
//! backend and by a native consumer — is [`MixedPipeline::observe`]: any observer registered
//! there sees exactly the notices the backend sees.
//!
//! ```text
//!  SceneDelegate ─► frontend RenderIndex ─┐
//!                                         ├─► Merging ─► Flattening ─► DependencyForwarding ─┬─► backend RenderIndex ─► ReferenceRenderDelegate
//!  RetainedSceneIndex (native) ───────────┘                                                  └─► native observers
//! ```
//!
//! The legacy input is the stronger one: where both provide a prim, its type and data win.

use hydra_core::legacy::DirtyBitsTranslator;
use hydra_core::path::Path;
use hydra_core::scene_index::dependency_forwarding::DependencyForwardingSceneIndex;
use hydra_core::scene_index::flattening::FlatteningSceneIndex;
use hydra_core::scene_index::merging::MergingSceneIndex;
use hydra_core::scene_index::{RetainedSceneIndex, SceneIndexHandle, SceneIndexObserver};
use hydra_core::sync::Arc;
use hydra_legacy_backend::{ReferenceRenderDelegate, RenderIndex as BackRenderIndex, SyncStats};
use hydra_legacy_frontend::RenderIndex as FrontRenderIndex;

/// Legacy and native inputs feeding one legacy render delegate; see the module docs.
pub struct MixedPipeline {
    /// Where legacy code inserts prims and marks them dirty.
    pub front: FrontRenderIndex,
    /// Where native code adds, edits and removes prims.
    pub native: Arc<RetainedSceneIndex>,
    /// The last scene index of the chain: what renderers consume.
    pub terminal: SceneIndexHandle,
    /// The backend render index syncing the reference delegate.
    pub back: BackRenderIndex,
    /// The reference render delegate, holding what it was given.
    pub delegate: ReferenceRenderDelegate,
}

impl MixedPipeline {
    /// An empty pipeline sharing one translator between frontend and backend.
    pub fn new() -> MixedPipeline {
        let translator = Arc::new(DirtyBitsTranslator::new());
        let front = FrontRenderIndex::new(translator.clone());
        let native = RetainedSceneIndex::new();
        let merging = MergingSceneIndex::new();
        merging.add_input(front.scene_index(), Path::root());
        merging.add_input(native.clone(), Path::root());
        let flattened: SceneIndexHandle = FlatteningSceneIndex::new(merging);
        let terminal: SceneIndexHandle = DependencyForwardingSceneIndex::new(flattened);
        let delegate = ReferenceRenderDelegate::new();
        let back = BackRenderIndex::new(terminal.clone(), Arc::new(delegate.clone()), translator);
        MixedPipeline {
            front,
            native,
            terminal,
            back,
            delegate,
        }
    }

    /// Syncs the render delegate.
    pub fn sync(&self) -> SyncStats {
        self.back.sync_all()
    }

    /// Registers a native consumer on the terminal scene index, beside the backend.
    pub fn observe(&self, observer: &Arc<dyn SceneIndexObserver>) {
        self.terminal.add_observer(observer);
    }
}

impl Default for MixedPipeline {
    fn default() -> MixedPipeline {
        MixedPipeline::new()
    }
}
