//! A prim whose legacy delegate panics on every sync blocks no other prim: through the whole
//! mixed pipeline, a camera whose `camera_param` always panics still lets all 300 meshes sync
//! (the sprim pass completes around it), and the camera stays dirty, reported, until its
//! delegate recovers.

use hydra::core::legacy::{CameraDirtyBits, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::sync::{Arc, AtomicBool, Ordering};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::testing::ReferencePipeline;

struct BrokenCamera {
    broken: AtomicBool,
}

impl SceneDelegate for BrokenCamera {
    fn camera_param(&self, id: &Path, _name: Token) -> Value {
        assert!(
            !self.broken.load(Ordering::SeqCst),
            "camera {id} has no parameters"
        );
        Value::Float(35.0)
    }
}

#[test]
fn a_camera_that_always_panics_blocks_no_mesh() {
    let pipeline = ReferencePipeline::new();
    let delegate = Arc::new(BrokenCamera {
        broken: AtomicBool::new(true),
    });
    let handle: Arc<dyn SceneDelegate> = delegate.clone();
    let camera = Path::parse("/Cameras/Main").unwrap();
    pipeline
        .front()
        .insert_sprim(tokens().camera, handle.clone(), camera.clone())
        .unwrap();
    for i in 0..300 {
        let id = Path::parse(&format!("/World/M{i}")).unwrap();
        pipeline
            .front()
            .insert_rprim(tokens().mesh, handle.clone(), id)
            .unwrap();
    }
    for _ in 0..5 {
        let stats = pipeline.sync();
        assert_eq!(stats.failed.len(), 1);
        assert_eq!(stats.failed[0].id, camera);
        assert!(stats.failed[0].message.contains("has no parameters"));
        assert_ne!(stats.failed[0].bits & CameraDirtyBits::PARAMS.bits(), 0);
    }
    let scene = pipeline.reference.snapshot();
    assert_eq!(scene.geometry.len(), 300, "every mesh synced");
    assert_eq!(
        scene.log.iter().filter(|(id, _)| *id != camera).count(),
        300,
        "each mesh synced once"
    );
    delegate.broken.store(false, Ordering::SeqCst);
    let stats = pipeline.sync();
    assert!(stats.failed.is_empty());
    assert_eq!((stats.sprims, stats.rprims), (1, 0));
    assert_eq!(
        pipeline.reference.snapshot().states[&camera].parameter,
        Value::Float(35.0)
    );
    assert_eq!(pipeline.back().dirty_bits(&camera), Some(0));
}
