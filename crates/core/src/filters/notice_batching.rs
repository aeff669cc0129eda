//! The notice batching scene index: hold notices during bulk edits, send them consolidated.
//!
//! Outside a batch, notices pass through untouched (no copy). Between
//! [`begin_batch`](NoticeBatchingSceneIndex::begin_batch) and the matching
//! [`end_batch`](NoticeBatchingSceneIndex::end_batch) (batches nest; the outermost end flushes)
//! notices are queued and consolidated, so the flush follows the order rules of
//! [`crate::scene_index::notice`]:
//!
//! - one Removed batch first: every removed subtree root, none under another;
//! - then one Added batch, parents first, one entry per path with its last type; an Added queued
//!   before a later removal of it (or of an ancestor) is dropped;
//! - then one Dirtied batch, one entry per path with the union of its locators; dirt on a path
//!   that is Added in the same flush, or removed after it was dirtied, is dropped (Added already
//!   means "everything changed").
//!
//! Renames are queued as Removed then Added (read from the input at rename time). Queries pass
//! through live, as in Hydra: during a batch, observers that query see the current input, which
//! may be ahead of the notices they have received.
//!
//! Consolidation costs O(entries · R · log depth), R the number of distinct depths among the
//! queued removals (none in the common batch of inserts and dirties): each queued entry checks
//! its ancestor at each such depth once, at flush, never its whole ancestor chain.

use std::collections::BTreeSet;

