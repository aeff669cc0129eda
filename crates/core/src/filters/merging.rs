//! The merging scene index: several inputs presented as one scene.
//!
//! Inputs are ordered by insertion: **the first added is the strongest**. Each input has an
//! active root (`/` for the whole input); it contributes only prims at or below its root.
//!
//! - `prim(path)`: the type is the first non-empty type among the contributing inputs; the data
//!   is an overlay of their data, strongest first. With one input, the input's prim as is.
//! - `child_prim_names(path)`: the union of the inputs' children, strongest input's order first,
//!   plus the next element toward any input root that lies below `path`.
//! - Added from an input is forwarded with the **merged** type. Dirtied is forwarded unchanged.
//!   Renames become Removed then Added. Entries an input does not contribute (outside its
//!   root) are dropped, so notices and traversal agree; a Removed above an input's root
//!   removes what the input contributed under that root.
//! - Removed from an input: if no other input has a prim or children there, it is forwarded;
//!   otherwise the subtree is **resynced**: Removed for the path, then Added for every prim the
//!   merged scene still has under it (Hydra sends only the Added, leaving descendants that only
//!   the removed input had in the observers' view).
//! - Adding or removing an input while observed sends the Added / Removed (or resync) entries that
//!   make observers match the new merged scene.

use rustc_hash::FxHashSet;
use smallvec::SmallVec;

use crate::data_source::overlay::OverlayContainer;
use crate::data_source::{ContainerHandle, Names};
use crate::path::Path;
use crate::scene_index::filter_input::FilterInput;
use crate::scene_index::notice::{
    self, AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry, renamed_to_removed_and_added,
};
use crate::scene_index::observer::deliver_all;
use crate::scene_index::{
    NoticeSender, Prim, PrimView, SceneIndex, SceneIndexHandle, SceneIndexObserver,
};
use crate::sync::{Arc, ShardedLock, Weak, sharded_read, sharded_write};
use crate::token::Token;

struct Input {
    input: FilterInput,
    root: Path,
}

/// Merges inputs, strongest first; see the module docs.
pub struct MergingSceneIndex {
    /// Read once per prim by parallel syncs, written when an input comes or goes: sharded.
    inputs: ShardedLock<Vec<Input>>,
    sender: NoticeSender,
    me: Weak<MergingSceneIndex>,
}

impl MergingSceneIndex {
    /// A merging scene index with no inputs.
    pub fn new() -> Arc<MergingSceneIndex> {
        Arc::new_cyclic(|me| MergingSceneIndex {
            inputs: ShardedLock::new(Vec::new()),
            sender: NoticeSender::new(),
            me: me.clone(),
        })
    }

    /// Adds `scene` as the weakest input, contributing the prims at and below `root`.
    pub fn add_input(&self, scene: SceneIndexHandle, root: Path) {
        sharded_write(&self.inputs).push(Input {
            input: FilterInput::new(scene.clone(), self.me.clone()),
            root: root.clone(),
        });
        if !self.sender.is_observed() {
            return;
        }
        let mut added: Vec<AddedEntry> = root
            .ancestors()
            .skip(1)
            .filter(|a| !a.is_root())
            .map(|path| AddedEntry {
                ty: self.prim(&path).ty,
                path,
            })
            .collect();
        added.reverse();
        for path in PrimView::new(scene.as_ref(), root) {
            added.push(AddedEntry {
                ty: self.prim(&path).ty,
                path,
            });
        }
        notice::order_added(&mut added);
        self.sender.send_added(self, &added);
    }

    /// Removes the input `scene` (compared by identity); prims that other inputs still provide
    /// are resynced, the others removed. Returns false if `scene` was not an input.
    pub fn remove_input(&self, scene: &SceneIndexHandle) -> bool {
        let removed = {
            let mut inputs = sharded_write(&self.inputs);
            let Some(position) = inputs.iter().position(|i| i.input.is(scene.as_ref())) else {
                return false;
            };
            inputs.remove(position)
        };
        let scene = removed.input.scene().clone();
        // Dropping the input unregisters the merge from it.
        drop(removed.input);
        if self.sender.is_observed() {
            self.resync_or_remove(std::slice::from_ref(&removed.root), Some(scene.as_ref()));
        }
        true
    }

    /// Number of inputs.
    pub fn input_count(&self) -> usize {
        sharded_read(&self.inputs).len()
    }

