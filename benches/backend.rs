//! The emulated pipeline against the direct legacy path, in the peer's scenario
//! (`peer-cpp-hydra.md`): N cubes of 8 points and 6 quads (catmullClark) with two constant
//! primvars plus points, a render delegate that keeps topology, points and transform.
//!
//! - emulated: the frontend render index, then the backend render index over its scene index
//!   (the minimal emulation chain, as the peer measured), synced with `sync_all`;
//! - emulation off (the like-for-like baseline): the same front and back render indices with
//!   the emulation switch off, the front handing prims and bits straight to the back, each
//!   prim synced by `sync_all` from the legacy delegate itself;
//! - bare loop: the reference render delegate's prims created and synced straight from the
//!   legacy delegate with no render index at all, in parallel (the floor, not a peer).
//!
//! Phases: (a) populate, (b) first sync, (d) one transform edit and sync at 10k and at 1M prims
//! (best of three alternating runs of each).
//! A counting global allocator gives the bytes the shims add per prim (live bytes after the
//! first sync, emulated minus direct), from one run of each path; it counts per thread, so it
//! costs the sync threads no contention, and it is off for the timed runs. The first sync is also timed on one thread: the work per prim without the
//! contention two sync threads meet in shared state (the delegate's lock and shared arrays,
//! the render delegate's log). Run: `cargo bench --bench backend` (`-- --quick` for
//! 10k/100k instead of 100k/1M, `-- --edits-only` for phase (d) alone, `-- --sync-only` to
//! repeat the first sync of 100k cubes, both paths, five times (for profilers), `-- --calls` for the cost of
//! each adapter `SceneDelegate` call, `-- --memory` for the bytes per prim of each stage).

// The counting allocator below is the one place this package needs `unsafe`: `GlobalAlloc` is
// an unsafe trait.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicIsize, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use hydra::backend::{BackRenderIndex as BackIndex, ReferenceRenderDelegate, RenderDelegate};
use hydra::bench::cubes::{Cubes, paths};
use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::legacy::{DirtyBitsTranslator, RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::scene_index::{RetainedSceneIndex, SceneIndex, SceneIndexHandle};
use hydra::core::schema::{PurposeSchema, VisibilitySchema, XformSchema};
use hydra::core::sync::Arc;
use hydra::core::tokens::tokens;
use hydra::frontend::FrontRenderIndex as FrontIndex;
use rayon::prelude::*;

/// Counts live heap bytes on the side of `System`. Each thread counts in its own cache line
/// (one stripe per thread, summed when read): a single shared counter would be a contended
/// atomic operation on every allocation and free of every sync thread, a cost of the
/// instrument, not of the code measured, and one that grows with the allocations the code makes.
struct Counting;

const STRIPES: usize = 64;

#[repr(align(128))]
struct Stripe(AtomicIsize);

static LIVE: [Stripe; STRIPES] = [const { Stripe(AtomicIsize::new(0)) }; STRIPES];
static NEXT_STRIPE: AtomicUsize = AtomicUsize::new(0);
/// Off while timing: the counting costs each allocation, and the paths allocate differently.
static COUNTING: AtomicBool = AtomicBool::new(true);

thread_local! {
    // Const-initialized and without a destructor: usable inside the allocator, at any point of
    // a thread's life, without allocating.
    static STRIPE: Cell<usize> = const { Cell::new(usize::MAX) };
}

fn stripe() -> &'static AtomicIsize {
    let index = STRIPE.with(|s| {
        if s.get() == usize::MAX {
            s.set(NEXT_STRIPE.fetch_add(1, Ordering::Relaxed) % STRIPES);
        }
        s.get()
    });
    &LIVE[index].0
}

// SAFETY: forwards every call to `System` unchanged and only counts sizes on the side.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            stripe().fetch_add(layout.size() as isize, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if COUNTING.load(Ordering::Relaxed) {
            stripe().fetch_sub(layout.size() as isize, Ordering::Relaxed);
        }
        // SAFETY: `ptr` came from `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Live heap bytes: exact when no other thread is allocating (every use here is between
/// phases, after the sync threads are done).
fn live() -> isize {
    LIVE.iter().map(|s| s.0.load(Ordering::Relaxed)).sum()
}

struct Phases {
    populate: Duration,
    first_sync: Duration,
    bytes: isize,
}

