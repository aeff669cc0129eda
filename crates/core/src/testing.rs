//! Helpers for tests of scene indices and delegates, here and in users' suites (feature
//! `test-util`): short path and token constructors, a notice-transcript check, a check of a
//! container's reads of several fields, and a `SceneDelegate` that records the calls made
//! to it.
//!
//! The constructors panic on malformed literals: they are for test code, where a typo should
//! stop the test at once.
//!
//! ```
//! use hydra_core::scene_index::{PrimEntry, RetainedSceneIndex};
//! use hydra_core::testing::{check_notices, p, t};
//!
//! let scene = RetainedSceneIndex::new();
//! check_notices(scene.as_ref(), || scene.add_prims(vec![PrimEntry::new(p("/A"), t("mesh"), None)]), "added /A (mesh)\n");
//! ```

use glam::{DMat4, DVec3};

use crate::data_source::ContainerDataSource;
use crate::legacy::{
    BasisCurvesTopology, MaterialNetwork, MeshTopology, PrimvarDescriptor, SceneDelegate,
};
use crate::path::Path;
use crate::scene_index::SceneIndex;
use crate::scene_index::SceneIndexObserver;
use crate::scene_index::recording::RecordingObserver;
use crate::sync::{Arc, Mutex, lock};
use crate::token::Token;
use crate::value::Value;

/// The path `text`; panics if it is not a valid prim path.
pub fn p(text: &str) -> Path {
    Path::parse(text).unwrap_or_else(|error| panic!("test path {text:?}: {error}"))
}

/// Path number `code` (0 to 80) of a small tree: one to three levels of the names `a`, `b`
/// and `c` (`/a`, `/b/c`, `/c/a/b`, ...), so that random codes hit parents, children and
/// repeats, as generated edits of a hierarchy should.
pub fn tree_path(code: u8) -> Path {
    let depth = 1 + (code % 3) as u32;
    let text = (1..=depth)
        .map(|level| ["a", "b", "c"][(code as usize / 3usize.pow(level)) % 3])
        .fold(String::new(), |path, name| path + "/" + name);
    p(&text)
}

/// The token `text`.
pub fn t(text: &str) -> Token {
    Token::new(text)
}

/// What `container.sample_fields(base, fields, ..)` hands over, by field (`None` for a field
/// it skipped), beside what reading each field alone with `sample_at` gives: an override of
/// `sample_fields` must make the two equal.
pub fn fields_together_and_alone(
    container: &dyn ContainerDataSource,
    base: &[Token],
    fields: &[&[Token]],
    shutter_offset: f32,
) -> (Vec<Option<Value>>, Vec<Option<Value>>) {
    let mut together = vec![None; fields.len()];
    container.sample_fields(base, fields, shutter_offset, &mut |i, value| {
        together[i] = Some(value)
    });
    let alone = fields
        .iter()
        .map(|field| {
            let locator: Vec<Token> = base.iter().chain(field.iter()).copied().collect();
            container.sample_at(&locator, shutter_offset)
        })
        .collect();
    (together, alone)
}

/// The names of `path`'s children in `scene`, as text, in the scene's order.
pub fn child_names(scene: &dyn SceneIndex, path: &str) -> Vec<String> {
    scene
        .child_prim_names(&p(path))
        .iter()
        .map(|n| n.to_string())
        .collect()
}

/// Runs `edit` while recording `scene`'s notices and asserts their transcript (the
/// [`RecordingObserver`] format: one line an entry, `--` between batches) equals `expect`.
#[track_caller]
pub fn check_notices(scene: &dyn SceneIndex, edit: impl FnOnce(), expect: &str) {
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    scene.add_observer(&observer);
    edit();
    scene.remove_observer(&observer);
    assert_eq!(recorder.take_transcript(), expect);
}

/// A `SceneDelegate` that records every call (method name and id) and answers from the
/// delegate it wraps.
pub struct RecordingSceneDelegate {
    inner: Arc<dyn SceneDelegate>,
    calls: Mutex<Vec<(&'static str, Path)>>,
}

impl RecordingSceneDelegate {
    /// Records the calls made to `inner`.
    pub fn new(inner: Arc<dyn SceneDelegate>) -> Arc<RecordingSceneDelegate> {
        Arc::new(RecordingSceneDelegate {
            inner,
            calls: Mutex::new(Vec::new()),
        })
    }

