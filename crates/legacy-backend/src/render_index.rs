//! The back render index: prims of a render delegate, kept in step with a scene index and
//! synced in parallel.
//!
//! It observes the terminal scene index of a pipeline:
//!
//! - **Added**: a type the render delegate supports gets a prim, all dirty; a type it does not
//!   support (and typeless paths) is remembered without a prim. Added on a known path with the
//!   **same type** is a resync (all dirty); with **another type** the old prim is removed and a
//!   new one created.
//! - **Removed**: the subtree's prims are dropped.
//! - **Dirtied**: locators become bits with the shared [`DirtyBitsTranslator`] (by the prim's
//!   class and type) and accumulate until the next sync; empty translations are skipped.
//! - **Renamed**: handled as Removed then Added.
//!
//! With emulation off, a front render index feeds [`BackRenderIndex::direct_sink`] instead: its
//! prims are created, marked and (sparsely) removed as the legacy calls say, and each syncs
//! from its own legacy `SceneDelegate` rather than through the adapter; the render delegate,
//! the sync passes and the failure handling are the same.
//!
//! [`BackRenderIndex::sync_all`] syncs every dirty prim on the rayon pool it is called from: sprims
//! (cameras, lights, materials, instancers) first, then bprims, then rprims, as Hydra does, each
//! through a [`SceneIndexAdapterSceneDelegate`] made for that prim; bits are cleared after sync.
//! The index keeps a queue of dirty paths per pass, so a sync costs what is dirty, not the
//! scene's size; each worker syncs its prims where they live in the table (each prim's state has
//! its own lock, taken by the one worker that syncs it), so nothing per prim runs serially.
//!
//! A change never waits for a sync: notices and direct edits that arrive while a sync holds the
//! table (from another thread while a slow delegate holds the sync up, or from a render
//! delegate editing the scene inside its own sync) are queued in arrival order and applied
//! when the sync ends, so they dirty the prims for the next sync; one that arrives while its
//! prim is being synced is not wiped by that sync's cleaning.

use std::panic::{AssertUnwindSafe, catch_unwind};

use hydra_core::legacy::{
    BprimDirtyBits, DirectSink, DirtyBitsTranslator, PrimClass, RprimDirtyBits, SceneDelegate,
    SprimDirtyBits,
};
use hydra_core::locator_set::LocatorSet;
use hydra_core::memo::LastAnswer;
use hydra_core::path::Path;
use hydra_core::path_table::PathMap;
use hydra_core::scene_index::{
    AddedEntry, DirtiedEntry, RemovedEntry, SceneIndex, SceneIndexHandle, SceneIndexObserver,
};
use hydra_core::sync::{Arc, AtomicBool, Mutex, MutexGuard, Ordering, Weak, lock, try_lock};
use hydra_core::token::Token;
use rayon::prelude::*;
use rustc_hash::FxHashMap;

use crate::adapter::SceneIndexAdapterSceneDelegate;
use crate::render_delegate::{Bprim, RenderDelegate, Rprim, Sprim};

enum BackPrim {
    Rprim(Box<dyn Rprim>),
    Sprim(Box<dyn Sprim>),
    Bprim(Box<dyn Bprim>),
}

impl BackPrim {
    /// The sync pass of the prim: sprims (and instancers), then bprims, then rprims.
    fn pass(&self) -> usize {
        match self {
            BackPrim::Sprim(_) => 0,
            BackPrim::Bprim(_) => 1,
            BackPrim::Rprim(_) => 2,
        }
    }
}

/// A prim and its pending bits. Behind a lock of its own so that a sync reaches each dirty prim
/// where it lives, from the worker thread that syncs it (never contended: one worker per prim).
struct Synced {
    prim: BackPrim,
    dirty: u32,
}

