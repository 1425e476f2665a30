//! The sweep file (TOML, unknown keys rejected; `docs/sweeps.md`).

use serde::{Deserialize, Serialize};

use crate::SweepError;

/// A sweep file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The study's name in outputs (default: the file's stem).
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The base scene, relative to the sweep file's folder.
    pub scene: String,
    /// What to run per case.
    pub run: RunKind,
    /// The keys to vary. Lists and ranges make a grid (every combination, the last key fastest);
    /// `between` keys are sampled together by the Latin hypercube, and each sample is combined with
    /// every grid point (the sample fastest).
    #[serde(default)]
    pub vary: Vec<Vary>,
    /// The Latin hypercube's samples and seed (required when a key has `between`).
    pub latin_hypercube: Option<LatinHypercube>,
    /// The design goal the merge checks every case against (optional).
    pub goal: Option<Goal>,
}

/// What is run per case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// The paper's analytic statics on the road wheels (`tracksim statics --json` without the
    /// `track` object): microseconds a case.
    Statics,
    /// The analytic statics and the statics with the track (`tracksim statics --json`, the
    /// `track` object and each station's `load_with_track_n`): a fraction of a second a case.
    StaticsWithTrack,
    /// The settle on the road wheels (`tracksim settle --no-track --json`).
    BareSettle,
    /// The settle on the tracks, without the scene's `[drive]` (`tracksim settle --json`).
    TrackedSettle,
    /// The settle on the tracks and the scene's drive-over (`tracksim run --json`).
    Drive,
}

impl RunKind {
    /// The name in the sweep file.
    pub fn name(self) -> &'static str {
        match self {
            RunKind::Statics => "statics",
            RunKind::StaticsWithTrack => "statics_with_track",
            RunKind::BareSettle => "bare_settle",
            RunKind::TrackedSettle => "tracked_settle",
            RunKind::Drive => "drive",
        }
    }

    /// True for the kinds that run the multibody simulation.
    pub fn simulates(self) -> bool {
        !matches!(self, RunKind::Statics | RunKind::StaticsWithTrack)
    }
}

/// One key to vary: exactly one of `values`, `range` and `between`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// The scene file's own key path: `vehicle.left[2].free_angle_deg` (indices from 0, as in the
    /// scene's error messages), `vehicle.hull.mass_kg`, `track.tensioner.preload_n`.
    pub key: String,
    /// The values, in order (numbers, strings or booleans).
    pub values: Option<Vec<toml::Value>>,
    /// `from`, `from + step`, … up to `to` (included when it falls on a step).
    pub range: Option<Range>,
    /// `[low, high]`: sampled by the Latin hypercube.
    pub between: Option<[f64; 2]>,
}

/// A range with a step.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

/// The Latin hypercube over the `between` keys.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatinHypercube {
    /// Samples (each key's range cut into this many strata, one sample in each).
    pub samples: usize,
    /// The seed: the same seed gives the same samples, on every machine and in every version.
    pub seed: u64,
}

/// What a good case is: every wheel's load within `load_band_rel` of the mean wheel load, and the
/// hull's clearance within `clearance_tolerance_m` of `clearance_m`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// Largest |Q_i − mean| / mean.
    pub load_band_rel: f64,
    /// The design clearance, m.
    pub clearance_m: Option<f64>,
    /// How far from it the clearance may be, m.
    #[serde(default = "default_clearance_tolerance")]
    pub clearance_tolerance_m: f64,
}

fn default_clearance_tolerance() -> f64 {
    0.005
}

impl SweepFile {
    /// Parse a sweep file's text; `file` names it in errors, which carry the key path.
    pub fn parse(file: &str, text: &str) -> Result<SweepFile, SweepError> {
        let de = toml::Deserializer::parse(text)
            .map_err(|e| SweepError::invalid(file, "(syntax)", e.message().trim().to_string()))?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let key = e.path().to_string();
            let key = if key == "." {
                "(top level)".to_string()
            } else {
                key
            };
            SweepError::invalid(file, key, e.into_inner().message().trim().to_string())
        })
    }

    /// Read and parse a sweep file.
    pub fn load(path: &std::path::Path) -> Result<SweepFile, SweepError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SweepError::io(path, "cannot read the sweep file", e))?;
        SweepFile::parse(&path.display().to_string(), &text)
    }
}
