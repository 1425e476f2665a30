//! Scaling study of docs/scaling.md: time per step and time to settle of the paper vehicle against
//! the shoes per side (the same vehicle, the track re-pitched so that the loop closes) and against
//! the stations per side (the hull extended by one station spacing per station, the loop with it).
//!
//! `cargo run --release -p tracksim-sim --example scaling [OUT_DIR] [FONT.ttf]` (defaults
//! `docs/img`, DejaVu Sans). Environment: `REPS` blocks of `STEPS` timed steps per variant (5, 200)
//! after `WARMUP` steps (50); `SETTLE_REPS` settles per variant (3); `CSV` where the numbers go
//! (`/tmp/scaling.csv`); `PLOT_ONLY=1` redraws the figure from `CSV` without measuring.
//!
//! Variants are built from the scene text (`toml_edit`) and loaded through the scene crate, so its
//! checks (the sprocket fit, the loop closure) hold for every one of them.

mod common;

use common::median;

use std::fmt::Write as _;
use std::time::Instant;

use plotters::prelude::*;
use toml_edit::{Array, DocumentMut, value};
use tracksim_scene::{InitialPose, Scene, Track, Vehicle, wrap};
use tracksim_sim::{SimOptions, Simulation};
use tracksim_statics::DesignTarget;

type Res<T = ()> = Result<T, Box<dyn std::error::Error>>;

const BASE: &str = include_str!("../../../scenes/paper-7wheel-torsion.toml");
/// The paper track, per link: pitch, shoe pins, pad, shoe and connector mass, connector inertia.
const P0: f64 = 0.184;
const LS0: f64 = 0.124;
const PAD0: f64 = 0.178;
const SHOE0: f64 = 27.0;
const CONN0: f64 = 3.0;
const CONN_I0: f64 = 0.1;
const SHOES0: u32 = 80;
const TEETH0: u32 = 11;
/// Station spacing and the stations' centre, hull x, m; the idler–sprocket midpoint and distance.
const SPACING: f64 = 0.78;
const STATION_CENTRE: f64 = 0.66;
const IDLER_X0: f64 = 3.29;
const SPROCKET_X0: f64 = -2.95;
const CLEARANCE: f64 = 0.5;

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .map(|v| v.parse().expect(name))
        .unwrap_or(default)
}

fn load(text: &str) -> Res<Scene> {
    Ok(tracksim_scene::load_str(
        "<scaling>/paper-variant.toml",
        text,
        None,
    )?)
}

/// The tensioner extension at which the paper scene's 80 shoes close at the design pose (+8.5 mm):
/// every variant closes there, so that its tensioner starts at the paper's force.
fn paper_extension() -> Res<f64> {
    let base = load(BASE)?;
    let t = base.track.as_ref().ok_or("no track")?;
    match wrap::design_closure(t, &base.vehicle) {
        Some(Ok(Ok(c))) => Ok(c.extension_m),
        _ => Err("the paper scene's loop does not close".into()),
    }
}

/// Shoes of `track`'s pitch that the loop takes with the idler at `extension_m` from its nominal
/// position (fractional), at the design pose.
fn shoes_at(track: &Track, vehicle: &Vehicle, extension_m: f64) -> Res<f64> {
    let mut t = track.clone();
    let d = t.tensioner.direction_rad;
    t.idler.x_m += extension_m * d.cos();
    t.idler.z_m += extension_m * d.sin();
    t.tensioner.travel_m = 1e-9;
    match wrap::design_closure(&t, vehicle) {
        Some(Ok(Err(e))) => Ok(e.shoes_nominal),
        Some(Ok(Ok(_))) => Ok(t.shoes_per_side as f64),
        Some(Err(e)) => Err(e.into()),
        None => Err("no design pose".into()),
    }
}

fn set_pitch(t: &mut Track, shoes: u32, pitch: f64, teeth: u32) {
    t.shoes_per_side = shoes;
    t.pitch_m = pitch;
    t.shoe_pin_spacing_m = pitch * LS0 / P0;
    t.connector_pin_spacing_m = pitch - t.shoe_pin_spacing_m;
    t.sprocket.teeth = teeth;
    t.sprocket.pitch_radius_m =
        wrap::sprocket_pitch_radius(teeth, t.shoe_pin_spacing_m, t.connector_pin_spacing_m);
}