use crate::data_source::Names;
use crate::locator_set::LocatorSet;
use crate::path::Path;
use crate::path_table::PathMap;
use crate::scene_index::filter_input::FilterInput;
use crate::scene_index::notice::{
    self, AddedEntry, DirtiedEntry, RemovedEntry, renamed_to_removed_and_added,
};
use crate::scene_index::observer::deliver_all;
use crate::scene_index::{NoticeSender, Prim, SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::sync::{Arc, Mutex, lock};
use crate::token::Token;

#[derive(Default)]
struct Queue {
    depth: usize,
    sequence: u64,
    /// Latest removal of each path.
    removed: PathMap<u64>,
    /// The element counts of the removed paths: the only ancestors worth checking.
    removed_depths: BTreeSet<usize>,
    /// Latest type and sequence of each added path, in first-seen order.
    added: Vec<(Path, Token, u64)>,
    /// Where each path of `added[..indexed]` is. A batch that arrives when nothing is queued
    /// is kept unindexed (a batch holds each path once, by the order rules): the common flush
    /// of one batch of inserts then builds no map; any later notice indexes it first.
    added_at: PathMap<usize>,
    indexed: usize,
    /// A second Added batch was merged into `added`: only then can a child precede its
    /// parent there (one batch lists parents first already, by the order rules).
    merged: bool,
    /// Locators and latest sequence of each dirtied path, in first-seen order.
    dirtied: Vec<(Path, LocatorSet, u64)>,
    dirtied_at: PathMap<usize>,
}

impl Queue {
    fn next(&mut self) -> u64 {
        self.sequence += 1;
        self.sequence
    }

    /// True when nothing at all is queued.
    fn is_empty(&self) -> bool {
        self.added.is_empty() && self.removed.is_empty() && self.dirtied.is_empty()
    }

    /// Puts every added path in `added_at`.
    fn index_added(&mut self) {
        for (at, (path, _, _)) in self.added.iter().enumerate().skip(self.indexed) {
            self.added_at.insert(path.clone(), at);
        }
        self.indexed = self.added.len();
    }

    /// True if `path` or one of its ancestors was removed after `sequence`.
    fn removed_after(&self, path: &Path, sequence: u64) -> bool {
        !self.removed.is_empty()
            && self
                .removed_depths
                .range(..=path.element_count())
                .filter_map(|&depth| path.ancestor_with_element_count(depth))
                .any(|a| self.removed.get(&a).is_some_and(|&r| r > sequence))
    }

    /// The consolidated batch; the queue is left empty at the same depth. What it held is
    /// moved into the entries, not cloned.
    fn take(&mut self) -> (Vec<RemovedEntry>, Vec<AddedEntry>, Vec<DirtiedEntry>) {
        let mut queue = std::mem::replace(
            self,
            Queue {
                depth: self.depth,
                ..Queue::default()
            },
        );
        if !queue.dirtied.is_empty() {
            queue.index_added();
        }
        let mut removed: Vec<RemovedEntry> = queue
            .removed
            .keys()
            .cloned()
            .map(|path| RemovedEntry { path })
            .collect();
        removed.sort_by(|a, b| a.path.cmp(&b.path));
        notice::prune_removed(&mut removed);
        let mut dirtied = Vec::with_capacity(queue.dirtied.len());
        for (path, locators, sequence) in std::mem::take(&mut queue.dirtied) {
            let resynced = queue
                .added_at
                .get(&path)
                .is_some_and(|&i| !queue.removed_after(&path, queue.added[i].2));
            if !resynced && !queue.removed_after(&path, sequence) {
                dirtied.push(DirtiedEntry { path, locators });
            }
        }
        let mut added: Vec<AddedEntry> = Vec::with_capacity(queue.added.len());
        for (path, ty, sequence) in std::mem::take(&mut queue.added) {
            if !queue.removed_after(&path, sequence) {
                added.push(AddedEntry { path, ty });
            }
        }
        // `added` holds each path once already (`added_at`), and keeps the order of the one
        // batch it came from unless batches were merged.
        if queue.merged {
            notice::parents_first(&mut added);
        }
        (removed, added, dirtied)
    }
}

/// Queues and consolidates notices between begin and end; see the module docs.
pub struct NoticeBatchingSceneIndex {
    input: FilterInput,
    queue: Mutex<Queue>,
    sender: NoticeSender,
}

impl NoticeBatchingSceneIndex {
    /// Wraps `input`; no batch is open.
    pub fn new(input: SceneIndexHandle) -> Arc<NoticeBatchingSceneIndex> {
        Arc::new_cyclic(|me| NoticeBatchingSceneIndex {
            input: FilterInput::new(input, me.clone()),
            queue: Mutex::new(Queue::default()),
            sender: NoticeSender::new(),
        })
    }

    /// Opens a (possibly nested) batch.
    pub fn begin_batch(&self) {
        lock(&self.queue).depth += 1;
    }

    /// Closes a batch; closing the outermost one flushes. An unmatched end does nothing.
    pub fn end_batch(&self) {
        let flushed = {
            let mut queue = lock(&self.queue);
            if queue.depth == 0 {
                return;
            }
            queue.depth -= 1;
            if queue.depth > 0 {
                return;
            }
            queue.take()
        };
        let (removed, added, dirtied) = flushed;
        deliver_all(|| {
            self.sender.send_removed(self, &removed);
            self.sender.send_added(self, &added);
            self.sender.send_dirtied(self, &dirtied);
        });
    }

    /// Closes a batch as [`end_batch`](Self::end_batch) does, with the last notices of the
    /// batch sent by `send_last` into this index's input (a holder upstream releasing what it
    /// held). When the outermost batch closes with nothing queued, the flush would be exactly
    /// what `send_last` sends, so the batch is closed first and those notices pass through
    /// as they come, never queued: a batch of inserts held upstream and released at its end
    /// (the legacy render index's) is then not copied into the queue and out again.
    /// Otherwise they are queued and consolidated with the rest.
    pub fn end_batch_with(&self, send_last: impl FnOnce()) {
        {
            let mut queue = lock(&self.queue);
            if queue.depth == 1 && queue.is_empty() {
                queue.depth = 0;
                drop(queue);
                return send_last();
            }
        }
        send_last();
        self.end_batch();
    }

    /// True while a batch is open.
    pub fn is_batching(&self) -> bool {
        lock(&self.queue).depth > 0
    }
}

impl SceneIndex for NoticeBatchingSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        self.input.scene().prim(path)
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        self.input.scene().child_prim_names(path)
    }

    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

