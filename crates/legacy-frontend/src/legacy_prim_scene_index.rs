//! The scene index holding the prims inserted through the legacy render index.
//!
//! Built on [`RetainedSceneIndex`]: each prim's data is its [`LegacyPrimDataSource`], optionally
//! under a **native container** that wins where it has data (incremental porting: a delegate
//! that already serves, say, `xform` and `primvars` as data sources overlays them here, and the
//! rest still comes from its `SceneDelegate` methods). Removal is sparse, as in Hydra: a prim
//! with children is resynced to the empty type (its children stay); a childless prim is
//! removed. Dirtying first drops the legacy caches the locators cover.

use hydra_core::data_source::overlay::OverlayContainer;
use hydra_core::data_source::{ContainerHandle, Names};
use hydra_core::legacy::{PrimClass, SceneDelegate};
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::scene_index::{
    DirtiedEntry, NoticeSender, Prim, PrimEntry, RetainedSceneIndex, RetainedSceneIndexError,
    SceneIndex,
};
use hydra_core::sync::{Arc, RwLock, read, write};
use hydra_core::token::Token;
use rustc_hash::FxHashMap;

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
    legacy: RwLock<FxHashMap<Path, Arc<LegacyPrimDataSource>>>,
}

impl LegacyPrimSceneIndex {
    /// An empty legacy scene.
    pub fn new() -> Arc<LegacyPrimSceneIndex> {
        Arc::new(LegacyPrimSceneIndex {
            retained: RetainedSceneIndex::new(),
            legacy: RwLock::default(),
        })
    }

    /// Adds (or resyncs) legacy prims. Nothing is asked of the delegates. Sends one Added batch.
    pub fn add_legacy_prims(&self, prims: Vec<LegacyPrim>) {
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
    /// without the batch's allocations (the render index inserts prims one by one).
    pub fn add_legacy_prim(&self, prim: LegacyPrim) {
        let entry = Self::entry(&mut write(&self.legacy), prim);
        self.retained.add_prim(entry);
    }

    /// Records `prim`'s data source in `legacy` and returns its entry.
    fn entry(
        legacy: &mut FxHashMap<Path, Arc<LegacyPrimDataSource>>,
        prim: LegacyPrim,
    ) -> PrimEntry {
        let data = LegacyPrimDataSource::new(prim.id.clone(), prim.ty, prim.class, prim.delegate);
        let as_container: ContainerHandle = data.clone();
        let container = match prim.native {
            Some(native) => OverlayContainer::handle([native, as_container]),
            None => as_container,
        };
        legacy.insert(prim.id.clone(), data);
        PrimEntry::new(prim.id, prim.ty, Some(container))
    }

    /// Removes legacy prims sparsely (see the module docs).
    pub fn remove_legacy_prims(&self, ids: Vec<Path>) -> Result<(), RetainedSceneIndexError> {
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
        {
            let legacy = read(&self.legacy);
            for entry in &entries {
                if let Some(data) = legacy.get(&entry.path) {
                    data.invalidate(&entry.locators);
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
        data.invalidate(&locators);
        let as_container: ContainerHandle = data;
        let container = match native {
            Some(native) => OverlayContainer::handle([native, as_container]),
            None => as_container,
        };
        self.retained.set_prim_data(id, Some(container), locators)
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
