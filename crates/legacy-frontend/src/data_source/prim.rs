//! The legacy prim itself: its id, what it lists (from its class and type) and its delegate,
//! the one cache it keeps (primvar descriptors, a handle to a shared set), and the handle its
//! data sources hold. What it lists and serves is in [`legacy_prim`](super::legacy_prim).

use hydra_core::legacy::{PrimClass, SceneDelegate, scene_delegate};
use hydra_core::locator::Locator;
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::sync::{Arc, RwLock, Weak, read, write};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;

use super::descriptors::{self, DescriptorSet};
use super::listing::Listing;

/// The data of one prim inserted through the legacy render index; see the module docs.
pub struct LegacyPrimDataSource {
    pub(super) id: Path,
    /// What it lists, from its class and type (all the data source needs of them).
    pub(super) listing: Listing,
    /// Kept for the render index, whose prim table this is (they fit the allocation's
    /// padding: the prim's allocation stays the same size).
    class: PrimClass,
    ty: Token,
    pub(super) delegate: Arc<dyn SceneDelegate>,
    primvars: RwLock<Option<DescriptorSet>>,
    /// The data sources handed out hold the prim rather than clones of its id and delegate: the
    /// delegate is shared by every prim, so counting references to it from parallel syncs
    /// would make every thread write one cache line.
    pub(super) me: Weak<LegacyPrimDataSource>,
}

/// How the data sources of a legacy prim reach its id and delegate.
pub(crate) type PrimHandle = Arc<LegacyPrimDataSource>;

impl LegacyPrimDataSource {
    /// The data source of prim `id` of type `ty`, served by `delegate`.
    pub fn new(
        id: Path,
        ty: Token,
        class: PrimClass,
        delegate: Arc<dyn SceneDelegate>,
    ) -> Arc<LegacyPrimDataSource> {
        Arc::new_cyclic(|me| LegacyPrimDataSource {
            id,
            listing: Listing::of(class, ty),
            class,
            ty,
            delegate,
            primvars: RwLock::new(None),
            me: me.clone(),
        })
    }

    /// The prim's id.
    pub(crate) fn id(&self) -> &Path {
        &self.id
    }

    /// The class and type the prim was inserted with.
    pub fn class_and_type(&self) -> (PrimClass, Token) {
        (self.class, self.ty)
    }

    /// The delegate serving this prim.
    pub fn delegate(&self) -> &Arc<dyn SceneDelegate> {
        &self.delegate
    }

    /// Drops the caches `locators` cover (only `primvars` is cached); true if one was dropped.
    pub fn invalidate(&self, locators: &LocatorSet) -> bool {
        Self::invalidates(locators) && self.drop_primvar_descriptors()
    }

    /// True if `locators` cover a cache a legacy prim keeps (the same for every prim, so a
    /// batch dirtying many prims alike asks once).
    pub(crate) fn invalidates(locators: &LocatorSet) -> bool {
        locators.intersects(&Locator::from_token(tokens().primvars))
    }

    /// Drops the cached primvar descriptors; true if there were some.
    pub(crate) fn drop_primvar_descriptors(&self) -> bool {
        write(&self.primvars).take().is_some()
    }

    /// Calls `f` with the primvar descriptors of every interpolation, fetched from the
    /// delegate on the first call after construction or [`LegacyPrimDataSource::invalidate`],
    /// then cached. `f` runs under the cache's lock: it must not read this prim's primvars.
    pub(crate) fn with_primvar_descriptors<R>(
        &self,
        f: impl FnOnce(&[scene_delegate::PrimvarDescriptor]) -> R,
    ) -> R {
        if let Some(cached) = read(&self.primvars).as_deref() {
            return f(cached);
        }
        let set = self.fetch_primvar_descriptors();
        let mut cache = write(&self.primvars);
        f(cache.get_or_insert(set))
    }

    /// The delegate's descriptors of every interpolation, as the set shared with every prim
    /// that has the same ones (see `descriptors`: nothing of this prim's own is allocated).
    /// Apart from the generic reader above, so that each reader inlines only the cache check.
    fn fetch_primvar_descriptors(&self) -> DescriptorSet {
        descriptors::intern(
            scene_delegate::interpolations()
                .into_iter()
                .map(|interpolation| self.delegate.primvar_descriptors(&self.id, interpolation)),
        )
    }

    /// This prim's handle; `None` only while the prim is being dropped.
    pub(crate) fn handle(&self) -> Option<PrimHandle> {
        self.me.upgrade()
    }
}
