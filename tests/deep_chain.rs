//! A chain of legacy meshes 100,000 levels deep through the whole mixed pipeline (frontend,
//! merging, flattening, dependency forwarding, backend): inserting, syncing, editing the leaf
//! and removing the chain cost per prim what they cost in a flat scene, so the chain finishes
//! inside the suite's time budget, and nothing recurses over depth.

use glam::{DMat4, DVec3};
use hydra::core::legacy::{MeshTopology, RprimDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::sync::Arc;
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::testing::ReferencePipeline;

struct Chain;

impl SceneDelegate for Chain {
    fn transform(&self, id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::new(id.element_count() as f64, 0.0, 0.0))
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        MeshTopology {
            face_vertex_counts: Arc::from(vec![3]),
            face_vertex_indices: Arc::from(vec![0, 1, 2]),
            ..MeshTopology::default()
        }
    }
}

#[test]
fn a_chain_of_100000_legacy_meshes_runs_through_the_pipeline() {
    const DEPTH: usize = 100_000;
    let pipeline = ReferencePipeline::new();
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Chain);
    let name = Token::new("m");
    let mut path = Path::root();
    pipeline.front().begin_batch();
    for _ in 0..DEPTH {
        path = path.append_child(name).unwrap();
        pipeline
            .front()
            .insert_rprim(tokens().mesh, delegate.clone(), path.clone())
            .unwrap();
    }
    pipeline.front().end_batch();
    let stats = pipeline.sync();
    assert_eq!(stats.rprims, DEPTH);
    assert_eq!(pipeline.reference.snapshot().geometry.len(), DEPTH);

    let leaf = path.clone();
    pipeline
        .front()
        .mark_rprim_dirty(&leaf, RprimDirtyBits::TRANSFORM)
        .unwrap();
    pipeline.reference.take_log();
    pipeline.sync();
    assert_eq!(
        pipeline.reference.take_log(),
        vec![(leaf.clone(), RprimDirtyBits::TRANSFORM.bits())]
    );
    let world = pipeline.reference.snapshot().geometry[&leaf].transform;
    assert_eq!(world, Chain.transform(&leaf));

    // Removing an rprim is sparse (prims below it stay): removing every prim of the chain, in
    // one batch, empties the render delegate.
    pipeline.front().begin_batch();
    for prim in leaf.ancestors().filter(|p| !p.is_root()) {
        pipeline.front().remove_rprim(&prim).unwrap();
    }
    pipeline.front().end_batch();
    pipeline.sync();
    assert!(pipeline.reference.snapshot().geometry.is_empty());
    assert_eq!(pipeline.back().prim_count(), 0);
}

#[test]
fn the_fidelity_law_holds_for_the_chain_delegate() {
    use hydra::conformance::{PrimToCheck, check};
    use hydra::core::legacy::PrimClass;
    let prims: Vec<PrimToCheck> = ["/m", "/m/m", "/m/m/m"]
        .into_iter()
        .map(|p| PrimToCheck::new(PrimClass::Rprim, tokens().mesh, Path::parse(p).unwrap()))
        .collect();
    let report = check(Arc::new(Chain), &prims).unwrap();
    assert!(report.is_faithful(), "{:?}", report.findings);
}
