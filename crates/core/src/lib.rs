//! The core of hydra-emu: the vocabulary every other crate speaks.
//!
//! A scene is offered to renderers as a [`scene_index::SceneIndex`]: a tree of prims addressed
//! by [`path::Path`]s, each a type and a lazy [`data_source::ContainerDataSource`]. Consumers
//! observe it and receive [`scene_index::notice`]s (added, removed, dirtied at
//! [`locator::Locator`]s, renamed). [`schema`]s give typed views of the data.
//!
//! ```
//! use hydra_core::data_source::retained::RetainedContainer;
//! use hydra_core::locator_set::LocatorSet;
//! use hydra_core::path::Path;
//! use hydra_core::scene_index::recording::RecordingObserver;
//! use hydra_core::scene_index::{DirtiedEntry, PrimEntry, RetainedSceneIndex, SceneIndex, SceneIndexObserver};
//! use hydra_core::schema::XformSchema;
//! use hydra_core::sync::Arc;
//! use hydra_core::tokens::tokens;
//!
//! let scene = RetainedSceneIndex::new();
//! let recorder = RecordingObserver::new();
//! let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
//! scene.add_observer(&observer);
//!
//! let xform = XformSchema::builder().matrix(glam::DMat4::IDENTITY).build();
//! let data = RetainedContainer::handle([(tokens().xform, xform.into())]);
//! let cube = Path::parse("/World/Cube")?;
//! scene.add_prims(vec![PrimEntry::new(cube.clone(), tokens().mesh, Some(data))]);
//! scene.dirty_prims(vec![DirtiedEntry { path: cube.clone(), locators: LocatorSet::from(XformSchema::default_locator()) }])?;
//!
//! let prim = scene.prim(&cube);
//! let matrix = XformSchema::from_prim(&prim.data.unwrap()).unwrap().matrix().unwrap().value(0.0)?;
//! assert_eq!(matrix, glam::DMat4::IDENTITY);
//! assert_eq!(
//!     recorder.take_transcript(),
//!     "added /World ()\nadded /World/Cube (mesh)\n--\ndirtied /World/Cube { xform }\n"
//! );
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Matrices
//!
//! Matrices are `glam::DMat4` holding USD's 16 numbers **in the same order**
//! (`DMat4::from_cols_array(&usd16)`, no transpose): USD's row-vector `local * parent` is then
//! glam's `parent * local`, bit for bit.
//!
//! # Map
//!
//! | module | what |
//! |---|---|
//! | [`token`], [`tokens`] | interned strings and the well-known ones |
//! | [`path`] | absolute prim paths |
//! | [`value`] | zero-copy values |
//! | [`data_source`] | data source traits, retained, lazy, overlay, editor, one-value leaves |
//! | [`locator`], [`locator_set`] | addresses below a prim and sets of them |
//! | [`schema`] | typed views: xform, mesh, primvars, material bindings, ... |
//! | [`scene_index`] | the scene index trait, notices, observers, the retained scene index, traversal |
//! | [`filters`] | the standard filtering scene indices and the per-renderer registry |
//! | [`dump`] | text dumps |
//! | [`legacy`] | dirty bits, the dirty-bits ↔ locators translator, the `SceneDelegate` trait |
//! | [`memo`] | a function's last answer, kept while its key repeats (runs in a batch) |
//! | [`sync`] | the one place locks and atomics come from |
//! | `testing` | test helpers (feature `test-util`): `p`, `t`, `check_notices`, `fields_together_and_alone`, a recording `SceneDelegate` |

pub mod data_source;
pub mod dump;
pub mod filters;
pub mod legacy;
pub mod locator;
pub mod locator_set;
pub mod memo;
#[cfg(all(test, feature = "shuttle"))]
mod model_check;
pub mod path;
pub mod path_table;
pub mod scene_index;
pub mod schema;
pub mod sync;
#[cfg(any(test, feature = "test-util"))]
pub mod testing;
pub mod token;
pub mod tokens;
pub mod value;

