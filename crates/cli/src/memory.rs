//! Memory of one way through the pipeline, measured in a process of its own: `bench` runs
//! `hydra-emu bench-memory --way W --prims N` once per way and reads back the child's peak
//! resident set (`VmHWM` of `/proc/self/status`) and its live heap after the first sync
//! (glibc's `mallinfo2`: bytes in use, small and mapped), so that the ways do not share an
//! allocator's leftovers. Linux with glibc only (elsewhere the figures are left out).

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

/// glibc's heap statistics (`struct mallinfo2`).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[repr(C)]
struct MallInfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[allow(unsafe_code)]
unsafe extern "C" {
    fn mallinfo2() -> MallInfo2;
    fn malloc_trim(pad: usize) -> i32;
}

/// Hands the heap's free pages back to the system (glibc's `malloc_trim`), for
/// [`hydra::bench::Options::release_memory`]; `None` where there is no such call.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn release_freed() -> Option<fn()> {
    #[allow(unsafe_code)]
    fn trim() {
        // SAFETY: malloc_trim takes a byte count, returns whether it released anything, and
        // only gives free pages of the allocator's own heap back to the system.
        unsafe { malloc_trim(0) };
    }
    Some(trim)
}

/// Hands the heap's free pages back to the system: nothing to call off glibc.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn release_freed() -> Option<fn()> {
    None
}

/// Heap bytes in use (allocated small blocks plus mapped large ones).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[allow(unsafe_code)]
fn live_heap() -> Option<u64> {
    // SAFETY: mallinfo2 takes no arguments, returns a plain struct by value and only reads the
    // allocator's own counters (glibc 2.33 and later).
    let info = unsafe { mallinfo2() };
    Some((info.uordblks + info.hblkhd) as u64)
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn live_heap() -> Option<u64> {
    None
}

/// Runs the way (populate, first sync, mark all, sync all) and prints its peak RSS and the
/// live heap it added by the end of the first sync, in bytes.
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    let paths = hydra::bench::cubes::paths(args.prims);
    let before = live_heap();
    let mut after = None;
    let run = sync::run_observed(args.way.way(), &paths, &mut || after = live_heap());
    drop(run);
    match (peak_rss(), before, after) {
        (Some(peak), Some(before), Some(after)) => {
            writeln!(out, "{peak} {}", after.saturating_sub(before))?
        }
        _ => writeln!(out, "unknown")?,
    }
    Ok(())
}

/// The peak RSS of a child process running `way` over `prims` cubes and the live heap the
/// way added by its first sync, in bytes; `None` where they cannot be measured.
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
