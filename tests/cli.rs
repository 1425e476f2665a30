//! The command line as a user meets it: tables, the JSON contract, design --write, the default scene.

mod common;

use common::{json, tracksim};
use std::process::Command;

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/paper-7wheel-torsion.toml"
);
const HYBRID: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/heavy-6wheel-hybrid.toml"
);

#[test]
fn statics_table_puts_table1_beside_ours() {
    let (code, stdout, stderr) = tracksim(&["statics", PAPER]);
    assert_eq!(code, 0, "{stderr}");
    for header in [
        "station",
        "load_N",
        "T1_calc_N",
        "d_calc_%",
        "T1_meas_N",
        "d_meas_%",
    ] {
        assert!(stdout.contains(header), "{header} in:\n{stdout}");
    }
    // Row L1: our load, Table 1's calculated 24385 and measured left 22143.
    let l1 = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("L1 "))
        .unwrap();
    assert!(l1.contains("24385") && l1.contains("22143"), "{l1}");
}

#[test]
fn statics_json_has_the_contract_keys() {
    for path in [PAPER, HYBRID] {
        let v = json(&["statics", path, "--json"]);
        for k in ["weight_n", "sprung_weight_n", "total_load_n"] {
            assert!(v[k].as_f64().unwrap() > 0.0, "{k}");
        }
        assert!(v["scene"].is_string());
        for k in ["pitch_deg", "roll_deg", "heave_m", "clearance_m"] {
            assert!(v["hull"][k].is_f64(), "hull.{k}");
        }
        let stations = v["stations"].as_array().unwrap();
        assert!(stations.len() >= 10);
        for s in stations {
            assert!(matches!(s["side"].as_str(), Some("left" | "right")));
            assert!(s["index"].as_u64().unwrap() >= 1);
            for k in [
                "pivot_x_m",
                "contact_x_m",
                "beta_deg",
                "beta0_deg",
                "load_n",
                "spring_torque_nm",
                "stiffness_n_per_m",
            ] {
                assert!(s[k].is_f64(), "stations[].{k}");
            }
        }
        let total: f64 = stations.iter().map(|s| s["load_n"].as_f64().unwrap()).sum();
        assert!((total - v["weight_n"].as_f64().unwrap()).abs() < 1e-9 * total);
    }
}

#[test]
fn design_write_then_statics_is_level_at_the_clearance() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("designed.toml");
    let out_s = out.to_str().unwrap();
    let (code, stdout, stderr) =
        tracksim(&["design", PAPER, "--clearance-m", "0.46", "--write", out_s]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("wrote"));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("# The 7-station torsion-bar vehicle"),
        "comments are kept"
    );
    let v = json(&["statics", out_s, "--json"]);
    assert!(v["hull"]["pitch_deg"].as_f64().unwrap().abs() < 1e-6);
    assert!((v["hull"]["clearance_m"].as_f64().unwrap() - 0.46).abs() < 1e-6);
    // Nothing half-written is left beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn design_to_table1_targets_reproduces_the_scene() {
    let v = json(&[
        "design",
        PAPER,
        "--target-loads-n",
        "24385,32973,37272,36116,30658,30658,35308",
        "--json",
    ]);
    for s in v["stations"].as_array().unwrap() {
        // The scene's free angles are this design's, to the 1e-6° they are written with.
        let (was, now) = (
            s["beta0_before_deg"].as_f64().unwrap(),
            s["beta0_deg"].as_f64().unwrap(),
        );
        assert!((was - now).abs() < 2e-6, "{s}");
    }
}

#[test]
fn design_rejects_a_wrong_number_of_targets() {
    let (code, _, stderr) = tracksim(&["design", PAPER, "--target-loads-n", "30000,30000"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("7 stations per side"), "{stderr}");
}

#[test]
fn run_without_a_scene_uses_the_embedded_paper_vehicle_from_any_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .arg("run")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("paper-7wheel-torsion"), "{stdout}");
    // The main job simulates the tracks, verifies the rest, prints the loads against the statics
    // with the track and Table 1's measured columns, and writes its JSON and MCAP into
    // out/<scene>/ (the README names the folder).
    assert!(
        stdout.contains("analytic: the statics with the track")
            && stdout.contains("measured_N")
            && stdout.contains("verified at the physical settings"),
        "{stdout}"
    );
    let folder = dir.path().join("out/paper-7wheel-torsion");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("settle.json")).unwrap())
            .unwrap();
    assert_eq!(json["settled"], serde_json::Value::Bool(true));
    assert_eq!(json["analytic_model"], "statics_with_track");
    assert!(json["track"].is_object() && json["verification"]["passed"] == true);
    let mcap = std::fs::metadata(folder.join("run.mcap")).unwrap();
    assert!(mcap.len() > 10_000, "{} bytes", mcap.len());
}

#[test]
fn stiffness_table_has_ratio_one_at_the_static_angle() {
    let v = json(&["stiffness", PAPER, "--json", "--step-deg", "1"]);
    for s in v["stations"].as_array().unwrap() {
        let bs = s["static_beta_deg"].as_f64().unwrap();
        let nearest = s["points"]
            .as_array()
            .unwrap()
            .iter()
            .min_by(|a, b| {
                let da = (a["beta_deg"].as_f64().unwrap() - bs).abs();
                let db = (b["beta_deg"].as_f64().unwrap() - bs).abs();
                da.total_cmp(&db)
            })
            .unwrap();
        // Within half a degree of β_s the ratio is within a few per cent of 1 (Figure 4's slope).
        assert!(
            (nearest["c_ratio"].as_f64().unwrap() - 1.0).abs() < 0.03,
            "{nearest}"
        );
    }
}
