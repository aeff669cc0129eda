//! Why a scene file could not be loaded. Every error names the file; parse errors give the
//! line and column, format errors the prim (by index and, where known, path).

use std::path::PathBuf;

/// A load that failed; nothing was loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The reason.
        source: std::io::Error,
    },
    /// The file is not valid JSON.
    #[error("{}:{line}:{column}: not valid JSON: {message}", file.display())]
    Json {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// The JSON is not a scene of the expected format.
    #[error("{}: {reason}", file.display())]
    Format {
        /// The file.
        file: PathBuf,
        /// What is wrong, naming the prim where there is one.
        reason: String,
    },
    /// openusd could not open or compose the stage.
    #[error("{}: {message}", file.display())]
    Usd {
        /// The file.
        file: PathBuf,
        /// What openusd said.
        message: String,
    },
    /// The file nests prims deeper than the USD reader can follow.
    #[error("{}: prims nest {depth} levels deep, deeper than the {limit} the USD reader follows", file.display())]
    TooDeep {
        /// The file.
        file: PathBuf,
        /// How deep the file nests.
        depth: usize,
        /// The deepest nesting read.
        limit: usize,
    },
    /// The file's kind is not one this crate reads.
    #[error("{}: unsupported scene file (reads .usda, .usdc, .usdz and flat scene JSON, .json)", file.display())]
    UnsupportedFormat {
        /// The file.
        file: PathBuf,
    },
}

impl LoadError {
    /// The error for `file` whose text `serde_json` could not parse.
    pub fn json(file: &std::path::Path, error: &serde_json::Error) -> LoadError {
        LoadError::Json {
            file: file.to_owned(),
            line: error.line(),
            column: error.column(),
            message: error.to_string(),
        }
    }
}