struct Entry {
    ty: Token,
    /// The prim, its class and its bits, if the render delegate supports the type.
    prim: Option<(PrimClass, Mutex<Synced>)>,
    /// The legacy delegate a prim inserted directly (emulation off) syncs from; `None` for
    /// prims of the observed scene index, which sync through the adapter.
    source: Option<Arc<dyn SceneDelegate>>,
    links: Links,
}

/// An entry's place among the known paths: its children as a list threaded through their own
/// entries, so a subtree is found from its root, and a path joins or leaves its parent's list
/// in O(1) whatever the depth or the number of siblings. Every known path's parent is known
/// (an ancestor no notice announced gets a typeless entry).
#[derive(Default)]
struct Links {
    first_child: Option<Path>,
    previous: Option<Path>,
    next: Option<Path>,
}

#[derive(Default)]
struct Table {
    entries: PathMap<Entry>,
    /// Per sync pass, the paths whose bits went from clean to dirty since the last sync (a path
    /// may repeat after a type change; a removed or already synced one is skipped): a sync
    /// costs what is dirty, not the scene's size.
    dirty: [Vec<Path>; 3],
}

struct Inner {
    scene: SceneIndexHandle,
    delegate: Arc<dyn RenderDelegate>,
    translator: Arc<DirtyBitsTranslator>,
    classes: FxHashMap<Token, PrimClass>,
    table: Mutex<Table>,
    /// Changes that arrived while the table was held, in arrival order; see [`Inner::submit`].
    deferred: Mutex<Vec<Deferred>>,
    /// True while `deferred` may hold changes: a change arriving then queues behind them.
    has_deferred: AtomicBool,
}