fn direct(paths: &[Path], delegate: &Arc<Cubes>) -> Phases {
    let before = live();
    let render = ReferenceRenderDelegate::new();
    let start = Instant::now();
    let mut prims: Vec<_> = paths
        .iter()
        .map(|p| (p, render.create_rprim(tokens().mesh, p)))
        .collect();
    let populate = start.elapsed();
    let start = Instant::now();
    let scene: &dyn SceneDelegate = delegate.as_ref();
    prims.par_iter_mut().for_each(|(id, prim)| {
        let mut bits = RprimDirtyBits::ALL_DIRTY;
        prim.sync(scene, id, &mut bits);
    });
    let first_sync = start.elapsed();
    let bytes = live() - before;
    drop(prims);
    Phases {
        populate,
        first_sync,
        bytes,
    }
}

fn emulated(paths: &[Path], delegate: &Arc<Cubes>) -> (Phases, FrontIndex, BackIndex) {
    through_render_indices(paths, delegate, true)
}

/// The front and back render indices with scene index emulation on or off.
fn through_render_indices(
    paths: &[Path],
    delegate: &Arc<Cubes>,
    emulation: bool,
) -> (Phases, FrontIndex, BackIndex) {
    let before = live();
    let translator = Arc::new(DirtyBitsTranslator::new());
    let render = Arc::new(ReferenceRenderDelegate::new());
    let (front, back) = if emulation {
        let front = FrontIndex::new(translator.clone());
        let back = BackIndex::new(front.scene_index(), render, translator);
        (front, back)
    } else {
        let nothing: SceneIndexHandle = RetainedSceneIndex::new();
        let back = BackIndex::new(nothing, render, translator.clone());
        let front = FrontIndex::without_emulation(translator, back.direct_sink());
        (front, back)
    };
    let start = Instant::now();
    front.begin_batch();
    let legacy: Arc<dyn SceneDelegate> = delegate.clone();
    for path in paths {
        front
            .insert_rprim(tokens().mesh, legacy.clone(), path.clone())
            .expect("new id");
    }
    front.end_batch();
    let populate = start.elapsed();
    let start = Instant::now();
    back.sync_all();
    let first_sync = start.elapsed();
    let bytes = live() - before;
    (
        Phases {
            populate,
            first_sync,
            bytes,
        },
        front,
        back,
    )
}

/// Live bytes per prim after each stage of building the emulated pipeline.
fn memory_report() {
    let ids = paths(100_000);
    let delegate = Arc::new(Cubes::new(&ids));
    let per = |bytes: isize| bytes / ids.len() as isize;
    let start = live();
    let translator = Arc::new(DirtyBitsTranslator::new());
    let front = FrontIndex::new(translator.clone());
    let legacy: Arc<dyn SceneDelegate> = delegate.clone();
    front.begin_batch();
    for path in &ids {
        front
            .insert_rprim(tokens().mesh, legacy.clone(), path.clone())
            .expect("new id");
    }
    front.end_batch();
    let after_front = live();
    let render = ReferenceRenderDelegate::new();
    let back = BackIndex::new(front.scene_index(), Arc::new(render), translator);
    let after_back = live();
    back.sync_all();
    let after_sync = live();
    println!(
        "live bytes per prim: frontend {} B, backend table and prims {} B, first sync (caches and delegate state) {} B",
        per(after_front - start),
        per(after_back - after_front),
        per(after_sync - after_back)
    );
}

/// Live heap bytes per prim the flattening's cache keeps for each flattened attribute read
/// alone of every prim of a wide retained scene (101k prims; issue 17's bar: 64 B per
/// attribute, beside the value itself: a world matrix is 128 B), then for all three.
fn flattening_memory_report() {
    let (input, paths) = hydra::bench::filters::wide_scene(1000, 100);
    let handle: SceneIndexHandle = input.clone();
    let xform = |data: &hydra::core::data_source::ContainerHandle| {
        let matrix = XformSchema::from_prim(data).and_then(|x| x.matrix());
        std::hint::black_box(matrix.map(|m| m.value(0.0)));
    };
    let visibility = |data: &hydra::core::data_source::ContainerHandle| {
        let visible = VisibilitySchema::from_prim(data).and_then(|v| v.visibility());
        std::hint::black_box(visible.map(|v| v.value(0.0)));
    };
    let purpose = |data: &hydra::core::data_source::ContainerHandle| {
        let purpose = PurposeSchema::from_prim(data).and_then(|p| p.purpose());
        std::hint::black_box(purpose.map(|p| p.value(0.0)));
    };
    let all = |data: &hydra::core::data_source::ContainerHandle| {
        xform(data);
        visibility(data);
        purpose(data);
    };
    type Read<'a> = &'a dyn Fn(&hydra::core::data_source::ContainerHandle);
    let reads: [(&str, Read); 4] = [
        ("xform", &xform),
        ("visibility", &visibility),
        ("purpose", &purpose),
        ("all three", &all),
    ];
    println!(
        "flattening cache, live bytes per prim, {} prims read:",
        paths.len()
    );
    for (name, read) in reads {
        let before = live();
        let flattening = FlatteningSceneIndex::new(handle.clone());
        for path in &paths {
            if let Some(data) = flattening.prim(path).data {
                read(&data);
            }
        }
        let bytes = live() - before;
        println!("  {name:<11} {:5} B", bytes / paths.len() as isize);
        drop(flattening);
    }
}