impl SceneIndexObserver for NoticeBatchingSceneIndex {
    fn prims_added(&self, _input: &dyn SceneIndex, entries: &[AddedEntry]) {
        let mut queue = lock(&self.queue);
        if queue.depth == 0 {
            drop(queue);
            return self.sender.send_added(self, entries);
        }
        if queue.is_empty() {
            queue.added.reserve(entries.len());
            for entry in entries {
                let sequence = queue.next();
                queue.added.push((entry.path.clone(), entry.ty, sequence));
            }
            return;
        }
        queue.index_added();
        queue.merged |= !queue.added.is_empty();
        for entry in entries {
            let sequence = queue.next();
            match queue.added_at.get(&entry.path).copied() {
                Some(i) => queue.added[i] = (entry.path.clone(), entry.ty, sequence),
                None => {
                    let at = queue.added.len();
                    queue.added_at.insert(entry.path.clone(), at);
                    queue.added.push((entry.path.clone(), entry.ty, sequence));
                }
            }
        }
        queue.indexed = queue.added.len();
    }

    fn prims_removed(&self, _input: &dyn SceneIndex, entries: &[RemovedEntry]) {
        let mut queue = lock(&self.queue);
        if queue.depth == 0 {
            drop(queue);
            return self.sender.send_removed(self, entries);
        }
        for entry in entries {
            let sequence = queue.next();
            queue.removed.insert(entry.path.clone(), sequence);
            queue.removed_depths.insert(entry.path.element_count());
        }
    }

    fn prims_dirtied(&self, _input: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        let mut queue = lock(&self.queue);
        if queue.depth == 0 {
            drop(queue);
            return self.sender.send_dirtied(self, entries);
        }
        for entry in entries {
            let sequence = queue.next();
            match queue.dirtied_at.get(&entry.path).copied() {
                Some(i) => {
                    queue.dirtied[i].1.insert_set(&entry.locators);
                    queue.dirtied[i].2 = sequence;
                }
                None => {
                    let at = queue.dirtied.len();
                    queue.dirtied_at.insert(entry.path.clone(), at);
                    queue
                        .dirtied
                        .push((entry.path.clone(), entry.locators.clone(), sequence));
                }
            }
        }
    }

