//! How a filtering scene index observes its input, without a reference cycle.
//!
//! A filter owns its [`FilterInput`]; the input scene index holds the registered observer
//! weakly, and that observer holds the filter weakly: dropping the filter drops everything, and
//! a notice that arrives while the filter is being built or dropped is ignored. The filter
//! receives its input's notices as a [`SceneIndexObserver`] (the one observer trait): build it
//! with `Arc::new_cyclic`, handing the `Weak` to [`FilterInput::new`].
//!
//! ```
//! use hydra_core::data_source::Names;
//! use hydra_core::path::Path;
//! use hydra_core::scene_index::filter_input::FilterInput;
//! use hydra_core::scene_index::{
//!     AddedEntry, DirtiedEntry, NoticeSender, Prim, RemovedEntry, RetainedSceneIndex,
//!     SceneIndex, SceneIndexHandle, SceneIndexObserver,
//! };
//! use hydra_core::sync::Arc;
//!
//! /// Passes everything through.
//! struct PassThrough {
//!     input: FilterInput,
//!     sender: NoticeSender,
//! }
//!
//! impl SceneIndex for PassThrough {
//!     fn prim(&self, path: &Path) -> Prim {
//!         self.input.scene().prim(path)
//!     }
//!     fn child_prim_names(&self, path: &Path) -> Names {
//!         self.input.scene().child_prim_names(path)
//!     }
//!     fn notice_sender(&self) -> &NoticeSender {
//!         &self.sender
//!     }
//! }
//!
//! impl SceneIndexObserver for PassThrough {
//!     fn prims_added(&self, _: &dyn SceneIndex, entries: &[AddedEntry]) {
//!         self.sender.send_added(self, entries);
//!     }
//!     fn prims_removed(&self, _: &dyn SceneIndex, entries: &[RemovedEntry]) {
//!         self.sender.send_removed(self, entries);
//!     }
//!     fn prims_dirtied(&self, _: &dyn SceneIndex, entries: &[DirtiedEntry]) {
//!         self.sender.send_dirtied(self, entries);
//!     }
//! }
//!
//! let input: SceneIndexHandle = RetainedSceneIndex::new();
//! let filter = Arc::new_cyclic(|me| PassThrough {
//!     input: FilterInput::new(input.clone(), me.clone()),
//!     sender: NoticeSender::new(),
//! });
//! assert!(!filter.prim(&Path::root()).is_defined());
//! ```

use super::notice::{AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry};
use super::{SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::sync::{Arc, Weak};

/// A filter's input scene index and its registration as the input's observer; see the module
/// docs. Dropping it unregisters (the input holds the observer weakly).
pub struct FilterInput {
    scene: SceneIndexHandle,
    /// Kept alive here: the input holds it weakly.
    observer: Arc<dyn SceneIndexObserver>,
}

impl FilterInput {
    /// Observes `scene` on behalf of `filter`, which receives every notice the input sends
    /// while the filter is alive.
    pub fn new<F: SceneIndexObserver + 'static>(
        scene: SceneIndexHandle,
        filter: Weak<F>,
    ) -> FilterInput {
        let observer: Arc<dyn SceneIndexObserver> = Arc::new(Forward { filter });
        scene.add_observer(&observer);
        FilterInput { scene, observer }
    }

    /// The input scene index.
    pub fn scene(&self) -> &SceneIndexHandle {
        &self.scene
    }

    /// True if `scene` is this input (by identity).
    pub fn is(&self, scene: &dyn SceneIndex) -> bool {
        std::ptr::addr_eq(Arc::as_ptr(&self.scene), scene as *const dyn SceneIndex)
    }
}

impl Drop for FilterInput {
    fn drop(&mut self) {
        self.scene.remove_observer(&self.observer);
    }
}

/// The registered observer: forwards to the filter while it lives.
struct Forward<F: ?Sized> {
    filter: Weak<F>,
}

impl<F: SceneIndexObserver + ?Sized> SceneIndexObserver for Forward<F> {
    fn prims_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.prims_added(sender, entries);
        }
    }

    fn prims_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.prims_removed(sender, entries);
        }
    }

    fn prims_dirtied(&self, sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.prims_dirtied(sender, entries);
        }
    }

    fn prims_renamed(&self, sender: &dyn SceneIndex, entries: &[RenamedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.prims_renamed(sender, entries);
        }
    }
}
