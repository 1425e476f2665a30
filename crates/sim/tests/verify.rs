//! The verification after a settle (issue 20, item 3): the settled vehicle held 1 s at its
//! physical settings, every reading taken after it, and a settle-only setting that changes the
//! answer caught.
//!
//! Limits: the (a load may move 0.5 %, the hull 1 mm; pins 0.5 mm). The physical
//! settings are the scene's own; nothing here comes from the code under test.

use tracksim_scene::Scene;
use tracksim_sim::{SimOptions, Simulation, VERIFY_HOLD_S};

fn paper_text() -> String {
    let path = format!(
        "{}/../../scenes/paper-7wheel-torsion.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).expect("scene file")
}

fn load(text: &str) -> Scene {
    tracksim_scene::load_str("paper-7wheel-torsion.toml", text, None).expect("scene")
}

#[test]
fn the_settled_paper_vehicle_holds_still_at_its_physical_settings() {
    let scene = load(&paper_text());
    let mut sim = Simulation::new(&scene, &SimOptions::default()).expect("simulation");
    let r = sim.settle(|_, _| {}).expect("settle");
    assert!(r.settled, "not settled: {:?}", r.not_settled_because);
    let v = r.verification.as_ref().expect("a verification");
    println!("{v:?}");
    assert!((v.hold_s - VERIFY_HOLD_S).abs() < 1e-9 && VERIFY_HOLD_S >= 1.0);
    assert!(v.passed && v.moved.is_empty());
    assert!(v.load_change_rel <= 5e-3, "{v:?}");
    assert!(v.hull_drift_m <= 1e-3, "{v:?}");
    assert!(v.max_pin_gap_m.expect("a track") <= 5e-4, "{v:?}");
    assert!(v.tension_change_rel.expect("a track") <= 5e-3, "{v:?}");
    // What is reported is the state after the hold: the loads of the report are the ones the
    // vehicle stands on now, and no settling aid is left.
    let now: Vec<f64> = sim.station_states().iter().map(|s| s.load_n).collect();
    let reported: Vec<f64> = r.stations.iter().map(|s| s.load_n).collect();
    assert_eq!(now, reported);
    assert!(!sim.aids().enabled);
    assert!(
        sim.aid_arm_damping_nm_s_per_rad()
            .iter()
            .all(|c| c.is_finite())
    );
}

/// The paper scene's former tuning: 4 substeps, the connectors moving with the shoe's inertial
/// mass (27 kg for 3 kg), the hull with a tenth of its own, 8 PGS iterations with friction in
/// every one. Those settings close the pins further than the physical model does (0.23 mm
/// against 0.41–0.72 mm at the real masses, docs/simulation.md), so when they end the loop
/// lengthens and the vehicle moves: the verification must say so, and the run is not settled.
#[test]
fn settle_only_inertias_that_change_the_answer_fail_the_verification() {
    let text = paper_text().replace(
        "[track.sprocket]",
        "[track.solver]\nsubsteps = 4\ninternal_pgs_iterations = 16\n\n\
         [track.settle]\nconnector_inertial_mass_kg = 27.0\ninternal_pgs_iterations = 8\n\
         friction_in_bias_pass = true\nhull_inertial_mass_kg = 4175.0\n\n[track.sprocket]",
    );
    let scene = load(&text);
    let mut sim = Simulation::new(&scene, &SimOptions::default()).expect("simulation");
    let r = sim.settle(|_, _| {}).expect("settle");
    let v = r.verification.as_ref().expect("it met the settle criteria");
    println!("{v:?}\n{:?}", r.not_settled_because);
    assert!(!r.settled && !v.passed);
    assert!(
        r.not_settled_because
            .iter()
            .any(|m| m.starts_with("verification:")
                && (m.contains("the hull moved") || m.contains("the load of wheel"))),
        "{:?}",
        r.not_settled_because
    );
}
