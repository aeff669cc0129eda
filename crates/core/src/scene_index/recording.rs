//! An observer that records what it receives, for tests and snapshots.

use std::fmt::Write;

use super::notice::{AddedEntry, DirtiedEntry, RemovedEntry, RenamedEntry};
use super::{SceneIndex, SceneIndexObserver};
use crate::sync::{Arc, Mutex, lock};

/// One delivered batch.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Notice {
    /// A `prims_added` call.
    Added(Vec<AddedEntry>),
    /// A `prims_removed` call.
    Removed(Vec<RemovedEntry>),
    /// A `prims_dirtied` call.
    Dirtied(Vec<DirtiedEntry>),
    /// A `prims_renamed` call.
    Renamed(Vec<RenamedEntry>),
}

/// Records every batch in arrival order. Renames are recorded as renames (not converted).
#[derive(Default)]
pub struct RecordingObserver {
    notices: Mutex<Vec<Notice>>,
}

impl RecordingObserver {
    /// A new recorder, as the `Arc` that [`SceneIndex::add_observer`] takes.
    pub fn new() -> Arc<RecordingObserver> {
        Arc::new(RecordingObserver::default())
    }

    /// The batches received so far, emptying the record.
    pub fn take(&self) -> Vec<Notice> {
        std::mem::take(&mut *lock(&self.notices))
    }

    /// The batches received so far, emptying the record, as text: one line per entry,
    /// a blank line between batches.
    pub fn take_transcript(&self) -> String {
        transcript(&self.take())
    }
}

/// The text form of a notice list: one line per entry (`added /A (mesh)`, `removed /A`,
/// `dirtied /A { xform }`, `renamed /A -> /B`), batches separated by `--`.
pub fn transcript(notices: &[Notice]) -> String {
    let mut out = String::new();
    for (i, notice) in notices.iter().enumerate() {
        if i > 0 {
            out.push_str("--\n");
        }
        match notice {
            Notice::Added(entries) => {
                for e in entries {
                    let _ = writeln!(out, "added {} ({})", e.path, e.ty);
                }
            }
            Notice::Removed(entries) => {
                for e in entries {
                    let _ = writeln!(out, "removed {}", e.path);
                }
            }
            Notice::Dirtied(entries) => {
                for e in entries {
                    let _ = writeln!(out, "dirtied {} {}", e.path, e.locators);
                }
            }
            Notice::Renamed(entries) => {
                for e in entries {
                    let _ = writeln!(out, "renamed {} -> {}", e.old_path, e.new_path);
                }
            }
        }
    }
    out
}

impl SceneIndexObserver for RecordingObserver {
    fn prims_added(&self, _sender: &dyn SceneIndex, entries: &[AddedEntry]) {
        lock(&self.notices).push(Notice::Added(entries.to_vec()));
    }

    fn prims_removed(&self, _sender: &dyn SceneIndex, entries: &[RemovedEntry]) {
        lock(&self.notices).push(Notice::Removed(entries.to_vec()));
    }

    fn prims_dirtied(&self, _sender: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        lock(&self.notices).push(Notice::Dirtied(entries.to_vec()));
    }

    fn prims_renamed(&self, _sender: &dyn SceneIndex, entries: &[RenamedEntry]) {
        lock(&self.notices).push(Notice::Renamed(entries.to_vec()));
    }
}
