use std::path::PathBuf;

/// Why a sweep could not be planned, run or merged. Every variant names the file and, where there
/// is one, the key.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file (or the shard's variables) says something that cannot be planned: the file,
    /// the key path inside it and what is wrong.
    #[error("{file}: {key}: {message}")]
    Invalid {
        /// The sweep file (or the variable's name).
        file: String,
        /// The key path in the sweep file (`vary[2].range`), or the scene key varied.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {what}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done.
        what: &'static str,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

impl SweepError {
    pub(crate) fn invalid(
        file: impl Into<String>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> SweepError {
        SweepError::Invalid {
            file: file.into(),
            key: key.into(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, what: &'static str, source: std::io::Error) -> Self {
        SweepError::Io {
            path: path.into(),
            what,
            source,
        }
    }
}
