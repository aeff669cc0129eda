//! The flattening's cache: one entry per read prim and its ancestors, in a tree that a dirtied
//! prim's cached subtree is walked through without a hash lookup per descendant.
//!
//! A map from path to a node's index answers reads; the nodes live in one chunked vector,
//! each holding its path, its entry and its first child and next sibling (indices, a parent's
//! children linked newest first). An invalidation that walks a subtree of 400k prims visits
//! nodes made together next to each other, where a walk through the map took a cache miss a
//! prim (the bucket's key compare was two thirds of the walk); see ARCHITECTURE.md.

use std::collections::hash_map::Entry as Slot;

use smallvec::SmallVec;

use super::{Chunked, Entry, Name, Worlds};
use crate::locator::Locator;
use crate::locator_set::LocatorSet;
use crate::path::Path;
use crate::path_table::PathMap;
use crate::scene_index::notice::DirtiedEntry;

/// No node: the end of a sibling list, or a leaf's first child.
const NONE: u32 = u32::MAX;

/// Nodes per chunk (40 KiB).
const NODE_CHUNK: usize = 1024;

struct Node {
    path: Path,
    entry: Entry,
    first_child: u32,
    next_sibling: u32,
}

/// The cached entries and the world matrices they point into; see the module docs.
#[derive(Default)]
pub(super) struct Cache {
    index: PathMap<u32>,
    /// `None` is a vacant node, listed in `vacant` for reuse.
    nodes: Chunked<Option<Node>, NODE_CHUNK>,
    vacant: Vec<u32>,
    pub(super) worlds: Worlds,
}

impl Cache {
    /// The entry of `path`, if cached or registered as a cached path's ancestor.
    pub(super) fn get(&self, path: &Path) -> Option<&Entry> {
        self.entry_at(self.find(path)?)
    }

    /// The node of `path`, if registered.
    pub(super) fn find(&self, path: &Path) -> Option<u32> {
        self.index.get(path).copied()
    }

    /// The entry of node `at`.
    pub(super) fn entry_at(&self, at: u32) -> Option<&Entry> {
        self.node(at).map(|node| &node.entry)
    }

    /// The entry of node `at`, with the world matrices it points into.
    pub(super) fn slot_at(&mut self, at: u32) -> Option<(&mut Worlds, &mut Entry)> {
        let node = self.nodes.get_mut(at)?.as_mut()?;
        Some((&mut self.worlds, &mut node.entry))
    }

    /// Entries that hold at least one of `names`.
    pub(super) fn count_holding(&self, names: &[Name]) -> usize {
        self.nodes
            .iter()
            .flatten()
            .filter(|node| names.iter().any(|&name| node.entry.has(name)))
            .count()
    }

    fn node(&self, at: u32) -> Option<&Node> {
        self.nodes.get(at)?.as_ref()
    }

    fn node_mut(&mut self, at: u32) -> Option<&mut Node> {
        self.nodes.get_mut(at)?.as_mut()
    }

    /// The entry for `path`, created (and registered with its ancestors) if missing, with the
    /// world matrices its `xform` points into; `None` past four billion nodes (nothing more is
    /// cached then; reads compute).
    pub(super) fn slot(&mut self, path: &Path) -> Option<(&mut Worlds, &mut Entry)> {
        let at = match self.index.get(path) {
            Some(&at) => at,
            None => self.register(path)?,
        };
        self.slot_at(at)
    }

    /// [`Cache::slot`] for `path` whose parent is node `parent`, found in a look at the cache
    /// since which nothing was invalidated (only an invalidation frees a node): one probe of
    /// the index finds the path or where it goes.
    pub(super) fn child_slot(
        &mut self,
        path: &Path,
        parent: u32,
    ) -> Option<(&mut Worlds, &mut Entry)> {
        let at = match self.index.entry(path.clone()) {
            Slot::Occupied(known) => *known.get(),
            Slot::Vacant(vacant) => *vacant.insert(place(
                &mut self.nodes,
                &mut self.vacant,
                path.clone(),
                parent,
            )?),
        };
        self.slot_at(at)
    }

