//! The fuzzer in CI (issue 22, item 1): a short run over the shipped scenes and test vehicles
//! must find nothing, and the supervisor must catch each kind of finding it exists for (a panic,
//! an abort, a hang past the time limit — spinning, or blocked —, an allocation past the budget),
//! injected into input 0.
//! The long run is in docs/reliability.md.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fuzz(out: &Path, args: &[&str]) -> (Option<i32>, serde_json::Value) {
    let r = root();
    let status = Command::new(env!("CARGO_BIN_EXE_tracksim-fuzz"))
        .arg("run")
        .args(["--out", out.to_str().unwrap()])
        .args(args)
        .arg(r.join("scenes"))
        .arg(r.join("tests/vehicles"))
        .status()
        .unwrap();
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    (status.code(), serde_json::from_str(&summary).unwrap())
}

#[test]
fn a_short_run_over_the_shipped_scenes_finds_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // Seed 7, not the long run's: CI adds inputs the long run did not see.
    let (code, s) = fuzz(dir.path(), &["--inputs", "30", "--seed", "7"]);
    assert_eq!(s["findings"].as_array().unwrap().len(), 0, "{s:#}");
    assert_eq!(code, Some(0));
    assert_eq!(s["inputs"], 30);
    assert_eq!(s["complete"], true);
    // Every stage is reached by some input of a run this size? Not always; load and ran are.
    let stages = s["stages"].as_object().unwrap();
    assert!(stages["load"].as_u64().unwrap() > 0, "{s:#}");
    assert!(stages["ran"].as_u64().unwrap() > 0, "{s:#}");
}

#[test]
fn the_supervisor_catches_every_kind_of_finding_and_goes_on() {
    for (inject, kind) in [
        ("panic", "panic"),
        ("abort", "abort"),
        ("hang", "hang"),
        ("stall", "hang"),
        ("alloc", "over_budget"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (code, s) = fuzz(
            dir.path(),
            &[
                "--inputs",
                "3",
                "--inject",
                inject,
                "--time-limit-s",
                "2",
                "--alloc-budget-mb",
                "512",
            ],
        );
        assert_eq!(code, Some(1), "{inject}: a finding fails the run");
        let findings = s["findings"].as_array().unwrap();
        assert_eq!(findings.len(), 1, "{inject}: {s:#}");
        assert_eq!(findings[0]["kind"], kind, "{s:#}");
        assert_eq!(findings[0]["input"], 0);
        // The run went on past it: all three inputs counted.
        assert_eq!(s["inputs"], 3, "{inject}: {s:#}");
        assert!(dir.path().join(format!("findings/{kind}-0.toml")).exists());
    }
}
