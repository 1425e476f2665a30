//! The table and figure of docs/convergence.md (issue 20, item 4: "the answer does not depend on
//! the numerics"): settle and verify the paper vehicle, the hybrid and the M113 with their tracks
//! at the defaults, with the PGS iterations doubled and quadrupled, and with the step halved (the
//! substep halved too, and the substep kept), and compare every verified wheel load with the
//! defaults' run. A sixth run, the defaults from a drop instead of the analytic pose, is not a
//! refinement: it shows how far the start alone moves the answer.
//!
//! `cargo run --release -p tracksim-sim --example convergence [OUT_DIR] [FONT.ttf]` (defaults
//! `docs/img`, DejaVu Sans; run it from the workspace root). It writes `OUT_DIR/convergence.png`
//! and `OUT_DIR/convergence.csv` and prints the Markdown tables. 3 vehicles × 6 runs, one thread
//! each, one after the other: 4–32 CPU s a run, some 4 CPU minutes in all (4 wall minutes on a
//! quiet 2-core machine, 16 on a loaded one).
//!
//! Each run is the shipped scene with a `[track.solver]` section inserted before `[track.sprocket]`
//! (none for the defaults: a 1/240 s step in 16 substeps, 8 PGS iterations), `SimOptions::default()`
//! with one thread, the scene's own start (the analytic pose). The loads compared are the verified
//! ones (`SettleReport::stations`, read after the 1 s hold at the physical settings).
//!
//! From the environment: `START=drop` (or `statics`) starts every refinement there instead of at
//! the scene's start (and leaves out the reference from a drop); `ONLY=M113,paper` runs only
//! those vehicles (`paper`, `hybrid`, `M113`). docs/convergence.md's figure and tables take
//! neither; its refinements from a drop are `START=drop ONLY=M113,paper` (into another folder).

mod common;

use std::time::Instant;

use plotters::prelude::*;
use tracksim_scene::InitialPose;
use tracksim_sim::{SettleReport, SimOptions, Simulation, VERIFY_LOAD_TOL_REL};

type Res<T = ()> = Result<T, Box<dyn std::error::Error>>;

/// The vehicles: scene file and short name.
const VEHICLES: [(&str, &str); 3] = [
    ("paper-7wheel-torsion.toml", "paper"),
    ("heavy-6wheel-hybrid.toml", "hybrid"),
    ("m113-double-pin.toml", "M113"),
];

/// A run: its name, the `[track.solver]` keys it sets (none: the defaults) and its start (`None`:
/// the scene's, the analytic pose).
struct Variant {
    key: &'static str,
    label: String,
    keys: String,
    start: Option<InitialPose>,
    /// A refinement of the numerics (plotted), or a reference run (tables only).
    refinement: bool,
}

fn variants() -> Vec<Variant> {
    let dt2 = 1.0 / 480.0;
    // The defaults' PGS iterations (the scenes' [solver] gives fewer), doubled and quadrupled.
    let pgs = tracksim_sim::TRACK_MIN_PGS_ITERATIONS;
    let (x2, x4) = (2 * pgs, 4 * pgs);
    vec![
        Variant {
            key: "defaults",
            label: "defaults".into(),
            keys: String::new(),
            start: None,
            refinement: true,
        },
        Variant {
            key: "pgs_x2",
            label: format!("PGS ×2 ({x2})"),
            keys: format!("internal_pgs_iterations = {x2}\n"),
            start: None,
            refinement: true,
        },
        Variant {
            key: "pgs_x4",
            label: format!("PGS ×4 ({x4})"),
            keys: format!("internal_pgs_iterations = {x4}\n"),
            start: None,
            refinement: true,
        },
        Variant {
            key: "dt2_sub16",
            label: "dt/2, substep/2 (1/480 s × 16)".into(),
            keys: format!("dt_s = {dt2}\nsubsteps = 16\n"),
            start: None,
            refinement: true,
        },
        Variant {
            key: "dt2_sub8",
            label: "dt/2, same substep (1/480 s × 8)".into(),
            keys: format!("dt_s = {dt2}\nsubsteps = 8\n"),
            start: None,
            refinement: true,
        },
        Variant {
            key: "defaults_drop",
            label: "defaults, from a drop (not a refinement)".into(),
            keys: String::new(),
            start: Some(InitialPose::Drop),
            refinement: false,
        },
    ]
}

