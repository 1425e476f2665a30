//! The instrumented pad's drive-over (issue 7, rigid ground): scene keys and their errors, a short
//! drive-over of the 6-station hybrid vehicle recorded by `tracksim run`, its analysis against the
//! settled state, and `tracksim report --measured` with a measured CSV and with a bad one.

mod common;

use std::path::Path;

const HYBRID_DRIVE: &str = include_str!("../scenes/drive/heavy-6wheel-hybrid-drive.toml");

fn load(text: &str) -> Result<tracksim_scene::Scene, tracksim_scene::SceneError> {
    tracksim_scene::load_str("test/drive.toml", text, None)
}

#[test]
fn the_pad_and_drive_keys_are_checked_with_file_and_key() {
    let ok = load(HYBRID_DRIVE).unwrap();
    let pad = ok.track.as_ref().unwrap().instrumented_pad.unwrap();
    assert_eq!((pad.side, pad.shoe), (tracksim_scene::Side::Left, 50));
    let d = ok.drive.unwrap();
    assert!((d.speed_mps - 0.5 / 3.6).abs() < 1e-12 && d.distance_m == 10.0);

    let bad_side =
        HYBRID_DRIVE.replace("side = \"left\"\nshoe = 50", "side = \"middle\"\nshoe = 50");
    let e = load(&bad_side).unwrap_err().to_string();
    assert!(
        e.contains("test/drive.toml")
            && e.contains("track.instrumented_pad.side")
            && e.contains("\"middle\""),
        "{e}"
    );
    let bad_shoe = HYBRID_DRIVE.replace("shoe = 50", "shoe = 85");
    let e = load(&bad_shoe).unwrap_err().to_string();
    assert!(
        e.contains("track.instrumented_pad.shoe") && e.contains("1 to 84") && e.contains("85"),
        "{e}"
    );
    let bad_speed = HYBRID_DRIVE.replace("speed_kmh = 0.5", "speed_kmh = -1");
    let e = load(&bad_speed).unwrap_err().to_string();
    assert!(
        e.contains("drive.speed_kmh") && e.contains("positive"),
        "{e}"
    );
    let typo = HYBRID_DRIVE.replace("distance_m = 10.0", "distanse_m = 10.0");
    let e = load(&typo).unwrap_err().to_string();
    assert!(e.contains("drive") && e.contains("distanse_m"), "{e}");
    // A drive needs the track's sprockets.
    let paper = include_str!("../scenes/paper-7wheel-torsion.toml");
    let no_track = paper[..paper.find("[track]").unwrap()].to_string()
        + "\n[drive]\nspeed_kmh = 0.5\ndistance_m = 1.0\n";
    let e = load(&no_track).unwrap_err().to_string();
    assert!(e.contains("drive") && e.contains("[track]"), "{e}");
}

