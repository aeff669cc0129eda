//! The bad-input corpus of `tests/data/bad/`, through the library and through `hydra-emu`:
//! each file either fails to load with a typed error naming it (exit code 2 and one line on
//! stderr, nothing on stdout) or loads to a documented result with its warnings (each on
//! stderr, naming the prim), never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

use hydra::scene_io::LoadError;

fn bad(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/bad")
        .join(name)
}

fn flatten(name: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hydra-emu"))
        .arg("flatten")
        .arg(bad(name))
        .output()
        .expect("the binary runs")
}

/// What a refused file's error must be.
#[derive(Debug)]
enum Refused {
    Usd,
    Format,
}

/// `name` fails to load as `kind`, with `says` in its one line, both ways.
fn refused(name: &str, kind: Refused, says: &str) {
    let error = hydra::scene_io::load(&bad(name)).expect_err(name);
    let matches = matches!(
        (&kind, &error),
        (Refused::Usd, LoadError::Usd { .. }) | (Refused::Format, LoadError::Format { .. })
    );
    assert!(matches, "{name}: {kind:?} expected, got {error:?}");
    let message = error.to_string();
    assert!(
        message.contains(name) && message.contains(says),
        "{name}: {message}"
    );
    let output = flatten(name);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{name}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
    assert!(
        stderr.contains(name) && stderr.contains(says),
        "{name}: {stderr}"
    );
    assert!(output.stdout.is_empty(), "{name}: no partial output");
}

