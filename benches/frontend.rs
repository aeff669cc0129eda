//! Frontend costs: inserting 100k rprims into the legacy render index, and marking 100k rprims
//! dirty inside one batch (with an observer receiving the consolidated notices).
//! Run: `cargo bench --bench frontend`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use hydra::core::legacy::{DirtyBitsTranslator, RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::scene_index::SceneIndexObserver;
use hydra::core::scene_index::recording::RecordingObserver;
use hydra::core::sync::Arc;
use hydra::core::tokens::tokens;
use hydra::frontend::FrontRenderIndex;

struct Empty;

impl SceneDelegate for Empty {}

fn main() {
    const N: usize = 100_000;
    let paths: Vec<Path> = (0..N)
        .map(|i| Path::parse(&format!("/World/G{}/M{i}", i / 1000)).expect("path"))
        .collect();
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Empty);
    let mut insert_best = Duration::MAX;
    let mut mark_best = Duration::MAX;
    for _ in 0..5 {
        let index = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        index.scene_index().add_observer(&observer);
        let start = Instant::now();
        index.begin_batch();
        for path in &paths {
            index
                .insert_rprim(tokens().mesh, delegate.clone(), path.clone())
                .expect("new id");
        }
        index.end_batch();
        insert_best = insert_best.min(start.elapsed());
        black_box(recorder.take());
        let start = Instant::now();
        index.begin_batch();
        for path in &paths {
            index
                .mark_rprim_dirty(path, RprimDirtyBits::POINTS | RprimDirtyBits::TRANSFORM)
                .expect("inserted");
        }
        index.end_batch();
        mark_best = mark_best.min(start.elapsed());
        black_box(recorder.take());
    }
    println!(
        "insert {N} rprims (one batch): {:.1} ms, {:.0} ns per prim",
        insert_best.as_secs_f64() * 1e3,
        insert_best.as_nanos() as f64 / N as f64
    );
    println!(
        "mark {N} rprims dirty (one batch): {:.1} ms, {:.0} ns per prim",
        mark_best.as_secs_f64() * 1e3,
        mark_best.as_nanos() as f64 / N as f64
    );
}