/// One variant.
struct Variant {
    /// `shoes`, `stations` (with the track) or `stations-bare`.
    axis: &'static str,
    /// Shoes or stations per side.
    x: u32,
    scene: Scene,
    /// What was changed, for the table.
    note: String,
}

/// The paper vehicle with `shoes` shoes per side: the pitch at which they close the loop at the
/// paper's tensioner extension ([`paper_extension`]), every along-track length and the link masses scaled with it, the sprocket's teeth
/// with the shoe count (at least 6) so that its pin circle stays near 0.32 m.
fn shoe_variant(shoes: u32) -> Res<Variant> {
    let base = load(BASE)?;
    let ext = paper_extension()?;
    let t0 = base.track.clone().ok_or("no track")?;
    let teeth = ((TEETH0 * shoes) as f64 / SHOES0 as f64).round().max(6.0) as u32;
    let mut p = P0 * SHOES0 as f64 / shoes as f64;
    for _ in 0..50 {
        let mut t = t0.clone();
        set_pitch(&mut t, shoes, p, teeth);
        let k = shoes_at(&t, &base.vehicle, ext)?;
        let next = p * k / shoes as f64;
        let done = (next - p).abs() < 1e-13;
        p = next;
        if done {
            break;
        }
    }
    let f = p / P0;
    let mut doc = BASE.parse::<DocumentMut>()?;
    let tr = &mut doc["track"];
    tr["shoes_per_side"] = value(shoes as i64);
    tr["pitch_m"] = value(p);
    tr["shoe_pin_spacing_m"] = value(LS0 * f);
    tr["pad_length_m"] = value(PAD0 * f);
    tr["shoe_mass_kg"] = value(SHOE0 * f);
    tr["connector_mass_kg"] = value(CONN0 * f);
    tr["connector_inertia_kg_m2"] = value(Array::from_iter([CONN_I0 * f; 3]));
    // The settling connectors keep the shoe's inertial mass (the paper scene's `[track.settle]`).
    tr["settle"]["connector_inertial_mass_kg"] = value(SHOE0 * f);
    tr["sprocket"]["teeth"] = value(teeth as i64);
    let scene = load(&doc.to_string())?;
    let t = scene.track.as_ref().expect("track");
    let note = format!(
        "pitch {:.4} m, {} teeth (pin circle {:.4} m), link {:.2} kg",
        p,
        teeth,
        t.sprocket.pitch_radius_m,
        t.link_mass_kg()
    );
    Ok(Variant {
        axis: "shoes",
        x: shoes,
        scene,
        note,
    })
}

