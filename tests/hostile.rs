//! Hostile legacy delegates and observers through the whole pipeline, each way (emulation on
//! and off): answers that change between calls within one sync, a `mesh_topology` that blocks
//! while edits arrive from another thread, and observers that query, edit and sync from inside
//! a notice. Each time the pipeline stays usable, every observer hears every notice, and the
//! next sync catches up with everything that was made dirty.

use std::sync::mpsc;
use std::time::Duration;

use glam::{DMat4, DVec3, Vec3};
use hydra::core::legacy::{MeshTopology, PrimvarDescriptor, RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::scene_index::recording::RecordingObserver;
use hydra::core::scene_index::{
    AddedEntry, DirtiedEntry, RemovedEntry, SceneIndex, SceneIndexObserver,
};
use hydra::core::sync::{Arc, AtomicBool, AtomicU64, Mutex, Ordering, lock};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::testing::{GenerationMeshes, ReferencePipeline};

fn path(name: &str) -> Path {
    Path::parse(name).expect("a prim path")
}

fn mesh(k: usize) -> Path {
    path(&format!("/World/M{k}"))
}

fn triangle() -> MeshTopology {
    MeshTopology {
        face_vertex_counts: Arc::from(vec![3]),
        face_vertex_indices: Arc::from(vec![0, 1, 2]),
        ..MeshTopology::default()
    }
}

fn quad() -> MeshTopology {
    MeshTopology {
        face_vertex_counts: Arc::from(vec![4]),
        face_vertex_indices: Arc::from(vec![0, 1, 2, 3]),
        ..MeshTopology::default()
    }
}

fn points(n: usize) -> Value {
    Value::Vec3fArray(Arc::from(vec![Vec3::ONE; n]))
}

/// Every call of every method gives a new answer while `drifting` (the transform moves by one
/// per call, the topology flips between a triangle and a quad, the points between 3 and 4),
/// then settles on a final answer.
struct Drifting {
    drifting: AtomicBool,
    calls: AtomicU64,
}

impl Drifting {
    fn tick(&self) -> Option<u64> {
        let call = self.calls.fetch_add(1, Ordering::SeqCst);
        self.drifting.load(Ordering::SeqCst).then_some(call)
    }
}

impl SceneDelegate for Drifting {
    fn transform(&self, _id: &Path) -> DMat4 {
        let x = self.tick().map_or(-1.0, |call| call as f64);
        DMat4::from_translation(DVec3::new(x, 0.0, 0.0))
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        match self.tick() {
            Some(call) if call % 2 == 0 => triangle(),
            _ => quad(),
        }
    }

    fn get(&self, _id: &Path, key: Token) -> Value {
        if key != tokens().points {
            return Value::Empty;
        }
        match self.tick() {
            Some(call) if call % 2 == 0 => points(3),
            _ => points(4),
        }
    }

    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        // The descriptors drift too: points listed on some calls only.
        match self.tick() {
            Some(call) if call % 3 == 0 => Vec::new(),
            _ if interpolation == tokens().vertex => vec![PrimvarDescriptor::points()],
            _ => Vec::new(),
        }
    }
}

#[test]
fn answers_that_change_within_a_sync_settle_on_the_next_sync() {
    for emulation in [true, false] {
        let pipeline = ReferencePipeline::with_emulation(emulation);
        let delegate = Arc::new(Drifting {
            drifting: AtomicBool::new(true),
            calls: AtomicU64::new(0),
        });
        let handle: Arc<dyn SceneDelegate> = delegate.clone();
        for k in 0..50 {
            pipeline
                .front()
                .insert_rprim(tokens().mesh, handle.clone(), mesh(k))
                .unwrap();
        }
        let stats = pipeline.sync();
        assert!(stats.failed.is_empty(), "{:?}", stats.failed);
        assert_eq!(stats.rprims, 50);
        // Whatever each prim got, it is one of the delegate's answers, whole.
        for (id, state) in &pipeline.reference.snapshot().geometry {
            assert!(
                state.counts == [3] && state.indices == [0, 1, 2]
                    || state.counts == [4] && state.indices == [0, 1, 2, 3],
                "{id}: {:?} {:?}",
                state.counts,
                state.indices
            );
        }
        delegate.drifting.store(false, Ordering::SeqCst);
        pipeline
            .front()
            .mark_all_rprims_dirty(RprimDirtyBits::ALL_DIRTY)
            .unwrap();
        let stats = pipeline.sync();
        assert!(stats.failed.is_empty());
        assert_eq!(stats.rprims, 50);
        let settled = pipeline.reference.snapshot();
        assert_eq!(settled.geometry.len(), 50);
        for (id, state) in &settled.geometry {
            assert_eq!(state.counts, [4], "{id} (emulation {emulation})");
            assert_eq!(state.points, points(4), "{id}");
            assert_eq!(state.transform.w_axis.x, -1.0, "{id}");
        }
    }
}

