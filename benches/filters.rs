//! Benchmarks of the standard filters, reporting the ratios the filter issue asks for, each
//! measured within this one run (machines are noisy; compare ratios, not lone times).
//!
//! Run: `cargo bench --bench filters` (add `-- --quick` for smaller repeat counts).
//!
//! - flattening every prim of a wide 10k-prim scene and of a 1000-deep chain (cold cache):
//!   per-prim cost, deep / wide ratio, f64 / f32 ratio, and the ratio to the 11.8 ns/prim floor
//!   of `numerics-and-floors.md`;
//! - an xform edit at the root of N fully cached prims, N from 12.6k to 404k: the cost per
//!   entry, and T(2N) / T(N) (see `root_edit_report` for the sizes);
//! - an xform edit on one leaf of a 10k and of a 1M prim scene: the cost ratio;
//! - a 10k-entry Dirtied batch through 8 pass-through filters: entry-filter steps per second;
//! - dependency forwarding: removing 5k and 10k dependents: T(10k) / T(5k).

use std::hint::black_box;
use std::time::{Duration, Instant};

use glam::{DMat4, DVec3};
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::data_source::{ContainerHandle, DataSource};
use hydra::core::filters::dependency_forwarding::DependencyForwardingSceneIndex;
use hydra::core::filters::flattening::{FlatteningSceneIndex, Precision};
use hydra::core::filters::notice_batching::NoticeBatchingSceneIndex;
use hydra::core::locator::Locator;
use hydra::core::locator_set::LocatorSet;
use hydra::core::path::Path;
use hydra::core::scene_index::{
    AddedEntry, DirtiedEntry, NoticeSender, Prim, PrimEntry, RemovedEntry, RetainedSceneIndex,
    SceneIndex, SceneIndexHandle, SceneIndexObserver,
};
use hydra::core::schema::{DependenciesSchema, DependencySchema, XformSchema};
use hydra::core::sync::{Arc, AtomicU64, Ordering};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;

/// Best of `repeats` runs of `f` (setup excluded by the caller).
fn best_of<T>(repeats: usize, mut f: impl FnMut() -> T) -> Duration {
    (0..repeats)
        .map(|_| {
            let start = Instant::now();
            black_box(f());
            start.elapsed()
        })
        .min()
        .expect("at least one repeat")
}

fn xform_data(x: f64) -> ContainerHandle {
    let xform = XformSchema::builder()
        .matrix(DMat4::from_translation(DVec3::new(x, 1.0, 0.0)))
        .reset_xform_stack(false)
        .build();
    RetainedContainer::handle([(tokens().xform, DataSource::Container(xform))])
}

/// `/W/G{i}/P{j}`: `groups` groups of `per_group` prims, every prim with a transform.
fn wide_scene(groups: usize, per_group: usize) -> (Arc<RetainedSceneIndex>, Vec<Path>) {
    let scene = RetainedSceneIndex::new();
    let data = xform_data(1.0);
    let root = Path::parse("/W").unwrap();
    let mut entries = vec![PrimEntry::new(
        root.clone(),
        tokens().xform,
        Some(data.clone()),
    )];
    for g in 0..groups {
        let group = root.append_child(Token::new(&format!("G{g}"))).unwrap();
        entries.push(PrimEntry::new(
            group.clone(),
            tokens().xform,
            Some(data.clone()),
        ));
        for p in 0..per_group {
            entries.push(PrimEntry::new(
                group.append_child(Token::new(&format!("P{p}"))).unwrap(),
                tokens().mesh,
                Some(data.clone()),
            ));
        }
    }
    let paths = entries.iter().map(|e| e.path.clone()).collect();
    scene.add_prims(entries);
    (scene, paths)
}

fn chain_scene(depth: usize) -> (Arc<RetainedSceneIndex>, Vec<Path>) {
    let scene = RetainedSceneIndex::new();
    let data = xform_data(1.0);
    let name = Token::new("L");
    let mut path = Path::root();
    let mut entries = Vec::with_capacity(depth);
    for _ in 0..depth {
        path = path.append_child(name).unwrap();
        entries.push(PrimEntry::new(
            path.clone(),
            tokens().xform,
            Some(data.clone()),
        ));
    }
    let paths = entries.iter().map(|e| e.path.clone()).collect();
    scene.add_prims(entries);
    (scene, paths)
}

