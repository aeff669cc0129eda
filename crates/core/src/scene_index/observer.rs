//! Observers and the helper every scene index uses to reach them.
//!
//! # A panicking observer
//!
//! A notice reaches **every** observer, whatever the others do: [`NoticeSender`] delivers to
//! each observer in turn with its panic caught, goes on to the next, and re-raises the first
//! panic once the outermost delivery on this thread has finished (the others are reported by
//! the panic hook as they happen, and dropped). A scene index that sends a change in several
//! steps (Removed then Added, Added then the Dirtied it implies) runs them inside
//! [`deliver_all`], so a panic in step one does not cancel step two; a filter's notice
//! handler runs inside its input's delivery already, so its steps all complete too. The code
//! that made the change sees the panic after every observer has seen every notice of it.

use std::any::Any;
use std::cell::RefCell;
use std::collections::VecDeque;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};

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
///
/// **Panics:** an observer that panics does not keep the notice from the observers after it,
/// nor the later steps of the change from anyone; the panic reaches the code that made the
/// change once every notice of it is delivered (see the [module docs](self)).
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

/// A notice a sender was asked to send while it was delivering on the same thread.
enum Queued {
    Added(Vec<AddedEntry>),
    Removed(Vec<RemovedEntry>),
    Dirtied(Vec<DirtiedEntry>),
    Renamed(Vec<RenamedEntry>),
}

/// A notice to send, borrowed.
#[derive(Clone, Copy)]
enum Notice<'a> {
    Added(&'a [AddedEntry]),
    Removed(&'a [RemovedEntry]),
    Dirtied(&'a [DirtiedEntry]),
    Renamed(&'a [RenamedEntry]),
}

impl Notice<'_> {
    fn is_empty(self) -> bool {
        match self {
            Notice::Added(entries) => entries.is_empty(),
            Notice::Removed(entries) => entries.is_empty(),
            Notice::Dirtied(entries) => entries.is_empty(),
            Notice::Renamed(entries) => entries.is_empty(),
        }
    }

    fn to_queued(self) -> Queued {
        match self {
            Notice::Added(entries) => Queued::Added(entries.to_vec()),
            Notice::Removed(entries) => Queued::Removed(entries.to_vec()),
            Notice::Dirtied(entries) => Queued::Dirtied(entries.to_vec()),
            Notice::Renamed(entries) => Queued::Renamed(entries.to_vec()),
        }
    }
}

impl Queued {
    fn as_notice(&self) -> Notice<'_> {
        match self {
            Queued::Added(entries) => Notice::Added(entries),
            Queued::Removed(entries) => Notice::Removed(entries),
            Queued::Dirtied(entries) => Notice::Dirtied(entries),
            Queued::Renamed(entries) => Notice::Renamed(entries),
        }
    }
}

/// The senders delivering on this thread (by address) and what each was asked to send
/// meanwhile.
type Delivering = Vec<(usize, VecDeque<Queued>)>;

crate::sync::thread_local! {
    static DELIVERING: RefCell<Delivering> = const { RefCell::new(Vec::new()) };
}

/// Marks a sender as delivering on this thread until dropped (also when unwinding).
struct DeliveringGuard(usize);

impl DeliveringGuard {
    /// Marks `address` as delivering, or gives `None` if it is already (a nested send).
    fn enter(address: usize) -> Option<DeliveringGuard> {
        DELIVERING.with(|delivering| {
            let mut delivering = delivering.borrow_mut();
            if delivering.iter().any(|(sender, _)| *sender == address) {
                return None;
            }
            delivering.push((address, VecDeque::new()));
            Some(DeliveringGuard(address))
        })
    }

    /// Queues `notice` for the delivering sender at `address`.
    fn queue(address: usize, notice: Notice<'_>) {
        DELIVERING.with(|delivering| {
            if let Some((_, queue)) = delivering
                .borrow_mut()
                .iter_mut()
                .find(|(sender, _)| *sender == address)
            {
                queue.push_back(notice.to_queued());
            }
        });
    }

    /// The next queued notice of this sender.
    fn next(&self) -> Option<Queued> {
        DELIVERING.with(|delivering| {
            delivering
                .borrow_mut()
                .iter_mut()
                .find(|(sender, _)| *sender == self.0)
                .and_then(|(_, queue)| queue.pop_front())
        })
    }
}

impl Drop for DeliveringGuard {
    fn drop(&mut self) {
        DELIVERING.with(|delivering| {
            let mut delivering = delivering.borrow_mut();
            if let Some(at) = delivering.iter().position(|(sender, _)| *sender == self.0) {
                delivering.remove(at);
            }
        });
    }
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

    /// Sends `notice`, or queues it if this sender is delivering on this thread already (see
    /// the module docs); the outermost send delivers the queue before it returns.
    fn send(&self, sender: &dyn SceneIndex, notice: Notice<'_>) {
        if notice.is_empty() {
            return;
        }
        let address = std::ptr::from_ref(self) as usize;
        let Some(guard) = DeliveringGuard::enter(address) else {
            DeliveringGuard::queue(address, notice);
            return;
        };
        deliver_all(|| {
            self.each(sender, notice);
            while let Some(next) = guard.next() {
                self.each(sender, next.as_notice());
            }
        });
    }

    fn each(&self, sender: &dyn SceneIndex, notice: Notice<'_>) {
        let snapshot: SmallVec<[Arc<Slot>; 4]> = lock(&self.slots).iter().cloned().collect();
        for slot in snapshot {
            if !slot.active.load(Ordering::Acquire) {
                continue;
            }
            if let Some(observer) = slot.observer.upgrade() {
                let delivered = catch_unwind(AssertUnwindSafe(|| match notice {
                    Notice::Added(entries) => observer.prims_added(sender, entries),
                    Notice::Removed(entries) => observer.prims_removed(sender, entries),
                    Notice::Dirtied(entries) => observer.prims_dirtied(sender, entries),
                    Notice::Renamed(entries) => observer.prims_renamed(sender, entries),
                }));
                if let Err(panic) = delivered {
                    defer_panic(panic);
                }
            }
        }
    }

    /// Sends Added entries (nothing for an empty list).
    pub fn send_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        self.send(sender, Notice::Added(entries));
    }

    /// Sends Removed entries (nothing for an empty list).
    pub fn send_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        self.send(sender, Notice::Removed(entries));
    }

    /// Sends Dirtied entries (nothing for an empty list).
    pub fn send_dirtied(&self, sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        self.send(sender, Notice::Dirtied(entries));
    }

    /// Sends Renamed entries (nothing for an empty list).
    pub fn send_renamed(&self, sender: &dyn SceneIndex, entries: &[RenamedEntry]) {
        self.send(sender, Notice::Renamed(entries));
    }
}

