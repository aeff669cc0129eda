//! Scene files in, both ways: generated USD scenes, their load, and a full flatten (every
//! prim's world matrix read through a flattening scene index) the legacy way (a
//! `SceneFileDelegate` in a front render index) or the native way (a `StageSceneIndex`).

use std::fmt::Write as _;
use std::path::{Path as FilePath, PathBuf};
use std::time::{Duration, Instant};

use hydra_core::filters::flattening::FlatteningSceneIndex;
use hydra_core::legacy::DirtyBitsTranslator;
use hydra_core::path::Path;
use hydra_core::scene_index::{PrimView, SceneIndex, SceneIndexHandle};
use hydra_core::sync::Arc;
use hydra_legacy_frontend::FrontRenderIndex;
use hydra_scene_io::stage::read_matrix;
use hydra_scene_io::{LoadError, Scene, SceneFileDelegate, StageSceneIndex};

/// 100 groups of 99 meshes with translate / rotate ops (10,000 prims with the groups and root).
pub fn wide_scene() -> String {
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
pub fn chains(count: usize, depth: usize) -> String {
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

/// Writes `text` to `dir/name`.
pub fn write(dir: &FilePath, name: &str, text: &str) -> std::io::Result<PathBuf> {
    let file = dir.join(name);
    std::fs::write(&file, text)?;
    Ok(file)
}

/// Loads `file`, timed.
pub fn load(file: &FilePath) -> Result<(Arc<Scene>, Duration), LoadError> {
    let start = Instant::now();
    let scene = hydra_scene_io::load(file)?;
    Ok((Arc::new(scene), start.elapsed()))
}

/// Builds one way over `scene` and reads every prim's flattened world matrix.
pub fn flatten(scene: &Arc<Scene>, legacy: bool) -> Duration {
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
    for path in PrimView::new(flat.as_ref(), Path::root()) {
        if let Some(data) = flat.prim(&path).data
            && read_matrix(&data, 0.0).is_some()
        {
            read += 1;
        }
    }
    debug_assert!(read > 0, "every generated scene has xformable prims");
    start.elapsed()
}
