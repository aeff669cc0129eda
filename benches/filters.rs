//! Benchmarks of the standard filters, reporting the ratios the filter issue asks for, each
//! measured within this one run (machines are noisy; compare ratios, not lone times).
//!
//! Run: `cargo bench --bench filters` (add `-- --quick` for smaller repeat counts).
//!
//! - flattening every prim of a wide 10k-prim scene and of a 1000-deep chain (cold cache):
//!   per-prim cost, deep / wide ratio, f64 / f32 ratio, and the ratio to the 11.8 ns/prim floor
//!   of `numerics-and-floors.md`;
//! - an xform edit at the root of N fully cached prims, N from 12.6k to 404k: the cost per
//!   entry, and T(2N) / T(N) (see `root_edit_report` for the sizes);
//! - an xform edit on one leaf of a 10k and of a 1M prim scene: the cost ratio;
//! - a 10k-entry Dirtied batch through 8 pass-through filters: entry-filter steps per second;
//! - dependency forwarding: removing 5k and 10k dependents: T(10k) / T(5k).

use hydra::bench::filters::{
    Read, chain_scene, dependents_removal, flatten_all, input_reads, leaf_edit, local_reads,
    pass_through_chain, root_edit, warm_reads, wide_scene,
};
use hydra::core::filters::flattening::Precision;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let run = |name: &str| only.as_deref().is_none_or(|o| o == name);
    let repeats = if quick { 3 } else { 9 };
    const FLOOR_NS: f64 = 11.8;
    if run("flatten") {
        flatten_report(repeats, FLOOR_NS);
    }
    if run("root-edit") {
        root_edit_report(repeats);
    }
    if run("leaf-edit") {
        leaf_edit_report(quick);
    }
    if run("pass-through") {
        let steps = pass_through_chain(10_000, 8, repeats);
        println!(
            "10k-entry Dirtied batch through 8 pass-through filters: {:.1} M entry-filter steps/s   (bar: at least 10 M)",
            steps / 1e6
        );
    }
    if run("dependencies") {
        let remove_5k = dependents_removal(5_000, repeats);
        let remove_10k = dependents_removal(10_000, repeats);
        println!(
            "dependency forwarding, removing dependents: 5k {:.2} ms, 10k {:.2} ms, T(10k)/T(5k) = {:.2}   (linear: about 2)",
            remove_5k / 1e6,
            remove_10k / 1e6,
            remove_10k / remove_5k
        );
    }
}

fn flatten_report(repeats: usize, floor_ns: f64) {
    let (wide, wide_paths) = wide_scene(100, 100);
    let (deep, deep_paths) = chain_scene(1000);
    let wide_f64 = flatten_all(&wide, &wide_paths, Precision::F64, Read::View, repeats);
    let wide_f32 = flatten_all(&wide, &wide_paths, Precision::F32, Read::View, repeats);
    let deep_f64 = flatten_all(&deep, &deep_paths, Precision::F64, Read::View, repeats * 4);
    let deep_f32 = flatten_all(&deep, &deep_paths, Precision::F32, Read::View, repeats * 4);
    println!("flatten, cold cache, every prim read once (ns per prim):");
    println!(
        "  wide {} prims   f64 {wide_f64:8.1}   f32 {wide_f32:8.1}   f64/f32 {:.2}",
        wide_paths.len(),
        wide_f64 / wide_f32
    );
    println!(
        "  chain {} deep   f64 {deep_f64:8.1}   f32 {deep_f32:8.1}   f64/f32 {:.2}",
        deep_paths.len(),
        deep_f64 / deep_f32
    );
    println!(
        "  deep/wide per prim (f64): {:.2}   (bar: at most 2)",
        deep_f64 / wide_f64
    );
    let warm = warm_reads(&wide, &wide_paths, repeats);
    let lookup = input_reads(&wide, &wide_paths, repeats);
    let local = local_reads(&wide, &wide_paths, Read::View, repeats);
    println!(
        "  wide, cached re-read: {warm:.1} ns per prim; the input's own prim() lookup: {lookup:.1} ns per prim"
    );
    println!(
        "  reading each local matrix from the input, no flattening: {local:.1} ns per prim ({:.1}x the floor); cold flatten = {:.1}x that",
        local / floor_ns,
        wide_f64 / local
    );
    println!(
        "  over the {floor_ns} ns/prim floor: wide {:.1}x, deep {:.1}x   (bar: within 10x)",
        wide_f64 / floor_ns,
        deep_f64 / floor_ns
    );
}

/// The root edit at sizes from 12.6k to 404k prims. The cost per entry steps up between about
/// 25k and 200k prims (the flattening cache and the notice vector outgrow the CPU caches, and
/// past glibc's 32 MB mmap threshold every notice vector is fresh, page-faulted memory) and is
/// flat on either side; the linearity ratio is taken on the flat large side (the last two
/// sizes), so that it measures the algorithm, not that step.
fn root_edit_report(repeats: usize) {
    println!("root xform edit, all cached (ns per entry sent):");
    let runs: Vec<(f64, u64)> = [125, 250, 500, 1000, 2000, 4000]
        .into_iter()
        .map(|groups| root_edit(groups, 100, repeats))
        .collect();
    for &(t, sent) in &runs {
        println!(
            "  N = {sent:>7}: {t:12.0} ns, {:6.1} ns per entry",
            t / sent as f64
        );
    }
    let ratio = |small: usize| runs[small + 1].0 / runs[small].0;
    println!(
        "  T(2N)/T(N) at N = {}: {:.2}   (bar: 1.6 to 2.4); at N = {}: {:.2}",
        runs[4].1,
        ratio(4),
        runs[0].1,
        ratio(0)
    );
}

fn leaf_edit_report(quick: bool) {
    let edits = if quick { 2_000 } else { 20_000 };
    let leaf_small = leaf_edit(100, 100, edits);
    let leaf_large = if quick {
        leaf_edit(200, 500, edits)
    } else {
        leaf_edit(1000, 1000, edits)
    };
    let large_n = if quick {
        200 * 501 + 1
    } else {
        1000 * 1001 + 1
    };
    println!("leaf xform edit + re-read, all cached (ns per edit):");
    println!(
        "  {} prims: {leaf_small:8.0}   {large_n} prims: {leaf_large:8.0}   ratio {:.2}   (bar: at most 1.5)",
        100 * 101 + 1,
        leaf_large / leaf_small
    );
}
