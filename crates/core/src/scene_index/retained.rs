//! A scene index that holds its prims in memory.
//!
//! [`RetainedSceneIndex`] is the native scene source: procedural scenes, tests and the legacy
//! frontend's prim table are built on it. Mutations take `&self` (the index is shared as an
//! `Arc`), apply under a write lock, release it, then send their notices, so observers can query
//! the index from their callbacks.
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

use std::collections::BTreeMap;

use rustc_hash::FxHashMap;
use smallvec::SmallVec;

use super::notice::{self, AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry};
use super::{NoticeSender, Prim, SceneIndex, SceneIndexObserver};
use crate::data_source::{ContainerHandle, Names};
use crate::path::Path;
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
    children: BTreeMap<u64, Token>,
}

struct Table {
    nodes: FxHashMap<Path, Node>,
    next_seq: u64,
}

impl Table {
    fn new() -> Table {
        let mut nodes = FxHashMap::default();
        nodes.insert(
            Path::root(),
            Node {
                ty: Token::empty(),
                data: None,
                seq: 0,
                children: BTreeMap::new(),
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
        children: BTreeMap<u64, Token>,
    ) {
        let seq = self.next_seq;
        self.next_seq += 1;
        if let Some(parent) = path.parent().and_then(|parent| self.nodes.get_mut(&parent)) {
            parent.children.insert(seq, path.name());
        }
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

    /// Creates the missing ancestors of `path`, top-down, recording an Added entry for each.
    fn ensure_ancestors(&mut self, path: &Path, added: &mut Vec<AddedEntry>) {
        let mut missing: SmallVec<[Path; 8]> = SmallVec::new();
        let mut current = path.parent();
        while let Some(ancestor) = current {
            if self.nodes.contains_key(&ancestor) {
                break;
            }
            current = ancestor.parent();
            missing.push(ancestor);
        }
        for ancestor in missing.into_iter().rev() {
            self.insert_new(ancestor.clone(), Token::empty(), None, BTreeMap::new());
            added.push(AddedEntry {
                path: ancestor,
                ty: Token::empty(),
            });
        }
    }

    /// Unlinks `path` from its parent and takes out its whole subtree, pre-order, as
    /// `(path, node)` pairs. `path` must exist and not be the root.
    fn detach_subtree(&mut self, path: &Path) -> Vec<(Path, Node)> {
        let Some(top) = self.nodes.remove(path) else {
            return Vec::new();
        };
        if let Some(parent) = path.parent().and_then(|parent| self.nodes.get_mut(&parent)) {
            parent.children.remove(&top.seq);
        }
        let mut detached = Vec::new();
        let mut stack = vec![(path.clone(), top)];
        while let Some((current, node)) = stack.pop() {
            for &name in node.children.values().rev() {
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
                if let Some(node) = table.nodes.get_mut(&entry.path) {
                    node.ty = entry.ty;
                    node.data = entry.data;
                } else {
                    table.ensure_ancestors(&entry.path, &mut added);
                    table.insert_new(entry.path.clone(), entry.ty, entry.data, BTreeMap::new());
                }
                added.push(AddedEntry {
                    path: entry.path,
                    ty: entry.ty,
                });
            }
        }
        notice::order_added(&mut added);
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
            let mut new_paths: FxHashMap<Path, Path> = FxHashMap::default();
            for (index, (old_path, node)) in detached.into_iter().enumerate() {
                let new_path = if index == 0 {
                    new.clone()
                } else {
                    let parent = old_path
                        .parent()
                        .and_then(|p| new_paths.get(&p).cloned())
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
        self.sender.send_added(self, &added);
        self.sender.send_renamed(
            self,
            &[RenamedEntry {
                old_path: old.clone(),
                new_path: new.clone(),
            }],
        );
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
            Some(node) => node.children.values().copied().collect(),
            None => Names::new(),
        }
    }

    fn add_observer(&self, observer: &Arc<dyn SceneIndexObserver>) {
        self.sender.add(observer);
    }

    fn remove_observer(&self, observer: &Arc<dyn SceneIndexObserver>) {
        self.sender.remove(observer);
    }
}
