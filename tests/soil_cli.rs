//! `tracksim settle` on a soil patch: the `"soil"` part of the JSON contract, the human summary,
//! and the clear error when the step cannot resolve the soil's stiffness.

mod common;

use common::{json, tracksim};

const SOIL_SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/paper-7wheel-torsion-sandy-loam.toml"
);

#[test]
fn settle_json_on_soil_has_the_soil_keys_and_the_soil_carries_the_weight() {
    let v = json(&["settle", SOIL_SCENE, "--no-track", "--json"]);
    assert_eq!(v["settled"], true);
    let s = &v["soil"];
    assert_eq!(s["name"], "sandy_loam_lll_15");
    assert_eq!(s["per"], "wheel");
    for k in [
        "max_sinkage_m",
        "mean_sinkage_m",
        "peak_pressure_pa",
        "mean_pressure_pa",
        "normal_force_n",
    ] {
        assert!(s[k].as_f64().unwrap() > 0.0, "soil.{k}");
    }
    // Bare wheels: no track, no Rowland figure.
    assert!(s["rowland_mmp_pa"].is_null());
    for side in ["left", "right"] {
        let z = s["shoe_sinkage_m"][side].as_array().unwrap();
        assert_eq!(z.len(), 7, "one per wheel");
        assert!(z.iter().all(|z| z.as_f64().unwrap() > 0.0));
    }
    let w = v["weight_n"].as_f64().unwrap();
    let f = s["normal_force_n"].as_f64().unwrap();
    assert!((f / w - 1.0).abs() < 0.005, "{f} vs {w}");
    // On flat rigid ground: null.
    let rigid = json(&[
        "settle",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/paper-7wheel-torsion.toml"
        ),
        "--no-track",
        "--json",
    ]);
    assert!(rigid["soil"].is_null());
}

#[test]
fn human_output_on_soil_lists_sinkage_per_wheel() {
    let (code, out, _) = tracksim(&["settle", SOIL_SCENE, "--no-track"]);
    assert_eq!(code, 0);
    assert!(out.contains("soil sandy_loam_lll_15: sinkage max"), "{out}");
    assert!(out.contains("left wheels on the soil"), "{out}");
}

#[test]
fn a_step_too_long_for_the_soil_is_a_clear_error() {
    let text = std::fs::read_to_string(SOIL_SCENE)
        .unwrap()
        .replace("[terrain]", "[solver]\ndt_s = 0.05\n\n[terrain]");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("coarse.toml");
    std::fs::write(&path, text).unwrap();
    let (code, _, err) = tracksim(&["settle", path.to_str().unwrap(), "--no-track"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("too large for the soil") && err.contains("use dt_s ≤"),
        "{err}"
    );
}
