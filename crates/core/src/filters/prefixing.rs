//! The prefixing scene index: an input moved under a prefix path.
//!
//! The input's `/A` appears as `<prefix>/A`. Paths outside the prefix give the empty prim;
//! ancestors of the prefix list the single next element toward it. Every **absolute path value**
//! in the data (`Path` and `PathArray`, at any depth of containers and vectors) is re-prefixed
//! lazily when read, so relationships (material bindings, instancer ids, dependencies) keep
//! pointing at the right prims. Notices are re-prefixed; the first Added batch is preceded by
//! Added (empty type) for the prefix and its ancestors, so observers learn the path to the
//! input's root; removal of the input's `/` is forwarded as removal of the prefix.

use crate::data_source::{
    ContainerDataSource, ContainerHandle, DataSource, Names, SampleTimes, SampledDataSource,
    SampledHandle, VectorDataSource, VectorHandle,
};
use crate::path::Path;
use crate::scene_index::filter_input::FilterInput;
use crate::scene_index::notice::{AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry};
use crate::scene_index::{NoticeSender, Prim, SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::sync::{Arc, AtomicBool, Ordering};
use crate::token::Token;
use crate::value::{Value, ValueKind};

fn prefixed_value(value: Value, prefix: &Path) -> Value {
    let root = Path::root();
    match value {
        Value::Path(path) => Value::Path(path.replace_prefix(&root, prefix)),
        Value::PathArray(paths) => Value::PathArray(
            paths
                .iter()
                .map(|p| p.replace_prefix(&root, prefix))
                .collect(),
        ),
        other => other,
    }
}

fn wrap(data_source: DataSource, prefix: &Path) -> DataSource {
    match data_source {
        DataSource::Container(inner) => DataSource::Container(Arc::new(PrefixedContainer {
            inner,
            prefix: prefix.clone(),
        })),
        DataSource::Vector(inner) => DataSource::Vector(Arc::new(PrefixedVector {
            inner,
            prefix: prefix.clone(),
        })),
        DataSource::Sampled(inner) => match inner.value_kind() {
            Some(ValueKind::Path | ValueKind::PathArray) | None => {
                DataSource::Sampled(Arc::new(PrefixedSampled {
                    inner,
                    prefix: prefix.clone(),
                }))
            }
            Some(_) => DataSource::Sampled(inner),
        },
        DataSource::Block => DataSource::Block,
    }
}

struct PrefixedContainer {
    inner: ContainerHandle,
    prefix: Path,
}

impl ContainerDataSource for PrefixedContainer {
    fn names(&self) -> Names {
        self.inner.names()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        Some(wrap(self.inner.get(name)?, &self.prefix))
    }
}

struct PrefixedVector {
    inner: VectorHandle,
    prefix: Path,
}

impl VectorDataSource for PrefixedVector {
    fn len(&self) -> usize {
        self.inner.len()
    }

    fn element(&self, index: usize) -> Option<DataSource> {
        Some(wrap(self.inner.element(index)?, &self.prefix))
    }
}

struct PrefixedSampled {
    inner: SampledHandle,
    prefix: Path,
}

impl SampledDataSource for PrefixedSampled {
    fn value(&self, shutter_offset: f32) -> Value {
        prefixed_value(self.inner.value(shutter_offset), &self.prefix)
    }

    fn value_kind(&self) -> Option<ValueKind> {
        self.inner.value_kind()
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        self.inner.sample_times(start, end)
    }
}

/// Moves an input under a prefix; see the module docs.
pub struct PrefixingSceneIndex {
    input: FilterInput,
    prefix: Path,
    announced: AtomicBool,
    sender: NoticeSender,
}

impl PrefixingSceneIndex {
    /// Presents `input` under `prefix`.
    pub fn new(input: SceneIndexHandle, prefix: Path) -> Arc<PrefixingSceneIndex> {
        Arc::new_cyclic(|me| PrefixingSceneIndex {
            input: FilterInput::new(input, me.clone()),
            prefix,
            announced: AtomicBool::new(false),
            sender: NoticeSender::new(),
        })
    }

    fn to_output(&self, path: &Path) -> Path {
        path.replace_prefix(&Path::root(), &self.prefix)
    }

    fn to_input(&self, path: &Path) -> Option<Path> {
        path.has_prefix(&self.prefix)
            .then(|| path.replace_prefix(&self.prefix, &Path::root()))
    }
}

impl SceneIndex for PrefixingSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        let Some(inner) = self.to_input(path) else {
            return Prim::empty();
        };
        let prim = self.input.scene().prim(&inner);
        let data = prim.data.map(|data| -> ContainerHandle {
            Arc::new(PrefixedContainer {
                inner: data,
                prefix: self.prefix.clone(),
            })
        });
        Prim { ty: prim.ty, data }
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        if let Some(inner) = self.to_input(path) {
            return self.input.scene().child_prim_names(&inner);
        }
        if self.prefix.has_prefix(path) {
            let next = self
                .prefix
                .ancestor_with_element_count(path.element_count() + 1);
            return next.map(|n| n.name()).into_iter().collect();
        }
        Names::new()
    }

    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

