//! A scene index that holds its prims in memory.
//!
//! [`RetainedSceneIndex`] is the native scene source: procedural scenes, tests and the legacy
//! frontend's prim table are built on it. Mutations take `&self` (the index is shared as an
//! `Arc`), apply under a write lock, release it, then send their notices, so observers can query
//! the index from their callbacks. The lock is a std `RwLock`, not a
//! [`ShardedLock`](crate::sync::ShardedLock), though parallel syncs read the table once per
//! prim: the legacy render index inserts prims one at a time, and a sharded writer locks every
//! shard (measured: populate took 1.1 to 1.2 times as long).
//!
//! Behaviour, and where it departs from Hydra's `HdRetainedSceneIndex`:
//!
//! - **Implicit ancestors.** Adding `/A/B/C` creates missing `/A` and `/A/B` with the empty type
//!   and no data. Unlike Hydra, an Added entry (empty type) is sent for each of them, so the
//!   paths an observer learns from notices always match a traversal from `/`. They stay until
//!   removed, as in Hydra.
//! - **Child order** is insertion order (Hydra's is most recent first). Re-adding a prim keeps
//!   its place; a renamed prim goes last among its new siblings.
//! - **Unknown paths are errors, not silent drops.** Removing, dirtying or renaming a path that is
//!   not held fails with [`RetainedSceneIndexError::NotFound`] and changes nothing (Hydra drops
//!   unknown dirty entries silently and forwards unknown removals).
//! - Every batch follows the order rules of [`super::notice`].
//! - Removal of `/` clears the whole scene.
//!
//! All operations are iterative: a 100,000-level hierarchy is added, traversed, renamed and
//! removed without deep recursion. Removal costs O(removed prims).
//!
//! Mutations may come from any thread, but notices of concurrent mutations can interleave in
//! any order: like Hydra, expect one thread to drive the changes of a scene.

use smallvec::SmallVec;

use super::notice::{self, AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry};
use super::observer::deliver_all;
use super::{NoticeSender, Prim, SceneIndex};
use crate::data_source::{ContainerHandle, Names};
use crate::locator_set::LocatorSet;
use crate::path::Path;
use crate::path_table::PathMap;
use crate::sync::{Arc, RwLock, read, write};
use crate::token::Token;

/// A prim to add: path, type and data.
#[derive(Clone)]
pub struct PrimEntry {
    /// Where the prim goes.
    pub path: Path,
    /// Its type.
    pub ty: Token,
    /// Its data.
    pub data: Option<ContainerHandle>,
}

impl PrimEntry {
    /// A prim entry.
    pub fn new(path: Path, ty: Token, data: Option<ContainerHandle>) -> PrimEntry {
        PrimEntry { path, ty, data }
    }
}

/// Added entries a [`RetainedSceneIndex`] made but has not sent yet
/// ([`RetainedSceneIndex::add_prim_held`]); only the index that made them can send them
/// ([`RetainedSceneIndex::send_held`]). Dropping unsent entries loses their notice: the
/// holder sends them before it drops them.
#[derive(Default)]
pub struct HeldAdded {
    added: Vec<AddedEntry>,
    /// A held prim was resynced, so a path may be held twice.
    resynced: bool,
}

impl HeldAdded {
    /// True when nothing is held.
    pub fn is_empty(&self) -> bool {
        self.added.is_empty()
    }
}

/// Why a retained scene index refused an edit. Nothing was changed or sent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RetainedSceneIndexError {
    /// The path is not held.
    #[error("no prim at {path}")]
    NotFound {
        /// The missing path.
        path: Path,
    },
    /// A rename target already exists.
    #[error("cannot rename {old} to {new}: {new} already exists")]
    TargetExists {
        /// The prim to rename.
        old: Path,
        /// The occupied target.
        new: Path,
    },
    /// A rename target lies inside the renamed subtree.
    #[error("cannot rename {old} to {new}, inside its own subtree")]
    IntoOwnSubtree {
        /// The prim to rename.
        old: Path,
        /// The target inside it.
        new: Path,
    },
    /// The root cannot be renamed.
    #[error("the root prim / cannot be renamed")]
    RenameRoot,
}

struct Node {
    ty: Token,
    data: Option<ContainerHandle>,
    /// Position among the siblings: the key in the parent's `children`.
    seq: u64,
    children: Children,
}

/// A node's children by position. Boxed, and absent while there are none: most prims are
/// leaves, and an empty list inline would be 24 of each table slot's bytes, a pointer is 8
/// (16 bytes a prim at 100k prims, the table's slots being a power of two).
#[derive(Default)]
struct Children(Option<Box<ChildList>>);

/// Children in the order they were added: `(seq, name)` sorted by `seq`, since a new child
/// always gets the next one. Adding appends (a search tree spent some 350 instructions a
/// child on a thousand siblings); removing finds the child by binary search and leaves an
/// empty name in its place, and the list is compacted once half of it is such holes, so
/// removing many siblings stays O(log n) each, amortized.
struct ChildList {
    entries: Vec<(u64, Token)>,
    holes: usize,
}

