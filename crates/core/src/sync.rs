//! Every lock, atomic and shared pointer the crate uses goes through this module, so that a
//! concurrency checker can be swapped in at one place: with the `shuttle` feature, the locks
//! and atomics below are [shuttle](https://docs.rs/shuttle)'s, and the model-checked tests
//! (`model_check` modules, run with `cargo test -p hydra-core --features shuttle --lib
//! model_check`) explore the interleavings of the real scene-index code. Such a build works
//! only inside a shuttle test; it is never the product.
//!
//! The path interner's locks ([`leaf`]) stay std's in every build: they guard one node's child
//! table for a few instructions, take no other lock inside and are reached from statics that
//! outlive any one shuttle execution.
//!
//! Poisoning is not an error condition here: a panic in an observer or a data source must not
//! turn every later read of a scene index into a second panic, so the guards recover the data
//! (which our code never leaves half-written across a call that can panic).

#[cfg(feature = "shuttle")]
pub use shuttle::sync::atomic::{AtomicBool, AtomicU64, Ordering};
#[cfg(feature = "shuttle")]
pub use shuttle::sync::{Mutex, MutexGuard, RwLock, RwLockReadGuard, RwLockWriteGuard};
/// Thread-local storage, shuttle's under the checker (its threads share one OS thread).
#[cfg(feature = "shuttle")]
pub use shuttle::thread_local;
#[cfg(not(feature = "shuttle"))]
pub use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
pub use std::sync::{Arc, LazyLock, OnceLock, Weak};
#[cfg(not(feature = "shuttle"))]
pub use std::sync::{Mutex, MutexGuard, RwLock, RwLockReadGuard, RwLockWriteGuard};
/// Thread-local storage, shuttle's under the checker (its threads share one OS thread).
#[cfg(not(feature = "shuttle"))]
pub use std::thread_local;

/// A reader-writer lock whose readers lock only their own shard: for data that parallel syncs
/// read once per prim and only rare edits write (a merging scene index's inputs). A read of a
/// std `RwLock` counts itself in the one lock word, so two sync threads reading the same lock
/// take that cache line from each other on every prim; a writer here takes every shard, so
/// data written once per prim (the retained table, by the legacy render index's inserts)
/// keeps a std `RwLock`. Shuttle's `RwLock` under the checker, where sharding changes nothing
/// it explores.
#[cfg(not(feature = "shuttle"))]
pub use crossbeam_utils::sync::{ShardedLock, ShardedLockReadGuard, ShardedLockWriteGuard};
/// A reader-writer lock whose readers lock only their own shard (shuttle's `RwLock` here).
#[cfg(feature = "shuttle")]
pub use shuttle::sync::{
    RwLock as ShardedLock, RwLockReadGuard as ShardedLockReadGuard,
    RwLockWriteGuard as ShardedLockWriteGuard,
};

/// Takes a read lock on the calling thread's shard, recovering the data if a writer panicked.
pub fn sharded_read<T: ?Sized>(lock: &ShardedLock<T>) -> ShardedLockReadGuard<'_, T> {
    lock.read().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Takes the write lock of every shard, recovering the data if a writer panicked.
pub fn sharded_write<T: ?Sized>(lock: &ShardedLock<T>) -> ShardedLockWriteGuard<'_, T> {
    lock.write()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Locks outside the modelled protocol: short critical sections that take no other lock.
pub mod leaf {
    pub use std::sync::{Mutex, MutexGuard};

    /// Locks a leaf mutex, recovering the data if another thread panicked while holding it.
    pub fn lock<T: ?Sized>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
        mutex
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// A number for the calling thread, threads taking numbers in turn: a hint for spreading
/// writes over shards (the flattening's prim handles). Std's atomic and thread-local in every
/// build, like the `leaf` locks: nothing modelled depends on which number a thread gets.
pub fn thread_slot() -> usize {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    std::thread_local! {
        static SLOT: usize = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    SLOT.with(|slot| *slot)
}

/// The next path node's serial number: creation order, wrapping at 2^32. Std's atomic in
/// every build, like [`thread_slot`]: a serial only places a path in hash tables.
pub fn next_path_serial() -> u32 {
    static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Locks a mutex, recovering the data if another thread panicked while holding it.
pub fn lock<T: ?Sized>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Locks a mutex if no one holds it (`None` if someone does), recovering the data if another
/// thread panicked while holding it: for a caller that must not wait (a notice arriving while a
/// sync holds the lock, possibly on the same thread).
pub fn try_lock<T: ?Sized>(mutex: &Mutex<T>) -> Option<MutexGuard<'_, T>> {
    match mutex.try_lock() {
        Ok(guard) => Some(guard),
        Err(std::sync::TryLockError::Poisoned(poisoned)) => Some(poisoned.into_inner()),
        Err(std::sync::TryLockError::WouldBlock) => None,
    }
}

/// Takes a read lock, recovering the data if a writer panicked.
pub fn read<T: ?Sized>(lock: &RwLock<T>) -> RwLockReadGuard<'_, T> {
    lock.read().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Takes a write lock, recovering the data if a writer panicked.
pub fn write<T: ?Sized>(lock: &RwLock<T>) -> RwLockWriteGuard<'_, T> {
    lock.write()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}