/// The deliveries running on this thread and the first observer panic caught in them.
#[derive(Default)]
struct Delivery {
    depth: usize,
    panic: Option<Box<dyn Any + Send>>,
}

crate::sync::thread_local! {
    static DELIVERY: RefCell<Delivery> = RefCell::default();
}

fn defer_panic(panic: Box<dyn Any + Send>) {
    DELIVERY.with(|delivery| {
        let mut delivery = delivery.borrow_mut();
        if delivery.panic.is_none() {
            delivery.panic = Some(panic);
        }
    });
}

/// Ends one delivery scope; the outermost hands back the panic to re-raise.
struct Scope;

impl Drop for Scope {
    fn drop(&mut self) {
        let panic = DELIVERY.with(|delivery| {
            let mut delivery = delivery.borrow_mut();
            delivery.depth -= 1;
            if delivery.depth == 0 {
                delivery.panic.take()
            } else {
                None
            }
        });
        // While unwinding already (a panic that was not an observer's), that panic wins.
        if let Some(panic) = panic
            && !std::thread::panicking()
        {
            resume_unwind(panic);
        }
    }
}

/// Runs the steps of one change (several sends) so that every step reaches every observer: an
/// observer's panic is held until the outermost `deliver_all` (or delivery) on this thread
/// returns, then re-raised. See the module docs.
pub fn deliver_all<R>(steps: impl FnOnce() -> R) -> R {
    DELIVERY.with(|delivery| delivery.borrow_mut().depth += 1);
    let _scope = Scope;
    steps()
}

#[cfg(test)]
mod tests {
    use std::panic::{AssertUnwindSafe, catch_unwind};

    use super::*;
    use crate::data_source::retained::RetainedContainer;
    use crate::filters::flattening::FlatteningSceneIndex;
    use crate::filters::notice_batching::NoticeBatchingSceneIndex;
    use crate::locator_set::LocatorSet;

    use crate::scene_index::recording::RecordingObserver;
    use crate::scene_index::{PrimEntry, RetainedSceneIndex, SceneIndexHandle};
    use crate::schema::XformSchema;
    use crate::testing::p;
    use crate::tokens::tokens;

