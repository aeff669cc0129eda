//! A function's last answer, kept while its key repeats.
//!
//! Batches commonly carry runs of entries that ask the same question: a mark of every rprim
//! translates the same bits for every prim of one type, and the back render index turns the
//! same locators on the same type into the same dirty bits. [`LastAnswer`] answers a run with
//! one call. It remembers one key only (no map, no hashing), so a batch without runs costs a
//! comparison per entry and nothing else. It is a local of one loop, not shared between
//! threads.
//!
//! ```
//! use hydra_core::memo::LastAnswer;
//!
//! let mut calls = 0;
//! let mut square = LastAnswer::new();
//! let answers: Vec<u32> = [3, 3, 3, 4, 3]
//!     .into_iter()
//!     .map(|n| square.get(n, |n| {
//!         calls += 1;
//!         n * n
//!     }))
//!     .collect();
//! assert_eq!(answers, [9, 9, 9, 16, 9]);
//! assert_eq!(calls, 3, "one call per run of equal keys");
//! ```

/// The answer for the last key asked; see the module docs.
pub struct LastAnswer<K, V> {
    last: Option<(K, V)>,
}

impl<K: PartialEq, V: Clone> LastAnswer<K, V> {
    /// Nothing answered yet.
    pub fn new() -> LastAnswer<K, V> {
        LastAnswer { last: None }
    }

    /// The answer for `key`: the last one if `key` equals the last key asked, else
    /// `answer(&key)`, kept for the next call. `answer` must depend on nothing but the key.
    /// Inlined: it runs once per entry of a batch, and the comparison is most of it.
    #[inline]
    pub fn get(&mut self, key: K, answer: impl FnOnce(&K) -> V) -> V {
        match &self.last {
            Some((last, value)) if *last == key => value.clone(),
            _ => {
                let value = answer(&key);
                self.last = Some((key, value.clone()));
                value
            }
        }
    }
}

impl<K: PartialEq, V: Clone> Default for LastAnswer<K, V> {
    fn default() -> LastAnswer<K, V> {
        LastAnswer::new()
    }
}
