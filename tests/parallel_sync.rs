//! Parallel sync of 100k prims on a rayon pool of 8 threads while another thread reads the same
//! scene index: the same result as a sequential sync. There is no data race to look for: the
//! types make one impossible (scene indices and data sources are `Send + Sync`, prims are `Send`
//! and each is synced by one thread holding `&mut` to it), so the test checks the result.

use glam::{DMat4, DVec3};
use hydra::backend::{BackRenderIndex, ReferenceRenderDelegate};
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::legacy::DirtyBitsTranslator;
use hydra::core::path::Path;
use hydra::core::scene_index::{PrimEntry, PrimView, RetainedSceneIndex, SceneIndexHandle};
use hydra::core::schema::XformSchema;
use hydra::core::sync::{Arc, AtomicBool, Ordering};
use hydra::core::tokens::tokens;

#[test]
fn parallel_sync_of_100k_prims_matches_a_sequential_one_while_another_thread_reads() {
    let source = RetainedSceneIndex::new();
    let entries: Vec<PrimEntry> = (0..100_000)
        .map(|i| {
            let xform = XformSchema::builder()
                .matrix(DMat4::from_translation(DVec3::new(i as f64, 0.0, 0.0)))
                .build();
            let data = RetainedContainer::handle([(tokens().xform, xform.into())]);
            PrimEntry::new(
                Path::parse(&format!("/G{}/M{i}", i % 100)).unwrap(),
                tokens().mesh,
                Some(data),
            )
        })
        .collect();
    source.add_prims(entries);
    let input: SceneIndexHandle = source.clone();
    let scene: SceneIndexHandle = FlatteningSceneIndex::new(input);
    let translator = Arc::new(DirtyBitsTranslator::new());
    let parallel = ReferenceRenderDelegate::new();
    let sequential = ReferenceRenderDelegate::new();
    let a = BackRenderIndex::new(
        scene.clone(),
        Arc::new(parallel.clone()),
        translator.clone(),
    );
    let b = BackRenderIndex::new(scene.clone(), Arc::new(sequential.clone()), translator);
    let done = AtomicBool::new(false);
    std::thread::scope(|threads| {
        let reader = threads.spawn(|| {
            // At least one pass, however fast the sync: the count below must not depend on timing.
            let mut reads = 0usize;
            loop {
                for path in PrimView::new(scene.as_ref(), Path::root()).take(5_000) {
                    if let Some(data) = scene.prim(&path).data {
                        reads += usize::from(XformSchema::from_prim(&data).is_some());
                    }
                }
                if done.load(Ordering::Acquire) {
                    break reads;
                }
            }
        });
        let stats = rayon::ThreadPoolBuilder::new()
            .num_threads(8)
            .build()
            .unwrap()
            .install(|| a.sync_all());
        assert_eq!(stats.rprims, 100_000);
        done.store(true, Ordering::Release);
        assert!(
            reader.join().unwrap() > 0,
            "the reader read flattened transforms"
        );
    });
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| b.sync_all());
    let (held, expected) = (parallel.snapshot(), sequential.snapshot());
    assert_eq!(held.geometry.len(), 100_000);
    assert_eq!(held.geometry, expected.geometry);
}
