//! `hydra-emu bench`: the speed / accuracy report ([`hydra::bench`]), as a table or one JSON
//! object (each figure's key with its value, and `details` with what each measured).

use std::io::Write;

use clap::Args as ClapArgs;

use crate::error::CliError;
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
    let options = if args.quick {
        hydra::bench::Options::quick(args.threads)
    } else {
        hydra::bench::Options::full(args.threads)
    };
    let bar = progress("measuring".to_owned());
    let report = hydra::bench::run(&options, &mut |step| bar.set_message(step.to_owned()))?;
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
