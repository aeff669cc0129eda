//! The read path, candidate by candidate: reading one field of 100k prims (a local matrix, a
//! flattened world matrix) through the schema walk (a handle, a virtual call and a lookup per
//! level) and through the locator-addressed read (`ContainerDataSource::sample_at`), beside the
//! prim lookup alone, for the three kinds of prim the pipeline serves: retained (native),
//! legacy (a delegate call behind the field) and flattened (cold: a new flattening per run,
//! so each read computes and caches); retained prims as cubes (a mesh, primvars and a
//! transform each) and as prims holding only a transform (the filters bench's wide scene). Also the sizes of the types a read moves.
//! Run: `cargo bench --bench read_path` (`-- --quick` for one repeat).

use std::hint::black_box;
use std::time::{Duration, Instant};

use glam::DMat4;
use hydra::bench::cubes::{Cubes, native_prims, paths};
use hydra::core::data_source::ContainerHandle;
use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::legacy::{DirtyBitsTranslator, SceneDelegate};
use hydra::core::locator_set::LocatorSet;
use hydra::core::path::Path;
use hydra::core::scene_index::{DirtiedEntry, RetainedSceneIndex, SceneIndex, SceneIndexHandle};
use hydra::core::schema::{XformSchema, value_at};
use hydra::core::sync::Arc;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::frontend::FrontRenderIndex;

const N: usize = 100_000;

fn best(repeats: usize, mut run: impl FnMut() -> Duration) -> f64 {
    (0..repeats)
        .map(|_| run())
        .min()
        .unwrap_or_default()
        .as_nanos() as f64
        / N as f64
}

fn lookup(scene: &dyn SceneIndex, ids: &[Path]) -> Duration {
    let start = Instant::now();
    for id in ids {
        black_box(scene.prim(id).data);
    }
    start.elapsed()
}

fn walked(scene: &dyn SceneIndex, ids: &[Path]) -> Duration {
    let start = Instant::now();
    for id in ids {
        let data: Option<ContainerHandle> = scene.prim(id).data;
        let matrix = data
            .as_ref()
            .and_then(XformSchema::from_prim)
            .and_then(|x| x.matrix())
            .and_then(|m| m.value(0.0).ok());
        black_box(matrix);
    }
    start.elapsed()
}

fn addressed(scene: &dyn SceneIndex, ids: &[Path]) -> Duration {
    let t = tokens();
    let start = Instant::now();
    for id in ids {
        let data = scene.prim(id).data;
        let matrix: Option<DMat4> = data
            .as_ref()
            .and_then(|d| value_at(d, &[t.xform, t.matrix], 0.0));
        black_box(matrix);
    }
    start.elapsed()
}

fn main() {
    let repeats = if std::env::args().any(|a| a == "--quick") {
        1
    } else {
        5
    };
    let ids = paths(N);
    let retained = RetainedSceneIndex::new();
    retained.add_prims(native_prims(&ids));
    let front = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Cubes::new(&ids));
    front.begin_batch();
    for id in &ids {
        front
            .insert_rprim(tokens().mesh, delegate.clone(), id.clone())
            .expect("distinct ids");
    }
    front.end_batch();
    let legacy = front.scene_index();
    let (wide, wide_ids) = hydra::bench::filters::wide_scene(1000, 100);
    println!("one matrix of each of {N} prims, best of {repeats}, ns per prim:");
    println!(
        "{:>28} {:>8} {:>8} {:>10} {:>14}",
        "", "lookup", "walk", "addressed", "walk/addressed"
    );
    let row = |name: &str, lookup: f64, walk: f64, addressed: f64| {
        println!(
            "{name:>28} {lookup:8.1} {walk:8.1} {addressed:10.1} {:14.2}",
            walk / addressed
        );
    };
    let native: &dyn SceneIndex = retained.as_ref();
    row(
        "retained (local matrix)",
        best(repeats, || lookup(native, &ids)),
        best(repeats, || walked(native, &ids)),
        best(repeats, || addressed(native, &ids)),
    );
    let wide_ids = &wide_ids[..N];
    let wide: &dyn SceneIndex = wide.as_ref();
    row(
        "retained, transforms only",
        best(repeats, || lookup(wide, wide_ids)),
        best(repeats, || walked(wide, wide_ids)),
        best(repeats, || addressed(wide, wide_ids)),
    );
    row(
        "legacy (a delegate call)",
        best(repeats, || lookup(legacy.as_ref(), &ids)),
        best(repeats, || walked(legacy.as_ref(), &ids)),
        best(repeats, || addressed(legacy.as_ref(), &ids)),
    );
    let cold = |read: fn(&dyn SceneIndex, &[Path]) -> Duration, input: SceneIndexHandle| {
        best(repeats, || {
            let flat = FlatteningSceneIndex::new(input.clone());
            read(flat.as_ref(), &ids)
        })
    };
    let native_handle: SceneIndexHandle = retained.clone();
    row(
        "flattened retained, cold",
        cold(lookup, native_handle.clone()),
        cold(walked, native_handle.clone()),
        cold(addressed, native_handle),
    );
    row(
        "flattened legacy, cold",
        cold(lookup, legacy.clone()),
        cold(walked, legacy.clone()),
        cold(addressed, legacy),
    );
    println!(
        "sizes: Value {} B, DataSource {} B, DirtiedEntry {} B, LocatorSet {} B",
        size_of::<Value>(),
        size_of::<hydra::core::data_source::DataSource>(),
        size_of::<DirtiedEntry>(),
        size_of::<LocatorSet>()
    );
}
