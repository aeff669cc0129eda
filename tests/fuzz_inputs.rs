//! Mutation fuzzing as normal tests: valid scene files (USD text, crate and package, flat
//! JSON) and scenario files, with bytes flipped, spans deleted, duplicated or inserted and the
//! tail cut, each through the reader and, when it loads, through the pipeline both ways (the
//! stage scene index and the legacy file delegate) or the replay. A mutant may load or be
//! refused with a typed error; it must never panic, hang or fail a prim's sync. Bounded and
//! deterministic (a fixed seed, 256 mutants per seed file); a failure proptest finds is kept in
//! `fuzz_inputs.proptest-regressions` and replayed first. The `fuzz/` folder holds
//! `cargo fuzz` targets for the same readers, for open-ended runs on a nightly toolchain.

use std::path::{Path as FilePath, PathBuf};

use hydra::backend::ReferenceRenderDelegate;
use hydra::core::sync::Arc;
use hydra::frontend::FrontRenderIndex;
use hydra::pipeline::Pipeline;
use hydra::scene_io::{SceneFileDelegate, StageSceneIndex};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::sync::atomic::{AtomicUsize, Ordering};

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// One edit of a file's bytes; positions are fractions of the length, so that one strategy
/// fits every file.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(prop::sample::Index, u8),
    Delete(prop::sample::Index, usize),
    Duplicate(prop::sample::Index, usize),
    Insert(prop::sample::Index, Vec<u8>),
    Truncate(prop::sample::Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    // Inserted bytes lean to what the formats treat specially.
    let special = prop::sample::select(b"{}[]()\"<>=:,.-0123456789nanief\n\0\xff".to_vec());
    prop_oneof![
        4 => (any::<prop::sample::Index>(), 1u8..=255).prop_map(|(at, x)| Mutation::Flip(at, x)),
        2 => (any::<prop::sample::Index>(), 1usize..64).prop_map(|(at, n)| Mutation::Delete(at, n)),
        1 => (any::<prop::sample::Index>(), 1usize..256).prop_map(|(at, n)| Mutation::Duplicate(at, n)),
        2 => (any::<prop::sample::Index>(), prop::collection::vec(special, 1..8))
            .prop_map(|(at, bytes)| Mutation::Insert(at, bytes)),
        1 => any::<prop::sample::Index>().prop_map(Mutation::Truncate),
    ]
}

fn mutate(mut bytes: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
    for mutation in mutations {
        if bytes.is_empty() {
            break;
        }
        let len = bytes.len();
        match mutation {
            Mutation::Flip(at, x) => bytes[at.index(len)] ^= x,
            Mutation::Delete(at, n) => {
                let start = at.index(len);
                bytes.drain(start..(start + n).min(len));
            }
            Mutation::Duplicate(at, n) => {
                let start = at.index(len);
                let span = bytes[start..(start + n).min(len)].to_vec();
                bytes.splice(start..start, span);
            }
            Mutation::Insert(at, new) => {
                let start = at.index(len);
                bytes.splice(start..start, new.iter().copied());
            }
            Mutation::Truncate(at) => bytes.truncate(at.index(len)),
        }
    }
    bytes
}

fn config() -> Config {
    Config {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x5eed_f11e),
        source_file: Some(file!()),
        ..Config::default()
    }
}