/// The paper vehicle with `stations` stations per side at the paper's 0.78 m spacing about the same
/// centre, the hull, the idler–sprocket distance and the roller spacing extended by the added
/// length, the shoe count that closes the loop (the idler's nominal position moved by under half a
/// pitch so that it closes at the paper's extension), the free angles from the design closed form (level hull at
/// 0.5 m).
fn station_variants(stations: u32) -> Res<[Variant; 2]> {
    let ext = paper_extension()?;
    let d = SPACING * (stations as f64 - 7.0);
    let mut doc = BASE.parse::<DocumentMut>()?;
    if stations != 7 {
        // Table 1 and the expectations are the paper's 7 stations.
        doc.remove("reference");
        doc.remove("expect");
    }
    doc["vehicle"]["hull"]["length_m"] = value(6.9 + d);
    {
        let left = doc["vehicle"]["left"]
            .as_array_of_tables_mut()
            .ok_or("vehicle.left")?;
        let proto = left.get(0).ok_or("vehicle.left[0]")?.clone();
        left.clear();
        for i in 0..stations {
            let mut st = proto.clone();
            let x = STATION_CENTRE + SPACING * (0.5 * (stations as f64 - 1.0) - i as f64);
            st["pivot_m"] = value(Array::from_iter([x, 1.25, 0.02]));
            left.push(st);
        }
    }
    let (idler_x, sprocket_x) = (IDLER_X0 + 0.5 * d, SPROCKET_X0 - 0.5 * d);
    let mid = 0.5 * (IDLER_X0 + SPROCKET_X0);
    let stretch = (idler_x - sprocket_x) / (IDLER_X0 - SPROCKET_X0);
    {
        let tr = &mut doc["track"];
        tr["sprocket"]["x_m"] = value(sprocket_x);
        let rollers = tr["return_rollers"]
            .as_array_of_tables_mut()
            .ok_or("track.return_rollers")?;
        for r in rollers.iter_mut() {
            let x = r["x_m"].as_float().ok_or("roller x")?;
            r["x_m"] = value(mid + (x - mid) * stretch);
        }
        tr["idler"]["x_m"] = value(idler_x);
        // A first guess that the wide travel lets close; the count and the idler follow.
        tr["shoes_per_side"] = value((SHOES0 as f64 + 2.0 * d / P0).round() as i64);
        tr["tensioner"]["travel_m"] = value(10.0);
    }
    let wide = load(&doc.to_string())?;
    let mut t = wide.track.clone().ok_or("no track")?;
    let shoes = shoes_at(&t, &wide.vehicle, ext)?.round() as u32;
    t.shoes_per_side = shoes;
    let mut dx = 0.0;
    for _ in 0..50 {
        t.idler.x_m = idler_x + dx;
        let k = shoes_at(&t, &wide.vehicle, ext)?;
        // The loop grows by about twice the idler's move.
        let step = 0.5 * (shoes as f64 - k) * t.pitch_m;
        dx += step;
        if step.abs() < 1e-12 {
            break;
        }
    }
    {
        let tr = &mut doc["track"];
        tr["shoes_per_side"] = value(shoes as i64);
        tr["idler"]["x_m"] = value(idler_x + dx);
        tr["tensioner"]["travel_m"] = value(0.2);
    }
    let mut scene = load(&doc.to_string())?;
    let designed = tracksim_statics::design(&scene.vehicle, CLEARANCE, &DesignTarget::Automatic)?;
    scene.vehicle = designed.vehicle;
    let note = format!(
        "hull {:.2} m, {} shoes, idler x {:+.3} m, sprocket x {:+.3} m",
        6.9 + d,
        shoes,
        idler_x + dx,
        sprocket_x
    );
    let mut bare = scene.clone();
    bare.track = None;
    Ok([
        Variant {
            axis: "stations",
            x: stations,
            scene,
            note: note.clone(),
        },
        Variant {
            axis: "stations-bare",
            x: stations,
            scene: bare,
            note: format!("hull {:.2} m, no track", 6.9 + d),
        },
    ])
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// Active contact points (solver contacts) in the world.
fn contacts(sim: &Simulation) -> usize {
    sim.world()
        .narrow_phase
        .contact_pairs()
        .flat_map(|p| p.solver_manifolds())
        .map(|m| m.data.solver_contacts.len())
        .sum()
}

/// One row of the results (one variant at one thread count).
#[derive(Clone, Debug, Default)]
struct Row {
    axis: String,
    x: u32,
    threads: u32,
    bodies: usize,
    joints: usize,
    contacts: usize,
    step_ms: f64,
    step_ms_min: f64,
    step_ms_max: f64,
    settled: bool,
    settle_sim_s: f64,
    settle_steps: u64,
    settle_wall_s: f64,
    build_s: f64,
    pin_gap_mm: f64,
}

const CSV_HEAD: &str = "axis,x,threads,bodies,joints,contacts,step_ms,step_ms_min,step_ms_max,settled,settle_sim_s,settle_steps,settle_wall_s,build_s,pin_gap_mm";

fn to_csv(rows: &[Row]) -> String {
    let mut s = format!("{CSV_HEAD}\n");
    for r in rows {
        writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.axis,
            r.x,
            r.threads,
            r.bodies,
            r.joints,
            r.contacts,
            r.step_ms,
            r.step_ms_min,
            r.step_ms_max,
            r.settled,
            r.settle_sim_s,
            r.settle_steps,
            r.settle_wall_s,
            r.build_s,
            r.pin_gap_mm
        )
        .unwrap();
    }
    s
}

fn from_csv(text: &str) -> Res<Vec<Row>> {
    let mut rows = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 15 {
            return Err(format!("bad CSV line: {line}").into());
        }
        rows.push(Row {
            axis: f[0].into(),
            x: f[1].parse()?,
            threads: f[2].parse()?,
            bodies: f[3].parse()?,
            joints: f[4].parse()?,
            contacts: f[5].parse()?,
            step_ms: f[6].parse()?,
            step_ms_min: f[7].parse()?,
            step_ms_max: f[8].parse()?,
            settled: f[9].parse()?,
            settle_sim_s: f[10].parse()?,
            settle_steps: f[11].parse()?,
            settle_wall_s: f[12].parse()?,
            build_s: f[13].parse()?,
            pin_gap_mm: f[14].parse()?,
        });
    }
    Ok(rows)
}

