//! The scene index: a tree of prims, each a type and a container data source, observed through
//! notices.
//!
//! # Contract of [`SceneIndex`]
//!
//! - **Thread safety.** [`prim`](SceneIndex::prim), [`child_prim_names`](SceneIndex::child_prim_names)
//!   and [`data_source`](SceneIndex::data_source) may be called from any thread, concurrently,
//!   including from inside an observer callback. Notices are sent from one thread at a time.
//! - **Coherence.** A path reachable by `child_prim_names` from `/` exists; any other path gives
//!   the empty prim. After a notice is delivered, the queries answer with the new state.
//! - **Observers are held weakly**: registering does not keep an observer alive, and a dropped
//!   observer is pruned. Adding the same observer twice has no effect. Removing an observer
//!   during a notice is safe: it receives nothing more. An observer added during a notice does
//!   not receive that notice.
//!
//! The notice vocabulary and its order rules are in [`notice`].

pub mod filter_input;
pub mod notice;
pub mod observer;
pub mod prim_view;
pub mod recording;
pub mod retained;

use crate::data_source::{ContainerHandle, DataSource, Names, locate};
use crate::locator::Locator;
use crate::path::Path;
use crate::sync::Arc;
use crate::token::Token;

pub use notice::{AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry};
pub use observer::{NoticeSender, SceneIndexObserver};
pub use prim_view::PrimView;
pub use retained::{HeldAdded, PrimEntry, RetainedSceneIndex, RetainedSceneIndexError};

/// A prim as a scene index serves it. A prim that does not exist has the empty type and no data.
#[derive(Clone, Default)]
pub struct Prim {
    /// The prim type (`mesh`, `camera`, ...); empty for a typeless or missing prim.
    pub ty: Token,
    /// The prim's data, if any.
    pub data: Option<ContainerHandle>,
}

impl Prim {
    /// The empty prim: what a scene index returns for a path it does not hold.
    pub fn empty() -> Prim {
        Prim::default()
    }

    /// True if the prim has a type or data.
    pub fn is_defined(&self) -> bool {
        !self.ty.is_empty() || self.data.is_some()
    }
}

impl std::fmt::Debug for Prim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Prim")
            .field("ty", &self.ty)
            .field("data", &self.data.as_ref().map(|_| "container"))
            .finish()
    }
}

/// A scene offered to renderers; see the module docs for the contract.
pub trait SceneIndex: Send + Sync {
    /// The prim at `path` (the empty prim if there is none).
    fn prim(&self, path: &Path) -> Prim;

    /// The names of the children of `path`, in a deterministic order; empty for a path that
    /// does not exist.
    fn child_prim_names(&self, path: &Path) -> Names;

    /// The data source at `locator` on the prim at `path`.
    fn data_source(&self, path: &Path, locator: &Locator) -> Option<DataSource> {
        locate(&self.prim(path).data?, locator)
    }

    /// The sender this scene index's notices leave through (its observer list): the only way
    /// out, so the order rules and the panic isolation of [`NoticeSender`] hold for every
    /// scene index.
    fn notice_sender(&self) -> &NoticeSender;

    /// Registers `observer` (held weakly).
    fn add_observer(&self, observer: &Arc<dyn SceneIndexObserver>) {
        self.notice_sender().add(observer);
    }

    /// Unregisters `observer`; safe to call from inside a notice.
    fn remove_observer(&self, observer: &Arc<dyn SceneIndexObserver>) {
        self.notice_sender().remove(observer);
    }
}

/// Shared handle to a scene index.
pub type SceneIndexHandle = Arc<dyn SceneIndex>;