/// Thread safety is part of the API: every public handle is `Send + Sync`, checked at compile
/// time.
const _: () = {
    const fn send_sync<T: Send + Sync + ?Sized>() {}
    use data_source::*;
    use scene_index::*;
    send_sync::<token::Token>();
    send_sync::<tokens::Tokens>();
    send_sync::<path::Path>();
    send_sync::<path::PathError>();
    send_sync::<value::Value>();
    send_sync::<value::GatherError>();
    send_sync::<locator::Locator>();
    send_sync::<locator_set::LocatorSet>();
    send_sync::<DataSource>();
    send_sync::<DataSourceError>();
    send_sync::<ContainerHandle>();
    send_sync::<VectorHandle>();
    send_sync::<SampledHandle>();
    send_sync::<TypedSampled<glam::DMat4>>();
    send_sync::<data_source::retained::RetainedContainer>();
    send_sync::<data_source::retained::RetainedVector>();
    send_sync::<data_source::retained::RetainedSampled>();
    send_sync::<data_source::retained::RetainedMultiSampled>();
    send_sync::<lazy::LazyContainer>();
    send_sync::<overlay::OverlayContainer>();
    send_sync::<editor::ContainerEditor>();
    send_sync::<Prim>();
    send_sync::<SceneIndexHandle>();
    send_sync::<dyn SceneIndexObserver>();
    send_sync::<RetainedSceneIndex>();
    send_sync::<RetainedSceneIndexError>();
    send_sync::<PrimEntry>();
    send_sync::<NoticeSender>();
    send_sync::<AddedEntry>();
    send_sync::<RemovedEntry>();
    send_sync::<DirtiedEntry>();
    send_sync::<RenamedEntry>();
    send_sync::<recording::RecordingObserver>();
    send_sync::<recording::Notice>();
    send_sync::<schema::XformSchema>();
    send_sync::<schema::Reader<'static, schema::XformSchema>>();
    send_sync::<schema::MeshSchema>();
    send_sync::<schema::MeshTopologySchema>();
    send_sync::<schema::BasisCurvesSchema>();
    send_sync::<schema::BasisCurvesTopologySchema>();
    send_sync::<schema::PrimvarsSchema>();
    send_sync::<schema::PrimvarSchema>();
    send_sync::<schema::primvars::PrimvarError>();
    send_sync::<schema::MaterialBindingsSchema>();
    send_sync::<schema::MaterialBindingSchema>();
    send_sync::<schema::MaterialSchema>();
    send_sync::<schema::MaterialNetworkSchema>();
    send_sync::<schema::MaterialNodeSchema>();
    send_sync::<schema::MaterialConnectionSchema>();
    send_sync::<schema::VisibilitySchema>();
    send_sync::<schema::PurposeSchema>();
    send_sync::<schema::ExtentSchema>();
    send_sync::<schema::CameraSchema>();
    send_sync::<schema::LightSchema>();
    send_sync::<schema::InstancedBySchema>();
    send_sync::<schema::InstancerTopologySchema>();
    send_sync::<schema::DependenciesSchema>();
    send_sync::<schema::DependencySchema>();
    send_sync::<dump::DumpOptions>();
    send_sync::<legacy::DirtyBitsTranslator>();
    send_sync::<legacy::CustomTranslator>();
    send_sync::<legacy::RprimDirtyBits>();
    send_sync::<dyn legacy::SceneDelegate>();
    send_sync::<legacy::MeshTopology>();
    send_sync::<filters::flattening::FlatteningSceneIndex>();
    send_sync::<filters::dependency_forwarding::DependencyForwardingSceneIndex>();
    send_sync::<filters::merging::MergingSceneIndex>();
    send_sync::<filters::prefixing::PrefixingSceneIndex>();
    send_sync::<filters::notice_batching::NoticeBatchingSceneIndex>();
    send_sync::<filters::implicit_surface::ImplicitSurfaceSceneIndex>();
    send_sync::<filters::registry::SceneIndexRegistry>();
};
