//! The test vehicles of `tests/vehicles/` (issue 20): vehicles the code was never tuned on.
//!
//! Every `tests/vehicles/*.toml` must pass `tracksim check`, carry no tuning of its own (no
//! `[track.solver]`, no `[track.settle]`), and have an analytic equilibrium (`tracksim statics
//! --json`) that independent closed forms confirm. The closed forms here share no code with the
//! statics crate: the masses and the geometry are read from the file as written
//! (`tracksim_scene::parse_file`, the serde types, before any resolving or mirroring), the arm and
//! wheel positions, the hull's rotation, the bar and strut laws are written out below, and the
//! statics are read from the binary's JSON. With the project's defaults each settles on its tracks
//! from both starts to the track criteria (docs/test-vehicles.md).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;
use tracksim_scene::file::{ArmDirectionFile, SceneFile, SpringFile, StationFile};

/// Standard gravity (CGPM 1901), m/s²: the value the statics use for "weight" (a 15 000 kg
/// vehicle weighs 147 099.75 N).
const G: f64 = 9.80665;

/// The statics solve their equations by Newton's method to rounding (residuals ~1e-15, relative)
/// and the JSON prints every float to round-trip precision; 1e-9 leaves six orders of magnitude
/// for the rounding of the trigonometry here and there, and still catches any real imbalance (a
/// misplaced 1 kg on a 15 t vehicle is 7e-5 of its weight).
const REL_TOL: f64 = 1e-9;
/// Positions: the same argument, on vehicles of a few metres.
const POS_TOL_M: f64 = 1e-9;

fn vehicles() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vehicles");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    // The issue asks for at least three: light 5-station, 8-station 60 t, 6-station hybrid.
    assert!(v.len() >= 3, "{} vehicles in {}", v.len(), dir.display());
    v
}

fn parse(path: &Path) -> SceneFile {
    let text = std::fs::read_to_string(path).unwrap();
    tracksim_scene::parse_file(&path.display().to_string(), &text).unwrap_or_else(|e| panic!("{e}"))
}

fn statics(path: &Path) -> Value {
    common::json(&["statics", path.to_str().unwrap(), "--json"])
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

/// A station as written, with its side (`"left"`/`"right"`) and 1-based index from the front; the
/// right side mirrors the left (y → −y) when the file gives none (docs/scene-format.md).
fn stations(file: &SceneFile) -> Vec<(&'static str, usize, [f64; 3], f64, &StationFile)> {
    let v = &file.vehicle;
    let mut out = Vec::new();
    for (i, s) in v.left.iter().enumerate() {
        let wy = s.wheel_y_m.unwrap_or(s.pivot_m[1]);
        out.push(("left", i + 1, s.pivot_m, wy, s));
    }
    match &v.right {
        Some(right) => {
            for (i, s) in right.iter().enumerate() {
                let wy = s.wheel_y_m.unwrap_or(s.pivot_m[1]);
                out.push(("right", i + 1, s.pivot_m, wy, s));
            }
        }
        None => {
            for (i, s) in v.left.iter().enumerate() {
                let wy = s.wheel_y_m.unwrap_or(s.pivot_m[1]);
                let p = [s.pivot_m[0], -s.pivot_m[1], s.pivot_m[2]];
                out.push(("right", i + 1, p, -wy, s));
            }
        }
    }
    out
}

/// The JSON's station entry for a side and index.
fn json_station<'a>(st: &'a Value, side: &str, index: usize) -> &'a Value {
    st["stations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["side"] == side && s["index"].as_u64() == Some(index as u64))
        .unwrap_or_else(|| panic!("no station {side} {index} in the statics JSON"))
}

/// Hull-to-world: rotation about y by the pitch after rotation about x by the roll (ISO 8855, as
/// docs/scene-format.md and the statics' `pitch_deg`/`roll_deg`), the hull origin (belly centre)
/// at the clearance above the world origin.
fn to_world(p: [f64; 3], pitch: f64, roll: f64, clearance: f64) -> [f64; 3] {
    let (x, y, z) = (p[0], p[1], p[2]);
    // Roll about x.
    let (y1, z1) = (
        y * roll.cos() - z * roll.sin(),
        y * roll.sin() + z * roll.cos(),
    );
    // Then pitch about y.
    let (x2, z2) = (
        x * pitch.cos() + z1 * pitch.sin(),
        -x * pitch.sin() + z1 * pitch.cos(),
    );
    [x2, y1, z2 + clearance]
}

