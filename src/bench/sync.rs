//! The peer's phases over the cubes, one way at a time, into the peer's render delegate
//! ([`PullRenderDelegate`]): (a) populate (insert every cube),
//! (b) first sync, (c) mark every rprim dirty and sync them all, (d) one transform edit and
//! sync, repeated. The ways:
//!
//! - **direct**: the front and back render indices with emulation off (the porting kit's
//!   switch): the front hands prims and bits straight to the back, each prim syncs from the
//!   legacy delegate: the like-for-like baseline, a full render index and not a bare loop;
//! - **emulated**: the front render index's scene index straight into the back render index
//!   (the minimal emulation chain, as the peer measured);
//! - **native**: the cubes as a retained scene index (data built before the clock starts)
//!   into the back render index;
//! - **standard**: the emulated front through the pipeline's standard chain (merging,
//!   flattening, dependency forwarding) into the back;
//! - **floor**: the direct way with a render delegate that also asks each mesh's primvar
//!   descriptors of every interpolation before its points: the delegate calls any emulation
//!   makes to serve a primvar (it must know the primvar exists, and whether it is indexed), so
//!   the emulated way over this one is what the emulation adds beyond them.

use std::time::{Duration, Instant};

use hydra_core::legacy::{DirtyBitsTranslator, RprimDirtyBits, SceneDelegate};
use hydra_core::path::Path;
use hydra_core::scene_index::{RetainedSceneIndex, SceneIndexHandle};
use hydra_core::sync::Arc;
use hydra_core::tokens::tokens;
use hydra_legacy_backend::BackRenderIndex;
use hydra_legacy_frontend::FrontRenderIndex;

use super::cubes::{Cubes, native_prims};
use super::peer::{PullRenderDelegate, Pulled};
use crate::pipeline::Pipeline;

/// One way through the pipeline; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Way {
    /// Emulation off.
    Direct,
    /// Frontend straight to backend.
    Emulated,
    /// A native scene index into the backend.
    Native,
    /// Frontend through the standard filters to the backend.
    Standard,
    /// Emulation off, the render delegate asking the descriptors an emulation asks.
    Floor,
}

/// The times of one run, and what the render delegate holds at its end.
pub struct Run {
    /// (a) Inserting every cube.
    pub populate: Duration,
    /// (b) The first sync.
    pub first_sync: Duration,
    /// (c) Marking every rprim dirty (zero for the native way, which has no legacy marks).
    pub mark_all: Duration,
    /// (c) Syncing them all again (zero for the native way).
    pub sync_all: Duration,
    /// (d) One transform edit and sync, per edit (mean of [`EDITS`]; zero for the native way).
    pub one_edit: Duration,
    /// What the render delegate holds after the first sync (before phase c).
    pub synced: std::collections::BTreeMap<Path, Pulled>,
}

/// Single edits timed in phase (d).
pub const EDITS: usize = 200;

/// The legacy half of a way: where cubes are inserted and marked.
enum Built {
    Front(FrontRenderIndex, BackRenderIndex),
    Pipeline(Pipeline),
    Native(Arc<RetainedSceneIndex>, BackRenderIndex),
}

/// Runs `way` over the cubes `paths` on the calling thread's rayon pool.
pub fn run(way: Way, paths: &[Path]) -> Run {
    run_observed(way, paths, &mut || {})
}

/// [`run`], calling `after_first_sync` while everything the way built is alive, after its
/// first sync (where a memory probe measures what the way holds).
pub fn run_observed(way: Way, paths: &[Path], after_first_sync: &mut dyn FnMut()) -> Run {
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Cubes::new(paths));
    let natives = (way == Way::Native).then(|| native_prims(paths));
    let render = match way {
        Way::Floor => PullRenderDelegate::asking_descriptors(),
        _ => PullRenderDelegate::new(),
    };
    let translator = Arc::new(DirtyBitsTranslator::new());
    let built = match way {
        Way::Direct | Way::Floor => {
            let nothing: SceneIndexHandle = RetainedSceneIndex::new();
            let back = BackRenderIndex::new(nothing, Arc::new(render.clone()), translator.clone());
            let front = FrontRenderIndex::without_emulation(translator, back.direct_sink());
            Built::Front(front, back)
        }
        Way::Emulated => {
            let front = FrontRenderIndex::new(translator.clone());
            let back =
                BackRenderIndex::new(front.scene_index(), Arc::new(render.clone()), translator);
            Built::Front(front, back)
        }
        Way::Native => {
            let retained = RetainedSceneIndex::new();
            let scene: SceneIndexHandle = retained.clone();
            let back = BackRenderIndex::new(scene, Arc::new(render.clone()), translator);
            Built::Native(retained, back)
        }
        Way::Standard => Built::Pipeline(
            Pipeline::builder()
                .render_delegate(Arc::new(render.clone()))
                .build(),
        ),
    };
    let start = Instant::now();
    match (&built, natives) {
        (Built::Native(retained, _), Some(natives)) => retained.add_prims(natives),
        _ => {
            let front = match &built {
                Built::Front(front, _) => front,
                Built::Pipeline(pipeline) => pipeline.front(),
                Built::Native(..) => unreachable!("native prims are built for the native way"),
            };
            front.begin_batch();
            for path in paths {
                front
                    .insert_rprim(tokens().mesh, delegate.clone(), path.clone())
                    .expect("distinct cube ids");
            }
            front.end_batch();
        }
    }
    let populate = start.elapsed();
    let back = match &built {
        Built::Front(_, back) | Built::Native(_, back) => back,
        Built::Pipeline(pipeline) => pipeline.back(),
    };
    let start = Instant::now();
    back.sync_all();
    let first_sync = start.elapsed();
    after_first_sync();
    let synced = render.snapshot();
    let front = match &built {
        Built::Front(front, _) => Some(front),
        Built::Pipeline(pipeline) => Some(pipeline.front()),
        Built::Native(..) => None,
    };
    let (mut mark_all, mut sync_all, mut one_edit) =
        (Duration::ZERO, Duration::ZERO, Duration::ZERO);
    if let Some(front) = front {
        let start = Instant::now();
        front
            .mark_all_rprims_dirty(RprimDirtyBits::ALL_DIRTY)
            .expect("every cube is an rprim");
        mark_all = start.elapsed();
        let start = Instant::now();
        back.sync_all();
        sync_all = start.elapsed();
        let start = Instant::now();
        for k in 0..EDITS {
            let id = &paths[k * paths.len() / EDITS];
            front
                .mark_rprim_dirty(id, RprimDirtyBits::TRANSFORM)
                .expect("an inserted cube");
            back.sync_all();
        }
        one_edit = start.elapsed() / EDITS as u32;
    }
    Run {
        populate,
        first_sync,
        mark_all,
        sync_all,
        one_edit,
        synced,
    }
}
