//! The analytic statics against closed forms, the paper's Table 1, and its own design mode.

use tracksim_scene::{Scene, Side, Station};
use tracksim_statics::{DesignTarget, design, solve, stiffness};
use tracksim_suspension::STANDARD_GRAVITY_MPS2 as G;

const PAPER: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/paper-7wheel-torsion.toml"
);
const HYBRID: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/heavy-6wheel-hybrid.toml"
);

fn load(path: &str) -> Scene {
    tracksim_scene::load(path).unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn eq2_equals_eq3_without_rolling_resistance() {
    let scene = load(PAPER);
    for st in &scene.vehicle.stations {
        for i in -15..=45 {
            let b = (i as f64).to_radians();
            let c2 = stiffness::torsion_bar_stiffness_n_per_m(st, b, 0.0);
            let c3 = stiffness::torsion_bar_stiffness_no_rolling_n_per_m(st, b);
            assert!(rel(c2, c3) < 1e-12, "{} at {i}°: {c2} vs {c3}", st.label());
        }
    }
}

#[test]
fn eq2_is_the_moment_balance_with_rolling_resistance() {
    // Independent derivation: Q·b·(cos β + f·sin β) = k_t·(β₀ − β) and the wheel rises
    // b·(sin β₀ − sin β) from its free position, so c = Q / rise.
    let scene = load(PAPER);
    let st = &scene.vehicle.stations[2];
    let bar = st.spring.bar();
    let b = st.arm.length_m;
    for f in [0.02, 0.04, 0.1] {
        for deg in [-10.0f64, 0.0, 12.0, 25.0] {
            let beta = deg.to_radians();
            let q = bar.torque_nm(beta) / (b * (beta.cos() + f * beta.sin()));
            let rise = b * (bar.free_angle_rad.sin() - beta.sin());
            let c = stiffness::torsion_bar_stiffness_n_per_m(st, beta, f);
            assert!(rel(c, q / rise) < 1e-12, "f={f} β={deg}°");
        }
    }
}

#[test]
fn stiffness_ratio_is_one_at_the_static_angle() {
    for path in [PAPER, HYBRID] {
        let scene = load(path);
        let eq = solve(&scene.vehicle).unwrap();
        for (st, l) in scene.vehicle.stations.iter().zip(&eq.stations) {
            let r = stiffness::stiffness_ratio(st, l.beta_rad, l.beta_rad);
            assert!((r - 1.0).abs() < 1e-14, "{}: {r}", st.label());
            // And it moves away from 1 on both sides (Figure 4 is not flat).
            let up = stiffness::stiffness_ratio(st, l.beta_rad + 0.2, l.beta_rad);
            assert!((up - 1.0).abs() > 0.02);
        }
    }
}

/// Weight and centre of gravity computed here from the scene and the solved angles, independently
/// of the solver's own bookkeeping.
fn independent_balance(scene: &Scene, eq: &tracksim_statics::Equilibrium) -> (f64, f64, f64, f64) {
    let pose = eq.pose;
    let mut w = G * scene.vehicle.hull.mass_kg;
    let mut wx = w * pose.to_world(&scene.vehicle.hull.cg_m).x;
    let mut wy = w * pose.to_world(&scene.vehicle.hull.cg_m).y;
    for (st, l) in scene.vehicle.stations.iter().zip(&eq.stations) {
        for (m, p) in [
            (st.arm.mass_kg, st.arm_cg_m(l.beta_rad)),
            (st.wheel.mass_kg, st.wheel_centre_m(l.beta_rad)),
        ] {
            let p = pose.to_world(&p);
            w += G * m;
            wx += G * m * p.x;
            wy += G * m * p.y;
        }
    }
    let q: f64 = eq.stations.iter().map(|l| l.load_n).sum();
    let qx: f64 = eq.stations.iter().map(|l| l.load_n * l.contact_m.x).sum();
    let qy: f64 = eq.stations.iter().map(|l| l.load_n * l.contact_m.y).sum();
    let length = scene.vehicle.hull.size_m.x;
    (
        (q - w) / w,
        (qx - wx) / (w * length),
        (qy - wy) / (w * length),
        w,
    )
}

#[test]
fn statics_balance_force_and_moments() {
    for path in [PAPER, HYBRID] {
        let scene = load(path);
        let eq = solve(&scene.vehicle).unwrap();
        let (f, pitch, roll, w) = independent_balance(&scene, &eq);
        assert!(f.abs() < 1e-9, "{path}: force residual {f}");
        assert!(pitch.abs() < 1e-9, "{path}: pitch moment residual {pitch}");
        assert!(roll.abs() < 1e-9, "{path}: roll moment residual {roll}");
        assert!(rel(w, G * scene.vehicle.mass_kg()) < 1e-12);
        // Every wheel on the ground: the contact point is at z = 0.
        for l in &eq.stations {
            assert!(l.contact_m.z.abs() < 1e-9);
        }
    }
}

#[test]
fn loads_follow_eq7_plus_the_unsprung_weight_on_a_level_hull() {
    let scene = load(PAPER);
    let eq = solve(&scene.vehicle).unwrap();
    assert!(eq.pose.pitch_rad.abs() < 1e-6_f64.to_radians());
    for (st, l) in scene.vehicle.stations.iter().zip(&eq.stations) {
        let bar = st.spring.bar();
        let b = st.arm.length_m;
        // Eq (7): Q = G·π·d⁴/(32·L_a)·(β₀ − β)/(b·cos β), written out.
        let k = bar.shear_modulus_pa * std::f64::consts::PI * bar.diameter_m.powi(4)
            / (32.0 * bar.active_length_m);
        let eq7 = k * (bar.free_angle_rad - l.beta_rad) / (b * l.beta_rad.cos());
        let unsprung = G * (st.wheel.mass_kg + st.arm.mass_kg * st.arm.cg_from_pivot_m / b);
        assert!(rel(l.load_n, eq7 + unsprung) < 1e-6, "{}", st.label());
    }
}

#[test]
fn paper_scene_reproduces_table1_calculated_column() {
    let scene = load(PAPER);
    let eq = solve(&scene.vehicle).unwrap();
    let table = scene
        .reference
        .as_ref()
        .expect("the paper scene refers to Table 1");
    for (st, l) in scene.vehicle.stations.iter().zip(&eq.stations) {
        let row = table.rows.iter().find(|r| r.station == st.index).unwrap();
        let err = rel(l.load_n, row.calculated_n);
        assert!(
            err < 0.005,
            "{}: {:.0} N vs Table 1 {:.0} N ({:.3} %)",
            st.label(),
            l.load_n,
            row.calculated_n,
            100.0 * err
        );
    }
    // The weight is that of the printed column on both sides (46.37 t).
    let printed: f64 = table.rows.iter().map(|r| r.calculated_n).sum();
    assert!(rel(eq.weight_n, 2.0 * printed) < 1e-6);
}

fn assert_level(eq: &tracksim_statics::Equilibrium, clearance: f64) {
    assert!(
        eq.pose.pitch_rad.to_degrees().abs() < 1e-6,
        "pitch {}°",
        eq.pose.pitch_rad.to_degrees()
    );
    assert!(
        eq.pose.roll_rad.to_degrees().abs() < 1e-6,
        "roll {}°",
        eq.pose.roll_rad.to_degrees()
    );
    assert!(
        (eq.pose.clearance_m - clearance).abs() < 1e-6,
        "clearance {}",
        eq.pose.clearance_m
    );
}

#[test]
fn design_then_statics_gives_a_level_hull_at_the_clearance() {
    for path in [PAPER, HYBRID] {
        let mut scene = load(path);
        // Move the centre of gravity so the scene's own angles no longer level it.
        scene.vehicle.hull.cg_m.x += 0.25;
        scene.vehicle.hull.cg_m.y += 0.03;
        let before = solve(&scene.vehicle).unwrap();
        assert!(before.pose.pitch_rad.to_degrees().abs() > 0.1);
        for clearance in [0.42, 0.47] {
            let d = design(&scene.vehicle, clearance, &DesignTarget::Automatic).unwrap();
            // Solved afresh from the designed vehicle, not taken from the design's own check.
            let eq = solve(&d.vehicle).unwrap();
            assert_level(&eq, clearance);
        }
    }
}

#[test]
fn design_with_target_loads_hits_them_when_they_balance() {
    let scene = load(PAPER);
    let eq0 = solve(&scene.vehicle).unwrap();
    // Balanced targets: the current loads, with a load moved between two stations so that force and
    // moments are unchanged (ΔQ at x1, x2, x3 with ΣΔQ = 0 and ΣΔQ·x = 0).
    let left: Vec<_> = eq0
        .stations
        .iter()
        .filter(|l| l.side == Side::Left)
        .collect();
    let (x1, x2, x3) = (
        left[0].contact_m.x,
        left[1].contact_m.x,
        left[2].contact_m.x,
    );
    let d1 = 1000.0;
    let d3 = d1 * (x2 - x1) / (x3 - x2);
    let d2 = -(d1 + d3);
    let mut targets: Vec<f64> = left.iter().map(|l| l.load_n).collect();
    targets[0] += d1;
    targets[1] += d2;
    targets[2] += d3;
    let d = design(&scene.vehicle, 0.5, &DesignTarget::Loads(targets.clone())).unwrap();
    // Balanced targets need no correction, to rounding (the scene's angles are given to 1e-6°, so
    // its own pose is level only to ~1e-9 m).
    assert!(
        d.load_correction_n.iter().all(|c| c.abs() < 1e-3),
        "{:?}",
        d.load_correction_n
    );
    let eq = solve(&d.vehicle).unwrap();
    assert_level(&eq, 0.5);
    for l in &eq.stations {
        let t = targets[l.index - 1];
        assert!(
            rel(l.load_n, t) < 1e-8,
            "{}{}: {} vs {t}",
            l.side.name(),
            l.index,
            l.load_n
        );
    }
}

#[test]
fn hybrid_stiffness_matches_a_finite_difference_of_its_load_curve() {
    let scene = load(HYBRID);
    let st: &Station = &scene.vehicle.stations[0];
    assert_eq!(st.spring.kind(), "hybrid");
    for deg in [-10.0f64, 0.0, 10.0, 20.0, 30.0, 40.0] {
        let b = deg.to_radians();
        let h = 1e-6;
        // dQ/dw from the load curve Q(β) and the wheel rise w(β), central differences.
        let dq = stiffness::spring_load_n(st, b + h) - stiffness::spring_load_n(st, b - h);
        let dw = stiffness::wheel_rise_m(st, b + h) - stiffness::wheel_rise_m(st, b - h);
        let fd = dq / dw;
        let an = stiffness::wheel_rate_n_per_m(st, b);
        assert!(rel(an, fd) < 1e-5, "β={deg}°: {an} vs {fd}");
    }
    // The gas spring stiffens as the wheel rises: more rate near the bump stop than at static.
    let eq = solve(&scene.vehicle).unwrap();
    let bs = eq.stations[0].beta_rad;
    assert!(stiffness::wheel_rate_n_per_m(st, -0.2) > 1.5 * stiffness::wheel_rate_n_per_m(st, bs));
}

#[test]
fn every_reference_scene_loads_and_solves() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let eq = solve(&scene.vehicle).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(eq.residual.max_abs() < 1e-12);
            n += 1;
        }
    }
    assert!(n >= 2);
}

