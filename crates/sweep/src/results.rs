//! The results folder: `sweep.json` (the plan: every case's parameters and the base scene's text)
//! and `cases/case-NNNNNN.json`, one per case, written whole by the command line. A case whose file
//! holds its whole result is done ([`case_is_done`]); a shard started again skips it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::{Case, Goal, Param, RunKind, SweepError};

/// The plan of a sweep as its results folder keeps it. Every shard writes the same one; a shard
/// whose plan differs from the one in the folder stops (the sweep file or its scene changed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The study's name.
    pub sweep: String,
    /// The sweep file and the base scene as given (not compared: a cluster mounts them elsewhere).
    pub sweep_file: String,
    pub scene_file: String,
    /// The base scene's text: a changed scene is a different study.
    pub scene_text: String,
    pub run: RunKind,
    /// The varied keys, in the sweep file's order.
    pub keys: Vec<String>,
    pub goal: Option<Goal>,
    /// Every case's values, in the order of `keys`, by case number.
    pub cases: Vec<Vec<Param>>,
}

impl Manifest {
    /// The manifest of a plan.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        sweep: &str,
        sweep_file: &str,
        scene_file: &str,
        scene_text: &str,
        run: RunKind,
        keys: Vec<String>,
        goal: Option<Goal>,
        cases: &[Case],
    ) -> Manifest {
        Manifest {
            sweep: sweep.to_string(),
            sweep_file: sweep_file.to_string(),
            scene_file: scene_file.to_string(),
            scene_text: scene_text.to_string(),
            run,
            keys,
            goal,
            cases: cases.iter().map(|c| c.values.clone()).collect(),
        }
    }

    /// `DIR/sweep.json`.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("sweep.json")
    }

    /// The JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("the manifest serialises") + "\n"
    }

    /// Read `DIR/sweep.json`; `None` when there is none.
    pub fn read(dir: &Path) -> Result<Option<Manifest>, SweepError> {
        let path = Manifest::path(dir);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(SweepError::io(path, "cannot read the sweep's plan", e)),
        };
        serde_json::from_str(&text).map(Some).map_err(|e| {
            SweepError::invalid(
                path.display().to_string(),
                "(top level)",
                format!("not a sweep plan written by tracksim sweep: {e}"),
            )
        })
    }

    /// What differs from `other` in what decides the results (the name, the scene's text, the
    /// run, the keys, the goal, the cases), in words; `None` when nothing does.
    pub fn differs_from(&self, other: &Manifest) -> Option<String> {
        let what = [
            (self.sweep != other.sweep, "the study's name"),
            (self.scene_text != other.scene_text, "the base scene's text"),
            (self.run != other.run, "what is run per case"),
            (self.keys != other.keys, "the varied keys"),
            (self.goal != other.goal, "the goal"),
            (self.cases != other.cases, "the cases' values"),
        ];
        let d: Vec<&str> = what.iter().filter(|w| w.0).map(|w| w.1).collect();
        (!d.is_empty()).then(|| d.join(", "))
    }

    /// The file of case `k`.
    pub fn case_path(&self, dir: &Path, k: usize) -> PathBuf {
        case_path(dir, k, self.cases.len())
    }
}

/// `DIR/cases/case-000042.json` (at least six digits; as many as the last case needs).
pub fn case_path(dir: &Path, k: usize, cases: usize) -> PathBuf {
    let width = cases.saturating_sub(1).to_string().len().max(6);
    dir.join("cases").join(format!("case-{k:0width$}.json"))
}

/// Whether case `k`'s result at `path` is there whole: JSON whose `sweep_case.case` is `k`. A file
/// cut short (a power cut after an unsynced write) or of another case is not, and runs again.
pub fn case_is_done(path: &Path, k: usize) -> bool {
    #[derive(Deserialize)]
    struct Head {
        sweep_case: CaseHeader,
    }
    std::fs::read(path)
        .ok()
        .and_then(|bytes| serde_json::from_slice::<Head>(&bytes).ok())
        .is_some_and(|h| h.sweep_case.case == k)
}

/// The `sweep_case` object at the top of every case's JSON.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseHeader {
    pub sweep: String,
    pub case: usize,
    pub run: RunKind,
    /// `ok`, `not_settled` (the simulation ran but did not settle, or its verification failed),
    /// or `failed` (no result: the message says why).
    pub status: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The case's values, key by key in the sweep file's order.
    pub parameters: Parameters,
}

/// The varied keys and their values, as a JSON object in the sweep file's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters(pub Vec<(String, Param)>);

impl Serialize for Parameters {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

impl<'de> Deserialize<'de> for Parameters {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let m = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
        m.into_iter()
            .map(|(k, v)| {
                serde_json::from_value::<Param>(v)
                    .map(|p| (k, p))
                    .map_err(serde::de::Error::custom)
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Parameters)
    }
}

/// A case's file: its header, then the command's own JSON (absent for a failed case).
#[derive(Serialize)]
pub struct CaseJson<'a, T: Serialize> {
    pub sweep_case: &'a CaseHeader,
    #[serde(flatten)]
    pub result: Option<&'a T>,
}
