//! Old and new code in one pipeline: a legacy delegate's meshes and a native scene index's
//! procedural sphere (an implicit surface, tessellated by a filter from the registry) feed the
//! reference render delegate, while a native observer beside it sees the same notices the
//! backend sees. An edit on each side reaches both consumers.
//! Run: `cargo run --example mixed_pipeline`.

use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::scene_index::recording::{Notice, RecordingObserver};
use hydra::core::schema::XformSchema;
use hydra::prelude::*;

struct Legacy;

impl SceneDelegate for Legacy {
    fn transform(&self, _id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::new(0.0, 1.0, 0.0))
    }
}

fn main() {
    let renderer = ReferenceRenderDelegate::new();
    let native = RetainedSceneIndex::new();
    let observer = RecordingObserver::new();
    let pipeline = Pipeline::builder()
        .render_delegate(Arc::new(renderer.clone()))
        .native(native.clone())
        .filters(
            Arc::new(ReferenceRenderDelegate::filter_registry()),
            ReferenceRenderDelegate::RENDERER,
        )
        .observer(observer.clone())
        .build();

    let mesh = Path::parse("/Legacy/Mesh").expect("path");
    pipeline
        .front()
        .insert_rprim(tokens().mesh, Arc::new(Legacy), mesh.clone())
        .expect("new id");
    let sphere = Path::parse("/Procedural/Sphere").expect("path");
    native.add_prims(vec![PrimEntry::new(
        sphere.clone(),
        tokens().sphere,
        Some(RetainedContainer::handle([(
            tokens().xform,
            XformSchema::builder()
                .matrix(DMat4::from_translation(DVec3::new(3.0, 0.0, 0.0)))
                .build()
                .into(),
        )])),
    )]);
    pipeline.sync();
    let scene = renderer.snapshot();
    assert_eq!(scene.geometry[&mesh].transform.w_axis.y, 1.0);
    assert_eq!(scene.geometry[&sphere].transform.w_axis.x, 3.0);
    assert!(
        scene.geometry[&sphere].counts.len() > 8,
        "the sphere reached the renderer tessellated"
    );
    let added: Vec<Path> = observer
        .take()
        .into_iter()
        .flat_map(|notice| match notice {
            Notice::Added(entries) => entries.into_iter().map(|e| e.path).collect(),
            _ => Vec::new(),
        })
        .collect();
    assert!(added.contains(&mesh) && added.contains(&sphere));
    println!("the native observer saw {} added prims", added.len());

    // A legacy edit and a native edit reach the renderer and the observer alike.
    pipeline
        .front()
        .mark_rprim_dirty(&mesh, RprimDirtyBits::TRANSFORM)
        .expect("inserted");
    native
        .dirty_prims(vec![hydra::core::scene_index::DirtiedEntry {
            path: sphere.clone(),
            locators: LocatorSet::from(XformSchema::default_locator()),
        }])
        .expect("held");
    renderer.take_log();
    pipeline.sync();
    let synced: Vec<Path> = renderer.take_log().into_iter().map(|(id, _)| id).collect();
    assert_eq!(synced.len(), 2);
    assert!(synced.contains(&mesh) && synced.contains(&sphere));
    let dirtied = observer.take_transcript();
    assert!(
        dirtied.contains("dirtied /Legacy/Mesh { xform }"),
        "{dirtied}"
    );
    assert!(dirtied.contains("dirtied /Procedural/Sphere"), "{dirtied}");
    println!("both edits re-synced exactly their prims:\n{dirtied}");
}

#[test]
fn example_runs() {
    main();
}
