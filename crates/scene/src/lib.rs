//! tracksim scene files: the TOML format (see `docs/scene-format.md`), loading with errors that name
//! the file, the key path and what is wrong, validation, and conversion to the SI/radian model that
//! the statics and the simulation use.
//!
//! ```no_run
//! let scene = tracksim_scene::load("scenes/paper-7wheel-torsion.toml")?;
//! println!("{}: {} stations", scene.name, scene.vehicle.stations.len());
//! # Ok::<(), tracksim_scene::SceneError>(())
//! ```

mod error;
pub mod file;
pub mod limits;
pub mod model;
pub mod reference;
mod resolve;
pub mod soil;
pub mod wrap;

use std::path::Path;

pub use error::SceneError;
pub use model::*;
pub use reference::{WheelLoadRow, WheelLoadTable};
pub use soil::Soil;

/// Load and validate a scene file.
pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
        file: file.clone(),
        source,
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    parse(&file, &stem, &text, path.parent())
}

/// Load a scene from text. `file` names it in messages; relative paths inside it are taken from
/// `base_dir` (or the working directory when `None`).
pub fn load_str(file: &str, text: &str, base_dir: Option<&Path>) -> Result<Scene, SceneError> {
    let stem = Path::new(file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    parse(file, &stem, text, base_dir)
}

/// Parse the text to the file types, with the key path of any error.
pub fn parse_file(file: &str, text: &str) -> Result<file::SceneFile, SceneError> {
    let parse_err = |position, key: String, message: String| SceneError::Parse {
        file: file.to_string(),
        position,
        key,
        message,
    };
    let de = toml::Deserializer::parse(text).map_err(|e| {
        parse_err(
            e.span().map(|s| line_col(text, s.start)),
            "(syntax)".into(),
            e.message().trim().to_string(),
        )
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        parse_err(
            inner.span().map(|s| line_col(text, s.start)),
            if key == "." {
                "(top level)".into()
            } else {
                key
            },
            inner.message().trim().to_string(),
        )
    })
}

fn parse(file: &str, stem: &str, text: &str, base_dir: Option<&Path>) -> Result<Scene, SceneError> {
    let parsed = parse_file(file, text)?;
    resolve::Resolver { file, base_dir }.scene(stem, text, parsed)
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}