/// A change to the table, as a notice or the direct input brings it.
enum Change<'a> {
    Added(&'a [AddedEntry]),
    Removed(&'a [RemovedEntry]),
    Dirtied(&'a [DirtiedEntry]),
    Insert(Token, &'a Path, Arc<dyn SceneDelegate>),
    Remove(&'a Path),
    Mark(&'a Path, u32),
}

/// A [`Change`] kept until the table is free.
enum Deferred {
    Added(Vec<AddedEntry>),
    Removed(Vec<RemovedEntry>),
    Dirtied(Vec<DirtiedEntry>),
    Insert(Token, Path, Arc<dyn SceneDelegate>),
    Remove(Path),
    Mark(Path, u32),
}

impl Change<'_> {
    fn to_deferred(&self) -> Deferred {
        match self {
            Change::Added(entries) => Deferred::Added(entries.to_vec()),
            Change::Removed(entries) => Deferred::Removed(entries.to_vec()),
            Change::Dirtied(entries) => Deferred::Dirtied(entries.to_vec()),
            Change::Insert(ty, id, delegate) => {
                Deferred::Insert(*ty, (*id).clone(), delegate.clone())
            }
            Change::Remove(id) => Deferred::Remove((*id).clone()),
            Change::Mark(id, bits) => Deferred::Mark((*id).clone(), *bits),
        }
    }
}

impl Deferred {
    fn as_change(&self) -> Change<'_> {
        match self {
            Deferred::Added(entries) => Change::Added(entries),
            Deferred::Removed(entries) => Change::Removed(entries),
            Deferred::Dirtied(entries) => Change::Dirtied(entries),
            Deferred::Insert(ty, id, delegate) => Change::Insert(*ty, id, delegate.clone()),
            Deferred::Remove(id) => Change::Remove(id),
            Deferred::Mark(id, bits) => Change::Mark(id, *bits),
        }
    }
}

/// What one [`BackRenderIndex::sync_all`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SyncStats {
    /// Rprims synced.
    pub rprims: usize,
    /// Sprims (and instancers) synced.
    pub sprims: usize,
    /// Bprims synced.
    pub bprims: usize,
    /// Prims whose sync panicked, in pass order: they keep their bits and stay queued for the
    /// next sync; the other prims synced as if they were not there.
    pub failed: Vec<SyncFailure>,
}

/// A prim whose render-delegate sync panicked.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyncFailure {
    /// The prim.
    pub id: Path,
    /// The bits it was being synced with (still pending).
    pub bits: u32,
    /// The panic's message (empty if the payload was not a string).
    pub message: String,
}

/// What syncing one queued path came to.
enum Outcome {
    /// Removed, retyped, already clean or of another pass.
    Skipped,
    Synced,
    Failed(SyncFailure),
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
        .unwrap_or_default()
}

/// The back render index's direct input: what a front render index with emulation off feeds
/// ([`BackRenderIndex::direct_sink`]).
struct DirectInput {
    inner: Arc<Inner>,
}

impl DirectSink for DirectInput {
    fn insert(&self, _class: PrimClass, ty: Token, id: &Path, delegate: Arc<dyn SceneDelegate>) {
        // The render delegate's supported types decide the class, as for the scene's prims.
        self.inner.submit(Change::Insert(ty, id, delegate));
    }

    fn remove(&self, id: &Path) {
        self.inner.submit(Change::Remove(id));
    }

    fn mark_dirty(&self, id: &Path, bits: u32) {
        self.inner.submit(Change::Mark(id, bits));
    }
}

/// The back render index; see the module docs.
pub struct BackRenderIndex {
    inner: Arc<Inner>,
    observer: Arc<dyn SceneIndexObserver>,
}

struct Observer {
    inner: Weak<Inner>,
}

impl Inner {
    fn all_dirty(&self, class: PrimClass, ty: Token) -> u32 {
        self.translator
            .locators_to_bits(class, ty, &LocatorSet::universal())
    }

    /// A new prim of type `ty` at `id`, all dirty, if the render delegate supports the type.
    fn create(&self, ty: Token, id: &Path) -> Option<(PrimClass, Synced)> {
        let class = *self.classes.get(&ty)?;
        let prim = match class {
            PrimClass::Rprim => BackPrim::Rprim(self.delegate.create_rprim(ty, id)),
            PrimClass::Sprim | PrimClass::Instancer => {
                BackPrim::Sprim(self.delegate.create_sprim(ty, id))
            }
            PrimClass::Bprim => BackPrim::Bprim(self.delegate.create_bprim(ty, id)),
        };
        let dirty = self.all_dirty(class, ty);
        Some((class, Synced { prim, dirty }))
    }

    /// Applies `change` now if no one holds the table, or else defers it to whoever holds it
    /// next (every holder catches up first: [`Inner::table`]; a sync catches up again before
    /// it lets go). A change never waits for a sync: edits made while a slow delegate holds a
    /// sync up, or by a render delegate from inside its own sync (whose thread already holds
    /// the table), are queued for the next sync, never lost, never deadlocked. The deferred
    /// queue's lock is never held while waiting for the table, so the two cannot deadlock.
    fn submit(&self, change: Change<'_>) {
        // The common case costs what a plain lock did: a flag read and the table's lock.
        if !self.has_deferred.load(Ordering::Acquire)
            && let Some(mut table) = try_lock(&self.table)
        {
            self.apply(&mut table, change);
            if self.has_deferred.load(Ordering::Acquire) {
                self.catch_up(&mut table);
            }
            return;
        }
        let mut deferred = lock(&self.deferred);
        deferred.push(change.to_deferred());
        self.has_deferred.store(true, Ordering::Release);
    }

    /// The table, with every deferred change applied.
    fn table(&self) -> MutexGuard<'_, Table> {
        let mut table = lock(&self.table);
        if self.has_deferred.load(Ordering::Acquire) {
            self.catch_up(&mut table);
        }
        table
    }

    /// Applies the deferred changes, in the order they arrived.
    fn catch_up(&self, table: &mut Table) {
        loop {
            let changes = {
                let mut deferred = lock(&self.deferred);
                self.has_deferred.store(false, Ordering::Release);
                std::mem::take(&mut *deferred)
            };
            if changes.is_empty() {
                return;
            }
            for change in &changes {
                self.apply(table, change.as_change());
            }
        }
    }

    fn apply(&self, table: &mut Table, change: Change<'_>) {
        match change {
            Change::Added(entries) => self.added(table, entries),
            Change::Removed(entries) => self.removed(table, entries),
            Change::Dirtied(entries) => self.dirtied(table, entries),
            Change::Insert(ty, id, delegate) => self.put(table, id, ty, Some(delegate)),
            Change::Remove(id) => table.remove_one(id),
            Change::Mark(id, bits) => table.mark(id, bits),
        }
    }

    fn added(&self, table: &mut Table, entries: &[AddedEntry]) {
        for entry in entries {
            let resync = table
                .entries
                .get(&entry.path)
                .and_then(|known| (known.ty == entry.ty).then_some(known.prim.as_ref()));
            match resync {
                // Same type: a resync, all dirty.
                Some(Some((class, _))) => {
                    let all = self.all_dirty(*class, entry.ty);
                    table.mark(&entry.path, all);
                }
                // Same unsupported type: still nothing to sync.
                Some(None) => {}
                // A new path, or another type: a new prim (replacing the old one, if any).
                None => self.put(table, &entry.path, entry.ty, None),
            }
        }
    }

    /// Puts a new prim of type `ty` at `path` (all dirty, queued), replacing what was there.
    fn put(
        &self,
        table: &mut Table,
        path: &Path,
        ty: Token,
        source: Option<Arc<dyn SceneDelegate>>,
    ) {
        let prim = self.create(ty, path);
        if let Some((_, synced)) = &prim
            && synced.dirty != 0
        {
            table.dirty[synced.prim.pass()].push(path.clone());
        }
        let prim = prim.map(|(class, synced)| (class, Mutex::new(synced)));
        if !table.entries.contains_key(path) {
            table.insert_new(path);
        }
        if let Some(known) = table.entries.get_mut(path) {
            known.ty = ty;
            known.prim = prim;
            known.source = source;
        }
    }

    fn removed(&self, table: &mut Table, entries: &[RemovedEntry]) {
        for entry in entries {
            if entry.path.is_root() {
                *table = Table::default();
                continue;
            }
            table.remove_subtree(&entry.path);
        }
    }

    fn dirtied(&self, table: &mut Table, entries: &[DirtiedEntry]) {
        // A batch commonly dirties many prims of one type alike (a mark of every rprim, an
        // edit above a subtree): equal locators on the same class and type translate once.
        let mut bits_of = LastAnswer::new();
        for entry in entries {
            let Some(Entry {
                ty,
                prim: Some((class, _)),
                ..
            }) = table.entries.get(&entry.path)
            else {
                continue;
            };
            let bits = bits_of.get((*class, *ty, &entry.locators), |&(class, ty, locators)| {
                self.translator.locators_to_bits(class, ty, locators)
            });
            table.mark(&entry.path, bits);
        }
    }
}

