//! Shared by the recorder tests: the paper scene without its track, settled while recorded.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use tracksim_record::{Recorder, RecorderOptions};
use tracksim_scene::Scene;
use tracksim_sim::{SettleReport, SimOptions, Simulation};

/// `scenes/paper-7wheel-torsion.toml`, track removed.
pub fn paper_scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let mut scene = tracksim_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    scene.track = None;
    scene
}

/// Settle the scene with `Simulation::settle` (the reference report), then replay the same
/// steps on a second, identical simulation while recording every step. `settle()` runs on
/// frictionless ground (the default settling aids), then verifies the rest: the replay does the
/// same. The simulation is
/// deterministic, so the replay ends in the reference's state (checked by the callers).
pub fn record_settle(scene: &Scene, path: &Path) -> (PathBuf, SettleReport, Simulation) {
    let report = Simulation::new(scene, &SimOptions::default())
        .and_then(|mut s| s.settle(|_, _| {}))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(report.settled);
    let mut sim = Simulation::new(scene, &SimOptions::default()).unwrap();
    let friction = sim.ground_friction();
    assert!(sim.aids().enabled && sim.aids().frictionless_settle);
    sim.set_ground_friction(0.0);
    let mut rec = Recorder::create(path, scene, RecorderOptions::from_scene(scene)).unwrap();
    rec.record(&sim).unwrap();
    for _ in 0..report.steps {
        sim.step().unwrap();
        rec.record(&sim).unwrap();
    }
    sim.set_ground_friction(friction);
    // Then the verification at the physical settings, as `settle()` does.
    sim.verify(tracksim_sim::VERIFY_HOLD_S, |s, _, _| {
        rec.record(s).unwrap();
        true
    })
    .unwrap();
    rec.record_now(&sim).unwrap();
    let out = rec.finish(&report).unwrap();
    (out, report, sim)
}