impl Children {
    fn insert(&mut self, seq: u64, name: Token) {
        let list = self.0.get_or_insert_with(|| {
            Box::new(ChildList {
                entries: Vec::new(),
                holes: 0,
            })
        });
        debug_assert!(list.entries.last().is_none_or(|&(last, _)| last < seq));
        list.entries.push((seq, name));
    }

    fn remove(&mut self, seq: u64) {
        let Some(list) = &mut self.0 else {
            return;
        };
        let Ok(at) = list.entries.binary_search_by_key(&seq, |&(seq, _)| seq) else {
            return;
        };
        if list.entries[at].1.is_empty() {
            return;
        }
        list.entries[at].1 = Token::empty();
        list.holes += 1;
        if list.holes == list.entries.len() {
            self.0 = None;
        } else if list.holes * 2 > list.entries.len() {
            list.entries.retain(|(_, name)| !name.is_empty());
            list.holes = 0;
        }
    }

    fn is_empty(&self) -> bool {
        self.0.is_none()
    }

    fn names(&self) -> impl DoubleEndedIterator<Item = Token> + '_ {
        self.0.iter().flat_map(|list| {
            list.entries
                .iter()
                .map(|&(_, name)| name)
                .filter(|name| !name.is_empty())
        })
    }
}

struct Table {
    nodes: PathMap<Node>,
    next_seq: u64,
}

impl Table {
    fn new() -> Table {
        let mut nodes = PathMap::default();
        nodes.insert(
            Path::root(),
            Node {
                ty: Token::empty(),
                data: None,
                seq: 0,
                children: Children::default(),
            },
        );
        Table { nodes, next_seq: 1 }
    }

    /// Links a new node for `path` under its (existing) parent, last among its siblings.
    fn insert_new(
        &mut self,
        path: Path,
        ty: Token,
        data: Option<ContainerHandle>,
        children: Children,
    ) {
        let seq = self.link(&path).unwrap_or_else(|| self.next_position());
        self.nodes.insert(
            path,
            Node {
                ty,
                data,
                seq,
                children,
            },
        );
    }

    /// The next position among siblings (positions only grow, so a new child is last).
    fn next_position(&mut self) -> u64 {
        let seq = self.next_seq;
        self.next_seq += 1;
        seq
    }

    /// Records `path` last among its parent's children and gives its position; `None`,
    /// changing nothing, if the parent is not held.
    fn link(&mut self, path: &Path) -> Option<u64> {
        let parent = self.nodes.get_mut(path.parent()?)?;
        let seq = self.next_seq;
        self.next_seq += 1;
        parent.children.insert(seq, path.name());
        Some(seq)
    }

    /// Adds `entry` (with its missing ancestors) or replaces its type and data, recording the
    /// Added entries; true if the prim was held already (a resync).
    fn put(&mut self, entry: PrimEntry, added: &mut impl Extend<AddedEntry>) -> bool {
        let existed = if let Some(node) = self.nodes.get_mut(&entry.path) {
            node.ty = entry.ty;
            node.data = entry.data;
            true
        } else {
            // A prim under a held parent (most of a batch) looks the parent up once.
            let seq = match self.link(&entry.path) {
                Some(seq) => seq,
                None => {
                    self.ensure_ancestors(&entry.path, added);
                    self.link(&entry.path)
                        .unwrap_or_else(|| self.next_position())
                }
            };
            self.nodes.insert(
                entry.path.clone(),
                Node {
                    ty: entry.ty,
                    data: entry.data,
                    seq,
                    children: Children::default(),
                },
            );
            false
        };
        added.extend([AddedEntry {
            path: entry.path,
            ty: entry.ty,
        }]);
        existed
    }

    /// Creates the missing ancestors of `path`, top-down, recording an Added entry for each.
    fn ensure_ancestors(&mut self, path: &Path, added: &mut impl Extend<AddedEntry>) {
        let mut missing: SmallVec<[Path; 8]> = SmallVec::new();
        let mut current = path.parent().cloned();
        while let Some(ancestor) = current {
            if self.nodes.contains_key(&ancestor) {
                break;
            }
            current = ancestor.parent().cloned();
            missing.push(ancestor);
        }
        for ancestor in missing.into_iter().rev() {
            self.insert_new(ancestor.clone(), Token::empty(), None, Children::default());
            added.extend([AddedEntry {
                path: ancestor,
                ty: Token::empty(),
            }]);
        }
    }

    /// Unlinks `path` from its parent and takes out its whole subtree, pre-order, as
    /// `(path, node)` pairs. `path` must exist and not be the root.
    fn detach_subtree(&mut self, path: &Path) -> Vec<(Path, Node)> {
        let Some(top) = self.nodes.remove(path) else {
            return Vec::new();
        };
        if let Some(parent) = path.parent().and_then(|parent| self.nodes.get_mut(parent)) {
            parent.children.remove(top.seq);
        }
        let mut detached = Vec::new();
        let mut stack = vec![(path.clone(), top)];
        while let Some((current, node)) = stack.pop() {
            for name in node.children.names().rev() {
                let child = current.child_unchecked(name);
                if let Some(child_node) = self.nodes.remove(&child) {
                    stack.push((child, child_node));
                }
            }
            detached.push((current, node));
        }
        detached
    }
}

