//! Bad scenes: each gives a clear error that names the file and the key, and a non-zero exit.

use std::process::Command;

const PAPER: &str = include_str!("../scenes/paper-7wheel-torsion.toml");

/// Write `text` as a scene, run `tracksim check` on it, and return (exit code, stderr).
fn check(name: &str, text: &str) -> (i32, String) {
    run_on(name, text, &["check", "{}"])
}

/// Write `text` as `name.toml` and run `tracksim ARGS…` on it (`{}` in `args` is the scene's
/// path); (exit code, stderr).
fn run_on(name: &str, text: &str, args: &[&str]) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let path = path.to_str().unwrap();
    let args: Vec<&str> = args
        .iter()
        .map(|a| if *a == "{}" { path } else { a })
        .collect();
    let out = Command::new(env!("CARGO_BIN_EXE_tracksim"))
        .args(&args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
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
        // Between the stops the bars carry only 85 % of the weight: the hull rests on its bump
        // stops (the unconstrained solve would put L1 at 21.69°, past its stop).
        &["vehicle.left[", "rests on its bump stop", "85.1 %"],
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

// Issue 22: everything a scene can size is bounded, each error naming the key and the bound
// (crates/scene/src/limits.rs), before anything is allocated for it.

#[test]
fn a_huge_shoe_count_is_refused_before_any_allocation() {
    // 1e9 shoes once aborted the process on a 48 GB allocation; 1e6 ran for more than 30 s.
    for n in ["1000000000", "1000000", "1001"] {
        assert_error(
            "shoes",
            &replaced("shoes_per_side = 80", &format!("shoes_per_side = {n}")),
            &["track.shoes_per_side", "8 to 1000 shoes", n],
        );
    }
}

#[test]
fn a_huge_thread_count_is_refused() {
    assert_error(
        "threads",
        &replaced("[settle]\n", "[solver]\nthreads = 100000\n\n[settle]\n"),
        &["solver.threads", "at most 256", "100000"],
    );
}

#[test]
fn a_huge_thread_count_on_the_command_line_is_refused() {
    let (code, stderr) = run_on("paper", PAPER, &["settle", "{}", "--threads", "100000"]);
    // clap's usage error: exit 2, the flag and the range named.
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--threads") && stderr.contains("1..=256"),
        "{stderr}"
    );
}

#[test]
fn other_sizes_and_rates_are_bounded() {
    let cases: [(&str, String, &[&str]); 5] = [
        (
            "settle_time",
            replaced("[settle]\n", "[settle]\nmax_time_s = 1e6\n"),
            &["settle.max_time_s", "between", "600"],
        ),
        (
            "substeps",
            replaced("[settle]\n", "[solver]\nsubsteps = 100000\n\n[settle]\n"),
            &["solver.substeps", "at most 1000"],
        ),
        (
            "substep_rate",
            replaced(
                "[settle]\n",
                "[solver]\ndt_s = 1e-5\nsubsteps = 100\n\n[settle]\n",
            ),
            &["solver.substeps", "substeps a simulated second"],
        ),
        (
            "record_rate",
            replaced(
                "[settle]\n",
                "[outputs]\nrecord_rate_hz = 1e9\n\n[settle]\n",
            ),
            &["outputs.record_rate_hz", "1000"],
        ),
        (
            "teeth",
            replaced("teeth = ", "teeth = 100000 #"),
            &["track.sprocket.teeth", "6 to 100 teeth"],
        ),
    ];
    for (name, text, needles) in cases {
        assert_error(name, &text, needles);
    }
}

#[test]
fn a_soil_grid_too_fine_is_refused_naming_the_spacing() {
    const SOIL: &str = include_str!("../scenes/paper-7wheel-torsion-sandy-loam.toml");
    assert!(SOIL.contains("node_spacing_m = 0.05"));
    assert_error(
        "grid",
        &SOIL.replacen("node_spacing_m = 0.05", "node_spacing_m = 1e-4", 1),
        &["terrain.soil_patches[0].node_spacing_m", "grid nodes"],
    );
}

#[test]
fn a_drive_too_long_is_refused() {
    const DRIVE: &str = include_str!("../scenes/drive/paper-7wheel-torsion-drive.toml");
    for (from, to, needles) in [
        (
            "distance_m = 10.0",
            "distance_m = 1e7",
            &["drive.distance_m", "at most 1000 m"][..],
        ),
        (
            "speed_kmh = 0.5",
            "speed_kmh = 1e-6",
            &["drive.speed_kmh", "at most 3600 s"][..],
        ),
    ] {
        assert!(DRIVE.contains(from));
        assert_error("drive", &DRIVE.replacen(from, to, 1), needles);
    }
}

