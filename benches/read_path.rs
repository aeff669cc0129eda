//! The read path, candidate by candidate: reading one field of 100k prims (a local matrix, a
//! flattened world matrix) through the schema's view (`XformSchema::from_prim(..).matrix()`, a
//! handle, a virtual call and a lookup per level) and through the schema's reader
//! (`XformSchema::read(..).matrix(t)`, the container's transform group read, no handle per
//! level), beside the prim lookup alone, the three taking turns within each repeat (the best
//! of each kept), for the three kinds of prim the pipeline serves: retained (native), legacy (a
//! delegate call behind the field) and flattened (cold: a new flattening per run, so each read
//! computes and caches); retained prims as cubes (a mesh, primvars and a transform each) and as
//! prims holding only a transform (the filters bench's wide scene). Also the sizes of the
//! types a read moves.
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
use hydra::core::schema::XformSchema;
use hydra::core::sync::Arc;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::frontend::FrontRenderIndex;

const N: usize = 100_000;

/// The best of `repeats` runs of each of `runs`, in ns per prim; the runs take turns, so a
/// slower spell of the machine falls on all of them.
fn best<const K: usize>(repeats: usize, mut runs: [&mut dyn FnMut() -> Duration; K]) -> [f64; K] {
    let mut best = [Duration::MAX; K];
    for _ in 0..repeats {
        for (run, best) in runs.iter_mut().zip(&mut best) {
            *best = (*best).min(run());
        }
    }
    best.map(|b| b.as_nanos() as f64 / N as f64)
}

fn lookup(scene: &dyn SceneIndex, ids: &[Path]) -> Duration {
    let start = Instant::now();
    for id in ids {
        black_box(scene.prim(id).data);
    }
    start.elapsed()
}

fn viewed(scene: &dyn SceneIndex, ids: &[Path]) -> Duration {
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

fn read(scene: &dyn SceneIndex, ids: &[Path]) -> Duration {
    let start = Instant::now();
    for id in ids {
        let data = scene.prim(id).data;
        let matrix: Option<DMat4> = data.as_ref().and_then(|d| XformSchema::read(d).matrix(0.0));
        black_box(matrix);
    }
    start.elapsed()
}

/// The three reads of `ids` in `scene`, taking turns.
fn row(repeats: usize, scene: &dyn SceneIndex, ids: &[Path]) -> [f64; 3] {
    best(
        repeats,
        [
            &mut || lookup(scene, ids),
            &mut || viewed(scene, ids),
            &mut || read(scene, ids),
        ],
    )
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
        "{:>28} {:>8} {:>8} {:>8} {:>12} {:>12}",
        "", "lookup", "view", "reader", "view/lookup", "reader/lookup"
    );
    let print = |name: &str, [lookup, view, reader]: [f64; 3]| {
        println!(
            "{name:>28} {lookup:8.1} {view:8.1} {reader:8.1} {:12.2} {:12.2}",
            view / lookup,
            reader / lookup
        );
    };
    print(
        "retained (local matrix)",
        row(repeats, retained.as_ref(), &ids),
    );
    print(
        "retained, transforms only",
        row(repeats, wide.as_ref(), &wide_ids[..N]),
    );
    print(
        "legacy (a delegate call)",
        row(repeats, legacy.as_ref(), &ids),
    );
    // Cold: a new flattening per run, so each read computes and caches.
    let cold = |input: &SceneIndexHandle| {
        let fresh = |read: fn(&dyn SceneIndex, &[Path]) -> Duration| {
            let input = input.clone();
            let ids = &ids;
            move || read(FlatteningSceneIndex::new(input.clone()).as_ref(), ids)
        };
        let (mut a, mut b, mut c) = (fresh(lookup), fresh(viewed), fresh(read));
        best(repeats, [&mut a, &mut b, &mut c])
    };
    let native_handle: SceneIndexHandle = retained.clone();
    print("flattened retained, cold", cold(&native_handle));
    print("flattened legacy, cold", cold(&legacy));
    println!(
        "sizes: Value {} B, DataSource {} B, DirtiedEntry {} B, LocatorSet {} B",
        size_of::<Value>(),
        size_of::<hydra::core::data_source::DataSource>(),
        size_of::<DirtiedEntry>(),
        size_of::<LocatorSet>()
    );
}
