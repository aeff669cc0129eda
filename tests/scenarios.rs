//! The scenarios of `examples/scenarios/` replayed through the standard pipeline: their
//! transcripts (notices at every stage, bits per synced prim) are snapshot-tested, so a change
//! to what any stage sends or any prim receives shows up as a reviewed snapshot diff.

use std::path::PathBuf;

use hydra::scene_io::scenario;
use hydra::transcript::replay;

fn scenarios() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("the scenarios folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_scenario_replays_to_its_reviewed_transcript() {
    let files = scenarios();
    assert!(files.len() >= 3, "the shipped scenarios");
    for file in files {
        let parsed = scenario::load(&file).expect("a valid scenario");
        let transcript = replay(&parsed, &[]).expect("replays");
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(name, transcript);
    }
}

#[test]
fn a_bad_scenario_is_a_typed_error() {
    let parsed = scenario::parse(
        r#"{"format": "hydra-emu-scenario/1", "legacy": [{"id": "/A", "type": "mesh"}],
            "edits": [{"legacy": "edit", "id": "/A", "bits": ["DirtyNope"]}]}"#,
        std::path::Path::new("bad.json"),
    )
    .expect("parses");
    let error = replay(&parsed, &[]).err().map(|e| e.to_string());
    assert_eq!(
        error.as_deref(),
        Some("edit 1: unknown bit \"DirtyNope\" for mesh (Rprim)")
    );
    let unknown = scenario::parse(
        r#"{"format": "hydra-emu-scenario/1", "edits": [{"legacy": "jump"}]}"#,
        std::path::Path::new("bad.json"),
    );
    assert!(
        unknown
            .err()
            .is_some_and(|e| e.to_string().contains("edits[0]: not an edit"))
    );
}