// Issue 22, item 3: `check` runs every geometric check the simulation makes.

#[test]
fn a_track_whose_centre_line_misses_the_road_wheels_fails_check() {
    // Only `settle --track` refused it before: the guide would stand between no discs.
    assert_error(
        "track_off_wheels",
        &replaced("centre_y_m = 1.395", "centre_y_m = 1.0"),
        &["vehicle.left[0]", "does not straddle the track's guide"],
    );
}

#[test]
fn an_arm_mass_centre_out_of_reach_fails_check() {
    // Ten arm lengths from the pivot: the simulation then never settled.
    assert_error(
        "arm_cg",
        &replaced("cg_from_pivot_m = 0.23", "cg_from_pivot_m = 4.6"),
        &[
            "vehicle.arms.trailing.cg_from_pivot_m",
            "between its pivot and its wheel",
        ],
    );
}

#[test]
fn an_absurd_bar_diameter_names_the_key() {
    // 1e6 m once gave "the equilibrium solve diverged" and no key.
    assert_error(
        "bar",
        &replaced("diameter_m = 0.058", "diameter_m = 1000000.0"),
        &[
            "vehicle.springs.bar.torsion_bar.diameter_m",
            "smaller than its active length",
        ],
    );
}

#[test]
fn a_bar_too_soft_to_hold_the_hull_names_the_bump_stop() {
    // The drop settle names the bump stop (crates/sim/tests/hybrid_statics.rs); so must check.
    assert_error(
        "soft_bar",
        &replaced("diameter_m = 0.058", "diameter_m = 0.02"),
        &["rests on its bump stop", "cannot carry the weight"],
    );
}

#[test]
fn an_idler_inside_the_loop_fails_check() {
    // Moved between the road wheels the idler no longer bounds the loop: its tensioner cannot
    // change the loop's length.
    assert_error(
        "idler_inside",
        &replaced("x_m = 3.29", "x_m = 1.0"),
        &["track.shoes_per_side", "move the idler"],
    );
}

#[test]
fn the_drop_settle_names_the_bump_stop_of_a_bar_too_soft_as_the_statics_do() {
    let (code, stderr) = run_on(
        "soft",
        &replaced("diameter_m = 0.058", "diameter_m = 0.02"),
        &["settle", "{}", "--no-track", "--from-drop"],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("rests on its bump stop") && stderr.contains("vehicle.left["),
        "{stderr}"
    );
}

#[test]
fn a_stiffness_step_too_fine_is_refused() {
    // 1e-9° once meant 1.8e11 rows: no answer within 10 s.
    let (code, stderr) = run_on("paper", PAPER, &["stiffness", "{}", "--step-deg", "1e-9"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("--step-deg: must be at least 0.01"),
        "{stderr}"
    );
}

#[test]
fn a_part_placed_at_the_end_of_the_float_range_names_its_key() {
    // Found by the fuzzer (seed 1, input 3005): a return roller at x = f64::MAX made the track's
    // sag model ask for a vector of 1.8e310 points ("capacity overflow", a panic).
    assert!(PAPER.contains("x_m = 2.30\nz_m = 0.43"));
    assert_error(
        "roller_far",
        &replaced(
            "x_m = 2.30\nz_m = 0.43",
            "x_m = 1.7976931348623157e308\nz_m = 0.43",
        ),
        &[
            "track.return_rollers[0].x_m",
            "within 100 m of the hull origin",
        ],
    );
}

#[test]
fn a_part_of_absurd_size_names_its_key() {
    // Found by the fuzzer (seed 1, input 6283): a guide 1e300 m high panicked in parry's EPA
    // (index out of bounds) when the shoes met the wheels.
    assert_error(
        "guide",
        &replaced("guide_height_m = ", "guide_height_m = 1e300 #"),
        &["track.guide_height_m", "at most 100 m"],
    );
}

#[test]
fn a_preload_of_next_to_nothing_does_not_panic() {
    // Found by the fuzzer (seed 1, input 10321): with the smallest positive preload the top run's
    // sag overflowed to NaN and sorting the loop's arc lengths panicked. The run is now left
    // straight there, as a fixed tensioner's; the loop still has to close.
    let text = PAPER.replacen("preload_n = ", "preload_n = 2.2250738585072014e-308 #", 1);
    assert!(text != PAPER, "the paper scene has a tensioner preload");
    let (code, stderr) = check("preload", &text);
    assert!(code == 0 || code == 1, "{code}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
