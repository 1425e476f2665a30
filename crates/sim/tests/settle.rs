//! Acceptance of the bare-suspension simulation (no track, flat rigid ground) against the analytic
//! statics of `tracksim-statics`, on the paper's 7-station vehicle and variants of it made here by
//! editing its scene text.
//!
//! Expected values come from `tracksim_statics::solve` (the independent analytic model: contact
//! geometry and moment balance, solved to 1e-13), and for the torsion-bar torque from the closed
//! form `k_t = G·π·d⁴/(32·L_a)` with the numbers of the scene file. Tolerances: the acceptance
//! limits of the task, plus tighter regression bounds a few times above what was measured (the run
//! is deterministic), each commented.

use tracksim_scene::{InitialPose, Scene};
use tracksim_sim::{SettleReport, SimError, SimOptions, Simulation};
use tracksim_statics::Equilibrium;

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenes/paper-7wheel-torsion.toml"
);
const BAR_LINE: &str =
    "torsion_bar = { shear_modulus_gpa = 80.0, diameter_m = 0.058, active_length_m = 2.2 }";

/// The paper scene without its `[track]` sections: these tests are about the vehicle on its road
/// wheels (the CLI's `--no-track`; `tests/track.rs` covers the track).
fn paper_text() -> String {
    let text = std::fs::read_to_string(PAPER).expect("paper scene");
    match (text.find("\n[track]"), text.find("\n[terrain]")) {
        (Some(a), Some(b)) if a < b => format!("{}{}", &text[..a], &text[b..]),
        _ => text,
    }
}

/// `text` with `from` replaced by `to`, insisting that `from` is there (the edits below must not
/// silently do nothing if the scene file changes).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(
        text.contains(from),
        "the paper scene no longer contains {from:?}"
    );
    text.replace(from, to)
}

fn scene_from(name: &str, text: &str) -> Scene {
    tracksim_scene::load_str(name, text, None).expect("scene loads")
}

fn paper() -> Scene {
    scene_from("paper-7wheel-torsion.toml", &paper_text())
}

/// Options that start from the drop: the paper scene starts from the analytic pose, and these
/// tests are about what the drop does (a bad design has no analytic pose to start from).
fn from_the_drop() -> SimOptions {
    SimOptions {
        initial_pose: Some(InitialPose::Drop),
        ..SimOptions::default()
    }
}

fn settle(scene: &Scene, options: &SimOptions) -> (Simulation, SettleReport) {
    let mut sim = Simulation::new(scene, options).expect("simulation builds");
    let report = sim.settle(|_, _| {}).expect("settles without error");
    (sim, report)
}

/// Largest relative wheel-load error against the statics.
fn max_load_error(report: &SettleReport, eq: &Equilibrium) -> f64 {
    assert_eq!(report.stations.len(), eq.stations.len());
    report
        .stations
        .iter()
        .zip(&eq.stations)
        .map(|(s, a)| {
            assert_eq!((s.index, s.side), (a.index, a.side.name()));
            ((s.load_n - a.load_n) / a.load_n).abs()
        })
        .fold(0.0, f64::max)
}

fn print(name: &str, r: &SettleReport, eq: &Equilibrium) {
    println!(
        "{name}: settled {} in {:.3} s sim, {} steps, {:.4} s wall; max load err {:.5} %; \
         ΣQ/W−1 {:+.2e}; pitch {:.5}° (statics {:.5}°); roll {:.5}° (statics {:.5}°); clearance {:.6} m (statics {:.6}); {:?}",
        r.settled,
        r.settle_sim_s,
        r.steps,
        r.wall_s,
        100.0 * max_load_error(r, eq),
        r.ground_reaction_n / r.weight_n - 1.0,
        r.hull.pitch_deg,
        eq.pose.pitch_rad.to_degrees(),
        r.hull.roll_deg,
        eq.pose.roll_rad.to_degrees(),
        r.hull.clearance_m,
        eq.pose.clearance_m,
        r.diagnostics
    );
}

