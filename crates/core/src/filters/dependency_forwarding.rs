//! The dependency forwarding scene index: declared dependencies turned into notices.
//!
//! A prim declares, in its `__dependencies` container ([`DependenciesSchema`]), that when
//! `dependedOnDataSourceLocator` of prim `dependedOnPrimPath` is dirtied, its own
//! `affectedDataSourceLocator` is dirty too. This filter serves its input unchanged and adds
//! those notices. Decisions, where Hydra's `HdDependencyForwardingSceneIndex` is loose:
//!
//! - **Learned on add.** Dependencies are read when a prim is added (Hydra learns them only
//!   when someone pulls the prim, so an unpulled prim forwards nothing), and re-read whenever the
//!   prim's `__dependencies` is dirtied, directly or through a dependency.
//! - **Structure changes dirty dependents.** Adding (or re-adding) a prim, or removing it, dirties
//!   the affected locators of every prim that depends on it or on a prim below it.
//! - **Cycles terminate** and **one entry per prim per notice**: propagation is a worklist over
//!   (prim, locator set); a prim is revisited only for locators it has not yet received.
//! - **Removal costs O(removed)**: the index keeps its own tree of the paths it knows, so a
//!   removed subtree is found without scanning the table.
//! - A missing `dependedOnPrimPath` means the prim itself; a missing locator is the empty locator
//!   (the whole prim), as in Hydra.
//!
//! Order of what it sends: the input's Added or Removed entries unchanged, then one Dirtied batch
//! for the dependents; for Dirtied input, one batch holding the input entries (merged per prim)
//! and everything they reach. A batch that reaches no dependency and does not touch
//! `__dependencies` is forwarded as it came, without copying.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use smallvec::SmallVec;

use crate::data_source::Names;
use crate::locator::Locator;
use crate::locator_set::LocatorSet;
use crate::path::Path;
use crate::path_table::{PathMap, PathSet};
use crate::scene_index::filter_input::FilterInput;
use crate::scene_index::notice::{AddedEntry, DirtiedEntry, RemovedEntry};
use crate::scene_index::{NoticeSender, Prim, SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::schema::DependenciesSchema;
use crate::sync::{Arc, Mutex, lock};
use crate::tokens::tokens;

/// One declared dependency of a prim.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Dependency {
    on: Path,
    on_locator: Locator,
    affected: Locator,
}

/// `(dependedOnDataSourceLocator, affectedDataSourceLocator)` pairs of one dependent.
type Pairs = SmallVec<[(Locator, Locator); 1]>;

#[derive(Default)]
struct Node {
    children: BTreeSet<crate::token::Token>,
    /// What this prim depends on.
    dependencies: Vec<Dependency>,
    /// Who depends on this prim, and on what of it.
    dependents: BTreeMap<Path, Pairs>,
}

impl Node {
    fn is_empty(&self) -> bool {
        self.children.is_empty() && self.dependencies.is_empty() && self.dependents.is_empty()
    }
}

#[derive(Default)]
struct Table {
    nodes: PathMap<Node>,
    dependency_count: usize,
}

impl Table {
    fn node_mut(&mut self, path: &Path) -> &mut Node {
        if !self.nodes.contains_key(path) {
            self.nodes.insert(path.clone(), Node::default());
            let mut child = path.clone();
            while let Some(parent) = child.parent().cloned() {
                let existed = self.nodes.contains_key(&parent);
                self.nodes
                    .entry(parent.clone())
                    .or_default()
                    .children
                    .insert(child.name());
                if existed {
                    break;
                }
                child = parent;
            }
        }
        self.nodes.get_mut(path).expect("just inserted")
    }

    /// Removes empty nodes from `path` upwards.
    fn prune(&mut self, path: &Path) {
        let mut current = path.clone();
        while !current.is_root() && self.nodes.get(&current).is_some_and(Node::is_empty) {
            self.nodes.remove(&current);
            let Some(parent) = current.parent().cloned() else {
                break;
            };
            if let Some(node) = self.nodes.get_mut(&parent) {
                node.children.remove(&current.name());
            }
            current = parent;
        }
    }

