//! Every lock, atomic and shared pointer the crate uses goes through this module, so that a
//! concurrency checker (loom, shuttle) can be swapped in at one place later.
//!
//! Poisoning is not an error condition here: a panic in an observer or a data source must not
//! turn every later read of a scene index into a second panic, so the guards recover the data
//! (which our code never leaves half-written across a call that can panic).

pub use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
pub use std::sync::{Arc, LazyLock, Mutex, MutexGuard, OnceLock, RwLock, Weak};

pub use std::sync::{RwLockReadGuard, RwLockWriteGuard};

/// Locks a mutex, recovering the data if another thread panicked while holding it.
pub fn lock<T: ?Sized>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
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
