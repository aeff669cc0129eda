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
//! [`RenderIndex::sync_all`] syncs every dirty prim on the rayon pool it is called from: sprims
//! (cameras, lights, materials, instancers) first, then bprims, then rprims, as Hydra does, each
//! through the [`SceneIndexAdapterSceneDelegate`]; bits are cleared after sync.
//! The index keeps the set of dirty paths, so a sync costs what is dirty, not the scene's size.

use std::collections::BTreeSet;

use hydra_core::legacy::{DirtyBitsTranslator, PrimClass, RprimDirtyBits, SceneDelegate};
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::scene_index::{
    AddedEntry, DirtiedEntry, RemovedEntry, SceneIndex, SceneIndexHandle, SceneIndexObserver,
};
use hydra_core::sync::{Arc, Mutex, Weak, lock};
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

struct Entry {
    ty: Token,
    /// The prim and its class, if the render delegate supports the type.
    prim: Option<(PrimClass, BackPrim)>,
    dirty: u32,
}

#[derive(Default)]
struct Table {
    entries: FxHashMap<Path, Entry>,
    /// Every known path, sorted: a subtree is a contiguous range.
    paths: BTreeSet<Path>,
    /// Paths whose bits went from clean to dirty since the last sync (a path may repeat after a
    /// type change; a removed one is skipped): a sync costs what is dirty, not the scene's size.
    dirty: Vec<Path>,
}

struct Inner {
    scene: SceneIndexHandle,
    delegate: Arc<dyn RenderDelegate>,
    translator: Arc<DirtyBitsTranslator>,
    classes: FxHashMap<Token, PrimClass>,
    table: Mutex<Table>,
}

/// What one [`RenderIndex::sync_all`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SyncStats {
    /// Rprims synced.
    pub rprims: usize,
    /// Sprims (and instancers) synced.
    pub sprims: usize,
    /// Bprims synced.
    pub bprims: usize,
}

/// The back render index; see the module docs.
pub struct RenderIndex {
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

    fn create(&self, ty: Token, id: &Path) -> Option<(PrimClass, BackPrim)> {
        let class = *self.classes.get(&ty)?;
        let prim = match class {
            PrimClass::Rprim => BackPrim::Rprim(self.delegate.create_rprim(ty, id)),
            PrimClass::Sprim | PrimClass::Instancer => {
                BackPrim::Sprim(self.delegate.create_sprim(ty, id))
            }
            PrimClass::Bprim => BackPrim::Bprim(self.delegate.create_bprim(ty, id)),
        };
        Some((class, prim))
    }

    fn added(&self, entries: &[AddedEntry]) {
        let mut table = lock(&self.table);
        for entry in entries {
            let resync = table
                .entries
                .get(&entry.path)
                .is_some_and(|known| known.ty == entry.ty);
            if resync {
                let all = table.entries[&entry.path]
                    .prim
                    .as_ref()
                    .map(|(class, _)| self.all_dirty(*class, entry.ty));
                if let (Some(all), Some(known)) = (all, table.entries.get_mut(&entry.path)) {
                    let was_clean = known.dirty == 0;
                    known.dirty |= all;
                    if was_clean && all != 0 {
                        table.dirty.push(entry.path.clone());
                    }
                }
                continue;
            }
            let prim = self.create(entry.ty, &entry.path);
            let dirty = prim
                .as_ref()
                .map_or(0, |(class, _)| self.all_dirty(*class, entry.ty));
            table.entries.insert(
                entry.path.clone(),
                Entry {
                    ty: entry.ty,
                    prim,
                    dirty,
                },
            );
            table.paths.insert(entry.path.clone());
            if dirty != 0 {
                table.dirty.push(entry.path.clone());
            }
        }
    }

    fn removed(&self, entries: &[RemovedEntry]) {
        let mut table = lock(&self.table);
        for entry in entries {
            if entry.path.is_root() {
                *table = Table::default();
                continue;
            }
            let doomed: Vec<Path> = table
                .paths
                .range(entry.path.clone()..)
                .take_while(|p| p.has_prefix(&entry.path))
                .cloned()
                .collect();
            for path in doomed {
                table.paths.remove(&path);
                table.entries.remove(&path);
            }
        }
    }

