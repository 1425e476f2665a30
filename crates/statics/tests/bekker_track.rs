//! The 2D track-on-Bekker reference (`tracksim_statics::bekker_track`) against closed forms worked
//! out here: a uniformly loaded chain of shoes and a rigid plate (Bekker's plate sinkage); a rigid
//! wheel on a tensioned belt on a linear Winkler foundation (`T·w″ = k·b·w` off the contact, the
//! belt tangent to the wheel where it leaves it); the vertical balance of a shipped vehicle; the
//! limit of a very stiff soil (the statics with the track); non-finite and degenerate inputs.

use tracksim_scene::Scene;
use tracksim_soil::Soil;
use tracksim_soil::closed_form::uniform_track_sinkage_m;
use tracksim_statics::bekker_track::{
    CreepOptions, GroundRun, MEMORY_POINTS, RunWheel, ShoeModel, SoilTrackEquilibrium,
    SoilTrackOptions, WheelState, Wrap, creep_on_soil, solve_ground_run,
    solve_ground_run_remembering, solve_ground_run_with, solve_on_soil, solve_on_soil_shoes,
};
use tracksim_statics::{
    PerSideStrandTensions, StaticsError, StrandTensions, solve_with_track,
    solve_with_track_tensions,
};

fn scene(name: &str) -> Scene {
    tracksim_scene::load(format!(
        "{}/../../scenes/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

fn soil(name: &str) -> Soil {
    tracksim_soil::named_soil(name).unwrap()
}

/// A linear (Winkler) soil: `p = k·z`.
fn winkler(k_pa_per_m: f64) -> Soil {
    Soil {
        name: "winkler".into(),
        n: 1.0,
        k_c: 0.0,
        k_phi: k_pa_per_m,
        ..soil("dry_sand")
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

const SOILS: [&str; 3] = ["sandy_loam_lll_15", "clayey_soil_thai_38", "dry_sand"];

/// (1a) A chain of shoes each carrying the same weight, under tension, sinks uniformly by
/// `(W/(A·k))^(1/n)`, `k = k_c/b + k_φ`: the tension pulls nothing when all links are level.
#[test]
fn a_uniformly_loaded_chain_sinks_as_bekker_s_plate() {
    for name in SOILS {
        let s = soil(name);
        let (n_shoes, w_total) = (20, 40_000.0);
        let run = GroundRun {
            shoe_x_m: (0..n_shoes).map(|k| 0.15 * k as f64).collect(),
            shoe_weight_n: vec![w_total / n_shoes as f64; n_shoes],
            pad_length_m: 0.12,
            width_m: 0.4,
            tension_n: 30_000.0,
        };
        let sol = solve_ground_run(&run, &s, &[], |_, _| unreachable!()).unwrap();
        let area = n_shoes as f64 * run.pad_length_m * run.width_m;
        let k = s.k_c / run.width_m + s.k_phi;
        let z0 = (w_total / (area * k)).powf(1.0 / s.n);
        for z in &sol.shoe_sinkage_m {
            assert!(rel(*z, z0) < 1e-6, "{name}: {z} vs {z0}");
        }
        assert!(rel(sol.soil_force_n(&run), w_total) < 1e-9);
        println!(
            "{name}: chain sinkage {:.6} mm, closed form {:.6} mm",
            sol.shoe_sinkage_m[0] * 1e3,
            z0 * 1e3
        );
    }
}

/// (1b) One long rigid level plate (a single 1.0 × 0.3 m shoe, [`ShoeModel::Level`]) pressed by a
/// wheel with a dead load W off its centre sinks `(W/(A·k))^(1/n)`; the plate's own closed form is `tracksim_soil`'s
/// `uniform_track_sinkage_m` (checked here against the formula too).
#[test]
fn a_rigid_plate_under_a_wheel_sinks_as_bekker_s_plate() {
    for name in SOILS {
        let s = soil(name);
        let run = GroundRun {
            shoe_x_m: vec![0.0],
            shoe_weight_n: vec![0.0],
            pad_length_m: 1.0,
            width_m: 0.3,
            tension_n: 0.0,
        };
        let w = 12_000.0;
        let wheel = RunWheel {
            radius_m: 0.3,
            wrap: Wrap::None,
        };
        let sol = solve_ground_run_with(&run, &s, &[wheel], ShoeModel::Level, |_, _| {
            Ok(WheelState {
                load_n: w,
                x_m: 0.1,
            })
        })
        .unwrap();
        let z0 = (w / (0.3 * (s.k_c / 0.3 + s.k_phi))).powf(1.0 / s.n);
        assert!(rel(z0, uniform_track_sinkage_m(&s, 0.3, 1.0, w)) < 1e-12);
        assert!(rel(sol.shoe_sinkage_m[0], z0) < 1e-6, "{name}");
        assert!(rel(sol.wheel_sinkage_m[0], z0) < 1e-6, "{name}");
        assert!(rel(sol.soil_force_n(&run), w) < 1e-9);
        println!(
            "{name}: plate sinkage {:.6} mm, closed form {:.6} mm",
            sol.shoe_sinkage_m[0] * 1e3,
            z0 * 1e3
        );
    }
}

/// The continuous closed form of a rigid wheel (radius R, load Q) on a weightless belt at tension
/// T on a Winkler foundation `k·b`, the wheel's profile with a flat of length `f` inserted at its
/// bottom (`f` = 0: the circle): in the contact `|x| ≤ a` the belt follows the profile,
/// `w = w₀ − (R − √(R² − (|x| − f/2)₊²))`; outside `w = w(a)·e^(−(|x| − a)/λ)`, `λ = √(T/(k·b))`;
/// the belt is tangent to the wheel at `a` (`u = a − f/2`): `w(a)/λ = u/√(R² − u²)`; and
/// `Q = k·b·∫w dx`. Returns `(a, w₀)`.
fn wheel_on_belt_closed_form(q: f64, r: f64, f: f64, lambda: f64, kb: f64) -> (f64, f64) {
    let h = 0.5 * f;
    let wa_of = |u: f64| lambda * u / (r * r - u * u).sqrt();
    let w0_of = |u: f64| wa_of(u) + r - (r * r - u * u).sqrt();
    let load = |u: f64| {
        let w0 = w0_of(u);
        // ∫_{−u}^{u} (R − √(R² − t²)) dt
        let cap = 2.0 * u * r - (u * (r * r - u * u).sqrt() + r * r * (u / r).asin());
        kb * (2.0 * (u + h) * w0 - cap + 2.0 * lambda * wa_of(u))
    };
    let (mut lo, mut hi) = (0.0, 0.999 * r);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if load(mid) < q {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let u = 0.5 * (lo + hi);
    (u + h, w0_of(u))
}

/// (2) A single rigid wheel on a tensioned chain of contiguous level shoes ([`ShoeModel::Level`];
/// pad = pitch `p`, so the chain is a belt discretised at the pitch) on a linear soil.
///
/// - Off the contact the discrete chain decays by a constant ratio per pitch, `cosh(p/λ_d) = 1 +
///   p²/(2λ²)`, i.e. `λ_d = λ·(1 + (p/λ)²/24 + …)`: the fitted decay length is held to the closed
///   form's `λ` within `(p/λ)²/12` (twice the discretisation's leading term) and to `λ_d` within
///   1e-6.
/// - A level shoe under the wheel sits at the circle's height at its span's nearest point, so the
///   chain sees the circle with a flat of one pitch inserted at its bottom: against the closed form
///   of that profile the wheel's sinkage is held within 1e-4 (the midpoint sampling, O((p/a)²));
///   against the bare circle's within the flat's share of the load, `p·w₀·k·b/Q`, plus 1e-3.
/// - The contact half-length within one pitch, the soil's force equal to the load within 1e-9.
/// - Pitching links of the same chain ([`solve_ground_run`]) follow the bare circle: the wheel's
///   sinkage within 1e-4 of its closed form.
#[test]
fn a_rigid_wheel_on_a_tensioned_belt_on_a_winkler_soil() {
    let (k, b, t, r, q, p) = (1.0e7, 0.4, 20_000.0, 0.3, 20_000.0, 0.002);
    let s = winkler(k);
    let n_shoes = 1001;
    let run = GroundRun {
        shoe_x_m: (0..n_shoes).map(|i| (i as f64 - 500.0) * p).collect(),
        shoe_weight_n: vec![0.0; n_shoes],
        pad_length_m: p,
        width_m: b,
        tension_n: t,
    };
    let wheel = RunWheel {
        radius_m: r,
        wrap: Wrap::None,
    };
    let sol = solve_ground_run_with(&run, &s, &[wheel], ShoeModel::Level, |_, _| {
        Ok(WheelState {
            load_n: q,
            x_m: 0.0,
        })
    })
    .unwrap();
    let lambda = (t / (k * b)).sqrt();
    let lambda_d = p / (1.0 + p * p / (2.0 * lambda * lambda)).acosh();
    // The decay between x = 0.35 and 0.45 m (well outside the contact, far from the ends).
    let z = &sol.shoe_sinkage_m;
    let (i0, i1) = (500 + 175, 500 + 225);
    let fit = p * (i1 - i0) as f64 / (z[i0] / z[i1]).ln();
    println!(
        "decay length: fitted {fit:.6} m, continuous λ {lambda:.6} m ({:+.2e}), discrete λ_d {lambda_d:.6} m ({:+.2e}); bound (p/λ)²/12 = {:.2e}",
        fit / lambda - 1.0,
        fit / lambda_d - 1.0,
        (p / lambda).powi(2) / 12.0
    );
    assert!(rel(fit, lambda) <= (p / lambda).powi(2) / 12.0);
    assert!(rel(fit, lambda_d) <= 1e-6);
    // The profile is symmetric about the wheel.
    for i in 0..500 {
        assert!((z[500 - i] - z[500 + i]).abs() <= 1e-9 * z[500]);
    }
    let (a_flat, w0_flat) = wheel_on_belt_closed_form(q, r, p, lambda, k * b);
    let (a0, w0) = wheel_on_belt_closed_form(q, r, 0.0, lambda, k * b);
    // The contact: the shoes the wheel holds down (those on the circle).
    let on_circle = (0..n_shoes)
        .filter(|&i| {
            let x = run.shoe_x_m[i];
            let delta = (x.abs() - 0.5 * p).max(0.0);
            let bound = sol.wheel_sinkage_m[0] - (r - (r * r - delta * delta).sqrt());
            delta < r && (z[i] - bound).abs() <= 1e-12
        })
        .count();
    let a_num = 0.5 * on_circle as f64 * p;
    let s_w = sol.wheel_sinkage_m[0];
    let flat_share = p * w0 * k * b / q;
    println!(
        "wheel sinkage {:.5} mm; closed form with the pitch's flat {:.5} mm ({:+.3e}), bare circle {:.5} mm ({:+.3} %, flat's share {:.3} %); contact half-length {:.4} m vs {:.4} m (flat), {:.4} m (circle)",
        s_w * 1e3,
        w0_flat * 1e3,
        s_w / w0_flat - 1.0,
        w0 * 1e3,
        100.0 * (s_w / w0 - 1.0),
        100.0 * flat_share,
        a_num,
        a_flat,
        a0
    );
    assert!(rel(s_w, w0_flat) < 1e-4);
    assert!(rel(s_w, w0) < flat_share + 1e-3);
    assert!((a_num - a_flat).abs() <= p);
    assert!(rel(sol.soil_force_n(&run), q) < 1e-9);
    // Pitching links of 2 mm follow the bare circle: no flat.
    let pitched = solve_ground_run(&run, &s, &[wheel], |_, _| {
        Ok(WheelState {
            load_n: q,
            x_m: 0.0,
        })
    })
    .unwrap();
    let s_p = pitched.wheel_sinkage_m[0];
    println!(
        "pitching links: wheel sinkage {:.5} mm, bare circle's closed form {:.5} mm ({:+.3e})",
        s_p * 1e3,
        w0 * 1e3,
        s_p / w0 - 1.0
    );
    println!(
        "pitching soil force − load {:.3e} of it",
        pitched.soil_force_n(&run) / q - 1.0
    );
    assert!(rel(s_p, w0) < 1e-4);
    // The inner balance is held per pin to 1e-13 of the force scale (1e-10 where it creeps at a
    // contact's kink): over 1002 pins, 1e-7.
    assert!(rel(pitched.soil_force_n(&run), q) < 1e-7);
}

fn print_vehicle(name: &str, soil_name: &str, eq: &SoilTrackEquilibrium, sc: &Scene) {
    let t = sc.track.as_ref().unwrap();
    let s = soil(soil_name);
    // z_0 with W/2 per track, b the track width, l the mean first-to-last road-wheel span.
    let spans: Vec<f64> = eq
        .sides
        .iter()
        .map(|side| {
            let xs: Vec<f64> = eq
                .stations
                .iter()
                .filter(|st| st.side == side.side)
                .map(|st| st.wheel_x_m)
                .collect();
            xs.iter().cloned().fold(f64::MIN, f64::max)
                - xs.iter().cloned().fold(f64::MAX, f64::min)
        })
        .collect();
    let l = 0.5 * (spans[0] + spans[1]);
    let z0 = uniform_track_sinkage_m(&s, t.width_m, l, 0.5 * eq.weight_n);
    println!(
        "{name} on {soil_name}: mean sinkage {:.2} mm (z_0 {:.2} mm, {:+.0} %), max sinkage {:.2} mm, max pressure {:.1} kPa, hull sinkage {:.2} mm, pitch {:.3}° (rigid {:.3}°), H {:.0}/{:.0} N, soil force − weight {:.2e} of it",
        eq.mean_sinkage_m * 1e3,
        z0 * 1e3,
        100.0 * (eq.mean_sinkage_m / z0 - 1.0),
        eq.max_sinkage_m * 1e3,
        eq.max_pressure_pa * 1e-3,
        eq.hull_sinkage_m * 1e3,
        eq.hull.pitch_rad.to_degrees(),
        eq.rigid_pitch_rad.to_degrees(),
        eq.ground_run_tension_n[0],
        eq.ground_run_tension_n[1],
        eq.soil_force_n / eq.weight_n - 1.0
    );
    for st in &eq.stations {
        println!(
            "  {:?}{} load {:.0} N, β {:.3}°, wheel sinkage {:.2} mm",
            st.side,
            st.index,
            st.load_n,
            st.beta_deg,
            st.wheel_sinkage_m * 1e3
        );
    }
    let left = &eq.sides[0];
    println!(
        "  left shoes (x m, sinkage mm, kPa, pitch °): {}",
        left.shoe_x_m
            .iter()
            .zip(&left.shoe_sinkage_m)
            .zip(&left.shoe_pressure_pa)
            .zip(&left.shoe_pitch_rad)
            .map(|(((x, z), p), t)| {
                format!(
                    "({x:.3}, {:.2}, {:.0}, {:+.2})",
                    z * 1e3,
                    p * 1e-3,
                    t.to_degrees()
                )
            })
            .collect::<Vec<_>>()
            .join(" ")
    );
}

/// (3a) The shipped vehicles on the soils, pitching and level shoes: the soil carries the
/// whole weight (hull, running gear, both loops) within 1e-6; every wheel's sinkage and load
/// positive and finite; every level shoe in the soil (a pitching shoe between two wheels may be
/// lifted clear of it by its neighbours' tilt, a straight link between its pins); the hull sits lower than on rigid ground; a
/// symmetric vehicle does not roll. Prints the two models side by side.
#[test]
fn shipped_vehicles_on_soil_carry_their_weight_through_the_shoes() {
    let mut table = Vec::new();
    for name in [
        "m113-double-pin",
        "paper-7wheel-torsion",
        "heavy-6wheel-hybrid",
    ] {
        let sc = scene(name);
        for soil_name in SOILS {
            let mut row = Vec::new();
            for model in [ShoeModel::Pitching, ShoeModel::Level] {
                let eq =
                    solve_on_soil_shoes(&sc, &soil(soil_name), &SoilTrackOptions::default(), model)
                        .unwrap();
                println!("{model:?}:");
                print_vehicle(name, soil_name, &eq, &sc);
                assert!(
                    rel(eq.soil_force_n, eq.weight_n) < 1e-6,
                    "{name} on {soil_name}: {} vs {}",
                    eq.soil_force_n,
                    eq.weight_n
                );
                for side in &eq.sides {
                    for z in &side.shoe_sinkage_m {
                        assert!(z.is_finite(), "{name} on {soil_name}: {z}");
                        if model == ShoeModel::Level {
                            assert!(*z > 0.0, "{name} on {soil_name}: {z}");
                        }
                    }
                }
                for st in &eq.stations {
                    assert!(st.wheel_sinkage_m.is_finite() && st.wheel_sinkage_m > 0.0);
                    assert!(st.load_n.is_finite() && st.load_n > 0.0);
                }
                assert!(eq.hull_sinkage_m > 0.0 && eq.hull_sinkage_m.is_finite());
                assert!(eq.hull.roll_rad.abs() < 1e-9, "roll {}", eq.hull.roll_rad);
                assert!(eq.mean_sinkage_m > 0.0 && eq.max_pressure_pa > 0.0);
                row.push(eq);
            }
            table.push((name, soil_name, row));
        }
    }
    println!(
        "| vehicle | soil | mean sinkage pitching / level | max pad pressure pitching / level | max point pressure pitching | hull sinkage pitching / level | pitch pitching / level | max shoe pitch inner / end shoes | end pins' depth (front, rear) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, soil_name, row) in &table {
        let (p, l) = (&row[0], &row[1]);
        let left = &p.sides[0];
        let np = left.shoe_pitch_rad.len();
        let max_pitch = left.shoe_pitch_rad[1..np - 1]
            .iter()
            .map(|a| a.abs())
            .fold(0.0, f64::max);
        let end_pitch = left.shoe_pitch_rad[0]
            .abs()
            .max(left.shoe_pitch_rad[np - 1].abs());
        println!(
            "| {name} | {soil_name} | {:.1} / {:.1} mm ({:+.0} %) | {:.0} / {:.0} kPa | {:.0} kPa | {:.1} / {:.1} mm | {:+.2}° / {:+.2}° | {:.1}° / {:.1}° | {:+.1}, {:+.1} mm |",
            p.mean_sinkage_m * 1e3,
            l.mean_sinkage_m * 1e3,
            100.0 * (p.mean_sinkage_m / l.mean_sinkage_m - 1.0),
            p.max_pressure_pa * 1e-3,
            l.max_pressure_pa * 1e-3,
            p.max_peak_pressure_pa * 1e-3,
            p.hull_sinkage_m * 1e3,
            l.hull_sinkage_m * 1e3,
            p.hull.pitch_rad.to_degrees(),
            l.hull.pitch_rad.to_degrees(),
            max_pitch.to_degrees(),
            end_pitch.to_degrees(),
            left.pin_depth_m[0] * 1e3,
            left.pin_depth_m[left.pin_depth_m.len() - 1] * 1e3,
        );
    }
}

/// (5a) One rigid shoe (pad `L`, width `b`, weightless, no tension) on a linear soil `p = k·z`,
/// pressed by a small wheel (radius `R`) at `e` off its centre with a vertical load `W`. The closed
/// form of a rigid plate on a Winkler foundation, the depth `z₀ + θ·x` along the pad, the load at
/// the contact point `x_c = e − R·θ/√(1 + θ²)` (the circle's point whose tangent has the pad's
/// slope): in full contact (`x_c ≤ L/6`) `k·b·∫(z₀ + θx)dx = W`, `k·b·∫(z₀ + θx)x dx = W·x_c`, so
/// `z₀ = W/(k·b·L)`, `θ = 12·W·x_c/(k·b·L³)`; in part contact (`x_c > L/6`) a triangle of length
/// `c = 3·(L/2 − x_c)`, depth `d = 2W/(k·b·c)` at the deep end, `θ = d/c`, `z₀ = d − θ·L/2`.
/// The 16-point Gauss–Legendre rule is exact here (`n` = 1, graded at a surface crossing): held to
/// 1e-9.
#[test]
fn an_off_centre_load_tilts_a_shoe_as_a_plate_on_a_winkler_soil() {
    let (k, b, l, w, r) = (2.0e7, 0.3, 0.5, 10_000.0, 0.05);
    let s = winkler(k);
    let kb = k * b;
    for e in [0.0, 0.03, 0.05, -0.07, 0.12, 0.18] {
        let run = GroundRun {
            shoe_x_m: vec![0.0],
            shoe_weight_n: vec![0.0],
            pad_length_m: l,
            width_m: b,
            tension_n: 0.0,
        };
        let wheel = RunWheel {
            radius_m: r,
            wrap: Wrap::None,
        };
        let sol = solve_ground_run(&run, &s, &[wheel], |_, _| {
            Ok(WheelState { load_n: w, x_m: e })
        })
        .unwrap();
        // The closed form, by fixed point on the contact point.
        let (mut z0, mut theta) = (0.0, 0.0);
        for _ in 0..100 {
            let xc: f64 = e - r * theta / (1.0 + theta * theta).sqrt();
            if xc.abs() <= l / 6.0 {
                z0 = w / (kb * l);
                theta = 12.0 * w * xc / (kb * l.powi(3));
            } else {
                let c = 3.0 * (0.5 * l - xc.abs());
                let d = 2.0 * w / (kb * c);
                theta = xc.signum() * d / c;
                z0 = d - theta.abs() * 0.5 * l;
            }
        }
        let (z, t) = (sol.shoe_sinkage_m[0], sol.shoe_pitch_rad[0].tan());
        println!(
            "e {e:+.2} m: sinkage {:.6} mm (closed form {:.6} mm), slope {t:.6e} (closed form {theta:.6e}), soil force − W {:.1e} N",
            z * 1e3,
            z0 * 1e3,
            sol.soil_force_n(&run) - w
        );
        let dscale = z0.abs().max(theta.abs() * l);
        assert!((z - z0).abs() <= 1e-9 * dscale, "e {e}: {z} vs {z0}");
        assert!(
            (t - theta).abs() * l <= 1e-9 * dscale,
            "e {e}: {t} vs {theta}"
        );
        assert!(rel(sol.soil_force_n(&run), w) < 1e-9);
    }
}

/// (5b) With `n` ≠ 1 a load on the shoe's centre gives no pitch: the shoe sinks as Bekker's plate,
/// `(W/(A·k))^(1/n)`; and a uniformly loaded tensioned chain of pitching shoes stays level.
#[test]
fn a_centred_load_gives_no_pitch() {
    for name in SOILS {
        let s = soil(name);
        let (l, b, w) = (0.15, 0.38, 8_000.0);
        let run = GroundRun {
            shoe_x_m: vec![0.2],
            shoe_weight_n: vec![50.0],
            pad_length_m: l,
            width_m: b,
            tension_n: 0.0,
        };
        let wheel = RunWheel {
            radius_m: 0.3,
            wrap: Wrap::None,
        };
        let sol = solve_ground_run(&run, &s, &[wheel], |_, _| {
            Ok(WheelState {
                load_n: w,
                x_m: 0.2,
            })
        })
        .unwrap();
        let z0 = ((w + 50.0) / (l * b * (s.k_c / b + s.k_phi))).powf(1.0 / s.n);
        println!(
            "{name} (n {}): pitch {:.1e} rad, sinkage {:.6} mm, closed form {:.6} mm",
            s.n,
            sol.shoe_pitch_rad[0],
            sol.shoe_sinkage_m[0] * 1e3,
            z0 * 1e3
        );
        assert!(s.n != 1.0);
        assert!(sol.shoe_pitch_rad[0].abs() < 1e-12);
        assert!(rel(sol.shoe_sinkage_m[0], z0) < 1e-9);
        let chain = GroundRun {
            shoe_x_m: (0..12).map(|k| 0.15 * k as f64).collect(),
            shoe_weight_n: vec![2_000.0; 12],
            pad_length_m: 0.12,
            width_m: b,
            tension_n: 30_000.0,
        };
        let sol = solve_ground_run(&chain, &s, &[], |_, _| unreachable!()).unwrap();
        let z1 = (2_000.0 / (0.12 * b * (s.k_c / b + s.k_phi))).powf(1.0 / s.n);
        for (z, t) in sol.shoe_sinkage_m.iter().zip(&sol.shoe_pitch_rad) {
            assert!(
                t.abs() < 1e-12 && rel(*z, z1) < 1e-9,
                "{name}: {z} vs {z1}, {t}"
            );
        }
    }
}

/// (8a) A shoe on a soil that remembers, under a centred wheel: loaded from the undisturbed soil
/// it sinks as Bekker's plate, `z₁ = (W₁/(A·k))^(1/n)`; with that depth remembered and a lighter
/// load `W₂` it stands on the unloading–reloading line, `z₁ − (W₁ − W₂)/(A·K_e)`; loaded past its
/// memory, `W₃ > W₁`, it is on Bekker's branch again, `(W₃/(A·k))^(1/n)`. The pad is level, so
/// the midpoint rule over its points is exact.
#[test]
fn a_remembering_shoe_unloads_on_k_e_and_reloads_past_its_memory_on_bekker() {
    for name in SOILS {
        let s = soil(name);
        let (l, b, w1) = (0.15, 0.38, 8_000.0);
        let (area, k, k_e) = (l * b, s.k_c / b + s.k_phi, s.unloading_stiffness_pa_per_m);
        let run = GroundRun {
            shoe_x_m: vec![0.2],
            shoe_weight_n: vec![0.0],
            pad_length_m: l,
            width_m: b,
            tension_n: 0.0,
        };
        let wheel = RunWheel {
            radius_m: 0.3,
            wrap: Wrap::None,
        };
        let solve = |w: f64, memory: f64| {
            solve_ground_run_remembering(
                &run,
                &s,
                &[wheel],
                &[vec![memory; MEMORY_POINTS]],
                |_, _| {
                    Ok(WheelState {
                        load_n: w,
                        x_m: 0.2,
                    })
                },
            )
            .unwrap()
            .shoe_sinkage_m[0]
        };
        let z1 = (w1 / (area * k)).powf(1.0 / s.n);
        let fresh = solve(w1, 0.0);
        let (w2, w3) = (0.4 * w1, 1.5 * w1);
        let z2 = z1 - (w1 - w2) / (area * k_e);
        let z3 = (w3 / (area * k)).powf(1.0 / s.n);
        let (unloaded, reloaded) = (solve(w2, z1), solve(w3, z1));
        println!(
            "{name}: fresh {:.6} mm (closed form {:.6}), unloaded {:.6} mm ({:.6}), past the memory {:.6} mm ({:.6})",
            fresh * 1e3,
            z1 * 1e3,
            unloaded * 1e3,
            z2 * 1e3,
            reloaded * 1e3,
            z3 * 1e3
        );
        assert!(rel(fresh, z1) < 1e-9, "{name}: {fresh} vs {z1}");
        assert!(rel(unloaded, z2) < 1e-9, "{name}: {unloaded} vs {z2}");
        assert!(rel(reloaded, z3) < 1e-9, "{name}: {reloaded} vs {z3}");
    }
}

/// (8b) Off its centre, on the unloading–reloading line the remembering soil is a Winkler one of
/// modulus `K_e` from the rebound depth `z_r = z_m − p_m/K_e`: a shoe remembering a uniform depth
/// `z_m`, under a load `W` at `e` that keeps the whole pad between `z_r` and `z_m`, stands at
/// `z_r + W/(K_e·b·l)` at its centre and slopes `12·W·x_c/(K_e·b·l³)` (the rigid plate on a
/// Winkler soil in full contact; `x_c` the contact point). The midpoint rule over the
/// `MEMORY_POINTS` points integrates the moment's `ξ²` short by `1/N²`: the slope within 2e-3.
#[test]
fn off_its_centre_a_remembering_shoe_tilts_as_a_plate_on_k_e() {
    let s = soil("sandy_loam_lll_15");
    let (l, b, r, w) = (0.16, 0.58, 0.05, 4_000.0);
    let k_e = s.unloading_stiffness_pa_per_m;
    let z_m = 0.05;
    let z_r = z_m - s.bekker_pressure_pa(b, z_m) / k_e;
    let run = GroundRun {
        shoe_x_m: vec![0.0],
        shoe_weight_n: vec![0.0],
        pad_length_m: l,
        width_m: b,
        tension_n: 0.0,
    };
    let wheel = RunWheel {
        radius_m: r,
        wrap: Wrap::None,
    };
    for e in [0.0, 0.01, -0.02] {
        let sol = solve_ground_run_remembering(
            &run,
            &s,
            &[wheel],
            &[vec![z_m; MEMORY_POINTS]],
            |_, _| Ok(WheelState { load_n: w, x_m: e }),
        )
        .unwrap();
        let kb = k_e * b;
        let (mut z0, mut theta) = (0.0, 0.0);
        for _ in 0..100 {
            let xc: f64 = e - r * theta / (1.0 + theta * theta).sqrt();
            z0 = z_r + w / (kb * l);
            theta = 12.0 * w * xc / (kb * l.powi(3));
        }
        let (z, t) = (sol.shoe_sinkage_m[0], sol.shoe_pitch_rad[0].tan());
        println!(
            "e {e:+.2} m: sinkage {:.6} mm (closed form {:.6} mm), slope {t:.6e} (closed form {theta:.6e})",
            z * 1e3,
            z0 * 1e3
        );
        // The whole pad stays on the line: above the rebound depth, below the memory.
        let ends = [z - 0.5 * l * t.abs(), z + 0.5 * l * t.abs()];
        assert!(ends[0] > z_r && ends[1] < z_m, "e {e}: {ends:?}");
        assert!((z - z0).abs() < 1e-9 * (z0 - z_r), "e {e}: {z} vs {z0}");
        assert!(
            (t - theta).abs() <= 2e-3 * theta.abs() + 1e-12,
            "e {e}: {t} vs {theta}"
        );
    }
}

/// (3c) The chain's phase: in quarter-pitch steps of `shoe_offset_m`, on sandy loam, the range of
/// the mean sinkage, the largest pad pressure and the hull's pitch, pitching shoes (printed; the
/// soil carries the weight within 1e-6 at every phase).
#[test]
fn the_chain_s_phase_moves_the_peak_pressures() {
    for name in [
        "m113-double-pin",
        "paper-7wheel-torsion",
        "heavy-6wheel-hybrid",
    ] {
        let sc = scene(name);
        let pitch = sc.track.as_ref().unwrap().pitch_m;
        let mut rows = Vec::new();
        for q in 0..4 {
            let eq = solve_on_soil_shoes(
                &sc,
                &soil("sandy_loam_lll_15"),
                &SoilTrackOptions {
                    tension_n: None,
                    shoe_offset_m: 0.25 * q as f64 * pitch,
                    take_up: false,
                },
                ShoeModel::Pitching,
            )
            .unwrap();
            assert!(rel(eq.soil_force_n, eq.weight_n) < 1e-6);
            rows.push((
                eq.mean_sinkage_m * 1e3,
                eq.max_pressure_pa * 1e-3,
                eq.hull.pitch_rad.to_degrees(),
                eq.hull_sinkage_m * 1e3,
            ));
        }
        let range = |f: fn(&(f64, f64, f64, f64)) -> f64| {
            let v: Vec<f64> = rows.iter().map(f).collect();
            (
                v.iter().cloned().fold(f64::INFINITY, f64::min),
                v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            )
        };
        let (a, b, c, d) = (
            range(|r| r.0),
            range(|r| r.1),
            range(|r| r.2),
            range(|r| r.3),
        );
        println!(
            "{name} on sandy loam, pitching, 4 phases: mean sinkage {:.1}–{:.1} mm, max pad pressure {:.0}–{:.0} kPa, pitch {:+.2}…{:+.2}°, hull sinkage {:.1}–{:.1} mm",
            a.0, a.1, b.0, b.1, c.0, c.1, d.0, d.1
        );
    }
}

/// The ground run's take-up: the paper vehicle on sandy loam, tension from the tensioner. The
/// chain removed from the loop is what the converged run takes up by its pins' depths,
/// `Σ (√(ℓ² + Δy²) − ℓ)` per side, within the iteration's 0.1 mm; the ground run's tension is
/// the statics with the track on rigid ground with that much less chain (every connector shorter
/// by its share), and above the rigid ground's with the full chain.
#[test]
fn the_sunk_ground_run_takes_up_chain_from_the_tensioner() {
    let sc = scene("paper-7wheel-torsion");
    let track = sc.track.clone().unwrap();
    let eq = solve_on_soil(&sc, &soil("sandy_loam_lll_15"), None).unwrap();
    let p = track.pitch_m;
    let take_up: Vec<f64> = eq
        .sides
        .iter()
        .map(|s| {
            s.pin_depth_m
                .windows(2)
                .map(|w| (p * p + (w[1] - w[0]).powi(2)).sqrt() - p)
                .sum()
        })
        .collect();
    let mean = take_up.iter().sum::<f64>() / take_up.len() as f64;
    println!(
        "take-up {:.1} mm (sides {:.1}, {:.1} mm), ground-run tension {:.0} N",
        1e3 * eq.chain_take_up_m,
        1e3 * take_up[0],
        1e3 * take_up[1],
        eq.ground_run_tension_n[0]
    );
    assert!(
        (mean - eq.chain_take_up_m).abs() <= 1e-4,
        "{mean} vs {}",
        eq.chain_take_up_m
    );
    let mut shorter = track.clone();
    shorter.connector_pin_spacing_m -= eq.chain_take_up_m / track.shoes_per_side as f64;
    let rigid = tracksim_statics::solve_with_track(&sc.vehicle, &shorter).unwrap();
    let nominal = tracksim_statics::solve_with_track(&sc.vehicle, &track).unwrap();
    let h = |r: &tracksim_statics::TrackEquilibrium| {
        0.5 * (r.sides[0].ground_run_tension_n[0] + r.sides[0].ground_run_tension_n[1])
    };
    assert!(rel(eq.ground_run_tension_n[0], h(&rigid)) < 1e-9);
    assert!(
        h(&rigid) > h(&nominal) + 1000.0,
        "{} vs {}",
        h(&rigid),
        h(&nominal)
    );
}

/// The paper vehicle on clay at the two of 64 chain phases where the pitching solve once stalled
/// (a Newton residual of 0.28 N; multiplier rounds changing by 0.5 N of a 4e5 N load at the
/// largest penalty): it solves, and the soil carries the weight within 1e-6. The settle report's
/// reference failed at the first of them (the paper vehicle on clay started at the surface).
#[test]
fn the_pitching_chain_solves_where_its_rounds_once_stalled() {
    let sc = scene("paper-7wheel-torsion");
    let pitch = sc.track.as_ref().unwrap().pitch_m;
    for k in [11, 59] {
        let offset = (k as f64 / 64.0 - 0.5) * pitch;
        let eq = solve_on_soil_shoes(
            &sc,
            &soil("clayey_soil_thai_38"),
            &SoilTrackOptions {
                tension_n: None,
                shoe_offset_m: offset,
                take_up: false,
            },
            ShoeModel::Pitching,
        )
        .unwrap_or_else(|e| panic!("offset {offset:+.4} m: {e}"));
        assert!(
            rel(eq.soil_force_n, eq.weight_n) < 1e-6,
            "offset {offset:+.4} m"
        );
    }
}

/// (3b) A very stiff soil, level shoes ([`ShoeModel::Level`]; pitching shoes, pinned links whose
/// pads are shorter than the pitch, lever on their pads' ends there, with no bushing to hold them):
/// the wheel loads approach the statics with the track's at the same tension. Soil `p = k·z` with `k` = 1e11 Pa/m sinks the M113's shoes by a few µm, which moves
/// the loads by (wheel rate ~3e5 N/m) × µm: 1e-3 of the mean load. One effect stays at any
/// stiffness: a wheel over the gap between two pads rests on their ends, `δ` beyond them, and sits
/// `R − √(R² − δ²)` lower than on a pad (up to 0.74 mm on the M113: 21 mm of gap each side), so it
/// loses `rate·rise` and the other wheels of the side share it. Held per wheel to 1e-3 of the mean
/// plus 1.2 × (its own `rate·rise` + the side's total over the other wheels).
#[test]
fn on_a_very_stiff_soil_the_loads_are_the_statics_with_the_track() {
    let sc = scene("m113-double-pin");
    let t = sc.track.as_ref().unwrap();
    for tension in [Some(2_000.0), Some(10_000.0), None] {
        let rigid = match tension {
            Some(tension) => {
                let s = StrandTensions {
                    top_n: tension,
                    bottom_n: tension,
                };
                solve_with_track_tensions(
                    &sc.vehicle,
                    t,
                    PerSideStrandTensions { left: s, right: s },
                )
                .unwrap()
            }
            None => solve_with_track(&sc.vehicle, t).unwrap(),
        };
        let eq = solve_on_soil_shoes(
            &sc,
            &winkler(1e11),
            &SoilTrackOptions {
                tension_n: tension,
                shoe_offset_m: 0.0,
                take_up: false,
            },
            ShoeModel::Level,
        )
        .unwrap();
        let mean = rigid.equilibrium.total_load_n() / rigid.stations.len() as f64;
        // Per wheel: its rise over a gap, times its rate.
        let lost: Vec<f64> = eq
            .stations
            .iter()
            .zip(&rigid.equilibrium.stations)
            .map(|(st, r)| {
                let side = eq.sides.iter().find(|s| s.side == st.side).unwrap();
                let delta = side
                    .shoe_x_m
                    .iter()
                    .map(|x| ((x - st.wheel_x_m).abs() - 0.5 * t.pad_length_m).max(0.0))
                    .fold(f64::INFINITY, f64::min);
                let rad = sc.vehicle.stations[0].wheel.radius_m;
                r.wheel_rate_n_per_m * (rad - (rad * rad - delta * delta).sqrt())
            })
            .collect();
        let per_side = eq.stations.len() / 2;
        let mut worst: f64 = 0.0;
        for (i, (a, b)) in eq.stations.iter().zip(&rigid.stations).enumerate() {
            let side_lost: f64 = (0..eq.stations.len())
                .filter(|&j| eq.stations[j].side == a.side && j != i)
                .map(|j| lost[j])
                .sum();
            let allowed = 1e-3 * mean + 1.2 * (lost[i] + side_lost / (per_side - 1) as f64);
            let off = (a.load_n - b.load_with_track_n).abs();
            worst = worst.max(off / mean);
            assert!(
                off <= allowed,
                "tension {tension:?}, {:?}{}: {} vs {} (allowed {allowed})",
                a.side,
                a.index,
                a.load_n,
                b.load_with_track_n
            );
        }
        println!(
            "tension {tension:?} N: stiff-soil loads vs the statics with the track: worst {worst:.2e} of the mean load, wheels' loss over pad gaps {:?} N; hull sinkage {:.2} µm",
            lost.iter()
                .take(per_side)
                .map(|l| l.round())
                .collect::<Vec<_>>(),
            eq.hull_sinkage_m * 1e6
        );
        assert!(rel(eq.soil_force_n, eq.weight_n) < 1e-6);
    }
}

/// (8c) The creep's first position is the vehicle at rest on the undisturbed soil: the remembering
/// shoes' midpoint rule over 32 fixed points against the graded 16-point Gauss rule of the rest
/// reference (at the rigid ground's loop, as the creep holds it): the two rules differ by some
/// `1/N²` of the pads' moments, so the mean sinkage within 1e-3 and the hull within 0.02 mm. One
/// step on, the soil carries the weight and the hull has not risen. Bad creep inputs are errors.
#[test]
fn the_creep_starts_from_the_rest_on_undisturbed_soil() {
    let sc = scene("m113-double-pin");
    let s = soil("sandy_loam_lll_15");
    let rest = solve_on_soil_with_defaults(&sc, &s);
    let pitch = sc.track.as_ref().unwrap().pitch_m;
    let options = CreepOptions {
        distance_m: pitch / 8.0,
        step_m: pitch / 8.0,
        strand_tensions: None,
        shoe_offset_m: 0.0,
    };
    let creep = creep_on_soil(&sc, &s, &options, |_| {}).unwrap();
    assert_eq!(creep.steps.len(), 2);
    let first = &creep.steps[0].equilibrium;
    println!(
        "M113 on sandy loam: mean sinkage {:.3} mm (rest {:.3} mm), hull {:.3} mm ({:.3} mm), then {:.3} mm and hull {:.3} mm one step on",
        first.mean_sinkage_m * 1e3,
        rest.mean_sinkage_m * 1e3,
        first.hull_sinkage_m * 1e3,
        rest.hull_sinkage_m * 1e3,
        creep.steps[1].equilibrium.mean_sinkage_m * 1e3,
        creep.steps[1].equilibrium.hull_sinkage_m * 1e3
    );
    assert!(rel(first.mean_sinkage_m, rest.mean_sinkage_m) < 1e-3);
    assert!((first.hull_sinkage_m - rest.hull_sinkage_m).abs() < 0.02e-3);
    assert!(rel(first.soil_force_n, first.weight_n) < 1e-6);
    let next = &creep.steps[1].equilibrium;
    assert!(next.hull_sinkage_m >= first.hull_sinkage_m - 1e-6);
    assert!(rel(next.soil_force_n, next.weight_n) < 1e-6);
    for bad in [
        CreepOptions {
            step_m: 0.0,
            ..options
        },
        CreepOptions {
            distance_m: f64::NAN,
            ..options
        },
        CreepOptions {
            shoe_offset_m: f64::INFINITY,
            ..options
        },
    ] {
        assert!(matches!(
            creep_on_soil(&sc, &s, &bad, |_| {}),
            Err(StaticsError::NoEquilibrium(_))
        ));
    }
}

fn solve_on_soil_with_defaults(sc: &Scene, s: &Soil) -> SoilTrackEquilibrium {
    tracksim_statics::bekker_track::solve_on_soil_with(sc, s, &SoilTrackOptions::default()).unwrap()
}

/// (4) NaN and degenerate inputs are errors, never NaN results.
#[test]
fn non_finite_and_degenerate_inputs_are_errors() {
    let sc = scene("m113-double-pin");
    let good = soil("sandy_loam_lll_15");
    let is_err = |r: Result<SoilTrackEquilibrium, StaticsError>| match r {
        Err(e) => {
            println!("{e}");
            true
        }
        Ok(_) => false,
    };
    let mut bad = good.clone();
    bad.n = f64::NAN;
    assert!(is_err(solve_on_soil(&sc, &bad, None)));
    let mut bad = good.clone();
    bad.k_phi = f64::INFINITY;
    assert!(is_err(solve_on_soil(&sc, &bad, None)));
    let mut bad = good.clone();
    bad.k_c = 0.0;
    bad.k_phi = 0.0;
    assert!(is_err(solve_on_soil(&sc, &bad, None)));
    for t in [f64::NAN, -1.0, 0.0, f64::INFINITY] {
        assert!(is_err(solve_on_soil(&sc, &good, Some(t))));
    }
    let mut no_track = sc.clone();
    no_track.track = None;
    assert!(is_err(solve_on_soil(&no_track, &good, None)));
    let mut nan_mass = sc.clone();
    nan_mass.vehicle.hull.mass_kg = f64::NAN;
    assert!(is_err(solve_on_soil(&nan_mass, &good, None)));

    let run = GroundRun {
        shoe_x_m: vec![0.0, 0.15],
        shoe_weight_n: vec![100.0, 100.0],
        pad_length_m: 0.1,
        width_m: 0.3,
        tension_n: 1000.0,
    };
    let none = |_: usize, _: f64| -> Result<WheelState, StaticsError> { unreachable!() };
    assert!(solve_ground_run(&run, &good, &[], none).is_ok());
    let broken = [
        GroundRun {
            shoe_x_m: vec![],
            shoe_weight_n: vec![],
            ..run.clone()
        },
        GroundRun {
            shoe_weight_n: vec![100.0, f64::NAN],
            ..run.clone()
        },
        GroundRun {
            shoe_x_m: vec![0.0, 0.0],
            ..run.clone()
        },
        GroundRun {
            tension_n: f64::NAN,
            ..run.clone()
        },
        GroundRun {
            width_m: 0.0,
            ..run.clone()
        },
        GroundRun {
            shoe_weight_n: vec![100.0],
            ..run.clone()
        },
    ];
    for r in &broken {
        assert!(solve_ground_run(r, &good, &[], none).is_err(), "{r:?}");
    }
    let wheel = RunWheel {
        radius_m: 0.3,
        wrap: Wrap::None,
    };
    let nan_load = |_: usize, _: f64| {
        Ok(WheelState {
            load_n: f64::NAN,
            x_m: 0.0,
        })
    };
    assert!(solve_ground_run(&run, &good, &[wheel], nan_load).is_err());
    let bad_wheel = RunWheel {
        radius_m: f64::NAN,
        ..wheel
    };
    let load = |_: usize, _: f64| {
        Ok(WheelState {
            load_n: 1000.0,
            x_m: 0.0,
        })
    };
    assert!(solve_ground_run(&run, &good, &[bad_wheel], load).is_err());
}