    fn set_dependencies(&mut self, path: &Path, dependencies: Vec<Dependency>) {
        let old = self
            .nodes
            .get_mut(path)
            .map(|node| std::mem::take(&mut node.dependencies))
            .unwrap_or_default();
        self.dependency_count -= old.len();
        for dependency in &old {
            if let Some(target) = self.nodes.get_mut(&dependency.on) {
                target.dependents.remove(path);
            }
        }
        for dependency in &old {
            self.prune(&dependency.on);
        }
        if dependencies.is_empty() {
            self.prune(path);
            return;
        }
        for dependency in &dependencies {
            self.node_mut(&dependency.on)
                .dependents
                .entry(path.clone())
                .or_default()
                .push((dependency.on_locator.clone(), dependency.affected.clone()));
        }
        self.dependency_count += dependencies.len();
        self.node_mut(path).dependencies = dependencies;
    }

    /// Every dependent of `path` or of a known prim below it, with its affected locators.
    fn dependents_of_subtree(&self, path: &Path, out: &mut Vec<(Path, LocatorSet)>) {
        let mut stack = vec![path.clone()];
        while let Some(current) = stack.pop() {
            let Some(node) = self.nodes.get(&current) else {
                continue;
            };
            for (dependent, pairs) in &node.dependents {
                out.push((
                    dependent.clone(),
                    pairs.iter().map(|(_, affected)| affected.clone()).collect(),
                ));
            }
            stack.extend(
                node.children
                    .iter()
                    .map(|&name| current.child_unchecked(name)),
            );
        }
    }

    /// Forgets the known subtree at `path`: its prims' dependencies, and the dependents that lie
    /// inside it. Dependents outside keep their declarations (the prim may come back).
    fn remove_subtree(&mut self, path: &Path) {
        let mut removed: Vec<(Path, Node)> = Vec::new();
        let mut stack = vec![path.clone()];
        while let Some(current) = stack.pop() {
            let Some(node) = self.nodes.remove(&current) else {
                continue;
            };
            stack.extend(
                node.children
                    .iter()
                    .map(|&name| current.child_unchecked(name)),
            );
            removed.push((current, node));
        }
        if let Some(parent) = path.parent().and_then(|parent| self.nodes.get_mut(parent)) {
            parent.children.remove(&path.name());
        }
        let mut touched_targets = Vec::new();
        for (current, node) in &removed {
            self.dependency_count -= node.dependencies.len();
            for dependency in &node.dependencies {
                if let Some(target) = self.nodes.get_mut(&dependency.on) {
                    target.dependents.remove(current);
                    touched_targets.push(dependency.on.clone());
                }
            }
        }
        for (current, node) in removed {
            for (dependent, pairs) in node.dependents {
                if !dependent.has_prefix(path) {
                    self.node_mut(&current).dependents.insert(dependent, pairs);
                }
            }
        }
        for target in touched_targets {
            self.prune(&target);
        }
        if let Some(parent) = path.parent() {
            self.prune(parent);
        }
    }
}

fn read_dependencies(input: &dyn SceneIndex, path: &Path) -> Vec<Dependency> {
    let Some(schema) = input
        .prim(path)
        .data
        .as_ref()
        .and_then(DependenciesSchema::from_prim)
    else {
        return Vec::new();
    };
    schema
        .names()
        .into_iter()
        .filter_map(|name| schema.dependency(name))
        .filter_map(|dependency| {
            let on = dependency.depended_on_prim_path_or(path)?;
            let locator = |source: Option<crate::data_source::TypedSampled<Locator>>| {
                source.and_then(|l| l.value(0.0).ok()).unwrap_or_default()
            };
            Some(Dependency {
                on,
                on_locator: locator(dependency.depended_on_data_source_locator()),
                affected: locator(dependency.affected_data_source_locator()),
            })
        })
        .collect()
}

/// Forwards dirtiness along declared dependencies; see the module docs.
pub struct DependencyForwardingSceneIndex {
    input: FilterInput,
    table: Mutex<Table>,
    sender: NoticeSender,
}

impl DependencyForwardingSceneIndex {
    /// Observes `input` and learns the dependencies of the prims it already holds.
    pub fn new(input: SceneIndexHandle) -> Arc<DependencyForwardingSceneIndex> {
        let scene = Arc::new_cyclic(|me| DependencyForwardingSceneIndex {
            input: FilterInput::new(input.clone(), me.clone()),
            table: Mutex::new(Table::default()),
            sender: NoticeSender::new(),
        });
        {
            let mut table = lock(&scene.table);
            for path in crate::scene_index::PrimView::new(input.as_ref(), Path::root()) {
                let dependencies = read_dependencies(input.as_ref(), &path);
                if !dependencies.is_empty() {
                    table.set_dependencies(&path, dependencies);
                }
            }
        }
        scene
    }

