//! The front render index: the old insert / remove / mark-dirty API, feeding a scene index.
//!
//! `insert_rprim(type, delegate, id)` adds a prim to the [`LegacyPrimSceneIndex`] (nothing is
//! asked of the delegate); `mark_rprim_dirty(id, bits)` translates the bits to locators with the
//! shared [`DirtyBitsTranslator`] and sends them as a Dirtied notice. The scene index to consume
//! is [`FrontRenderIndex::scene_index`]: a notice batching scene index over the legacy prims, so that
//! [`begin_batch`](FrontRenderIndex::begin_batch) / [`end_batch`](FrontRenderIndex::end_batch) (nested)
//! turn bulk edits into consolidated batches.
//!
//! Bits with no schema locator (InitRepr, Varying, PrimID, ComputationPrimvarDesc, NewRepr and
//! custom bits) travel as `__dirtyBits/bit<N>` locators, so they reach a legacy render delegate
//! through the backend unchanged; a mark with no bits at all sends nothing.
//!
//! Errors are typed: an id that was never inserted, inserted twice, or marked through the wrong
//! class is refused with [`RenderIndexError`], never dropped silently.

use hydra_core::data_source::ContainerHandle;
use hydra_core::filters::notice_batching::NoticeBatchingSceneIndex;
use hydra_core::legacy::{
    DirectSink, DirtyBitsTranslator, PrimClass, RprimDirtyBits, SceneDelegate,
};
use hydra_core::locator_set::LocatorSet;
use hydra_core::memo::LastAnswer;
use hydra_core::path::Path;
use hydra_core::path_table::PathMap;
use hydra_core::scene_index::{DirtiedEntry, RetainedSceneIndexError, SceneIndexHandle};
use hydra_core::sync::{Arc, RwLock, read, write};
use hydra_core::token::Token;

use crate::legacy_prim_scene_index::{LegacyPrim, LegacyPrimSceneIndex};

/// Why the render index refused a call. Nothing was changed or sent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RenderIndexError {
    /// The id was never inserted (or was removed).
    #[error("no prim {id} was inserted in the render index")]
    NotInserted {
        /// The id.
        id: Path,
    },
    /// The id is already in the render index.
    #[error("a prim {id} is already in the render index")]
    AlreadyInserted {
        /// The id.
        id: Path,
    },
    /// The id belongs to another prim class than the call.
    #[error("{id} is a {found:?}, not a {expected:?}")]
    WrongClass {
        /// The id.
        id: Path,
        /// The class the call is for.
        expected: PrimClass,
        /// The class the prim was inserted as.
        found: PrimClass,
    },
    /// The call needs scene index emulation (ported data is native data: with emulation off
    /// there is no scene index for it to join).
    #[error("{id}: ported data needs scene index emulation, which this render index has off")]
    NeedsEmulation {
        /// The id.
        id: Path,
    },
    /// The legacy prims' scene index refused the change (its error names the paths).
    #[error(transparent)]
    Scene(RetainedSceneIndexError),
}

/// The front render index; see the module docs.
#[doc(alias = "HdRenderIndex")]
pub struct FrontRenderIndex {
    legacy: Arc<LegacyPrimSceneIndex>,
    batching: Arc<NoticeBatchingSceneIndex>,
    translator: Arc<DirtyBitsTranslator>,
    /// With emulation off, where prims and bits go instead of the legacy scene index.
    direct: Option<Direct>,
}

/// Emulation off: the sink prims and bits go to, and the inserted prims' classes and types
/// (with emulation on, the legacy scene index's prims are the table).
struct Direct {
    sink: Arc<dyn DirectSink>,
    prims: RwLock<PathMap<(PrimClass, Token)>>,
}

impl FrontRenderIndex {
    /// A render index using `translator` (share it with the backend).
    pub fn new(translator: Arc<DirtyBitsTranslator>) -> FrontRenderIndex {
        let legacy = LegacyPrimSceneIndex::new();
        let input: SceneIndexHandle = legacy.clone();
        let batching = NoticeBatchingSceneIndex::new(input);
        FrontRenderIndex {
            legacy,
            batching,
            translator,
            direct: None,
        }
    }

