//! Primvar descriptor sets shared between prims.
//!
//! A delegate gives most prims the same descriptors (every mesh of a kind has `points`,
//! `normals`, `displayColor`), so a prim's cache holds a handle to one shared, immutable set
//! instead of its own copy: at 100k cubes, three descriptors a prim, that is a 112-byte
//! allocation per prim saved. Sets live in tables for the process (as tokens do), one per
//! thread slot (`sync::thread_slot`): each prim holding a set counts a reference on it, and
//! with one table the parallel syncs of alike prims all wrote one count (perf put a third of
//! the interning's two-thread samples on that increment); with one per slot, prims synced by
//! different threads hold different copies of an equal set. A set no prim holds any more is
//! pruned when its table has doubled since the last prune, so each table stays within twice
//! the sets in use. Each thread first compares with the set it interned last: a sync of many
//! alike prims takes no lock.

use std::cell::Cell;

use hydra_core::legacy::PrimvarDescriptor;
use hydra_core::sync::{Arc, LazyLock, Mutex, lock, thread_slot};
use rustc_hash::FxHashSet;

/// One prim's descriptors, shared with every prim that has the same ones.
pub(crate) type DescriptorSet = Arc<[PrimvarDescriptor]>;

/// The interned sets, and the size at which dead ones are next pruned.
struct Table {
    sets: FxHashSet<DescriptorSet>,
    prune_at: usize,
}

/// Below this many sets a table is never pruned.
const MIN_PRUNE: usize = 64;

/// Tables, one per thread slot (more than the threads that commonly sync at once).
const TABLES: usize = 16;

static TABLE: LazyLock<[Mutex<Table>; TABLES]> = LazyLock::new(|| {
    std::array::from_fn(|_| {
        Mutex::new(Table {
            sets: FxHashSet::default(),
            prune_at: MIN_PRUNE,
        })
    })
});

/// The calling thread's table.
fn table() -> &'static Mutex<Table> {
    &TABLE[thread_slot() % TABLES]
}

thread_local! {
    static LAST: Cell<Option<DescriptorSet>> = const { Cell::new(None) };
}

/// The set holding the descriptors of `answers` (one per interpolation), in order, shared
/// with every prim interned on a thread of the same slot.
///
/// Each answer is compared with the set this thread interned last as it comes, and dropped:
/// when a prim has the descriptors of the one before it (the common case), nothing is
/// collected. The last set is taken out of this thread's slot while the answers come (a
/// move, where a clone would count a reference), so a delegate that reads other legacy
/// prims' primvars while answering finds the slot empty and is served through the table.
pub(crate) fn intern(answers: impl IntoIterator<Item = Vec<PrimvarDescriptor>>) -> DescriptorSet {
    let mut answers = answers.into_iter();
    let mut descriptors: Vec<PrimvarDescriptor> = Vec::new();
    if let Some(last) = LAST.take() {
        let mut rest: &[PrimvarDescriptor] = &last;
        loop {
            let Some(answer) = answers.next() else {
                if rest.is_empty() {
                    LAST.set(Some(last.clone()));
                    return last;
                }
                descriptors.extend_from_slice(&last[..last.len() - rest.len()]);
                break;
            };
            match rest.strip_prefix(answer.as_slice()) {
                Some(after) => rest = after,
                None => {
                    descriptors.extend_from_slice(&last[..last.len() - rest.len()]);
                    descriptors.extend(answer);
                    break;
                }
            }
        }
    }
    descriptors.extend(answers.flatten());
    let set = {
        let mut table = lock(table());
        match table.sets.get(descriptors.as_slice()) {
            Some(set) => set.clone(),
            None => {
                if table.sets.len() >= table.prune_at {
                    table.sets.retain(|set| Arc::strong_count(set) > 1);
                    table.prune_at = (table.sets.len() * 2).max(MIN_PRUNE);
                }
                let set: DescriptorSet = Arc::from(descriptors);
                table.sets.insert(set.clone());
                set
            }
        }
    };
    LAST.set(Some(set.clone()));
    set
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydra_core::token::Token;

    fn descriptor(name: &str) -> PrimvarDescriptor {
        PrimvarDescriptor {
            name: Token::new(name),
            ..PrimvarDescriptor::points()
        }
    }

    #[test]
    fn equal_descriptors_share_one_set() {
        let a = intern([vec![descriptor("sharedA")], vec![descriptor("sharedB")]]);
        let b = intern([vec![descriptor("sharedA"), descriptor("sharedB")], vec![]]);
        assert!(
            Arc::ptr_eq(&a, &b),
            "the same descriptors, however the answers split them"
        );
        assert_eq!(*a, [descriptor("sharedA"), descriptor("sharedB")]);
        let other = intern([vec![descriptor("sharedB"), descriptor("sharedA")]]);
        assert!(!Arc::ptr_eq(&a, &other), "order is part of the set");
        let again = intern([vec![descriptor("sharedA")], vec![descriptor("sharedB")]]);
        assert!(
            Arc::ptr_eq(&a, &again),
            "found through this thread's table, not its last set"
        );
        // A thread of another slot gets an equal set of its own, whose count its prims write.
        let (slot, c) = std::thread::spawn(|| {
            let set = intern([vec![descriptor("sharedA"), descriptor("sharedB")]]);
            (thread_slot(), set)
        })
        .join()
        .expect("the thread");
        assert_eq!(*c, *a);
        assert_eq!(
            Arc::ptr_eq(&a, &c),
            slot % TABLES == thread_slot() % TABLES,
            "one set per thread slot"
        );
    }

    #[test]
    fn answers_that_part_from_the_last_set_give_their_own() {
        // On a thread of its own: the last set interned is this test's.
        std::thread::spawn(|| {
            let (a, b, c) = (
                descriptor("partA"),
                descriptor("partB"),
                descriptor("partC"),
            );
            let ab = intern([vec![a], vec![b]]);
            let ac = intern([vec![a], vec![c]]);
            assert_eq!(*ac, [a, c], "the same first answer, then another");
            let only_a = intern([vec![a]]);
            assert_eq!(*only_a, [a], "fewer descriptors than the last set");
            let again = intern([vec![a], vec![], vec![b]]);
            assert!(Arc::ptr_eq(&ab, &again), "more than the last set");
            let abc = intern([vec![a, b], vec![c]]);
            assert_eq!(*abc, [a, b, c], "the last set whole, then more");
            assert!(intern([vec![], vec![]]).is_empty());
        })
        .join()
        .expect("the thread");
    }

    #[test]
    fn sets_no_prim_holds_are_pruned() {
        let kept = intern([vec![descriptor("keptSet")]]);
        for i in 0..4 * MIN_PRUNE {
            drop(intern([vec![descriptor(&format!("dropped{i}"))]]));
        }
        let table = lock(table());
        assert!(table.sets.contains(&*kept));
        assert!(
            table.sets.len() <= table.prune_at,
            "{} sets, pruned at {}",
            table.sets.len(),
            table.prune_at
        );
        let dead = table
            .sets
            .iter()
            .filter(|set| Arc::strong_count(set) == 1)
            .count();
        assert!(dead <= table.prune_at, "{dead} dead sets");
    }
}
