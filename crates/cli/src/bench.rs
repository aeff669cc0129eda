//! `hydra-emu bench`: the speed / accuracy report ([`hydra::bench`]), as a table or one JSON
//! object (each figure's key with its value, and `details` with what each measured), plus the
//! peak memory of the direct and emulated ways, each measured in a child process
//! ([`crate::memory`]).

use std::io::Write;

use clap::Args as ClapArgs;

use crate::error::CliError;
use crate::memory::{self, WayArg};
use crate::scene::progress;

/// The arguments of `bench`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Smaller sizes (50k cubes, scaling to 500k): under a minute on 2 cores, same ratios.
    #[arg(long)]
    quick: bool,
    /// One JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Sync threads of the main comparisons (one-thread figures are measured beside them).
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Also write the curves as SVG charts into this directory (cost per prim against size,
    /// f32 error against distance).
    #[arg(long)]
    plots: Option<std::path::PathBuf>,
}

/// Measures the report and writes it to `out`.
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    if args.threads == 0 || args.threads > 1024 {
        return Err(CliError::BadThreads {
            threads: args.threads,
        });
    }
    let mut options = if args.quick {
        hydra::bench::Options::quick(args.threads)
    } else {
        hydra::bench::Options::full(args.threads)
    };
    options.release_memory = memory::release_freed();
    let bar = progress("measuring".to_owned());
    let mut report = hydra::bench::run(&options, &mut |step| bar.set_message(step.to_owned()))?;
    bar.set_message("over-invalidation".to_owned());
    let demo = crate::demo::run(&mut std::io::sink())?;
    let (extra, needed, missing) = demo.invalidation.iter().fold((0, 0, 0), |(e, n, m), edit| {
        (e + edit.extra, n + edit.needed, m + edit.missing)
    });
    let per_kind: Vec<String> = demo
        .invalidation
        .iter()
        .map(|edit| format!("{} {}/{}", edit.kind, edit.extra, edit.needed))
        .collect();
    report.figures.push(hydra::bench::Figure {
        key: "over_invalidation",
        value: extra as f64 / needed.max(1) as f64,
        detail: format!(
            "over the demo's edits, prims re-synced and bits delivered beyond what each needed, over what it needed (0 is exact; {missing} needed bits missing): {}",
            per_kind.join(", ")
        ),
        bar: None,
    });
    bar.set_message("peak memory".to_owned());
    let n = options.prims;
    if let (Some((direct_rss, direct_heap)), Some((emulated_rss, emulated_heap))) = (
        memory::measure(WayArg::Direct, n),
        memory::measure(WayArg::Emulated, n),
    ) {
        let mib = |bytes: u64| bytes as f64 / (1024.0 * 1024.0);
        let per_prim = |a: u64, b: u64| (a as f64 - b as f64) / n as f64;
        report.figures.push(hydra::bench::Figure {
            key: "shim_bytes_per_prim",
            value: per_prim(emulated_heap, direct_heap),
            detail: format!(
                "live heap after the first sync of {n} cubes, each way in a process of its own: direct {:.1} MiB, emulated {:.1} MiB",
                mib(direct_heap),
                mib(emulated_heap)
            ),
            bar: Some("at most 256, aim 128"),
        });
        report.figures.push(hydra::bench::Figure {
            key: "shim_peak_rss_bytes_per_prim",
            value: per_prim(emulated_rss, direct_rss),
            detail: format!(
                "peak RSS through populate, first sync, mark all and sync all: direct {:.1} MiB, emulated {:.1} MiB (the C++ peer: 540 B/prim)",
                mib(direct_rss),
                mib(emulated_rss)
            ),
            bar: None,
        });
        report.figures.push(hydra::bench::Figure {
            key: "peak_rss_emulated_over_direct",
            value: emulated_rss as f64 / direct_rss as f64,
            detail: format!(
                "peak RSS, {n} cubes: direct {:.1} MiB, emulated {:.1} MiB",
                mib(direct_rss),
                mib(emulated_rss)
            ),
            bar: None,
        });
    }
    if let Some(dir) = &args.plots {
        let charts = hydra::bench::plots(&options, &mut |step| bar.set_message(step.to_owned()))?;
        let write_error = |file: std::path::PathBuf, source| CliError::Write { file, source };
        std::fs::create_dir_all(dir).map_err(|source| write_error(dir.clone(), source))?;
        for (name, chart) in charts {
            let file = dir.join(format!("{name}.svg"));
            std::fs::write(&file, chart.svg())
                .map_err(|source| write_error(file.clone(), source))?;
        }
    }
    bar.finish_and_clear();
    if args.json {
        let mut object = serde_json::Map::new();
        let mut details = serde_json::Map::new();
        for figure in &report.figures {
            object.insert(figure.key.to_owned(), serde_json::json!(figure.value));
            details.insert(figure.key.to_owned(), serde_json::json!(figure.detail));
        }
        object.insert("details".to_owned(), details.into());
        writeln!(out, "{}", serde_json::Value::Object(object))?;
    } else {
        write!(out, "{}", report.table())?;
    }
    Ok(())
}
