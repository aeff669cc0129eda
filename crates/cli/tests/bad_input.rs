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

/// A crate file whose compressed paths index past its path table (found by `cargo fuzz`):
/// openusd 0.6 panics reading it. The panic ends the reader's thread, the load says what
/// openusd said, and `hydra-emu` prints that one line, not the panic's message and backtrace.
#[test]
fn a_crate_file_openusd_panics_on_is_refused_in_one_line() {
    refused(
        "bad_path_index.usdc",
        Refused::Usd,
        "openusd panicked: index out of bounds",
    );
}

/// A crate file whose path table claims more paths than a buffer can hold (found by `cargo
/// fuzz`): the depth check sized its buffer by the claim and panicked on the main thread
/// (exit 101). It now sizes buffers by what the compressed block can expand to; the file goes
/// on to openusd, which panics on its reader's thread, and the load refuses it in one line.
#[test]
fn a_crate_file_claiming_more_paths_than_memory_is_refused_in_one_line() {
    refused(
        "huge_path_count.usdc",
        Refused::Usd,
        "openusd panicked: capacity overflow",
    );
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
fn a_prim_defined_twice_in_one_layer_is_refused() {
    // As USD's parser: "Duplicate prim 'Ball'".
    refused(
        "duplicate_prim.usda",
        Refused::Usd,
        "prim /World/Ball is defined twice",
    );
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

/// A JSON number or one of "nan", "inf", "-inf", as the flatten output and the reference
/// write them, compared bit for bit (NaN equal to NaN).
fn same_number(ours: &serde_json::Value, usd: &serde_json::Value) -> bool {
    let value = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) => s.parse::<f64>().ok(),
        other => other.as_f64(),
    };
    match (value(ours), value(usd)) {
        (Some(a), Some(b)) => a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
        _ => false,
    }
}

#[test]
fn non_finite_numbers_in_every_usd_field_compose_as_usd_composes_them() {
    // Every op kind with a NaN or an infinity (translate, rotate, scale, a matrix, a sample
    // between a finite and a NaN time sample), NaN and infinities in points, normals, extent,
    // primvars, camera, light and shader parameters. Worlds equal what Pixar's USD computes
    // (`make_refs.py`) at each time, both ways in; nothing warns, the render runs.
    let name = "non_finite.usda";
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(bad("non_finite.usda.ref.json")).expect("reference"),
    )
    .expect("reference JSON");
    for via in ["native", "legacy"] {
        for time in ["1.0", "1.5", "2.0"] {
            let output = Command::new(env!("CARGO_BIN_EXE_hydra-emu"))
                .args(["flatten", "--time", time, "--via", via])
                .arg(bad(name))
                .output()
                .expect("the binary runs");
            assert_eq!(output.status.code(), Some(0));
            assert!(output.stderr.is_empty(), "no warnings");
            let json: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
            let ours = prims(&json);
            // The legacy way inserts only the prims a render index keeps (mesh, camera,
            // light, material).
            assert_eq!(ours.len(), if via == "native" { 12 } else { 4 });
            for prim in ours {
                let path = prim["path"].as_str().expect("path");
                let usd = reference["worlds"][path][time].as_array().expect(path);
                let world = prim["world"].as_array().expect("world");
                assert!(
                    world.iter().zip(usd).all(|(a, b)| same_number(a, b)),
                    "{via} {path} at {time}: {world:?} against USD's {usd:?}"
                );
            }
        }
    }
    let scene = hydra::scene_io::load(&bad(name)).expect("loads");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let param = |path: &str, name: &str| {
        let prim = scene
            .prims()
            .iter()
            .find(|p| p.path.to_string() == path)
            .expect(path);
        let value = prim
            .params
            .iter()
            .find(|(n, _)| n.as_str() == name)
            .map(|(_, v)| v.clone())
            .expect(name);
        match value {
            hydra::core::value::Value::Float(x) => serde_json::json!(x.to_string().to_lowercase()),
            other => panic!("{path} {name}: {other:?}"),
        }
    };
    for (path, name) in [
        ("/World/Cam", "focalLength"),
        ("/World/Cam", "horizontalAperture"),
        ("/World/Light", "intensity"),
        ("/World/Light", "radius"),
    ] {
        assert!(
            same_number(&param(path, name), &reference["params"][name]),
            "{path} {name}"
        );
    }
    let mesh = scene
        .prims()
        .iter()
        .find(|p| p.path.to_string() == "/World/Mesh")
        .and_then(|p| p.mesh.as_ref())
        .expect("the mesh");
    assert!(mesh.points[0].x.is_nan() && mesh.points[1].y == f32::INFINITY);
    let png = std::env::temp_dir().join(format!("hydra-emu-nan-{}.png", std::process::id()));
    for camera in [None, Some("/World/Cam")] {
        let mut render = Command::new(env!("CARGO_BIN_EXE_hydra-emu"));
        render.arg("render").arg(bad(name)).arg("-o").arg(&png);
        if let Some(camera) = camera {
            render.args(["--camera", camera]);
        }
        let output = render.output().expect("the binary runs");
        assert_eq!(
            output.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    std::fs::remove_file(&png).ok();
}

#[test]
fn a_million_siblings_load_and_flatten() {
    // One parent with 1,000,000 children: nothing is quadratic in the number of siblings
    // (the suite's time bounds it) and every child is kept, in file order.
    let file = std::env::temp_dir().join(format!("hydra-emu-wide-{}.usda", std::process::id()));
    let count = 1_000_000;
    let mut text = String::from("#usda 1.0\ndef Xform \"World\"\n{\n");
    for k in 0..count - 1 {
        text.push_str(&format!("    def Xform \"P{k}\" {{}}\n"));
    }
    text.push_str(&format!(
        "    def Xform \"P{}\" {{\n        double3 xformOp:translate = (7, 0, 0)\n        uniform token[] xformOpOrder = [\"xformOp:translate\"]\n    }}\n",
        count - 1
    ));
    text.push_str("}\n");
    std::fs::write(&file, text).expect("temp file");
    let last = format!("/World/P{}", count - 1);
    let inspect = {
        let (file, last) = (file.clone(), last.clone());
        std::thread::spawn(move || {
            Command::new(env!("CARGO_BIN_EXE_hydra-emu"))
                .args(["inspect", "--stage", "flattened", "--prim", &last])
                .arg(&file)
                .output()
                .expect("the binary runs")
        })
    };
    let loaded = hydra::scene_io::load(&file);
    let output = inspect.join().expect("the inspect thread");
    std::fs::remove_file(&file).ok();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        stdout.contains(&last) && stdout.contains("7.0, 0.0, 0.0, 1.0]"),
        "{stdout}"
    );
    let scene = loaded.expect("loads");
    assert!(scene.warnings.is_empty(), "{:?}", &scene.warnings[..3]);
    let prims = scene.prims();
    assert_eq!(prims.len(), count + 1);
    assert_eq!(prims[count].path.to_string(), last);
    assert_eq!(prims[count].parent, Some(0));
    let world = scene.world(count, 0.0).expect("a world");
    assert_eq!(world.w_axis.x, 7.0);
}