fn read_world(scene: &dyn SceneIndex, path: &Path) -> DMat4 {
    let data = scene.prim(path).data.expect("prim data");
    XformSchema::from_prim(&data)
        .expect("xform")
        .matrix()
        .expect("matrix")
        .value(0.0)
        .expect("matrix value")
}

/// Per-prim nanoseconds to read every prim's flattened matrix again, all cached.
fn warm_reads(input: &Arc<RetainedSceneIndex>, paths: &[Path], repeats: usize) -> f64 {
    let handle: SceneIndexHandle = input.clone();
    let flattening = FlatteningSceneIndex::new(handle);
    for path in paths {
        black_box(read_world(flattening.as_ref(), path));
    }
    let time = best_of(repeats, || {
        for path in paths {
            black_box(read_world(flattening.as_ref(), path));
        }
    });
    time.as_nanos() as f64 / paths.len() as f64
}

/// Per-prim nanoseconds to read every prim's *local* matrix from the input (lookup, schema,
/// value; no flattening): what any flattening scene index over this input pays at least.
fn local_reads(input: &Arc<RetainedSceneIndex>, paths: &[Path], repeats: usize) -> f64 {
    let time = best_of(repeats, || {
        for path in paths {
            black_box(read_world(input.as_ref(), path));
        }
    });
    time.as_nanos() as f64 / paths.len() as f64
}

/// Per-prim nanoseconds of the input lookup alone (the retained scene index's `prim`).
fn input_reads(input: &Arc<RetainedSceneIndex>, paths: &[Path], repeats: usize) -> f64 {
    let time = best_of(repeats, || {
        for path in paths {
            black_box(input.prim(path));
        }
    });
    time.as_nanos() as f64 / paths.len() as f64
}

/// Per-prim nanoseconds to flatten every prim once, from a cold cache.
fn flatten_all(
    input: &Arc<RetainedSceneIndex>,
    paths: &[Path],
    precision: Precision,
    repeats: usize,
) -> f64 {
    let handle: SceneIndexHandle = input.clone();
    let mut total = Duration::MAX;
    for _ in 0..repeats {
        let flattening = FlatteningSceneIndex::with_precision(handle.clone(), precision);
        let start = Instant::now();
        for path in paths {
            black_box(read_world(flattening.as_ref(), path));
        }
        total = total.min(start.elapsed());
    }
    total.as_nanos() as f64 / paths.len() as f64
}

struct Counter(AtomicU64);

impl SceneIndexObserver for Counter {
    fn prims_added(&self, _: &dyn SceneIndex, entries: &[AddedEntry]) {
        self.0.fetch_add(entries.len() as u64, Ordering::Relaxed);
    }
    fn prims_removed(&self, _: &dyn SceneIndex, entries: &[RemovedEntry]) {
        self.0.fetch_add(entries.len() as u64, Ordering::Relaxed);
    }
    fn prims_dirtied(&self, _: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        self.0.fetch_add(entries.len() as u64, Ordering::Relaxed);
    }
}

fn counter_on(scene: &dyn SceneIndex) -> (Arc<Counter>, Arc<dyn SceneIndexObserver>) {
    let counter = Arc::new(Counter(AtomicU64::new(0)));
    let observer: Arc<dyn SceneIndexObserver> = counter.clone();
    scene.add_observer(&observer);
    (counter, observer)
}

fn xform_dirty(path: &Path) -> Vec<DirtiedEntry> {
    vec![DirtiedEntry {
        path: path.clone(),
        locators: LocatorSet::from(Locator::from_token(tokens().xform)),
    }]
}

/// Nanoseconds for one root xform edit with every prim cached (including re-caching is not
/// timed: each repeat re-reads all prims before the edit).
fn root_edit(groups: usize, per_group: usize, repeats: usize) -> (f64, u64) {
    let (input, paths) = wide_scene(groups, per_group);
    let handle: SceneIndexHandle = input.clone();
    let flattening = FlatteningSceneIndex::new(handle);
    let (counter, _keep) = counter_on(flattening.as_ref());
    let root = paths[0].clone();
    let mut best = Duration::MAX;
    for _ in 0..repeats {
        for path in &paths {
            black_box(read_world(flattening.as_ref(), path));
        }
        counter.0.store(0, Ordering::Relaxed);
        let start = Instant::now();
        input.dirty_prims(xform_dirty(&root)).expect("known root");
        best = best.min(start.elapsed());
    }
    (best.as_nanos() as f64, counter.0.load(Ordering::Relaxed))
}

