//! A flat JSON scene (`hydra-oracle-scene/1`) from arbitrary text: parsed, and when it parses,
//! synced through the pipeline.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod sync_scene;

fuzz_target!(|text: &str| {
    let file = std::path::Path::new("fuzz.scene.json");
    if let Ok(scene) = hydra::scene_io::flat_json::parse(text, file) {
        sync_scene::sync_scene(scene);
    }
});