    /// Adds nodes for `path` (not registered) and its unregistered ancestors, each linked
    /// first among its parent's children; returns the node of `path`.
    fn register(&mut self, path: &Path) -> Option<u32> {
        let parent = match path.parent() {
            None => NONE,
            Some(parent) => match self.index.get(parent) {
                Some(&known) => known,
                None => self.register_chain(parent)?,
            },
        };
        self.add_node(path.clone(), parent)
    }

    /// [`Cache::register`] for a path whose parent is not registered either (the first prim
    /// read below a prim nobody read): a loop up to the nearest registered ancestor.
    fn register_chain(&mut self, path: &Path) -> Option<u32> {
        let mut missing: SmallVec<[Path; 8]> = SmallVec::new();
        missing.push(path.clone());
        let mut parent = NONE;
        let mut current = path.parent();
        while let Some(at) = current {
            if let Some(&known) = self.index.get(at) {
                parent = known;
                break;
            }
            missing.push(at.clone());
            current = at.parent();
        }
        while let Some(path) = missing.pop() {
            parent = self.add_node(path, parent)?;
        }
        Some(parent)
    }

    /// A new node for `path`, first among the children of `parent` (`NONE` for the root).
    fn add_node(&mut self, path: Path, parent: u32) -> Option<u32> {
        let at = place(&mut self.nodes, &mut self.vacant, path.clone(), parent)?;
        self.index.insert(path, at);
        Some(at)
    }

    /// Clears `names` on `path` itself.
    pub(super) fn clear_own(&mut self, path: &Path, names: &[Name]) {
        let Some(&at) = self.index.get(path) else {
            return;
        };
        if let Some(Some(node)) = self.nodes.get_mut(at) {
            for &name in names {
                node.entry.clear(name, &mut self.worlds);
            }
        }
    }

    /// Removes the cached subtree at `path` (the root clears everything).
    pub(super) fn remove_subtree(&mut self, path: &Path) {
        if path.is_root() {
            *self = Cache::default();
            return;
        }
        let Some(&top) = self.index.get(path) else {
            return;
        };
        let next = self.node(top).map_or(NONE, |node| node.next_sibling);
        self.unlink(path, top, next);
        let mut stack = vec![top];
        let mut below = false;
        while let Some(at) = stack.pop() {
            let Some(node) = self.nodes.get_mut(at).and_then(Option::take) else {
                continue;
            };
            self.vacant.push(at);
            self.worlds.release(node.entry.xform);
            self.index.remove(&node.path);
            if below && node.next_sibling != NONE {
                stack.push(node.next_sibling);
            }
            if node.first_child != NONE {
                stack.push(node.first_child);
            }
            below = true;
        }
    }

    /// Takes node `at` (of `path`, followed by `next`) out of its parent's list of children.
    fn unlink(&mut self, path: &Path, at: u32, next: u32) {
        let Some(&parent) = path.parent().and_then(|parent| self.index.get(parent)) else {
            return;
        };
        let Some(first) = self.node(parent).map(|node| node.first_child) else {
            return;
        };
        if first == at {
            if let Some(parent) = self.node_mut(parent) {
                parent.first_child = next;
            }
            return;
        }
        let mut before = first;
        while let Some(node) = self.node_mut(before) {
            if node.next_sibling == at {
                node.next_sibling = next;
                return;
            }
            before = node.next_sibling;
        }
    }

