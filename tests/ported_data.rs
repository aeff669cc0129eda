//! Editable ported data: a prim's native (ported) data is replaced with a targeted dirty, so
//! editing a ported field re-syncs exactly that field, through the whole pipeline; a prim
//! inserted without ported data can be given some, and handing it back to the delegate
//! restores the delegate's answer.

use glam::{DMat4, DVec3};
use hydra::core::data_source::ContainerHandle;
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::legacy::{RprimDirtyBits, SceneDelegate};
use hydra::core::locator_set::LocatorSet;
use hydra::core::path::Path;
use hydra::core::schema::XformSchema;
use hydra::core::sync::Arc;
use hydra::core::tokens::tokens;
use hydra::frontend::RenderIndexError;
use hydra::testing::ReferencePipeline;

struct Legacy;

impl SceneDelegate for Legacy {
    fn transform(&self, _id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::X)
    }
}

fn ported_xform(x: f64) -> ContainerHandle {
    RetainedContainer::handle([(
        tokens().xform,
        XformSchema::builder()
            .matrix(DMat4::from_translation(DVec3::new(x, 0.0, 0.0)))
            .build()
            .into(),
    )])
}

#[test]
fn editing_a_ported_field_resyncs_exactly_that_field() {
    let pipeline = ReferencePipeline::new();
    let id = Path::parse("/World/Mesh").unwrap();
    let other = Path::parse("/World/Other").unwrap();
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Legacy);
    pipeline
        .front()
        .insert_rprim_with_data(
            tokens().mesh,
            delegate.clone(),
            id.clone(),
            ported_xform(5.0),
        )
        .unwrap();
    pipeline
        .front()
        .insert_rprim(tokens().mesh, delegate.clone(), other.clone())
        .unwrap();
    pipeline.sync();
    pipeline.reference.take_log();
    let x = |path: &Path| {
        pipeline.reference.snapshot().geometry[path]
            .transform
            .w_axis
            .x
    };
    assert_eq!(x(&id), 5.0, "the ported transform wins over the delegate's");

    let xform = LocatorSet::from(XformSchema::default_locator());
    pipeline
        .front()
        .set_ported_data(&id, Some(ported_xform(7.0)), xform.clone())
        .unwrap();
    pipeline.sync();
    assert_eq!(
        pipeline.reference.take_log(),
        [(id.clone(), RprimDirtyBits::TRANSFORM.bits())]
    );
    assert_eq!(x(&id), 7.0);

    // A prim inserted without ported data gets some; handing it back restores the delegate.
    pipeline
        .front()
        .set_ported_data(&other, Some(ported_xform(9.0)), xform.clone())
        .unwrap();
    pipeline.sync();
    assert_eq!(
        pipeline.reference.take_log(),
        [(other.clone(), RprimDirtyBits::TRANSFORM.bits())]
    );
    assert_eq!(x(&other), 9.0);
    pipeline
        .front()
        .set_ported_data(&other, None, xform.clone())
        .unwrap();
    pipeline.sync();
    assert_eq!(x(&other), 1.0);

    let missing = Path::parse("/World/Missing").unwrap();
    assert_eq!(
        pipeline
            .front()
            .set_ported_data(&missing, None, xform.clone()),
        Err(RenderIndexError::NotInserted { id: missing })
    );
    // Ported data is native data: with emulation off there is no scene index for it.
    let direct = ReferencePipeline::with_emulation(false);
    assert_eq!(
        direct.front().insert_rprim_with_data(
            tokens().mesh,
            delegate,
            id.clone(),
            ported_xform(1.0)
        ),
        Err(RenderIndexError::NeedsEmulation { id })
    );
}

#[test]
fn a_native_input_placed_above_the_legacy_one_wins_its_fields() {
    use hydra::backend::ReferenceRenderDelegate;
    use hydra::core::scene_index::{PrimEntry, RetainedSceneIndex};
    use hydra::pipeline::Pipeline;
    let id = Path::parse("/World/Mesh").unwrap();
    let run = |native_first: bool| {
        let renderer = ReferenceRenderDelegate::new();
        let native = RetainedSceneIndex::new();
        let builder = Pipeline::builder().render_delegate(Arc::new(renderer.clone()));
        let builder = if native_first {
            builder.native(native.clone()).legacy()
        } else {
            builder.native(native.clone())
        };
        let pipeline = builder.build();
        pipeline
            .front()
            .insert_rprim(tokens().mesh, Arc::new(Legacy), id.clone())
            .unwrap();
        // The ported field: only the transform, on a typeless prim over the legacy mesh.
        native.add_prims(vec![PrimEntry::new(
            id.clone(),
            hydra::core::token::Token::empty(),
            Some(ported_xform(3.0)),
        )]);
        pipeline.sync();
        renderer.snapshot().geometry[&id].transform.w_axis.x
    };
    assert_eq!(run(true), 3.0, "the native input is stronger");
    assert_eq!(run(false), 1.0, "the legacy input is stronger by default");
}
