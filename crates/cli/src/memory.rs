//! Peak memory of one way through the pipeline, measured in a process of its own: `bench`
//! runs `hydra-emu bench-memory --way W --prims N` once per way and reads back the child's
//! peak resident set (`VmHWM` of `/proc/self/status`), so that the ways do not share an
//! allocator's leftovers. Linux only (elsewhere the figure is left out of the report).

use std::io::Write;
use std::process::Command;

use clap::{Args as ClapArgs, ValueEnum};
use hydra::bench::sync::{self, Way};

use crate::error::CliError;

/// A way, as the command line names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WayArg {
    /// Emulation off.
    Direct,
    /// Frontend straight to backend.
    Emulated,
    /// A native scene index into the backend.
    Native,
}

impl WayArg {
    fn way(self) -> Way {
        match self {
            WayArg::Direct => Way::Direct,
            WayArg::Emulated => Way::Emulated,
            WayArg::Native => Way::Native,
        }
    }
}

/// The arguments of `bench-memory`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The way to run.
    #[arg(long, value_enum)]
    way: WayArg,
    /// Cubes.
    #[arg(long)]
    prims: usize,
}

/// This process's peak resident set in bytes, if the platform says.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Runs the way (populate, first sync, mark all, sync all) and prints the peak RSS in bytes.
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    let paths = hydra::bench::cubes::paths(args.prims);
    let before = peak_rss();
    let run = sync::run(args.way.way(), &paths);
    drop(run);
    match (before, peak_rss()) {
        (Some(before), Some(after)) => writeln!(out, "{after} {before}")?,
        _ => writeln!(out, "unknown")?,
    }
    Ok(())
}

/// The peak RSS in bytes of a child process running `way` over `prims` cubes, and the peak
/// before it built anything; `None` where it cannot be measured.
pub fn measure(way: WayArg, prims: usize) -> Option<(u64, u64)> {
    let exe = std::env::current_exe().ok()?;
    let name = match way {
        WayArg::Direct => "direct",
        WayArg::Emulated => "emulated",
        WayArg::Native => "native",
    };
    let output = Command::new(exe)
        .args(["bench-memory", "--way", name, "--prims", &prims.to_string()])
        .output()
        .ok()?;
    let text = String::from_utf8(output.stdout).ok()?;
    let mut numbers = text.split_whitespace().map(|n| n.parse::<u64>().ok());
    Some((numbers.next()??, numbers.next()??))
}