/// Trailing arm: the wheel behind the pivot; `β` below the hull's horizontal.
fn along_sign(dir: ArmDirectionFile) -> f64 {
    match dir {
        ArmDirectionFile::Trailing => -1.0,
        ArmDirectionFile::Leading => 1.0,
    }
}

/// The whole vehicle's weight, N, from the file's masses: hull plus every station's arm and wheel.
fn weight_n(file: &SceneFile) -> f64 {
    let v = &file.vehicle;
    let mut m = v.hull.mass_kg;
    for (_, _, _, _, s) in stations(file) {
        m += v.arms[&s.arm].mass_kg + v.wheels[&s.wheel].mass_kg;
    }
    G * m
}

#[test]
fn every_test_vehicle_passes_check() {
    for path in vehicles() {
        let (code, stdout, stderr) = common::tracksim(&["check", path.to_str().unwrap()]);
        assert_eq!(code, 0, "{}: {stderr}", path.display());
        assert!(stdout.contains(": ok:"), "{}: {stdout}", path.display());
        // Every test vehicle has a track, and the check covered its wrap.
        assert!(
            stdout.contains("with a track"),
            "{}: {stdout}",
            path.display()
        );
    }
}

#[test]
fn test_vehicles_carry_no_tuning_and_cover_both_sprocket_ends() {
    let (mut front, mut rear) = (0, 0);
    for path in vehicles() {
        let file = parse(&path);
        let track = file
            .track
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no [track]", path.display()));
        // The project's defaults must do: no per-vehicle solver or settle tuning.
        assert!(
            track.solver.is_none(),
            "{}: has [track.solver]",
            path.display()
        );
        assert!(
            track.settle.is_none(),
            "{}: has [track.settle]",
            path.display()
        );
        // A double-pin track (end connectors), a tensioner with travel, an idler at the other end.
        assert!(track.connector_mass_kg > 0.0, "{}", path.display());
        assert!(track.tensioner.travel_m > 0.0, "{}", path.display());
        if track.sprocket.x_m > 0.0 {
            front += 1;
            assert!(track.idler.x_m < 0.0, "{}", path.display());
        } else {
            rear += 1;
            assert!(track.idler.x_m > 0.0, "{}", path.display());
        }
    }
    assert!(
        front >= 1 && rear >= 1,
        "{front} front and {rear} rear sprockets"
    );
}