/// Checks shared by every scene that has an equilibrium: settled, loads, reaction, pose.
fn check_against_statics(name: &str, r: &SettleReport, eq: &Equilibrium, load_regression: f64) {
    print(name, r, eq);
    assert!(r.settled, "{name}: not settled");
    let err = max_load_error(r, eq);
    // Acceptance: every wheel within 0.5 % of the statics; regression bound from the measurement.
    assert!(err < 5e-3, "{name}: load error {err:.3e}");
    assert!(err < load_regression, "{name}: load error {err:.3e}");
    // Ground reaction equals the weight within 0.1 % (measured: ~1e-6).
    assert!((r.ground_reaction_n / r.weight_n - 1.0).abs() < 1e-3);
    assert!((r.weight_n - eq.weight_n).abs() < 1e-9 * eq.weight_n);
    // Pitch and roll within 0.02° of the statics (measured: < 0.0002°).
    assert!((r.hull.pitch_deg - eq.pose.pitch_rad.to_degrees()).abs() < 0.02);
    assert!((r.hull.roll_deg - eq.pose.roll_rad.to_degrees()).abs() < 0.02);
    // Clearance within 0.2 mm (contact penetration and joint sag are ~30 µm).
    assert!((r.hull.clearance_m - eq.pose.clearance_m).abs() < 2e-4);
    for (s, a) in r.stations.iter().zip(&eq.stations) {
        // Arm angles within 0.01° (measured ~0.002°).
        assert!(
            (s.beta_deg - a.beta_rad.to_degrees()).abs() < 0.01,
            "{name} {}: β {} vs {}",
            s.label,
            s.beta_deg,
            a.beta_rad.to_degrees()
        );
    }
    assert!(r.diagnostics.max_spring_law_error_rel < tracksim_sim::SPRING_LAW_TOL_REL);
    assert_eq!(r.diagnostics.max_pin_gap_m, None);
}

#[test]
fn paper_scene_drop_settles_to_the_analytic_loads() {
    let scene = paper();
    let eq = tracksim_statics::solve(&scene.vehicle).unwrap();
    // The scene starts from the analytic pose (the fast start); the drop is asked for here.
    assert_eq!(scene.settle.initial_pose, InitialPose::Statics);
    let options = from_the_drop();
    let mut steps_seen = 0u64;
    let mut last_fraction = 0.0;
    let mut sim = Simulation::new(&scene, &options).unwrap();
    let r = sim
        .settle(|_, f| {
            assert!(f >= last_fraction && f <= 1.0);
            last_fraction = f;
            steps_seen += 1;
        })
        .unwrap();
    // Measured: 0.005 % max load error; bound 0.02 %.
    check_against_statics("paper drop", &r, &eq, 2e-4);
    // Progress is reported for the settle's steps and the verification's after them.
    let verification = r.verification.as_ref().expect("verified");
    assert_eq!(steps_seen, r.steps + verification.steps);
    assert_eq!((r.bodies, r.joints, r.threads), (29, 28, 1));
    assert_eq!(r.initial_pose, "drop");
    assert!((r.dt_s - 1.0 / 120.0).abs() < 1e-15);
    assert!((r.settle_sim_s - r.steps as f64 * r.dt_s).abs() < 1e-9);
    // Steady over the window per the scene's tolerances.
    assert!(r.diagnostics.load_drift_rel < scene.settle.load_steady_tol_rel);
    assert!(r.diagnostics.max_hull_speed_mps < scene.settle.hull_speed_tol_mps);
    // Measured 1.68 s of simulated time; keep well under the 10 s limit.
    assert!(r.settle_sim_s < 4.0, "slow settle: {} s", r.settle_sim_s);

    // Torsion bar torque against the closed form k_t·(β₀ − β), with k_t from the scene file's
    // G = 80 GPa, d = 58 mm, L_a = 2.2 m: 40 399.8 N·m/rad.
    let k_t = 80e9 * std::f64::consts::PI * 0.058f64.powi(4) / (32.0 * 2.2);
    assert!((k_t - 40_399.8).abs() < 0.1, "k_t = {k_t}");
    for (s, st) in r.stations.iter().zip(&scene.vehicle.stations) {
        let expected = k_t * (st.spring.bar().free_angle_rad - s.beta_deg.to_radians());
        let rel = (s.spring_torque_nm - expected).abs() / expected;
        // Acceptance 0.2 %; measured ~1e-7 (the torque applied at the start of the last step), so
        // the regression bound is 1e-5.
        assert!(rel < 1e-5, "{}: {rel:.3e}", s.label);
    }
}

