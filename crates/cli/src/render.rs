//! `hydra-emu render`: a scene file synced into the reference render delegate and rasterized
//! (z-buffer, perspective from the scene's camera or a framing one, flat shading by the bound
//! material's `diffuseColor` or the prim's `displayColor`, back faces culled unless
//! `doubleSided`), written as a PNG.

use std::io::Write;
use std::path::PathBuf;

use clap::Args as ClapArgs;
use hydra::backend::{ReferenceRenderDelegate, raster};
use hydra::core::path::Path;
use hydra::core::sync::Arc;
use hydra::pipeline::Pipeline;

use crate::error::CliError;
use crate::scene::{Via, load, progress};

/// The arguments of `render`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The scene file (`.usda`, `.usdc`, `.usdz` or flat scene JSON).
    file: PathBuf,
    /// Where to write the PNG.
    #[arg(short, long)]
    output: PathBuf,
    /// A camera of the scene to look through (default: one framing every visible mesh).
    #[arg(long)]
    camera: Option<String>,
    /// Image size, `WIDTHxHEIGHT`.
    #[arg(long, default_value = "640x480")]
    size: String,
    /// The current time.
    #[arg(long, default_value_t = 0.0)]
    time: f64,
}

fn size(text: &str) -> Result<(u32, u32), CliError> {
    let bad = || CliError::BadSize {
        text: text.to_owned(),
    };
    let (w, h) = text.split_once('x').ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if w == 0 || h == 0 || w > 16_384 || h > 16_384 {
        return Err(bad());
    }
    Ok((w, h))
}

/// Renders `args.file` to `args.output`; reports the size and the path on `out`.
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    let (width, height) = size(&args.size)?;
    let camera = match &args.camera {
        Some(text) => Some(Path::parse(text).map_err(|error| CliError::BadPath {
            text: text.clone(),
            reason: error.to_string(),
        })?),
        None => None,
    };
    let loaded = load(&args.file, Via::Native, args.time)?;
    let pipeline = Pipeline::builder()
        .native(loaded.input.clone())
        .filters(
            Arc::new(ReferenceRenderDelegate::filter_registry()),
            ReferenceRenderDelegate::RENDERER,
        )
        .build();
    let bar = progress("syncing".to_owned());
    let stats = pipeline.sync();
    bar.finish_and_clear();
    let scene = pipeline
        .reference()
        .map(|reference| reference.snapshot())
        .unwrap_or_default();
    let image = raster::render(&scene, camera.as_ref(), width, height)?;
    let file = std::fs::File::create(&args.output).map_err(|source| CliError::Write {
        file: args.output.clone(),
        source,
    })?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let png_error = |error: png::EncodingError| CliError::Write {
        file: args.output.clone(),
        source: std::io::Error::other(error),
    };
    let mut writer = encoder.write_header().map_err(png_error)?;
    writer.write_image_data(&image.rgba).map_err(png_error)?;
    writer.finish().map_err(png_error)?;
    writeln!(
        out,
        "rendered {} rprims to {} ({width}x{height})",
        stats.rprims,
        args.output.display()
    )?;
    Ok(())
}
