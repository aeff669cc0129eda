//! A flat JSON scene (`hydra-oracle-scene/1`) from arbitrary text: parsed, and when it parses,
//! synced through the pipeline.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let file = std::path::Path::new("fuzz.scene.json");
    if let Ok(scene) = hydra::scene_io::flat_json::parse(text, file) {
        let stage = hydra::scene_io::StageSceneIndex::new(std::sync::Arc::new(scene), 0.0);
        let pipeline = hydra::pipeline::Pipeline::builder()
            .render_delegate(std::sync::Arc::new(hydra::backend::ReferenceRenderDelegate::new()))
            .native(stage)
            .build();
        assert!(pipeline.sync().failed.is_empty());
    }
});
