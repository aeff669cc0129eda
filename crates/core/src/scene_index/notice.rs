//! Notices: what a scene index tells its observers, and in which order.
//!
//! # Meaning (as in Hydra)
//!
//! | notice | meaning | counterpart |
//! |---|---|---|
//! | [`AddedEntry`] | the prim now exists with this type. On a path that already exists it is a **resync**: every data source of the prim may have changed, and its type may differ. Resyncing to the empty type removes one prim without its subtree. | removed |
//! | [`RemovedEntry`] | the prim **and its whole subtree** are gone | added |
//! | [`DirtiedEntry`] | data under the listed locators may have changed. Hierarchical on locators (`xform` covers `xform/matrix`), **not** on paths (descendants are not dirtied) | — |
//! | [`RenamedEntry`] | the prim and its subtree moved to a new path, data unchanged. Observers that do not track renames get Removed(old) then Added for the new subtree ([`SceneIndexObserver::prims_renamed`]'s default) | — |
//!
//! # Order rules (Hydra leaves these unstated; we state and test them)
//!
//! 1. Within one batch, Added entries list a parent before its children ([`order_added`]).
//! 2. No Removed entry of a batch lies under another Removed entry of the same batch
//!    ([`prune_removed`]).
//! 3. A batch holds at most one Dirtied entry per path, with the locators unioned
//!    ([`merge_dirtied`]).
//! 4. When one flush carries both, Removed is sent before Added.
//! 5. Empty batches are never sent.
//!
//! [`SceneIndexObserver::prims_renamed`]: super::SceneIndexObserver::prims_renamed

use rustc_hash::FxHashSet;

use super::{PrimView, SceneIndex};
use crate::locator_set::LocatorSet;
use crate::path::Path;
use crate::path_table::{PathMap, PathSet};
use crate::token::Token;

/// A prim was added (or resynced).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AddedEntry {
    /// The prim's path.
    pub path: Path,
    /// Its (possibly new) type.
    pub ty: Token,
}

/// A prim and its subtree were removed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RemovedEntry {
    /// The subtree's root.
    pub path: Path,
}

/// Data of a prim changed under some locators.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DirtiedEntry {
    /// The prim's path.
    pub path: Path,
    /// What may have changed.
    pub locators: LocatorSet,
}

/// A prim and its subtree moved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RenamedEntry {
    /// Where the subtree was.
    pub old_path: Path,
    /// Where it is now.
    pub new_path: Path,
}

/// Rule 1: drops repeated paths (keeping the first position and the last type) and orders
/// parents before children, otherwise keeping the given order.
pub fn order_added(entries: &mut Vec<AddedEntry>) {
    if entries.len() > 1 && has_repeats(entries.iter().map(|entry| &entry.path)) {
        let mut first_at: PathMap<usize> = PathMap::default();
        let mut kept: Vec<AddedEntry> = Vec::with_capacity(entries.len());
        for entry in entries.drain(..) {
            match first_at.get(&entry.path) {
                Some(&at) => kept[at].ty = entry.ty,
                None => {
                    first_at.insert(entry.path.clone(), kept.len());
                    kept.push(entry);
                }
            }
        }
        *entries = kept;
    }
    parents_first(entries);
}

/// True if a path is repeated in a batch's `paths`: looked for with borrowed paths, so a batch
/// without repeats (the common one) clones none and is left as it is.
fn has_repeats<'a>(mut paths: impl ExactSizeIterator<Item = &'a Path>) -> bool {
    let mut seen: FxHashSet<&Path> = FxHashSet::default();
    seen.reserve(paths.len());
    !paths.all(|path| seen.insert(path))
}

/// The ordering half of rule 1, for entries known to hold no repeated path: a stable sort by
/// depth puts every parent before its children and keeps siblings in order. It is a counting
/// sort (linear): a batch of inserts alternates between a few depths (a group, its thousand
/// children, the next group), which a comparison sort merges run by run, some 130
/// instructions an entry (20k cubes). A depth range wider than the batch (a deep chain and
/// little else) takes the comparison sort instead of a count per depth.
pub(crate) fn parents_first(entries: &mut Vec<AddedEntry>) {
    let depth = |entry: &AddedEntry| entry.path.element_count();
    if entries.windows(2).all(|w| depth(&w[0]) <= depth(&w[1])) {
        return;
    }
    let (min, max) = entries.iter().fold((usize::MAX, 0), |(min, max), entry| {
        (min.min(depth(entry)), max.max(depth(entry)))
    });
    if max - min >= entries.len() {
        entries.sort_by_key(depth);
        return;
    }
    // `next[d]`: the slot the next entry of depth `min + d` goes to.
    let mut next = vec![0usize; max - min + 1];
    for entry in entries.iter() {
        next[depth(entry) - min] += 1;
    }
    let mut start = 0;
    for slot in &mut next {
        (*slot, start) = (start, start + *slot);
    }
    let mut sorted: Vec<Option<AddedEntry>> = Vec::with_capacity(entries.len());
    sorted.resize_with(entries.len(), || None);
    for entry in entries.drain(..) {
        let slot = &mut next[depth(&entry) - min];
        sorted[*slot] = Some(entry);
        *slot += 1;
    }
    entries.extend(sorted.into_iter().flatten());
}