/// The runs, with `START` (`drop` or `statics`) from the environment as every refinement's start
/// (and then no reference from a drop).
fn variants_from_env() -> Res<Vec<Variant>> {
    let mut v = variants();
    let start = match std::env::var("START").ok().as_deref() {
        None | Some("") => return Ok(v),
        Some("drop") => InitialPose::Drop,
        Some("statics") => InitialPose::Statics,
        Some(other) => return Err(format!("START={other}: drop or statics").into()),
    };
    v.retain(|v| v.refinement);
    for v in &mut v {
        v.start = Some(start);
    }
    Ok(v)
}

/// The scene's text with `keys` as its `[track.solver]`.
fn with_track_solver(text: &str, keys: &str) -> Res<String> {
    if keys.is_empty() {
        return Ok(text.to_string());
    }
    if text.contains("\n[track.solver]") {
        return Err("the scene has a [track.solver] already".into());
    }
    let anchor = "\n[track.sprocket]";
    if !text.contains(anchor) {
        return Err("no [track.sprocket] to insert [track.solver] before".into());
    }
    Ok(text.replacen(anchor, &format!("\n[track.solver]\n{keys}{anchor}"), 1))
}

/// CPU time of this process (every thread), s, from `/proc/self/stat` (utime + stime, in clock
/// ticks of 1/100 s).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name, which is in parentheses and may hold spaces.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name and state.
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// One run's results.
struct Run {
    report: SettleReport,
    dt_s: f64,
    substeps: usize,
    pgs: usize,
    cpu_s: f64,
    wall_s: f64,
}