/// [`GenerationMeshes`] whose `mesh_topology` of `/World/Slow` tells the test it has started,
/// then waits to be released (giving up after a minute, so a deadlock fails the test instead
/// of hanging it).
struct Blocking {
    started: Mutex<Option<mpsc::Sender<()>>>,
    release: Mutex<mpsc::Receiver<()>>,
    meshes: GenerationMeshes,
}

impl SceneDelegate for Blocking {
    fn transform(&self, id: &Path) -> DMat4 {
        self.meshes.transform(id)
    }

    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        if id == &path("/World/Slow")
            && let Some(started) = lock(&self.started).take()
        {
            started.send(()).expect("the test waits");
            lock(&self.release)
                .recv_timeout(Duration::from_secs(60))
                .expect("released while the edits still ran");
        }
        self.meshes.mesh_topology(id)
    }

    fn get(&self, id: &Path, key: Token) -> Value {
        self.meshes.get(id, key)
    }

    fn primvar_descriptors(&self, id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        self.meshes.primvar_descriptors(id, interpolation)
    }
}

#[test]
fn edits_made_while_a_delegate_blocks_a_sync_wait_for_nothing_and_are_synced_next() {
    for emulation in [true, false] {
        let pipeline = Arc::new(ReferencePipeline::with_emulation(emulation));
        let (started_tx, started) = mpsc::channel();
        let (release, release_rx) = mpsc::channel();
        let delegate = Arc::new(Blocking {
            started: Mutex::new(Some(started_tx)),
            release: Mutex::new(release_rx),
            meshes: GenerationMeshes::new(1),
        });
        let handle: Arc<dyn SceneDelegate> = delegate.clone();
        let front = pipeline.front();
        front
            .insert_rprim(tokens().mesh, handle.clone(), path("/World/Slow"))
            .unwrap();
        for k in 0..40 {
            front
                .insert_rprim(tokens().mesh, handle.clone(), mesh(k))
                .unwrap();
        }
        let syncing = {
            let pipeline = pipeline.clone();
            std::thread::spawn(move || pipeline.sync())
        };
        started
            .recv_timeout(Duration::from_secs(60))
            .expect("the sync reached the slow mesh");
        // The sync is held up inside the delegate: edit from here meanwhile.
        delegate.meshes.generation.store(2, Ordering::SeqCst);
        for k in 0..20 {
            front
                .mark_rprim_dirty(&mesh(k), RprimDirtyBits::TRANSFORM)
                .unwrap();
        }
        front.remove_rprim(&mesh(39)).unwrap();
        front
            .insert_rprim(tokens().mesh, handle.clone(), path("/World/New"))
            .unwrap();
        release.send(()).expect("the slow mesh waits");
        let first = syncing.join().expect("the sync thread");
        assert!(first.failed.is_empty(), "{:?}", first.failed);
        let second = pipeline.sync();
        assert!(second.failed.is_empty(), "{:?}", second.failed);
        let scene = pipeline.reference.snapshot();
        assert!(!scene.geometry.contains_key(&mesh(39)), "removed meanwhile");
        assert!(scene.geometry.contains_key(&path("/World/New")));
        for k in 0..20 {
            assert_eq!(
                scene.geometry[&mesh(k)].transform.w_axis.x,
                2.0,
                "{} (emulation {emulation}): marked during the sync, synced after",
                mesh(k)
            );
        }
        assert_eq!(scene.geometry[&path("/World/New")].transform.w_axis.x, 2.0);
        assert_eq!(pipeline.sync().rprims, 0, "nothing left dirty");
    }
}

/// An observer of the pipeline's terminal scene index that, on every notice, queries the
/// scene, marks a neighbour dirty through the front render index, and syncs.
struct Reentrant {
    pipeline: Mutex<Option<std::sync::Weak<ReferencePipeline>>>,
    notices: AtomicU64,
}

