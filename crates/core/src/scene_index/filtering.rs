//! Plumbing shared by filtering scene indices: observing the input without a reference cycle.
//!
//! A filter owns its input (`Arc`), the input holds the filter's observer weakly, and the
//! observer holds the filter weakly: dropping the filter drops everything, and a notice that
//! arrives while the filter is being dropped is ignored.

use super::notice::{
    AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry, renamed_to_removed_and_added,
};
use super::{SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::sync::{Arc, Weak};

/// What a filtering scene index does with its input's notices. Called on the notifying thread,
/// after the input's state has changed.
pub trait InputNotices: Send + Sync {
    /// The input added or resynced prims.
    fn input_prims_added(&self, input: &dyn SceneIndex, entries: &[AddedEntry]);
    /// The input removed subtrees.
    fn input_prims_removed(&self, input: &dyn SceneIndex, entries: &[RemovedEntry]);
    /// The input's data changed.
    fn input_prims_dirtied(&self, input: &dyn SceneIndex, entries: &[DirtiedEntry]);
    /// The input renamed subtrees; by default handled as Removed(old) then Added(new subtree).
    fn input_prims_renamed(&self, input: &dyn SceneIndex, entries: &[RenamedEntry]) {
        let (removed, added) = renamed_to_removed_and_added(input, entries);
        if !removed.is_empty() {
            self.input_prims_removed(input, &removed);
        }
        if !added.is_empty() {
            self.input_prims_added(input, &added);
        }
    }
}

struct InputObserver<F: ?Sized> {
    filter: Weak<F>,
}

impl<F: InputNotices + ?Sized> SceneIndexObserver for InputObserver<F> {
    fn prims_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.input_prims_added(sender, entries);
        }
    }

    fn prims_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.input_prims_removed(sender, entries);
        }
    }

    fn prims_dirtied(&self, sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.input_prims_dirtied(sender, entries);
        }
    }

    fn prims_renamed(&self, sender: &dyn SceneIndex, entries: &[RenamedEntry]) {
        if let Some(filter) = self.filter.upgrade() {
            filter.input_prims_renamed(sender, entries);
        }
    }
}

/// Registers an observer on `input` that forwards to `filter`, and returns it: the filter must
/// keep the returned handle alive (the input holds it weakly).
pub fn observe_input<F: InputNotices + 'static>(
    input: &SceneIndexHandle,
    filter: Weak<F>,
) -> Arc<dyn SceneIndexObserver> {
    let observer: Arc<dyn SceneIndexObserver> = Arc::new(InputObserver { filter });
    input.add_observer(&observer);
    observer
}
