//! `tracksim settle` and `tracksim run` as CI and other tools use them: the JSON contract, repeatable
//! output, threads, expectations and their exit codes, divergence errors.

mod common;

use common::{json as settle_json, tracksim};

use serde_json::Value;

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/paper-7wheel-torsion.toml"
);
const PAPER_TEXT: &str = include_str!("../scenes/paper-7wheel-torsion.toml");

fn scene_file(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn settle_json_has_the_contract_keys_and_matches_the_statics() {
    let v = settle_json(&["settle", PAPER, "--no-track", "--json"]);
    assert_eq!(v["scene"], "paper-7wheel-torsion");
    assert_eq!(v["settled"], true);
    for k in [
        "settle_sim_s",
        "wall_s",
        "dt_s",
        "weight_n",
        "ground_reaction_n",
    ] {
        assert!(v[k].is_f64(), "{k}");
    }
    for k in ["steps", "bodies", "joints", "threads"] {
        assert!(v[k].is_u64(), "{k}");
    }
    for k in ["pitch_deg", "roll_deg", "heave_m"] {
        assert!(v["hull"][k].is_f64(), "hull.{k}");
    }
    for k in [
        "max_spring_law_error_rel",
        "max_hull_speed_mps",
        "load_drift_rel",
    ] {
        assert!(v["diagnostics"][k].is_f64(), "diagnostics.{k}");
    }
    assert!(
        v["diagnostics"]["max_pin_gap_m"].is_null(),
        "no track: null"
    );
    let weight = v["weight_n"].as_f64().unwrap();
    assert!((v["ground_reaction_n"].as_f64().unwrap() - weight).abs() < 1e-3 * weight);
    let stations = v["stations"].as_array().unwrap();
    assert_eq!(stations.len(), 14);
    for s in stations {
        assert!(matches!(s["side"].as_str(), Some("left" | "right")));
        assert!((1..=7).contains(&s["index"].as_u64().unwrap()));
        for k in ["beta_deg", "load_n", "spring_torque_nm", "analytic_load_n"] {
            assert!(s[k].is_f64(), "stations[].{k}");
        }
        // The bar: within 0.5 % of the analytic statics.
        let (q, a) = (
            s["load_n"].as_f64().unwrap(),
            s["analytic_load_n"].as_f64().unwrap(),
        );
        assert!(((q - a) / a).abs() < 0.005, "{s}");
    }
}

/// The JSON without its wall-clock fields.
fn without_wall_time(mut v: Value) -> Value {
    v.as_object_mut().unwrap().remove("wall_s");
    if let Some(verification) = v["verification"].as_object_mut() {
        verification.remove("wall_s");
    }
    v
}

#[test]
fn settle_json_is_bit_identical_run_after_run() {
    let a = settle_json(&["settle", PAPER, "--no-track", "--json"]);
    let b = settle_json(&["settle", PAPER, "--no-track", "--json"]);
    // serde_json prints f64 exactly (shortest round-trip), so equal text is equal bits.
    assert_eq!(
        serde_json::to_string(&without_wall_time(a)).unwrap(),
        serde_json::to_string(&without_wall_time(b)).unwrap()
    );
}

#[test]
fn one_and_two_threads_agree() {
    let one = settle_json(&["settle", PAPER, "--no-track", "--json", "--threads", "1"]);
    let two = settle_json(&["settle", PAPER, "--no-track", "--json", "--threads", "2"]);
    assert_eq!(
        (one["threads"].as_u64(), two["threads"].as_u64()),
        (Some(1), Some(2))
    );
    for (x, y) in one["stations"]
        .as_array()
        .unwrap()
        .iter()
        .zip(two["stations"].as_array().unwrap())
    {
        let (a, b) = (x["load_n"].as_f64().unwrap(), y["load_n"].as_f64().unwrap());
        assert!(((a - b) / a).abs() < 1e-9, "{a} vs {b}");
    }
}

#[test]
fn from_statics_starts_at_the_analytic_pose_and_settles_sooner() {
    // The paper scene starts from the analytic pose; the same scene with a drop start settles later,
    // and `--from-statics` overrides the scene's start.
    let dir = tempfile::tempdir().unwrap();
    let from = "initial_pose = \"statics\"";
    assert!(PAPER_TEXT.contains(from));
    let dropped = scene_file(
        &dir,
        "paper-drop.toml",
        &PAPER_TEXT.replacen(from, "initial_pose = \"drop\"", 1),
    );
    let own = settle_json(&["settle", PAPER, "--no-track", "--json"]);
    let drop = settle_json(&["settle", &dropped, "--no-track", "--json"]);
    let stat = settle_json(&["settle", &dropped, "--no-track", "--json", "--from-statics"]);
    assert_eq!(own["initial_pose"], "statics");
    assert_eq!(drop["initial_pose"], "drop");
    assert_eq!(stat["initial_pose"], "statics");
    assert!(stat["settle_sim_s"].as_f64().unwrap() < drop["settle_sim_s"].as_f64().unwrap());
    // The scene's own start and the override are the same run.
    assert_eq!(own["steps"], stat["steps"]);
}

#[test]
fn run_checks_the_scene_expectations_and_fails_when_one_fails() {
    let dir = tempfile::tempdir().unwrap();
    // The shipped expectations hold.
    let (code, stdout, stderr) = tracksim(&["run", PAPER, "--no-track"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("pass expect.loads_vs_statics_rel"),
        "{stdout}"
    );
    // An impossible one fails the run, with the measured value printed.
    let strict = PAPER_TEXT.replace(
        "loads_vs_statics_rel = 0.005",
        "loads_vs_statics_rel = 1e-12",
    );
    let path = scene_file(&dir, "strict.toml", &strict);
    let (code, stdout, stderr) = tracksim(&["run", &path, "--no-track"]);
    assert_eq!(code, 1, "{stdout}");
    assert!(
        stdout.contains("FAIL expect.loads_vs_statics_rel"),
        "{stdout}"
    );
    assert!(stderr.contains("1 of 8 expectations failed"), "{stderr}");
}

#[test]
fn run_on_a_folder_gives_one_verdict_per_scene() {
    let dir = tempfile::tempdir().unwrap();
    scene_file(&dir, "a_good.toml", PAPER_TEXT);
    scene_file(
        &dir,
        "b_strict.toml",
        &PAPER_TEXT.replace("settle_within_s = 8.0", "settle_within_s = 0.01"),
    );
    scene_file(
        &dir,
        "c_broken.toml",
        &PAPER_TEXT.replace("mass_kg = 190.0", "mass_kg = -1.0"),
    );
    let (code, stdout, _) = tracksim(&["run", dir.path().to_str().unwrap(), "--no-track"]);
    assert_eq!(code, 1);
    let lines: Vec<_> = stdout.lines().collect();
    assert!(
        lines[0].starts_with("PASS") && lines[0].contains("a_good.toml"),
        "{stdout}"
    );
    assert!(
        lines[1].starts_with("FAIL") && lines[1].contains("expect.settle_within_s"),
        "{stdout}"
    );
    assert!(
        lines[2].starts_with("FAIL") && lines[2].contains("vehicle.wheels.road.mass_kg"),
        "{stdout}"
    );
}

#[test]
fn a_far_too_soft_torsion_bar_stops_with_an_error_naming_the_station() {
    let dir = tempfile::tempdir().unwrap();
    let soft = PAPER_TEXT.replace("diameter_m = 0.058", "diameter_m = 0.02");
    let path = scene_file(&dir, "soft.toml", &soft);
    let (code, stdout, stderr) = tracksim(&["settle", &path, "--no-track", "--json"]);
    assert_eq!(code, 1);
    assert!(stdout.is_empty(), "no result on stdout: {stdout}");
    // Whichever arm reaches its stop first is named, by label and by its place in the file.
    let named = (1..=7).any(|i| {
        stderr.contains(&format!("station L{i} ")) || stderr.contains(&format!("station R{i} "))
    });
    assert!(
        named && stderr.contains("vehicle.left[") && stderr.contains("bump stop"),
        "{stderr}"
    );
}

#[test]
fn outputs_json_is_written_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("result.json");
    let text = PAPER_TEXT.replace(
        "[terrain]",
        &format!("[outputs]\njson = {:?}\n\n[terrain]", out.to_str().unwrap()),
    );
    let path = scene_file(&dir, "out.toml", &text);
    let (code, _, stderr) = tracksim(&["run", &path, "--no-track"]);
    assert_eq!(code, 0, "{stderr}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["settled"], true);
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// A tracked vehicle that cannot settle in its time says why: `settle` prints its JSON with
/// `settled: false` and every criterion that failed, then exits non-zero with them. (0.6 s is a
/// third of the 1.76 s the paper vehicle needs on its tracks from the analytic pose.)
#[test]
fn a_run_that_does_not_settle_exits_non_zero_and_says_which_criteria_failed() {
    let dir = tempfile::tempdir().unwrap();
    let text = PAPER_TEXT.replacen(
        "[settle]\ninitial_pose = \"statics\"",
        "[settle]\ninitial_pose = \"statics\"\nmax_time_s = 0.6",
        1,
    );
    assert_ne!(text, PAPER_TEXT, "the scene's [settle] section moved");
    let path = scene_file(&dir, "short.toml", &text);
    let (code, stdout, stderr) = tracksim(&["settle", &path, "--json"]);
    assert_eq!(code, 1, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).expect("the JSON is still printed");
    assert_eq!(v["settled"], Value::Bool(false));
    assert!(v["verification"].is_null(), "{}", v["verification"]);
    let because: Vec<&str> = v["not_settled_because"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    assert!(!because.is_empty());
    assert!(
        stderr.contains("short.toml")
            && stderr.contains("did not settle (not within settle.max_time_s = 0.6 s)"),
        "{stderr}"
    );
    for m in &because {
        assert!(stderr.contains(m), "{m} not in: {stderr}");
    }
    println!("{stderr}");
}
