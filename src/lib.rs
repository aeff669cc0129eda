//! hydra-emu: Hydra-style scene delegation with legacy emulation, in Rust.
//!
//! This umbrella crate re-exports the workspace's crates under short names and owns the
//! cross-crate tests (`tests/`) and benchmarks (`benches/`). See `README.md` for the project and
//! `ARCHITECTURE.md` for the crates and their invariants. [`pipeline`] holds the ready-made
//! mixed pipelines (legacy and native inputs, one legacy render delegate, native observers).
//!
//! ```
//! use hydra::core::path::Path;
//! use hydra::core::scene_index::{PrimEntry, RetainedSceneIndex, SceneIndex};
//! use hydra::core::tokens::tokens;
//!
//! let scene = RetainedSceneIndex::new();
//! scene.add_prims(vec![PrimEntry::new(Path::parse("/World/Cube")?, tokens().mesh, None)]);
//! assert_eq!(scene.prim(&Path::parse("/World/Cube")?).ty, tokens().mesh);
//! # Ok::<(), hydra::core::path::PathError>(())
//! ```

pub mod bench;
pub mod conformance;
pub mod pipeline;
pub mod prelude;
pub mod testing;
pub mod transcript;

/// Tokens, paths, values, data sources, locators, schemas and the scene index API.
pub use hydra_core as core;

/// Frontend emulation: the legacy render index and `SceneDelegate` presented as a scene index.
pub use hydra_legacy_frontend as frontend;

/// Backend emulation: a scene index presented as a `SceneDelegate` to old render delegates.
pub use hydra_legacy_backend as backend;

/// Scene files: the store, the readers, the stage scene index and the legacy delegate.
pub use hydra_scene_io as scene_io;