    /// The calls so far, in order, emptying the record.
    pub fn take_calls(&self) -> Vec<(&'static str, Path)> {
        std::mem::take(&mut *lock(&self.calls))
    }

    fn record(&self, method: &'static str, id: &Path) {
        lock(&self.calls).push((method, id.clone()));
    }
}

impl SceneDelegate for RecordingSceneDelegate {
    fn transform(&self, id: &Path) -> DMat4 {
        self.record("transform", id);
        self.inner.transform(id)
    }
    fn sample_transform(&self, id: &Path) -> Vec<(f32, DMat4)> {
        self.record("sample_transform", id);
        self.inner.sample_transform(id)
    }
    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        self.record("mesh_topology", id);
        self.inner.mesh_topology(id)
    }
    fn basis_curves_topology(&self, id: &Path) -> BasisCurvesTopology {
        self.record("basis_curves_topology", id);
        self.inner.basis_curves_topology(id)
    }
    fn extent(&self, id: &Path) -> Option<(DVec3, DVec3)> {
        self.record("extent", id);
        self.inner.extent(id)
    }
    fn visible(&self, id: &Path) -> bool {
        self.record("visible", id);
        self.inner.visible(id)
    }
    fn double_sided(&self, id: &Path) -> bool {
        self.record("double_sided", id);
        self.inner.double_sided(id)
    }
    fn render_tag(&self, id: &Path) -> Token {
        self.record("render_tag", id);
        self.inner.render_tag(id)
    }
    fn material_id(&self, id: &Path) -> Option<Path> {
        self.record("material_id", id);
        self.inner.material_id(id)
    }
    fn instancer_id(&self, id: &Path) -> Option<Path> {
        self.record("instancer_id", id);
        self.inner.instancer_id(id)
    }
    fn instancer_prototypes(&self, id: &Path) -> Vec<Path> {
        self.record("instancer_prototypes", id);
        self.inner.instancer_prototypes(id)
    }
    fn instance_indices(&self, id: &Path, prototype: &Path) -> Arc<[i32]> {
        self.record("instance_indices", id);
        self.inner.instance_indices(id, prototype)
    }
    fn get(&self, id: &Path, key: Token) -> Value {
        self.record("get", id);
        self.inner.get(id, key)
    }
    fn sample_primvar(&self, id: &Path, key: Token) -> Vec<(f32, Value)> {
        self.record("sample_primvar", id);
        self.inner.sample_primvar(id, key)
    }
    fn indexed_primvar(&self, id: &Path, key: Token) -> Option<(Value, Arc<[i32]>)> {
        self.record("indexed_primvar", id);
        self.inner.indexed_primvar(id, key)
    }
    fn primvar_descriptors(&self, id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        self.record("primvar_descriptors", id);
        self.inner.primvar_descriptors(id, interpolation)
    }
    fn camera_param(&self, id: &Path, name: Token) -> Value {
        self.record("camera_param", id);
        self.inner.camera_param(id, name)
    }
    fn light_param(&self, id: &Path, name: Token) -> Value {
        self.record("light_param", id);
        self.inner.light_param(id, name)
    }
    fn material_resource(&self, id: &Path) -> Option<MaterialNetwork> {
        self.record("material_resource", id);
        self.inner.material_resource(id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene_index::{PrimEntry, RetainedSceneIndex};

    struct Plain;
    impl SceneDelegate for Plain {}

    #[test]
    fn the_recording_delegate_records_and_forwards() {
        let recording = RecordingSceneDelegate::new(Arc::new(Plain));
        assert_eq!(recording.transform(&p("/A")), DMat4::IDENTITY);
        assert!(recording.visible(&p("/B")));
        assert_eq!(
            recording.take_calls(),
            [("transform", p("/A")), ("visible", p("/B"))]
        );
        assert!(recording.take_calls().is_empty());
    }

    #[test]
    fn check_notices_compares_the_transcript() {
        let scene = RetainedSceneIndex::new();
        check_notices(
            scene.as_ref(),
            || scene.add_prims(vec![PrimEntry::new(p("/A/B"), t("mesh"), None)]),
            "added /A ()\nadded /A/B (mesh)\n",
        );
        let wrong = std::panic::catch_unwind(|| {
            check_notices(scene.as_ref(), || {}, "added /C (mesh)\n");
        });
        assert!(wrong.is_err(), "a different transcript fails the check");
    }
}
