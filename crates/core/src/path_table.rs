//! Hash tables keyed by [`Path`]: [`PathMap`] and [`PathSet`].
//!
//! A path hashes as one `u64` laid out for these tables: its low half follows the order paths
//! were made in, so paths made one after another land in neighbouring buckets, and its high
//! half is a hash of its names (see `table_key` in [`crate::path`] for the layout and why).
//! [`PathHasher`] hands that `u64` to the table unmixed. A table read in creation order, as a
//! populate, a first sync and a flatten read theirs, then walks its buckets nearly in order
//! instead of missing the cache on every read.
//!
//! ```
//! use hydra_core::path::Path;
//! use hydra_core::path_table::PathMap;
//!
//! let mut synced: PathMap<u32> = PathMap::default();
//! synced.insert(Path::parse("/World/Cube")?, 1);
//! assert_eq!(synced.get(&Path::parse("/World/Cube")?), Some(&1));
//! # Ok::<(), hydra_core::path::PathError>(())
//! ```
//!
//! Iteration order follows the buckets, so it depends on the order the paths were made in:
//! sort what leaves a table when order matters, as for any hash table.

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

use crate::path::Path;

/// A hash table from paths to `V` whose buckets follow the order the paths were made in.
pub type PathMap<V> = HashMap<Path, V, BuildHasherDefault<PathHasher>>;

/// A set of paths whose buckets follow the order the paths were made in.
pub type PathSet = HashSet<Path, BuildHasherDefault<PathHasher>>;

/// The hasher of [`PathMap`] and [`PathSet`]: a path's `u64` as it is.
///
/// Meant for path keys alone, which write one `u64`. Other writes are folded in with a
/// multiply so that the hasher stays a hasher, but tables of other keys want `FxHashMap`.
#[derive(Debug, Default, Clone, Copy)]
pub struct PathHasher(u64);

impl Hasher for PathHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &byte in bytes {
            self.write_u64(u64::from(byte));
        }
    }

    fn write_u64(&mut self, value: u64) {
        // A lone write (a path) leaves its value unchanged: zero times anything is zero.
        self.0 = self.0.wrapping_mul(0x517c_c1b7_2722_0a95) ^ value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::table_key;

    /// The bucket count hashbrown gives a table of `n` entries.
    fn buckets(n: usize) -> usize {
        match n {
            0..4 => 4,
            4..8 => 8,
            _ => (n * 8 / 7).next_power_of_two(),
        }
    }

    /// Inserts the paths made with `serials` into a simulated hashbrown table, in that order,
    /// and counts the groups each probes: from the bucket the key's low bits pick, 16 buckets
    /// at a time, each step 16 buckets further than the last. Returns the mean and the most.
    fn probes(serials: &[u32]) -> (f64, usize) {
        let size = buckets(serials.len());
        let mask = size as u64 - 1;
        let mut full = vec![false; size];
        let (mut total, mut most) = (0, 0);
        for &serial in serials {
            let mut position = (table_key(0x1234_5678_9abc_def0, serial) & mask) as usize;
            let (mut stride, mut groups) = (0, 1);
            loop {
                let free = (0..16.min(size))
                    .map(|i| (position + i) & (size - 1))
                    .find(|&slot| !full[slot]);
                if let Some(slot) = free {
                    full[slot] = true;
                    break;
                }
                stride += 16;
                position = (position + stride) & (size - 1);
                groups += 1;
            }
            total += groups;
            most = most.max(groups);
        }
        (total as f64 / serials.len() as f64, most)
    }

    fn run(start: u32, n: usize, spacing: u32) -> Vec<u32> {
        (0..n as u32)
            .map(|i| start.wrapping_add(i.wrapping_mul(spacing)))
            .collect()
    }

    #[test]
    fn paths_made_in_a_row_take_a_bucket_each() {
        for n in [5, 100, 1000, 4000, 5000, 100_000] {
            for start in [0, 10, 70_000, 123_456_789] {
                assert_eq!(probes(&run(start, n, 1)), (1.0, 1), "{n} from {start}");
            }
        }
    }

    #[test]
    fn a_run_across_a_multiple_of_65536_probes_a_few_groups_in_a_smaller_table() {
        // Two runs of 65,536 serials are scattered differently, so in a table of fewer buckets
        // the end of one overlays the start of the next: the worst case measured (2.4 groups).
        for (start, n) in [
            (65_000, 3000),
            (65_000, 5000),
            (65_530, 20),
            (131_000, 1000),
        ] {
            let (mean, _) = probes(&run(start, n, 1));
            assert!(mean < 3.0, "{n} from {start}: {mean} groups");
        }
    }

    #[test]
    fn every_kth_path_made_spreads_over_the_table() {
        // A table of every 2^k-th path made: the roots of identical assets, say. Taking the
        // bucket from the serial alone would give it one bucket in 2^k: at k = 12, 94 groups
        // a probe for 3000 paths. A table whose paths all fall in one run of 65,536 serials
        // is not scattered, so small ones stay as the serial puts them (at worst 3.6 groups,
        // 100 paths 128 serials apart).
        for k in 1..=18 {
            for n in [100, 3000, 20_000] {
                if (n as u64) << k > 1 << 31 {
                    continue;
                }
                for start in [7, 4090, 65_000, 123_456_789] {
                    let (mean, most) = probes(&run(start, n, 1 << k));
                    assert!(
                        mean < 4.0 && most <= 16,
                        "every 2^{k}-th of {n} paths from {start}: {mean} groups, at most {most}"
                    );
                }
            }
        }
    }

    #[test]
    fn neighbours_in_creation_order_sit_within_two_runs_of_buckets() {
        let key = |serial| table_key(0, serial) as u32;
        for serial in (0..1 << 22).step_by(97) {
            let (here, next) = (key(serial), key(serial + 1));
            assert!(
                here.abs_diff(next) < 2 << 16,
                "{serial}: {here:#x} then {next:#x}"
            );
        }
    }

    #[test]
    fn a_path_map_finds_what_it_holds() {
        let mut map: PathMap<usize> = PathMap::default();
        let paths: Vec<Path> = (0..1000)
            .map(|i| Path::parse(&format!("/P{}/C{i}", i % 7)).expect("a path"))
            .collect();
        for (i, path) in paths.iter().enumerate() {
            map.insert(path.clone(), i);
        }
        for (i, path) in paths.iter().enumerate() {
            let again = Path::parse(&path.to_string()).expect("a path");
            assert_eq!(map.get(&again), Some(&i));
        }
        let set: PathSet = paths.iter().cloned().collect();
        assert_eq!(set.len(), 1000);
    }
}