/// Rule 2: drops entries lying under (or repeating) another entry of the batch, keeping the
/// others in their order. O(n log n · log depth): sorted, a covered path follows the root
/// covering it with only covered paths between, so one sweep finds them.
pub fn prune_removed(entries: &mut Vec<RemovedEntry>) {
    if entries.len() < 2 {
        return;
    }
    let mut sorted: Vec<&Path> = entries.iter().map(|e| &e.path).collect();
    sorted.sort_unstable();
    let mut covered: PathSet = PathSet::default();
    let mut root: Option<&Path> = None;
    for path in sorted {
        match root {
            Some(root) if path.has_prefix(root) => {
                if path != root {
                    covered.insert(path.clone());
                }
            }
            _ => root = Some(path),
        }
    }
    let mut emitted: PathSet = PathSet::default();
    entries.retain(|entry| !covered.contains(&entry.path) && emitted.insert(entry.path.clone()));
}

/// Rule 3: unions the locators of entries for the same path into the first one.
pub fn merge_dirtied(entries: &mut Vec<DirtiedEntry>) {
    if entries.len() < 2 || !has_repeats(entries.iter().map(|entry| &entry.path)) {
        return;
    }
    let mut first_at: PathMap<usize> = PathMap::default();
    let mut kept: Vec<DirtiedEntry> = Vec::with_capacity(entries.len());
    for entry in entries.drain(..) {
        match first_at.get(&entry.path) {
            Some(&at) => kept[at].locators.insert_set(&entry.locators),
            None => {
                first_at.insert(entry.path.clone(), kept.len());
                kept.push(entry);
            }
        }
    }
    *entries = kept;
}

/// Turns renames into Removed(old) and Added for each prim of the new subtree (pre-order, types
/// read from `sender`), as observers that do not track renames need. Renames to the same path
/// are dropped.
pub fn renamed_to_removed_and_added(
    sender: &dyn SceneIndex,
    entries: &[RenamedEntry],
) -> (Vec<RemovedEntry>, Vec<AddedEntry>) {
    let mut removed = Vec::new();
    let mut added = Vec::new();
    for entry in entries.iter().filter(|e| e.old_path != e.new_path) {
        removed.push(RemovedEntry {
            path: entry.old_path.clone(),
        });
        for path in PrimView::new(sender, entry.new_path.clone()) {
            let ty = sender.prim(&path).ty;
            added.push(AddedEntry { path, ty });
        }
    }
    prune_removed(&mut removed);
    order_added(&mut added);
    (removed, added)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::locator::Locator;
    use crate::testing::p;

    fn added(path: &str, ty: &str) -> AddedEntry {
        AddedEntry {
            path: p(path),
            ty: Token::new(ty),
        }
    }

    #[test]
    fn added_entries_are_deduplicated_and_ordered_parent_first() {
        let mut entries = vec![
            added("/A/B/C", "mesh"),
            added("/A", ""),
            added("/A/B", ""),
            added("/Z", "x"),
            added("/A", "xform"),
        ];
        order_added(&mut entries);
        let printed: Vec<String> = entries
            .iter()
            .map(|e| format!("{} {}", e.path, e.ty))
            .collect();
        assert_eq!(printed, ["/A xform", "/Z x", "/A/B ", "/A/B/C mesh"]);
    }

    proptest::proptest! {
        /// The counting sort (and its fallback for a wide depth range) is the stable sort by
        /// depth it stands for.
        #[test]
        fn parents_first_is_the_stable_sort_by_depth(
            depths in proptest::collection::vec(1usize..12, 0..60),
        ) {
            let mut entries: Vec<AddedEntry> = depths
                .iter()
                .enumerate()
                .map(|(i, &depth)| {
                    let path = (0..depth).map(|level| format!("/P{i}L{level}")).collect::<String>();
                    added(&path, "")
                })
                .collect();
            let mut expected = entries.clone();
            expected.sort_by_key(|entry| entry.path.element_count());
            parents_first(&mut entries);
            proptest::prop_assert_eq!(entries, expected);
        }
    }

    #[test]
    fn removed_entries_under_other_removed_entries_are_dropped() {
        let mut entries: Vec<RemovedEntry> = ["/A/B", "/A", "/C/D", "/A/B/C", "/C/D", "/CD"]
            .iter()
            .map(|t| RemovedEntry { path: p(t) })
            .collect();
        prune_removed(&mut entries);
        let printed: Vec<String> = entries.iter().map(|e| e.path.to_string()).collect();
        assert_eq!(printed, ["/A", "/C/D", "/CD"]);
    }

    #[test]
    fn dirtied_entries_for_one_path_are_merged() {
        let set = |t: &str| LocatorSet::from(Locator::parse(t).unwrap());
        let mut entries = vec![
            DirtiedEntry {
                path: p("/A"),
                locators: set("xform"),
            },
            DirtiedEntry {
                path: p("/B"),
                locators: set("visibility"),
            },
            DirtiedEntry {
                path: p("/A"),
                locators: set("primvars/points"),
            },
        ];
        merge_dirtied(&mut entries);
        assert_eq!(entries.len(), 2);
        assert_eq!(
            entries[0].locators.to_string(),
            "{ primvars/points, xform }"
        );
    }
}
