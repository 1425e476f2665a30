//! The hybrid statics find the equilibrium wherever a drop settle finds one (issue 22, item 4).
//!
//! The shipped hybrid vehicle on its road wheels, over a sweep of gas volumes and charge pressures
//! down to the low volumes where the old bracket, which ignored the gas volume, reported "strut
//! bottoms out" for a vehicle that rests (0.5 l). Each case is dropped in the simulation (the start
//! that does not use the statics) and settled; the analytic statics (`tracksim_statics::solve`, an
//! independent Newton solve of the moment balance to 1e-13) must give every wheel load within
//! 0.5 % of the settled one — the limit; measured 6e-5 at most (docs/reliability.md).
//! Where the drop bottoms a strut, both must say so, naming the strut.

use tracksim_scene::{InitialPose, Scene};
use tracksim_sim::{SimError, SimOptions, Simulation};
use tracksim_statics::StaticsError;

const HYBRID: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenes/heavy-6wheel-hybrid.toml"
);

/// The hybrid scene with its gas volume and charge changed, without its track.
fn hybrid(gas_volume_l: f64, charge_mpa: f64) -> Scene {
    let text = std::fs::read_to_string(HYBRID).expect("hybrid scene");
    // Every `[track…]` table out, the rest kept.
    let mut in_track = false;
    let text: String = text
        .lines()
        .filter(|l| {
            if l.starts_with('[') {
                in_track = l.trim_start_matches('[').starts_with("track");
            }
            !in_track
        })
        .map(|l| format!("{l}\n"))
        .collect();
    for line in ["gas_volume_l = 1.0\n", "charge_pressure_mpa = 6.0\n"] {
        assert!(text.contains(line), "the hybrid scene has `{line}`");
    }
    let text = text
        .replace(
            "gas_volume_l = 1.0\n",
            &format!("gas_volume_l = {gas_volume_l}\n"),
        )
        .replace(
            "charge_pressure_mpa = 6.0\n",
            &format!("charge_pressure_mpa = {charge_mpa}\n"),
        );
    tracksim_scene::load_str("hybrid-sweep.toml", &text, None).expect("scene loads")
}

fn drop_settle(scene: &Scene) -> Result<tracksim_sim::SettleReport, SimError> {
    let options = SimOptions {
        initial_pose: Some(InitialPose::Drop),
        threads: Some(1),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(scene, &options)?;
    sim.settle(|_, _| {})
}

#[test]
fn the_hybrid_statics_agree_with_the_drop_settle_over_gas_volumes_and_charges() {
    // Twelve cases: 0.4 l is the lowest volume the drop survives at every charge here (0.3 l
    // bottoms a strut at 6 MPa and above, the next test).
    let cases = [
        (0.4, 3.0),
        (0.4, 6.0),
        (0.4, 12.0),
        (0.45, 6.0),
        (0.5, 3.0),
        (0.5, 6.0),
        (0.5, 12.0),
        (0.6, 6.0),
        (0.8, 12.0),
        (1.0, 6.0),
        (1.5, 3.0),
        (2.5, 12.0),
    ];
    let mut worst: f64 = 0.0;
    for (gas, charge) in cases {
        let scene = hybrid(gas, charge);
        let eq = tracksim_statics::solve(&scene.vehicle)
            .unwrap_or_else(|e| panic!("{gas} l at {charge} MPa: statics: {e}"));
        let r = drop_settle(&scene)
            .unwrap_or_else(|e| panic!("{gas} l at {charge} MPa: drop settle: {e}"));
        assert!(
            r.settled,
            "{gas} l at {charge} MPa: {:?}",
            r.not_settled_because
        );
        for (s, a) in r.stations.iter().zip(&eq.stations) {
            assert_eq!((s.index, s.side), (a.index, a.side.name()));
            let err = (s.load_n - a.load_n) / a.load_n;
            worst = worst.max(err.abs());
            assert!(
                err.abs() < 0.005,
                "{gas} l at {charge} MPa, {}: settled {:.0} N, statics {:.0} N ({:+.3} %)",
                s.label,
                s.load_n,
                a.load_n,
                100.0 * err
            );
        }
        println!(
            "{gas:>4} l {charge:>5} MPa: clearance statics {:.4} m, settled {:.4} m",
            eq.pose.clearance_m, r.hull.clearance_m
        );
    }
    println!("worst wheel-load difference {:.2e}", worst);
}

#[test]
fn the_shipped_hybrid_at_half_a_litre_rests_where_the_statics_say() {
    // The case of the issue: "strut bottoms out" from the statics, a rest at 0.491 m in the drop.
    let scene = hybrid(0.5, 6.0);
    let eq = tracksim_statics::solve(&scene.vehicle).expect("an equilibrium");
    let r = drop_settle(&scene).expect("settles");
    assert!(
        (eq.pose.clearance_m - r.hull.clearance_m).abs() < 1e-3,
        "statics {:.4} m, settled {:.4} m",
        eq.pose.clearance_m,
        r.hull.clearance_m
    );
    assert!((eq.pose.clearance_m - 0.491).abs() < 2e-3);
}

#[test]
fn a_strut_that_bottoms_in_the_drop_is_named_and_the_statics_still_find_the_rest() {
    // 0.3 l at 6 MPa: the strut's whole travel is 0.060 m. Dropped, the wheels hit hard enough to
    // use the gas up: the run stops naming the strut (it used to fly off at 32 m/s). At rest the
    // statics find an equilibrium with every strut short of bottoming, and the simulation started
    // there holds it.
    let scene = hybrid(0.3, 6.0);
    let err = drop_settle(&scene).expect_err("the drop bottoms a strut");
    assert!(
        matches!(err, SimError::StrutBottomed { .. }),
        "expected the strut named, got: {err}"
    );
    assert!(
        err.to_string().contains("hydrogas strut bottoms out"),
        "{err}"
    );
    let eq = tracksim_statics::solve(&scene.vehicle).expect("an equilibrium at rest");
    for s in &eq.stations {
        let travel = s.strut_travel_m.expect("a hybrid unit");
        assert!(travel < 0.98 * 0.3e-3 / (std::f64::consts::PI * 0.04 * 0.04));
    }
}

#[test]
fn too_little_gas_to_carry_the_vehicle_names_the_strut_in_both() {
    // 0.05 l at 0.5 MPa: 0.010 m of travel, too little gas to hold the hull. The statics bracket
    // keeps to the gas volume, where the force is finite, so it cannot find a false root past it:
    // the equilibrium it finds has the strut bottomed, and it says so. The drop stops on it too.
    let scene = hybrid(0.05, 0.5);
    match tracksim_statics::solve(&scene.vehicle) {
        Err(e @ StaticsError::StrutBottomed { .. }) => {
            assert!(e.to_string().contains("hydrogas strut bottoms out"), "{e}")
        }
        Err(e) => panic!("the statics should name the strut, got: {e}"),
        Ok(eq) => panic!(
            "no equilibrium expected, got clearance {:.4} m",
            eq.pose.clearance_m
        ),
    }
    let err = drop_settle(&scene).expect_err("no rest");
    assert!(matches!(err, SimError::StrutBottomed { .. }), "got: {err}");
    assert!(
        err.to_string().contains("hydrogas strut bottoms out"),
        "{err}"
    );
}
