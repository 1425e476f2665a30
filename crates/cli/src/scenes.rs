//! Scene lookup: a path, or the default scene embedded in the binary so `tracksim run` works from
//! any directory.

use anyhow::Result;
use tracksim_scene::Scene;

/// The default scene: the paper's 7-station vehicle.
pub const DEFAULT_SCENE_NAME: &str = "paper-7wheel-torsion.toml";
const DEFAULT_SCENE_TEXT: &str = include_str!("../../../scenes/paper-7wheel-torsion.toml");

/// Load the scene at `path`, or the embedded default scene when `None`.
pub fn load(path: Option<&std::path::Path>) -> Result<Scene> {
    Ok(match path {
        Some(p) => tracksim_scene::load(p)?,
        None => tracksim_scene::load_str(
            &format!("<embedded>/{DEFAULT_SCENE_NAME}"),
            DEFAULT_SCENE_TEXT,
            None,
        )?,
    })
}
