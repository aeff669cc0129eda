//! Model-checked concurrency (shuttle): the interleavings of real scene-index code, explored
//! with the locks and atomics of `sync` swapped for shuttle's. Run with
//! `cargo test -p hydra-core --features shuttle --lib model_check`; each test explores a
//! bounded number of random schedules.

use glam::{DMat4, DVec3};
use shuttle::thread;

use crate::data_source::ContainerHandle;
use crate::data_source::retained::RetainedContainer;
use crate::filters::flattening::FlatteningSceneIndex;
use crate::scene_index::recording::RecordingObserver;
use crate::scene_index::{
    PrimEntry, RetainedSceneIndex, SceneIndex, SceneIndexHandle, SceneIndexObserver,
};
use crate::schema::XformSchema;
use crate::sync::Arc;
use crate::testing::p;
use crate::tokens::tokens;

const SCHEDULES: usize = 3_000;

/// Explores `SCHEDULES` random schedules of `test`, on stacks large enough for debug builds
/// (shuttle's default stack is too small for an unoptimized scene index).
fn check(test: impl Fn() + Send + Sync + 'static) {
    let mut config = shuttle::Config::new();
    config.stack_size = 1 << 20;
    let scheduler = shuttle::scheduler::RandomScheduler::new(SCHEDULES);
    shuttle::Runner::new(scheduler, config).run(test);
}

fn translated(x: f64) -> Option<ContainerHandle> {
    Some(RetainedContainer::handle([(
        tokens().xform,
        XformSchema::builder()
            .matrix(DMat4::from_translation(DVec3::new(x, 0.0, 0.0)))
            .build()
            .into(),
    )]))
}

fn world_x(data: &ContainerHandle) -> f64 {
    XformSchema::from_prim(data)
        .and_then(|s| s.matrix())
        .and_then(|m| m.value(0.0).ok())
        .map_or(f64::NAN, |m| m.w_axis.x)
}

fn read(scene: &FlatteningSceneIndex, path: &str) -> f64 {
    world_x(&scene.prim(&p(path)).data.unwrap())
}

/// A reader (through a handle got before the edit, and through fresh ones) races a resync of
/// the parent; whatever the interleaving, the cache ends with the new values.
#[test]
fn the_flattening_cache_never_keeps_a_value_a_notice_invalidated() {
    check(|| {
        let input = RetainedSceneIndex::new();
        input.add_prims(vec![
            PrimEntry::new(p("/A"), tokens().xform, translated(1.0)),
            PrimEntry::new(p("/A/B"), tokens().xform, None),
        ]);
        let handle: SceneIndexHandle = input.clone();
        let flat = FlatteningSceneIndex::new(handle);
        let early = flat.prim(&p("/A")).data.unwrap();
        let reader = {
            let flat = flat.clone();
            thread::spawn(move || {
                let late = world_x(&early);
                let child = read(&flat, "/A/B");
                let fresh = read(&flat, "/A");
                (late, child, fresh)
            })
        };
        input.add_prims(vec![PrimEntry::new(
            p("/A"),
            tokens().xform,
            translated(2.0),
        )]);
        let (late, child, fresh) = reader.join().unwrap();
        // Racing reads may see either value...
        for seen in [late, child, fresh] {
            assert!(seen == 1.0 || seen == 2.0, "{seen}");
        }
        // ...but nothing read before the notice survives it.
        assert_eq!(read(&flat, "/A"), 2.0);
        assert_eq!(read(&flat, "/A/B"), 2.0);
    });
}

/// Observers added and removed on other threads while notices are sent: one registered
/// throughout gets every notice exactly once, in order; one removed before a send starts gets
/// nothing of it.
#[test]
fn the_observer_registry_delivers_every_notice_while_it_changes() {
    check(|| {
        let scene = RetainedSceneIndex::new();
        let steady = RecordingObserver::new();
        let steady_handle: Arc<dyn SceneIndexObserver> = steady.clone();
        scene.add_observer(&steady_handle);
        let leaving = RecordingObserver::new();
        let leaving_handle: Arc<dyn SceneIndexObserver> = leaving.clone();
        scene.add_observer(&leaving_handle);
        let churn = {
            let scene = scene.clone();
            thread::spawn(move || {
                for _ in 0..2 {
                    let passing: Arc<dyn SceneIndexObserver> = RecordingObserver::new();
                    scene.add_observer(&passing);
                    scene.remove_observer(&passing);
                }
            })
        };
        let remover = {
            let scene = scene.clone();
            let leaving_handle = leaving_handle.clone();
            thread::spawn(move || scene.remove_observer(&leaving_handle))
        };
        scene.add_prims(vec![PrimEntry::new(p("/A"), tokens().mesh, None)]);
        remover.join().unwrap();
        let before = leaving.take().len();
        scene.add_prims(vec![PrimEntry::new(p("/B"), tokens().mesh, None)]);
        churn.join().unwrap();
        assert!(before <= 1);
        assert!(leaving.take().is_empty(), "removed before the send began");
        assert_eq!(
            steady.take_transcript(),
            "added /A (mesh)\n--\nadded /B (mesh)\n"
        );
    });
}