#[test]
fn paper_scene_from_statics_starts_at_equilibrium_and_stays() {
    let scene = paper();
    let eq = tracksim_statics::solve(&scene.vehicle).unwrap();
    let options = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    };
    let sim = Simulation::new(&scene, &options).unwrap();
    // Before any step the bodies sit exactly at the analytic pose.
    let hull = sim.hull_state();
    assert!((hull.clearance_m - eq.pose.clearance_m).abs() < 1e-12);
    assert!((hull.pitch_deg - eq.pose.pitch_rad.to_degrees()).abs() < 1e-9);
    for (s, a) in sim.station_states().iter().zip(&eq.stations) {
        assert!((s.beta_rad - a.beta_rad).abs() < 1e-9, "{}", s.label);
    }
    let (_, r) = settle(&scene, &options);
    assert_eq!(r.initial_pose, "statics");
    // Measured 0.005 %; bound 0.02 %.
    check_against_statics("paper statics", &r, &eq, 2e-4);
    // It only has to damp the small contact and joint compliance: one window plus a little.
    assert!(r.settle_sim_s < 1.5, "{}", r.settle_sim_s);
}

#[test]
fn parked_vehicle_does_not_creep() {
    let scene = paper();
    assert_eq!(scene.terrain.friction_coefficient, 0.8);
    let (mut sim, r) = settle(&scene, &SimOptions::default());
    assert!(r.settled);
    // The settle ran on frictionless ground (a settling aid); the hold has the scene's friction.
    assert_eq!(sim.ground_friction(), 0.8);
    let hold = sim.hold(5.0, |_, _| {}).unwrap();
    println!("parked: {hold:?}");
    assert!((hold.duration_s - 5.0).abs() < 1e-9);
    assert_eq!(hold.steps, 600);
    // Acceptance: the hull moves less than 1 mm in 5 s (measured 2 µm: the decay of the settle
    // tolerance's speed through the hull damping).
    assert!(hold.hull_displacement_norm_m < 1e-3);
    assert!(hold.hull_displacement_norm_m < 1e-4);
    assert!(hold.pitch_change_deg.abs() < 1e-3);
    assert!(hold.final_hull_speed_mps < 1e-5);
    assert!(hold.max_load_change_rel < 1e-4);
}

#[test]
fn two_runs_are_bit_identical() {
    let scene = paper();
    let run = || {
        let (sim, r) = settle(&scene, &SimOptions::default());
        let poses: Vec<[u64; 7]> = sim
            .bodies()
            .map(|b| {
                let t = b.pose.translation.vector;
                let q = b.pose.rotation.coords;
                [t.x, t.y, t.z, q.x, q.y, q.z, q.w].map(f64::to_bits)
            })
            .collect();
        (r, poses)
    };
    let (a, pa) = run();
    let (b, pb) = run();
    assert_eq!(a.steps, b.steps);
    assert_eq!(pa, pb);
    for (x, y) in a.stations.iter().zip(&b.stations) {
        assert_eq!(x.load_n.to_bits(), y.load_n.to_bits());
        assert_eq!(x.beta_deg.to_bits(), y.beta_deg.to_bits());
    }
    assert_eq!(a.hull.pitch_deg.to_bits(), b.hull.pitch_deg.to_bits());
}

