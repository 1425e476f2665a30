//! Errors of the report: every one names the file it concerns.

use std::path::PathBuf;

/// What went wrong while reading a recording or writing the report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be read, written or renamed.
    #[error("{}: {what}: {source}", file.display())]
    Io {
        /// The file concerned.
        file: PathBuf,
        /// What was being done.
        what: &'static str,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP file is not readable.
    #[error("{}: not a readable MCAP file: {source}", file.display())]
    Mcap {
        /// The file concerned.
        file: PathBuf,
        /// The cause.
        #[source]
        source: mcap::McapError,
    },
    /// The MCAP file is readable but is not a tracksim recording, or lacks something.
    #[error("{}: {message}", file.display())]
    Content {
        /// The file concerned.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The scene text kept in the recording does not load.
    #[error("{}: the scene kept in the recording does not load: {source}", file.display())]
    Scene {
        /// The recording.
        file: PathBuf,
        /// The cause.
        #[source]
        source: tracksim_scene::SceneError,
    },
    /// A measured trace (CSV) is malformed.
    #[error("{}:{line}{}: {message}", file.display(), column.as_ref().map_or(String::new(), |c| format!(": column `{c}`")))]
    Csv {
        /// The CSV file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// The column, when the error is about one.
        column: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A plot could not be drawn.
    #[error("{}: drawing the plot: {message}", file.display())]
    Plot {
        /// The picture concerned.
        file: PathBuf,
        /// What went wrong.
        message: String,
    },
}
