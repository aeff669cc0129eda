//! `hydra-emu`, the command line of hydra-emu: `demo` runs a built-in scene through the whole
//! mixed pipeline and shows what each edit does at every stage; `translate` shows the other side
//! of the dirty-bits ↔ locators translation; `inspect` and `flatten` read a scene file; `replay` prints a scenario's transcript; `render` draws a scene file to a PNG; `bench` measures the speed / accuracy report. Errors
//! are one line on stderr and exit code 2.
//!
//! ```text
//! cargo run --release -- demo
//! cargo run --release -- translate --prim-type mesh --bits DirtyPoints,DirtyTransform
//! ```

mod bench;
mod demo;
mod error;
mod flatten;
mod inspect;
mod memory;
mod render;
mod replay;
mod scene;
mod translate;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Hydra-style scene delegation with legacy emulation, on the command line.
#[derive(Debug, Parser)]
#[command(name = "hydra-emu", version, about)]
struct Cli {
    /// Turn on tracing spans on stderr (`RUST_LOG` selects them too).
    #[arg(short, long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the built-in scene through the pipeline and print what each scripted edit does:
    /// bits in, notices at each stage, bits out, re-synced prims; exit 1 if an update was lost.
    Demo,
    /// Translate dirty bits to locators or locators to dirty bits, for one prim type.
    Translate(translate::Args),
    /// Show a scene file's scene index at one stage of the pipeline, with its data sources.
    Inspect(inspect::Args),
    /// Print a scene file's flattened results (world matrices, visibility, purpose, bound
    /// materials) as JSON.
    Flatten(flatten::Args),
    /// Replay a scenario file (a scene and its edits) and print the transcript of notices per
    /// stage and bits per synced prim: the way to snapshot-test translated notices.
    Replay(replay::Args),
    /// Sync a scene file into the reference render delegate and rasterize it to a PNG.
    Render(render::Args),
    /// Measure the speed / accuracy report: emulated against direct, native and the
    /// standard chain, scaling, translation throughput.
    Bench(bench::Args),
    /// Run one way of the bench in this process and print its peak resident set (used by
    /// `bench`).
    #[command(hide = true)]
    BenchMemory(memory::Args),
}

fn main() -> ExitCode {
    // A panic of openusd's is a load error, printed as this command's one line.
    hydra::scene_io::usd::quiet_reader_panics();
    let cli = Cli::parse();
    if cli.verbose || std::env::var_os("RUST_LOG").is_some() {
        let filter = tracing_subscriber::EnvFilter::try_from_default_env()
            .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("debug"));
        tracing_subscriber::fmt()
            .with_env_filter(filter)
            .with_writer(std::io::stderr)
            .init();
    }
    let mut stdout = std::io::stdout().lock();
    let result = match &cli.command {
        Command::Demo => demo::run(&mut stdout).map(|outcome| {
            if outcome.lost > 0 {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }),
        Command::Translate(args) => translate::run(args, &mut stdout).map(|()| ExitCode::SUCCESS),
        Command::Inspect(args) => inspect::run(args, &mut stdout).map(|()| ExitCode::SUCCESS),
        Command::Flatten(args) => flatten::run(args, &mut stdout).map(|()| ExitCode::SUCCESS),
        Command::Replay(args) => replay::run(args, &mut stdout).map(|()| ExitCode::SUCCESS),
        Command::Render(args) => render::run(args, &mut stdout).map(|()| ExitCode::SUCCESS),
        Command::Bench(args) => bench::run(args, &mut stdout).map(|()| ExitCode::SUCCESS),
        Command::BenchMemory(args) => memory::run(args, &mut stdout).map(|()| ExitCode::SUCCESS),
    };
    let _ = stdout.flush();
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("hydra-emu: {error}");
            ExitCode::from(2)
        }
    }
}