fn run(file: &str, keys: &str, start: Option<InitialPose>) -> Res<Run> {
    let path = format!("{}/../../scenes/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = with_track_solver(&std::fs::read_to_string(path)?, keys)?;
    let scene = tracksim_scene::load_str(file, &text, None)?;
    let opts = SimOptions {
        threads: Some(1),
        initial_pose: start,
        ..SimOptions::default()
    };
    let (cpu0, wall) = (cpu_s(), Instant::now());
    let mut sim = Simulation::new(&scene, &opts)?;
    let report = sim.settle(|_, _| {})?;
    let (cpu_s, wall_s) = (cpu_s() - cpu0, wall.elapsed().as_secs_f64());
    // After the settle the world runs at the drive's (physical) settings.
    let p = &sim.world().integration_parameters;
    Ok(Run {
        dt_s: p.dt,
        substeps: p.num_solver_iterations,
        pgs: p.num_internal_pgs_iterations,
        report,
        cpu_s,
        wall_s,
    })
}

/// `(Q − Q_ref) / Q_ref` per wheel.
fn rel_diff(r: &SettleReport, reference: &SettleReport) -> Vec<f64> {
    r.stations
        .iter()
        .zip(&reference.stations)
        .map(|(a, b)| (a.load_n - b.load_n) / b.load_n)
        .collect()
}

/// Largest `|ΔQ|/Q` and its wheel.
fn max_abs(d: &[f64], r: &SettleReport) -> (f64, String) {
    d.iter()
        .zip(&r.stations)
        .map(|(v, s)| (v.abs(), s.label.clone()))
        .fold((0.0, String::new()), |a, b| if b.0 > a.0 { b } else { a })
}

fn main() -> Res {
    let out = common::figure_output()?;
    let variants = variants_from_env()?;
    let only = std::env::var("ONLY").unwrap_or_default();
    let mut results: Vec<(&str, Vec<Run>)> = Vec::new();
    for (file, name) in VEHICLES {
        if !only.is_empty() && !only.split(',').any(|o| o.trim() == name) {
            continue;
        }
        let mut runs = Vec::new();
        for v in &variants {
            eprintln!("{name}: {} …", v.label);
            let r = run(file, &v.keys, v.start)?;
            eprintln!(
                "  settled {} in {} steps, CPU {:.1} s, wall {:.1} s",
                r.report.settled, r.report.steps, r.cpu_s, r.wall_s
            );
            runs.push(r);
        }
        results.push((name, runs));
    }

    // The summary: one line a run.
    println!(
        "| vehicle | run | dt s × substeps, PGS | settled | settle steps | verification: load moved, tensions moved, hull mm, pins mm | tensioner L: kN, travel mm | ΣQ kN | max \\|ΔQ\\|/Q vs defaults (wheel) | CPU s | wall s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let mut csv = String::from(
        "vehicle,run,dt_s,substeps,pgs,settled,settle_steps,tensioner_left_n,tensioner_travel_left_m,verify_load_moved_rel,verify_tension_moved_rel,verify_hull_drift_m,verify_max_pin_gap_m,cpu_s,wall_s,station,load_n,rel_diff_vs_defaults\n",
    );
    for (name, runs) in &results {
        let reference = &runs[0].report;
        for (v, r) in variants.iter().zip(runs) {
            let rep = &r.report;
            let ver = rep.verification.as_ref();
            let d = rel_diff(rep, reference);
            let (m, wheel) = max_abs(&d, rep);
            let vtext = ver.map_or("none (criteria not met)".to_string(), |v| {
                format!(
                    "{:.3} % ({}), {:.3} %, {:.3}, {:.3}{}",
                    100.0 * v.load_change_rel,
                    v.load_change_station,
                    100.0 * v.tension_change_rel.unwrap_or(f64::NAN),
                    1e3 * v.hull_drift_m,
                    1e3 * v.max_pin_gap_m.unwrap_or(f64::NAN),
                    if v.passed { "" } else { ", **failed**" }
                )
            });
            let (tension, travel) = rep.track.as_ref().map_or((f64::NAN, f64::NAN), |t| {
                (t.tensioner_force_n.left, t.tensioner_travel_m.left)
            });
            let sum_q: f64 = rep.stations.iter().map(|s| s.load_n).sum();
            let cmp = if v.key == "defaults" {
                "—".to_string()
            } else {
                format!("{:.3} % ({wheel})", 100.0 * m)
            };
            println!(
                "| {name} | {} | 1/{:.0} × {}, {} | {} | {} | {vtext} | {:.2}, {:.2} | {:.2} | {cmp} | {:.1} | {:.1} |",
                v.label,
                1.0 / r.dt_s,
                r.substeps,
                r.pgs,
                if rep.settled { "yes" } else { "**no**" },
                rep.steps,
                tension / 1e3,
                1e3 * travel,
                sum_q / 1e3,
                r.cpu_s,
                r.wall_s
            );
            for (s, dq) in rep.stations.iter().zip(&d) {
                csv.push_str(&format!(
                    "{name},{},{},{},{},{},{},{:.3},{:.6e},{},{},{},{},{:.2},{:.2},{},{:.3},{:.6e}\n",
                    v.key,
                    r.dt_s,
                    r.substeps,
                    r.pgs,
                    rep.settled,
                    rep.steps,
                    tension,
                    travel,
                    ver.map_or(f64::NAN, |v| v.load_change_rel),
                    ver.and_then(|v| v.tension_change_rel).unwrap_or(f64::NAN),
                    ver.map_or(f64::NAN, |v| v.hull_drift_m),
                    ver.and_then(|v| v.max_pin_gap_m).unwrap_or(f64::NAN),
                    r.cpu_s,
                    r.wall_s,
                    s.label,
                    s.load_n,
                    dq
                ));
            }
        }
    }
    std::fs::write(format!("{out}/convergence.csv"), csv)?;

    // Per vehicle: every verified load, and each refinement's difference.
    for (name, runs) in &results {
        println!("\n{name}: verified wheel loads, N, and (Q − Q_defaults)/Q_defaults");
        print!("\n| wheel | defaults N |");
        for v in &variants[1..] {
            print!(" {} |", v.label);
        }
        println!();
        println!("|---|---|{}", "---|".repeat(variants.len() - 1));
        let reference = &runs[0].report;
        let diffs: Vec<Vec<f64>> = runs
            .iter()
            .map(|r| rel_diff(&r.report, reference))
            .collect();
        for (i, s) in reference.stations.iter().enumerate() {
            print!("| {} | {:.0} |", s.label, s.load_n);
            for (r, d) in runs.iter().zip(&diffs).skip(1) {
                print!(
                    " {:.0} ({:+.3} %) |",
                    r.report.stations[i].load_n,
                    100.0 * d[i]
                );
            }
            println!();
        }
    }

    plot(&format!("{out}/convergence.png"), &variants, &results)?;
    Ok(())
}

/// Per vehicle, `(Q − Q_defaults)/Q_defaults` per wheel for each refinement, with the ±0.5 % band.
fn plot(file: &str, variants: &[Variant], results: &[(&str, Vec<Run>)]) -> Res {
    let root = BitMapBackend::new(file, (1400, 1050)).into_drawing_area();
    root.fill(&WHITE)?;
    let (plots, key) = root.split_horizontally(1080);
    let panels = plots.split_evenly((results.len(), 1));
    let colours = [
        BLUE,
        RED,
        RGBColor(0, 150, 0),
        MAGENTA,
        RGBColor(120, 120, 120),
    ];
    let lim = 100.0 * VERIFY_LOAD_TOL_REL;
    for (panel, (name, runs)) in panels.iter().zip(results) {
        let reference = &runs[0].report;
        let n = reference.stations.len();
        let diffs: Vec<Vec<f64>> = runs
            .iter()
            .map(|r| {
                rel_diff(&r.report, reference)
                    .iter()
                    .map(|v| 100.0 * v)
                    .collect()
            })
            .collect();
        let top = diffs
            .iter()
            .zip(variants)
            .filter(|(_, v)| v.refinement)
            .flat_map(|(d, _)| d)
            .fold(lim, |a, b| a.max(b.abs()))
            * 1.15;
        let labels: Vec<String> = reference.stations.iter().map(|s| s.label.clone()).collect();
        let settled: Vec<String> = runs
            .iter()
            .zip(variants)
            .filter(|(r, _)| !r.report.settled)
            .map(|(_, v)| v.label.to_string())
            .collect();
        let from = match variants[0].start {
            Some(InitialPose::Drop) => ", every run from a drop",
            _ => "",
        };
        let caption = if settled.is_empty() {
            format!(
                "{name}: verified wheel load against the defaults'{from} (every run settled and verified)"
            )
        } else {
            format!(
                "{name}: verified wheel load against the defaults'{from} (not settled: {})",
                settled.join(", ")
            )
        };
        let mut c = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..n as f64 - 0.5, -top..top)?;
        c.configure_mesh()
            .x_labels(n)
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    labels[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .x_desc("wheel")
            .y_desc("(Q − Q_defaults) / Q_defaults, %")
            .draw()?;
        c.draw_series(std::iter::once(Rectangle::new(
            [(-0.5, -lim), (n as f64 - 0.5, lim)],
            BLACK.mix(0.06).filled(),
        )))?;
        for y in [-lim, lim] {
            c.draw_series(LineSeries::new(
                [(-0.5, y), (n as f64 - 0.5, y)],
                BLACK.stroke_width(1),
            ))?;
        }
        for (k, (v, d)) in variants.iter().zip(&diffs).enumerate().skip(1) {
            if !v.refinement {
                continue;
            }
            let col = colours[(k - 1) % colours.len()];
            let dx = (k as f64 - 3.0) * 0.07;
            c.draw_series(LineSeries::new(
                d.iter().enumerate().map(|(i, y)| (i as f64 + dx, *y)),
                col.stroke_width(1),
            ))?;
            c.draw_series(
                d.iter()
                    .enumerate()
                    .map(|(i, y)| Circle::new((i as f64 + dx, *y), 4, col.filled())),
            )?;
        }
    }
    // The key, once, beside the panels.
    let font = ("sans-serif", 15).into_font();
    let row = |i: usize| 60 + 28 * i as i32;
    key.draw(&Rectangle::new(
        [(5, row(0) - 8), (35, row(0) + 8)],
        BLACK.mix(0.1).filled(),
    ))?;
    key.draw(&Text::new(
        "±0.5 % (issue 20)",
        (45, row(0) - 8),
        font.clone(),
    ))?;
    for (k, v) in variants.iter().enumerate().skip(1) {
        if !v.refinement {
            continue;
        }
        let col = colours[(k - 1) % colours.len()];
        let y = row(k);
        key.draw(&PathElement::new([(5, y), (35, y)], col.stroke_width(2)))?;
        key.draw(&Circle::new((20, y), 4, col.filled()))?;
        key.draw(&Text::new(v.label.clone(), (45, y - 8), font.clone()))?;
    }
    root.present()?;
    Ok(())
}