/// A scene index of prims held in memory; see the module docs.
pub struct RetainedSceneIndex {
    table: RwLock<Table>,
    sender: NoticeSender,
}

impl RetainedSceneIndex {
    /// An empty scene (just `/`).
    pub fn new() -> Arc<RetainedSceneIndex> {
        Arc::new(RetainedSceneIndex {
            table: RwLock::new(Table::new()),
            sender: NoticeSender::new(),
        })
    }

    /// Number of paths held, implicit ancestors included, `/` excluded.
    pub fn len(&self) -> usize {
        read(&self.table).nodes.len() - 1
    }

    /// True when only `/` is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True if `path` is held (explicitly or as an implicit ancestor).
    pub fn contains(&self, path: &Path) -> bool {
        read(&self.table).nodes.contains_key(path)
    }

    /// Adds prims, or replaces the type and data of prims already held (a resync); missing
    /// ancestors are created. Sends one Added batch.
    pub fn add_prims(&self, entries: Vec<PrimEntry>) {
        let mut added = Vec::with_capacity(entries.len());
        {
            let mut table = write(&self.table);
            for entry in entries {
                table.put(entry, &mut added);
            }
        }
        notice::order_added(&mut added);
        self.sender.send_added(self, &added);
    }

    /// Adds one prim (or resyncs it), as [`add_prims`](Self::add_prims) with one entry but
    /// without the batch's allocations: inserting prims one by one is the legacy render
    /// index's way.
    pub fn add_prim(&self, entry: PrimEntry) {
        // The missing ancestors top-down, then the prim: parents first, each path once.
        let mut added: SmallVec<[AddedEntry; 4]> = SmallVec::new();
        write(&self.table).put(entry, &mut added);
        self.sender.send_added(self, &added);
    }

    /// Adds one prim as [`add_prim`](Self::add_prim) does, but keeps its Added entries in
    /// `held` instead of sending them: for a caller that adds many prims one by one and
    /// announces them together, in one notice, with [`send_held`](Self::send_held) (the
    /// legacy scene index during a render index batch). Queries see the prim at once.
    pub fn add_prim_held(&self, entry: PrimEntry, held: &mut HeldAdded) {
        // Only a resync can repeat a path already held: new prims and the ancestors made for
        // them are new paths.
        held.resynced |= write(&self.table).put(entry, &mut held.added);
    }

    /// Sends the entries `held` gathered as one Added batch (repeats dropped, parents first)
    /// and empties it. The holder must call it before the index sends anything else, so that
    /// observers see the changes in the order they were made.
    pub fn send_held(&self, held: &mut HeldAdded) {
        let HeldAdded {
            mut added,
            resynced,
        } = std::mem::take(held);
        // Without a resync the entries are parents first as `put` made them: each new prim
        // comes after its parent, held earlier in the batch or before it. A resync can hold a
        // prim after children added under it earlier in the batch, and repeat its path.
        if resynced {
            notice::order_added(&mut added);
        }
        self.sender.send_added(self, &added);
    }

    /// Removes the subtrees at `paths`. Fails, changing nothing, if a path is not held.
    /// Sends one Removed batch (nested entries pruned).
    pub fn remove_prims(&self, paths: Vec<Path>) -> Result<(), RetainedSceneIndexError> {
        let mut removed: Vec<RemovedEntry> = paths
            .into_iter()
            .map(|path| RemovedEntry { path })
            .collect();
        {
            let mut table = write(&self.table);
            if let Some(missing) = removed.iter().find(|e| !table.nodes.contains_key(&e.path)) {
                return Err(RetainedSceneIndexError::NotFound {
                    path: missing.path.clone(),
                });
            }
            notice::prune_removed(&mut removed);
            for entry in &removed {
                if entry.path.is_root() {
                    *table = Table::new();
                } else {
                    table.detach_subtree(&entry.path);
                }
            }
        }
        self.sender.send_removed(self, &removed);
        Ok(())
    }

    /// Announces changed data. Fails, sending nothing, if a path is not held. Entries for one
    /// path are merged; entries with no locators are dropped (nothing changed).
    pub fn dirty_prims(
        &self,
        mut entries: Vec<DirtiedEntry>,
    ) -> Result<(), RetainedSceneIndexError> {
        {
            let table = read(&self.table);
            if let Some(missing) = entries.iter().find(|e| !table.nodes.contains_key(&e.path)) {
                return Err(RetainedSceneIndexError::NotFound {
                    path: missing.path.clone(),
                });
            }
        }
        entries.retain(|entry| !entry.locators.is_empty());
        notice::merge_dirtied(&mut entries);
        self.sender.send_dirtied(self, &entries);
        Ok(())
    }

