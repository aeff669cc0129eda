//! The scene index holding the prims inserted through the legacy render index.
//!
//! Built on [`RetainedSceneIndex`]: each prim's data is its [`LegacyPrimDataSource`], optionally
//! under a **native container** that wins where it has data (incremental porting: a delegate
//! that already serves, say, `xform` and `primvars` as data sources overlays them here, and the
//! rest still comes from its `SceneDelegate` methods). Removal is sparse, as in Hydra: a prim
//! with children is resynced to the empty type (its children stay); a childless prim is
//! removed. Dirtying first drops the legacy caches the locators cover.
//!
//! **Held Added notices.** Between [`hold_added`](LegacyPrimSceneIndex::hold_added) and the
//! matching [`release_added`](LegacyPrimSceneIndex::release_added) (the render index's batch;
//! they nest) prims added one by one are in the scene at once but announced together, in one
//! Added notice, when the outermost batch ends or before the index sends anything else
//! (so observers see changes in the order they were made). A batch of inserts then costs one
//! notice instead of one per prim; the notice batching scene index after this one would have
//! consolidated them anyway.

use std::collections::hash_map::Entry;

use hydra_core::data_source::overlay::OverlayContainer;
use hydra_core::data_source::{ContainerHandle, Names};
use hydra_core::legacy::{PrimClass, SceneDelegate};
use hydra_core::locator_set::LocatorSet;
use hydra_core::memo::LastAnswer;
use hydra_core::path::Path;
use hydra_core::path_table::PathMap;
use hydra_core::scene_index::{
    DirtiedEntry, HeldAdded, NoticeSender, Prim, PrimEntry, RetainedSceneIndex,
    RetainedSceneIndexError, SceneIndex,
};
use hydra_core::sync::{Arc, Mutex, RwLock, lock, read, write};
use hydra_core::token::Token;

use crate::data_source::LegacyPrimDataSource;

/// One prim to add: id, type, class, delegate, and an optional native container laid over the
/// legacy data source.
pub struct LegacyPrim {
    /// The prim's id (path).
    pub id: Path,
    /// Its type.
    pub ty: Token,
    /// Its class.
    pub class: PrimClass,
    /// The delegate serving it.
    pub delegate: Arc<dyn SceneDelegate>,
    /// Already-ported data that wins over the delegate's.
    pub native: Option<ContainerHandle>,
}

/// The legacy prims as a scene index; see the module docs.
pub struct LegacyPrimSceneIndex {
    retained: Arc<RetainedSceneIndex>,
    legacy: RwLock<PathMap<Arc<LegacyPrimDataSource>>>,
    held: Mutex<Held>,
}

/// Added entries held during a batch, and how deep the batches are nested.
#[derive(Default)]
struct Held {
    depth: usize,
    added: HeldAdded,
}

impl LegacyPrimSceneIndex {
    /// An empty legacy scene.
    pub fn new() -> Arc<LegacyPrimSceneIndex> {
        Arc::new(LegacyPrimSceneIndex {
            retained: RetainedSceneIndex::new(),
            legacy: RwLock::default(),
            held: Mutex::default(),
        })
    }

    /// Opens a (nested) batch: Added notices of prims added one by one are held until the
    /// outermost batch ends (see the module docs).
    pub fn hold_added(&self) {
        lock(&self.held).depth += 1;
    }

    /// Closes a batch; closing the outermost one sends the held Added notice. An unmatched
    /// release does nothing.
    pub fn release_added(&self) {
        {
            let mut held = lock(&self.held);
            if held.depth == 0 {
                return;
            }
            held.depth -= 1;
            if held.depth > 0 {
                return;
            }
        }
        self.send_held();
    }

    /// Sends what is held now, before another notice of this index (batches stay open).
    fn send_held(&self) {
        let mut added = std::mem::take(&mut lock(&self.held).added);
        if !added.is_empty() {
            self.retained.send_held(&mut added);
        }
    }

    /// Adds (or resyncs) legacy prims. Nothing is asked of the delegates. Sends one Added batch.
    pub fn add_legacy_prims(&self, prims: Vec<LegacyPrim>) {
        self.send_held();
        let entries: Vec<PrimEntry> = {
            let mut legacy = write(&self.legacy);
            prims
                .into_iter()
                .map(|prim| Self::entry(&mut legacy, prim))
                .collect()
        };
        self.retained.add_prims(entries);
    }

    /// Adds (or resyncs) one legacy prim, as [`add_legacy_prims`](Self::add_legacy_prims)
    /// without the batch's allocations (the render index inserts prims one by one); in a
    /// batch its Added notice is held (see the module docs).
    pub fn add_legacy_prim(&self, prim: LegacyPrim) {
        let entry = Self::entry(&mut write(&self.legacy), prim);
        self.add_entry(entry);
    }

    /// Adds a legacy prim where there is none, as [`add_legacy_prim`](Self::add_legacy_prim);
    /// gives it back, adding nothing, if a legacy prim is at its id already. The check and
    /// the add are one step (the render index's insert).
    pub fn add_new_legacy_prim(&self, prim: LegacyPrim) -> Result<(), LegacyPrim> {
        let entry = {
            let mut legacy = write(&self.legacy);
            // One lookup for the check and the insert.
            let Entry::Vacant(slot) = legacy.entry(prim.id.clone()) else {
                return Err(prim);
            };
            let (data, entry) = Self::build(prim);
            slot.insert(data);
            entry
        };
        self.add_entry(entry);
        Ok(())
    }

