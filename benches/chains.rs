//! One way through the pipeline at a time, for a profiler: emulation off (direct), the minimal
//! chain (frontend straight to backend) and the standard chain (merging, flattening, dependency
//! forwarding), each a full run of `hydra::bench::sync::run` (populate, first sync, mark all,
//! sync all, edits). `hydra-emu bench` reports the same comparisons; this target runs one way
//! alone so that a tool such as callgrind or dhat sees only it.
//!
//! Run: `cargo bench --bench chains -- [--way direct|minimal|standard] [--cubes N]` (the two
//! chains and 20,000 cubes by default); under a profiler, e.g. `RAYON_NUM_THREADS=1 valgrind
//! --tool=callgrind target/release/deps/chains-* --way standard`.

use hydra::bench::cubes::paths;
use hydra::bench::sync::{Way, run};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let cubes: usize = value("--cubes")
        .and_then(|n| n.parse().ok())
        .unwrap_or(20_000);
    let ways: Vec<(&str, Way)> = match value("--way").as_deref() {
        Some("minimal") => vec![("minimal", Way::Emulated)],
        Some("standard") => vec![("standard", Way::Standard)],
        Some("direct") => vec![("direct", Way::Direct)],
        _ => vec![("minimal", Way::Emulated), ("standard", Way::Standard)],
    };
    let ids = paths(cubes);
    println!("{cubes} cubes, one run per way, ns per prim:");
    println!("{:>10} {:>10} {:>11}", "way", "populate", "first sync");
    for (name, way) in ways {
        let result = run(way, &ids);
        let per = |d: std::time::Duration| d.as_nanos() as f64 / cubes as f64;
        println!(
            "{name:>10} {:>10.0} {:>11.0}",
            per(result.populate),
            per(result.first_sync)
        );
    }
}