#[test]
fn one_and_two_threads_agree() {
    let scene = paper();
    let with = |threads| {
        settle(
            &scene,
            &SimOptions {
                threads: Some(threads),
                ..SimOptions::default()
            },
        )
        .1
    };
    let (one, two) = (with(1), with(2));
    assert_eq!((one.threads, two.threads), (1, 2));
    assert_eq!(one.steps, two.steps);
    for (x, y) in one.stations.iter().zip(&two.stations) {
        let rel = (x.load_n - y.load_n).abs() / x.load_n;
        assert!(rel < 1e-9, "{}: {rel:.3e}", x.label);
    }
}

#[test]
fn too_soft_torsion_bar_stops_naming_the_station() {
    // A 20 mm bar instead of 58 mm: k_t falls by (20/58)⁴ = 1.4 %, the hull sinks onto the bump
    // stops. The statics agree there is no equilibrium.
    let text = edit(&paper_text(), "diameter_m = 0.058", "diameter_m = 0.02");
    let scene = scene_from("soft.toml", &text);
    assert!(!scene.settle.allow_arm_on_stop);
    let statics = tracksim_statics::solve(&scene.vehicle);
    assert!(statics.is_err(), "{statics:?}");
    let mut sim = Simulation::new(&scene, &from_the_drop()).unwrap();
    let err = sim.settle(|_, _| {}).unwrap_err();
    println!("soft bar: {err}");
    match &err {
        SimError::ArmOnStop {
            station,
            key,
            stop,
            beta_deg,
            stop_deg,
            ..
        } => {
            let st = scene
                .vehicle
                .stations
                .iter()
                .find(|s| &s.label() == station)
                .expect("a real station");
            assert_eq!(&st.key, key);
            assert_eq!(*stop, "bump");
            assert!((beta_deg - stop_deg).abs() < 0.5);
            let msg = err.to_string();
            assert!(
                msg.contains(station.as_str()) && msg.contains(key.as_str()),
                "{msg}"
            );
        }
        other => panic!("expected ArmOnStop, got {other:?}"),
    }
    assert!(err.station().is_some());
}

#[test]
fn wheel_that_cannot_carry_load_stops_naming_the_station() {
    // The paper's free angles on leading arms: the statics find that station L1 would have to pull
    // on the ground; the simulation sees that wheel leave it.
    let text = edit(
        &paper_text(),
        "direction = \"trailing\"",
        "direction = \"leading\"",
    );
    let scene = scene_from("leading.toml", &text);
    let Err(tracksim_statics::StaticsError::WheelOffGround { station, .. }) =
        tracksim_statics::solve(&scene.vehicle)
    else {
        panic!("statics should find a wheel off the ground");
    };
    let mut sim = Simulation::new(&scene, &from_the_drop()).unwrap();
    match sim.settle(|_, _| {}) {
        Err(SimError::WheelOffGround {
            station: s,
            key,
            duration_s,
            ..
        }) => {
            assert_eq!(s, station);
            assert_eq!(key, "vehicle.left[0]");
            assert!(duration_s >= tracksim_sim::LIFT_OFF_PERSIST_S);
        }
        other => panic!("expected WheelOffGround, got {other:?}"),
    }
}

