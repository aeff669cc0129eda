//! Observers and the helper every scene index uses to reach them.

use smallvec::SmallVec;

use super::SceneIndex;
use super::notice::{
    AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry, renamed_to_removed_and_added,
};
use crate::sync::{Arc, AtomicBool, Mutex, Ordering, Weak, lock};

/// Receives a scene index's notices; see [`super::notice`] for their meaning and order.
///
/// Callbacks run on the thread that changed the scene, one at a time per scene index. They may
/// query `sender` (it already answers with the new state) and may add or remove observers.
pub trait SceneIndexObserver: Send + Sync {
    /// Prims were added or resynced.
    fn prims_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]);
    /// Subtrees were removed.
    fn prims_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]);
    /// Prim data changed under the listed locators.
    fn prims_dirtied(&self, sender: &dyn SceneIndex, entries: &[DirtiedEntry]);
    /// Subtrees moved. The default turns each rename into Removed(old) then Added for every
    /// prim of the new subtree, for observers that do not track renames.
    fn prims_renamed(&self, sender: &dyn SceneIndex, entries: &[RenamedEntry]) {
        let (removed, added) = renamed_to_removed_and_added(sender, entries);
        if !removed.is_empty() {
            self.prims_removed(sender, &removed);
        }
        if !added.is_empty() {
            self.prims_added(sender, &added);
        }
    }
}

struct Slot {
    observer: Weak<dyn SceneIndexObserver>,
    active: AtomicBool,
}

fn same_observer(a: &Weak<dyn SceneIndexObserver>, b: &Arc<dyn SceneIndexObserver>) -> bool {
    std::ptr::addr_eq(a.as_ptr(), Arc::as_ptr(b))
}

/// The observer list of one scene index: weak registrations, and sending that tolerates
/// observers being added, removed or dropped while a notice is delivered.
#[derive(Default)]
pub struct NoticeSender {
    slots: Mutex<Vec<Arc<Slot>>>,
}

impl NoticeSender {
    /// An empty observer list.
    pub fn new() -> NoticeSender {
        NoticeSender::default()
    }

    /// Registers `observer` weakly; a second registration of the same observer is ignored.
    pub fn add(&self, observer: &Arc<dyn SceneIndexObserver>) {
        let mut slots = lock(&self.slots);
        slots.retain(|slot| slot.observer.strong_count() > 0);
        if slots
            .iter()
            .any(|slot| same_observer(&slot.observer, observer))
        {
            return;
        }
        slots.push(Arc::new(Slot {
            observer: Arc::downgrade(observer),
            active: AtomicBool::new(true),
        }));
    }

    /// Unregisters `observer`; it receives nothing more, even from a notice being delivered.
    pub fn remove(&self, observer: &Arc<dyn SceneIndexObserver>) {
        let mut slots = lock(&self.slots);
        slots.retain(|slot| {
            let matches = same_observer(&slot.observer, observer);
            if matches {
                slot.active.store(false, Ordering::Release);
            }
            !matches && slot.observer.strong_count() > 0
        });
    }

    /// True if a live observer is registered (lets a scene index skip building notices).
    pub fn is_observed(&self) -> bool {
        lock(&self.slots)
            .iter()
            .any(|slot| slot.observer.strong_count() > 0)
    }

    fn each(&self, mut deliver: impl FnMut(&dyn SceneIndexObserver)) {
        let snapshot: SmallVec<[Arc<Slot>; 4]> = lock(&self.slots).iter().cloned().collect();
        for slot in snapshot {
            if !slot.active.load(Ordering::Acquire) {
                continue;
            }
            if let Some(observer) = slot.observer.upgrade() {
                deliver(observer.as_ref());
            }
        }
    }

    /// Sends Added entries (nothing for an empty list).
    pub fn send_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        if !entries.is_empty() {
            self.each(|observer| observer.prims_added(sender, entries));
        }
    }

    /// Sends Removed entries (nothing for an empty list).
    pub fn send_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        if !entries.is_empty() {
            self.each(|observer| observer.prims_removed(sender, entries));
        }
    }

    /// Sends Dirtied entries (nothing for an empty list).
    pub fn send_dirtied(&self, sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        if !entries.is_empty() {
            self.each(|observer| observer.prims_dirtied(sender, entries));
        }
    }

    /// Sends Renamed entries (nothing for an empty list).
    pub fn send_renamed(&self, sender: &dyn SceneIndex, entries: &[RenamedEntry]) {
        if !entries.is_empty() {
            self.each(|observer| observer.prims_renamed(sender, entries));
        }
    }
}
