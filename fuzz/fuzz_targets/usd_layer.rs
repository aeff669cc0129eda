//! A USD root layer from arbitrary bytes: the first byte picks the format (text, crate or
//! package), the rest is the file. Loading may fail with a typed error; it must not panic,
//! abort or exhaust memory, and a scene that loads must sync through the pipeline. A panic of
//! openusd's own, on the reader's thread, is a typed error too (`LoadError::Usd`, saying what
//! openusd said): `quiet_reader_panics` keeps it from libFuzzer's hook, which would abort.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod sync_scene;

fuzz_target!(init: hydra::scene_io::usd::quiet_reader_panics(), |data: &[u8]| {
    let Some((&format, bytes)) = data.split_first() else {
        return;
    };
    let extension = ["usda", "usdc", "usdz"][usize::from(format) % 3];
    let file = std::env::temp_dir().join(format!("hydra-fuzz-{}.{extension}", std::process::id()));
    std::fs::write(&file, bytes).expect("a temp file");
    let loaded = hydra::scene_io::load(&file);
    std::fs::remove_file(&file).ok();
    if let Ok(scene) = loaded {
        sync_scene::sync_scene(scene);
    }
});