fn measure(variants: &[Variant]) -> Res<Vec<Row>> {
    let reps = env_usize("REPS", 5);
    let steps = env_usize("STEPS", 200);
    let warmup = env_usize("WARMUP", 50);
    let settle_reps = env_usize("SETTLE_REPS", 3);
    let opts = |threads: u32| SimOptions {
        initial_pose: Some(InitialPose::Statics),
        threads: Some(threads),
        ..SimOptions::default()
    };
    eprintln!("load average at the start: {}", loadavg());

    // Time per step: every (variant, threads) built and warmed up, then the blocks interleaved.
    let mut runs = Vec::new();
    for (i, v) in variants.iter().enumerate() {
        let threads: &[u32] = if v.axis == "shoes" { &[1, 2] } else { &[1] };
        for &th in threads {
            let mut sim = Simulation::new(&v.scene, &opts(th))?;
            for _ in 0..warmup {
                sim.step()?;
            }
            runs.push((i, th, sim, Vec::new()));
        }
    }
    for rep in 0..reps {
        for (i, th, sim, ms) in runs.iter_mut() {
            let t = Instant::now();
            for _ in 0..steps {
                sim.step()?;
            }
            ms.push(1e3 * t.elapsed().as_secs_f64() / steps as f64);
            let v = &variants[*i];
            eprintln!(
                "rep {rep}: {} {} on {th} thread(s): {:.3} ms/step",
                v.axis,
                v.x,
                ms.last().unwrap()
            );
        }
    }
    eprintln!("load average after the steps: {}", loadavg());
    let mut rows: Vec<Row> = runs
        .iter()
        .map(|(i, th, sim, ms)| {
            let v = &variants[*i];
            Row {
                axis: v.axis.into(),
                x: v.x,
                threads: *th,
                bodies: sim.body_count(),
                joints: sim.joint_count(),
                contacts: contacts(sim),
                step_ms: median(ms),
                step_ms_min: ms.iter().copied().fold(f64::INFINITY, f64::min),
                step_ms_max: ms.iter().copied().fold(0.0, f64::max),
                ..Row::default()
            }
        })
        .collect();
    drop(runs);

    // Time to settle, 1 thread, interleaved: fresh world each time, from the analytic pose.
    let mut walls = vec![Vec::new(); variants.len()];
    let mut builds = vec![Vec::new(); variants.len()];
    let mut reports = vec![None; variants.len()];
    for rep in 0..settle_reps {
        for (i, v) in variants.iter().enumerate() {
            let t = Instant::now();
            let mut sim = Simulation::new(&v.scene, &opts(1))?;
            builds[i].push(t.elapsed().as_secs_f64());
            let r = match sim.settle(|_, _| {}) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("settle {rep}: {} {}: failed: {e}", v.axis, v.x);
                    continue;
                }
            };
            walls[i].push(r.wall_s);
            eprintln!(
                "settle {rep}: {} {}: settled {} at {:.2} s sim, {} steps, {:.2} s wall; over the window: hull {:.1e} m/s, load drift {:.1e}, track {:.1e} m/s; gap {:.3} mm, penetration {:.3} mm",
                v.axis,
                v.x,
                r.settled,
                r.settle_sim_s,
                r.steps,
                r.wall_s,
                r.diagnostics.max_hull_speed_mps,
                r.diagnostics.load_drift_rel,
                r.diagnostics.max_track_speed_mps.unwrap_or(0.0),
                1e3 * r.diagnostics.max_pin_gap_m.unwrap_or(0.0),
                1e3 * r.diagnostics.max_penetration_m.unwrap_or(0.0)
            );
            reports[i] = Some(r);
        }
    }
    eprintln!("load average after the settles: {}", loadavg());
    for row in rows.iter_mut() {
        let i = variants
            .iter()
            .position(|v| v.axis == row.axis && v.x == row.x)
            .expect("variant");
        if let Some(r) = &reports[i] {
            row.settled = r.settled;
            row.settle_sim_s = r.settle_sim_s;
            row.settle_steps = r.steps;
            row.settle_wall_s = median(&walls[i]);
            row.build_s = median(&builds[i]);
            row.pin_gap_mm = 1e3 * r.diagnostics.max_pin_gap_m.unwrap_or(0.0);
        }
    }
    Ok(rows)
}