#[test]
fn leading_arms_redesigned_settle_to_the_statics() {
    // Leading arms exercise the other joint axis (+y). Their free angles are redesigned with the
    // statics' design mode for a level hull at 0.5 m carrying Table 1's calculated loads (as the
    // scene file's comment does for the trailing arms); the simulation must then match the statics.
    // The wheels then stand 2·b·cos β ≈ 0.855 m further forward: the hull's centre of gravity moves
    // forward as much, so that the same loads balance.
    let text = edit(
        &paper_text(),
        "direction = \"trailing\"",
        "direction = \"leading\"",
    );
    let text = edit(
        &text,
        "cg_m = [0.140519, 0.0, 0.72]",
        "cg_m = [0.995, 0.0, 0.72]",
    );
    let mut scene = scene_from("leading.toml", &text);
    let designed = tracksim_statics::design(
        &scene.vehicle,
        0.5,
        &tracksim_statics::DesignTarget::Loads(vec![
            24385.0, 32973.0, 37272.0, 36116.0, 30658.0, 30658.0, 35308.0,
        ]),
    )
    .unwrap();
    scene.vehicle = designed.vehicle;
    let eq = tracksim_statics::solve(&scene.vehicle).unwrap();
    let (sim, r) = settle(&scene, &SimOptions::default());
    check_against_statics("leading", &r, &eq, 2e-4);
    // The joint's angle is the geometric arm angle. From the arm body's orientation relative to the
    // hull: the arm line is R_rel·(d, 0, 0) = (d·cos β, 0, −sin β). From the wheel
    // centre seen from the hull: sin β = (z_pivot − z_wheel)/b, which also carries the joints'
    // small position errors (tens of µm over the 0.46 m arm: a few thousandths of a degree).
    let views: Vec<_> = sim.bodies().collect();
    let hull = views[0].pose;
    for (k, st) in scene.vehicle.stations.iter().enumerate() {
        let (arm, wheel) = (&views[1 + 2 * k], &views[2 + 2 * k]);
        assert_eq!(arm.name, format!("arm_{}", st.label()));
        assert_eq!(wheel.name, format!("wheel_{}", st.label()));
        let d = st.arm.direction.sign();
        let line =
            (hull.rotation.inverse() * arm.pose.rotation) * nalgebra::Vector3::new(d, 0.0, 0.0);
        let beta_arm = (-line.z).atan2(d * line.x);
        // Agreement to 1e-5° (measured 2e-7°: the joint's own angular error, ~7e-5 rad of yaw,
        // enters the planar projection).
        assert!((beta_arm.to_degrees() - r.stations[k].beta_deg).abs() < 1e-5);
        let p = hull.inverse_transform_point(&wheel.pose.translation.vector.into());
        let beta_wheel = ((st.pivot_m.z - p.z) / st.arm.length_m).asin();
        assert!(
            d * (p.x - st.pivot_m.x) > 0.4,
            "{}: wheel ahead of its pivot",
            st.label()
        );
        assert!((beta_wheel.to_degrees() - r.stations[k].beta_deg).abs() < 0.01);
    }
}

#[test]
fn hybrid_unit_with_dampers_settles_to_the_statics() {
    // Every station gets a hydrogas strut next to its bar (assumed values: 80 mm piston, 4 MPa
    // charge, 0.6 l of gas, crank 0.15 m at −90°, fully extended at 50°), with linear and quadratic
    // orifice damping; station 1 also gets a rotary damper. Dampers vanish at rest.
    let strut = "hydrogas = { piston_diameter_m = 0.08, charge_pressure_mpa = 4.0, gas_volume_l = 0.6, \
                 extended_beta_deg = 50, damping_n_s_per_m = 20000.0, damping_n_s2_per_m2 = 50000.0, \
                 lever = { anchor_along_m = -0.6, anchor_up_m = 0.15, crank_radius_m = 0.15, crank_offset_deg = -90 } }";
    let text = edit(&paper_text(), BAR_LINE, &format!("{BAR_LINE}\n{strut}"));
    let text = edit(
        &text,
        "free_angle_deg = 34.925243",
        "free_angle_deg = 34.925243\ndamper = \"vane\"",
    );
    let text = edit(
        &text,
        "[terrain]",
        "[vehicle.dampers.vane]\ntype = \"rotary\"\ncoefficient_nm_s_per_rad = 3000.0\n\n[terrain]",
    );
    let scene = scene_from("hybrid.toml", &text);
    assert!(
        scene
            .vehicle
            .stations
            .iter()
            .all(|s| s.spring.kind() == "hybrid")
    );
    assert!(scene.vehicle.stations[0].damper.is_some());
    // The statics have an equilibrium: the gas lifts the hull to 0.551 m, 0.05° nose up.
    let eq = tracksim_statics::solve(&scene.vehicle).unwrap();
    assert!((eq.pose.clearance_m - 0.5506).abs() < 1e-3);
    let (_, r) = settle(&scene, &SimOptions::default());
    // Measured 0.009 %; bound 0.03 %.
    check_against_statics("hybrid", &r, &eq, 3e-4);
    for (s, st) in r.stations.iter().zip(&scene.vehicle.stations) {
        // The applied elastic torque is the hybrid law (bar + gas) at the measured angle.
        let law = st.spring.torque_nm(s.beta_deg.to_radians());
        assert!((s.spring_torque_nm - law).abs() < 1e-4 * law.abs());
        assert!(
            st.spring
                .strut()
                .unwrap()
                .torque_nm(s.beta_deg.to_radians())
                > 0.0
        );
    }
}