    /// Panics on every notice of the kinds it is told to.
    struct Panicking {
        on_added: bool,
        on_removed: bool,
    }

    impl SceneIndexObserver for Panicking {
        fn prims_added(&self, _: &dyn SceneIndex, _: &[AddedEntry]) {
            assert!(!self.on_added, "observer panics on Added");
        }
        fn prims_removed(&self, _: &dyn SceneIndex, _: &[RemovedEntry]) {
            assert!(!self.on_removed, "observer panics on Removed");
        }
        fn prims_dirtied(&self, _: &dyn SceneIndex, _: &[DirtiedEntry]) {}
    }

    fn observe(scene: &dyn SceneIndex, observer: &Arc<dyn SceneIndexObserver>) {
        scene.add_observer(observer);
    }

    fn message(panic: Box<dyn Any + Send>) -> String {
        panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    }

    #[test]
    fn a_panicking_observer_does_not_keep_the_notice_from_the_others() {
        let scene = RetainedSceneIndex::new();
        let before = RecordingObserver::new();
        let after = RecordingObserver::new();
        let before_handle: Arc<dyn SceneIndexObserver> = before.clone();
        let panicking: Arc<dyn SceneIndexObserver> = Arc::new(Panicking {
            on_added: true,
            on_removed: false,
        });
        let after_handle: Arc<dyn SceneIndexObserver> = after.clone();
        observe(scene.as_ref(), &before_handle);
        observe(scene.as_ref(), &panicking);
        observe(scene.as_ref(), &after_handle);
        let edit = catch_unwind(AssertUnwindSafe(|| {
            scene.add_prims(vec![PrimEntry::new(p("/A"), tokens().mesh, None)]);
        }));
        // The editor sees the panic, after every observer got the notice.
        assert!(message(edit.unwrap_err()).contains("observer panics on Added"));
        assert_eq!(before.take_transcript(), "added /A (mesh)\n");
        assert_eq!(after.take_transcript(), "added /A (mesh)\n");
        // Later notices flow as before.
        scene.remove_prims(vec![p("/A")]).unwrap();
        assert_eq!(after.take_transcript(), "removed /A\n");
    }

    #[test]
    fn a_sender_of_several_steps_finishes_them_all() {
        // Flattening: a resync of a cached parent is Added, then Dirtied for its cached
        // children; the observer that panics on Added must not cancel the Dirtied.
        let input = RetainedSceneIndex::new();
        let xform = || {
            Some(RetainedContainer::handle([(
                tokens().xform,
                XformSchema::builder()
                    .matrix(glam::DMat4::IDENTITY)
                    .build()
                    .into(),
            )]))
        };
        input.add_prims(vec![
            PrimEntry::new(p("/P"), tokens().xform, xform()),
            PrimEntry::new(p("/P/C"), tokens().mesh, xform()),
        ]);
        let handle: SceneIndexHandle = input.clone();
        let flat = FlatteningSceneIndex::new(handle);
        let child = flat.prim(&p("/P/C")).data.unwrap();
        XformSchema::from_prim(&child)
            .unwrap()
            .matrix()
            .unwrap()
            .value(0.0)
            .unwrap();
        let panicking: Arc<dyn SceneIndexObserver> = Arc::new(Panicking {
            on_added: true,
            on_removed: true,
        });
        let recorder = RecordingObserver::new();
        let recorder_handle: Arc<dyn SceneIndexObserver> = recorder.clone();
        observe(flat.as_ref(), &panicking);
        observe(flat.as_ref(), &recorder_handle);
        let edit = catch_unwind(AssertUnwindSafe(|| {
            input.add_prims(vec![PrimEntry::new(p("/P"), tokens().xform, xform())]);
        }));
        assert!(edit.is_err());
        assert_eq!(
            recorder.take_transcript(),
            "added /P (xform)\n--\ndirtied /P/C { xform }\n"
        );

        // Notice batching: the flush is Removed, Added, Dirtied; a panic on Removed must not
        // cancel the rest.
        let input = RetainedSceneIndex::new();
        input.add_prims(vec![
            PrimEntry::new(p("/Old"), tokens().mesh, None),
            PrimEntry::new(p("/Kept"), tokens().mesh, None),
        ]);
        let handle: SceneIndexHandle = input.clone();
        let batching = NoticeBatchingSceneIndex::new(handle);
        let recorder = RecordingObserver::new();
        let recorder_handle: Arc<dyn SceneIndexObserver> = recorder.clone();
        observe(batching.as_ref(), &panicking);
        observe(batching.as_ref(), &recorder_handle);
        batching.begin_batch();
        input.remove_prims(vec![p("/Old")]).unwrap();
        input.add_prims(vec![PrimEntry::new(p("/New"), tokens().mesh, None)]);
        input
            .dirty_prims(vec![DirtiedEntry {
                path: p("/Kept"),
                locators: LocatorSet::from(XformSchema::default_locator()),
            }])
            .unwrap();
        let flush = catch_unwind(AssertUnwindSafe(|| batching.end_batch()));
        assert!(message(flush.unwrap_err()).contains("observer panics on Removed"));
        assert_eq!(
            recorder.take_transcript(),
            "removed /Old\n--\nadded /New (mesh)\n--\ndirtied /Kept { xform }\n"
        );
    }
    /// On the first Added of `/X`, removes it and adds `/Y` (nested edits); or, as a
    /// registrar, adds one observer and removes another.
    struct Editing {
        scene: Arc<RetainedSceneIndex>,
        done: AtomicBool,
        register: Option<Arc<dyn SceneIndexObserver>>,
        unregister: Option<Arc<dyn SceneIndexObserver>>,
    }

