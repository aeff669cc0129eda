//! Scene files in, both ways: load plus a full flatten (every prim's world matrix read through
//! a flattening scene index) of a generated 10k-prim USD scene and of the 1000-deep reference
//! chain, the legacy way (a `SceneFileDelegate` in a front render index) over the native way
//! (a `StageSceneIndex`); and load time per prim of a 1000-deep chain over 1000 prims at depth
//! 1, which shows how much of openusd's depth-dependent lookup cost reaches a load: for a file
//! that composes nothing (its layer is read directly) and for the same files with one empty
//! sublayer (read through openusd's composed stage, as every file with an arc is). Ratios are
//! measured in one run.
//! Run: `cargo bench --bench scene_files` (`-- --quick` for one repeat).

use std::path::PathBuf;
use std::time::Duration;

use hydra::bench::scene_files::{self, chains, flatten, wide_scene};
use hydra::core::sync::Arc;
use hydra::scene_io::Scene;

fn write(dir: &std::path::Path, name: &str, text: &str) -> PathBuf {
    scene_files::write(dir, name, text).expect("write the generated scene")
}

fn load(file: &std::path::Path) -> (Arc<Scene>, Duration) {
    scene_files::load(file).expect("the scene loads")
}

fn best<T>(repeats: usize, mut run: impl FnMut() -> (T, Duration)) -> (T, Duration) {
    let (mut out, mut time) = run();
    for _ in 1..repeats {
        let (next, next_time) = run();
        if next_time < time {
            (out, time) = (next, next_time);
        }
    }
    (out, time)
}

fn ms(time: Duration) -> f64 {
    time.as_secs_f64() * 1e3
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let repeats = if quick { 1 } else { 3 };
    let dir = std::env::temp_dir().join(format!("hydra-bench-scene-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let chain =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/oracle/a_chain1000.usda");
    let scenes = [
        ("wide 10k", write(&dir, "wide.usda", &wide_scene())),
        ("chain 1000 deep", chain),
    ];
    println!("load + full flatten, best of {repeats}, ms");
    println!(
        "{:>16} {:>7} {:>9} {:>15} {:>15} {:>14}",
        "scene", "prims", "load", "native flatten", "legacy flatten", "legacy/native"
    );
    for (name, file) in &scenes {
        let (scene, load_time) = best(repeats, || load(file));
        let native = best(repeats, || ((), flatten(&scene, false))).1;
        let legacy = best(repeats, || ((), flatten(&scene, true))).1;
        println!(
            "{name:>16} {:>7} {:>9.1} {:>15.1} {:>15.1} {:>14.2}   (with the load: {:.2})",
            scene.prims().len(),
            ms(load_time),
            ms(native),
            ms(legacy),
            legacy.as_secs_f64() / native.as_secs_f64(),
            (load_time + legacy).as_secs_f64() / (load_time + native).as_secs_f64()
        );
    }
    const N: usize = 1_000;
    let deep = write(&dir, "deep.usda", &chains(N, N));
    let flat = write(&dir, "flat.usda", &chains(N, 1));
    write(&dir, "empty.usda", "#usda 1.0\n");
    let composed = |text: String| {
        text.replacen(
            "#usda 1.0\n",
            "#usda 1.0\n(\n    subLayers = [@./empty.usda@]\n)\n",
            1,
        )
    };
    let deep_composed = write(&dir, "deep_composed.usda", &composed(chains(N, N)));
    let flat_composed = write(&dir, "flat_composed.usda", &composed(chains(N, 1)));
    println!("load per prim, {N} prims, best of {repeats}:");
    for (way, deep, flat) in [
        ("layer read directly", &deep, &flat),
        ("through openusd's stage", &deep_composed, &flat_composed),
    ] {
        let deep_load = best(repeats, || load(deep)).1;
        let flat_load = best(repeats, || load(flat)).1;
        println!(
            "  {way:>24}: 1000 deep {:>8.1} us, depth 1 {:>6.1} us, deep over flat {:.2}",
            deep_load.as_secs_f64() * 1e6 / N as f64,
            flat_load.as_secs_f64() * 1e6 / N as f64,
            deep_load.as_secs_f64() / flat_load.as_secs_f64()
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