impl SceneIndexObserver for PrefixingSceneIndex {
    fn prims_added(&self, _input: &dyn SceneIndex, entries: &[AddedEntry]) {
        let mut out = Vec::with_capacity(entries.len() + self.prefix.element_count());
        if !self.announced.swap(true, Ordering::AcqRel) {
            let mut ancestors: Vec<Path> =
                self.prefix.ancestors().filter(|a| !a.is_root()).collect();
            ancestors.reverse();
            out.extend(ancestors.into_iter().map(|path| AddedEntry {
                path,
                ty: Token::empty(),
            }));
        }
        out.extend(entries.iter().map(|e| AddedEntry {
            path: self.to_output(&e.path),
            ty: e.ty,
        }));
        crate::scene_index::notice::order_added(&mut out);
        self.sender.send_added(self, &out);
    }

    fn prims_removed(&self, _input: &dyn SceneIndex, entries: &[RemovedEntry]) {
        let out: Vec<RemovedEntry> = entries
            .iter()
            .map(|e| RemovedEntry {
                path: self.to_output(&e.path),
            })
            .collect();
        self.sender.send_removed(self, &out);
    }

    fn prims_dirtied(&self, _input: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        let out: Vec<DirtiedEntry> = entries
            .iter()
            .map(|e| DirtiedEntry {
                path: self.to_output(&e.path),
                locators: e.locators.clone(),
            })
            .collect();
        self.sender.send_dirtied(self, &out);
    }

    fn prims_renamed(&self, _input: &dyn SceneIndex, entries: &[RenamedEntry]) {
        let out: Vec<RenamedEntry> = entries
            .iter()
            .map(|e| RenamedEntry {
                old_path: self.to_output(&e.old_path),
                new_path: self.to_output(&e.new_path),
            })
            .collect();
        self.sender.send_renamed(self, &out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::locate;
    use crate::data_source::retained::{RetainedContainer, RetainedSampled, RetainedVector};
    use crate::locator::Locator;
    use crate::scene_index::recording::RecordingObserver;
    use crate::scene_index::{PrimEntry, RetainedSceneIndex};
    use crate::sync::Arc;
    use crate::testing::{child_names, p, t};

    #[test]
    fn paths_and_path_values_are_prefixed() {
        let input = RetainedSceneIndex::new();
        let data = RetainedContainer::handle([
            (t("target"), RetainedSampled::data_source(p("/Looks/Red"))),
            (
                t("targets"),
                RetainedSampled::data_source(Arc::<[Path]>::from(vec![p("/A"), p("/B/C")])),
            ),
            (
                t("nested"),
                RetainedVector::data_source(vec![RetainedSampled::data_source(p("/X"))]),
            ),
            (t("number"), RetainedSampled::data_source(7)),
        ]);
        input.add_prims(vec![PrimEntry::new(p("/Geom/Mesh"), t("mesh"), Some(data))]);
        let handle: SceneIndexHandle = input.clone();
        let scene = PrefixingSceneIndex::new(handle, p("/Delegate/Sub"));
        let data = scene.prim(&p("/Delegate/Sub/Geom/Mesh")).data.unwrap();
        let value = |locator: &str| {
            let found = locate(&data, &Locator::parse(locator).unwrap()).unwrap();
            match found {
                DataSource::Vector(v) => v.element(0).unwrap().as_sampled().unwrap().value(0.0),
                other => other.as_sampled().unwrap().value(0.0),
            }
        };
        assert_eq!(value("target"), Value::Path(p("/Delegate/Sub/Looks/Red")));
        assert_eq!(
            value("targets"),
            Value::PathArray(Arc::from(vec![
                p("/Delegate/Sub/A"),
                p("/Delegate/Sub/B/C")
            ]))
        );
        assert_eq!(value("nested"), Value::Path(p("/Delegate/Sub/X")));
        assert_eq!(value("number"), Value::Int(7));
        assert_eq!(scene.prim(&p("/Delegate/Sub/Geom/Mesh")).ty, t("mesh"));
        assert!(!scene.prim(&p("/Geom/Mesh")).is_defined());
        let names = |path: &str| child_names(scene.as_ref(), path);
        assert_eq!(names("/"), ["Delegate"]);
        assert_eq!(names("/Delegate"), ["Sub"]);
        assert_eq!(names("/Delegate/Sub"), ["Geom"]);
        assert!(names("/Elsewhere").is_empty());
    }

    #[test]
    fn scripted_edits_transcript() {
        let input = RetainedSceneIndex::new();
        let handle: SceneIndexHandle = input.clone();
        let scene = PrefixingSceneIndex::new(handle, p("/Prefix"));
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        scene.add_observer(&observer);
        input.add_prims(vec![PrimEntry::new(p("/A/B"), t("mesh"), None)]);
        input.add_prims(vec![PrimEntry::new(p("/A/B"), t("camera"), None)]);
        input
            .dirty_prims(vec![DirtiedEntry {
                path: p("/A/B"),
                locators: Locator::parse("xform").unwrap().into(),
            }])
            .unwrap();
        input.rename_prim(&p("/A/B"), &p("/A/C")).unwrap();
        input.remove_prims(vec![p("/A")]).unwrap();
        insta::assert_snapshot!("prefixing_scripted_edits", recorder.take_transcript());
    }
}