/// Loads `bytes` as a file named like `seed`; when it loads, syncs it both ways. True if it
/// loaded.
fn load_and_sync(seed: &FilePath, bytes: &[u8]) -> Result<bool, TestCaseError> {
    let name = seed
        .file_name()
        .and_then(|n| n.to_str())
        .expect("a file name");
    let dir = std::env::temp_dir().join(format!("hydra-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let file = dir.join(name);
    std::fs::write(&file, bytes).expect("the mutant");
    let loaded = hydra::scene_io::load(&file);
    std::fs::remove_file(&file).ok();
    let Ok(scene) = loaded else {
        let message = loaded.err().map(|e| e.to_string()).unwrap_or_default();
        prop_assert!(
            message.contains(name),
            "the error names the file: {message}"
        );
        return Ok(false);
    };
    let scene = Arc::new(scene);
    let native = ReferenceRenderDelegate::new();
    let stage = StageSceneIndex::new(scene.clone(), 1.0);
    let pipeline = Pipeline::builder()
        .render_delegate(Arc::new(native.clone()))
        .native(stage.clone())
        .build();
    let stats = pipeline.sync();
    prop_assert!(stats.failed.is_empty(), "{:?}", stats.failed);
    stage.set_time(2.0);
    prop_assert!(pipeline.sync().failed.is_empty());
    let legacy = ReferenceRenderDelegate::new();
    let pipeline = Pipeline::builder()
        .render_delegate(Arc::new(legacy.clone()))
        .build();
    let delegate = SceneFileDelegate::new(scene, 1.0);
    let front: &FrontRenderIndex = pipeline.front();
    for (class, ty, id) in delegate.prims() {
        front
            .insert_prim(class, ty, delegate.clone(), id)
            .expect("the store's paths are distinct");
    }
    let stats = pipeline.sync();
    prop_assert!(stats.failed.is_empty(), "{:?}", stats.failed);
    Ok(true)
}

/// The root layer of a `.usdz` package and its name.
fn unpack(package: &[u8]) -> (String, Vec<u8>) {
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(package)).expect("a package");
    let mut entry = archive.by_index(0).expect("a root layer");
    let mut layer = Vec::new();
    std::io::Read::read_to_end(&mut entry, &mut layer).expect("stored bytes");
    (entry.name().to_owned(), layer)
}

/// A `.usdz` package of one stored layer.
fn pack(name: &str, layer: &[u8]) -> Vec<u8> {
    let mut writer = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .with_alignment(64);
    writer.start_file(name, options).expect("an entry");
    std::io::Write::write_all(&mut writer, layer).expect("the layer");
    writer.finish().expect("the package").into_inner()
}

/// Mutates the seed file's bytes, or a package's root layer (a package's checksums would
/// refuse any mutation of the package itself).
fn fuzz_scene(seed: &str) {
    let seed = repo(seed);
    let file = std::fs::read(&seed).expect("the seed file");
    let package = seed.extension().is_some_and(|e| e == "usdz");
    let (name, original) = if package {
        unpack(&file)
    } else {
        (String::new(), file)
    };
    let bytes = |mutated: Vec<u8>| {
        if package {
            pack(&name, &mutated)
        } else {
            mutated
        }
    };
    assert!(
        matches!(load_and_sync(&seed, &bytes(original.clone())), Ok(true)),
        "the seed loads"
    );
    let (loaded, refused) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let mut runner = proptest::test_runner::TestRunner::new(config());
    runner
        .run(&prop::collection::vec(mutation(), 1..6), |mutations| {
            let outcome = load_and_sync(&seed, &bytes(mutate(original.clone(), &mutations)))?;
            let counter = if outcome { &loaded } else { &refused };
            counter.fetch_add(1, Ordering::Relaxed);
            Ok(())
        })
        .unwrap_or_else(|failure| panic!("{}: {failure}", seed.display()));
    // The mutants reach both outcomes: the readers are exercised past their first check.
    let (loaded, refused) = (loaded.into_inner(), refused.into_inner());
    assert!(
        loaded > 0 && refused > 0,
        "{}: {loaded} loaded, {refused} refused",
        seed.display()
    );
}

#[test]
fn mutated_usda_files_load_or_are_refused() {
    fuzz_scene("tests/data/scenes/shading.usda");
    fuzz_scene("tests/data/oracle/d_timesampled.usda");
}

#[test]
fn mutated_usdc_files_load_or_are_refused() {
    fuzz_scene("tests/data/scenes/shading.usdc");
}

#[test]
fn mutated_usdz_files_load_or_are_refused() {
    fuzz_scene("tests/data/scenes/shading.usdz");
}

#[test]
fn mutated_flat_scenes_load_or_are_refused() {
    fuzz_scene("tests/data/oracle/e_shading_vis_purpose.scene.json");
}

#[test]
fn mutated_scenarios_replay_or_are_refused() {
    for seed in [
        "examples/scenarios/legacy_edits.json",
        "examples/scenarios/mixed_native_and_legacy.json",
        "examples/scenarios/instancing_and_bits.json",
    ] {
        let path = repo(seed);
        let original = std::fs::read(&path).expect("the seed file");
        let mut runner = proptest::test_runner::TestRunner::new(config());
        runner
            .run(&prop::collection::vec(mutation(), 1..6), |mutations| {
                let text =
                    String::from_utf8_lossy(&mutate(original.clone(), &mutations)).into_owned();
                if let Ok(scenario) = hydra::scene_io::scenario::parse(&text, &path) {
                    // A scenario that parses may still name prims its edits cannot find: a
                    // typed error, never a panic.
                    let _ = hydra::transcript::replay(&scenario, &["terminal"]);
                }
                Ok(())
            })
            .unwrap_or_else(|failure| panic!("{seed}: {failure}"));
    }
}
