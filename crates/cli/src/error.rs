//! What the command line reports as one line on stderr, with exit code 2.

use hydra::core::legacy::PrimClass;

/// A command that could not run.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// `--prim-type` names no type the translator knows.
    #[error(
        "unknown prim type {ty:?}: the translator knows the nine rprims, camera, the lights, material, coordSys, instancer, renderBuffer and renderSettings"
    )]
    UnknownPrimType {
        /// The type given.
        ty: String,
    },
    /// A bit name the prim type's class does not have.
    #[error("unknown bit {name:?} for {ty} ({class:?}): known bits are {known}")]
    UnknownBit {
        /// The name given.
        name: String,
        /// The prim type.
        ty: String,
        /// Its class.
        class: PrimClass,
        /// The names it has.
        known: String,
    },
    /// A malformed locator.
    #[error("bad locator {text:?}: {reason}")]
    BadLocator {
        /// The text given.
        text: String,
        /// Why it is not a locator.
        reason: String,
    },
    /// The front render index refused a legacy call.
    #[error(transparent)]
    Legacy(#[from] hydra::frontend::RenderIndexError),
    /// A native scene index refused an edit.
    #[error(transparent)]
    Native(#[from] hydra::core::scene_index::RetainedSceneIndexError),
    /// A thread count `bench` cannot use.
    #[error("bad thread count {threads}: give 1 to 1024")]
    BadThreads {
        /// The count given.
        threads: usize,
    },
    /// The report could not be measured.
    #[error(transparent)]
    Bench(#[from] hydra::bench::BenchError),
    /// A scene file that could not be loaded.
    #[error(transparent)]
    Load(#[from] hydra::scene_io::LoadError),
    /// A scenario edit the pipeline refused.
    #[error(transparent)]
    Replay(#[from] hydra::transcript::ReplayError),
    /// A malformed prim path.
    #[error("bad prim path {text:?}: {reason}")]
    BadPath {
        /// The text given.
        text: String,
        /// Why it is not a path.
        reason: String,
    },
    /// A path the scene does not hold.
    #[error("no prim {path} in the scene")]
    NoSuchPrim {
        /// The path.
        path: String,
    },
    /// A malformed `--size`.
    #[error("bad image size {text:?}: give WIDTHxHEIGHT, each 1 to 16384")]
    BadSize {
        /// The text given.
        text: String,
    },
    /// The render could not be made (an unknown camera, say).
    #[error(transparent)]
    Render(#[from] hydra::backend::raster::RenderError),
    /// An output file could not be written.
    #[error("{}: cannot write: {source}", file.display())]
    Write {
        /// The file.
        file: std::path::PathBuf,
        /// The reason.
        source: std::io::Error,
    },
    /// Writing the output failed.
    #[error("cannot write the output: {0}")]
    Output(#[from] std::io::Error),
}
