//! Recording from the command line: `--mcap` on a run, the file read back by the independent Python
//! reader (mcap + mcap-protobuf-support, installed by tests/python/run.sh into a venv), Ctrl-C
//! leaving a readable file, and `tracksim report`.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/paper-7wheel-torsion.toml"
);
const PAPER_TEXT: &str = include_str!("../scenes/paper-7wheel-torsion.toml");

fn python_check(file: &Path, status: &str) -> String {
    python_check_with(file, &["--expect-status", status])
}

fn python_check_with(file: &Path, options: &[&str]) -> String {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/run.sh");
    let out = Command::new("bash")
        .arg(script)
        .arg(file)
        .args(options)
        .output()
        .expect("bash runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "python reader: {text}");
    text
}

/// Rerun's importer on `file` (tests/python/check_rerun.py through run.sh): its findings.
fn rerun_check(file: &Path) -> serde_json::Value {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/run.sh");
    let out = Command::new("bash")
        .arg(script)
        .arg("--rerun")
        .arg(file)
        .arg("--json")
        .output()
        .expect("bash runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "rerun check: {stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

#[test]
fn a_recorded_run_opens_in_the_python_reader_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("paper.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args(["run", PAPER, "--mcap", mcap.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = python_check(&mcap, "complete");
    assert!(
        text.contains("decoded from the file's own schemas"),
        "{text}"
    );
    // Only the finished file is left: no temporary beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");

    let report_dir = dir.path().join("report");
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args([
            "report",
            mcap.to_str().unwrap(),
            "--out",
            report_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "wheel-loads.png",
        "settling.png",
        "stiffness-ratio.png",
        "report.md",
    ] {
        let p = report_dir.join(f);
        assert!(
            std::fs::metadata(&p)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{}",
            p.display()
        );
    }
    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    assert!(
        md.contains("22.14") && md.contains("24.39"),
        "Table 1's measured and calculated loads are in the summary"
    );
}

#[test]
fn ctrl_c_leaves_a_readable_recording_of_what_was_simulated() {
    let dir = tempfile::tempdir().unwrap();
    // A run that cannot settle (an unreachable speed tolerance) and lasts a minute of simulated time.
    let from = "[settle]\n";
    assert!(
        PAPER_TEXT.contains(from),
        "the paper scene has a [settle] table"
    );
    let text = PAPER_TEXT.replacen(
        from,
        "[settle]\nmax_time_s = 600.0\nhull_speed_tol_mps = 1e-30\n",
        1,
    );
    let scene = dir.path().join("long.toml");
    std::fs::write(&scene, text).unwrap();
    let mcap = dir.path().join("long.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args([
            "settle",
            scene.to_str().unwrap(),
            "--mcap",
            mcap.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    // 128 + SIGINT: the signal stopped the run, after it finished the recording.
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at t ="), "{stderr}");
    let text = python_check(&mcap, "interrupted");
    assert!(text.contains("status interrupted"), "{text}");
    // The mcap crate reads it too (through the report).
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args([
            "report",
            mcap.to_str().unwrap(),
            "--out",
            dir.path().join("r").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The paper vehicle settled on its tracks, recorded: the Python reader decodes the `/track`
/// series from the file's schema, and its last message is the settle JSON's track (the same
/// state: the CLI records the settled state before it writes the report). Rerun's importer
/// converts it: every numeric series field a Scalars column, the loads the settle JSON's, every
/// body's transform and point cloud. Each station's recorded `statics_load_n`, read by both, is
/// the statics with the track of `tracksim statics --json` (`load_with_track_n`).
#[test]
fn a_tracked_recording_carries_the_track_series() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("tracked.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args(["settle", PAPER, "--track", "--json", "--mcap"])
        .arg(&mcap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = python_check_with(
        &mcap,
        &["--expect-status", "complete", "--expect-track", "--json"],
    );
    let findings: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
    // A run on its track: 3D frames at 5 Hz, the track series at 10 Hz, the series at 120 Hz
    // (every second 1/240 s step); each also once more at the end, the settled state.
    let end_s = findings["end_time_s"].as_f64().unwrap();
    let messages = &findings["messages"];
    for (topic, hz) in [("/tf", 5.0), ("/track", 10.0), ("/stations", 120.0)] {
        let n = messages[topic].as_f64().unwrap();
        assert!((n - end_s * hz).abs() <= 2.0, "{topic}: {n} in {end_s} s");
    }
    let recorded = &findings["final_track"];
    let settled = &report["track"];
    for side in ["left", "right"] {
        for key in ["tension_n", "shoe_ground_force_n"] {
            let a = recorded[side][key].as_array().unwrap();
            let b = settled[key][side].as_array().unwrap();
            assert_eq!(a.len(), b.len(), "{side} {key}");
            assert!(!a.is_empty(), "{side} {key}");
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                assert!(
                    (x - y).abs() <= 1e-9 * y.abs().max(1.0),
                    "{side} {key}[{i}]: recorded {x}, settle JSON {y}"
                );
            }
        }
        let (x, y) = (
            recorded[side]["tensioner_force_n"].as_f64().unwrap(),
            settled["tensioner_force_n"][side].as_f64().unwrap(),
        );
        assert!((x - y).abs() <= 1e-9 * y.abs(), "{side}: {x} vs {y}");
    }

    // The statics the recording plots the loads against: what `tracksim statics --json` solves
    // for the scene with its track, per station `load_with_track_n` (an independent path: the
    // statics command, not the recorder's caller). The solver is the same code, so 1e-9 relative
    // only allows for the decimal round trip of the JSON.
    let statics = common::json(&["statics", PAPER, "--json"]);
    let expected: Vec<(String, f64)> = statics["stations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let side = if s["side"] == "left" { "L" } else { "R" };
            let label = format!("{side}{}", s["index"]);
            (
                label,
                s["load_with_track_n"].as_f64().expect("with the track"),
            )
        })
        .collect();
    assert_eq!(expected.len(), 14);
    // The Python reader: the same in every /stations message (check_mcap.py checks), and these.
    let recorded = &findings["statics_loads_n"];
    for (label, y) in &expected {
        let x = recorded[label]
            .as_f64()
            .unwrap_or_else(|| panic!("{label}: {recorded}"));
        assert!(
            (x - y).abs() <= 1e-9 * y.abs(),
            "{label}: recorded statics {x}, statics JSON {y}"
        );
    }

    // The report compares with the same statics: the run was on its track.
    let summary = tracksim_report::report(&mcap, dir.path().join("report")).unwrap();
    assert_eq!(summary.stations.len(), expected.len());
    for row in &summary.stations {
        let y = expected.iter().find(|(l, _)| *l == row.label).unwrap().1;
        let x = row.analytic_load_n.unwrap();
        assert!(
            (x - y).abs() <= 1e-9 * y.abs(),
            "{}: the report's statics {x}, statics JSON {y}",
            row.label
        );
    }

    let rerun = rerun_check(&mcap);
    let series = &rerun["series"];
    for (topic, field) in [
        ("/stations", ".stations[].load_n"),
        ("/stations", ".stations[].beta_deg"),
        ("/stations", ".stations[].statics_load_n"),
        ("/hull", ".pitch_deg"),
        ("/ground", ".ground_reaction_n"),
        ("/track", ".left.tension_n[]"),
        ("/track", ".right.tensioner_force_n"),
    ] {
        let fields = series[topic]["scalar_fields"].as_array().unwrap();
        assert!(
            fields.iter().any(|f| f == field),
            "{topic} {field}: {fields:?}"
        );
    }
    // Rerun reads the settled loads back exactly (f64 all the way).
    let loads = series["/stations"]["last"][".stations[].load_n"]
        .as_array()
        .unwrap();
    let settled = report["stations"].as_array().unwrap();
    assert_eq!(loads.len(), settled.len());
    for (x, s) in loads.iter().zip(settled) {
        let (x, y) = (x.as_f64().unwrap(), s["load_n"].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-9 * y.abs(), "Rerun {x} vs settle {y}");
    }
    // And the statics beside them, in the stations' order.
    let loads = series["/stations"]["last"][".stations[].statics_load_n"]
        .as_array()
        .unwrap();
    assert_eq!(loads.len(), expected.len());
    for (x, (label, y)) in loads.iter().zip(&expected) {
        let x = x.as_f64().unwrap();
        assert!(
            (x - y).abs() <= 1e-9 * y.abs(),
            "{label}: Rerun statics {x}, statics JSON {y}"
        );
    }
    // Every body has its transform and its points; the ground plate is the extra entity.
    let bodies = report["bodies"].as_u64().unwrap();
    assert_eq!(rerun["transform_frames"].as_u64().unwrap(), bodies);
    assert_eq!(rerun["bodies"].as_u64().unwrap(), bodies + 1);
    assert!(rerun["body_points"].as_u64().unwrap() > 20 * bodies);
}
