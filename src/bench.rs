//! The speed / accuracy report behind `hydra-emu bench`: the headline comparisons, each
//! measured side by side in one process so that the ratios hold on a noisy machine.
//!
//! The scenario is the C++ peer's (cubes of 8 points and 6 quads, [`cubes`]); the baseline of
//! every emulation ratio is the porting kit's emulation switch turned off (a full render index
//! fed by the legacy delegate, not a bare loop). Every figure is the best of
//! [`Options::repeats`] runs, and says what it measured; the ways compared take turns, one run
//! of each per round, so that a slow spell of a shared machine falls on both. [`check`] runs the same code paths at
//! a tiny size and compares what each way synced, so `cargo test` keeps them honest without
//! timing anything.
//!
//! ```
//! let report = hydra::bench::run(&hydra::bench::Options::tiny(), &mut |_| {})?;
//! assert!(report.figure("emulated_over_direct_sync").is_some());
//! # Ok::<(), hydra::bench::BenchError>(())
//! ```

pub mod cubes;
pub mod filters;
pub mod peer;
pub mod plot;
pub mod precision;
pub mod scene_files;
pub mod sync;
pub mod translation;

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use hydra_core::filters::flattening::Precision;
use hydra_core::path::Path;

use filters::Read;
use sync::{Run, Way};

/// What to measure at which size.
#[derive(Clone, Debug)]
pub struct Options {
    /// Cubes of the main comparisons.
    pub prims: usize,
    /// Cubes of the scaling comparison (against `prims`).
    pub large: usize,
    /// Runs per figure; the best counts.
    pub repeats: usize,
    /// Sync threads of the main comparisons (one-thread figures are measured beside them).
    pub threads: usize,
    /// Rounds of the translation throughput.
    pub rounds: usize,
    /// Called before each run of the sync comparisons to hand what earlier runs freed back to
    /// the system (the CLI passes glibc's `malloc_trim`), so that every run, at every size,
    /// pays for its pages as a process's first populate does. Without it an allocator keeps a
    /// 100k run's freed memory for the next run but unmaps a 1M run's (its blocks are past the
    /// mapping threshold), and the scaling ratios would be measuring page faults.
    pub release_memory: Option<fn()>,
}

impl Options {
    /// The full report: 100k cubes, scaling to 1M, best of 5 (on a shared machine a best of 3
    /// still caught a slow spell on one side of a ratio now and then).
    pub fn full(threads: usize) -> Options {
        Options {
            prims: 100_000,
            large: 1_000_000,
            repeats: 5,
            threads,
            rounds: 200_000,
            release_memory: None,
        }
    }

    /// A quick report (under a minute on 2 cores): 50k cubes, scaling to 500k, best of 3.
    pub fn quick(threads: usize) -> Options {
        Options {
            prims: 50_000,
            large: 500_000,
            repeats: 3,
            threads,
            rounds: 50_000,
            release_memory: None,
        }
    }

    /// The code paths at a size that only checks they run (tests, doc examples).
    pub fn tiny() -> Options {
        Options {
            prims: 40,
            large: 80,
            repeats: 1,
            threads: 2,
            rounds: 10,
            release_memory: None,
        }
    }
}

/// One figure of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Its key (`emulated_over_direct_sync`).
    pub key: &'static str,
    /// Its value (a ratio, or a rate per second).
    pub value: f64,
    /// What was measured, with the absolute times behind a ratio.
    pub detail: String,
    /// The bar it is held to, if any.
    pub bar: Option<&'static str>,
}

/// The report: figures in a stable order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// The figures.
    pub figures: Vec<Figure>,
}

impl Report {
    /// The figure called `key`.
    pub fn figure(&self, key: &str) -> Option<&Figure> {
        self.figures.iter().find(|f| f.key == key)
    }

