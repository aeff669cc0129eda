//! The pipeline under concurrent use: a scene index read from 8 threads while notices flow
//! through it, and parallel syncs while prims are removed and inserted from another thread.
//! Each ends in a state checked exactly against what the edits said.

use std::collections::BTreeSet;

use hydra::core::legacy::{RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::schema::XformSchema;
use hydra::core::sync::{Arc, AtomicBool, AtomicU64, Ordering};
use hydra::core::tokens::tokens;
use hydra::testing::{GenerationMeshes, ReferencePipeline};

fn mesh(k: usize) -> Path {
    Path::parse(&format!("/World/G{}/M{k}", k % 10)).expect("a prim path")
}

fn world_x(pipeline: &ReferencePipeline, id: &Path) -> Option<f64> {
    let data = pipeline.terminal().prim(id).data?;
    let matrix = XformSchema::from_prim(&data)?.matrix()?.value(0.0).ok()?;
    Some(matrix.w_axis.x)
}

#[test]
fn eight_threads_read_the_terminal_scene_while_notices_flow() {
    let pipeline = ReferencePipeline::new();
    let delegate = Arc::new(GenerationMeshes::new(0));
    let handle: Arc<dyn SceneDelegate> = delegate.clone();
    let count = 2_000;
    for k in 0..count {
        pipeline
            .front()
            .insert_rprim(tokens().mesh, handle.clone(), mesh(k))
            .unwrap();
    }
    let generations = 30;
    let done = AtomicBool::new(false);
    let published = AtomicU64::new(0);
    std::thread::scope(|threads| {
        let readers: Vec<_> = (0..8)
            .map(|reader| {
                let (pipeline, done, delegate, published) =
                    (&pipeline, &done, &delegate, &published);
                threads.spawn(move || {
                    let mut reads = 0u64;
                    let mut k = reader;
                    while !done.load(Ordering::Acquire) {
                        // A value read is one the delegate gave (never ahead of it), and never
                        // older than a generation whose notice was delivered before the read.
                        let floor = published.load(Ordering::SeqCst) as f64;
                        let x = world_x(pipeline, &mesh(k % count)).expect("every mesh is there");
                        let ceiling = delegate.generation.load(Ordering::SeqCst) as f64;
                        assert!(
                            x.fract() == 0.0 && floor <= x && x <= ceiling,
                            "read {x} outside {floor}..={ceiling}"
                        );
                        reads += 1;
                        k += 8;
                    }
                    reads
                })
            })
            .collect();
        for generation in 1..=generations {
            delegate.generation.store(generation, Ordering::SeqCst);
            pipeline
                .front()
                .mark_all_rprims_dirty(RprimDirtyBits::TRANSFORM)
                .unwrap();
            published.store(generation, Ordering::SeqCst);
            let stats = pipeline.sync();
            assert_eq!(stats.rprims, count);
        }
        done.store(true, Ordering::Release);
        for reader in readers {
            assert!(reader.join().expect("a reader") > 0);
        }
    });
    // Nothing stale survived the notices: every read and every synced prim has the last value.
    let last = generations as f64;
    for k in 0..count {
        assert_eq!(world_x(&pipeline, &mesh(k)), Some(last));
    }
    let scene = pipeline.reference.snapshot();
    assert_eq!(scene.geometry.len(), count);
    assert!(
        scene
            .geometry
            .values()
            .all(|g| g.transform.w_axis.x == last)
    );
}

#[test]
fn parallel_syncs_while_another_thread_removes_and_inserts_prims() {
    for emulation in [true, false] {
        let pipeline = ReferencePipeline::with_emulation(emulation);
        let delegate = Arc::new(GenerationMeshes::new(1));
        let handle: Arc<dyn SceneDelegate> = delegate.clone();
        let count = 1_000;
        let mut live: BTreeSet<usize> = (0..count).collect();
        for &k in &live {
            pipeline
                .front()
                .insert_rprim(tokens().mesh, handle.clone(), mesh(k))
                .unwrap();
        }
        let done = AtomicBool::new(false);
        let syncing_started = AtomicBool::new(false);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        std::thread::scope(|threads| {
            let syncing = threads.spawn(|| {
                let mut syncs = 0;
                loop {
                    syncing_started.store(true, Ordering::Release);
                    let stats = pool.install(|| pipeline.sync());
                    assert!(stats.failed.is_empty(), "{:?}", stats.failed);
                    syncs += 1;
                    if done.load(Ordering::Acquire) {
                        break syncs;
                    }
                }
            });
            // The edits start once a sync is under way, however the threads are scheduled (on
            // a loaded machine the editor could otherwise finish before the first sync).
            while !syncing_started.load(Ordering::Acquire) {
                std::thread::yield_now();
            }
            // Remove every third prim, insert new ones, move the rest: 20 rounds.
            let mut next = count;
            for round in 0..20u64 {
                let doomed: Vec<usize> = live
                    .iter()
                    .copied()
                    .filter(|k| k % 3 == (round % 3) as usize)
                    .take(30)
                    .collect();
                for k in doomed {
                    pipeline.front().remove_rprim(&mesh(k)).unwrap();
                    live.remove(&k);
                }
                for _ in 0..25 {
                    pipeline
                        .front()
                        .insert_rprim(tokens().mesh, handle.clone(), mesh(next))
                        .unwrap();
                    live.insert(next);
                    next += 1;
                }
                delegate.generation.store(round + 2, Ordering::SeqCst);
                for &k in live.iter().step_by(7) {
                    pipeline
                        .front()
                        .mark_rprim_dirty(&mesh(k), RprimDirtyBits::TRANSFORM)
                        .unwrap();
                }
            }
            done.store(true, Ordering::Release);
            assert!(syncing.join().expect("the sync thread") > 0);
        });
        // One more sync catches up with whatever arrived during the last one.
        assert!(pipeline.sync().failed.is_empty());
        let scene = pipeline.reference.snapshot();
        let held: BTreeSet<Path> = scene.geometry.keys().cloned().collect();
        let expected: BTreeSet<Path> = live.iter().map(|&k| mesh(k)).collect();
        assert_eq!(held, expected, "emulation {emulation}");
        let last = 21.0;
        for (k, id) in live.iter().map(|&k| (k, mesh(k))) {
            let x = scene.geometry[&id].transform.w_axis.x;
            // Marked in the last round: the last generation; others hold the generation of
            // their last sync, never a value the delegate did not give.
            assert!(x.fract() == 0.0 && (1.0..=last).contains(&x), "{id}: {x}");
            if live.iter().step_by(7).any(|&m| m == k) {
                assert_eq!(x, last, "{id} (emulation {emulation})");
            }
        }
        assert_eq!(pipeline.sync().rprims, 0, "nothing left dirty");
    }
}