/// The short drive of the test: shoe 40 starts on the top run, 2.1 m of travel before it reaches
/// the ground ahead of L1 (shoe 27 is under L1 when settled, the pitch 0.165 m) and it is behind
/// the rear wheel L6 (under shoe 1) after 39 × 0.165 + 0.3 = 6.7 m: 7 m at the scene's 0.5 km/h,
/// 50 s simulated instead of the scene's 72 s. (Faster creeps load the wheels dynamically: at
/// 1 km/h L6 peaked 17 % above its settled load, at 2 km/h L5 10 %; docs/instrumented-pad.md.)
fn short_drive_scene(dir: &Path) -> std::path::PathBuf {
    let text = HYBRID_DRIVE
        .replace("shoe = 50", "shoe = 40")
        .replace("distance_m = 10.0", "distance_m = 7.0");
    let path = dir.join("hybrid-short-drive.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_drive_over_shows_one_peak_per_wheel_and_a_steady_top_run_tension() {
    let dir = tempfile::tempdir().unwrap();
    let scene = short_drive_scene(dir.path());
    let mcap = dir.path().join("drive.mcap");
    let json = common::json(&[
        "run",
        scene.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(json["settled"], true, "{json}");
    let drive = &json["drive"];
    assert!(drive["distance_m"].as_f64().unwrap() >= 7.0, "{drive}");
    assert!(drive["max_pin_gap_m"].as_f64().unwrap() < 0.005, "{drive}");

    // A measured trace: here the simulated one resampled every 5th sample and scaled by 0.95 (a
    // stand-in with known differences, not a measurement), with distances shifted by 2 m.
    let rec = tracksim_report::Recording::read(&mcap).unwrap();
    assert!(!rec.pad.is_empty(), "the recording has the /pad series");
    // Every channel decodes in the Python readers; in Rerun's conversion every numeric series
    // field is a Scalars column (the pad's too), every body has its transform and its points.
    let m = mcap.as_os_str();
    let text = common::python_readers(&[m, "--expect-track".as_ref()]);
    assert!(
        text.contains("decoded from the file's own schemas"),
        "{text}"
    );
    let rerun: serde_json::Value = serde_json::from_str(&common::python_readers(&[
        "--rerun".as_ref(),
        m,
        "--json".as_ref(),
    ]))
    .unwrap();
    let pad = rerun["series"]["/pad"]["scalar_fields"].as_array().unwrap();
    for f in [
        ".pressure_pa",
        ".platform_up_n",
        ".link_tension_n",
        ".distance_m",
    ] {
        assert!(pad.iter().any(|x| x == f), "/pad {f}: {pad:?}");
    }
    let bodies = json["bodies"].as_u64().unwrap();
    assert_eq!(rerun["transform_frames"].as_u64().unwrap(), bodies);
    assert_eq!(rerun["bodies"].as_u64().unwrap(), bodies + 1);
    // The pad trace keeps every step in Rerun too.
    assert_eq!(
        rerun["series"]["/pad"]["rows"].as_u64().unwrap() as usize,
        rec.pad.len()
    );
    let settle_end = json["settle_sim_s"].as_f64().unwrap();
    let mut csv = String::from(
        "# synthetic: the simulated trace x 0.95\ndistance_m,platform_up_n,link_tension_n\n",
    );
    let drive_samples: Vec<_> = rec.pad.iter().filter(|m| m.time_s > settle_end).collect();
    // The measured trace is itself averaged like a strain-gauge amplifier's output.
    let w = 12;
    for i in (w..drive_samples.len() - w).step_by(5) {
        let win = &drive_samples[i - w..=i + w];
        let f = win.iter().map(|m| m.platform_up_n).sum::<f64>() / win.len() as f64;
        let t = win.iter().map(|m| m.link_tension_n).sum::<f64>() / win.len() as f64;
        csv += &format!(
            "{:.4},{:.1},{:.1}\n",
            drive_samples[i].distance_m + 2.0,
            0.95 * f,
            t
        );
    }
    let measured = dir.path().join("measured.csv");
    std::fs::write(&measured, csv).unwrap();

    let out = dir.path().join("report");
    let summary = tracksim_report::report_with(&mcap, &out, Some(&measured)).unwrap();
    let a = summary.pad.expect("the drive-over is analysed");
    eprintln!("{}", serde_json::to_string_pretty(&a).unwrap());

    // One peak per road wheel, in order (front first), each within 10 % of the settled wheel load
    // times the share a centred shoe carries (from the settled wheel-on-shoe forces).
    assert_eq!(a.passages.len(), 6, "{a:?}");
    assert_eq!(a.peaks_counted, 6, "{a:?}");
    assert!(a.peaks_in_order, "{a:?}");
    assert!(a.centred_share > 0.9 && a.centred_share <= 1.0, "{a:?}");
    // The rear wheel, next to the driving sprocket, also carries the driving strand's pull
    // (docs/instrumented-pad.md): its peak reads higher, +8.4 % from the settle, +11.5 % from the
    // verified rest (a start 1 s later, with every aid off during that second: its peak moves by
    // 3 % with the start). It gets 15 %; the others 10 %.
    let last = a.passages.len() - 1;
    for (i, p) in a.passages.iter().enumerate() {
        let limit = if i == last { 0.15 } else { 0.10 };
        assert!(
            p.error_rel.abs() < limit,
            "{}: {:+.3} (limit {limit})",
            p.station,
            p.error_rel
        );
    }
    // The tension trace is continuous (every step sampled, no jump above 10 % of the top-run
    // tension between two filtered samples) and in the top run within 5 % of the settled one.
    let settled_top = a.settled_top_run_tension_n.unwrap();
    assert!(a.max_sample_gap_s < 0.0042 * 1.5, "{a:?}");
    assert!(a.max_tension_step_n < 0.10 * settled_top, "{a:?}");
    let e = a.top_run_vs_settled_rel.unwrap();
    assert!(e.abs() < 0.05, "top run {e:+.3}");

    // The measured trace overlaid: its peaks found, aligned by distance, 0.95 of the simulated
    // (the averaging of the stand-in flattens them a little more).
    let rows = a.measured.as_ref().unwrap();
    assert_eq!(rows.len(), 6);
    for r in rows {
        let d = r.difference_rel.unwrap();
        assert!(d > 0.0 && d < 0.10, "{}: {d:+.3}", r.station);
    }
    assert!(out.join(tracksim_report::pad::PAD_PNG).is_file());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("Instrumented pad") && md.contains("measured.csv"),
        "{md}"
    );

    // The command line writes the same, and a bad CSV names file, line and column.
    let (code, stdout, stderr) = common::tracksim(&[
        "report",
        mcap.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--measured",
        measured.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains(tracksim_report::pad::PAD_PNG), "{stdout}");
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "distance_m,platform_up_n\n0.0,100\n0.1,12x\n").unwrap();
    let (code, _, stderr) = common::tracksim(&[
        "report",
        mcap.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--measured",
        bad.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        stderr.contains("bad.csv:3") && stderr.contains("platform_up_n") && stderr.contains("12x"),
        "{stderr}"
    );
}