    impl SceneIndexObserver for Editing {
        fn prims_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
            if self.done.swap(true, Ordering::SeqCst) {
                return;
            }
            if let Some(new) = &self.register {
                sender.add_observer(new);
            }
            if let Some(old) = &self.unregister {
                sender.remove_observer(old);
            }
            if self.register.is_none() && entries.iter().any(|e| e.path == p("/X")) {
                // The scene already answers with the new state inside the notice.
                assert!(self.scene.contains(&p("/X")));
                self.scene.remove_prims(vec![p("/X")]).unwrap();
                self.scene
                    .add_prims(vec![PrimEntry::new(p("/Y"), tokens().mesh, None)]);
                assert!(!self.scene.contains(&p("/X")) && self.scene.contains(&p("/Y")));
            }
        }
        fn prims_removed(&self, _: &dyn SceneIndex, _: &[RemovedEntry]) {}
        fn prims_dirtied(&self, _: &dyn SceneIndex, _: &[DirtiedEntry]) {}
    }

    #[test]
    fn edits_made_inside_a_notice_reach_every_observer_after_it_in_order() {
        let scene = RetainedSceneIndex::new();
        let before = RecordingObserver::new();
        let after = RecordingObserver::new();
        let editing: Arc<dyn SceneIndexObserver> = Arc::new(Editing {
            scene: scene.clone(),
            done: AtomicBool::new(false),
            register: None,
            unregister: None,
        });
        let before_handle: Arc<dyn SceneIndexObserver> = before.clone();
        let after_handle: Arc<dyn SceneIndexObserver> = after.clone();
        observe(scene.as_ref(), &before_handle);
        observe(scene.as_ref(), &editing);
        observe(scene.as_ref(), &after_handle);
        scene.add_prims(vec![PrimEntry::new(p("/X"), tokens().mesh, None)]);
        let expected = "added /X (mesh)\n--\nremoved /X\n--\nadded /Y (mesh)\n";
        assert_eq!(before.take_transcript(), expected);
        assert_eq!(
            after.take_transcript(),
            expected,
            "not Removed before Added"
        );
        assert!(!scene.contains(&p("/X")));
    }

    #[test]
    fn observers_added_and_removed_inside_a_notice() {
        // One removed inside a notice hears nothing more, not even the rest of that notice;
        // one added inside it hears the notices sent after.
        let scene = RetainedSceneIndex::new();
        let removed = RecordingObserver::new();
        let added = RecordingObserver::new();
        let removed_handle: Arc<dyn SceneIndexObserver> = removed.clone();
        let added_handle: Arc<dyn SceneIndexObserver> = added.clone();
        let registrar: Arc<dyn SceneIndexObserver> = Arc::new(Editing {
            scene: scene.clone(),
            done: AtomicBool::new(false),
            register: Some(added_handle),
            unregister: Some(removed_handle.clone()),
        });
        observe(scene.as_ref(), &registrar);
        observe(scene.as_ref(), &removed_handle);
        scene.add_prims(vec![PrimEntry::new(p("/A"), tokens().mesh, None)]);
        scene.add_prims(vec![PrimEntry::new(p("/B"), tokens().mesh, None)]);
        assert_eq!(removed.take_transcript(), "");
        assert_eq!(added.take_transcript(), "added /B (mesh)\n");
    }
}