/// Nanoseconds per `SceneDelegate` call of the backend adapter over the emulated scene, per
/// method: where the emulated first sync spends its time.
fn calls_report() {
    let ids = paths(100_000);
    let delegate = Arc::new(Cubes::new(&ids));
    let (_, _front, back) = emulated(&ids, &delegate);
    let adapter = back.scene_delegate();
    let adapter: &dyn SceneDelegate = &adapter;
    let time = |name: &str, f: &dyn Fn(&Path)| {
        let start = Instant::now();
        for id in &ids {
            f(id);
        }
        println!(
            "  {name:<16} {:6.0} ns per call",
            start.elapsed().as_nanos() as f64 / ids.len() as f64
        );
    };
    println!("adapter calls over the emulated scene, 100k prims:");
    time("transform", &|id| {
        std::hint::black_box(adapter.transform(id));
    });
    time("mesh_topology", &|id| {
        std::hint::black_box(adapter.mesh_topology(id));
    });
    time("get(points)", &|id| {
        std::hint::black_box(adapter.get(id, tokens().points));
    });
    time("visible", &|id| {
        std::hint::black_box(adapter.visible(id));
    });
    time("render_tag", &|id| {
        std::hint::black_box(adapter.render_tag(id));
    });
    time("material_id", &|id| {
        std::hint::black_box(adapter.material_id(id));
    });
    time("direct transform", &|id| {
        std::hint::black_box(delegate.transform(id));
    });
}

fn one_edit(front: &FrontIndex, back: &BackIndex, id: &Path, edits: usize) -> f64 {
    let start = Instant::now();
    for _ in 0..edits {
        front
            .mark_rprim_dirty(id, RprimDirtyBits::TRANSFORM)
            .expect("inserted");
        back.sync_all();
    }
    start.elapsed().as_nanos() as f64 / edits as f64
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let edits_only = std::env::args().any(|a| a == "--edits-only");
    if std::env::args().any(|a| a == "--memory") {
        memory_report();
        flattening_memory_report();
        return;
    }
    if std::env::args().any(|a| a == "--calls") {
        calls_report();
        return;
    }
    if std::env::args().any(|a| a == "--sync-only") {
        COUNTING.store(false, Ordering::Relaxed);
        let ids = paths(100_000);
        let delegate = Arc::new(Cubes::new(&ids));
        let per = |t: Duration| t.as_nanos() as f64 / ids.len() as f64;
        for _ in 0..5 {
            let d = direct(&ids, &delegate);
            let (e, _front, _back) = emulated(&ids, &delegate);
            println!(
                "first sync: direct {:.0} ns/prim, emulated {:.0} ns/prim, ratio {:.2}",
                per(d.first_sync),
                per(e.first_sync),
                e.first_sync.as_secs_f64() / d.first_sync.as_secs_f64()
            );
        }
        return;
    }
    let (small, large) = if quick {
        (10_000, 100_000)
    } else {
        (100_000, 1_000_000)
    };
    if !edits_only {
        sync_report(small);
    }
    edit_report(quick, large);
}

/// The best of three runs of each path: bare loop, emulation off, emulated (first sync and
/// populate each the best of its own).
fn best_of_three(ids: &[Path], delegate: &Arc<Cubes>) -> [Phases; 3] {
    let keep_best = |best: &mut Option<Phases>, next: Phases| match best {
        Some(b) => {
            b.first_sync = b.first_sync.min(next.first_sync);
            b.populate = b.populate.min(next.populate);
        }
        None => *best = Some(next),
    };
    let mut best: [Option<Phases>; 3] = [None, None, None];
    for _ in 0..3 {
        keep_best(&mut best[0], direct(ids, delegate));
        keep_best(&mut best[1], through_render_indices(ids, delegate, false).0);
        keep_best(&mut best[2], through_render_indices(ids, delegate, true).0);
    }
    best.map(|b| b.expect("ran"))
}

