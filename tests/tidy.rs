//! Repository hygiene, run as an ordinary test: every Rust source file opens with a `//!`
//! module doc, and no debugging or stub macros, ignored tests or `should_panic` tests remain;
//! the crates take their locks and atomics only from `hydra_core::sync` (so the model checker
//! sees them all).

use std::fs;
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if path
                .file_name()
                .is_some_and(|n| n == "target" || n == "snapshots")
            {
                continue;
            }
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn sources_are_documented_and_free_of_stubs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "crates", "tests", "benches"] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 10, "the walk found the sources");
    // Built from pieces so this file does not flag itself.
    let forbidden = [
        ["dbg", "!("].concat(),
        ["todo", "!("].concat(),
        ["unimplemented", "!("].concat(),
        ["#[", "ignore"].concat(),
        ["#[", "should_panic"].concat(),
    ];
    let mut problems = Vec::new();
    for file in &files {
        let text = fs::read_to_string(file).expect("readable source");
        if !text.trim_start().starts_with("//!") {
            problems.push(format!("{}: no //! module doc at the top", file.display()));
        }
        for needle in &forbidden {
            if text.contains(needle.as_str()) {
                problems.push(format!("{}: contains {needle}", file.display()));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn locks_and_atomics_come_only_from_the_sync_module() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("crates"), &mut files);
    let sync_module = root.join("crates/core/src/sync.rs");
    let needle = ["std::", "sync"].concat();
    let problems: Vec<String> = files
        .iter()
        .filter(|file| **file != sync_module)
        .filter(|file| {
            fs::read_to_string(file)
                .expect("readable source")
                .contains(&needle)
        })
        .map(|file| {
            format!(
                "{}: uses {needle} (take it from hydra_core::sync)",
                file.display()
            )
        })
        .collect();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
