//! `hydra-emu replay`: a scenario file through the standard pipeline, as a deterministic
//! transcript of the notices at each stage and the bits each synced prim received.

use std::io::Write;
use std::path::PathBuf;

use clap::Args as ClapArgs;
use hydra::scene_io::scenario;
use hydra::transcript::replay;

use crate::error::CliError;

/// The arguments of `replay`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The scenario file (`hydra-emu-scenario/1`; see `examples/scenarios/`).
    scenario: PathBuf,
    /// Record only these stages (`input`, `merged`, `flattening`, `dependencyForwarding`,
    /// `terminal`), comma-separated; every stage by default.
    #[arg(long, value_delimiter = ',')]
    stage: Vec<String>,
}

/// Prints the transcript of `args.scenario`.
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    let parsed = scenario::load(&args.scenario)?;
    let stages: Vec<&str> = args.stage.iter().map(String::as_str).collect();
    let text = replay(&parsed, &stages)?;
    out.write_all(text.as_bytes())?;
    Ok(())
}
