use std::fmt;

/// Why a scene could not be loaded. Every variant names the file; parse and validation errors name
/// the key path (`vehicle.left[2].free_angle_deg`) and what is wrong with it.
#[derive(Debug)]
pub enum SceneError {
    /// The file could not be read.
    Io {
        /// File path.
        file: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type, a missing or unknown key.
    Parse {
        /// File path.
        file: String,
        /// 1-based line and column, when known.
        position: Option<(usize, usize)>,
        /// Key path.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A value that parses but makes no sense.
    Invalid {
        /// File path.
        file: String,
        /// Key path.
        key: String,
        /// What is wrong.
        message: String,
    },
}

impl SceneError {
    /// The key path the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            SceneError::Io { .. } => None,
            SceneError::Parse { key, .. } | SceneError::Invalid { key, .. } => Some(key),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Io { file, source } => write!(f, "{file}: cannot read the scene: {source}"),
            SceneError::Parse {
                file,
                position,
                key,
                message,
            } => {
                write!(f, "{file}")?;
                if let Some((line, col)) = position {
                    write!(f, ":{line}:{col}")?;
                }
                write!(f, ": {key}: {message}")
            }
            SceneError::Invalid { file, key, message } => write!(f, "{file}: {key}: {message}"),
        }
    }
}

impl std::error::Error for SceneError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SceneError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}
