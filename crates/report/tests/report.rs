//! The report of a recording of the paper scene: the pictures and the Markdown.

use std::path::Path;

use tracksim_record::{Recorder, RecorderOptions};
use tracksim_sim::{SimOptions, Simulation};

fn paper_scene() -> tracksim_scene::Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let mut scene = tracksim_scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    scene.track = None;
    scene
}

/// Record `steps` steps (None: settle) of the paper scene; return the path.
fn record(path: &Path, steps: Option<u64>) -> std::path::PathBuf {
    let scene = paper_scene();
    let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
    let mut rec = Recorder::create(path, &scene, RecorderOptions::from_scene(&scene)).unwrap();
    rec.record(&sim).unwrap();
    match steps {
        None => {
            // Replay of a settle (deterministic): frictionless, as settle() runs.
            let report = Simulation::new(&scene, &SimOptions::default())
                .unwrap()
                .settle(|_, _| {})
                .unwrap();
            sim.set_ground_friction(0.0);
            for _ in 0..report.steps {
                sim.step().unwrap();
                rec.record(&sim).unwrap();
            }
            rec.finish(&report).unwrap()
        }
        Some(n) => {
            for _ in 0..n {
                sim.step().unwrap();
                rec.record(&sim).unwrap();
            }
            rec.finish_interrupted(&serde_json::Value::Null).unwrap()
        }
    }
}

fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert!(
        bytes.len() > 10_000,
        "{}: {} bytes, a blank picture?",
        path.display(),
        bytes.len()
    );
    (w, h)
}

#[test]
fn report_of_a_settled_run() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = record(&dir.path().join("paper.mcap"), None);
    let out = dir.path().join("report");
    let s = tracksim_report::report(&mcap, &out).unwrap();
    assert_eq!(s.scene, "paper-7wheel-torsion");
    assert_eq!(s.status, "complete");
    assert_eq!(s.pictures.len(), 3);
    for p in &s.pictures {
        let (w, h) = png_size(p);
        assert!(w >= 1000 && h >= 600, "{}: {w}x{h}", p.display());
    }
    // Settled to the statics (the scene expects 0.5 %; measured 0.005 %).
    assert_eq!(s.stations.len(), 14);
    assert!(s.max_load_error_vs_analytic_rel.unwrap() < 1e-3);
    // Table 1 joined by station and side.
    let l1 = &s.stations[0];
    assert_eq!((l1.label.as_str(), l1.index), ("L1", 1));
    assert_eq!(l1.calculated_n, Some(24385.0));
    let r7 = s.stations.iter().find(|r| r.label == "R7").unwrap();
    let table = tracksim_scene::reference::builtin("paper-table1").unwrap();
    assert_eq!(r7.measured_n, Some(table.rows[6].right_n));
    assert_eq!(r7.measured_average_n, Some(table.rows[6].average_n));

    let md = std::fs::read_to_string(&s.markdown).unwrap();
    for needle in [
        "# tracksim report: paper-7wheel-torsion",
        "| status | **complete** |",
        "measured avg",
        "24.39", // Table 1 calculated L1, kN
        "![wheel loads](wheel-loads.png)",
        "![settling](settling.png)",
        "![c/c_s](stiffness-ratio.png)",
        "| settled | yes, after",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}:\n{md}");
    }
    // Nothing but the four outputs (no temporary files left).
    let mut names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "report.md",
            "settling.png",
            "stiffness-ratio.png",
            "wheel-loads.png"
        ]
    );
}

#[test]
fn report_of_an_interrupted_run_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = record(&dir.path().join("cut.mcap"), Some(40));
    let s = tracksim_report::report(&mcap, dir.path().join("r")).unwrap();
    assert_eq!(s.status, "interrupted");
    assert!((s.end_time_s - 40.0 / 120.0).abs() < 1e-9);
    let md = std::fs::read_to_string(&s.markdown).unwrap();
    assert!(
        md.contains("**interrupted**") && md.contains("Ctrl-C"),
        "{md}"
    );
}

#[test]
fn errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let bogus = dir.path().join("bogus.mcap");
    std::fs::write(&bogus, b"not an mcap file").unwrap();
    let err = tracksim_report::report(&bogus, dir.path().join("r")).unwrap_err();
    assert!(err.to_string().contains("bogus.mcap"), "{err}");
    let missing = dir.path().join("missing.mcap");
    let err = tracksim_report::report(&missing, dir.path().join("r")).unwrap_err();
    assert!(
        err.to_string().contains("missing.mcap") && err.to_string().contains("reading"),
        "{err}"
    );
}