impl Table {
    /// Adds a typeless entry for a path not known yet, and for its unknown ancestors, each
    /// linked into its parent's child list.
    fn insert_new(&mut self, path: &Path) {
        let mut missing = vec![path.clone()];
        while let Some(parent) = missing.last().and_then(Path::parent)
            && !self.entries.contains_key(parent)
        {
            missing.push(parent.clone());
        }
        for new in missing.into_iter().rev() {
            let mut links = Links::default();
            if let Some(parent) = new.parent().and_then(|p| self.entries.get_mut(p)) {
                links.next = parent.links.first_child.replace(new.clone());
            }
            if let Some(next) = links.next.as_ref().and_then(|n| self.entries.get_mut(n)) {
                next.links.previous = Some(new.clone());
            }
            let entry = Entry {
                ty: Token::empty(),
                prim: None,
                source: None,
                links,
            };
            self.entries.insert(new, entry);
        }
    }

    /// Drops the prim at `path` alone: an entry with children stays, typeless, for them.
    fn remove_one(&mut self, path: &Path) {
        match self.entries.get_mut(path) {
            Some(entry) if entry.links.first_child.is_some() => {
                entry.ty = Token::empty();
                entry.prim = None;
                entry.source = None;
            }
            Some(_) => self.remove_subtree(path),
            None => {}
        }
    }

