//! The standard filters' figures: flattening every prim of a wide scene and of a deep chain
//! from a cold cache (and, as the floor under it, reading each local matrix from the input),
//! a root edit over cached prims, a leaf edit, a dirtied batch through pass-through filters,
//! removing dependents through dependency forwarding.

use std::hint::black_box;
use std::time::{Duration, Instant};

use glam::{DMat4, DVec3};
use hydra_core::data_source::retained::RetainedContainer;
use hydra_core::data_source::{ContainerHandle, DataSource};
use hydra_core::filters::dependency_forwarding::DependencyForwardingSceneIndex;
use hydra_core::filters::flattening::{FlatteningSceneIndex, Precision};
use hydra_core::filters::notice_batching::NoticeBatchingSceneIndex;
use hydra_core::locator::Locator;
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::scene_index::{
    AddedEntry, DirtiedEntry, NoticeSender, Prim, PrimEntry, RemovedEntry, RetainedSceneIndex,
    SceneIndex, SceneIndexHandle, SceneIndexObserver,
};
use hydra_core::schema::{DependenciesSchema, DependencySchema, XformSchema};
use hydra_core::sync::{Arc, AtomicU64, Ordering};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;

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
pub fn wide_scene(groups: usize, per_group: usize) -> (Arc<RetainedSceneIndex>, Vec<Path>) {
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

/// `/L/L/...`: a chain of `depth` prims, every prim with a transform.
pub fn chain_scene(depth: usize) -> (Arc<RetainedSceneIndex>, Vec<Path>) {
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

/// How a bench reads a prim's matrix through the transform schema.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Read {
    /// The view: `XformSchema::from_prim(..).matrix()` then the value (a counted handle for
    /// the schema's container and one for the field).
    View,
    /// The reader: `XformSchema::read(..).matrix(0.0)` (the transform group read, no handle per
    /// level).
    Reader,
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

fn read_world_by_reader(scene: &dyn SceneIndex, path: &Path) -> DMat4 {
    let data = scene.prim(path).data.expect("prim data");
    XformSchema::read(&data).matrix(0.0).expect("matrix")
}

/// Reads every matrix of `paths`, one loop for each way of reading, so that each loop is the
/// same code as a loop written for that read alone.
fn read_all(scene: &dyn SceneIndex, paths: &[Path], read: Read) {
    match read {
        Read::View => {
            for path in paths {
                black_box(read_world(scene, path));
            }
        }
        Read::Reader => {
            for path in paths {
                black_box(read_world_by_reader(scene, path));
            }
        }
    }
}

/// Per-prim nanoseconds to read every prim's flattened matrix again, all cached.
pub fn warm_reads(input: &Arc<RetainedSceneIndex>, paths: &[Path], repeats: usize) -> f64 {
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
pub fn local_reads(
    input: &Arc<RetainedSceneIndex>,
    paths: &[Path],
    read: Read,
    repeats: usize,
) -> f64 {
    let time = best_of(repeats, || read_all(input.as_ref(), paths, read));
    time.as_nanos() as f64 / paths.len() as f64
}

/// Per-prim nanoseconds of the input lookup alone (the retained scene index's `prim`).
pub fn input_reads(input: &Arc<RetainedSceneIndex>, paths: &[Path], repeats: usize) -> f64 {
    let time = best_of(repeats, || {
        for path in paths {
            black_box(input.prim(path));
        }
    });
    time.as_nanos() as f64 / paths.len() as f64
}

/// Per-prim nanoseconds of the input lookup alone, of reading each local matrix through the
/// schema's view and through its reader: best of `repeats` rounds, the three taking turns in
/// each.
pub fn schema_reads(input: &Arc<RetainedSceneIndex>, paths: &[Path], repeats: usize) -> [f64; 3] {
    let mut best = [f64::MAX; 3];
    for _ in 0..repeats.max(1) {
        let round = [
            input_reads(input, paths, 1),
            local_reads(input, paths, Read::View, 1),
            local_reads(input, paths, Read::Reader, 1),
        ];
        for (best, ns) in best.iter_mut().zip(round) {
            *best = best.min(ns);
        }
    }
    best
}

/// Per-prim nanoseconds of a cold f64 flatten of every prim and of reading every local matrix
/// from the input ([`local_reads`]), both read as `read` says, best of `repeats` rounds of one
/// pass each, taking turns: the ratio of the two then compares passes made moments apart.
pub fn flatten_beside_local_reads(
    input: &Arc<RetainedSceneIndex>,
    paths: &[Path],
    read: Read,
    repeats: usize,
) -> (f64, f64) {
    let (mut flatten, mut local) = (f64::MAX, f64::MAX);
    for _ in 0..repeats.max(1) {
        flatten = flatten.min(flatten_all(input, paths, Precision::F64, read, 1));
        local = local.min(local_reads(input, paths, read, 1));
    }
    (flatten, local)
}

/// Per-prim nanoseconds to flatten every prim once, from a cold cache.
pub fn flatten_all(
    input: &Arc<RetainedSceneIndex>,
    paths: &[Path],
    precision: Precision,
    read: Read,
    repeats: usize,
) -> f64 {
    let handle: SceneIndexHandle = input.clone();
    let mut total = Duration::MAX;
    for _ in 0..repeats {
        let flattening = FlatteningSceneIndex::with_precision(handle.clone(), precision);
        let start = Instant::now();
        read_all(flattening.as_ref(), paths, read);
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

/// Nanoseconds for one root xform edit with every prim cached, and the entries it sent (including re-caching is not
/// timed: each repeat re-reads all prims before the edit).
pub fn root_edit(groups: usize, per_group: usize, repeats: usize) -> (f64, u64) {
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
pub fn leaf_edit(groups: usize, per_group: usize, edits: usize) -> f64 {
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
    fn child_prim_names(&self, _: &Path) -> hydra_core::data_source::Names {
        Default::default()
    }
    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

/// Entry-filter steps per second: a batch of `entries` dirtied entries through `filters`
/// pass-through (notice batching) filters, best of `repeats`.
pub fn pass_through_chain(entries: usize, filters: usize, repeats: usize) -> f64 {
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

/// Nanoseconds to remove `count` prims that each depend on one shared prim, through
/// dependency forwarding, best of `repeats`.
pub fn dependents_removal(count: usize, repeats: usize) -> f64 {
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