/// Nanoseconds per xform edit on one cached leaf.
fn leaf_edit(groups: usize, per_group: usize, edits: usize) -> f64 {
    let (input, paths) = wide_scene(groups, per_group);
    let handle: SceneIndexHandle = input.clone();
    let flattening = FlatteningSceneIndex::new(handle);
    let (_counter, _keep) = counter_on(flattening.as_ref());
    for path in &paths {
        black_box(read_world(flattening.as_ref(), path));
    }
    let leaf = paths.last().expect("a leaf").clone();
    let total = best_of(5, || {
        for _ in 0..edits {
            input.dirty_prims(xform_dirty(&leaf)).expect("known leaf");
            black_box(read_world(flattening.as_ref(), &leaf));
        }
    });
    total.as_nanos() as f64 / edits as f64
}

/// A scene index that sends prepared batches, to time the filters alone.
struct Source {
    sender: NoticeSender,
}

impl SceneIndex for Source {
    fn prim(&self, _: &Path) -> Prim {
        Prim::empty()
    }
    fn child_prim_names(&self, _: &Path) -> hydra::core::data_source::Names {
        Default::default()
    }
    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

fn pass_through_chain(entries: usize, filters: usize, repeats: usize) -> f64 {
    let source = Arc::new(Source {
        sender: NoticeSender::new(),
    });
    let mut last: SceneIndexHandle = source.clone();
    let mut chain = Vec::new();
    for _ in 0..filters {
        let filter = NoticeBatchingSceneIndex::new(last.clone());
        chain.push(filter.clone());
        last = filter;
    }
    let (counter, _keep) = counter_on(last.as_ref());
    let batch: Vec<DirtiedEntry> = (0..entries)
        .map(|i| DirtiedEntry {
            path: Path::parse(&format!("/W/P{i}")).unwrap(),
            locators: LocatorSet::from(Locator::parse("primvars/points").unwrap()),
        })
        .collect();
    let time = best_of(repeats, || {
        source.sender.send_dirtied(source.as_ref(), &batch)
    });
    assert!(counter.0.load(Ordering::Relaxed) >= entries as u64);
    (entries * filters) as f64 / time.as_secs_f64()
}

fn dependents_removal(count: usize, repeats: usize) -> f64 {
    let mut best = Duration::MAX;
    for _ in 0..repeats {
        let input = RetainedSceneIndex::new();
        let dependency = DependencySchema::builder()
            .depended_on_prim_path(Path::parse("/Looks/Shared").unwrap())
            .depended_on_data_source_locator(Locator::from_token(tokens().material))
            .affected_data_source_locator(Locator::from_token(Token::new("resolvedMaterial")))
            .build();
        let data = RetainedContainer::handle([(
            tokens().dependencies,
            DataSource::Container(
                DependenciesSchema::builder()
                    .dependency(Token::new("m"), dependency)
                    .build(),
            ),
        )]);
        let paths: Vec<Path> = (0..count)
            .map(|i| Path::parse(&format!("/G/M{i}")).unwrap())
            .collect();
        input.add_prims(
            paths
                .iter()
                .map(|p| PrimEntry::new(p.clone(), tokens().mesh, Some(data.clone())))
                .collect(),
        );
        let handle: SceneIndexHandle = input.clone();
        let forwarding = DependencyForwardingSceneIndex::new(handle);
        let (_counter, _keep) = counter_on(forwarding.as_ref());
        let start = Instant::now();
        input.remove_prims(paths).expect("known prims");
        best = best.min(start.elapsed());
        assert_eq!(forwarding.dependency_count(), 0);
    }
    best.as_nanos() as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let run = |name: &str| only.as_deref().is_none_or(|o| o == name);
    let repeats = if quick { 3 } else { 9 };
    const FLOOR_NS: f64 = 11.8;
    if run("flatten") {
        flatten_report(repeats, FLOOR_NS);
    }
    if run("root-edit") {
        root_edit_report(repeats);
    }
    if run("leaf-edit") {
        leaf_edit_report(quick);
    }
    if run("pass-through") {
        let steps = pass_through_chain(10_000, 8, repeats);
        println!(
            "10k-entry Dirtied batch through 8 pass-through filters: {:.1} M entry-filter steps/s   (bar: at least 10 M)",
            steps / 1e6
        );
    }
    if run("dependencies") {
        let remove_5k = dependents_removal(5_000, repeats);
        let remove_10k = dependents_removal(10_000, repeats);
        println!(
            "dependency forwarding, removing dependents: 5k {:.2} ms, 10k {:.2} ms, T(10k)/T(5k) = {:.2}   (linear: about 2)",
            remove_5k / 1e6,
            remove_10k / 1e6,
            remove_10k / remove_5k
        );
    }
}

fn flatten_report(repeats: usize, floor_ns: f64) {
    let (wide, wide_paths) = wide_scene(100, 100);
    let (deep, deep_paths) = chain_scene(1000);
    let wide_f64 = flatten_all(&wide, &wide_paths, Precision::F64, repeats);
    let wide_f32 = flatten_all(&wide, &wide_paths, Precision::F32, repeats);
    let deep_f64 = flatten_all(&deep, &deep_paths, Precision::F64, repeats * 4);
    let deep_f32 = flatten_all(&deep, &deep_paths, Precision::F32, repeats * 4);
    println!("flatten, cold cache, every prim read once (ns per prim):");
    println!(
        "  wide {} prims   f64 {wide_f64:8.1}   f32 {wide_f32:8.1}   f64/f32 {:.2}",
        wide_paths.len(),
        wide_f64 / wide_f32
    );
    println!(
        "  chain {} deep   f64 {deep_f64:8.1}   f32 {deep_f32:8.1}   f64/f32 {:.2}",
        deep_paths.len(),
        deep_f64 / deep_f32
    );
    println!(
        "  deep/wide per prim (f64): {:.2}   (bar: at most 2)",
        deep_f64 / wide_f64
    );
    let warm = warm_reads(&wide, &wide_paths, repeats);
    let lookup = input_reads(&wide, &wide_paths, repeats);
    let local = local_reads(&wide, &wide_paths, repeats);
    println!(
        "  wide, cached re-read: {warm:.1} ns per prim; the input's own prim() lookup: {lookup:.1} ns per prim"
    );
    println!(
        "  reading each local matrix from the input, no flattening: {local:.1} ns per prim ({:.1}x the floor); cold flatten = {:.1}x that",
        local / floor_ns,
        wide_f64 / local
    );
    println!(
        "  over the {floor_ns} ns/prim floor: wide {:.1}x, deep {:.1}x   (bar: within 10x)",
        wide_f64 / floor_ns,
        deep_f64 / floor_ns
    );
}

/// The root edit at sizes from 12.6k to 404k prims. The cost per entry steps up between about
/// 25k and 200k prims (the flattening cache and the notice vector outgrow the CPU caches, and
/// past glibc's 32 MB mmap threshold every notice vector is fresh, page-faulted memory) and is
/// flat on either side; the linearity ratio is taken on the flat large side (the last two
/// sizes), so that it measures the algorithm, not that step.
fn root_edit_report(repeats: usize) {
    println!("root xform edit, all cached (ns per entry sent):");
    let runs: Vec<(f64, u64)> = [125, 250, 500, 1000, 2000, 4000]
        .into_iter()
        .map(|groups| root_edit(groups, 100, repeats))
        .collect();
    for &(t, sent) in &runs {
        println!(
            "  N = {sent:>7}: {t:12.0} ns, {:6.1} ns per entry",
            t / sent as f64
        );
    }
    let ratio = |small: usize| runs[small + 1].0 / runs[small].0;
    println!(
        "  T(2N)/T(N) at N = {}: {:.2}   (bar: 1.6 to 2.4); at N = {}: {:.2}",
        runs[4].1,
        ratio(4),
        runs[0].1,
        ratio(0)
    );
}

fn leaf_edit_report(quick: bool) {
    let edits = if quick { 2_000 } else { 20_000 };
    let leaf_small = leaf_edit(100, 100, edits);
    let leaf_large = if quick {
        leaf_edit(200, 500, edits)
    } else {
        leaf_edit(1000, 1000, edits)
    };
    let large_n = if quick {
        200 * 501 + 1
    } else {
        1000 * 1001 + 1
    };
    println!("leaf xform edit + re-read, all cached (ns per edit):");
    println!(
        "  {} prims: {leaf_small:8.0}   {large_n} prims: {leaf_large:8.0}   ratio {:.2}   (bar: at most 1.5)",
        100 * 101 + 1,
        leaf_large / leaf_small
    );
}
