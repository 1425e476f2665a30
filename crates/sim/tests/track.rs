//! Acceptance of the double-pin track (issue 5) on the reference scenes.
//!
//! Expected values: the scene checks (closure of the loop by the wrap geometry of
//! `tracksim_scene::wrap`), the weight of every body (the settle's ground reaction must equal it),
//! and the tensioner's force balance on the idler (`TrackSideReport::idler_balance_tension_n`: the
//! statics of the idler and the chain wrapped on it, along the slide and about the idler centre,
//! from the spring force, the geometry and the weights), which is independent of the pin-tension
//! reading (the shoes' Newton–Euler balances). Tolerances are the acceptance limits.
//!
//! Wall time (dev profile, 1 thread): building a tracked world ~0.3 s; the paper vehicle steps at
//! ~5 ms (1/240 s step), so each settle below is capped at a few simulated seconds.

use tracksim_scene::{InitialPose, Scene, SceneError};
use tracksim_sim::{SimOptions, Simulation};

fn path(name: &str) -> String {
    format!("{}/../../scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

fn text(name: &str) -> String {
    std::fs::read_to_string(path(name)).expect("scene file")
}

fn load_text(name: &str, text: &str) -> Result<Scene, SceneError> {
    tracksim_scene::load_str(&format!("{name}.toml"), text, None)
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the scene no longer contains {from:?}");
    text.replacen(from, to, 1)
}

fn statics_options() -> SimOptions {
    SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    }
}

#[test]
fn too_few_shoes_is_a_clear_error_that_says_how_many_would_close() {
    let t = edit(
        &text("paper-7wheel-torsion"),
        "shoes_per_side = 80",
        "shoes_per_side = 76",
    );
    let e = load_text("paper", &t).unwrap_err();
    let msg = e.to_string();
    println!("{msg}");
    assert_eq!(e.key(), Some("track.shoes_per_side"));
    assert!(
        msg.contains("76 shoes") && msg.contains("cannot close the loop"),
        "{msg}"
    );
    // At the design pose the loop takes 79.94 shoes at the nominal idler position (the top run
    // hanging between the rollers; 79.91 straight).
    assert!(
        msg.contains("takes 79.9") && msg.contains("use 79 to 81 shoes"),
        "{msg}"
    );
}

#[test]
fn a_pitch_that_does_not_fit_the_sprocket_is_a_clear_error() {
    let t = edit(
        &text("paper-7wheel-torsion"),
        "teeth = 11",
        "teeth = 11\npitch_radius_m = 0.30",
    );
    let e = load_text("paper", &t).unwrap_err();
    let msg = e.to_string();
    println!("{msg}");
    assert_eq!(e.key(), Some("track.sprocket.pitch_radius_m"));
    assert!(
        msg.contains("does not fit the sprocket") && msg.contains("0.32"),
        "{msg}"
    );
}

#[test]
fn a_tensioner_that_cannot_reach_is_a_clear_error() {
    // One shoe more needs the idler 0.09 m further out; the tensioner gives ±0.01 m.
    let t = edit(
        &text("paper-7wheel-torsion"),
        "shoes_per_side = 80",
        "shoes_per_side = 81",
    );
    let t = edit(&t, "travel_m = 0.20", "travel_m = 0.02");
    let e = load_text("paper", &t).unwrap_err();
    let msg = e.to_string();
    println!("{msg}");
    assert!(msg.contains("81 shoes") && msg.contains("±0.01 m"), "{msg}");
}

#[test]
fn road_wheels_must_straddle_the_guide() {
    let t = edit(
        &text("paper-7wheel-torsion"),
        "guide_width_m = 0.04",
        "guide_width_m = 0.07",
    );
    let e = load_text("paper", &t).unwrap_err();
    assert!(e.to_string().contains("straddles the guide"), "{e}");
}

#[test]
fn the_loop_is_wrapped_with_every_pin_together_and_named_bodies() {
    for name in [
        "paper-7wheel-torsion",
        "heavy-6wheel-hybrid",
        "m113-double-pin",
    ] {
        let scene = tracksim_scene::load(path(name)).unwrap();
        let t = scene.track.clone().unwrap();
        let sim = Simulation::new(&scene, &statics_options()).unwrap();
        let n = t.shoes_per_side as usize;
        // Hull, 2 per station, and per side 2 per shoe, sprocket, idler, rollers.
        let expect =
            1 + 2 * scene.vehicle.stations.len() + 2 * (2 * n + 2 + t.return_rollers.len());
        assert_eq!(sim.body_count(), expect, "{name}");
        let gap = sim.max_pin_gap_m().unwrap();
        // The wrap places each pin at the exact chord; the closure is solved to ~1e-12 m.
        assert!(gap < 1e-6, "{name}: start gap {gap}");
        let names: Vec<String> = sim.bodies().map(|b| b.name.to_string()).collect();
        for want in [
            "shoe_L1".to_string(),
            format!("shoe_R{n}"),
            format!("connector_L{n}"),
            "sprocket_L".into(),
            "idler_R".into(),
        ] {
            assert!(names.contains(&want), "{name}: no {want}");
        }
        // Weight: hull, running gear, two loops and their hull-mounted parts.
        let kg = scene.vehicle.mass_kg() + 2.0 * (t.loop_mass_kg() + t.running_gear_mass_kg());
        assert!((sim.weight_n() / (kg * 9.80665) - 1.0).abs() < 1e-12);
    }
}

/// Settle a reference scene with both tracks from the analytic pose for `max_s` simulated seconds.
fn settled(name: &str, max_s: f64) -> (Simulation, tracksim_sim::SettleReport) {
    let mut scene = tracksim_scene::load(path(name)).unwrap();
    scene.settle.max_time_s = max_s;
    let mut sim = Simulation::new(&scene, &statics_options()).unwrap();
    let r = sim.settle(|_, _| {}).unwrap();
    println!(
        "{name}: settled {} at {:.2} s ({} steps, {:.2} s wall): {:?}",
        r.settled, r.settle_sim_s, r.steps, r.wall_s, r.diagnostics
    );
    (sim, r)
}

fn paper_settled(max_s: f64) -> (Simulation, tracksim_sim::SettleReport) {
    settled("paper-7wheel-torsion", max_s)
}

/// The track criteria on a settle report: settled, pins ≤ 0.5 mm, penetration ≤ 2 mm,
/// ground reaction = weight within 0.2 %, every wheel load steady within 0.2 % over the last 0.5 s,
/// and on both sides the top strand at the idler within 2 % of the idler's statics.
fn assert_track_criteria(r: &tracksim_sim::SettleReport) {
    assert!(r.settled, "{:?}", r.diagnostics);
    let t = r.track.as_ref().expect("track report");
    assert_eq!(r.diagnostics.max_pin_gap_m, Some(t.max_pin_gap_m));
    assert!(t.max_pin_gap_m <= 5e-4, "gap {}", t.max_pin_gap_m);
    assert!(t.max_penetration_m <= 2e-3, "pen {}", t.max_penetration_m);
    let reaction = r.ground_reaction_n / r.weight_n - 1.0;
    assert!(reaction.abs() < 2e-3, "reaction {reaction:+e}");
    let drift = r.diagnostics.load_drift_rel;
    assert!(drift < 2e-3, "drift {drift}");
    for (top, bal) in [
        (
            t.idler_top_strand_tension_n.left,
            t.idler_balance_tension_n.left,
        ),
        (
            t.idler_top_strand_tension_n.right,
            t.idler_balance_tension_n.right,
        ),
    ] {
        assert!((top / bal - 1.0).abs() < 0.02, "top {top} vs balance {bal}");
    }
}

/// Parked with the sprocket braked for 5 s more at the physical settings (the verification ended
/// every aid): the hull < 1 mm in the track's plane (x, z), no shoe > 1 mm. Sideways the hull is
/// free within the guide's clearance (the wheels' treads are frictionless on the shoes, so nothing
/// but a guide horn holds it; ±15 mm on the hybrid): the hybrid drifted 1.5 mm in 5 s at 16 PGS
/// iterations (0.3 mm/s, shoes 0.06 mm), so sideways only a bound below that clearance is asserted.
fn assert_stays_parked(sim: &mut Simulation) {
    let h = sim.hold(5.0, |_, _| {}).unwrap();
    println!("parked: {h:?}");
    let [dx, dy, dz] = h.hull_displacement_m;
    assert!(dx.hypot(dz) < 1e-3, "{h:?}");
    assert!(dy.abs() < 1e-2, "{h:?}");
    assert!(h.max_shoe_displacement_m.unwrap() < 1e-3, "{h:?}");
}

#[test]
fn paper_vehicle_with_its_track_meets_the_track_criteria() {
    let (sim, r) = paper_settled(3.0);
    let t = r.track.as_ref().expect("track report");
    println!(
        "settled {} in {:.2} s sim ({} steps, {:.2} s wall); R/W−1 {:+.2e}; drift {:.2e}; gap {:.3} mm; pen {:.3} mm; tensioner {:.0} N; top strand {:.0} N vs balance {:.0} N",
        r.settled,
        r.settle_sim_s,
        r.steps,
        r.wall_s,
        r.ground_reaction_n / r.weight_n - 1.0,
        r.diagnostics.load_drift_rel,
        1e3 * t.max_pin_gap_m,
        1e3 * t.max_penetration_m,
        t.tensioner_force_n.left,
        t.idler_top_strand_tension_n.left,
        t.idler_balance_tension_n.left
    );
    assert_eq!(t.shoes_per_side, 80);
    assert_eq!(t.tension_n.left.len(), 160);
    assert_eq!(t.shoe_ground_force_n.right.len(), 80);
    // Acceptance (measured from the analytic pose with the scene's settle settings: 377 steps, pins
    // 0.31 mm, penetration 0.74 mm, R/W − 1 ≈ −1.1e-4, drift 6.4e-4, top strand −0.2 % from the
    // balance; with the real masses and 16 iterations: pins 0.43 mm, top strand −0.9 %).
    assert_track_criteria(&r);
    // The shoes' ground forces make up the ground reaction.
    let shoes: f64 = t.shoe_ground_force_n.left.iter().sum::<f64>()
        + t.shoe_ground_force_n.right.iter().sum::<f64>();
    assert!((shoes - r.ground_reaction_n).abs() < 1e-6 * r.weight_n);
    // The loop's force balance closes (contact forces read right): residual < 0.2 % of a wheel load.
    assert!(t.loop_force_residual_n.left < 2e-3 * r.weight_n / 14.0);
    // Continuity: along the top run between the idler and the first roller nothing but the
    // links' weight acts, so neighbouring pins differ by at most the weight of one link.
    let w_link = 30.0 * 9.80665;
    let s = sim.track_sides().unwrap();
    let k = s[0].idler_top_strand_pin;
    for j in k..k + 6 {
        let d = (t.tension_n.left[j + 1] - t.tension_n.left[j]).abs();
        assert!(d < w_link, "pin {j}: jump {d} N");
    }
    // The tensioner carries its spring force (preload 30 kN ± k·travel).
    assert!((t.tensioner_force_n.left - 30e3).abs() < 1e6 * 0.02);
}

/// From a drop (`[settle]`'s 20 mm above the design clearance, hull level), with the defaults
/// and the verification at the physical settings. Measured (release): 421 steps (1.75 s
/// simulated), pins 0.09 mm, penetration 0.92 mm, top strand −1.5 % from the idler's balance,
/// verified with the loads moving 0.000 % (docs/simulation.md, "Verification at the physical
/// settings").
#[test]
fn paper_vehicle_from_its_drop_meets_the_track_criteria() {
    let mut scene = tracksim_scene::load(path("paper-7wheel-torsion")).unwrap();
    scene.settle.max_time_s = 4.0;
    let from_the_drop = SimOptions {
        initial_pose: Some(InitialPose::Drop),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&scene, &from_the_drop).unwrap();
    let r = sim.settle(|_, _| {}).unwrap();
    let t = r.track.as_ref().expect("track report");
    println!(
        "from the drop: settled {} at {:.3} s ({} steps); gap {:.3} mm; pen {:.3} mm; top strand {:+.2} % / {:+.2} % from the balance",
        r.settled,
        r.settle_sim_s,
        r.steps,
        1e3 * t.max_pin_gap_m,
        1e3 * t.max_penetration_m,
        100.0 * (t.idler_top_strand_tension_n.left / t.idler_balance_tension_n.left - 1.0),
        100.0 * (t.idler_top_strand_tension_n.right / t.idler_balance_tension_n.right - 1.0),
    );
    assert_eq!(r.initial_pose, "drop");
    assert_track_criteria(&r);
}

/// `[track.settle]`'s settings serve the settle only. While they are on, each connector carries
/// the shoe's inertial mass (27 kg instead of 3 kg) and the hull a tenth of its own (4175 kg of
/// 41 750.575 kg), so the rapier masses sum to the weight plus 2 × 80 × 24 kg minus 37 575.575 kg;
/// the ground still carries exactly the weight once settled (a lift on each connector and a pull
/// on the hull give the difference back: without the lift the reaction would be 7 % high, without
/// the pull 72 % low); the arm dampers are √10 weaker (the same fraction of critical for the
/// lighter hull); the solver runs the settle's 8 iterations with friction in every one. A drive
/// ends them: the masses sum to the weight again, the arm dampers are back, and the solver is back
/// at `[track.solver]`'s 16 iterations and rapier's friction pass.
#[test]
fn the_settle_settings_end_with_the_settle() {
    // The paper scene's former tuning, as overrides (the shipped scene carries none).
    let tuned = edit(
        &text("paper-7wheel-torsion"),
        "[track.sprocket]",
        "[track.solver]\nsubsteps = 4\ninternal_pgs_iterations = 16\n\n\
         [track.settle]\ninitial_pose = \"drop\"\ndrop_height_m = 0.045\n\
         connector_inertial_mass_kg = 27.0\ninternal_pgs_iterations = 8\n\
         friction_in_bias_pass = true\nhull_inertial_mass_kg = 4175.0\n\n[track.sprocket]",
    );
    let mut scene = load_text("paper-7wheel-torsion", &tuned).unwrap();
    scene.settle.max_time_s = 3.0;
    // The state where the criteria first hold, under the settings (with them the verification
    // fails: crates/sim/tests/verify.rs).
    let options = SimOptions {
        skip_verification: true,
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&scene, &options).unwrap();
    let g = 9.80665;
    let rapier_weight_n = |sim: &Simulation| {
        g * sim
            .world()
            .bodies
            .iter()
            .filter(|(_, b)| b.is_dynamic())
            .map(|(_, b)| b.mass())
            .sum::<f64>()
    };
    let w = sim.weight_n();
    let extra_n = g * (2.0 * 80.0 * (27.0 - 3.0) - (41_750.575 - 4175.0));
    let arm_dampers = sim.aid_arm_damping_nm_s_per_rad();
    let p = &sim.world().integration_parameters;
    assert_eq!(p.num_internal_pgs_iterations, 8);
    assert!(p.friction_in_bias_pass);
    let r = sim.settle(|_, _| {}).unwrap();
    assert!(r.settled, "{:?}", r.diagnostics);
    let reaction = r.ground_reaction_n / r.weight_n - 1.0;
    assert!(reaction.abs() < 2e-3, "reaction {reaction:+e}");
    // (rapier computes the masses when it steps.)
    assert!(
        (rapier_weight_n(&sim) - w - extra_n).abs() < 1e-9 * w,
        "{} vs {}",
        rapier_weight_n(&sim),
        w + extra_n
    );

    sim.end_settle_settings();
    sim.step().unwrap();
    assert!(
        (rapier_weight_n(&sim) - w).abs() < 1e-9 * w,
        "{} vs {w}",
        rapier_weight_n(&sim)
    );
    let p = &sim.world().integration_parameters;
    assert_eq!(p.num_internal_pgs_iterations, 16);
    assert!(!p.friction_in_bias_pass);
    for (after, during) in sim.aid_arm_damping_nm_s_per_rad().iter().zip(&arm_dampers) {
        let ratio = after / during;
        let want = (41_750.575f64 / 4175.0).sqrt();
        assert!(
            (ratio - want).abs() < 1e-9,
            "arm damper ratio {ratio}, want {want}"
        );
    }
    // Ending them twice changes nothing.
    sim.end_settle_settings();
    sim.step().unwrap();
    assert!((rapier_weight_n(&sim) - w).abs() < 1e-9 * w);
    assert_eq!(
        sim.world()
            .integration_parameters
            .num_internal_pgs_iterations,
        16
    );
}

/// Settled (measured: at 1.84 s simulated (2.31 s before the top run started hanging), hull
/// < 1e-4 m/s, shoes and connectors < 1e-2 m/s over the window) and parked 5 s more: hull 0.03 mm, shoes ≤ 0.2 mm (docs/track.md, "Settling"). Before
/// the track contacts' damping ratio went from 10 to 1 and the shoe damping from 5 to 20 1/s it did
/// not settle in 10 s. About 10–15 s of wall time in the dev profile.
#[test]
fn paper_vehicle_settles_and_stays_parked() {
    let (mut sim, r) = paper_settled(10.0);
    assert!(r.settled, "{:?}", r.diagnostics);
    assert_stays_parked(&mut sim);
}

/// The M113 with Chrono's steel-padded double-pin track, from the analytic pose (the scene's own
/// start) with its settle settings (connectors at the shoe's inertial mass, 8 PGS iterations with
/// friction in each, the hull at a tenth of its inertial mass). Measured (release): settled at
/// 1.18 s (282 steps), pins 0.185 mm, penetration 0.16 mm, drift 3.5e-4, top strand +0.83 % from the
/// idler's balance; parked 5 s: hull 0.04 mm, shoes 0.04 mm, loads 1.3e-3. With the real masses and
/// 16 iterations: 417 steps, pins 0.40 mm, top strand +1.2 %, parked hull 0.21 mm and shoes
/// 0.53 mm. Until the steel pad (no rubber pad) carried the ground's friction its shoes slid on the
/// ground frictionlessly: the loop crept and, parked, the loads changed 10 % and the shoes moved
/// 3.2 mm, so this test fails without it; from a straight top run the strand was +3.8 % off the
/// balance (docs/track.md, "Settling", "Wrapping").
#[test]
fn m113_vehicle_settles_and_stays_parked() {
    let (mut sim, r) = settled("m113-double-pin", 4.0);
    assert_track_criteria(&r);
    // The sensors' balance of the whole loop closes (ground friction counted): measured 7.0 N (0.4 N
    // with the real masses and 16 iterations), against 22.7 N, 0.2 % of a wheel load.
    let t = r.track.as_ref().expect("track report");
    println!(
        "loop residual {:.1} N, top strand {:+.2} % from the balance",
        t.loop_force_residual_n.left,
        100.0 * (t.idler_top_strand_tension_n.left / t.idler_balance_tension_n.left - 1.0)
    );
    assert!(t.loop_force_residual_n.left < 2e-3 * r.weight_n / 10.0);
    assert_stays_parked(&mut sim);
}

#[test]
fn sprocket_brake_and_drive_api() {
    let scene = tracksim_scene::load(path("m113-double-pin")).unwrap();
    let mut sim = Simulation::new(&scene, &statics_options()).unwrap();
    use tracksim_scene::Side;
    for _ in 0..24 {
        sim.step().unwrap();
    }
    // Braked: the locked joint leaves only the solver's residual (a locked axis, not a motor): the
    // track's known jitter (docs/track.md), about 1e-2 rad/s here, against the 0.5 rad/s drive below.
    let w0 = sim.sprocket_rate_rad_s(Side::Left).unwrap();
    println!("braked at {w0} rad/s");
    assert!(w0.abs() < 2e-2, "braked at {w0}");
    // The scene has no settle-only settings: the iterations are the tracked default's 16 before
    // and after the release, as in a drive.
    let iterations = |sim: &Simulation| {
        sim.world()
            .integration_parameters
            .num_internal_pgs_iterations
    };
    assert_eq!(iterations(&sim), 16);
    sim.set_sprocket_brake(Side::Left, false);
    assert_eq!(iterations(&sim), 16);
    sim.set_sprocket_brake(Side::Right, false);
    sim.set_sprocket_speed(Side::Left, Some((0.5, 5e4)));
    sim.set_sprocket_speed(Side::Right, Some((0.5, 5e4)));
    for _ in 0..48 {
        sim.step().unwrap();
    }
    let w = sim.sprocket_rate_rad_s(Side::Left).unwrap();
    println!("driven at {w} rad/s");
    assert!((w - 0.5).abs() < 0.05, "driven at {w}");
}

/// The heavy hybrid vehicle with both tracks, from the analytic pose (the scene's own start) with its
/// settle settings (connectors at the shoe's inertial mass, the hull at a tenth of its inertial
/// mass, 12 PGS iterations instead of the track solver's 32: at 16 with the real masses its pins
/// stood 0.77 mm apart and its shoes moved 4.4 mm parked). Measured (release): settled at 3.41 s
/// (818 steps), pins 0.22 mm, penetration 0.78 mm, top strand +0.30 %; parked 5 s: hull 0.10 mm,
/// shoes 0.03 mm. With the real masses and 32 iterations: 903 steps, pins 0.42 mm, top strand
/// −0.51 %, parked hull 0.03 mm and shoes 0.17 mm (docs/heavy-6wheel-hybrid.md, "Track").
#[test]
fn heavy_hybrid_vehicle_settles_and_stays_parked() {
    // Top strand against the idler's statics: measured +0.30 %.
    let (mut sim, r) = settled("heavy-6wheel-hybrid", 5.0);
    assert_track_criteria(&r);
    assert_stays_parked(&mut sim);
}