    fn dirtied(&self, entries: &[DirtiedEntry]) {
        let mut table = lock(&self.table);
        for entry in entries {
            let Some(known) = table.entries.get_mut(&entry.path) else {
                continue;
            };
            let Some((class, _)) = &known.prim else {
                continue;
            };
            let bits = self
                .translator
                .locators_to_bits(*class, known.ty, &entry.locators);
            if bits != 0 {
                let was_clean = known.dirty == 0;
                known.dirty |= bits;
                if was_clean {
                    table.dirty.push(entry.path.clone());
                }
            }
        }
    }
}

impl SceneIndexObserver for Observer {
    fn prims_added(&self, _sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        if let Some(inner) = self.inner.upgrade() {
            inner.added(entries);
        }
    }

    fn prims_removed(&self, _sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        if let Some(inner) = self.inner.upgrade() {
            inner.removed(entries);
        }
    }

    fn prims_dirtied(&self, _sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        if let Some(inner) = self.inner.upgrade() {
            inner.dirtied(entries);
        }
    }
}

impl RenderIndex {
    /// Observes `scene` (the terminal scene index of a pipeline) for `delegate`; prims the scene
    /// already holds are inserted now.
    pub fn new(
        scene: SceneIndexHandle,
        delegate: Arc<dyn RenderDelegate>,
        translator: Arc<DirtyBitsTranslator>,
    ) -> RenderIndex {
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
        inner.added(&existing);
        RenderIndex { inner, observer }
    }

    /// A scene delegate over the observed scene index, as prims sync from (they get one made
    /// for their own prim: [`SceneIndexAdapterSceneDelegate::for_prim`]).
    pub fn scene_delegate(&self) -> SceneIndexAdapterSceneDelegate<'_> {
        SceneIndexAdapterSceneDelegate::new(self.inner.scene.as_ref())
    }

    /// The observer registered on the scene index (kept alive by the index).
    pub fn observer(&self) -> &Arc<dyn SceneIndexObserver> {
        &self.observer
    }

    /// The type and, if it has a prim, the class of `id`.
    pub fn prim_type(&self, id: &Path) -> Option<(Token, Option<PrimClass>)> {
        lock(&self.inner.table)
            .entries
            .get(id)
            .map(|e| (e.ty, e.prim.as_ref().map(|(class, _)| *class)))
    }

    /// Number of prims (supported types only).
    pub fn prim_count(&self) -> usize {
        lock(&self.inner.table)
            .entries
            .values()
            .filter(|e| e.prim.is_some())
            .count()
    }

    /// The pending dirty bits of `id`.
    pub fn dirty_bits(&self, id: &Path) -> Option<u32> {
        lock(&self.inner.table).entries.get(id).map(|e| e.dirty)
    }

    /// Syncs every dirty prim in parallel (sprims, then bprims, then rprims) and clears the bits.
    pub fn sync_all(&self) -> SyncStats {
        let scene = self.inner.scene.as_ref();
        let mut table = lock(&self.inner.table);
        let pending = std::mem::take(&mut table.dirty);
        let mut dirty: Vec<(Path, Entry)> = pending
            .into_iter()
            .filter_map(|path| table.entries.remove(&path).map(|entry| (path, entry)))
            .collect();
        let mut stats = SyncStats::default();
        for pass in 0..3 {
            let batch: Vec<&mut (Path, Entry)> = dirty
                .iter_mut()
                .filter(|(_, e)| match &e.prim {
                    Some((_, BackPrim::Sprim(_))) => pass == 0,
                    Some((_, BackPrim::Bprim(_))) => pass == 1,
                    Some((_, BackPrim::Rprim(_))) => pass == 2,
                    None => false,
                })
                .collect();
            match pass {
                0 => stats.sprims = batch.len(),
                1 => stats.bprims = batch.len(),
                _ => stats.rprims = batch.len(),
            }
            batch.into_par_iter().for_each(|(id, entry)| {
                let scoped = SceneIndexAdapterSceneDelegate::for_prim(scene, id);
                let delegate: &dyn SceneDelegate = &scoped;
                let mut bits = entry.dirty;
                match &mut entry.prim {
                    Some((_, BackPrim::Rprim(prim))) => {
                        let mut rprim_bits = RprimDirtyBits::from_bits_retain(bits);
                        prim.sync(delegate, id, &mut rprim_bits);
                    }
                    Some((_, BackPrim::Sprim(prim))) => prim.sync(delegate, id, &mut bits),
                    Some((_, BackPrim::Bprim(prim))) => prim.sync(delegate, id, &mut bits),
                    None => {}
                }
                entry.dirty = 0;
            });
        }
        for (path, entry) in dirty {
            table.entries.insert(path, entry);
        }
        stats
    }
}