    /// The report as a table, one figure a line.
    pub fn table(&self) -> String {
        let width = self.figures.iter().map(|f| f.key.len()).max().unwrap_or(0);
        let mut out = String::new();
        for figure in &self.figures {
            let value = if figure.value >= 1e5 || (figure.value != 0.0 && figure.value.abs() < 1e-2)
            {
                format!("{:.3e}", figure.value)
            } else {
                format!("{:.2}", figure.value)
            };
            let bar = figure
                .bar
                .map(|b| format!("   (bar: {b})"))
                .unwrap_or_default();
            out.push_str(&format!(
                "{:width$}  {value:>10}  {}{bar}\n",
                figure.key, figure.detail
            ));
        }
        out
    }
}

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BenchError {
    /// A thread pool of the asked size could not be built.
    #[error("cannot start {threads} sync threads: {reason}")]
    Threads {
        /// The threads asked for.
        threads: usize,
        /// Why.
        reason: String,
    },
    /// The generated scene file could not be written.
    #[error("cannot write a scratch scene under {dir}: {reason}")]
    Scratch {
        /// The directory.
        dir: std::path::PathBuf,
        /// Why.
        reason: String,
    },
    /// The generated scene file did not load.
    #[error(transparent)]
    Load(#[from] hydra_scene_io::LoadError),
    /// Two ways synced different states: the figures would compare different work.
    #[error("the {a:?} and {b:?} ways synced different states")]
    Mismatch {
        /// One way.
        a: Way,
        /// The other.
        b: Way,
    },
}

fn pool(threads: usize) -> Result<rayon::ThreadPool, BenchError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|error| BenchError::Threads {
            threads,
            reason: error.to_string(),
        })
}

/// How many runs a best is taken of, and what runs before each ([`Options::release_memory`]).
#[derive(Clone, Copy)]
struct Runs {
    repeats: usize,
    release_memory: Option<fn()>,
}

/// The best of `runs.repeats` runs of `way` over `n` cubes on `pool`, by each phase separately.
fn best(way: Way, n: usize, runs: Runs, pool: &rayon::ThreadPool) -> Run {
    best_of_each(&[way], n, runs, pool)
        .pop()
        .expect("one way, one best")
}

/// The best of `runs.repeats` runs of each of `ways` over `n` cubes on `pool`, by each phase
/// separately, the ways taking turns (one run of each per round): a ratio of two ways then
/// compares runs made seconds apart, not minutes.
fn best_of_each(ways: &[Way], n: usize, runs: Runs, pool: &rayon::ThreadPool) -> Vec<Run> {
    let paths = cubes::paths(n);
    let mut best: Vec<Option<Run>> = ways.iter().map(|_| None).collect();
    for _ in 0..runs.repeats.max(1) {
        for (way, best) in ways.iter().zip(&mut best) {
            if let Some(release) = runs.release_memory {
                release();
            }
            let run = pool.install(|| sync::run(*way, &paths));
            *best = Some(match best.take() {
                None => run,
                Some(b) => Run {
                    populate: b.populate.min(run.populate),
                    first_sync: b.first_sync.min(run.first_sync),
                    mark_all: b.mark_all.min(run.mark_all),
                    sync_all: b.sync_all.min(run.sync_all),
                    one_edit: b.one_edit.min(run.one_edit),
                    synced: b.synced,
                },
            });
        }
    }
    best.into_iter()
        .map(|run| run.expect("at least one run"))
        .collect()
}

fn figure(key: &'static str, value: f64, detail: String, bar: Option<&'static str>) -> Figure {
    Figure {
        key,
        value,
        detail,
        bar,
    }
}

/// The emulated way's time over the direct way's for one phase of `n` cubes, with both per
/// prim after `what`.
fn emulated_over_direct(
    key: &'static str,
    what: String,
    (emulated, direct, n): (Duration, Duration, usize),
    bar: Option<&'static str>,
) -> Figure {
    one_over_another(
        key,
        what,
        ("emulated", emulated),
        ("direct", direct),
        n,
        bar,
    )
}

/// One way's time over another's for one phase of `n` cubes, both per prim (named, the
/// other first) after `what`.
fn one_over_another(
    key: &'static str,
    what: String,
    (name, time): (&str, Duration),
    (other_name, other): (&str, Duration),
    n: usize,
    bar: Option<&'static str>,
) -> Figure {
    figure(
        key,
        ratio(time, other),
        format!(
            "{what}: {other_name} {:.0} ns/prim, {name} {:.0} ns/prim",
            ns_per(other, n),
            ns_per(time, n)
        ),
        bar,
    )
}