fn print_tables(rows: &[Row]) {
    println!(
        "| axis | per side | threads | bodies | joints | contacts | ms/step (median; min–max) | µs/step per body | settled | settle sim s | steps | settle wall s (1 thread) | build s | pin gap mm |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let settle = if r.threads == 1 {
            format!(
                "{} | {:.2} | {} | {:.2} | {:.3} | {:.3}",
                r.settled, r.settle_sim_s, r.settle_steps, r.settle_wall_s, r.build_s, r.pin_gap_mm
            )
        } else {
            "| | | | |".into()
        };
        println!(
            "| {} | {} | {} | {} | {} | {} | {:.3} ({:.3}–{:.3}) | {:.2} | {} |",
            r.axis,
            r.x,
            r.threads,
            r.bodies,
            r.joints,
            r.contacts,
            r.step_ms,
            r.step_ms_min,
            r.step_ms_max,
            1e3 * r.step_ms / r.bodies as f64,
            settle
        );
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
/// A labelled, coloured line of points.
type Line<'a> = (&'a str, RGBColor, Vec<(f64, f64)>);

/// Points `(x, y)` of one axis and thread count.
fn series(rows: &[Row], axis: &str, threads: u32, y: impl Fn(&Row) -> f64) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.axis == axis && r.threads == threads)
        .map(|r| (r.x as f64, y(r)))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

fn ymax(pts: &[&[(f64, f64)]]) -> f64 {
    pts.iter()
        .flat_map(|p| p.iter().map(|q| q.1))
        .fold(0.0, f64::max)
        * 1.15
}

