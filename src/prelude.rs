//! The names a porter's code needs most, in one `use hydra::prelude::*;`: paths, tokens, the
//! legacy API (`SceneDelegate`, its types, the dirty bits), the two render indices, the
//! render-delegate traits, the pipeline, the scene-index basics and glam's matrix and vectors.

pub use glam::{DMat4, DVec3, Mat4, Vec3};
pub use hydra_core::legacy::{
    BasisCurvesTopology, BprimDirtyBits, CameraDirtyBits, LightDirtyBits, MaterialDirtyBits,
    MaterialNetwork, MaterialNode, MeshTopology, PrimClass, PrimvarDescriptor, RprimDirtyBits,
    SceneDelegate, SprimDirtyBits,
};
pub use hydra_core::locator::Locator;
pub use hydra_core::locator_set::LocatorSet;
pub use hydra_core::path::Path;
pub use hydra_core::scene_index::{
    PrimEntry, RetainedSceneIndex, SceneIndex, SceneIndexHandle, SceneIndexObserver,
};
pub use hydra_core::sync::Arc;
pub use hydra_core::token::Token;
pub use hydra_core::tokens::tokens;
pub use hydra_core::value::Value;
pub use hydra_legacy_backend::{
    BackRenderIndex, Bprim, ReferenceRenderDelegate, RenderDelegate, Rprim, Sprim, SyncStats,
};
pub use hydra_legacy_frontend::{FrontRenderIndex, RenderIndexError};

pub use crate::pipeline::Pipeline;
