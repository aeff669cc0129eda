//! The `hydra-emu` binary, run as a user runs it: exit codes, output, and one clear line on
//! stderr for every bad input (never a panic, exit code 101).

use std::process::{Command, Output};

fn hydra_emu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hydra-emu"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A PNG the binary wrote, decoded.
fn decode(file: &std::path::Path) -> hydra::backend::raster::Image {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(file).expect("the PNG was written"),
    ));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut rgba = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut rgba).expect("one frame");
    hydra::backend::raster::Image {
        width: info.width,
        height: info.height,
        rgba,
    }
}

#[test]
fn the_demo_loses_no_update_and_says_so_last() {
    let output = hydra_emu(&["demo"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    let last = text.lines().last().unwrap_or_default();
    assert_eq!(last, "demo: 8 edits, 10 prims re-synced, 0 lost updates");
    insta::assert_snapshot!("demo", text);
}

#[test]
fn translate_goes_both_ways_with_hydras_names() {
    let output = hydra_emu(&[
        "translate",
        "--prim-type",
        "mesh",
        "--bits",
        "DirtyPoints,DirtyTransform",
    ]);
    assert_eq!(output.status.code(), Some(0));
    assert_eq!(stdout(&output), "primvars/points\nxform\n");
    let output = hydra_emu(&[
        "translate",
        "--prim-type",
        "mesh",
        "--locators",
        "primvars/points,xform",
    ]);
    assert_eq!(stdout(&output), "DirtyPoints\nDirtyTransform\n");
    // The class is looked up: a camera's bit 1 is DirtyParams.
    let output = hydra_emu(&[
        "translate",
        "--prim-type",
        "camera",
        "--bits",
        "DirtyParams",
    ]);
    assert_eq!(stdout(&output), "camera\n");
    let output = hydra_emu(&[
        "translate",
        "--prim-type",
        "renderSettings",
        "--locators",
        "renderSettings/active",
    ]);
    assert_eq!(stdout(&output), "DirtyActive\n");
    // Bits no schema locator carries travel as __dirtyBits/bit<N>.
    let output = hydra_emu(&[
        "translate",
        "--prim-type",
        "mesh",
        "--bits",
        "Custom(1<<27)",
    ]);
    assert_eq!(stdout(&output), "__dirtyBits/bit27\n");
}

#[test]
fn bad_input_is_one_line_and_exit_code_2() {
    for (args, expected) in [
        (
            &["translate", "--prim-type", "nope", "--bits", "DirtyPoints"][..],
            "unknown prim type \"nope\"",
        ),
        (
            &["translate", "--prim-type", "mesh", "--bits", "DirtyNope"][..],
            "unknown bit \"DirtyNope\" for mesh",
        ),
        (
            &["translate", "--prim-type", "mesh", "--locators", "a//b"][..],
            "bad locator \"a//b\"",
        ),
    ] {
        let output = hydra_emu(args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let error = stderr(&output);
        assert_eq!(error.lines().count(), 1, "{args:?}: {error}");
        assert!(error.contains(expected), "{args:?}: {error}");
        assert!(stdout(&output).is_empty(), "{args:?}: nothing on stdout");
    }
    // Argument errors are clap's, with its exit code 2 too; never a panic.
    for args in [
        &["translate", "--prim-type", "mesh"][..],
        &["no-such-command"][..],
    ] {
        let output = hydra_emu(args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
    }
}

fn oracle(file: &str) -> String {
    format!(
        "{}/../../tests/data/oracle/{file}",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).expect("one JSON document")
}

#[test]
fn flatten_prints_usds_results_both_ways() {
    for (file, via) in [
        ("c_extreme.scene.json", "native"),
        ("c_extreme.scene.json", "legacy"),
        ("c_extreme.usda", "native"),
        ("c_extreme.usda", "legacy"),
    ] {
        let output = hydra_emu(&["flatten", &oracle(file), "--via", via]);
        assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
        let document = json(&stdout(&output));
        assert_eq!(document["format"], "hydra-emu-flatten/1");
        let reference = json(&std::fs::read_to_string(oracle("c_extreme.ref.json")).unwrap());
        let expected: std::collections::HashMap<&str, &serde_json::Value> = reference["prims"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p["path"].as_str().unwrap(), &p["world"]))
            .collect();
        let prims = document["prims"].as_array().unwrap();
        assert!(!prims.is_empty());
        for prim in prims {
            let path = prim["path"].as_str().unwrap();
            // Shortest round-trip decimals and "nan"/"inf" strings: the same text as USD's.
            assert_eq!(&prim["world"], expected[path], "{file} {via} {path}");
        }
    }
    let output = hydra_emu(&["flatten", &oracle("e_shading_vis_purpose.scene.json")]);
    let document = json(&stdout(&output));
    let coll = document["prims"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["path"] == "/Set/CollGroup/A")
        .unwrap();
    assert_eq!(coll["bound_material"]["allPurpose"], "/Looks/Coll");
}

#[test]
fn inspect_shows_a_stage_as_a_tree() {
    let file = oracle("d_timesampled.scene.json");
    let output = hydra_emu(&[
        "inspect",
        &file,
        "--stage",
        "flattened",
        "--prim",
        "/Anim/Rot",
        "--depth",
        "1",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(text.starts_with("/Anim/Rot ()\n"), "{text}");
    assert!(text.contains("/Anim/Rot/Cube (mesh)"));
    assert!(
        !text.contains("/Anim/Rot/Static/Cube"),
        "--depth 1 stops one level down"
    );
    assert!(
        text.contains("resetXformStack: true"),
        "flattened xforms are reset"
    );
    let output = hydra_emu(&["inspect", &file, "--json", "--prim", "/Anim/Vis"]);
    let document = json(&stdout(&output));
    assert_eq!(document["prims"][0]["path"], "/Anim/Vis");
    assert!(document["prims"][0]["data"]["xform"]["matrix"].is_string());
}

#[test]
fn file_errors_are_one_line_and_exit_code_2() {
    let dir = std::env::temp_dir().join(format!("hydra-emu-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let truncated = dir.join("truncated.json");
    std::fs::write(
        &truncated,
        r#"{"format": "hydra-oracle-scene/1", "prims": [{"#,
    )
    .unwrap();
    let truncated = truncated.to_string_lossy().into_owned();
    let obj = dir.join("scene.obj").to_string_lossy().into_owned();
    let broken = dir.join("broken.usda");
    std::fs::write(&broken, "#usda 1.0\ndef Xform \"A\" {\n float x = (1,\n").unwrap();
    let broken = broken.to_string_lossy().into_owned();
    for (args, expected) in [
        (vec!["flatten", "no/such/file.json"], "cannot read"),
        (vec!["flatten", truncated.as_str()], "not valid JSON"),
        (vec!["inspect", obj.as_str()], "unsupported scene file"),
        (vec!["inspect", broken.as_str()], "broken.usda"),
        (
            vec!["inspect", truncated.as_str(), "--prim", "no-slash"],
            "bad prim path",
        ),
    ] {
        let output = hydra_emu(&args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let error = stderr(&output);
        assert_eq!(error.lines().count(), 1, "{args:?}: {error}");
        assert!(error.contains(expected), "{args:?}: {error}");
        assert!(stdout(&output).is_empty(), "{args:?}: no partial document");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn replay_prints_the_scenario_transcript() {
    let file = format!(
        "{}/../../examples/scenarios/legacy_edits.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let output = hydra_emu(&["replay", &file, "--stage", "terminal"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(text.starts_with("## load\nterminal:\n"), "{text}");
    assert!(text.contains("## edit 1: legacy edit /World/Quad DirtyTransform\nterminal:\n  dirtied /World/Quad { xform }\nsynced /World/Quad DirtyTransform\n"), "{text}");
    let missing = hydra_emu(&["replay", "no/such/scenario.json"]);
    assert_eq!(missing.status.code(), Some(2));
    assert_eq!(stderr(&missing).lines().count(), 1);
}

#[test]
fn render_draws_the_synced_meshes_where_they_are() {
    let dir = std::env::temp_dir().join(format!("hydra-emu-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A unit quad left of the origin and a smaller one right of it, facing the camera.
    let scene = dir.join("quads.json");
    std::fs::write(
        &scene,
        r#"{"format": "hydra-oracle-scene/1", "prims": [
          {"path": "/Left", "type": "Mesh", "parent_index": -1, "xformable": true,
           "local": [1,0,0,0, 0,1,0,0, 0,0,1,0, -2,0,0,1],
           "mesh": {"points": [[-1,-1,0],[1,-1,0],[1,1,0],[-1,1,0]],
                    "face_vertex_counts": [4], "face_vertex_indices": [0,1,2,3]}},
          {"path": "/Right", "type": "Mesh", "parent_index": -1, "xformable": true,
           "local": [1,0,0,0, 0,1,0,0, 0,0,1,0, 2,0,0,1],
           "mesh": {"points": [[-0.5,-0.5,0],[0.5,-0.5,0],[0.5,0.5,0],[-0.5,0.5,0]],
                    "face_vertex_counts": [4], "face_vertex_indices": [0,1,2,3]}}]}"#,
    )
    .unwrap();
    let png_path = dir.join("quads.png");
    let output = hydra_emu(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        png_path.to_str().unwrap(),
        "--size",
        "120x60",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let image = decode(&png_path);
    assert_eq!((image.width, image.height), (120, 60));
    let at = |x: u32, y: u32| image.pixel(x, y);
    let background = [24, 24, 28, 255];
    assert_eq!(at(0, 0), background, "a corner is empty");
    assert_eq!(at(60, 30), background, "between the quads is empty");
    let left = at(25, 30);
    let right = at(95, 30);
    assert_ne!(left, background, "the left quad is drawn left of centre");
    assert_ne!(right, background, "the right quad is drawn right of centre");
    assert_eq!(at(95, 8), background, "the smaller quad is shorter");
    for (args, expected) in [
        (
            vec![
                "render",
                scene.to_str().unwrap(),
                "-o",
                png_path.to_str().unwrap(),
                "--camera",
                "/Nope",
            ],
            "no camera /Nope",
        ),
        (
            vec![
                "render",
                scene.to_str().unwrap(),
                "-o",
                png_path.to_str().unwrap(),
                "--size",
                "0x9",
            ],
            "bad image size",
        ),
    ] {
        let output = hydra_emu(&args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        assert!(stderr(&output).contains(expected), "{}", stderr(&output));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn render_shades_by_material_colour_and_display_color_and_culls_back_faces() {
    let dir = std::env::temp_dir().join(format!("hydra-emu-shade-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = format!(
        "{}/../../tests/data/scenes/shading.usda",
        env!("CARGO_MANIFEST_DIR")
    );
    let png_path = dir.join("shading.png");
    let output = hydra_emu(&[
        "render",
        &scene,
        "-o",
        png_path.to_str().unwrap(),
        "--camera",
        "/World/Cam",
        "--size",
        "320x240",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let image = decode(&png_path);
    let at = |x: u32, y: u32| {
        let [r, g, b, _] = image.pixel(x, y);
        [r, g, b].map(u32::from)
    };
    let dominant = |x: u32, y: u32, channel: usize, what: &str| {
        let rgb = at(x, y);
        let others = (0..3)
            .filter(|&c| c != channel)
            .map(|c| rgb[c])
            .max()
            .unwrap();
        assert!(rgb[channel] > 2 * others, "{what} at ({x}, {y}): {rgb:?}");
    };
    // The ball's material (Plastic) is red; the floor's (Green) is green.
    dominant(230, 128, 0, "the ball, by its material's diffuseColor");
    dominant(20, 158, 1, "the floor, by its material's diffuseColor");
    // The box's material takes its colour from a texture, so its displayColor shows: uniform,
    // red and blue faces. Its orientation is leftHanded while its faces wind as right-handed
    // ones, so the faces towards the camera are back faces, culled: the inner far face (red)
    // and the inner left face (blue) show through.
    dominant(105, 118, 0, "the box's inner far face");
    dominant(70, 118, 2, "the box's inner left face");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bench_refuses_a_thread_count_it_cannot_use() {
    let output = hydra_emu(&["bench", "--quick", "--threads", "0"]);
    assert_eq!(output.status.code(), Some(2));
    assert_eq!(stderr(&output).lines().count(), 1, "{}", stderr(&output));
    assert!(stderr(&output).contains("bad thread count 0"));
    assert!(stdout(&output).is_empty());
}

#[test]
fn bench_memory_reports_the_peak_resident_set_and_live_heap_of_one_way() {
    let output = hydra_emu(&["bench-memory", "--way", "emulated", "--prims", "200"]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let numbers: Vec<u64> = stdout(&output)
        .split_whitespace()
        .map(|n| n.parse().expect("a byte count"))
        .collect();
    assert_eq!(numbers.len(), 2, "{}", stdout(&output));
    // Peak RSS, then the live heap the way added: both present, the heap below the peak.
    assert!(numbers[0] > numbers[1] && numbers[1] > 0, "{numbers:?}");
}