    /// Adds one prim's entry to the scene, its Added notice held in a batch.
    fn add_entry(&self, entry: PrimEntry) {
        let mut held = lock(&self.held);
        if held.depth > 0 {
            self.retained.add_prim_held(entry, &mut held.added);
        } else {
            drop(held);
            self.retained.add_prim(entry);
        }
    }

    /// Records `prim`'s data source in `legacy` and returns its entry.
    fn entry(legacy: &mut PathMap<Arc<LegacyPrimDataSource>>, prim: LegacyPrim) -> PrimEntry {
        let id = prim.id.clone();
        let (data, entry) = Self::build(prim);
        legacy.insert(id, data);
        entry
    }

    /// `prim`'s data source and its entry in the scene (the data source under its native
    /// container, if it has one).
    fn build(prim: LegacyPrim) -> (Arc<LegacyPrimDataSource>, PrimEntry) {
        let data = LegacyPrimDataSource::new(prim.id.clone(), prim.ty, prim.class, prim.delegate);
        let as_container: ContainerHandle = data.clone();
        let container = match prim.native {
            Some(native) => OverlayContainer::handle([native, as_container]),
            None => as_container,
        };
        (data, PrimEntry::new(prim.id, prim.ty, Some(container)))
    }

    /// Removes legacy prims sparsely (see the module docs).
    pub fn remove_legacy_prims(&self, ids: Vec<Path>) -> Result<(), RetainedSceneIndexError> {
        self.send_held();
        let mut typeless = Vec::new();
        let mut removed = Vec::new();
        for id in ids {
            if !self.retained.contains(&id) {
                return Err(RetainedSceneIndexError::NotFound { path: id });
            }
            if self.retained.child_prim_names(&id).is_empty() {
                removed.push(id);
            } else {
                typeless.push(PrimEntry::new(id, Token::empty(), None));
            }
        }
        {
            let mut legacy = write(&self.legacy);
            for id in removed.iter().chain(typeless.iter().map(|e| &e.path)) {
                legacy.remove(id);
            }
        }
        if !removed.is_empty() {
            self.retained.remove_prims(removed)?;
        }
        if !typeless.is_empty() {
            self.retained.add_prims(typeless);
        }
        Ok(())
    }

    /// Announces changed data, dropping the legacy caches the locators cover first.
    pub fn dirty_legacy_prims(
        &self,
        entries: Vec<DirtiedEntry>,
    ) -> Result<(), RetainedSceneIndexError> {
        self.send_held();
        {
            let legacy = read(&self.legacy);
            let mut invalidates = LastAnswer::new();
            for entry in &entries {
                if invalidates.get(&entry.locators, |locators| {
                    LegacyPrimDataSource::invalidates(locators)
                }) && let Some(data) = legacy.get(&entry.path)
                {
                    data.drop_primvar_descriptors();
                }
            }
        }
        self.retained.dirty_prims(entries)
    }

    /// Replaces the ported (native) data of the legacy prim at `id` (`None`: nothing ported
    /// any more, the delegate serves everything) and dirties only `locators`: editing a
    /// ported field re-syncs that field, not the prim. The legacy caches the locators cover
    /// are dropped too, since a field the native data no longer serves falls back to them.
    pub fn set_ported_data(
        &self,
        id: &Path,
        native: Option<ContainerHandle>,
        locators: LocatorSet,
    ) -> Result<(), RetainedSceneIndexError> {
        let Some(data) = read(&self.legacy).get(id).cloned() else {
            return Err(RetainedSceneIndexError::NotFound { path: id.clone() });
        };
        self.send_held();
        data.invalidate(&locators);
        let as_container: ContainerHandle = data;
        let container = match native {
            Some(native) => OverlayContainer::handle([native, as_container]),
            None => as_container,
        };
        self.retained.set_prim_data(id, Some(container), locators)
    }

    /// The class and type of the legacy prim at `id`.
    pub fn class_and_type(&self, id: &Path) -> Option<(PrimClass, Token)> {
        read(&self.legacy).get(id).map(|data| data.class_and_type())
    }

    /// Number of legacy prims.
    pub fn len(&self) -> usize {
        read(&self.legacy).len()
    }

    /// True when there are no legacy prims.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The ids and types of the legacy prims of `class`, in no particular order.
    pub fn legacy_prims_of(&self, class: PrimClass) -> Vec<(Path, Token)> {
        let legacy = read(&self.legacy);
        // Sized for all: most prims of a render index are rprims, the class most asked for.
        let mut prims = Vec::with_capacity(legacy.len());
        prims.extend(legacy.iter().filter_map(|(id, data)| {
            let (found, ty) = data.class_and_type();
            (found == class).then(|| (id.clone(), ty))
        }));
        prims
    }

    /// True if a legacy prim is at `id`.
    pub fn contains_legacy_prim(&self, id: &Path) -> bool {
        read(&self.legacy).contains_key(id)
    }

    /// The delegate serving `id`, if it is a legacy prim.
    pub fn delegate(&self, id: &Path) -> Option<Arc<dyn SceneDelegate>> {
        read(&self.legacy)
            .get(id)
            .map(|data| data.delegate().clone())
    }
}

impl SceneIndex for LegacyPrimSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        self.retained.prim(path)
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        self.retained.child_prim_names(path)
    }

    fn notice_sender(&self) -> &NoticeSender {
        self.retained.notice_sender()
    }
}