    /// Drops the entry at `path` and every entry below it: O(subtree).
    fn remove_subtree(&mut self, path: &Path) {
        let Some(top) = self.entries.remove(path) else {
            return;
        };
        let Links { previous, next, .. } = &top.links;
        match previous.as_ref().and_then(|p| self.entries.get_mut(p)) {
            Some(previous) => previous.links.next = next.clone(),
            None => {
                if let Some(parent) = path.parent().and_then(|p| self.entries.get_mut(p)) {
                    parent.links.first_child = next.clone();
                }
            }
        }
        if let Some(next) = next.as_ref().and_then(|n| self.entries.get_mut(n)) {
            next.links.previous = previous.clone();
        }
        let mut child = top.links.first_child;
        let mut stack: Vec<Path> = Vec::new();
        loop {
            while let Some(current) = child {
                child = self
                    .entries
                    .get(&current)
                    .and_then(|e| e.links.next.clone());
                stack.push(current);
            }
            let Some(below) = stack.pop() else {
                break;
            };
            child = self
                .entries
                .remove(&below)
                .and_then(|e| e.links.first_child);
        }
    }

    /// Adds `bits` to the prim at `path`, queueing it for the next sync if it was clean.
    fn mark(&mut self, path: &Path, bits: u32) {
        if bits == 0 {
            return;
        }
        let Some((_, state)) = self.entries.get_mut(path).and_then(|e| e.prim.as_mut()) else {
            return;
        };
        let state = state
            .get_mut()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let was_clean = state.dirty == 0;
        state.dirty |= bits;
        if was_clean {
            let pass = state.prim.pass();
            self.dirty[pass].push(path.clone());
        }
    }
}

impl SceneIndexObserver for Observer {
    fn prims_added(&self, _sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        if let Some(inner) = self.inner.upgrade() {
            inner.submit(Change::Added(entries));
        }
    }

    fn prims_removed(&self, _sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        if let Some(inner) = self.inner.upgrade() {
            inner.submit(Change::Removed(entries));
        }
    }

    fn prims_dirtied(&self, _sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        if let Some(inner) = self.inner.upgrade() {
            inner.submit(Change::Dirtied(entries));
        }
    }
}

impl BackRenderIndex {
    /// Observes `scene` (the terminal scene index of a pipeline) for `delegate`; prims the scene
    /// already holds are inserted now.
    pub fn new(
        scene: SceneIndexHandle,
        delegate: Arc<dyn RenderDelegate>,
        translator: Arc<DirtyBitsTranslator>,
    ) -> BackRenderIndex {
        let mut classes = FxHashMap::default();
        for ty in delegate.supported_rprim_types() {
            classes.insert(ty, PrimClass::Rprim);
        }
        for ty in delegate.supported_sprim_types() {
            let class = if ty == hydra_core::tokens::tokens().instancer {
                PrimClass::Instancer
            } else {
                PrimClass::Sprim
            };
            classes.insert(ty, class);
        }
        for ty in delegate.supported_bprim_types() {
            classes.insert(ty, PrimClass::Bprim);
        }
        let inner = Arc::new(Inner {
            scene: scene.clone(),
            delegate,
            translator,
            classes,
            table: Mutex::new(Table::default()),
            deferred: Mutex::new(Vec::new()),
            has_deferred: AtomicBool::new(false),
        });
        let observer: Arc<dyn SceneIndexObserver> = Arc::new(Observer {
            inner: Arc::downgrade(&inner),
        });
        scene.add_observer(&observer);
        let existing: Vec<AddedEntry> =
            hydra_core::scene_index::PrimView::new(scene.as_ref(), Path::root())
                .map(|path| AddedEntry {
                    ty: scene.prim(&path).ty,
                    path,
                })
                .collect();
        inner.submit(Change::Added(&existing));
        BackRenderIndex { inner, observer }
    }