#[test]
fn settling_aids_switch_off() {
    let scene = paper();
    let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
    // Aid dampers: 0.6 of critical by the documented rule, ~5.2–5.4 kN·m·s/rad on this vehicle.
    for c in sim.aid_arm_damping_nm_s_per_rad() {
        assert!((5_000.0..5_500.0).contains(&c), "{c}");
    }
    for _ in 0..10 {
        sim.step().unwrap();
    }
    assert!(sim.station_states().iter().any(|s| s.aid_torque_nm != 0.0));
    sim.set_aids_enabled(false);
    sim.step().unwrap();
    assert!(sim.station_states().iter().all(|s| s.aid_torque_nm == 0.0));
    let hull = sim
        .world()
        .bodies
        .iter()
        .find(|(_, b)| b.is_dynamic())
        .unwrap()
        .1;
    assert_eq!((hull.linear_damping(), hull.angular_damping()), (0.0, 0.0));

    let off = SimOptions {
        aids: tracksim_sim::SettlingAids::off(),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&scene, &off).unwrap();
    sim.step().unwrap();
    assert!(sim.station_states().iter().all(|s| s.aid_torque_nm == 0.0));
}

#[test]
fn bodies_are_named_and_posed() {
    let scene = paper();
    let sim = Simulation::new(&scene, &from_the_drop()).unwrap();
    let names: Vec<String> = sim.bodies().map(|b| b.name.to_string()).collect();
    assert_eq!(names.len(), 1 + 2 * 14);
    assert_eq!(names[0], "hull");
    assert_eq!(&names[1..3], ["arm_L1", "wheel_L1"]);
    assert_eq!(names.last().unwrap(), "wheel_R7");
    // Drop start: level hull at the design clearance (0.50 m) plus the drop height (0.02 m), every
    // wheel resting on the ground (centre at its radius, 0.35 m).
    let views: Vec<_> = sim.bodies().collect();
    let hull = views[0].pose;
    assert!((hull.translation.vector.z - 0.52).abs() < 1e-12);
    assert!(hull.rotation.angle() < 1e-12);
    for v in views
        .iter()
        .filter(|v| v.kind == tracksim_sim::BodyKind::Wheel)
    {
        assert!(
            (v.pose.translation.vector.z - 0.35).abs() < 1e-9,
            "{}",
            v.name
        );
    }
}

#[test]
fn off_centre_cg_rolls_the_hull_as_the_statics_say() {
    // The hull's centre of gravity 0.1 m to the left: the hull rolls (left side down, negative
    // roll) and the left wheels carry more. Lateral friction would lock in forces the statics do
    // not have while the hull rolls; the frictionless settle (a settling aid) avoids that, and the
    // parked hold with friction then shows the state is at rest.
    let text = edit(
        &paper_text(),
        "cg_m = [0.140519, 0.0, 0.72]",
        "cg_m = [0.140519, 0.1, 0.72]",
    );
    let scene = scene_from("off-centre.toml", &text);
    let eq = tracksim_statics::solve(&scene.vehicle).unwrap();
    assert!(eq.pose.roll_rad.to_degrees() < -0.3, "{:?}", eq.pose);
    let (mut sim, r) = settle(&scene, &SimOptions::default());
    // Measured: 0.006 % and roll within 0.0003°; bounds 0.03 % and the 0.02° acceptance.
    check_against_statics("off-centre", &r, &eq, 3e-4);
    let hold = sim.hold(5.0, |_, _| {}).unwrap();
    assert!(hold.hull_displacement_norm_m < 1e-4, "{hold:?}");
    assert!(hold.roll_change_deg.abs() < 1e-3, "{hold:?}");
}
