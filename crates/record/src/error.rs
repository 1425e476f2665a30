//! Errors of the recorder: every one names the file it concerns.

use std::path::PathBuf;

/// What went wrong while recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file (or its temporary sibling) could not be created, written, synced or renamed.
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
    /// The MCAP writer failed.
    #[error("{}: writing the MCAP recording: {source}", file.display())]
    Mcap {
        /// The file concerned.
        file: PathBuf,
        /// The cause.
        #[source]
        source: foxglove::FoxgloveError,
    },
    /// A value could not be turned into JSON.
    #[error("{}: encoding {what} as JSON: {source}", file.display())]
    Json {
        /// The file concerned.
        file: PathBuf,
        /// What was being encoded.
        what: &'static str,
        /// The cause.
        #[source]
        source: serde_json::Error,
    },
    /// A setting is out of range.
    #[error("{}: {message}", file.display())]
    Invalid {
        /// The file concerned.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Simulated time went backwards between two `record` calls (a new simulation given to the
    /// same recorder): MCAP log times must never decrease.
    #[error(
        "{}: simulated time went back from {last_s} s to {now_s} s; log times must never decrease (one recorder per simulation)",
        file.display()
    )]
    TimeWentBack {
        /// The file concerned.
        file: PathBuf,
        /// Time of the previous record, s.
        last_s: f64,
        /// Time now, s.
        now_s: f64,
    },
}

impl From<crate::atomic::AtomicWriteError> for RecordError {
    fn from(e: crate::atomic::AtomicWriteError) -> RecordError {
        RecordError::Io {
            file: e.file,
            what: e.what,
            source: e.source,
        }
    }
}
