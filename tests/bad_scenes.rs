//! Bad scenes: each gives a clear error that names the file and the key, and a non-zero exit.

use std::process::Command;

const PAPER: &str = include_str!("../scenes/paper-7wheel-torsion.toml");

/// Write `text` as a scene, run `tracksim check` on it, and return (exit code, stderr).
fn check(name: &str, text: &str) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.code().unwrap_or(-1), stderr)
}

fn replaced(from: &str, to: &str) -> String {
    assert!(PAPER.contains(from), "the paper scene has `{from}`");
    PAPER.replacen(from, to, 1)
}

/// The paper scene with a `[track.…]` section added (it carries none of its own: the defaults
/// settle it).
fn with_section(section: &str) -> String {
    replaced(
        "[track.sprocket]",
        &format!("{section}\n\n[track.sprocket]"),
    )
}

fn assert_error(name: &str, text: &str, needles: &[&str]) {
    let (code, stderr) = check(name, text);
    assert_eq!(code, 1, "{name}: exit code, stderr: {stderr}");
    assert!(
        stderr.contains(&format!("{name}.toml")),
        "the error names the file: {stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "{name}: expected `{n}` in: {stderr}");
    }
}

#[test]
fn the_reference_scene_checks() {
    let (code, stderr) = check("good", PAPER);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn missing_required_key() {
    assert_error(
        "missing",
        &replaced("mass_kg = 41750.575\n", ""),
        &["vehicle.hull", "missing field `mass_kg`"],
    );
}

#[test]
fn negative_mass() {
    assert_error(
        "negative",
        &replaced("mass_kg = 190.0", "mass_kg = -190.0"),
        &["vehicle.wheels.road.mass_kg", "must be positive"],
    );
}

#[test]
fn unknown_soil_name() {
    let text = format!(
        "{PAPER}\n[[terrain.soil_patches]]\nsoil = \"moon_dust\"\nx_min_m = 0.0\nx_max_m = 5.0\ny_min_m = -2.0\ny_max_m = 2.0\n"
    );
    assert_error(
        "soil",
        &text,
        &[
            "terrain.soil_patches[0].soil",
            "unknown soil `moon_dust`",
            "dry_sand",
        ],
    );
}

#[test]
fn wheel_that_cannot_reach_the_ground() {
    assert_error(
        "reach",
        &replaced(
            "pivot_m = [0.66, 1.25, 0.02]",
            "pivot_m = [0.66, 1.25, 1.5]",
        ),
        &["vehicle.left[3]", "cannot reach the ground"],
    );
}

#[test]
fn arm_past_its_stop() {
    assert_error(
        "stop",
        &replaced("bump_stop_deg = -20.0", "bump_stop_deg = 25.0"),
        &["vehicle.left[0]", "bump stop", "21.69°"],
    );
}

#[test]
fn inverted_stops() {
    assert_error(
        "stops",
        &replaced("rebound_stop_deg = 50.0", "rebound_stop_deg = -30.0"),
        &[
            "vehicle.arms.trailing.bump_stop_deg",
            "below the rebound stop",
        ],
    );
}

#[test]
fn non_numeric_value() {
    assert_error(
        "type",
        &replaced("length_m = 0.46", "length_m = \"long\""),
        &[
            "vehicle.arms.trailing.length_m",
            "invalid type: string \"long\", expected f64",
        ],
    );
}

#[test]
fn unknown_key_is_not_ignored() {
    assert_error(
        "typo",
        &replaced("mass_kg = 140.0", "masss_kg = 140.0"),
        &["vehicle.arms.trailing.masss_kg", "unknown field `masss_kg`"],
    );
}

#[test]
fn unknown_template_name() {
    assert_error(
        "template",
        &replaced("spring = \"bar\"", "spring = \"barr\""),
        &["vehicle.left[0].spring", "no spring named `barr`", "`bar`"],
    );
}

#[test]
fn syntax_error_has_a_line() {
    assert_error(
        "syntax",
        &replaced("[vehicle.hull]", "[vehicle.hull"),
        &["syntax.toml:", "(syntax)"],
    );
}

#[test]
fn a_contact_prediction_distance_must_be_positive() {
    assert_error(
        "prediction",
        &with_section("[track.solver]\ncontact_prediction_distance_m = 0.0"),
        &[
            "track.solver.contact_prediction_distance_m",
            "must be positive",
        ],
    );
}

#[test]
fn a_track_start_pose_must_be_drop_or_statics() {
    assert_error(
        "track_start",
        &with_section("[track.settle]\ninitial_pose = \"sideways\"\ndrop_height_m = 0.045"),
        &["track.settle.initial_pose", "sideways"],
    );
}

#[test]
fn a_track_drop_height_must_not_be_negative() {
    assert_error(
        "track_drop",
        &with_section("[track.settle]\ndrop_height_m = -0.01"),
        &["track.settle.drop_height_m", "negative"],
    );
}

#[test]
fn a_settling_connector_cannot_be_lighter_than_the_connector() {
    // The paper connector weighs 3 kg: a settling inertia of 2 kg would need a downward pull.
    assert_error(
        "track_connector_inertia",
        &with_section("[track.settle]\nconnector_inertial_mass_kg = 2.0"),
        &[
            "track.settle.connector_inertial_mass_kg",
            "at least the connector's mass, 3 kg",
        ],
    );
}

#[test]
fn the_settle_iterations_must_be_at_least_one() {
    assert_error(
        "track_settle_iterations",
        &with_section("[track.settle]\ninternal_pgs_iterations = 0"),
        &["track.settle.internal_pgs_iterations", "at least 1"],
    );
}

#[test]
fn a_settling_hull_mass_must_be_positive() {
    assert_error(
        "track_hull_inertia",
        &with_section("[track.settle]\nhull_inertial_mass_kg = 0.0"),
        &["track.settle.hull_inertial_mass_kg", "positive"],
    );
}