fn sync_report(small: usize) {
    let ids = paths(small);
    let delegate = Arc::new(Cubes::new(&ids));
    // Bytes from one run of each path with the allocator counting; then every timed run
    // (these and the edits) with counting off, so that the instrument taxes neither path (it
    // costs per allocation, and the emulated path allocates more).
    let direct_bytes = direct(&ids, &delegate).bytes;
    let off_bytes = through_render_indices(&ids, &delegate, false).0.bytes;
    let emulated_bytes = emulated(&ids, &delegate).0.bytes;
    COUNTING.store(false, Ordering::Relaxed);
    let [d, off, e] = best_of_three(&ids, &delegate);
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let [d1, off1, e1] = one_thread.install(|| best_of_three(&ids, &delegate));
    println!(
        "{small} cubes, emulated (frontend + backend) vs emulation off (same render indices, the like-for-like baseline), best of 3, {} sync threads:",
        rayon::current_num_threads()
    );
    let per = |t: Duration| t.as_nanos() as f64 / small as f64;
    let switched = |label: &str, off: Duration, emulated: Duration, bar: &str| {
        println!(
            "  {label:<15} off    {:8.1} ms ({:6.0} ns/prim)   emulated {:8.1} ms ({:6.0} ns/prim)   ratio {:.2}{bar}",
            off.as_secs_f64() * 1e3,
            per(off),
            emulated.as_secs_f64() * 1e3,
            per(emulated),
            emulated.as_secs_f64() / off.as_secs_f64()
        );
    };
    switched(
        "(a) populate:",
        off.populate,
        e.populate,
        "   (bar: at most 1.5)",
    );
    switched(
        "(b) first sync:",
        off.first_sync,
        e.first_sync,
        "   (bar: at most 2, aim 1.2)",
    );
    switched(
        "    one thread:",
        off1.first_sync,
        e1.first_sync,
        "   (bar: at most 2, aim 1.2)",
    );
    println!(
        "  live bytes after first sync: emulation off {} B/prim, emulated {} B/prim, emulation adds {} B/prim",
        off_bytes / small as isize,
        emulated_bytes / small as isize,
        (emulated_bytes - off_bytes) / small as isize
    );
    println!("against the bare loop (no render index; the floor):");
    let line = |label: &str, direct: Duration, emulated: Duration, bar: &str| {
        let per = |t: Duration| t.as_nanos() as f64 / small as f64;
        println!(
            "  {label:<15} direct {:8.1} ms ({:6.0} ns/prim)   emulated {:8.1} ms ({:6.0} ns/prim)   ratio {:.2}{bar}",
            direct.as_secs_f64() * 1e3,
            per(direct),
            emulated.as_secs_f64() * 1e3,
            per(emulated),
            emulated.as_secs_f64() / direct.as_secs_f64()
        );
    };
    line("(a) populate:", d.populate, e.populate, "");
    line(
        "(b) first sync:",
        d.first_sync,
        e.first_sync,
        "   (bar: at most 3, aim 1.5)",
    );
    line(
        "    one thread:",
        d1.first_sync,
        e1.first_sync,
        "   (the work per prim, without contention)",
    );
    println!(
        "  live bytes after first sync: direct {} B/prim, emulated {} B/prim, the shims add {} B/prim   (bar: at most 512, aim 128)",
        direct_bytes / small as isize,
        emulated_bytes / small as isize,
        (emulated_bytes - direct_bytes) / small as isize
    );
}

/// Phase (d): both scenes stay built, and their edit loops alternate three times (the best of
/// each kept), so that a burst of machine noise lands on one sample, not on one size.
fn edit_report(quick: bool, large: usize) {
    COUNTING.store(false, Ordering::Relaxed);
    let edits = if quick { 2_000 } else { 10_000 };
    let small_ids = paths(10_000);
    let small_delegate = Arc::new(Cubes::new(&small_ids));
    let (_, front_small, back_small) = emulated(&small_ids, &small_delegate);
    let large_ids = paths(large);
    let large_delegate = Arc::new(Cubes::new(&large_ids));
    let (_, front_large, back_large) = emulated(&large_ids, &large_delegate);
    let (mut edit_small, mut edit_large) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        edit_small = edit_small.min(one_edit(
            &front_small,
            &back_small,
            &small_ids[5_000],
            edits,
        ));
        edit_large = edit_large.min(one_edit(
            &front_large,
            &back_large,
            &large_ids[large / 2],
            edits,
        ));
    }
    println!(
        "  (d) one transform edit + sync: 10000 prims {edit_small:.0} ns, {large} prims {edit_large:.0} ns, ratio {:.2}   (bar: at most 1.5)",
        edit_large / edit_small
    );
}
