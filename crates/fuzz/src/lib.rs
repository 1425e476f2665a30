//! A mutation fuzzer on scene text (issue 22, item 1; docs/reliability.md).
//!
//! Scene files come from users. This crate feeds mutated copies of the shipped scenes and test
//! vehicles ([`mutate`]) through what a user's run does with a file — load and validation, the
//! analytic statics (bare and with the track), building the simulation (`tracksim check`), and
//! the first [`SETTLE_STEPS`] steps of a settle — and classifies what happened ([`Outcome`]). A
//! refusal with a message is the right answer to a bad file; a panic, an abort, a hang or an
//! allocation past the budget is a finding. The binary `tracksim-fuzz` runs inputs in worker
//! processes under a supervisor that enforces a time limit per input and an allocation budget,
//! and records every finding with the seed that regenerates it.
//!
//! cargo-fuzz needs a nightly toolchain, which these machines do not have (one stable toolchain);
//! this harness is a deterministic, seeded mutation fuzzer on [`fastrand`] instead.

pub mod mutate;

use std::path::{Path, PathBuf};

use serde::Serialize;

/// Steps of the settle each accepted input runs.
pub const SETTLE_STEPS: usize = 50;

/// A seed scene: its text, and the folder its relative paths are taken from.
#[derive(Clone, Debug)]
pub struct SeedScene {
    /// Where it came from.
    pub path: PathBuf,
    /// The file's text.
    pub text: String,
}

/// Every `.toml` scene under `roots` (files, or folders searched recursively), sorted by path so
/// that input numbers mean the same inputs on every machine. Sweep files and other TOML that is
/// not a scene are kept too: they are text to mutate like any other.
pub fn corpus(roots: &[PathBuf]) -> std::io::Result<Vec<SeedScene>> {
    fn walk(p: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
        if p.is_dir() {
            for e in std::fs::read_dir(p)? {
                walk(&e?.path(), out)?;
            }
        } else if p.extension().is_some_and(|e| e == "toml") {
            out.push(p.to_path_buf());
        }
        Ok(())
    }
    let mut files = Vec::new();
    for r in roots {
        walk(r, &mut files)?;
    }
    files.sort();
    files
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path)?;
            Ok(SeedScene { path, text })
        })
        .collect()
}

/// How far an input got.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Refused while it was read: syntax, a key, a value, a bound.
    Load,
    /// The analytic statics found no equilibrium.
    Statics,
    /// The statics with the track found none (the bare statics did).
    StaticsWithTrack,
    /// The simulation could not be built (the loop, the guides, the start pose).
    Build,
    /// The simulation stopped within its first steps (a diverging or impossible vehicle).
    Step,
    /// Accepted, and ran its first steps.
    Ran,
}

/// What one input gave: the stage it stopped at and the message it stopped with.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    /// The stage.
    pub stage: Stage,
    /// The error's message (empty when it ran).
    pub message: String,
}

/// The input numbered `k` of a run seeded `seed`: the seed scene it mutates, the text and the
/// mutations. Deterministic: the supervisor regenerates a finding's input from `(seed, k)`.
pub fn input(
    seed: u64,
    k: u64,
    corpus: &[SeedScene],
    donors: &[toml::Value],
) -> (usize, String, Vec<String>) {
    let mut rng = fastrand::Rng::with_seed(seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let i = rng.usize(0..corpus.len());
    let (text, applied) = mutate::mutate(&corpus[i].text, donors, &mut rng);
    (i, text, applied)
}

/// The corpus parsed, as donors of tables for the swap mutations.
pub fn donors(corpus: &[SeedScene]) -> Vec<toml::Value> {
    corpus
        .iter()
        .filter_map(|s| s.text.parse::<toml::Table>().ok().map(toml::Value::Table))
        .collect()
}

/// Run one input's text through load, statics, build and the first [`SETTLE_STEPS`] steps.
/// `base_dir`: where its relative paths (a measured-loads CSV) are taken from.
pub fn exercise(text: &str, base_dir: Option<&Path>) -> Outcome {
    let refused = |stage, e: &dyn std::fmt::Display| Outcome {
        stage,
        message: e.to_string(),
    };
    let scene = match tracksim_scene::load_str("fuzz.toml", text, base_dir) {
        Ok(s) => s,
        Err(e) => return refused(Stage::Load, &e),
    };
    if let Err(e) = tracksim_statics::solve(&scene.vehicle) {
        return refused(Stage::Statics, &e);
    }
    if let Some(t) = &scene.track
        && let Err(e) = tracksim_statics::track::solve_with_track(&scene.vehicle, t)
    {
        // The CLI's `statics` reports this as a warning and goes on; so does the fuzzer, after
        // noting it only when nothing later fails.
        let later = build_and_step(&scene);
        return match later {
            Some(o) => o,
            None => refused(Stage::StaticsWithTrack, &e),
        };
    }
    build_and_step(&scene).unwrap_or(Outcome {
        stage: Stage::Ran,
        message: String::new(),
    })
}

/// Build the simulation (as `tracksim check` does) and run the first steps of its settle;
/// `None` when it ran them all.
fn build_and_step(scene: &tracksim_scene::Scene) -> Option<Outcome> {
    let options = tracksim_sim::SimOptions {
        threads: Some(1),
        ..tracksim_sim::SimOptions::default()
    };
    let mut sim = match tracksim_sim::Simulation::new(scene, &options) {
        Ok(s) => s,
        Err(e) => {
            return Some(Outcome {
                stage: Stage::Build,
                message: e.to_string(),
            });
        }
    };
    // The settle itself, stopped after its first steps as Ctrl-C would stop it.
    let mut steps = 0;
    match sim.settle_observed(|_, _, _| {
        steps += 1;
        steps < SETTLE_STEPS
    }) {
        Err(tracksim_sim::SimError::Interrupted { .. }) => None,
        // Settled (or gave up) within the steps: it ran.
        Ok(_) => None,
        Err(e) => Some(Outcome {
            stage: Stage::Step,
            message: e.to_string(),
        }),
    }
}