/// Lines with points; a reference line through the origin and `through`.
fn panel(
    area: &Area,
    [title, xdesc, ydesc]: [&str; 3],
    xr: (f64, f64),
    lines: &[Line],
    reference: Option<(f64, f64)>,
    unsettled: &[(f64, f64)],
) -> Res {
    let all: Vec<&[(f64, f64)]> = lines.iter().map(|l| l.2.as_slice()).collect();
    let top = ymax(&all);
    let mut c = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(xr.0..xr.1, 0f64..top)?;
    c.configure_mesh()
        .x_desc(xdesc)
        .y_desc(ydesc)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.1}"))
        .draw()?;
    if let Some((x0, y0)) = reference {
        let s = y0 / x0;
        c.draw_series(LineSeries::new(
            [(0.0, 0.0), (xr.1, s * xr.1)],
            BLACK.mix(0.5).stroke_width(1),
        ))?
        .label(format!("linear through 0 and x = {x0}"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.5)));
    }
    for (name, col, pts) in lines {
        let col = *col;
        c.draw_series(LineSeries::new(pts.iter().copied(), col.stroke_width(2)))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], col.stroke_width(2)));
        c.draw_series(
            pts.iter()
                .map(|p| Circle::new(*p, 4, ShapeStyle::from(col).filled())),
        )?;
    }
    if !unsettled.is_empty() {
        c.draw_series(
            unsettled
                .iter()
                .map(|p| Cross::new(*p, 7, RED.stroke_width(2))),
        )?
        .label("not settled: ran to the 10 s cap")
        .legend(|(x, y)| Cross::new((x + 10, y), 5, RED.stroke_width(2)));
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn plot(rows: &[Row], file: &str) -> Res {
    let root = BitMapBackend::new(file, (1500, 850)).into_drawing_area();
    root.fill(&WHITE)?;
    let p = root.split_evenly((2, 3));
    let blue = RGBColor(31, 119, 180);
    let orange = RGBColor(230, 120, 20);
    let green = RGBColor(40, 150, 60);
    let s1 = series(rows, "shoes", 1, |r| r.step_ms);
    let s2 = series(rows, "shoes", 2, |r| r.step_ms);
    let xs = (0.0, 1.1 * s1.iter().map(|p| p.0).fold(0.0, f64::max));
    let at80 = s1.iter().find(|p| p.0 == SHOES0 as f64).copied();
    panel(
        &p[0],
        [
            "time per step vs shoes per side",
            "shoes per side",
            "ms per step",
        ],
        xs,
        &[("1 thread", blue, s1.clone()), ("2 threads", orange, s2)],
        at80,
        &[],
    )?;
    let w = series(rows, "shoes", 1, |r| r.settle_wall_s);
    let sim = series(rows, "shoes", 1, |r| r.settle_sim_s);
    let open = |axis: &str| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.axis == axis && r.threads == 1 && !r.settled)
            .flat_map(|r| [(r.x as f64, r.settle_sim_s), (r.x as f64, r.settle_wall_s)])
            .collect()
    };
    panel(
        &p[1],
        [
            "time to settle vs shoes per side (1 thread)",
            "shoes per side",
            "s",
        ],
        xs,
        &[("wall, s", blue, w), ("simulated, s", green, sim)],
        None,
        &open("shoes"),
    )?;
    let per_body = |threads| {
        series(rows, "shoes", threads, |r| {
            1e3 * r.step_ms / r.bodies as f64
        })
    };
    panel(
        &p[2],
        [
            "time per step per body vs shoes (flat = linear)",
            "shoes per side",
            "µs per step per body",
        ],
        xs,
        &[
            ("1 thread", blue, per_body(1)),
            ("2 threads", orange, per_body(2)),
        ],
        None,
        &[],
    )?;
    let st = series(rows, "stations", 1, |r| r.step_ms);
    let xst = (0.0, 9.0);
    let at7 = st.iter().find(|p| p.0 == 7.0).copied();
    panel(
        &p[3],
        [
            "time per step vs stations per side (with the track)",
            "stations per side",
            "ms per step",
        ],
        xst,
        &[("with track, 1 thread", blue, st)],
        at7,
        &[],
    )?;
    let bare = series(rows, "stations-bare", 1, |r| 1e3 * r.step_ms);
    let at7b = bare.iter().find(|p| p.0 == 7.0).copied();
    panel(
        &p[4],
        [
            "time per step vs stations per side (no track; noise-bound)",
            "stations per side",
            "µs per step",
        ],
        xst,
        &[("no track, 1 thread", green, bare)],
        at7b,
        &[],
    )?;
    panel(
        &p[5],
        [
            "time to settle vs stations per side (1 thread)",
            "stations per side",
            "s",
        ],
        xst,
        &[
            (
                "wall, with track",
                blue,
                series(rows, "stations", 1, |r| r.settle_wall_s),
            ),
            (
                "simulated, with track",
                orange,
                series(rows, "stations", 1, |r| r.settle_sim_s),
            ),
            (
                "simulated, no track",
                green,
                series(rows, "stations-bare", 1, |r| r.settle_sim_s),
            ),
        ],
        None,
        &[open("stations"), open("stations-bare")].concat(),
    )?;
    root.present()?;
    Ok(())
}

fn main() -> Res {
    let out = common::figure_output()?;
    let csv = std::env::var("CSV").unwrap_or_else(|_| "/tmp/scaling.csv".into());

    let rows = if std::env::var("PLOT_ONLY").is_ok() {
        from_csv(&std::fs::read_to_string(&csv)?)?
    } else {
        let shoes: Vec<u32> = std::env::var("SHOES")
            .unwrap_or_else(|_| "40,60,80,120,160".into())
            .split(',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().expect("SHOES"))
            .collect();
        let stations: Vec<u32> = std::env::var("STATIONS")
            .unwrap_or_else(|_| "5,6,7,8".into())
            .split(',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().expect("STATIONS"))
            .collect();
        let mut variants = Vec::new();
        for &n in &shoes {
            variants.push(shoe_variant(n)?);
        }
        for &n in &stations {
            variants.extend(station_variants(n)?);
        }
        for v in &variants {
            println!("{} {}: {}", v.axis, v.x, v.note);
        }
        if std::env::var("BUILD_ONLY").is_ok() {
            for v in &variants {
                let sim = Simulation::new(
                    &v.scene,
                    &SimOptions {
                        initial_pose: Some(InitialPose::Statics),
                        ..SimOptions::default()
                    },
                )?;
                println!(
                    "{} {}: {} bodies, {} joints",
                    v.axis,
                    v.x,
                    sim.body_count(),
                    sim.joint_count()
                );
            }
            return Ok(());
        }
        let rows = measure(&variants)?;
        std::fs::write(&csv, to_csv(&rows))?;
        rows
    };
    print_tables(&rows);
    plot(&rows, &format!("{out}/scaling.png"))?;
    Ok(())
}