    /// A scene delegate over the observed scene index, as prims sync from (they get one made
    /// for their own prim: [`SceneIndexAdapterSceneDelegate::for_prim`]).
    pub fn scene_delegate(&self) -> SceneIndexAdapterSceneDelegate<'_> {
        SceneIndexAdapterSceneDelegate::new(self.inner.scene.as_ref())
    }

    /// The input for prims inserted with emulation off (see [`DirectSink`]): a front render
    /// index built on it hands its prims and bits straight here, and each such prim syncs from
    /// its own legacy `SceneDelegate`, beside the prims of the observed scene index.
    pub fn direct_sink(&self) -> Arc<dyn DirectSink> {
        Arc::new(DirectInput {
            inner: self.inner.clone(),
        })
    }

    /// The observer registered on the scene index (kept alive by the index).
    pub fn observer(&self) -> &Arc<dyn SceneIndexObserver> {
        &self.observer
    }

    /// The type and, if it has a prim, the class of `id`.
    pub fn prim_type(&self, id: &Path) -> Option<(Token, Option<PrimClass>)> {
        self.inner
            .table()
            .entries
            .get(id)
            .map(|e| (e.ty, e.prim.as_ref().map(|(class, _)| *class)))
    }

    /// Number of prims (supported types only).
    pub fn prim_count(&self) -> usize {
        self.inner
            .table()
            .entries
            .values()
            .filter(|e| e.prim.is_some())
            .count()
    }

    /// The pending dirty bits of `id`.
    pub fn dirty_bits(&self, id: &Path) -> Option<u32> {
        self.inner
            .table()
            .entries
            .get(id)
            .map(|e| e.prim.as_ref().map_or(0, |(_, state)| lock(state).dirty))
    }

    /// Syncs every dirty prim in parallel (sprims, then bprims, then rprims) and clears the bits.
    ///
    /// Each worker finds its prim in the table itself: no pass over the table, no moving prims
    /// in and out of it, so the only serial work is clearing the queues. A prim whose sync
    /// panics is reported in [`SyncStats::failed`], keeps its bits and stays queued; it blocks
    /// nothing: the rest of its pass and the later passes sync as usual.
    #[doc(alias = "SyncAll")]
    pub fn sync_all(&self) -> SyncStats {
        let scene = self.inner.scene.as_ref();
        let mut table = self.inner.table();
        let mut synced = [0; 3];
        let mut failed = Vec::new();
        for (pass, count) in synced.iter_mut().enumerate() {
            let shared: &Table = &table;
            let outcomes: Vec<Outcome> = shared.dirty[pass]
                .par_iter()
                .map(|id| sync_one(scene, shared, id, pass))
                .filter(|outcome| !matches!(outcome, Outcome::Skipped))
                .collect();
            let mut requeued = Vec::new();
            for outcome in outcomes {
                match outcome {
                    Outcome::Synced => *count += 1,
                    Outcome::Failed(failure) => {
                        requeued.push(failure.id.clone());
                        failed.push(failure);
                    }
                    Outcome::Skipped => {}
                }
            }
            table.dirty[pass] = requeued;
        }
        self.inner.catch_up(&mut table);
        let [sprims, bprims, rprims] = synced;
        SyncStats {
            rprims,
            sprims,
            bprims,
            failed,
        }
    }
}