    /// Number of declared dependencies currently known.
    pub fn dependency_count(&self) -> usize {
        lock(&self.table).dependency_count
    }

    /// Runs the worklist from `seeds` and returns one entry per reached prim, seeds first.
    fn propagate(&self, table: &mut Table, seeds: Vec<(Path, LocatorSet)>) -> Vec<DirtiedEntry> {
        let mut out: Vec<DirtiedEntry> = Vec::new();
        let mut at: PathMap<usize> = PathMap::default();
        let mut work: VecDeque<(Path, LocatorSet)> = seeds.into();
        while let Some((path, locators)) = work.pop_front() {
            let index = *at.entry(path.clone()).or_insert_with(|| {
                out.push(DirtiedEntry {
                    path: path.clone(),
                    locators: LocatorSet::new(),
                });
                out.len() - 1
            });
            let fresh: LocatorSet = locators
                .iter()
                .filter(|l| !out[index].locators.contains(l))
                .cloned()
                .collect();
            if fresh.is_empty() {
                continue;
            }
            out[index].locators.insert_set(&fresh);
            if let Some(node) = table.nodes.get(&path) {
                for (dependent, pairs) in &node.dependents {
                    let affected: LocatorSet = pairs
                        .iter()
                        .filter(|(on, _)| fresh.intersects(on))
                        .map(|(_, affected)| affected.clone())
                        .collect();
                    if !affected.is_empty() {
                        work.push_back((dependent.clone(), affected));
                    }
                }
            }
        }
        out.retain(|entry| !entry.locators.is_empty());
        let dependencies_locator = Locator::from_token(tokens().dependencies);
        for entry in &out {
            if entry.locators.intersects(&dependencies_locator) {
                table.set_dependencies(
                    &entry.path,
                    read_dependencies(self.input.scene().as_ref(), &entry.path),
                );
            }
        }
        out
    }
}

impl SceneIndex for DependencyForwardingSceneIndex {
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

impl SceneIndexObserver for DependencyForwardingSceneIndex {
    fn prims_added(&self, input: &dyn SceneIndex, entries: &[AddedEntry]) {
        let dirtied = {
            let mut table = lock(&self.table);
            for entry in entries {
                let dependencies = read_dependencies(input, &entry.path);
                if !dependencies.is_empty() || table.nodes.contains_key(&entry.path) {
                    table.set_dependencies(&entry.path, dependencies);
                }
            }
            let mut seeds = Vec::new();
            for entry in entries {
                table.dependents_of_subtree(&entry.path, &mut seeds);
            }
            if seeds.is_empty() {
                Vec::new()
            } else {
                self.propagate(&mut table, seeds)
            }
        };
        self.sender.send_added(self, entries);
        self.sender.send_dirtied(self, &dirtied);
    }

    fn prims_removed(&self, _input: &dyn SceneIndex, entries: &[RemovedEntry]) {
        let dirtied = {
            let mut table = lock(&self.table);
            let mut seeds = Vec::new();
            for entry in entries {
                table.dependents_of_subtree(&entry.path, &mut seeds);
            }
            // Dependents inside the removed subtrees are gone with them.
            let removed: PathSet = entries.iter().map(|e| e.path.clone()).collect();
            seeds.retain(|(dependent, _)| !dependent.ancestors().any(|a| removed.contains(&a)));
            for entry in entries {
                table.remove_subtree(&entry.path);
            }
            if seeds.is_empty() {
                Vec::new()
            } else {
                self.propagate(&mut table, seeds)
            }
        };
        self.sender.send_removed(self, entries);
        self.sender.send_dirtied(self, &dirtied);
    }

    fn prims_dirtied(&self, _input: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        let dependencies_locator = Locator::from_token(tokens().dependencies);
        let mut table = lock(&self.table);
        let reaches_anything = entries.iter().any(|entry| {
            entry.locators.intersects(&dependencies_locator)
                || table
                    .nodes
                    .get(&entry.path)
                    .is_some_and(|node| !node.dependents.is_empty())
        });
        if !reaches_anything {
            drop(table);
            self.sender.send_dirtied(self, entries);
            return;
        }
        let seeds = entries
            .iter()
            .map(|entry| (entry.path.clone(), entry.locators.clone()))
            .collect();
        let out = self.propagate(&mut table, seeds);
        drop(table);
        self.sender.send_dirtied(self, &out);
    }
}

#[cfg(test)]
mod tests;