    /// The inputs whose root covers `path`, strongest first.
    fn contributing(&self, path: &Path) -> SmallVec<[SceneIndexHandle; 4]> {
        sharded_read(&self.inputs)
            .iter()
            .filter(|i| path.has_prefix(&i.root))
            .map(|i| i.input.scene().clone())
            .collect()
    }

    /// The roots under which `input` contributes (one, unless it was added more than once).
    fn roots_of(&self, input: &dyn SceneIndex) -> SmallVec<[Path; 1]> {
        sharded_read(&self.inputs)
            .iter()
            .filter(|i| i.input.is(input))
            .map(|i| i.root.clone())
            .collect()
    }

    fn input_added(&self, input: &dyn SceneIndex, entries: &[AddedEntry]) {
        let roots = self.roots_of(input);
        let resolved: Vec<AddedEntry> = entries
            .iter()
            .filter(|e| contributes(&roots, &e.path))
            .map(|e| AddedEntry {
                path: e.path.clone(),
                ty: self.prim(&e.path).ty,
            })
            .collect();
        self.sender.send_added(self, &resolved);
    }

    fn input_dirtied(&self, input: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        let roots = self.roots_of(input);
        if entries.iter().all(|e| contributes(&roots, &e.path)) {
            return self.sender.send_dirtied(self, entries);
        }
        let kept: Vec<DirtiedEntry> = entries
            .iter()
            .filter(|e| contributes(&roots, &e.path))
            .cloned()
            .collect();
        self.sender.send_dirtied(self, &kept);
    }

    fn input_removed(&self, input: &dyn SceneIndex, entries: &[RemovedEntry]) {
        let roots = self.roots_of(input);
        // A removal above a root takes away everything the input contributed under that root.
        let paths: Vec<Path> = entries
            .iter()
            .flat_map(|e| {
                let path = &e.path;
                let covered: SmallVec<[Path; 1]> = if contributes(&roots, path) {
                    SmallVec::from_elem(path.clone(), 1)
                } else {
                    roots
                        .iter()
                        .filter(|r| r.has_prefix(path))
                        .cloned()
                        .collect()
                };
                covered
            })
            .collect();
        self.resync_or_remove(&paths, Some(input));
    }

    /// For each path: forwarded as Removed if no remaining input has anything there, otherwise
    /// Removed followed by Added for the merged subtree that remains.
    fn resync_or_remove(&self, paths: &[Path], gone: Option<&dyn SceneIndex>) {
        let inputs: Vec<(SceneIndexHandle, Path)> = sharded_read(&self.inputs)
            .iter()
            .filter(|i| gone.is_none_or(|g| !i.input.is(g)))
            .map(|i| (i.input.scene().clone(), i.root.clone()))
            .collect();
        let mut removed: Vec<RemovedEntry> = paths
            .iter()
            .map(|path| RemovedEntry { path: path.clone() })
            .collect();
        notice::prune_removed(&mut removed);
        let mut added = Vec::new();
        for entry in &removed {
            let still_there = inputs.iter().any(|(scene, root)| {
                if entry.path.has_prefix(root) {
                    scene.prim(&entry.path).is_defined()
                        || !scene.child_prim_names(&entry.path).is_empty()
                } else {
                    root.has_prefix(&entry.path)
                }
            });
            if still_there {
                for path in PrimView::new(self, entry.path.clone()) {
                    added.push(AddedEntry {
                        ty: self.prim(&path).ty,
                        path,
                    });
                }
            }
        }
        notice::order_added(&mut added);
        deliver_all(|| {
            self.sender.send_removed(self, &removed);
            self.sender.send_added(self, &added);
        });
    }
}

/// True if an input rooted at `roots` contributes the prim at `path`.
fn contributes(roots: &[Path], path: &Path) -> bool {
    roots.iter().any(|root| path.has_prefix(root))
}

impl SceneIndexObserver for MergingSceneIndex {
    fn prims_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        self.input_added(sender, entries);
    }

    fn prims_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        self.input_removed(sender, entries);
    }

    fn prims_dirtied(&self, sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        self.input_dirtied(sender, entries);
    }

    fn prims_renamed(&self, sender: &dyn SceneIndex, entries: &[RenamedEntry]) {
        let (removed, added) = renamed_to_removed_and_added(sender, entries);
        self.input_removed(sender, &removed);
        self.input_added(sender, &added);
    }
}