    /// Clears `names` on the cached subtree below `path` (not on `path` itself), descending
    /// only through prims that had one of the names cached, and adds their dirtied entries to
    /// `out` (newest sibling first, each prim before its subtree).
    pub(super) fn invalidate_descendants(
        &mut self,
        path: &Path,
        names: &[Name],
        out: &mut impl Extend<DirtiedEntry>,
    ) {
        let Some(first) = self
            .index
            .get(path)
            .and_then(|&at| self.node(at))
            .map(|node| node.first_child)
            .filter(|&first| first != NONE)
        else {
            // Nothing registered below: a leaf's edit allocates no stack.
            return;
        };
        let mut stack: Vec<u32> = vec![first];
        while let Some(at) = stack.pop() {
            let Some(Some(node)) = self.nodes.get_mut(at) else {
                continue;
            };
            if node.next_sibling != NONE {
                stack.push(node.next_sibling);
            }
            let mut locators = LocatorSet::new();
            for &name in names {
                if node.entry.clear(name, &mut self.worlds) {
                    locators.insert(Locator::from_token(name.token()));
                }
            }
            if locators.is_empty() {
                continue;
            }
            if node.first_child != NONE {
                stack.push(node.first_child);
            }
            out.extend([DirtiedEntry {
                path: node.path.clone(),
                locators,
            }]);
        }
    }
}