fn threads_text(threads: usize) -> String {
    match threads {
        1 => "1 thread".to_owned(),
        _ => format!("{threads} sync threads"),
    }
}

fn ns_per(time: Duration, n: usize) -> f64 {
    time.as_secs_f64() * 1e9 / n.max(1) as f64
}

fn ratio(a: Duration, b: Duration) -> f64 {
    a.as_secs_f64() / b.as_secs_f64().max(1e-12)
}

/// What a render delegate holds, without its sync log (the ways sync in different orders).
fn state(run: &Run) -> &std::collections::BTreeMap<Path, peer::Pulled> {
    &run.synced
}

/// Runs every way at `n` cubes and checks they synced the same state.
pub fn check(n: usize) -> Result<(), BenchError> {
    let pool = pool(2)?;
    let runs: Vec<(Way, Run)> = [
        Way::Direct,
        Way::Emulated,
        Way::Native,
        Way::Standard,
        Way::Floor,
    ]
    .into_iter()
    .map(|way| {
        let once = Runs {
            repeats: 1,
            release_memory: None,
        };
        (way, best(way, n, once, &pool))
    })
    .collect();
    let (first, reference) = &runs[0];
    for (way, run) in &runs[1..] {
        if state(run) != state(reference) {
            return Err(BenchError::Mismatch { a: *first, b: *way });
        }
    }
    Ok(())
}

