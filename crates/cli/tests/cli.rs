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
