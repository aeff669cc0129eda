//! What the scene targets share: a loaded scene synced through the pipeline, natively, into
//! the reference render delegate; no prim may fail its sync.

use std::sync::Arc;

/// Syncs `scene` through the standard pipeline and checks no prim failed.
pub fn sync_scene(scene: hydra::scene_io::Scene) {
    let stage = hydra::scene_io::StageSceneIndex::new(Arc::new(scene), 0.0);
    let pipeline = hydra::pipeline::Pipeline::builder()
        .render_delegate(Arc::new(hydra::backend::ReferenceRenderDelegate::new()))
        .native(stage)
        .build();
    assert!(pipeline.sync().failed.is_empty());
}