    /// Replaces the data of the prim at `path` (its type stays) and announces only `locators`
    /// as changed: the caller states what the new data changes, so a consumer re-reads exactly
    /// that instead of resyncing the prim. Fails, changing and sending nothing, if the path is
    /// not held.
    pub fn set_prim_data(
        &self,
        path: &Path,
        data: Option<ContainerHandle>,
        locators: LocatorSet,
    ) -> Result<(), RetainedSceneIndexError> {
        {
            let mut table = write(&self.table);
            let Some(node) = table.nodes.get_mut(path) else {
                return Err(RetainedSceneIndexError::NotFound { path: path.clone() });
            };
            node.data = data;
        }
        if !locators.is_empty() {
            self.sender.send_dirtied(
                self,
                &[DirtiedEntry {
                    path: path.clone(),
                    locators,
                }],
            );
        }
        Ok(())
    }

    /// Moves the prim at `old` and its subtree to `new` (creating missing ancestors of `new`).
    /// Sends Added for those ancestors, then one Renamed entry.
    pub fn rename_prim(&self, old: &Path, new: &Path) -> Result<(), RetainedSceneIndexError> {
        if old == new {
            return Ok(());
        }
        if old.is_root() {
            return Err(RetainedSceneIndexError::RenameRoot);
        }
        if new.has_prefix(old) {
            return Err(RetainedSceneIndexError::IntoOwnSubtree {
                old: old.clone(),
                new: new.clone(),
            });
        }
        let mut added = Vec::new();
        {
            let mut table = write(&self.table);
            if !table.nodes.contains_key(old) {
                return Err(RetainedSceneIndexError::NotFound { path: old.clone() });
            }
            if table.nodes.contains_key(new) {
                return Err(RetainedSceneIndexError::TargetExists {
                    old: old.clone(),
                    new: new.clone(),
                });
            }
            let detached = table.detach_subtree(old);
            table.ensure_ancestors(new, &mut added);
            // Pre-order: each node's parent has already been given its new path.
            let mut new_paths: PathMap<Path> = PathMap::default();
            for (index, (old_path, node)) in detached.into_iter().enumerate() {
                let new_path = if index == 0 {
                    new.clone()
                } else {
                    let parent = old_path
                        .parent()
                        .and_then(|p| new_paths.get(p).cloned())
                        .unwrap_or_else(|| new.clone());
                    parent.child_unchecked(old_path.name())
                };
                if !node.children.is_empty() {
                    new_paths.insert(old_path, new_path.clone());
                }
                if index == 0 {
                    table.insert_new(new_path, node.ty, node.data, node.children);
                } else {
                    table.nodes.insert(new_path, node);
                }
            }
        }
        notice::order_added(&mut added);
        deliver_all(|| {
            self.sender.send_added(self, &added);
            self.sender.send_renamed(
                self,
                &[RenamedEntry {
                    old_path: old.clone(),
                    new_path: new.clone(),
                }],
            );
        });
        Ok(())
    }
}