    /// A render index with **scene index emulation off**: prims and dirty bits go straight to
    /// `sink` (a back render index's `direct_sink()`), which syncs them from their own
    /// delegates; the scene index of [`scene_index`](Self::scene_index) stays empty. The same
    /// calls, checks and errors as with emulation on, so legacy code runs unchanged either
    /// way; ported (native) data needs emulation.
    pub fn without_emulation(
        translator: Arc<DirtyBitsTranslator>,
        sink: Arc<dyn DirectSink>,
    ) -> FrontRenderIndex {
        FrontRenderIndex {
            direct: Some(Direct {
                sink,
                prims: RwLock::default(),
            }),
            ..FrontRenderIndex::new(translator)
        }
    }

    /// True unless built [`without_emulation`](Self::without_emulation).
    pub fn is_emulated(&self) -> bool {
        self.direct.is_none()
    }

    /// The scene index presenting the inserted prims.
    pub fn scene_index(&self) -> SceneIndexHandle {
        self.batching.clone()
    }

    /// The legacy prim scene index itself (before batching).
    pub fn legacy_scene_index(&self) -> &Arc<LegacyPrimSceneIndex> {
        &self.legacy
    }

    /// The translator in use.
    pub fn translator(&self) -> &Arc<DirtyBitsTranslator> {
        &self.translator
    }

    /// Opens a (nested) notice batch.
    pub fn begin_batch(&self) {
        self.batching.begin_batch();
        self.legacy.hold_added();
    }

    /// Closes a batch; the outermost end sends the consolidated notices.
    pub fn end_batch(&self) {
        // The legacy scene index's held Added notice reaches the batching scene index as the
        // batch's last notice: consolidated with the rest, or, when nothing else is queued,
        // passed through as it is.
        self.batching.end_batch_with(|| self.legacy.release_added());
    }

    /// Number of inserted prims.
    pub fn len(&self) -> usize {
        match &self.direct {
            Some(direct) => read(&direct.prims).len(),
            None => self.legacy.len(),
        }
    }

    /// True when nothing is inserted.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The class and type `id` was inserted with.
    pub fn prim_type(&self, id: &Path) -> Option<(PrimClass, Token)> {
        match &self.direct {
            Some(direct) => read(&direct.prims).get(id).copied(),
            None => self.legacy.class_and_type(id),
        }
    }

    fn insert(
        &self,
        class: PrimClass,
        ty: Token,
        delegate: Arc<dyn SceneDelegate>,
        id: Path,
        native: Option<ContainerHandle>,
    ) -> Result<(), RenderIndexError> {
        if native.is_some() && self.direct.is_some() {
            return Err(RenderIndexError::NeedsEmulation { id });
        }
        if let Some(direct) = &self.direct {
            {
                let mut prims = write(&direct.prims);
                if prims.contains_key(&id) {
                    return Err(RenderIndexError::AlreadyInserted { id });
                }
                prims.insert(id.clone(), (class, ty));
            }
            direct.sink.insert(class, ty, &id, delegate);
            return Ok(());
        }
        self.legacy
            .add_new_legacy_prim(LegacyPrim {
                id,
                ty,
                class,
                delegate,
                native,
            })
            .map_err(|prim| RenderIndexError::AlreadyInserted { id: prim.id })
    }

    /// Inserts a prim of `class` and type `ty` served by `delegate`: what
    /// [`insert_rprim`](Self::insert_rprim), [`insert_sprim`](Self::insert_sprim),
    /// [`insert_bprim`](Self::insert_bprim) and [`insert_instancer`](Self::insert_instancer)
    /// do, chosen by `class` (for a delegate that lists its prims with their classes).
    pub fn insert_prim(
        &self,
        class: PrimClass,
        ty: Token,
        delegate: Arc<dyn SceneDelegate>,
        id: Path,
    ) -> Result<(), RenderIndexError> {
        self.insert(class, ty, delegate, id, None)
    }

    /// Inserts an rprim of type `ty` (`mesh`, `basisCurves`, ...) served by `delegate`.
    #[doc(alias = "InsertRprim")]
    pub fn insert_rprim(
        &self,
        ty: Token,
        delegate: Arc<dyn SceneDelegate>,
        id: Path,
    ) -> Result<(), RenderIndexError> {
        self.insert(PrimClass::Rprim, ty, delegate, id, None)
    }

    /// Inserts an rprim whose data is partly ported: `native` wins where it has data.
    pub fn insert_rprim_with_data(
        &self,
        ty: Token,
        delegate: Arc<dyn SceneDelegate>,
        id: Path,
        native: ContainerHandle,
    ) -> Result<(), RenderIndexError> {
        self.insert(PrimClass::Rprim, ty, delegate, id, Some(native))
    }

