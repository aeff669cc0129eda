//! Scene files in, both ways: load plus a full flatten (every prim's world matrix read through
//! a flattening scene index) of a generated 10k-prim USD scene and of the 1000-deep reference
//! chain, the legacy way (a `SceneFileDelegate` in a front render index) over the native way
//! (a `StageSceneIndex`); and load time per prim of a 1000-deep chain over 1000 prims at depth
//! 1, which shows how much of openusd's depth-dependent lookup cost reaches a load: for a file
//! that composes nothing (its layer is read directly) and for the same files with one empty
//! sublayer (read through openusd's composed stage, as every file with an arc is). Ratios are
//! measured in one run.
//! Run: `cargo bench --bench scene_files` (`-- --quick` for one repeat).

use std::fmt::Write as _;
use std::path::{Path as FilePath, PathBuf};
use std::time::{Duration, Instant};

use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::legacy::DirtyBitsTranslator;
use hydra::core::scene_index::{PrimView, SceneIndex, SceneIndexHandle};
use hydra::core::sync::Arc;
use hydra::frontend::FrontRenderIndex;
use hydra::scene_io::stage::read_matrix;
use hydra::scene_io::{Scene, SceneFileDelegate, StageSceneIndex};

/// 100 groups of 99 meshes with translate / rotate ops (10,000 prims with the groups and root).
fn wide_scene() -> String {
    let mut text = String::from("#usda 1.0\ndef Xform \"World\" {\n");
    for g in 0..100 {
        let _ = writeln!(
            text,
            "def Xform \"G{g}\" {{\n double3 xformOp:translate = ({g}, 0, 0)\n float xformOp:rotateZ = {}\n uniform token[] xformOpOrder = [\"xformOp:translate\", \"xformOp:rotateZ\"]",
            g * 3
        );
        for m in 0..99 {
            let _ = writeln!(
                text,
                " def Mesh \"M{m}\" {{\n  double3 xformOp:translate = (0, {m}, 0)\n  uniform token[] xformOpOrder = [\"xformOp:translate\"]\n  point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]\n  int[] faceVertexCounts = [3]\n  int[] faceVertexIndices = [0, 1, 2]\n }}"
            );
        }
        text.push_str("}\n");
    }
    text.push_str("}\n");
    text
}

/// `count` Xforms with a translate op, nested `depth` deep per chain (depth 1: siblings).
fn chains(count: usize, depth: usize) -> String {
    let mut text = String::from("#usda 1.0\n");
    let mut open = 0;
    for i in 0..count {
        if i % depth == 0 {
            text.push_str(&"}\n".repeat(open));
            open = 0;
        }
        let _ = writeln!(
            text,
            "def Xform \"P{i}\" {{\n double3 xformOp:translate = (1, 0, 0)\n uniform token[] xformOpOrder = [\"xformOp:translate\"]"
        );
        open += 1;
    }
    text.push_str(&"}\n".repeat(open));
    text
}

fn write(dir: &FilePath, name: &str, text: &str) -> PathBuf {
    let file = dir.join(name);
    std::fs::write(&file, text).expect("write the generated scene");
    file
}

fn load(file: &FilePath) -> (Arc<Scene>, Duration) {
    let start = Instant::now();
    let scene = hydra::scene_io::load(file).expect("the scene loads");
    (Arc::new(scene), start.elapsed())
}

/// Builds one way over `scene` and reads every prim's flattened world matrix.
fn flatten(scene: &Arc<Scene>, legacy: bool) -> Duration {
    let start = Instant::now();
    let (input, _front): (SceneIndexHandle, Option<FrontRenderIndex>) = if legacy {
        let front = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
        let delegate = SceneFileDelegate::new(scene.clone(), 0.0);
        front.begin_batch();
        for (class, ty, id) in delegate.prims() {
            front
                .insert_prim(class, ty, delegate.clone(), id)
                .expect("distinct ids");
        }
        front.end_batch();
        (front.scene_index(), Some(front))
    } else {
        (StageSceneIndex::new(scene.clone(), 0.0), None)
    };
    let flat = FlatteningSceneIndex::new(input);
    let mut read = 0usize;
    for path in PrimView::new(flat.as_ref(), hydra::core::path::Path::root()) {
        if let Some(data) = flat.prim(&path).data
            && read_matrix(&data, 0.0).is_some()
        {
            read += 1;
        }
    }
    assert!(read > 0);
    start.elapsed()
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
