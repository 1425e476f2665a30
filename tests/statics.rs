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