    /// Inserts an sprim (camera, light, material, coordSys, ...).
    #[doc(alias = "InsertSprim")]
    pub fn insert_sprim(
        &self,
        ty: Token,
        delegate: Arc<dyn SceneDelegate>,
        id: Path,
    ) -> Result<(), RenderIndexError> {
        self.insert(PrimClass::Sprim, ty, delegate, id, None)
    }

    /// Inserts a bprim (renderBuffer, renderSettings, ...).
    #[doc(alias = "InsertBprim")]
    pub fn insert_bprim(
        &self,
        ty: Token,
        delegate: Arc<dyn SceneDelegate>,
        id: Path,
    ) -> Result<(), RenderIndexError> {
        self.insert(PrimClass::Bprim, ty, delegate, id, None)
    }

    /// Inserts an instancer.
    #[doc(alias = "InsertInstancer")]
    pub fn insert_instancer(
        &self,
        delegate: Arc<dyn SceneDelegate>,
        id: Path,
    ) -> Result<(), RenderIndexError> {
        self.insert(
            PrimClass::Instancer,
            hydra_core::tokens::tokens().instancer,
            delegate,
            id,
            None,
        )
    }

    fn remove(&self, class: PrimClass, id: &Path) -> Result<(), RenderIndexError> {
        self.check(class, id)?;
        if let Some(direct) = &self.direct {
            write(&direct.prims).remove(id);
            direct.sink.remove(id);
            return Ok(());
        }
        self.legacy
            .remove_legacy_prims(vec![id.clone()])
            .map_err(RenderIndexError::from)
    }

    /// Removes an rprim (sparsely: prims below it stay).
    #[doc(alias = "RemoveRprim")]
    pub fn remove_rprim(&self, id: &Path) -> Result<(), RenderIndexError> {
        self.remove(PrimClass::Rprim, id)
    }

    /// Removes an sprim.
    #[doc(alias = "RemoveSprim")]
    pub fn remove_sprim(&self, id: &Path) -> Result<(), RenderIndexError> {
        self.remove(PrimClass::Sprim, id)
    }

    /// Removes a bprim.
    #[doc(alias = "RemoveBprim")]
    pub fn remove_bprim(&self, id: &Path) -> Result<(), RenderIndexError> {
        self.remove(PrimClass::Bprim, id)
    }

    /// Removes an instancer (sparsely too; Hydra removes an instancer's whole subtree, which
    /// the other classes do not).
    #[doc(alias = "RemoveInstancer")]
    pub fn remove_instancer(&self, id: &Path) -> Result<(), RenderIndexError> {
        self.remove(PrimClass::Instancer, id)
    }

    fn check(&self, class: PrimClass, id: &Path) -> Result<Token, RenderIndexError> {
        match self.prim_type(id) {
            None => Err(RenderIndexError::NotInserted { id: id.clone() }),
            Some((found, _)) if found != class => Err(RenderIndexError::WrongClass {
                id: id.clone(),
                expected: class,
                found,
            }),
            Some((_, ty)) => Ok(ty),
        }
    }

    fn mark(&self, class: PrimClass, id: &Path, bits: u32) -> Result<(), RenderIndexError> {
        let ty = self.check(class, id)?;
        if let Some(direct) = &self.direct {
            direct.sink.mark_dirty(id, bits);
            return Ok(());
        }
        let locators = self.translator.bits_to_locators(class, ty, bits);
        if locators.is_empty() {
            return Ok(());
        }
        self.legacy
            .dirty_legacy_prims(vec![DirtiedEntry {
                path: id.clone(),
                locators,
            }])
            .map_err(RenderIndexError::from)
    }

    /// Marks an rprim dirty.
    #[doc(alias = "MarkRprimDirty")]
    pub fn mark_rprim_dirty(
        &self,
        id: &Path,
        bits: RprimDirtyBits,
    ) -> Result<(), RenderIndexError> {
        self.mark(PrimClass::Rprim, id, bits.bits())
    }

    /// Marks an sprim dirty with its class's bits (camera, light, material, ... bits).
    #[doc(alias = "MarkSprimDirty")]
    pub fn mark_sprim_dirty(&self, id: &Path, bits: u32) -> Result<(), RenderIndexError> {
        self.mark(PrimClass::Sprim, id, bits)
    }