// ---- `tracksim statics --json` with the track (issue 20, item 5) ----

/// The tracks' statics through the command line: `track`, `load_with_track_n`, `--strand-tensions`.
mod common;

mod with_track {
    use super::{G, PAPER, load, rel};
    use crate::common::{json, tracksim};
    use serde_json::Value;

    const MIXED: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/mixed-5wheel-asymmetric.toml"
    );

    fn f(v: &Value) -> f64 {
        v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
    }

    /// The per-station `load_with_track_n` of a `statics --json` object, in the vehicle's order.
    fn loads_with_track(v: &Value) -> Vec<f64> {
        v["stations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| f(&s["load_with_track_n"]))
            .collect()
    }

    /// A strand-tension file in a fresh temporary folder (kept alive by the returned guard).
    fn tension_file(text: &str) -> (tempfile::TempDir, String) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("strands.json");
        std::fs::write(&path, text).unwrap();
        (dir, path.display().to_string())
    }

    /// The paper scene with its track: a `track` object and every station's load with the track.
    /// The weights from the scene file's numbers: the vehicle (hull, arms, wheels and both sides'
    /// sprocket, idler and rollers) and the two loops (shoes × (shoe + connector) × g). The wheel
    /// loads do not sum to vehicle + loops: the ground runs' weight rests on the ground directly,
    /// and the strands pull the sprockets and idlers (and the top runs the rollers) down, which the
    /// wheels carry on top of the vehicle. So: Σ wheel loads + Σ the track's vertical force on
    /// sprockets, idlers and rollers = the vehicle's weight; Σ ground pushes through the shoes +
    /// Σ ground runs' weight = vehicle + loops; `weight_n` = vehicle + loops.
    #[test]
    fn statics_json_on_a_tracked_scene_has_the_track_and_the_loads_with_it() {
        let sc = load(PAPER);
        let t = sc.track.as_ref().unwrap();
        let v = json(&["statics", PAPER, "--json"]);
        let tr = &v["track"];
        assert_eq!(tr["tension_source"], "idler_balance", "{tr}");
        assert!(tr.get("strand_tensions_file").is_none());

        let loads = loads_with_track(&v);
        assert_eq!(loads.len(), 14);
        assert_eq!(tr["stations"].as_array().unwrap().len(), 14);
        for (s, q) in tr["stations"].as_array().unwrap().iter().zip(&loads) {
            assert_eq!(f(&s["load_with_track_n"]), *q);
            assert!(*q > 0.0 && f(&s["ground_push_n"]) > 0.0);
        }
        // The bare load is still `load_n`, and the track's weight and tension add to every wheel.
        for s in v["stations"].as_array().unwrap() {
            assert!(f(&s["load_with_track_n"]) > f(&s["load_n"]), "{s}");
        }

        let unsprung: f64 = sc
            .vehicle
            .stations
            .iter()
            .map(|s| s.arm.mass_kg + s.wheel.mass_kg)
            .sum();
        let gear = t.sprocket.mass_kg
            + t.idler.mass_kg
            + t.return_rollers.iter().map(|r| r.mass_kg).sum::<f64>();
        let w_vehicle = G * (sc.vehicle.hull.mass_kg + unsprung + 2.0 * gear);
        let w_loops = G * 2.0 * t.shoes_per_side as f64 * (t.shoe_mass_kg + t.connector_mass_kg);

        let mut parts = 0.0;
        let mut runs = 0.0;
        for side in ["left", "right"] {
            let s = &tr[side];
            assert_eq!(s["side"], side);
            assert_eq!(s["tension_source"], "idler_balance");
            for k in [
                "top_strand_tension_n",
                "bottom_strand_tension_n",
                "idler_balance_force_n",
                "tensioner_force_n",
            ] {
                assert!(f(&s[k]) > 0.0, "{side}.{k}");
            }
            // One tension: the idler's balance is the tensioner's force.
            assert!(rel(f(&s["idler_balance_force_n"]), f(&s["tensioner_force_n"])) < 1e-6);
            let wheels = s["road_wheels"].as_array().unwrap();
            assert_eq!(wheels.len(), 7);
            for (j, w) in wheels.iter().enumerate() {
                assert_eq!(w["kind"], "road_wheel");
                assert_eq!(w["index"].as_u64(), Some(j as u64 + 1));
                assert_eq!(w["force_n"].as_array().unwrap().len(), 2);
            }
            assert_eq!(s["sprocket"]["kind"], "sprocket");
            assert_eq!(s["idler"]["kind"], "idler");
            let rollers = s["rollers"].as_array().unwrap();
            assert_eq!(rollers.len(), t.return_rollers.len());
            parts += f(&s["sprocket"]["vertical_n"])
                + f(&s["idler"]["vertical_n"])
                + rollers.iter().map(|r| f(&r["vertical_n"])).sum::<f64>();
            runs += f(&s["ground_run_weight_n"]);
        }
        let total: f64 = loads.iter().sum();
        assert!(
            rel(total + parts, w_vehicle) < 1e-9,
            "{total} + {parts} vs {w_vehicle}"
        );
        assert!(rel(f(&tr["total_load_with_track_n"]), total) < 1e-12);
        let pushes: f64 = tr["stations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| f(&s["ground_push_n"]))
            .sum();
        assert!(rel(pushes + runs, w_vehicle + w_loops) < 1e-9);
        assert!(rel(f(&tr["weight_n"]), w_vehicle + w_loops) < 1e-9);
        assert!(rel(f(&tr["track_weight_n"]), w_loops) < 1e-9);
    }

    #[test]
    fn statics_json_without_a_track_has_no_track_object() {
        assert!(load(MIXED).track.is_none());
        let v = json(&["statics", MIXED, "--json"]);
        assert!(v.get("track").is_none_or(Value::is_null), "{}", v["track"]);
        for s in v["stations"].as_array().unwrap() {
            assert!(s.get("load_with_track_n").is_none_or(Value::is_null));
            assert!(f(&s["load_n"]) > 0.0);
        }
        // No track to give tensions to.
        let (_dir, file) = tension_file(
            r#"{"left": {"top_n": 1e4, "bottom_n": 1e4}, "right": {"top_n": 1e4, "bottom_n": 1e4}}"#,
        );
        let (code, _, stderr) = tracksim(&["statics", MIXED, "--json", "--strand-tensions", &file]);
        assert_ne!(code, 0);
        assert!(stderr.contains("no [track]"), "{stderr}");
    }

    /// The idler-balance tensions given back through `--strand-tensions` are reported as given and
    /// reproduce the loads (both solves converge the pose to 1e-12 of the weight and the loop's
    /// closure to 1e-9 m); a split between the strands moves the loads.
    #[test]
    fn given_strand_tensions_are_reported_and_reproduce_the_idler_balance() {
        let solved = json(&["statics", PAPER, "--json"]);
        let side = |v: &Value, s: &str| {
            let t = &v["track"][s];
            (
                f(&t["top_strand_tension_n"]),
                f(&t["bottom_strand_tension_n"]),
            )
        };
        let ((lt, lb), (rt, rb)) = (side(&solved, "left"), side(&solved, "right"));
        let (_dir, file) = tension_file(&format!(
            r#"{{"left": {{"top_n": {lt:?}, "bottom_n": {lb:?}}}, "right": {{"top_n": {rt:?}, "bottom_n": {rb:?}}}}}"#
        ));
        let given = json(&["statics", PAPER, "--json", "--strand-tensions", &file]);
        let tr = &given["track"];
        assert_eq!(tr["tension_source"], "given");
        assert_eq!(tr["left"]["tension_source"], "given");
        assert_eq!(tr["strand_tensions_file"].as_str(), Some(file.as_str()));
        for (a, b) in loads_with_track(&given)
            .iter()
            .zip(loads_with_track(&solved))
        {
            assert!(rel(*a, b) < 1e-9, "{a} vs {b}");
        }
        assert!(rel(side(&given, "left").0, lt) < 1e-12);
        // The bare statics are untouched by the tensions.
        assert_eq!(
            given["stations"][0]["load_n"],
            solved["stations"][0]["load_n"]
        );

        // 2 kN more in the top strands than in the bottom ones: reported, and the loads move.
        let (_dir2, split) = tension_file(&format!(
            r#"{{"left": {{"top_n": {}, "bottom_n": {}}}, "right": {{"top_n": {}, "bottom_n": {}}}}}"#,
            lt + 1e3,
            lb - 1e3,
            rt + 1e3,
            rb - 1e3
        ));
        let v = json(&["statics", PAPER, "--json", "--strand-tensions", &split]);
        assert!((f(&v["track"]["left"]["top_strand_tension_n"]) - (lt + 1e3)).abs() < 1e-6);
        let moved = loads_with_track(&v)
            .iter()
            .zip(loads_with_track(&solved))
            .map(|(a, b)| rel(*a, b))
            .fold(0.0, f64::max);
        assert!(moved > 1e-4, "{moved}");

        // The table says so too.
        let (code, stdout, stderr) = tracksim(&["statics", PAPER, "--strand-tensions", &split]);
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains("load_track_N"), "{stdout}");
        assert!(stdout.contains(&format!("given in {split}")), "{stdout}");
    }

    /// A bad strand-tension file: a non-zero exit, no panic, the file and the key named.
    #[test]
    fn a_bad_strand_tension_file_is_an_error_naming_the_file_and_the_key() {
        for (text, key) in [
            (r#"{"left": {"top_n": 1e4, "bottom_n": 1e4}}"#, "right"),
            (
                r#"{"left": {"top_n": 1e4}, "right": {"top_n": 1e4, "bottom_n": 1e4}}"#,
                "left.bottom_n",
            ),
            (
                r#"{"left": {"top_n": "lots", "bottom_n": 1e4}, "right": {"top_n": 1e4, "bottom_n": 1e4}}"#,
                "left.top_n",
            ),
            (
                r#"{"left": {"top_n": 1e4, "bottom_n": 1e4}, "right": {"top_n": -5, "bottom_n": 1e4}}"#,
                "right.top_n",
            ),
            (
                r#"{"left": {"top_n": 1e4, "botom_n": 1e4}, "right": {"top_n": 1e4, "bottom_n": 1e4}}"#,
                "botom_n",
            ),
            (r#"{"left": {"top_n": 1e4, "#, "not JSON"),
        ] {
            let (_dir, file) = tension_file(text);
            let (code, stdout, stderr) =
                tracksim(&["statics", PAPER, "--json", "--strand-tensions", &file]);
            assert_eq!(code, 1, "{text}: {stderr}");
            assert!(stdout.is_empty(), "{stdout}");
            assert!(
                stderr.contains(&file) && stderr.contains(key),
                "{text}: {key} in {stderr}"
            );
            assert!(!stderr.contains("panicked"), "{stderr}");
        }
        let missing = "/nonexistent/strands.json";
        let (code, _, stderr) = tracksim(&["statics", PAPER, "--strand-tensions", missing]);
        assert_eq!(code, 1);
        assert!(stderr.contains(missing), "{stderr}");
    }
}