/// Measures the report; `progress` hears the name of each step before it runs.
pub fn run(options: &Options, progress: &mut dyn FnMut(&str)) -> Result<Report, BenchError> {
    let (n, repeats, threads) = (options.prims, options.repeats, options.threads.max(1));
    let runs = Runs {
        repeats,
        release_memory: options.release_memory,
    };
    let many = pool(threads)?;
    let one = pool(1)?;
    let mut figures = Vec::new();
    progress("direct, emulated, native and standard sync");
    let mut best_runs = best_of_each(
        &[Way::Direct, Way::Emulated, Way::Native, Way::Standard],
        n,
        runs,
        &many,
    )
    .into_iter();
    let mut next = || best_runs.next().expect("a run of each way");
    let (direct, emulated, native, standard) = (next(), next(), next(), next());
    for (way, run) in [(Way::Emulated, &emulated), (Way::Native, &native)] {
        if state(run) != state(&direct) {
            return Err(BenchError::Mismatch {
                a: Way::Direct,
                b: way,
            });
        }
    }
    let fresh = if options.release_memory.is_some() {
        ", every run into pages handed back to the system"
    } else {
        ""
    };
    let setting = format!("{n} cubes, best of {repeats}, {threads} sync threads");
    figures.push(emulated_over_direct(
        "emulated_over_direct_sync",
        format!("first sync, {setting}{fresh}"),
        (emulated.first_sync, direct.first_sync, n),
        Some("at most 2, aim 1.2"),
    ));
    progress("one-thread sync");
    let mut best_runs = best_of_each(&[Way::Direct, Way::Emulated], n, runs, &one).into_iter();
    let mut next = || best_runs.next().expect("a run of each way");
    let (direct_1, emulated_1) = (next(), next());
    figures.push(emulated_over_direct(
        "emulated_over_direct_sync_1thread",
        format!("first sync, {n} cubes, best of {repeats}, 1 thread{fresh}"),
        (emulated_1.first_sync, direct_1.first_sync, n),
        Some("at most 2, aim 1.2"),
    ));
    // The honest figure beside the two above: with freed memory handed back before each run,
    // both ways fault their pages in, a cost per prim that is a larger share of the direct
    // way's smaller time; a process that syncs again reuses what it freed instead. Without a
    // release hook the runs above are such runs already.
    progress("sync into kept memory");
    let kept = Runs {
        release_memory: None,
        ..runs
    };
    for (key, pool, threads, above) in [
        (
            "emulated_over_direct_sync_warm",
            &many,
            threads,
            (&direct, &emulated),
        ),
        (
            "emulated_over_direct_sync_1thread_warm",
            &one,
            1,
            (&direct_1, &emulated_1),
        ),
    ] {
        let (direct, emulated) = match options.release_memory {
            Some(_) => {
                let mut best_runs =
                    best_of_each(&[Way::Direct, Way::Emulated], n, kept, pool).into_iter();
                let mut next = || best_runs.next().expect("a run of each way");
                let (direct, emulated) = (next(), next());
                (direct.first_sync, emulated.first_sync)
            }
            None => (above.0.first_sync, above.1.first_sync),
        };
        figures.push(emulated_over_direct(
            key,
            format!(
                "first sync, {n} cubes, best of {repeats}, {}, each run into the memory the run before freed (nothing handed back)",
                threads_text(threads)
            ),
            (emulated, direct, n),
            None,
        ));
    }
    // How much of the one-thread figure is the legacy delegate's own work that any emulation
    // makes it do (the descriptors), and how much this emulation adds; into kept memory, as
    // the figure above.
    progress("the emulation's floor");
    let mut best_runs =
        best_of_each(&[Way::Direct, Way::Floor, Way::Emulated], n, kept, &one).into_iter();
    let mut next = || best_runs.next().expect("a run of each way");
    let (direct_kept, floor, emulated_kept) = (next(), next(), next());
    if state(&floor) != state(&direct_kept) {
        return Err(BenchError::Mismatch {
            a: Way::Direct,
            b: Way::Floor,
        });
    }
    let kept_setting = format!(
        "first sync, {n} cubes, best of {repeats}, 1 thread, each run into the memory the run before freed"
    );
    let floor_name = "direct with the render delegate also asking each mesh's primvar descriptors of the six interpolations (the legacy delegate's calls any emulation makes to serve a primvar)";
    figures.push(one_over_another(
        "floor_over_direct_sync_1thread_warm",
        kept_setting.clone(),
        (floor_name, floor.first_sync),
        ("direct", direct_kept.first_sync),
        n,
        None,
    ));
    figures.push(one_over_another(
        "emulated_over_floor_sync_1thread_warm",
        format!("{kept_setting}, what the emulation adds beyond those calls"),
        ("emulated", emulated_kept.first_sync),
        ("the floor", floor.first_sync),
        n,
        None,
    ));
    figures.push(figure(
        "native_over_direct_sync",
        ratio(native.first_sync, direct.first_sync),
        format!(
            "first sync, {setting}: native scene index into the backend {:.0} ns/prim",
            ns_per(native.first_sync, n)
        ),
        None,
    ));
    figures.push(emulated_over_direct(
        "populate_emulated_over_direct",
        format!("(a) insert {setting}"),
        (emulated.populate, direct.populate, n),
        Some("at most 1.5"),
    ));
    figures.push(emulated_over_direct(
        "mark_all_emulated_over_direct",
        format!("(c) mark all dirty, {setting}"),
        (emulated.mark_all, direct.mark_all, n),
        None,
    ));
    figures.push(emulated_over_direct(
        "sync_all_emulated_over_direct",
        format!("(c) sync all after mark all, {setting}"),
        (emulated.sync_all, direct.sync_all, n),
        None,
    ));
    figures.push(figure(
        "one_edit_emulated_over_direct",
        ratio(emulated.one_edit, direct.one_edit),
        format!(
            "(d) one transform edit and sync, mean of {}, {setting}: direct {:.2} us, emulated {:.2} us",
            sync::EDITS,
            direct.one_edit.as_secs_f64() * 1e6,
            emulated.one_edit.as_secs_f64() * 1e6
        ),
        None,
    ));
    if state(&standard) != state(&direct) {
        return Err(BenchError::Mismatch {
            a: Way::Direct,
            b: Way::Standard,
        });
    }
    figures.push(one_over_another(
        "standard_chain_over_minimal_sync",
        format!("first sync, {setting}"),
        (
            "through merging, flattening and dependency forwarding",
            standard.first_sync,
        ),
        ("frontend straight to backend", emulated.first_sync),
        n,
        Some("at most 1.5"),
    ));
    progress("scaling");
    let large = options.large;
    // Best of as many runs as the 100k figure it is divided by: a lone run against a best of
    // three reads the machine's noise as a scaling cost.
    // The direct path beside it says how much of the step is the machine's (a table and a
    // delegate ten times larger) and how much the emulation's.
    let mut at_large = best_of_each(&[Way::Direct, Way::Emulated], large, runs, &many).into_iter();
    let mut next = || at_large.next().expect("a run of each way");
    let (direct_large, emulated_large) = (next(), next());
    let scaling = |key, what: &str, phase: fn(&Run) -> Duration| {
        let (emulated_large, emulated) = (
            ns_per(phase(&emulated_large), large),
            ns_per(phase(&emulated), n),
        );
        let (direct_large, direct) = (
            ns_per(phase(&direct_large), large),
            ns_per(phase(&direct), n),
        );
        figure(
            key,
            emulated_large / emulated,
            format!(
                "emulated {what} per prim, {large} cubes over {n}, best of {repeats} each{fresh}: {emulated_large:.0} over {emulated:.0} ns/prim (direct: {direct_large:.0} over {direct:.0}, ratio {:.2})",
                direct_large / direct
            ),
            Some("at most 1.3"),
        )
    };
    figures.push(scaling("sync_1m_over_100k_per_prim", "first sync", |run| {
        run.first_sync
    }));
    // Scaling is judged on insert and flush too, not only the first sync: populate is both
    // (the inserts, then the batch's notices delivered to the back render index).
    figures.push(scaling(
        "populate_1m_over_100k_per_prim",
        "populate (insert and flush)",
        |run| run.populate,
    ));
    drop((emulated_large, direct_large));
    progress("flattening");
    let (wide, wide_paths) = filters::wide_scene(100, 100);
    let (deep, deep_paths) = filters::chain_scene(1000);
    let (wide_f64, local) =
        filters::flatten_beside_local_reads(&wide, &wide_paths, Read::View, repeats);
    let (by_reader, local_by_reader) =
        filters::flatten_beside_local_reads(&wide, &wide_paths, Read::Reader, repeats);
    let wide_f32 = filters::flatten_all(&wide, &wide_paths, Precision::F32, Read::View, repeats);
    let deep_f64 =
        filters::flatten_all(&deep, &deep_paths, Precision::F64, Read::View, repeats * 4);
    figures.push(figure(
        "flatten_deep_over_wide_per_prim",
        deep_f64 / wide_f64,
        format!(
            "cold flatten per prim, f64: 1000-deep chain {deep_f64:.0} ns over a wide scene of {} prims {wide_f64:.0} ns",
            wide_paths.len()
        ),
        Some("at most 2"),
    ));
    figures.push(figure(
        "flatten_over_input_read",
        wide_f64 / local,
        format!(
            "cold flatten per prim ({wide_f64:.0} ns) over reading each local matrix from the input ({local:.0} ns), wide scene"
        ),
        Some("at most 3, aim 2"),
    ));
    figures.push(figure(
        "flatten_over_input_read_by_reader",
        by_reader / local_by_reader,
        format!(
            "as flatten_over_input_read, both read through the schema's reader (XformSchema::read, no handle per level): cold flatten {by_reader:.0} ns over the input read {local_by_reader:.0} ns"
        ),
        Some("at most 3, aim 2"),
    ));
    drop((wide, deep));
    let (retained, retained_paths) = filters::wide_scene((n / 100).max(1), 100);
    let [lookup, view, reader] = filters::schema_reads(&retained, &retained_paths, repeats);
    drop(retained);
    figures.push(figure(
        "schema_read_over_lookup",
        reader / lookup,
        format!(
            "reading each local matrix of a retained scene of {} prims (transforms only) through the schema's reader ({reader:.0} ns) over the input's prim() lookup alone ({lookup:.0} ns); through the view (from_prim, matrix(), value) {view:.0} ns, {:.2} times the lookup; in turns, best of {repeats}",
            retained_paths.len(),
            view / lookup
        ),
        Some("at most 3, aim 2"),
    ));
    figures.push(figure(
        "flatten_f64_over_f32_time",
        wide_f64 / wide_f32,
        format!("cold flatten per prim, wide scene: f64 {wide_f64:.0} ns, f32 {wide_f32:.0} ns"),
        None,
    ));
    let deep_error = precision::max_relative_error(precision::chain(1000));
    figures.push(figure(
        "flatten_f32_max_rel_error",
        deep_error,
        "f32 flatten of a 1000-deep chain (0.3 degree rotations, 1.0005 scales): largest entry error relative to max(1, largest entry), against f64 (USD's result)".to_owned(),
        None,
    ));
    let far = precision::far_errors(1e6);
    figures.push(figure(
        "flatten_f32_max_rel_error_far",
        far.relative,
        format!(
            "f32 flatten of a prim 1 mm off a parent 1e6 from the origin: relative error {:.1e}, but {:.3} scene units of position error (the offset is 0.001); a camera-relative cast (f64, minus the camera, then f32) errs by {:.1e}",
            far.relative, far.absolute, far.camera_relative
        ),
        None,
    ));
    progress("edits");
    let groups = (n / 100).max(2);
    let (root_n, sent_n) = filters::root_edit(groups, 100, repeats);
    let (root_2n, sent_2n) = filters::root_edit(groups * 2, 100, repeats);
    figures.push(figure(
        "root_edit_2n_over_n",
        root_2n / root_n,
        format!(
            "root xform edit over cached prims: {sent_n} entries {:.1} ns each, {sent_2n} entries {:.1} ns each",
            root_n / sent_n.max(1) as f64,
            root_2n / sent_2n.max(1) as f64
        ),
        Some("1.6 to 2.4"),
    ));
    let (root_small, sent_small) = filters::root_edit((n / 800).max(2), 100, repeats);
    let (root_large, sent_large) = filters::root_edit((n / 25).max(4), 100, repeats);
    let per_small = root_small / sent_small.max(1) as f64;
    let per_large = root_large / sent_large.max(1) as f64;
    figures.push(figure(
        "root_edit_per_entry_large_over_small",
        per_large / per_small,
        format!(
            "root xform edit over cached prims, cost per entry sent: {sent_large} entries {per_large:.1} ns each over {sent_small} entries {per_small:.1} ns each"
        ),
        Some("at most 1.5"),
    ));
    let edits = (n / 5).clamp(10, 20_000);
    let leaf_small = filters::leaf_edit(100, 100, edits);
    let large_groups = (large / 1000).max(2);
    let leaf_large = filters::leaf_edit(large_groups, 1000, edits);
    figures.push(figure(
        "leaf_edit_1m_over_10k",
        leaf_large / leaf_small,
        format!(
            "leaf xform edit and re-read, best of 5 runs of {edits}: {} prims {leaf_large:.0} ns over 10101 prims {leaf_small:.0} ns",
            large_groups * 1001 + 1
        ),
        Some("at most 1.5"),
    ));
    let steps = filters::pass_through_chain(10_000, 8, repeats);
    figures.push(figure(
        "notice_entry_filter_steps_per_s",
        steps,
        "a 10k-entry dirtied batch through 8 pass-through filters, entry-filter steps per second (each filter hands the batch on whole, without touching its entries)"
            .to_owned(),
        Some("at least 1e7"),
    ));
    progress("scene files");
    // One directory per report, not per process: reports made at once in one process (the
    // tests run in parallel) would otherwise write, read and remove the same file.
    static REPORTS: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!(
        "hydra-emu-bench-{}-{}",
        std::process::id(),
        REPORTS.fetch_add(1, Ordering::Relaxed)
    ));
    let file = std::fs::create_dir_all(&dir)
        .and_then(|()| scene_files::write(&dir, "wide.usda", &scene_files::wide_scene()))
        .map_err(|error| BenchError::Scratch {
            dir: dir.clone(),
            reason: error.to_string(),
        })?;
    let loaded = (0..repeats.max(1))
        .map(|_| scene_files::load(&file))
        .collect::<Result<Vec<_>, _>>();
    std::fs::remove_dir_all(&dir).ok();
    let loaded = loaded?;
    let load_time = loaded.iter().map(|(_, t)| *t).min().unwrap_or_default();
    let scene = loaded[0].0.clone();
    let fastest = |legacy| {
        (0..repeats.max(1))
            .map(|_| scene_files::flatten(&scene, legacy))
            .min()
            .unwrap_or_default()
    };
    let (native_flatten, legacy_flatten) = (fastest(false), fastest(true));
    figures.push(figure(
        "usd_load_legacy_over_native",
        ratio(load_time + legacy_flatten, load_time + native_flatten),
        format!(
            "a generated USD scene of {} prims, load ({:.0} ms) plus a full flatten: the legacy way ({:.1} ms of flatten) over the native way ({:.1} ms)",
            scene.prims().len(),
            load_time.as_secs_f64() * 1e3,
            legacy_flatten.as_secs_f64() * 1e3,
            native_flatten.as_secs_f64() * 1e3
        ),
        None,
    ));
    progress("translation");
    let (to_locators, to_bits) = translation::throughput(options.rounds, repeats);
    figures.push(figure(
        "bits_to_locators_per_s",
        to_locators,
        "mesh bit sets of 1 to 6 bits translated to locator sets, per second".to_owned(),
        // Aims, not bars: the translator was asked to aim for these throughputs.
        Some("none, aim at least 2e7"),
    ));
    figures.push(figure(
        "locators_to_bits_per_s",
        to_bits,
        "mesh locator sets of 1 to 6 locators translated to bits, per second".to_owned(),
        Some("none, aim at least 1e7"),
    ));
    Ok(Report { figures })
}