    /// Marks a bprim dirty.
    #[doc(alias = "MarkBprimDirty")]
    pub fn mark_bprim_dirty(&self, id: &Path, bits: u32) -> Result<(), RenderIndexError> {
        self.mark(PrimClass::Bprim, id, bits)
    }

    /// Marks an instancer dirty.
    #[doc(alias = "MarkInstancerDirty")]
    pub fn mark_instancer_dirty(&self, id: &Path, bits: u32) -> Result<(), RenderIndexError> {
        self.mark(PrimClass::Instancer, id, bits)
    }

    /// Marks every inserted rprim dirty, in one batch (Hydra's emulation misses prims that
    /// did not come from a legacy delegate; here every inserted rprim is one).
    #[doc(alias = "MarkAllRprimsDirty")]
    pub fn mark_all_rprims_dirty(&self, bits: RprimDirtyBits) -> Result<(), RenderIndexError> {
        if let Some(direct) = &self.direct {
            let rprims: Vec<Path> = read(&direct.prims)
                .iter()
                .filter(|(_, (class, _))| *class == PrimClass::Rprim)
                .map(|(id, _)| id.clone())
                .collect();
            for id in &rprims {
                direct.sink.mark_dirty(id, bits.bits());
            }
            return Ok(());
        }
        let rprims = self.legacy.legacy_prims_of(PrimClass::Rprim);
        // Prims of one type translate the same bits alike: one translation per run of a type.
        let mut locators_of = LastAnswer::new();
        let entries: Vec<DirtiedEntry> = rprims
            .into_iter()
            .map(|(path, ty)| DirtiedEntry {
                locators: locators_of
                    .get(ty, |&ty| self.translator.rprim_bits_to_locators(ty, bits)),
                path,
            })
            .filter(|entry| !entry.locators.is_empty())
            .collect();
        // One Dirtied notice already (no batch needed): outside a batch nothing is held that
        // the legacy index would send first; inside one, it is the caller's batch.
        self.legacy
            .dirty_legacy_prims(entries)
            .map_err(RenderIndexError::from)
    }
}

impl FrontRenderIndex {
    /// Replaces the ported (native) data of the prim at `id` and dirties only `locators`, so
    /// editing a ported field re-syncs exactly that field (`None` hands every field back to
    /// the delegate). Works for prims inserted with or without ported data.
    pub fn set_ported_data(
        &self,
        id: &Path,
        native: Option<ContainerHandle>,
        locators: LocatorSet,
    ) -> Result<(), RenderIndexError> {
        if self.direct.is_some() {
            return Err(RenderIndexError::NeedsEmulation { id: id.clone() });
        }
        if self.prim_type(id).is_none() {
            return Err(RenderIndexError::NotInserted { id: id.clone() });
        }
        self.legacy
            .set_ported_data(id, native, locators)
            .map_err(RenderIndexError::from)
    }
}

impl From<RetainedSceneIndexError> for RenderIndexError {
    /// A legacy-prim scene index error in the render index's terms, naming the path the scene
    /// index named.
    fn from(error: RetainedSceneIndexError) -> RenderIndexError {
        match error {
            RetainedSceneIndexError::NotFound { path } => {
                RenderIndexError::NotInserted { id: path }
            }
            other => RenderIndexError::Scene(other),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Empty;

    impl SceneDelegate for Empty {}

    #[test]
    fn every_error_names_the_real_id() {
        let index = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
        let id = Path::parse("/World/Mesh").unwrap();
        let delegate: Arc<dyn SceneDelegate> = Arc::new(Empty);
        index
            .insert_rprim(hydra_core::tokens::tokens().mesh, delegate, id.clone())
            .unwrap();
        index.remove_rprim(&id).unwrap();
        let not_inserted = RenderIndexError::NotInserted { id: id.clone() };
        assert_eq!(index.remove_rprim(&id), Err(not_inserted.clone()));
        assert_eq!(
            index.mark_rprim_dirty(&id, RprimDirtyBits::POINTS),
            Err(not_inserted.clone())
        );
        // What the legacy prims' scene index reports keeps the path it named (never `/`).
        assert_eq!(
            RenderIndexError::from(RetainedSceneIndexError::NotFound { path: id.clone() }),
            not_inserted
        );
        let other = RetainedSceneIndexError::TargetExists {
            old: id.clone(),
            new: Path::parse("/World/Other").unwrap(),
        };
        assert!(
            RenderIndexError::from(other)
                .to_string()
                .contains("/World/Mesh")
        );
    }
}