/// `name` loads, with warnings on `(prim, message part)` each, both ways; returns the
/// flattened JSON.
fn loads_with_warnings(name: &str, warnings: &[(&str, &str)]) -> serde_json::Value {
    let scene = hydra::scene_io::load(&bad(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    for (path, says) in warnings {
        assert!(
            scene
                .warnings
                .iter()
                .any(|w| w.path.to_string() == *path && w.message.contains(says)),
            "{name}: no warning on {path} saying {says:?} in {:?}",
            scene.warnings
        );
    }
    let output = flatten(name);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(0), "{name}: {stderr}");
    assert_eq!(
        stderr.lines().count(),
        scene.warnings.len(),
        "{name}: {stderr}"
    );
    for (path, says) in warnings {
        assert!(
            stderr.lines().any(
                |l| l.starts_with(&format!("hydra-emu: warning: {path}: ")) && l.contains(says)
            ),
            "{name}: {stderr}"
        );
    }
    serde_json::from_slice(&output.stdout).expect("flatten writes one JSON document")
}

fn prims(json: &serde_json::Value) -> Vec<&serde_json::Value> {
    json["prims"].as_array().expect("prims").iter().collect()
}

#[test]
fn a_truncated_usda_is_refused() {
    refused("truncated.usda", Refused::Usd, "Unexpected end of tokens");
}

#[test]
fn a_garbled_usda_is_refused() {
    refused("garbled.usda", Refused::Usd, "failed to parse USDA layer");
}

#[test]
fn binary_garbage_named_usdc_is_refused() {
    refused("garbage.usdc", Refused::Usd, "bootstrap section corrupt");
}

#[test]
fn binary_garbage_named_usdz_is_refused() {
    refused("garbage.usdz", Refused::Usd, "invalid Zip archive");
}

#[test]
fn a_valid_zip_of_garbage_is_refused() {
    refused(
        "zip_of_garbage.usdz",
        Refused::Usd,
        "bootstrap section corrupt",
    );
}

#[test]
fn flat_json_of_the_wrong_types_is_refused_naming_the_prim() {
    refused(
        "wrong_types.scene.json",
        Refused::Format,
        "prims[0]: no `path` string",
    );
}

#[test]
fn flat_json_without_prims_is_refused() {
    refused(
        "missing_prims.scene.json",
        Refused::Format,
        "no `prims` list",
    );
}

#[test]
fn duplicate_paths_are_refused() {
    refused(
        "duplicate_paths.scene.json",
        Refused::Format,
        "/A appears twice",
    );
}

#[test]
fn a_parent_index_pointing_forward_is_refused() {
    refused(
        "parent_forward.scene.json",
        Refused::Format,
        "parent_index Some(1) does not point back to its parent",
    );
}

#[test]
fn a_parent_index_out_of_range_is_refused() {
    refused(
        "parent_out_of_range.scene.json",
        Refused::Format,
        "parent_index Some(7) does not point back to its parent",
    );
}

#[test]
fn a_mesh_whose_indices_and_primvars_disagree_loads_with_warnings() {
    let json = loads_with_warnings(
        "bad_mesh.usda",
        &[
            ("/Bad", "face vertex index 9 is out of range for 3 points"),
            (
                "/Bad",
                "primvar displayColor has 2 vertex values, the mesh needs 3",
            ),
        ],
    );
    assert_eq!(prims(&json).len(), 1, "the mesh is kept as authored");
}

#[test]
fn a_reference_cycle_between_layers_loads_with_a_composition_warning() {
    let json = loads_with_warnings("cycle_a.usda", &[("/", "composition arc cycle at /A")]);
    assert_eq!(prims(&json)[0]["path"], "/A");
}

#[test]
fn a_missing_sublayer_loads_with_a_composition_warning() {
    let json = loads_with_warnings(
        "missing_sublayer.usda",
        &[("/", "unresolved sublayer @./no_such_layer.usda@")],
    );
    assert_eq!(prims(&json)[0]["path"], "/World");
}

#[test]
fn a_prim_name_usd_rejects_is_left_out_with_a_warning() {
    // USD refuses the file ("'Wor ld!' is not a valid prim name"); openusd reads it, and the
    // prim, whose path is not a prim path, is left out.
    let json = loads_with_warnings(
        "odd_name.usda",
        &[("/", "prim path \"/Wor ld!\" is not modelled")],
    );
    assert!(prims(&json).is_empty());
}

#[test]
fn a_material_bound_to_itself_and_a_binding_to_nothing_resolve_as_usd_does() {
    // As USD 26.11's ComputeBoundMaterial: the material binds itself, and a binding to a prim
    // that does not exist binds nothing.
    let json = loads_with_warnings("self_and_missing_binding.usda", &[]);
    let bound = |path: &str| {
        prims(&json)
            .into_iter()
            .find(|p| p["path"] == path)
            .map(|p| p["bound_material"]["allPurpose"].clone())
    };
    assert_eq!(bound("/Self"), Some(serde_json::json!("/Self")));
    assert_eq!(bound("/Lost"), Some(serde_json::Value::Null));
}

#[test]
fn a_hierarchy_100000_deep_is_refused_before_it_is_read() {
    let file = std::env::temp_dir().join(format!("hydra-emu-deep-{}.usda", std::process::id()));
    let depth = 100_000;
    let mut text = String::from("#usda 1.0\n");
    for level in 0..depth {
        text.push_str(&format!("def \"P{level}\" {{\n"));
    }
    text.push_str(&"}\n".repeat(depth));
    std::fs::write(&file, text).expect("temp file");
    let output = Command::new(env!("CARGO_BIN_EXE_hydra-emu"))
        .arg("flatten")
        .arg(&file)
        .output()
        .expect("the binary runs");
    std::fs::remove_file(&file).ok();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("100000 levels deep"), "{stderr}");
}

#[test]
fn non_finite_numbers_load_and_flow_through_as_usd_computes_them() {
    // USD accepts NaN and infinity in matrices and points and composes them by IEEE
    // arithmetic; so does the store (no warning: the values are what the file says), and the
    // JSON writes them as "nan", "inf" and "-inf".
    let json = loads_with_warnings("non_finite.scene.json", &[]);
    let world = |path: &str| {
        prims(&json)
            .into_iter()
            .find(|p| p["path"] == path)
            .map(|p| p["world"].clone())
            .expect("the prim")
    };
    let root = world("/World");
    assert_eq!(
        (&root[0], &root[5], &root[10], &root[15]),
        (
            &serde_json::json!("nan"),
            &serde_json::json!("inf"),
            &serde_json::json!("-inf"),
            &serde_json::json!(1.0)
        )
    );
    // NaN times the child's zeros is NaN: the child's whole 3x3 and translation.
    let child = world("/World/Mesh");
    for k in [0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14] {
        assert_eq!(child[k], "nan", "entry {k}");
    }
}