impl SceneIndex for RetainedSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        match read(&self.table).nodes.get(path) {
            Some(node) => Prim {
                ty: node.ty,
                data: node.data.clone(),
            },
            None => Prim::empty(),
        }
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        match read(&self.table).nodes.get(path) {
            Some(node) => node.children.names().collect(),
            None => Names::new(),
        }
    }

    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::retained::{RetainedContainer, RetainedSampled};
    use crate::locator::Locator;
    use crate::locator_set::LocatorSet;
    use crate::scene_index::PrimView;
    use crate::scene_index::SceneIndexObserver;
    use crate::scene_index::recording::{Notice, RecordingObserver};
    use crate::scene_index::{AddedEntry, DirtiedEntry, RemovedEntry};
    use crate::sync::Mutex;
    use crate::testing::{child_names, p, tree_path};

    fn entry(path: &str, ty: &str) -> PrimEntry {
        let data = RetainedContainer::handle([(
            Token::new("value"),
            RetainedSampled::data_source(path.len() as i32),
        )]);
        PrimEntry::new(p(path), Token::new(ty), Some(data))
    }

    #[test]
    fn sibling_order_survives_removing_most_of_them_and_adding_again() {
        let scene = RetainedSceneIndex::new();
        scene.add_prims(
            (0..50)
                .map(|i| entry(&format!("/P/C{i}"), "mesh"))
                .collect(),
        );
        let mut kept: Vec<String> = Vec::new();
        // One at a time, so that the child list fills with holes and compacts on the way.
        for i in 0..50 {
            if i % 7 == 0 {
                kept.push(format!("C{i}"));
            } else {
                scene.remove_prims(vec![p(&format!("/P/C{i}"))]).unwrap();
            }
        }
        assert_eq!(child_names(scene.as_ref(), "/P"), kept);
        // A removed name added again goes last; a kept one resynced keeps its place.
        scene.add_prims(vec![entry("/P/C3", "mesh"), entry("/P/C14", "points")]);
        kept.push("C3".to_owned());
        assert_eq!(child_names(scene.as_ref(), "/P"), kept);
        for name in &kept {
            scene.remove_prims(vec![p(&format!("/P/{name}"))]).unwrap();
        }
        assert!(child_names(scene.as_ref(), "/P").is_empty());
        scene.add_prim(entry("/P/Again", "mesh"));
        assert_eq!(child_names(scene.as_ref(), "/P"), ["Again"]);
    }

    #[test]
    fn held_added_entries_are_sent_once_in_order() {
        let scene = RetainedSceneIndex::new();
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        scene.notice_sender().add(&observer);
        let mut held = HeldAdded::default();
        scene.add_prim_held(entry("/A/B", "mesh"), &mut held);
        scene.add_prim_held(entry("/A/C", "mesh"), &mut held);
        scene.add_prim_held(entry("/A", "xform"), &mut held);
        assert!(scene.contains(&p("/A/C")), "in the scene at once");
        assert!(recorder.take().is_empty(), "nothing sent while held");
        scene.send_held(&mut held);
        assert!(held.is_empty());
        let added = |path: &str, ty: &str| AddedEntry {
            path: p(path),
            ty: Token::new(ty),
        };
        assert_eq!(
            recorder.take(),
            [Notice::Added(vec![
                added("/A", "xform"),
                added("/A/B", "mesh"),
                added("/A/C", "mesh"),
            ])],
            "one batch: each path once with its last type, parents first"
        );
        scene.send_held(&mut held);
        assert!(recorder.take().is_empty(), "nothing held, nothing sent");
    }

    proptest::proptest! {
        /// However prims are added while held (new ones, new ones under prims made before
        /// the batch, resyncs of either), the one batch sent obeys rule 1 and holds each
        /// path once, with its last type: the batch a fresh add of the same prims would send,
        /// up to the order of unrelated prims.
        #[test]
        fn a_held_batch_lists_parents_first_and_each_path_once(
            before in proptest::collection::vec(0u8..81, 0..4),
            adds in proptest::collection::vec((0u8..81, 0u8..3), 1..12),
        ) {
            let scene = RetainedSceneIndex::new();
            for code in &before {
                scene.add_prim(entry(&tree_path(*code).to_string(), "before"));
            }
            let recorder = RecordingObserver::new();
            let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
            scene.notice_sender().add(&observer);
            let mut held = HeldAdded::default();
            let mut expected: std::collections::BTreeMap<Path, Token> = Default::default();
            for (code, ty) in &adds {
                let path = tree_path(*code);
                let ty = Token::new(["mesh", "xform", "camera"][*ty as usize]);
                let mut ancestor = path.parent().cloned();
                while let Some(a) = ancestor.filter(|a| !a.is_root()) {
                    if !scene.contains(&a) {
                        expected.insert(a.clone(), Token::empty());
                    }
                    ancestor = a.parent().cloned();
                }
                expected.insert(path.clone(), ty);
                scene.add_prim_held(PrimEntry::new(path, ty, None), &mut held);
            }
            scene.send_held(&mut held);
            let notices = recorder.take();
            proptest::prop_assert_eq!(notices.len(), 1);
            let Notice::Added(sent) = &notices[0] else {
                panic!("an Added batch, got {:?}", notices[0]);
            };
            let mut seen: std::collections::BTreeSet<&Path> = Default::default();
            for entry in sent {
                if let Some(parent) = entry.path.parent().filter(|parent| expected.contains_key(*parent)) {
                    proptest::prop_assert!(seen.contains(parent), "{} before its parent", entry.path);
                }
                proptest::prop_assert!(seen.insert(&entry.path), "{} twice", entry.path);
            }
            let got: std::collections::BTreeMap<Path, Token> =
                sent.iter().map(|e| (e.path.clone(), e.ty)).collect();
            proptest::prop_assert_eq!(got, expected);
        }
    }

    fn dirty(path: &str, locators: &[&str]) -> DirtiedEntry {
        DirtiedEntry {
            path: p(path),
            locators: locators
                .iter()
                .map(|l| Locator::parse(l).unwrap())
                .collect(),
        }
    }

    fn observed() -> (Arc<RetainedSceneIndex>, Arc<RecordingObserver>) {
        let scene = RetainedSceneIndex::new();
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        scene.add_observer(&observer);
        (scene, recorder)
    }

    fn traversal(scene: &RetainedSceneIndex) -> Vec<String> {
        PrimView::new(scene, Path::root())
            .map(|path| path.to_string())
            .collect()
    }

    #[test]
    fn scripted_edits_give_the_expected_transcript() {
        let (scene, recorder) = observed();
        scene.add_prims(vec![
            entry("/World/Geom/Cube", "mesh"),
            entry("/World", "xform"),
            entry("/World/Cam", "camera"),
        ]);
        scene.add_prims(vec![entry("/World/Geom/Cube", "basisCurves")]);
        scene
            .dirty_prims(vec![
                dirty("/World/Cam", &["camera"]),
                dirty("/World/Geom/Cube", &["xform"]),
                dirty("/World/Cam", &["xform/matrix"]),
            ])
            .unwrap();
        scene
            .rename_prim(&p("/World/Geom"), &p("/Other/Geometry"))
            .unwrap();
        scene
            .remove_prims(vec![
                p("/World/Cam"),
                p("/World"),
                p("/Other/Geometry/Cube"),
            ])
            .unwrap();
        insta::assert_snapshot!("retained_scripted_edits", recorder.take_transcript());
        assert_eq!(traversal(&scene), ["/", "/Other", "/Other/Geometry"]);
    }

    #[test]
    fn adding_prims_one_by_one_sends_and_holds_what_one_batch_of_each_would() {
        let edits = [
            entry("/World/Geom/Cube", "mesh"),
            entry("/World", "xform"),
            entry("/World/Geom/Cube", "basisCurves"),
            entry("/World/Cam", "camera"),
        ];
        let (one_by_one, heard_singly) = observed();
        let (batches, heard_in_batches) = observed();
        for edit in edits {
            one_by_one.add_prim(edit.clone());
            batches.add_prims(vec![edit]);
        }
        let transcript = heard_singly.take_transcript();
        assert_eq!(transcript, heard_in_batches.take_transcript());
        assert!(
            transcript.starts_with(
                "added /World ()\nadded /World/Geom ()\nadded /World/Geom/Cube (mesh)\n"
            ),
            "{transcript}"
        );
        assert_eq!(traversal(&one_by_one), traversal(&batches));
        assert_eq!(
            one_by_one.prim(&p("/World/Geom/Cube")).ty,
            Token::new("basisCurves")
        );
    }

    #[test]
    fn implicit_ancestors_appear_typeless_and_child_order_is_insertion_order() {
        let (scene, _recorder) = observed();
        scene.add_prims(vec![
            entry("/A/Z", "mesh"),
            entry("/A/B", "mesh"),
            entry("/A/M", "mesh"),
        ]);
        assert_eq!(child_names(scene.as_ref(), "/A"), ["Z", "B", "M"]);
        let ancestor = scene.prim(&p("/A"));
        assert!(ancestor.ty.is_empty() && ancestor.data.is_none());
        // Re-adding keeps the place; a new sibling goes last.
        scene.add_prims(vec![entry("/A/Z", "camera"), entry("/A/C", "mesh")]);
        assert_eq!(child_names(scene.as_ref(), "/A"), ["Z", "B", "M", "C"]);
        assert_eq!(scene.prim(&p("/A/Z")).ty, Token::new("camera"));
        assert!(child_names(scene.as_ref(), "/Nope").is_empty());
        assert!(!scene.prim(&p("/Nope")).is_defined());
        assert_eq!(scene.len(), 5);
    }

    #[test]
    fn notices_and_traversal_agree() {
        // The set of paths built from Added/Removed equals a traversal from the root.
        let (scene, recorder) = observed();
        scene.add_prims(vec![
            entry("/a/b/c", "mesh"),
            entry("/x", "mesh"),
            entry("/a/q", "mesh"),
        ]);
        scene.remove_prims(vec![p("/a/b")]).unwrap();
        scene.rename_prim(&p("/a"), &p("/r/s")).unwrap();
        let mut known: Vec<Path> = vec![Path::root()];
        for notice in recorder.take() {
            match notice {
                Notice::Added(entries) => {
                    for e in entries {
                        if !known.contains(&e.path) {
                            known.push(e.path);
                        }
                    }
                }
                Notice::Removed(entries) => {
                    for e in entries {
                        known.retain(|k| !k.has_prefix(&e.path));
                    }
                }
                Notice::Renamed(entries) => {
                    for e in entries {
                        for k in &mut known {
                            *k = k.replace_prefix(&e.old_path, &e.new_path);
                        }
                    }
                }
                Notice::Dirtied(_) => {}
            }
        }
        let mut from_notices: Vec<String> = known.iter().map(|k| k.to_string()).collect();
        let mut walked = traversal(&scene);
        from_notices.sort();
        walked.sort();
        assert_eq!(from_notices, walked);
    }

    #[test]
    fn unknown_paths_are_errors_and_change_nothing() {
        let (scene, recorder) = observed();
        scene.add_prims(vec![entry("/A", "mesh")]);
        recorder.take();
        assert_eq!(
            scene.remove_prims(vec![p("/A"), p("/B")]),
            Err(RetainedSceneIndexError::NotFound { path: p("/B") })
        );
        assert!(scene.contains(&p("/A")));
        assert_eq!(
            scene.dirty_prims(vec![dirty("/B", &["xform"])]),
            Err(RetainedSceneIndexError::NotFound { path: p("/B") })
        );
        assert_eq!(
            scene.rename_prim(&p("/B"), &p("/C")),
            Err(RetainedSceneIndexError::NotFound { path: p("/B") })
        );
        assert!(recorder.take().is_empty(), "a refused edit sends nothing");
        let message = scene
            .remove_prims(vec![p("/Missing/Prim")])
            .unwrap_err()
            .to_string();
        assert_eq!(message, "no prim at /Missing/Prim");
    }

    #[test]
    fn rename_errors() {
        let (scene, _recorder) = observed();
        scene.add_prims(vec![entry("/A/B", "mesh"), entry("/C", "mesh")]);
        assert_eq!(
            scene.rename_prim(&Path::root(), &p("/X")),
            Err(RetainedSceneIndexError::RenameRoot)
        );
        assert!(matches!(
            scene.rename_prim(&p("/A"), &p("/A/B/Q")),
            Err(RetainedSceneIndexError::IntoOwnSubtree { .. })
        ));
        assert!(matches!(
            scene.rename_prim(&p("/A"), &p("/C")),
            Err(RetainedSceneIndexError::TargetExists { .. })
        ));
        assert_eq!(scene.rename_prim(&p("/A"), &p("/A")), Ok(()));
    }

    #[test]
    fn rename_moves_data_and_order() {
        let (scene, _recorder) = observed();
        scene.add_prims(vec![
            entry("/A/B/C", "mesh"),
            entry("/A/B/D", "camera"),
            entry("/E", "xform"),
        ]);
        let data_before = scene.prim(&p("/A/B/D")).data.unwrap();
        scene.rename_prim(&p("/A/B"), &p("/E/B2")).unwrap();
        assert_eq!(
            traversal(&scene),
            ["/", "/A", "/E", "/E/B2", "/E/B2/C", "/E/B2/D"]
        );
        let data_after = scene.prim(&p("/E/B2/D")).data.unwrap();
        assert!(Arc::ptr_eq(&data_before, &data_after));
        assert_eq!(scene.prim(&p("/E/B2/D")).ty, Token::new("camera"));
        assert!(!scene.contains(&p("/A/B")));
    }

    #[test]
    fn removing_the_root_clears_the_scene() {
        let (scene, recorder) = observed();
        scene.add_prims(vec![entry("/A/B", "mesh"), entry("/C", "mesh")]);
        recorder.take();
        scene.remove_prims(vec![p("/A"), Path::root()]).unwrap();
        assert!(scene.is_empty());
        assert_eq!(
            recorder.take(),
            vec![Notice::Removed(vec![RemovedEntry { path: Path::root() }])]
        );
        assert_eq!(traversal(&scene), ["/"]);
    }

    #[test]
    fn empty_locator_sets_are_dropped_and_empty_batches_not_sent() {
        let (scene, recorder) = observed();
        scene.add_prims(vec![entry("/A", "mesh")]);
        recorder.take();
        scene
            .dirty_prims(vec![DirtiedEntry {
                path: p("/A"),
                locators: LocatorSet::new(),
            }])
            .unwrap();
        scene.add_prims(vec![]);
        scene.remove_prims(vec![]).unwrap();
        assert!(recorder.take().is_empty());
    }

    struct Unsubscriber {
        me: Mutex<Option<Arc<dyn SceneIndexObserver>>>,
        late: Arc<dyn SceneIndexObserver>,
        calls: Mutex<usize>,
    }

    impl SceneIndexObserver for Unsubscriber {
        fn prims_added(&self, sender: &dyn SceneIndex, _entries: &[AddedEntry]) {
            *crate::sync::lock(&self.calls) += 1;
            // Remove ourselves and add another observer in the middle of a notice.
            if let Some(me) = crate::sync::lock(&self.me).take() {
                sender.remove_observer(&me);
                sender.add_observer(&self.late);
            }
        }
        fn prims_removed(&self, _: &dyn SceneIndex, _: &[RemovedEntry]) {}
        fn prims_dirtied(&self, _: &dyn SceneIndex, _: &[DirtiedEntry]) {}
    }

    #[test]
    fn observers_may_unsubscribe_and_subscribe_during_a_notice() {
        let scene = RetainedSceneIndex::new();
        let late = RecordingObserver::new();
        let late_dyn: Arc<dyn SceneIndexObserver> = late.clone();
        let unsubscriber = Arc::new(Unsubscriber {
            me: Mutex::new(None),
            late: late_dyn,
            calls: Mutex::new(0),
        });
        let as_observer: Arc<dyn SceneIndexObserver> = unsubscriber.clone();
        *crate::sync::lock(&unsubscriber.me) = Some(as_observer.clone());
        scene.add_observer(&as_observer);
        scene.add_observer(&as_observer); // a duplicate registration is ignored
        scene.add_prims(vec![entry("/A", "mesh")]);
        assert!(
            late.take().is_empty(),
            "an observer added during a notice does not get it"
        );
        scene.add_prims(vec![entry("/B", "mesh")]);
        assert_eq!(
            *crate::sync::lock(&unsubscriber.calls),
            1,
            "removed observers get nothing more"
        );
        assert_eq!(late.take().len(), 1);
    }

    #[test]
    fn observers_are_held_weakly() {
        let scene = RetainedSceneIndex::new();
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
        scene.add_observer(&observer);
        assert!(scene.sender.is_observed());
        drop(observer);
        drop(recorder);
        assert!(!scene.sender.is_observed());
        scene.add_prims(vec![entry("/A", "mesh")]);
    }

    #[test]
    fn observers_can_query_the_new_state_from_callbacks() {
        struct Checker(Mutex<Vec<String>>);
        impl SceneIndexObserver for Checker {
            fn prims_added(&self, sender: &dyn SceneIndex, entries: &[AddedEntry]) {
                for e in entries {
                    let ty = sender.prim(&e.path).ty;
                    crate::sync::lock(&self.0).push(format!("{} {}", e.path, ty));
                }
            }
            fn prims_removed(&self, sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
                for e in entries {
                    assert!(!sender.prim(&e.path).is_defined());
                }
            }
            fn prims_dirtied(&self, _: &dyn SceneIndex, _: &[DirtiedEntry]) {}
        }
        let scene = RetainedSceneIndex::new();
        let checker = Arc::new(Checker(Mutex::new(Vec::new())));
        let observer: Arc<dyn SceneIndexObserver> = checker.clone();
        scene.add_observer(&observer);
        scene.add_prims(vec![entry("/A", "mesh")]);
        scene.remove_prims(vec![p("/A")]).unwrap();
        assert_eq!(*crate::sync::lock(&checker.0), ["/A mesh"]);
    }

    #[test]
    fn default_rename_handling_converts_to_removed_then_added() {
        struct Converting(Arc<RecordingObserver>);
        impl SceneIndexObserver for Converting {
            fn prims_added(&self, s: &dyn SceneIndex, e: &[AddedEntry]) {
                self.0.prims_added(s, e)
            }
            fn prims_removed(&self, s: &dyn SceneIndex, e: &[RemovedEntry]) {
                self.0.prims_removed(s, e)
            }
            fn prims_dirtied(&self, s: &dyn SceneIndex, e: &[DirtiedEntry]) {
                self.0.prims_dirtied(s, e)
            }
        }
        let scene = RetainedSceneIndex::new();
        scene.add_prims(vec![entry("/A/B", "mesh"), entry("/A/C", "camera")]);
        let recorder = RecordingObserver::new();
        let observer: Arc<dyn SceneIndexObserver> = Arc::new(Converting(recorder.clone()));
        scene.add_observer(&observer);
        scene.rename_prim(&p("/A"), &p("/Z")).unwrap();
        assert_eq!(
            recorder.take_transcript(),
            "removed /A\n--\nadded /Z ()\nadded /Z/B (mesh)\nadded /Z/C (camera)\n"
        );
    }

    #[test]
    fn concurrent_readers_see_a_consistent_scene() {
        let scene = RetainedSceneIndex::new();
        scene.add_prims(
            (0..200)
                .map(|i| entry(&format!("/Root/P{i}"), "mesh"))
                .collect(),
        );
        std::thread::scope(|threads| {
            for _ in 0..4 {
                let scene = scene.clone();
                threads.spawn(move || {
                    for _ in 0..20 {
                        let count = PrimView::new(scene.as_ref(), Path::root()).count();
                        assert!(count >= 2);
                    }
                });
            }
            for i in 200..400 {
                scene.add_prims(vec![entry(&format!("/Root/P{i}"), "mesh")]);
            }
        });
        assert_eq!(child_names(scene.as_ref(), "/Root").len(), 400);
    }

    #[test]
    fn a_retained_scene_100000_levels_deep_is_built_traversed_renamed_and_dropped() {
        let scene = RetainedSceneIndex::new();
        let name = Token::new("n");
        let mut path = Path::root();
        for _ in 0..100_000 {
            path = path.append_child(name).unwrap();
        }
        // One add creates 99,999 implicit ancestors.
        scene.add_prims(vec![PrimEntry::new(path.clone(), Token::new("mesh"), None)]);
        assert_eq!(scene.len(), 100_000);
        let mut deepest = 0;
        for visited in PrimView::new(scene.as_ref(), Path::root()) {
            deepest = deepest.max(visited.element_count());
        }
        assert_eq!(deepest, 100_000);
        scene.rename_prim(&p("/n"), &p("/m")).unwrap();
        assert_eq!(
            scene.prim(&path.replace_prefix(&p("/n"), &p("/m"))).ty,
            Token::new("mesh")
        );
        scene.remove_prims(vec![p("/m/n/n")]).unwrap();
        assert_eq!(scene.len(), 2);
        scene.add_prims(vec![PrimEntry::new(
            path.replace_prefix(&p("/n"), &p("/k")),
            Token::new("mesh"),
            None,
        )]);
        drop(path);
        drop(scene);
    }
}