/// Syncs the prim at `id` in sync pass `pass` if it is still there, still dirty and of that
/// pass (a queued path may have been removed, retyped, or queued twice). A panic in the render
/// delegate is caught: the prim keeps its bits.
fn sync_one(scene: &dyn SceneIndex, table: &Table, id: &Path, pass: usize) -> Outcome {
    let Some(entry) = table.entries.get(id) else {
        return Outcome::Skipped;
    };
    let Some((_, state)) = &entry.prim else {
        return Outcome::Skipped;
    };
    let mut state = lock(state);
    if state.dirty == 0 || state.prim.pass() != pass {
        return Outcome::Skipped;
    }
    let scoped;
    let delegate: &dyn SceneDelegate = match &entry.source {
        Some(direct) => direct.as_ref(),
        None => {
            scoped = SceneIndexAdapterSceneDelegate::for_prim(scene, id);
            &scoped
        }
    };
    let bits = state.dirty;
    // The render delegate may clear the bits it handled; what it leaves is not kept, as in
    // Hydra (a sync cleans the prim), so it works on a copy.
    let scratch = bits;
    let result = catch_unwind(AssertUnwindSafe(|| match &mut state.prim {
        BackPrim::Rprim(prim) => {
            let mut rprim_bits = RprimDirtyBits::from_bits_retain(scratch);
            prim.sync(delegate, id, &mut rprim_bits);
        }
        BackPrim::Sprim(prim) => {
            prim.sync(delegate, id, &mut SprimDirtyBits::from_bits_retain(scratch));
        }
        BackPrim::Bprim(prim) => {
            prim.sync(delegate, id, &mut BprimDirtyBits::from_bits_retain(scratch));
        }
    }));
    match result {
        Ok(()) => {
            state.dirty = 0;
            Outcome::Synced
        }
        Err(panic) => Outcome::Failed(SyncFailure {
            id: id.clone(),
            bits,
            message: panic_message(panic.as_ref()),
        }),
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use proptest::prelude::*;

    use super::*;

    /// Paths of a small tree, three levels below `/`, two names a level.
    fn path(index: u8) -> Path {
        let mut path = Path::root();
        for level in 0..=(index % 3) {
            let name = if (index >> (level + 2)) & 1 == 0 {
                "a"
            } else {
                "b"
            };
            path = path.append_child(Token::new(name)).unwrap();
        }
        path
    }

    fn known(table: &Table) -> BTreeSet<Path> {
        table.entries.keys().cloned().collect()
    }

    /// Every path reachable from `/`'s (or each top entry's) child lists.
    fn linked(table: &Table) -> BTreeSet<Path> {
        let mut out = BTreeSet::new();
        let mut stack: Vec<Path> = table
            .entries
            .keys()
            .filter(|p| {
                p.parent()
                    .is_none_or(|parent| !table.entries.contains_key(parent))
            })
            .cloned()
            .collect();
        while let Some(current) = stack.pop() {
            let mut child = table.entries[&current].links.first_child.clone();
            out.insert(current);
            while let Some(c) = child {
                child = table.entries[&c].links.next.clone();
                stack.push(c);
            }
        }
        out
    }

    proptest! {
        /// Random inserts and subtree removals against a naive model: the known paths are the
        /// inserted ones and their ancestors, less removed subtrees, and the child lists reach
        /// exactly them.
        #[test]
        fn subtree_links_agree_with_a_naive_model(
            edits in proptest::collection::vec((any::<bool>(), 0u8..32), 1..60)
        ) {
            let mut table = Table::default();
            let mut model: BTreeSet<Path> = BTreeSet::new();
            for (insert, index) in edits {
                let target = path(index);
                if insert {
                    if !table.entries.contains_key(&target) {
                        table.insert_new(&target);
                    }
                    model.extend(target.ancestors());
                } else {
                    table.remove_subtree(&target);
                    model.retain(|p| !p.has_prefix(&target));
                }
                prop_assert_eq!(known(&table), model.clone());
                prop_assert_eq!(linked(&table), model.clone());
            }
        }
    }
}