impl Reentrant {
    fn hear(&self, sender: &dyn SceneIndex, paths: &[Path]) {
        self.notices.fetch_add(1, Ordering::SeqCst);
        for path in paths {
            // Query: the scene answers with the new state.
            let _ = sender.prim(path);
            let _ = sender.child_prim_names(path);
        }
        let Some(pipeline) = lock(&self.pipeline).clone().and_then(|weak| weak.upgrade()) else {
            return;
        };
        // Edit: each notice of M1 marks M2 dirty (whose notice marks nothing more).
        if paths.contains(&mesh(1)) && pipeline.front().prim_type(&mesh(2)).is_some() {
            pipeline
                .front()
                .mark_rprim_dirty(&mesh(2), RprimDirtyBits::POINTS)
                .unwrap();
        }
        // Sync, from inside the delivery.
        let stats = pipeline.sync();
        assert!(stats.failed.is_empty());
    }
}

impl SceneIndexObserver for Reentrant {
    fn prims_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        let paths: Vec<Path> = entries.iter().map(|e| e.path.clone()).collect();
        self.hear(sender, &paths);
    }
    fn prims_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        let paths: Vec<Path> = entries.iter().map(|e| e.path.clone()).collect();
        self.hear(sender, &paths);
    }
    fn prims_dirtied(&self, sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        let paths: Vec<Path> = entries.iter().map(|e| e.path.clone()).collect();
        self.hear(sender, &paths);
    }
}

#[test]
fn observers_that_query_edit_and_sync_inside_a_notice_keep_the_pipeline_whole() {
    let pipeline = Arc::new(ReferencePipeline::new());
    let reentrant = Arc::new(Reentrant {
        pipeline: Mutex::new(Some(Arc::downgrade(&pipeline))),
        notices: AtomicU64::new(0),
    });
    let reentrant_handle: Arc<dyn SceneIndexObserver> = reentrant.clone();
    let recorder = RecordingObserver::new();
    let recorder_handle: Arc<dyn SceneIndexObserver> = recorder.clone();
    // The recorder listens after the re-entrant observer: it must still hear every notice,
    // each in the order it was made.
    pipeline.terminal().add_observer(&reentrant_handle);
    pipeline.terminal().add_observer(&recorder_handle);
    let delegate: Arc<dyn SceneDelegate> = Arc::new(GenerationMeshes::new(5));
    for k in 0..4 {
        pipeline
            .front()
            .insert_rprim(tokens().mesh, delegate.clone(), mesh(k))
            .unwrap();
    }
    pipeline
        .front()
        .mark_rprim_dirty(&mesh(1), RprimDirtyBits::TRANSFORM)
        .unwrap();
    pipeline.front().remove_rprim(&mesh(3)).unwrap();
    let transcript = recorder.take_transcript();
    assert_eq!(
        transcript,
        "added /World ()\nadded /World/M0 (mesh)\n--\nadded /World/M1 (mesh)\n--\n\
         added /World/M2 (mesh)\n--\nadded /World/M3 (mesh)\n--\n\
         dirtied /World/M1 { xform }\n--\ndirtied /World/M2 { primvars/points }\n--\n\
         removed /World/M3\n",
        "every notice, in order, after the one each edit answered"
    );
    assert_eq!(reentrant.notices.load(Ordering::SeqCst), 7);
    // M2's edit, made inside M1's notice, was synced by the sync inside M2's own notice.
    let points_bit = RprimDirtyBits::POINTS.bits();
    assert_eq!(
        pipeline
            .reference
            .snapshot()
            .log
            .iter()
            .filter(|(id, bits)| *id == mesh(2) && bits & points_bit != 0)
            .count(),
        2,
        "synced when added, and again after the edit"
    );
    // Everything was synced from inside the notices already; the state is the delegate's.
    assert_eq!(pipeline.sync().rprims, 0);
    let scene = pipeline.reference.snapshot();
    assert_eq!(
        scene.geometry.keys().cloned().collect::<Vec<_>>(),
        vec![mesh(0), mesh(1), mesh(2)]
    );
    for state in scene.geometry.values() {
        assert_eq!(state.transform.w_axis.x, 5.0);
        assert_eq!(state.points, GenerationMeshes::points());
    }
}
