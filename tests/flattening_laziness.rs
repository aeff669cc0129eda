//! Requesting a handle computes nothing, through flattening too: over legacy prims, listing a
//! flattened prim's names and getting its flattened containers and their fields calls no
//! `SceneDelegate` method; reading a value calls only the method behind it.

use glam::{DMat4, DVec3};
use hydra::core::data_source::DataSource;
use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::legacy::{DirtyBitsTranslator, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::scene_index::SceneIndex;
use hydra::core::sync::{Arc, Mutex, lock};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::frontend::FrontRenderIndex;

#[derive(Default)]
struct Counting {
    calls: Mutex<Vec<&'static str>>,
}

impl Counting {
    fn take(&self) -> Vec<&'static str> {
        std::mem::take(&mut *lock(&self.calls))
    }
}

impl SceneDelegate for Counting {
    fn transform(&self, _id: &Path) -> DMat4 {
        lock(&self.calls).push("transform");
        DMat4::from_translation(DVec3::X)
    }
    fn visible(&self, _id: &Path) -> bool {
        lock(&self.calls).push("visible");
        true
    }
    fn render_tag(&self, _id: &Path) -> Token {
        lock(&self.calls).push("render_tag");
        tokens().geometry
    }
    fn material_id(&self, _id: &Path) -> Option<Path> {
        lock(&self.calls).push("material_id");
        None
    }
    fn primvar_descriptors(
        &self,
        _id: &Path,
        _interpolation: Token,
    ) -> Vec<hydra::core::legacy::PrimvarDescriptor> {
        lock(&self.calls).push("primvar_descriptors");
        Vec::new()
    }
}

fn container(data: &DataSource) -> &hydra::core::data_source::ContainerHandle {
    data.as_container().expect("a container")
}

#[test]
fn flattened_handles_and_names_call_no_delegate_method() {
    let index = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
    let delegate = Arc::new(Counting::default());
    let handle: Arc<dyn SceneDelegate> = delegate.clone();
    let id = Path::parse("/World/Mesh").unwrap();
    index
        .insert_rprim(tokens().mesh, handle, id.clone())
        .unwrap();
    let flat = FlatteningSceneIndex::new(index.scene_index());
    let t = tokens();

    let data = flat.prim(&id).data.unwrap();
    let names = data.names();
    for name in [
        t.xform,
        t.visibility,
        t.purpose,
        t.primvars,
        t.material_bindings,
    ] {
        assert!(names.contains(&name), "{name} is listed");
    }
    let xform = data.get(t.xform).unwrap();
    let matrix = container(&xform).get(t.matrix).unwrap();
    let visibility = data.get(t.visibility).unwrap();
    let visible = container(&visibility).get(t.visibility).unwrap();
    let purpose = data.get(t.purpose).unwrap();
    let tag = container(&purpose).get(t.purpose).unwrap();
    let bindings = data.get(t.material_bindings).unwrap();
    let primvars = data.get(t.primvars).unwrap();
    assert_eq!(
        delegate.take(),
        Vec::<&str>::new(),
        "handles compute nothing"
    );

    // Each value calls the one method behind it.
    let world = matrix.as_sampled().unwrap().value(0.0);
    assert_eq!(world, DMat4::from_translation(DVec3::X).into());
    assert_eq!(delegate.take(), ["transform"]);
    visible.as_sampled().unwrap().value(0.0);
    assert_eq!(delegate.take(), ["visible"]);
    tag.as_sampled().unwrap().value(0.0);
    assert_eq!(delegate.take(), ["render_tag"]);
    assert!(container(&bindings).names().is_empty());
    assert_eq!(delegate.take(), ["material_id"]);
    assert!(container(&primvars).names().is_empty());
    assert!(
        delegate
            .take()
            .iter()
            .all(|call| *call == "primvar_descriptors")
    );
}