/// The report's curves: first-sync cost per prim against scene size (1k to
/// [`Options::large`] by decades) for the direct, emulated and native ways, and f32's position
/// error against distance from the origin, with the camera-relative cast beside it.
pub fn plots(
    options: &Options,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<(&'static str, plot::Chart)>, BenchError> {
    let many = pool(options.threads.max(1))?;
    let mut sizes: Vec<usize> = std::iter::successors(Some(1_000usize), |s| s.checked_mul(10))
        .take_while(|&s| s <= options.large)
        .collect();
    if sizes.len() < 2 {
        sizes = vec![options.prims, options.large];
    }
    let mut curves = Vec::new();
    for (way, name) in [
        (Way::Direct, "direct (emulation off)"),
        (Way::Emulated, "emulated"),
        (Way::Native, "native"),
    ] {
        let mut points = Vec::new();
        for &n in &sizes {
            progress(&format!("{name}, {n} cubes"));
            let runs = Runs {
                repeats: if n >= 1_000_000 { 1 } else { options.repeats },
                release_memory: options.release_memory,
            };
            let run = best(way, n, runs, &many);
            points.push((n as f64, ns_per(run.first_sync, n)));
        }
        curves.push(plot::Series {
            name: name.to_owned(),
            points,
        });
    }
    let sync = plot::Chart {
        title: format!(
            "First sync per cube, {} sync threads, best of {}",
            options.threads, options.repeats
        ),
        x_label: "cubes".to_owned(),
        y_label: "ns per cube".to_owned(),
        log_x: true,
        log_y: false,
        series: curves,
    };
    let errors: Vec<(f64, precision::FarErrors)> = precision::distances()
        .into_iter()
        .map(|d| (d, precision::far_errors(d)))
        .collect();
    let error = plot::Chart {
        title: "Position error of a prim 1 mm off a distant parent".to_owned(),
        x_label: "distance from the origin (scene units)".to_owned(),
        y_label: "absolute error (scene units)".to_owned(),
        log_x: true,
        log_y: true,
        series: vec![
            plot::Series {
                name: "f32 flatten".to_owned(),
                points: errors.iter().map(|(d, e)| (*d, e.absolute)).collect(),
            },
            plot::Series {
                name: "camera-relative".to_owned(),
                points: errors
                    .iter()
                    .map(|(d, e)| (*d, e.camera_relative))
                    .collect(),
            },
        ],
    };
    Ok(vec![("sync_cost_per_prim", sync), ("f32_error", error)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_way_syncs_the_same_state() {
        check(60).expect("the same synced state");
    }

    #[test]
    fn the_report_has_every_figure_it_promises() {
        let report = run(&Options::tiny(), &mut |_| {}).expect("a report");
        for key in [
            "emulated_over_direct_sync",
            "emulated_over_direct_sync_1thread",
            "emulated_over_direct_sync_warm",
            "emulated_over_direct_sync_1thread_warm",
            "floor_over_direct_sync_1thread_warm",
            "emulated_over_floor_sync_1thread_warm",
            "native_over_direct_sync",
            "populate_emulated_over_direct",
            "mark_all_emulated_over_direct",
            "sync_all_emulated_over_direct",
            "one_edit_emulated_over_direct",
            "standard_chain_over_minimal_sync",
            "sync_1m_over_100k_per_prim",
            "populate_1m_over_100k_per_prim",
            "bits_to_locators_per_s",
            "locators_to_bits_per_s",
            "usd_load_legacy_over_native",
            "flatten_deep_over_wide_per_prim",
            "flatten_over_input_read",
            "flatten_over_input_read_by_reader",
            "schema_read_over_lookup",
            "flatten_f64_over_f32_time",
            "flatten_f32_max_rel_error",
            "flatten_f32_max_rel_error_far",
            "root_edit_2n_over_n",
            "root_edit_per_entry_large_over_small",
            "leaf_edit_1m_over_10k",
            "notice_entry_filter_steps_per_s",
        ] {
            let figure = report.figure(key).unwrap_or_else(|| panic!("{key}"));
            assert!(
                figure.value.is_finite() && figure.value > 0.0,
                "{key}: {}",
                figure.value
            );
        }
        assert_eq!(report.table().lines().count(), report.figures.len());
    }

    #[test]
    fn memory_is_released_before_every_trimmed_run_and_no_warm_one() {
        use hydra_core::sync::{AtomicU64, Ordering};
        static RELEASED: AtomicU64 = AtomicU64::new(0);
        fn count() {
            RELEASED.fetch_add(1, Ordering::Relaxed);
        }
        let runs = Runs {
            repeats: 3,
            release_memory: Some(count),
        };
        let pool = pool(1).expect("a pool");
        best_of_each(&[Way::Direct, Way::Emulated], 20, runs, &pool);
        assert_eq!(RELEASED.swap(0, Ordering::Relaxed), 6);
        let options = Options {
            release_memory: Some(count),
            ..Options::tiny()
        };
        let report = run(&options, &mut |_| {}).expect("a report");
        for key in [
            "emulated_over_direct_sync_warm",
            "emulated_over_direct_sync_1thread_warm",
        ] {
            let figure = report.figure(key).unwrap_or_else(|| panic!("{key}"));
            assert!(figure.detail.contains("nothing handed back"), "{key}");
        }
        // One repeat each of the trimmed comparisons: four ways on two threads, two on one,
        // two at the large size; the warm runs call nothing.
        assert_eq!(RELEASED.load(Ordering::Relaxed), 8);
    }

    #[test]
    fn the_plots_draw_every_curve() {
        let charts = plots(&Options::tiny(), &mut |_| {}).expect("plots");
        assert_eq!(charts.len(), 2);
        let (_, sync) = &charts[0];
        assert_eq!(sync.series.len(), 3);
        assert!(sync.series.iter().all(|s| s.points.len() == 2));
        let (_, error) = &charts[1];
        // f32 loses the whole millimetre far out (1e7); the camera-relative cast keeps it.
        let far = |series: usize| error.series[series].points.last().expect("a point").1;
        assert!(far(0) > 0.0009 && far(1) < 1e-9, "{} {}", far(0), far(1));
    }
}