/// Puts a node for `path` in `nodes` (in a vacant place if there is one), first among the
/// children of `parent` (`NONE` for the root); the caller indexes it.
fn place(
    nodes: &mut Chunked<Option<Node>, NODE_CHUNK>,
    vacant: &mut Vec<u32>,
    path: Path,
    parent: u32,
) -> Option<u32> {
    let first_sibling = nodes
        .get(parent)
        .and_then(Option::as_ref)
        .map_or(NONE, |node| node.first_child);
    let node = Node {
        path,
        entry: Entry::default(),
        first_child: NONE,
        next_sibling: first_sibling,
    };
    let at = match vacant.pop() {
        Some(at) => {
            *nodes.get_mut(at)? = Some(node);
            at
        }
        None => nodes.push(Some(node), NONE)?,
    };
    if let Some(Some(parent)) = nodes.get_mut(parent) {
        parent.first_child = at;
    }
    Some(at)
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use proptest::prelude::*;

    use super::*;
    use crate::filters::flattening::World;
    use crate::testing::p;

    /// Paths of a small tree: the root, `/A` .. `/C`, and two levels below each.
    fn path_of(code: u8) -> Path {
        let names = ["A", "B", "C"];
        let mut text = String::new();
        let mut code = code as usize % 40;
        if code == 39 {
            return Path::root();
        }
        for _ in 0..3 {
            text.push('/');
            text.push_str(names[code % 3]);
            code /= 3;
            if code == 0 {
                break;
            }
            code -= 1;
        }
        p(&text)
    }

    /// Caches `path`'s transform as a read does: through its parent's node when the parent is
    /// registered, else registering the chain.
    fn cache_xform(cache: &mut Cache, path: &Path) {
        let slot = match path.parent().and_then(|parent| cache.find(parent)) {
            Some(parent) => cache.child_slot(path, parent),
            None => cache.slot(path),
        };
        if let Some((_, entry)) = slot {
            entry.xform = World::UNAUTHORED;
        }
    }

    #[derive(Clone, Debug)]
    enum Op {
        Cache(u8),
        Remove(u8),
        Invalidate(u8),
    }

    fn op() -> impl Strategy<Value = Op> {
        prop_oneof![
            3 => any::<u8>().prop_map(Op::Cache),
            1 => any::<u8>().prop_map(Op::Remove),
            1 => any::<u8>().prop_map(Op::Invalidate),
        ]
    }

    /// The model: the registered paths, and those with `xform` cached.
    #[derive(Default)]
    struct Model {
        registered: BTreeSet<String>,
        cached: BTreeSet<String>,
    }

    impl Model {
        fn cache(&mut self, path: &Path) {
            let mut at = Some(path.clone());
            while let Some(path) = at {
                self.registered.insert(path.to_string());
                at = path.parent().cloned();
            }
            self.cached.insert(path.to_string());
        }

        fn remove(&mut self, path: &Path) {
            let below = |text: &String| {
                let other = Path::parse(text).expect("a path");
                other.has_prefix(path)
            };
            self.registered.retain(|text| !below(text));
            self.cached.retain(|text| !below(text));
        }

        /// Cached strict descendants reached through cached prims only.
        fn invalidate(&mut self, path: &Path) -> BTreeSet<String> {
            let mut dirtied = BTreeSet::new();
            for text in self.cached.clone() {
                let other = Path::parse(&text).expect("a path");
                if other == *path || !other.has_prefix(path) {
                    continue;
                }
                let mut reached = true;
                let mut up = other.parent().cloned();
                while let Some(ancestor) = up {
                    if ancestor == *path {
                        break;
                    }
                    reached &= self.cached.contains(&ancestor.to_string());
                    up = ancestor.parent().cloned();
                }
                if reached {
                    dirtied.insert(text);
                }
            }
            for text in &dirtied {
                self.cached.remove(text);
            }
            dirtied
        }
    }

    proptest! {
        #[test]
        fn the_tree_agrees_with_a_model_of_paths(ops in proptest::collection::vec(op(), 1..60)) {
            let mut cache = Cache::default();
            let mut model = Model::default();
            for op in ops {
                match op {
                    Op::Cache(code) => {
                        cache_xform(&mut cache, &path_of(code));
                        model.cache(&path_of(code));
                    }
                    Op::Remove(code) => {
                        cache.remove_subtree(&path_of(code));
                        model.remove(&path_of(code));
                    }
                    Op::Invalidate(code) => {
                        let mut out = Vec::new();
                        cache.invalidate_descendants(&path_of(code), &[Name::Xform], &mut out);
                        let got: Vec<String> = out.iter().map(|e| e.path.to_string()).collect();
                        let unique: BTreeSet<String> = got.iter().cloned().collect();
                        prop_assert_eq!(unique.len(), got.len(), "a prim dirtied twice");
                        prop_assert_eq!(unique, model.invalidate(&path_of(code)));
                    }
                }
                let registered: BTreeSet<String> =
                    cache.index.keys().map(Path::to_string).collect();
                prop_assert_eq!(&registered, &model.registered);
                let live = cache.nodes.iter().flatten().count();
                prop_assert_eq!(live, model.registered.len());
                prop_assert_eq!(cache.nodes.len(), live + cache.vacant.len());
                let cached: BTreeSet<String> = model
                    .registered
                    .iter()
                    .filter(|text| {
                        cache
                            .get(&Path::parse(text).expect("a path"))
                            .is_some_and(|entry| entry.has(Name::Xform))
                    })
                    .cloned()
                    .collect();
                prop_assert_eq!(cached, model.cached.clone());
            }
        }
    }

    #[test]
    fn a_node_holds_the_one_value_names_in_forty_bytes() {
        assert_eq!(std::mem::size_of::<Entry>(), 24);
        assert_eq!(std::mem::size_of::<Option<Node>>(), 40);
    }

    #[test]
    fn a_subtree_is_dirtied_newest_sibling_first_each_prim_before_its_own() {
        let mut cache = Cache::default();
        for path in ["/W", "/W/A", "/W/A/X", "/W/B", "/W/A/Y", "/W/C"] {
            cache_xform(&mut cache, &p(path));
        }
        cache.remove_subtree(&p("/W/B"));
        cache_xform(&mut cache, &p("/W/B"));
        let mut out = Vec::new();
        cache.invalidate_descendants(&p("/W"), &[Name::Xform], &mut out);
        let order: Vec<String> = out.iter().map(|e| e.path.to_string()).collect();
        assert_eq!(order, ["/W/B", "/W/C", "/W/A", "/W/A/Y", "/W/A/X"]);
        assert_eq!(cache.nodes.len(), 7, "the removed node's place was reused");
    }
}
