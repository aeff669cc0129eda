//! Test support for porters and for this workspace's own tests: a [`ReferencePipeline`] is a
//! [`Pipeline`] syncing a [`ReferenceRenderDelegate`] (whose state a test reads back) with one
//! native [`RetainedSceneIndex`] input under the legacy one, emulated or not; a
//! [`GenerationMeshes`] is a legacy delegate whose answers a test moves on.

use std::ops::Deref;

use glam::{DMat4, DVec3, Vec3};
use hydra_core::legacy::{MeshTopology, PrimvarDescriptor, SceneDelegate};
use hydra_core::path::Path;
use hydra_core::scene_index::RetainedSceneIndex;
use hydra_core::sync::{Arc, AtomicU64, Ordering};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;
use hydra_legacy_backend::ReferenceRenderDelegate;

use crate::pipeline::Pipeline;

/// A pipeline over the reference render delegate, with its native input at hand.
pub struct ReferencePipeline {
    /// The pipeline (also reached through `Deref`).
    pub pipeline: Pipeline,
    /// The native input, weaker than the legacy one.
    pub native: Arc<RetainedSceneIndex>,
    /// The render delegate the pipeline syncs, holding what it was given.
    pub reference: ReferenceRenderDelegate,
}

impl ReferencePipeline {
    /// With scene index emulation on.
    pub fn new() -> ReferencePipeline {
        ReferencePipeline::with_emulation(true)
    }

    /// With scene index emulation on or off.
    pub fn with_emulation(emulation: bool) -> ReferencePipeline {
        let reference = ReferenceRenderDelegate::new();
        let native = RetainedSceneIndex::new();
        let pipeline = Pipeline::builder()
            .render_delegate(Arc::new(reference.clone()))
            .native(native.clone())
            .emulation(emulation)
            .build();
        ReferencePipeline {
            pipeline,
            native,
            reference,
        }
    }
}

impl Default for ReferencePipeline {
    fn default() -> ReferencePipeline {
        ReferencePipeline::new()
    }
}

impl Deref for ReferencePipeline {
    type Target = Pipeline;

    fn deref(&self) -> &Pipeline {
        &self.pipeline
    }
}

/// A legacy delegate of triangle meshes (three points at the origin) whose world transform is
/// a translation by the current `generation` along x, for tests of edits over time: set the
/// generation, mark the meshes dirty, check what was synced (a synced x is always a
/// generation the delegate gave).
#[derive(Default)]
pub struct GenerationMeshes {
    /// The generation every transform answers now.
    pub generation: AtomicU64,
}

impl GenerationMeshes {
    /// Meshes at `generation`.
    pub fn new(generation: u64) -> GenerationMeshes {
        GenerationMeshes {
            generation: AtomicU64::new(generation),
        }
    }

    /// The points every mesh answers.
    pub fn points() -> Value {
        Value::Vec3fArray(Arc::from(vec![Vec3::ZERO; 3]))
    }
}

impl SceneDelegate for GenerationMeshes {
    fn transform(&self, _id: &Path) -> DMat4 {
        let x = self.generation.load(Ordering::SeqCst) as f64;
        DMat4::from_translation(DVec3::new(x, 0.0, 0.0))
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        MeshTopology {
            face_vertex_counts: Arc::from(vec![3]),
            face_vertex_indices: Arc::from(vec![0, 1, 2]),
            ..MeshTopology::default()
        }
    }

    fn get(&self, _id: &Path, key: Token) -> Value {
        if key == tokens().points {
            GenerationMeshes::points()
        } else {
            Value::Empty
        }
    }

    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        PrimvarDescriptor::points_only(interpolation)
    }
}