#[test]
fn statics_wheel_loads_sum_to_the_weight_from_the_file() {
    for path in vehicles() {
        let file = parse(&path);
        let st = statics(&path);
        let w = weight_n(&file);
        assert!(
            (f(&st, "weight_n") - w).abs() < REL_TOL * w,
            "{}: statics weight {} N, file {w} N",
            path.display(),
            f(&st, "weight_n")
        );
        let loads: Vec<f64> = st["stations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| f(s, "load_n"))
            .collect();
        assert_eq!(loads.len(), stations(&file).len(), "{}", path.display());
        assert!(
            loads.iter().all(|&q| q > 0.0),
            "{}: {loads:?}",
            path.display()
        );
        let sum: f64 = loads.iter().sum();
        assert!(
            (sum - w).abs() < REL_TOL * w,
            "{}: loads sum to {sum} N, weight {w} N",
            path.display()
        );
    }
}

#[test]
fn statics_pose_is_level_with_every_arm_inside_its_stops_and_every_wheel_on_the_ground() {
    for path in vehicles() {
        let file = parse(&path);
        let st = statics(&path);
        let hull = &st["hull"];
        let (pitch, roll) = (
            f(hull, "pitch_deg").to_radians(),
            f(hull, "roll_deg").to_radians(),
        );
        let clearance = f(hull, "clearance_m");
        // The free angles were written by `tracksim design` (to 1e-6°) for a level hull at the
        // design clearance: level to rounding (1e-15°); 1e-4° allows a hand-rounded angle.
        assert!(
            f(hull, "pitch_deg").abs() < 1e-4 && f(hull, "roll_deg").abs() < 1e-4,
            "{}: pitch {}°, roll {}°",
            path.display(),
            f(hull, "pitch_deg"),
            f(hull, "roll_deg")
        );
        let design = file.vehicle.hull.clearance_m.unwrap();
        assert!(
            (clearance - design).abs() < 1e-6,
            "{}: clearance {clearance} m, design {design} m",
            path.display()
        );
        // The hull's centre of gravity at the height the JSON gives.
        let cg = to_world(file.vehicle.hull.cg_m, pitch, roll, clearance);
        assert!((cg[2] - f(hull, "heave_m")).abs() < POS_TOL_M);
        for (side, index, pivot, wheel_y, s) in stations(&file) {
            let js = json_station(&st, side, index);
            let arm = &file.vehicle.arms[&s.arm];
            let wheel = &file.vehicle.wheels[&s.wheel];
            let beta = f(js, "beta_deg");
            assert!(
                arm.bump_stop_deg < beta && beta < arm.rebound_stop_deg,
                "{} {side} {index}: β = {beta}° outside [{}, {}]",
                path.display(),
                arm.bump_stop_deg,
                arm.rebound_stop_deg
            );
            let b = beta.to_radians();
            let centre = [
                pivot[0] + along_sign(arm.direction) * arm.length_m * b.cos(),
                wheel_y,
                pivot[2] - arm.length_m * b.sin(),
            ];
            let w = to_world(centre, pitch, roll, clearance);
            // On flat ground the wheel touches at its lowest point, one radius under its centre.
            assert!(
                (w[2] - wheel.radius_m).abs() < POS_TOL_M,
                "{} {side} {index}: wheel centre {} m above the ground, radius {} m",
                path.display(),
                w[2],
                wheel.radius_m
            );
        }
    }
}

/// World x of the arm pivot, the arm's centre of gravity and the wheel centre (= the contact point
/// on flat ground), and the arm CG's and wheel centre's world y.
struct StationPlace {
    pivot_x: f64,
    arm_cg: [f64; 3],
    wheel: [f64; 3],
}

fn place(
    file: &SceneFile,
    pivot: [f64; 3],
    wheel_y: f64,
    s: &StationFile,
    beta_rad: f64,
    pose: (f64, f64, f64),
) -> StationPlace {
    let (pitch, roll, clearance) = pose;
    let arm = &file.vehicle.arms[&s.arm];
    let sign = along_sign(arm.direction);
    let cg_from_pivot = arm.cg_from_pivot_m.unwrap_or(arm.length_m / 2.0);
    let at = |r: f64, y: f64| {
        to_world(
            [
                pivot[0] + sign * r * beta_rad.cos(),
                y,
                pivot[2] - r * beta_rad.sin(),
            ],
            pitch,
            roll,
            clearance,
        )
    };
    StationPlace {
        pivot_x: to_world(pivot, pitch, roll, clearance)[0],
        // The arm is cranked outwards: its centre of gravity midway in y (docs/scene-format.md).
        arm_cg: at(cg_from_pivot, 0.5 * (pivot[1] + wheel_y)),
        wheel: at(arm.length_m, wheel_y),
    }
}

#[test]
fn statics_pitch_and_roll_moments_balance_about_the_cg_from_the_file() {
    for path in vehicles() {
        let file = parse(&path);
        let st = statics(&path);
        let hull = &st["hull"];
        let pose = (
            f(hull, "pitch_deg").to_radians(),
            f(hull, "roll_deg").to_radians(),
            f(hull, "clearance_m"),
        );
        let v = &file.vehicle;
        // The whole vehicle's centre of gravity in the world, from the file's masses at the JSON's
        // pose and arm angles.
        let hull_cg = to_world(v.hull.cg_m, pose.0, pose.1, pose.2);
        let mut m = v.hull.mass_kg;
        let (mut mx, mut my) = (m * hull_cg[0], m * hull_cg[1]);
        let mut places = Vec::new();
        for (side, index, pivot, wheel_y, s) in stations(&file) {
            let js = json_station(&st, side, index);
            let p = place(
                &file,
                pivot,
                wheel_y,
                s,
                f(js, "beta_deg").to_radians(),
                pose,
            );
            let (ma, mw) = (v.arms[&s.arm].mass_kg, v.wheels[&s.wheel].mass_kg);
            m += ma + mw;
            mx += ma * p.arm_cg[0] + mw * p.wheel[0];
            my += ma * p.arm_cg[1] + mw * p.wheel[1];
            places.push((js, p));
        }
        let (cg_x, cg_y) = (mx / m, my / m);
        // The JSON gives x and y from the vehicle's centre of gravity; its offset is read from the
        // pivots (whose world x is computed here from the file), and must be one offset for all.
        let offset_x = places[0].1.pivot_x - f(places[0].0, "pivot_x_m");
        // And the statics' CG is ours.
        assert!(
            (offset_x - cg_x).abs() < POS_TOL_M,
            "{}: CG x {cg_x} m here, {offset_x} m in the statics",
            path.display()
        );
        // The same for y, read from the wheels (the JSON gives the contacts' y, not the pivots').
        let offset_y = places[0].1.wheel[1] - f(places[0].0, "contact_y_m");
        assert!(
            (offset_y - cg_y).abs() < POS_TOL_M,
            "{}: CG y {cg_y} m here, {offset_y} m in the statics",
            path.display()
        );
        let w = G * m;
        let length = v.hull.length_m;
        let (mut pitch_moment, mut roll_moment) = (0.0, 0.0);
        for (js, p) in &places {
            assert!((p.pivot_x - f(js, "pivot_x_m") - offset_x).abs() < POS_TOL_M);
            // The contact point is under the wheel centre on flat ground.
            let contact_x = f(js, "contact_x_m") + offset_x;
            assert!(
                (contact_x - p.wheel[0]).abs() < POS_TOL_M,
                "{}: contact x {contact_x} m, wheel centre x {} m",
                path.display(),
                p.wheel[0]
            );
            let contact_y = f(js, "contact_y_m") + offset_y;
            assert!((contact_y - p.wheel[1]).abs() < POS_TOL_M);
            let q = f(js, "load_n");
            // Moments about the CG of the loads at the JSON's contact positions (the weight itself
            // has no moment there).
            pitch_moment += q * (contact_x - cg_x);
            roll_moment += q * (contact_y - cg_y);
        }
        assert!(
            pitch_moment.abs() < REL_TOL * w * length,
            "{}: pitch moment {pitch_moment} N m about the CG (W·L = {} N m)",
            path.display(),
            w * length
        );
        assert!(
            roll_moment.abs() < REL_TOL * w * length,
            "{}: roll moment {roll_moment} N m about the CG",
            path.display()
        );
    }
}

/// The unit's torque on the arm (wheel-down sense), N·m, by the laws of docs/scene-format.md
/// written out: the bar `k_t·(β₀ − β)` with `k_t = G·π·d⁴/(32·L_a)`; the strut
/// `F = A·(p₀·(V₀/(V₀ − A·s))^γ − p_atm)`, travel `s` from full extension, torque `−F·ds/dβ` with
/// the crank pin at `β + offset` from the pivot.
fn unit_torque_nm(spring: &SpringFile, free_angle_deg: f64, beta_rad: f64) -> f64 {
    let bar = &spring.torsion_bar;
    let k = bar.shear_modulus_gpa * 1e9 * std::f64::consts::PI * bar.diameter_m.powi(4)
        / (32.0 * bar.active_length_m);
    let mut t = k * (free_angle_deg.to_radians() - beta_rad);
    if let Some(h) = &spring.hydrogas {
        let l = &h.lever;
        let strut_length = |b: f64| {
            let a = b + l.crank_offset_deg.to_radians();
            let (x, z) = (l.crank_radius_m * a.cos(), -l.crank_radius_m * a.sin());
            (x - l.anchor_along_m).hypot(z - l.anchor_up_m)
        };
        let area = std::f64::consts::PI * h.piston_diameter_m.powi(2) / 4.0;
        let v0 = h.gas_volume_l * 1e-3;
        let s = strut_length(h.extended_beta_deg.to_radians()) - strut_length(beta_rad);
        let p = h.charge_pressure_mpa * 1e6 * (v0 / (v0 - area * s)).powf(h.polytropic_index);
        let force = area * (p - h.atmospheric_pressure_kpa * 1e3);
        // ds/dβ by a central difference (the strut shortens, s grows, as β falls).
        let e = 1e-6;
        let ds_db = -(strut_length(beta_rad + e) - strut_length(beta_rad - e)) / (2.0 * e);
        t += -force * ds_db;
    }
    t
}

#[test]
fn statics_loads_follow_the_spring_laws_on_the_level_hull() {
    let mut units: BTreeMap<&'static str, usize> = BTreeMap::new();
    for path in vehicles() {
        let file = parse(&path);
        let st = statics(&path);
        // Level hull (asserted above): the lever of the load and of the weights about the pivot is
        // the horizontal `b·cos β`, so Q = T/(b·cos β) + g·(m_wheel + m_arm·c/b).
        for (side, index, _, _, s) in stations(&file) {
            let js = json_station(&st, side, index);
            let spring = &file.vehicle.springs[&s.spring];
            units
                .entry(if spring.hydrogas.is_some() {
                    "hybrid"
                } else {
                    "torsion_bar"
                })
                .and_modify(|n| *n += 1)
                .or_insert(1);
            let beta = f(js, "beta_deg").to_radians();
            let t = unit_torque_nm(spring, s.free_angle_deg, beta);
            // The central difference for ds/dβ is good to ~1e-10 of the strut's torque.
            assert!(
                (t - f(js, "spring_torque_nm")).abs() < 1e-7 * t.abs(),
                "{} {side} {index}: torque {t} N m here, {} N m in the statics",
                path.display(),
                f(js, "spring_torque_nm")
            );
            let arm = &file.vehicle.arms[&s.arm];
            let wheel = &file.vehicle.wheels[&s.wheel];
            let c = arm.cg_from_pivot_m.unwrap_or(arm.length_m / 2.0);
            let q = t / (arm.length_m * beta.cos())
                + G * (wheel.mass_kg + arm.mass_kg * c / arm.length_m);
            // The hull is level to 1e-4° (asserted above), which moves the lever by at most
            // tan β · 1.7e-6 rad < 1e-6 relative.
            assert!(
                (q - f(js, "load_n")).abs() < 1e-6 * q,
                "{} {side} {index}: load {q} N here, {} N in the statics",
                path.display(),
                f(js, "load_n")
            );
        }
    }
    // The family covers both kinds of unit.
    assert!(units.contains_key("torsion_bar") && units.contains_key("hybrid"));
}

/// The vehicle's weight with both its tracks, N, from the file's masses: [`weight_n`] plus, per
/// side, the shoes and end connectors of the loop, the sprocket, the idler and the return rollers.
fn weight_with_tracks_n(file: &SceneFile) -> f64 {
    let t = file.track.as_ref().expect("a track");
    let loop_kg = f64::from(t.shoes_per_side) * (t.shoe_mass_kg + t.connector_mass_kg);
    // The idler's mass is required; a roller's defaults to 30 kg (docs/scene-format.md).
    let gear_kg = t.sprocket.mass_kg
        + t.idler.mass_kg.expect("the idler's mass")
        + t.return_rollers
            .iter()
            .map(|r| r.mass_kg.unwrap_or(30.0))
            .sum::<f64>();
    weight_n(file) + 2.0 * G * (loop_kg + gear_kg)
}

/// With the project's defaults (no `[track.solver]`, no `[track.settle]`), every test vehicle
/// settles on its tracks (simulated by default), from its drop and from the analytic pose, and
/// passes the verification at its physical settings, to issue 20's criteria: every
/// pin within 0.5 mm, no contact deeper than 2 mm, and the ground carrying the weight (summed here
/// from the file) within 0.2 %. The defaults are what `docs/chain-methods.md` measured on other
/// vehicles: a 1/240 s step in substeps of 1/3840 s (docs/simulation.md, "Defaults with the
/// track").
#[test]
fn every_test_vehicle_settles_on_its_tracks_with_the_defaults() {
    for path in vehicles() {
        let p = path.to_str().unwrap();
        let w = weight_with_tracks_n(&parse(&path));
        for start in [&[][..], &["--from-statics"][..]] {
            let mut args = vec!["settle", p, "--json"];
            args.extend_from_slice(start);
            let r = common::json(&args);
            let what = format!("{} {}", path.display(), start.join(" "));
            assert_eq!(r["settled"], Value::Bool(true), "{what}: not settled");
            let d = &r["diagnostics"];
            let gap = f(d, "max_pin_gap_m");
            assert!(gap <= 5e-4, "{what}: pins {gap} m apart");
            let pen = f(d, "max_penetration_m");
            assert!(pen <= 2e-3, "{what}: penetration {pen} m");
            // Verified at the physical settings (every aid off, real masses, held 1 s): what
            // moved stays within the limits, and the readings above are after it.
            let v = &r["verification"];
            assert_eq!(v["passed"], Value::Bool(true), "{what}: {v}");
            assert!(f(v, "hold_s") >= 1.0 - 1e-9, "{what}: {v}");
            assert!(f(v, "load_change_rel") <= 5e-3, "{what}: {v}");
            assert!(f(v, "hull_drift_m") <= 1e-3, "{what}: {v}");
            assert!(f(v, "max_pin_gap_m") <= 5e-4, "{what}: {v}");
            let reaction = f(&r, "ground_reaction_n");
            assert!(
                (reaction / w - 1.0).abs() <= 2e-3,
                "{what}: ground reaction {reaction} N, weight {w} N"
            );
        }
    }
}