impl SceneIndex for MergingSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        {
            // One contributing input (the common case) is read in place: cloning its handle
            // would make every sync thread write the input's one reference count.
            let all = sharded_read(&self.inputs);
            let mut contributing = all.iter().filter(|i| path.has_prefix(&i.root));
            if let (Some(only), None) = (contributing.next(), contributing.next()) {
                return only.input.scene().prim(path);
            }
        }
        let inputs = self.contributing(path);
        let mut ty = Token::empty();
        let mut data: SmallVec<[ContainerHandle; 4]> = SmallVec::new();
        for input in &inputs {
            let prim = input.prim(path);
            if ty.is_empty() {
                ty = prim.ty;
            }
            data.extend(prim.data);
        }
        let data = match data.len() {
            0 => None,
            _ => Some(OverlayContainer::handle(data)),
        };
        Prim { ty, data }
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        let inputs: Vec<(SceneIndexHandle, Path)> = sharded_read(&self.inputs)
            .iter()
            .map(|i| (i.input.scene().clone(), i.root.clone()))
            .collect();
        let mut seen: FxHashSet<Token> = FxHashSet::default();
        let mut names = Names::new();
        for (scene, root) in &inputs {
            if path.has_prefix(root) {
                for name in scene.child_prim_names(path) {
                    if seen.insert(name) {
                        names.push(name);
                    }
                }
            } else if root.has_prefix(path) {
                let next = root
                    .ancestor_with_element_count(path.element_count() + 1)
                    .map(|p| p.name());
                if let Some(name) = next.filter(|name| seen.insert(*name)) {
                    names.push(name);
                }
            }
        }
        names
    }

    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::locate;
    use crate::data_source::retained::{RetainedContainer, RetainedSampled};
    use crate::locator::Locator;
    use crate::scene_index::recording::RecordingObserver;
    use crate::scene_index::{PrimEntry, RetainedSceneIndex};
    use crate::testing::{child_names, p, t};
    use crate::value::Value;

    fn with_value(name: &str, value: i32) -> Option<ContainerHandle> {
        Some(RetainedContainer::handle([(
            t(name),
            RetainedSampled::data_source(value),
        )]))
    }

    fn value_at(scene: &dyn SceneIndex, path: &str, locator: &str) -> Option<Value> {
        let data = scene.prim(&p(path)).data?;
        Some(
            locate(&data, &Locator::parse(locator).unwrap())?
                .as_sampled()?
                .value(0.0),
        )
    }

    #[test]
    fn entries_outside_an_input_root_are_not_forwarded() {
        let input = RetainedSceneIndex::new();
        let merged = MergingSceneIndex::new();
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        merged.add_observer(&observer);
        merged.add_input(input.clone(), p("/Deep/Root"));
        assert_eq!(
            recorder.take_transcript(),
            "added /Deep ()\nadded /Deep/Root ()\n"
        );
        input.add_prims(vec![
            PrimEntry::new(p("/Other"), t("mesh"), None),
            PrimEntry::new(p("/Deep/Root/In"), t("mesh"), None),
        ]);
        input
            .dirty_prims(vec![
                DirtiedEntry {
                    path: p("/Other"),
                    locators: Locator::parse("xform").unwrap().into(),
                },
                DirtiedEntry {
                    path: p("/Deep/Root/In"),
                    locators: Locator::parse("xform").unwrap().into(),
                },
            ])
            .unwrap();
        input.remove_prims(vec![p("/Other")]).unwrap();
        // Notices and traversal agree: /Other is neither announced nor there.
        assert!(!merged.prim(&p("/Other")).is_defined());
        assert_eq!(child_names(merged.as_ref(), "/"), ["Deep"]);
        assert_eq!(
            recorder.take_transcript(),
            "added /Deep/Root ()\nadded /Deep/Root/In (mesh)\n--\ndirtied /Deep/Root/In { xform }\n"
        );
        // Removing an ancestor of the root takes away everything under the root.
        input.remove_prims(vec![p("/Deep")]).unwrap();
        assert_eq!(recorder.take_transcript(), "removed /Deep/Root\n");
    }

    fn setup() -> (
        Arc<RetainedSceneIndex>,
        Arc<RetainedSceneIndex>,
        Arc<MergingSceneIndex>,
        Arc<RecordingObserver>,
    ) {
        let strong = RetainedSceneIndex::new();
        let weak = RetainedSceneIndex::new();
        strong.add_prims(vec![PrimEntry::new(
            p("/World/A"),
            Token::empty(),
            with_value("a", 1),
        )]);
        weak.add_prims(vec![
            PrimEntry::new(p("/World/A"), t("mesh"), with_value("a", 2)),
            PrimEntry::new(p("/World/B"), t("camera"), with_value("b", 3)),
        ]);
        let merged = MergingSceneIndex::new();
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        merged.add_observer(&observer);
        merged.add_input(strong.clone(), Path::root());
        merged.add_input(weak.clone(), Path::root());
        (strong, weak, merged, recorder)
    }

    #[test]
    fn precedence_types_data_and_children() {
        let (_strong, _weak, merged, _recorder) = setup();
        assert_eq!(
            merged.prim(&p("/World/A")).ty,
            t("mesh"),
            "first non-empty type"
        );
        assert_eq!(
            value_at(merged.as_ref(), "/World/A", "a"),
            Some(Value::Int(1)),
            "strongest data wins"
        );
        assert_eq!(
            value_at(merged.as_ref(), "/World/B", "b"),
            Some(Value::Int(3))
        );
        assert_eq!(child_names(merged.as_ref(), "/World"), ["A", "B"]);
        assert_eq!(merged.input_count(), 2);
    }

    #[test]
    fn removal_that_another_input_covers_becomes_a_resync() {
        let (strong, weak, _merged, recorder) = setup();
        recorder.take();
        strong.remove_prims(vec![p("/World")]).unwrap();
        assert_eq!(
            recorder.take_transcript(),
            "removed /World\n--\nadded /World ()\nadded /World/A (mesh)\nadded /World/B (camera)\n"
        );
        weak.remove_prims(vec![p("/World/B")]).unwrap();
        assert_eq!(recorder.take_transcript(), "removed /World/B\n");
        weak.add_prims(vec![PrimEntry::new(p("/World/C"), t("light"), None)]);
        weak.dirty_prims(vec![DirtiedEntry {
            path: p("/World/C"),
            locators: Locator::parse("light").unwrap().into(),
        }])
        .unwrap();
        assert_eq!(
            recorder.take_transcript(),
            "added /World/C (light)\n--\ndirtied /World/C { light }\n"
        );
    }

    #[test]
    fn inputs_with_roots_and_input_removal() {
        let (_strong, weak, merged, recorder) = setup();
        let extra = RetainedSceneIndex::new();
        extra.add_prims(vec![
            PrimEntry::new(p("/Deep/Root/X"), t("mesh"), None),
            PrimEntry::new(p("/Other"), t("mesh"), None),
        ]);
        recorder.take();
        merged.add_input(extra.clone(), p("/Deep/Root"));
        assert_eq!(
            recorder.take_transcript(),
            "added /Deep ()\nadded /Deep/Root ()\nadded /Deep/Root/X (mesh)\n"
        );
        assert_eq!(child_names(merged.as_ref(), "/"), ["World", "Deep"]);
        assert!(
            !merged.prim(&p("/Other")).is_defined(),
            "outside its root an input contributes nothing"
        );
        let weak_handle: SceneIndexHandle = weak.clone();
        assert!(merged.remove_input(&weak_handle));
        assert!(!merged.remove_input(&weak_handle));
        assert_eq!(
            recorder.take_transcript(),
            "removed /\n--\nadded / ()\nadded /World ()\nadded /Deep ()\nadded /World/A ()\nadded /Deep/Root ()\nadded /Deep/Root/X (mesh)\n"
        );
        assert_eq!(merged.prim(&p("/World/A")).ty, Token::empty());
    }

    #[test]
    fn scripted_edits_transcript() {
        let (strong, weak, _merged, recorder) = setup();
        recorder.take();
        weak.add_prims(vec![PrimEntry::new(p("/World/Geo/Cube"), t("mesh"), None)]);
        strong.add_prims(vec![PrimEntry::new(
            p("/World/Geo/Cube"),
            t("basisCurves"),
            None,
        )]);
        weak.dirty_prims(vec![DirtiedEntry {
            path: p("/World/Geo/Cube"),
            locators: Locator::parse("xform").unwrap().into(),
        }])
        .unwrap();
        strong.remove_prims(vec![p("/World/Geo")]).unwrap();
        weak.rename_prim(&p("/World/Geo"), &p("/World/Moved"))
            .unwrap();
        insta::assert_snapshot!("merging_scripted_edits", recorder.take_transcript());
    }
}
