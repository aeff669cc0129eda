//! Test support for porters and for this workspace's own tests: a [`ReferencePipeline`] is a
//! [`Pipeline`] syncing a [`ReferenceRenderDelegate`] (whose state a test reads back) with one
//! native [`RetainedSceneIndex`] input under the legacy one, emulated or not.

use std::ops::Deref;

use hydra_core::scene_index::RetainedSceneIndex;
use hydra_core::sync::Arc;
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
