//! Repository hygiene, run as an ordinary test: every Rust source file opens with a `//!`
//! module doc, and no debugging or stub macros, ignored tests or `should_panic` tests remain;
//! the crates take their locks and atomics only from `hydra_core::sync` (so the model checker
//! sees them all); no module of a crate imports one that imports it back; the crate dependency
//! arrows of ARCHITECTURE.md hold, read from the Cargo manifests.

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

/// A crate's modules (by path from the crate root, `scene_index::observer`) and the modules
/// each file's top-level `use` lines import from (test modules, indented, are not read).
fn module_imports(
    src: &Path,
) -> std::collections::BTreeMap<String, std::collections::BTreeSet<String>> {
    use std::collections::{BTreeMap, BTreeSet};
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let module_of = |file: &Path| -> String {
        let relative = file
            .strip_prefix(src)
            .expect("under src")
            .with_extension("");
        let parts: Vec<String> = relative
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        match parts.as_slice() {
            [only] if only == "lib" => String::new(),
            _ => parts.join("::"),
        }
    };
    let modules: BTreeSet<String> = files.iter().map(|f| module_of(f)).collect();
    // The longest module that `path` (crate-relative, `a::b::Item`) names or lies in.
    let resolve = |path: &str| -> Option<String> {
        let parts: Vec<&str> = path.split("::").collect();
        (1..=parts.len())
            .rev()
            .map(|n| parts[..n].join("::"))
            .find(|candidate| modules.contains(candidate))
    };
    let mut imports: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name == "tests.rs" || name == "model_check.rs" {
            continue;
        }
        let module = module_of(file);
        let text = fs::read_to_string(file).expect("readable source");
        // The code before the test module, which by convention closes a file.
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        // Paths named inline (`crate::tokens::tokens()`), outside comments, are imports too.
        for line in code.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for (at, _) in line.match_indices("crate::") {
                let path: String = line[at + "crate::".len()..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                if let Some(imported) = resolve(path.trim_end_matches(':'))
                    && imported != module
                {
                    imports.entry(module.clone()).or_default().insert(imported);
                }
            }
        }
        let mut statement = String::new();
        for line in text.lines() {
            if statement.is_empty() && !line.starts_with("use ") {
                continue;
            }
            statement.push_str(line.trim());
            if !line.trim_end().ends_with(';') {
                continue;
            }
            let body = std::mem::take(&mut statement);
            let body = body.trim_start_matches("use ").trim_end_matches(';');
            let parent = module.rsplit_once("::").map_or("", |(p, _)| p).to_owned();
            let (base, rest) = if let Some(rest) = body.strip_prefix("crate::") {
                (String::new(), rest)
            } else if let Some(rest) = body.strip_prefix("super::") {
                (parent, rest)
            } else {
                continue;
            };
            // `a::{b::C, d}` names `a::b::C` and `a::d`; one level of braces is enough here.
            let targets: Vec<String> = match rest.split_once('{') {
                Some((prefix, group)) => group
                    .trim_end_matches('}')
                    .split(',')
                    .map(|item| format!("{prefix}{}", item.trim()))
                    .collect(),
                None => vec![rest.to_owned()],
            };
            for target in targets {
                let full = if base.is_empty() {
                    target
                } else {
                    format!("{base}::{target}")
                };
                if let Some(imported) = resolve(&full)
                    && imported != module
                {
                    imports.entry(module.clone()).or_default().insert(imported);
                }
            }
        }
    }
    imports
}

#[test]
fn no_module_imports_another_that_imports_it_back() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut problems = Vec::new();
    for krate in [
        "crates/core/src",
        "crates/legacy-frontend/src",
        "crates/legacy-backend/src",
        "src",
    ] {
        let imports = module_imports(&root.join(krate));
        for (module, targets) in &imports {
            for target in targets {
                // A circle: `target` reaches `module` again.
                let mut seen = std::collections::BTreeSet::new();
                let mut stack = vec![target.clone()];
                while let Some(current) = stack.pop() {
                    if current == *module {
                        problems.push(format!("{krate}: {module} -> {target} -> ... -> {module}"));
                        break;
                    }
                    if seen.insert(current.clone()) {
                        stack.extend(imports.get(&current).into_iter().flatten().cloned());
                    }
                }
            }
        }
    }
    assert!(problems.is_empty(), "use circles:\n{}", problems.join("\n"));
}

/// The workspace crates `manifest` depends on (normal dependencies, not dev ones).
fn workspace_dependencies(manifest: &Path) -> Vec<String> {
    let text = fs::read_to_string(manifest).expect("readable manifest");
    let mut section = String::new();
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            section = line.to_owned();
            continue;
        }
        if section == "[dependencies]"
            && let Some((name, _)) = line.split_once('=')
        {
            let name = name.trim().trim_end_matches(".workspace");
            if name == "hydra" || name.starts_with("hydra-") {
                out.push(name.to_owned());
            }
        }
    }
    out.sort();
    out
}

/// The arrows of ARCHITECTURE.md: core depends on no workspace crate, frontend and backend on
/// core alone (never on each other), the umbrella on all three, the command line on the
/// umbrella, scene files on core alone.
#[test]
fn crate_dependency_arrows_point_one_way() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let expected: [(&str, &[&str]); 6] = [
        ("crates/core/Cargo.toml", &[]),
        ("crates/legacy-frontend/Cargo.toml", &["hydra-core"]),
        ("crates/legacy-backend/Cargo.toml", &["hydra-core"]),
        (
            "Cargo.toml",
            &[
                "hydra-core",
                "hydra-legacy-backend",
                "hydra-legacy-frontend",
                "hydra-scene-io",
            ],
        ),
        ("crates/scene-io/Cargo.toml", &["hydra-core"]),
        ("crates/cli/Cargo.toml", &["hydra"]),
    ];
    for (manifest, allowed) in expected {
        assert_eq!(
            workspace_dependencies(&root.join(manifest)),
            allowed,
            "{manifest}: its workspace dependencies break the arrows of ARCHITECTURE.md"
        );
    }
}