    fn prims_renamed(&self, input: &dyn SceneIndex, entries: &[crate::scene_index::RenamedEntry]) {
        let (removed, added) = renamed_to_removed_and_added(input, entries);
        self.prims_removed(input, &removed);
        self.prims_added(input, &added);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::locator::Locator;
    use crate::scene_index::recording::{Notice, RecordingObserver};
    use crate::scene_index::{PrimEntry, RetainedSceneIndex};
    use crate::testing::{p, t, tree_path};

    fn dirty(path: &str, locator: &str) -> DirtiedEntry {
        DirtiedEntry {
            path: p(path),
            locators: Locator::parse(locator).unwrap().into(),
        }
    }

    fn setup() -> (
        Arc<RetainedSceneIndex>,
        Arc<NoticeBatchingSceneIndex>,
        Arc<RecordingObserver>,
    ) {
        let input = RetainedSceneIndex::new();
        let handle: SceneIndexHandle = input.clone();
        let scene = NoticeBatchingSceneIndex::new(handle);
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        scene.add_observer(&observer);
        (input, scene, recorder)
    }

    proptest::proptest! {
        /// Over prims held before the batch, batches of adds (each listing its paths in an
        /// order that obeys the rules, as the retained input sends them) and removals, held
        /// and flushed: the one Added batch lists parents first, each path once, every path
        /// the input holds at the flush with its type there. One batch passes in its own
        /// order; merged ones are reordered.
        #[test]
        fn a_flush_lists_parents_first_each_path_once(
            before in proptest::collection::vec(0u8..81, 0..4),
            edits in proptest::collection::vec(
                (proptest::collection::vec((0u8..81, 0u8..3), 1..5), proptest::option::of(0u8..81)),
                1..6,
            ),
        ) {
            let (input, scene, recorder) = setup();
            input.add_prims(before.iter().map(|code| PrimEntry::new(tree_path(*code), t("before"), None)).collect());
            recorder.take();
            scene.begin_batch();
            for (adds, removal) in &edits {
                input.add_prims(
                    adds.iter()
                        .map(|(code, ty)| {
                            PrimEntry::new(tree_path(*code), t(["mesh", "xform", "camera"][*ty as usize]), None)
                        })
                        .collect(),
                );
                if let Some(code) = removal.map(tree_path).filter(|path| input.contains(path)) {
                    input.remove_prims(vec![code]).unwrap();
                }
            }
            scene.end_batch();
            let added: Vec<AddedEntry> = recorder
                .take()
                .into_iter()
                .filter_map(|notice| match notice {
                    Notice::Added(entries) => Some(entries),
                    _ => None,
                })
                .flatten()
                .collect();
            let mut seen: std::collections::BTreeSet<&Path> = Default::default();
            for entry in &added {
                proptest::prop_assert!(input.contains(&entry.path), "{} is not held", entry.path);
                proptest::prop_assert_eq!(input.prim(&entry.path).ty, entry.ty);
                if let Some(parent) = entry.path.parent().filter(|parent| added.iter().any(|e| &e.path == *parent)) {
                    proptest::prop_assert!(seen.contains(parent), "{} before its parent", entry.path);
                }
                proptest::prop_assert!(seen.insert(&entry.path), "{} twice", entry.path);
            }
        }
    }

    #[test]
    fn the_last_notices_of_a_batch_pass_through_when_nothing_is_queued() {
        let (input, scene, recorder) = setup();
        let adds = || {
            input.add_prims(vec![
                PrimEntry::new(p("/A"), t("xform"), None),
                PrimEntry::new(p("/A/B"), t("mesh"), None),
                PrimEntry::new(p("/C"), t("mesh"), None),
            ])
        };
        scene.begin_batch();
        scene.begin_batch();
        scene.end_batch_with(|| {
            input.add_prims(vec![PrimEntry::new(p("/Z"), t("mesh"), None)]);
        });
        assert!(
            scene.is_batching(),
            "an inner end only closes the inner batch"
        );
        assert!(recorder.take().is_empty(), "queued");
        scene.end_batch_with(adds);
        assert!(!scene.is_batching());
        assert_eq!(
            recorder.take_transcript(),
            "added /Z (mesh)\nadded /A (xform)\nadded /C (mesh)\nadded /A/B (mesh)\n",
            "the inner batch's notice is queued, so the last one is merged with it"
        );
        scene.begin_batch();
        scene.end_batch_with(|| {
            input.add_prims(vec![PrimEntry::new(p("/D"), t("mesh"), None)]);
            input.dirty_prims(vec![dirty("/D", "xform")]).unwrap();
            input.dirty_prims(vec![dirty("/C", "xform")]).unwrap();
        });
        assert_eq!(
            recorder.take_transcript(),
            "added /D (mesh)\n--\ndirtied /D { xform }\n--\ndirtied /C { xform }\n",
            "with nothing queued the last notices are not consolidated: they are the flush"
        );
        scene.begin_batch();
        input.dirty_prims(vec![dirty("/C", "xform")]).unwrap();
        scene.end_batch_with(|| {
            input.add_prims(vec![PrimEntry::new(p("/C"), t("mesh"), None)]);
        });
        assert_eq!(
            recorder.take_transcript(),
            "added /C (mesh)\n",
            "something queued: the last notices are consolidated with it (dirt on a resynced prim dropped)"
        );
    }

    #[test]
    fn outside_a_batch_notices_pass_through() {
        let (input, scene, recorder) = setup();
        input.add_prims(vec![PrimEntry::new(p("/A"), t("mesh"), None)]);
        input.dirty_prims(vec![dirty("/A", "xform")]).unwrap();
        assert_eq!(
            recorder.take_transcript(),
            "added /A (mesh)\n--\ndirtied /A { xform }\n"
        );
        assert!(!scene.is_batching());
        scene.end_batch(); // unmatched: nothing happens
        assert!(recorder.take().is_empty());
    }

    #[test]
    fn a_first_added_batch_is_consolidated_with_what_follows() {
        // The first batch is queued without an index; what comes later still finds its paths.
        let (input, scene, recorder) = setup();
        scene.begin_batch();
        input.add_prims(vec![
            PrimEntry::new(p("/A/B"), t("mesh"), None),
            PrimEntry::new(p("/C"), t("mesh"), None),
        ]);
        input.add_prims(vec![PrimEntry::new(p("/A"), t("xform"), None)]);
        input.dirty_prims(vec![dirty("/A/B", "xform")]).unwrap();
        input.dirty_prims(vec![dirty("/C", "xform")]).unwrap();
        input.remove_prims(vec![p("/C")]).unwrap();
        scene.end_batch();
        assert_eq!(
            recorder.take_transcript(),
            "removed /C
--
added /A (xform)
added /A/B (mesh)
"
        );
        // Only a first batch: sent as it came.
        scene.begin_batch();
        input.add_prims(vec![
            PrimEntry::new(p("/D"), t("mesh"), None),
            PrimEntry::new(p("/D/E"), t("mesh"), None),
        ]);
        scene.end_batch();
        assert_eq!(
            recorder.take_transcript(),
            "added /D (mesh)
added /D/E (mesh)
"
        );
    }

    #[test]
    fn nested_batches_flush_once_consolidated() {
        let (input, scene, recorder) = setup();
        input.add_prims(vec![
            PrimEntry::new(p("/Keep"), t("mesh"), None),
            PrimEntry::new(p("/Old/Child"), t("mesh"), None),
        ]);
        recorder.take();
        scene.begin_batch();
        input.dirty_prims(vec![dirty("/Keep", "xform")]).unwrap();
        scene.begin_batch();
        input
            .dirty_prims(vec![dirty("/Keep", "primvars/points")])
            .unwrap();
        input.add_prims(vec![PrimEntry::new(p("/New/Leaf"), t("mesh"), None)]);
        input
            .dirty_prims(vec![dirty("/New/Leaf", "visibility")])
            .unwrap();
        input.add_prims(vec![PrimEntry::new(p("/Old/Child/Gone"), t("mesh"), None)]);
        input
            .dirty_prims(vec![dirty("/Old/Child", "xform")])
            .unwrap();
        input.remove_prims(vec![p("/Old/Child")]).unwrap();
        input.remove_prims(vec![p("/Old")]).unwrap();
        input.add_prims(vec![PrimEntry::new(p("/New/Leaf"), t("camera"), None)]);
        scene.end_batch();
        assert!(recorder.take().is_empty(), "the inner end does not flush");
        scene.end_batch();
        insta::assert_snapshot!("notice_batching_flush", recorder.take_transcript());
    }

    #[test]
    fn removed_then_re_added_is_removed_then_added() {
        let (input, scene, recorder) = setup();
        input.add_prims(vec![PrimEntry::new(p("/A/B"), t("mesh"), None)]);
        recorder.take();
        scene.begin_batch();
        input.remove_prims(vec![p("/A")]).unwrap();
        input.add_prims(vec![PrimEntry::new(p("/A/B"), t("camera"), None)]);
        input.rename_prim(&p("/A/B"), &p("/A/C")).unwrap();
        scene.end_batch();
        assert_eq!(
            recorder.take_transcript(),
            "removed /A\n--\nadded /A ()\nadded /A/C (camera)\n"
        );
    }
}
