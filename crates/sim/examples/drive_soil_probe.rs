//! The drive on soil (issue 21, item 5): settle a tracked drive scene over soil from the analytic
//! pose, drive it, and print every `EVERY` simulated seconds (default 1) the distance, the hull's
//! speed, sinkage and pitch, the sprockets' rate and the slip `1 − v/(ω·r)`, each track's soil
//! force (longitudinal and vertical), the largest and smallest link tension per side, the deepest
//! rut and the mean sinkage of the loaded shoes.
//!
//! With an output directory it also creeps the 2D reference over the same distance on the same
//! soil (`tracksim_statics::bekker_track::creep_on_soil`, steps of 1/8 pitch, beside the drive on
//! a second thread): at the rest's strand tensions, and with `TOP` and `BOTTOM` (N) a second time
//! at those (a driven loop). It writes `soil-drive-vs-creep.csv` and `.png`: the hull's drop and
//! pitch and the loaded shoes' mean sinkage along the distance, and the soil's memory along the
//! left track at the end (the simulation's nodes under the track's width, the reference's points
//! under its shoes), each against the ground's x from the hull's start. `FONT` names the
//! figure's TrueType font (default DejaVu Sans); `REPLOT=1` only redraws the figure from the
//! directory's CSV.
//!
//! `cargo run --release -p tracksim-sim --example drive_soil_probe -- scenes/drive/heavy-6wheel-hybrid-drive-sandy-loam.toml [OUT_DIR]`

mod common;

use plotters::prelude::*;
use tracksim_statics::bekker_track::{
    CreepOptions, SoilCreep, creep_on_soil, memory_point_offset_m,
};
use tracksim_statics::{PerSideStrandTensions, StrandTensions};

type Res<T = ()> = Result<T, Box<dyn std::error::Error>>;

/// One sample along the distance: distance, hull drop (mm), pitch (°), mean sinkage (mm).
type Sample = (f64, f64, f64, f64);

/// A creep of the reference: its label, its samples and its memory along the left track (x, mm).
type Creep = (String, Vec<Sample>, Vec<(f64, f64)>);

fn env(name: &str) -> Option<f64> {
    std::env::var(name)
        .ok()
        .map(|v| v.parse().unwrap_or_else(|e| panic!("{name}={v}: {e}")))
}

fn main() -> Res {
    let path = std::env::args()
        .nth(1)
        .unwrap_or("scenes/drive/heavy-6wheel-hybrid-drive-sandy-loam.toml".into());
    let out_dir = std::env::args().nth(2);
    let every: f64 = env("EVERY").unwrap_or(1.0);
    if let Some(dir) = &out_dir {
        common::register_sans_serif(
            &std::env::var("FONT").unwrap_or_else(|_| common::DEFAULT_FONT.into()),
        )?;
        if std::env::var("REPLOT").is_ok_and(|v| v == "1") {
            let (name, sim, refs) = read_csv(&format!("{dir}/soil-drive-vs-creep.csv"))?;
            plot(
                &format!("{dir}/soil-drive-vs-creep.png"),
                &name,
                &sim,
                &refs,
            )?;
            println!("wrote {dir}/soil-drive-vs-creep.png");
            return Ok(());
        }
    }
    let scene = tracksim_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let drive = scene.drive.expect("a [drive] section");
    let track = scene.track.clone().expect("a tracked scene");
    let soil = scene
        .terrain
        .soil_patches
        .first()
        .expect("a soil patch")
        .soil
        .clone();
    let driven = match (env("TOP"), env("BOTTOM")) {
        (Some(top_n), Some(bottom_n)) => {
            let s = StrandTensions { top_n, bottom_n };
            Some(PerSideStrandTensions { left: s, right: s })
        }
        (None, None) => None,
        _ => panic!("give both TOP and BOTTOM, or neither"),
    };
    let creep_with = |strands: Option<PerSideStrandTensions>| {
        let options = CreepOptions {
            distance_m: drive.distance_m,
            step_m: track.pitch_m / 8.0,
            strand_tensions: strands,
            shoe_offset_m: 0.0,
        };
        creep_on_soil(&scene, &soil, &options, |_| {}).unwrap_or_else(|e| panic!("{e}"))
    };
    let (sim, creeps) = std::thread::scope(|s| {
        let rest = out_dir.as_ref().map(|_| s.spawn(|| creep_with(None)));
        let pulled = driven
            .filter(|_| out_dir.is_some())
            .map(|d| s.spawn(move || creep_with(Some(d))));
        let sim = drive_and_print(&scene, every);
        let creeps: Vec<SoilCreep> = rest
            .into_iter()
            .chain(pulled)
            .map(|h| h.join().expect("the creep's thread"))
            .collect();
        (sim, creeps)
    });
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(&dir)?;
        let mut labels = vec!["2D reference creeping: rest tensions".to_string()];
        if let Some(d) = driven {
            labels.push(format!(
                "2D reference creeping: strands {:.0}/{:.0} kN",
                d.left.top_n * 1e-3,
                d.left.bottom_n * 1e-3
            ));
        }
        let refs: Vec<Creep> = creeps
            .iter()
            .zip(labels)
            .map(|(c, l)| (l, creep_series(c), creep_memory(c)))
            .collect();
        write_csv(
            &format!("{dir}/soil-drive-vs-creep.csv"),
            &scene.name,
            &sim,
            &refs,
        )?;
        plot(
            &format!("{dir}/soil-drive-vs-creep.png"),
            &scene.name,
            &sim,
            &refs,
        )?;
        println!("wrote {dir}/soil-drive-vs-creep.csv and .png");
    }
    Ok(())
}

/// The simulation's series and the soil's memory along the left track at the end.
struct SimDrive {
    series: Vec<Sample>,
    memory: Vec<(f64, f64)>,
}

fn drive_and_print(scene: &tracksim_scene::Scene, every: f64) -> SimDrive {
    let drive = scene.drive.expect("a [drive] section");
    let track = scene.track.as_ref().expect("a tracked scene");
    let opts = tracksim_sim::SimOptions {
        initial_pose: Some(tracksim_scene::InitialPose::Statics),
        ..Default::default()
    };
    let mut sim = tracksim_sim::Simulation::new(scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    let r = sim.settle(|_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let clearance0 = r.hull.clearance_m;
    let x0 = sim.hull_state().origin_m[0];
    println!(
        "settled {} at {:.2} s, clearance {:.4} m, pitch {:+.3}°",
        r.settled, r.settle_sim_s, clearance0, r.hull.pitch_deg
    );
    let radius = track.sprocket.pitch_radius_m;
    let t0 = sim.time_s();
    let mut next = 0.0;
    let mut series = Vec::new();
    println!(
        "t_s,distance_m,speed_mps,sprocket_rate_rad_s,slip,hull_drop_mm,pitch_deg,soil_fx_left_kn,soil_fz_left_kn,soil_fx_right_kn,tension_max_left_kn,at_pin,tension_min_left_kn,at_pin,tensioner_left_kn,tensioner_travel_mm,max_rut_mm,mean_shoe_sinkage_mm"
    );
    let res = sim.drive(&drive, |sim, d, _| {
        let t = sim.time_s() - t0;
        if t >= next {
            next += every;
            let h = sim.hull_state();
            let w = sim
                .sprocket_rate_rad_s(tracksim_scene::Side::Left)
                .unwrap_or(0.0)
                .abs();
            let slip = if w > 0.0 {
                1.0 - h.speed_mps / (w * radius)
            } else {
                f64::NAN
            };
            let (mut fxl, mut fzl, mut fxr, mut zs, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0_f64);
            if let Some(soil) = sim.soil() {
                for (name, s) in soil.body_states() {
                    if name.starts_with("shoe_L") {
                        fxl += s.force_n[0];
                        fzl += s.force_n[2];
                    } else if name.starts_with("shoe_R") {
                        fxr += s.force_n[0];
                    }
                    if s.contact_area_m2 > 0.0 {
                        zs += s.mean_sinkage_m;
                        n += 1.0;
                    }
                }
            }
            let sides = sim.track_sides();
            let arg = |f: fn(f64, f64) -> bool| {
                sides.as_ref().map_or((0.0, 0), |[l, _]| {
                    l.tension_n
                        .iter()
                        .enumerate()
                        .fold((l.tension_n[0], 0), |a, (i, &t)| if f(t, a.0) { (t, i) } else { a })
                })
            };
            let ((tmax, imax), (tmin, imin)) = (arg(|a, b| a > b), arg(|a, b| a < b));
            let (tf, tt) = sides
                .as_ref()
                .map_or((0.0, 0.0), |[l, _]| (l.tensioner_force_n, l.tensioner_travel_m));
            let rut = sim.soil_report().map_or(0.0, |s| s.max_rut_depth_m);
            let drop_mm = 1e3 * (clearance0 - h.clearance_m);
            let mean_mm = 1e3 * zs / n.max(1.0);
            series.push((d, drop_mm, h.pitch_deg, mean_mm));
            println!(
                "{t:.2},{d:.3},{:.4},{w:.4},{slip:.4},{drop_mm:.1},{:+.3},{:.2},{:.1},{:.2},{:.1},{imax},{:.1},{imin},{:.1},{:.1},{:.1},{mean_mm:.1}",
                h.speed_mps,
                h.pitch_deg,
                1e-3 * fxl,
                1e-3 * fzl,
                1e-3 * fxr,
                1e-3 * tmax,
                1e-3 * tmin,
                1e-3 * tf,
                1e3 * tt,
                1e3 * rut,
            );
        }
        true
    });
    match res {
        Ok(d) => println!(
            "drove {:.2} m in {:.1} s, max sprocket torque {:.0} N·m",
            d.distance_m, d.drive_sim_s, d.max_sprocket_torque_nm
        ),
        Err(e) => println!("drive failed: {e}"),
    }
    // The memory along the left track: per column of nodes, the mean over the track's width.
    let mut memory = Vec::new();
    if let Some(grid) = sim.soil().and_then(|s| s.grids().first()) {
        let half = 0.5 * track.width_m;
        for ix in 0..grid.nx() {
            let (mut sum, mut count) = (0.0, 0);
            let mut x = 0.0;
            for iy in 0..grid.ny() {
                let i = iy * grid.nx() + ix;
                let (xn, yn) = grid.node_xy(i);
                if (yn - track.centre_y_m).abs() <= half {
                    sum += grid.nodes()[i].memory_sinkage_m;
                    count += 1;
                    x = xn;
                }
            }
            if count > 0 {
                memory.push((x - x0, 1e3 * sum / count as f64));
            }
        }
    }
    SimDrive { series, memory }
}

fn creep_series(c: &SoilCreep) -> Vec<Sample> {
    let h0 = c.steps[0].equilibrium.hull_sinkage_m;
    c.steps
        .iter()
        .map(|s| {
            let eq = &s.equilibrium;
            (
                s.distance_m,
                1e3 * (eq.hull_sinkage_m - h0),
                eq.hull.pitch_rad.to_degrees(),
                1e3 * eq.mean_sinkage_m,
            )
        })
        .collect()
}

/// The reference's memory along the left track: each point under each shoe it has seen.
fn creep_memory(c: &SoilCreep) -> Vec<(f64, f64)> {
    let l = c.memory.pad_length_m;
    c.memory.sides[0]
        .iter()
        .flat_map(|(&j, points)| {
            let (n, centre) = (points.len(), c.grid_origin_m + j as f64 * c.pitch_m);
            points
                .iter()
                .enumerate()
                .map(move |(p, &z)| (centre + memory_point_offset_m(l, n, p), 1e3 * z))
        })
        .collect()
}

fn write_csv(file: &str, scene: &str, sim: &SimDrive, refs: &[Creep]) -> Res {
    let mut out =
        format!("# {scene}\nsource,what,x_m,hull_drop_mm,pitch_deg,mean_sinkage_mm,memory_mm\n");
    let mut series = |name: &str, s: &[Sample]| {
        for p in s {
            out += &format!(
                "{name},series,{:.4},{:.2},{:.4},{:.2},\n",
                p.0, p.1, p.2, p.3
            );
        }
    };
    series("simulation", &sim.series);
    for (name, s, _) in refs {
        series(name, s);
    }
    for p in &sim.memory {
        out += &format!("simulation,memory,{:.4},,,,{:.2}\n", p.0, p.1);
    }
    for (name, _, m) in refs {
        for p in m {
            out += &format!("{name},memory,{:.4},,,,{:.2}\n", p.0, p.1);
        }
    }
    std::fs::write(file, out)?;
    Ok(())
}

/// The scene's name, the simulation and the creeps, back from [`write_csv`]'s file.
fn read_csv(file: &str) -> Res<(String, SimDrive, Vec<Creep>)> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("{file}: {e}"))?;
    let mut lines = text.lines();
    let name = lines
        .next()
        .and_then(|l| l.strip_prefix("# "))
        .ok_or_else(|| format!("{file}: no '# scene' first line"))?
        .to_string();
    let mut sim = SimDrive {
        series: Vec::new(),
        memory: Vec::new(),
    };
    let mut refs: Vec<Creep> = Vec::new();
    for (k, line) in lines.skip(1).enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let bad = || format!("{file}: line {}: {line}", k + 3);
        if f.len() != 7 {
            return Err(bad().into());
        }
        let num = |i: usize| f[i].parse::<f64>().map_err(|_| bad());
        let (source, what) = (f[0], f[1]);
        let target = if source == "simulation" {
            None
        } else {
            Some(match refs.iter().position(|r| r.0 == source) {
                Some(i) => i,
                None => {
                    refs.push((source.to_string(), Vec::new(), Vec::new()));
                    refs.len() - 1
                }
            })
        };
        match what {
            "series" => {
                let p = (num(2)?, num(3)?, num(4)?, num(5)?);
                match target {
                    None => sim.series.push(p),
                    Some(i) => refs[i].1.push(p),
                }
            }
            "memory" => {
                let p = (num(2)?, num(6)?);
                match target {
                    None => sim.memory.push(p),
                    Some(i) => refs[i].2.push(p),
                }
            }
            _ => return Err(bad().into()),
        }
    }
    Ok((name, sim, refs))
}

fn plot(file: &str, scene: &str, sim: &SimDrive, refs: &[Creep]) -> Res {
    let root = BitMapBackend::new(file, (1400, 1100)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((2, 2));
    let colours = [RED, RGBColor(0, 150, 0)];
    let x_hi = sim.series.iter().map(|p| p.0).fold(0.0, f64::max).max(0.1);
    for (k, (what, unit, pick)) in [
        ("hull's drop since the drive began", "mm", 1usize),
        ("hull's pitch (positive nose down)", "°", 2),
        ("loaded shoes' mean sinkage", "mm", 3),
    ]
    .into_iter()
    .enumerate()
    {
        let get = |p: &Sample| match pick {
            1 => p.1,
            2 => p.2,
            _ => p.3,
        };
        let all = sim
            .series
            .iter()
            .chain(refs.iter().flat_map(|r| &r.1))
            .map(get);
        let (lo, hi) = all.fold((0.0_f64, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
        let pad = 0.1 * (hi - lo).max(1e-6);
        let mut ch = ChartBuilder::on(&panels[k])
            .caption(format!("{scene}: {what}"), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..x_hi, lo - pad..hi + pad)?;
        ch.configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_desc("distance driven, m")
            .y_desc(unit)
            .draw()?;
        ch.draw_series(LineSeries::new(
            sim.series.iter().map(|p| (p.0, get(p))),
            BLUE.stroke_width(2),
        ))?
        .label("simulation (drive)")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 15, y)], BLUE.stroke_width(2)));
        for ((name, s, _), c) in refs.iter().zip(colours) {
            ch.draw_series(LineSeries::new(
                s.iter().map(|p| (p.0, get(p))),
                c.stroke_width(2),
            ))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], c.stroke_width(2)));
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()?;
    }
    let pts = sim.memory.iter().chain(refs.iter().flat_map(|r| &r.2));
    let (x_lo, x_hi, top) = pts.fold((f64::MAX, f64::MIN, 0.0_f64), |(a, b, t), p| {
        (a.min(p.0), b.max(p.0), t.max(p.1))
    });
    let x_lo = refs
        .iter()
        .flat_map(|r| &r.2)
        .map(|p| p.0)
        .fold(x_lo.max(-3.0), f64::min);
    let mut ch = ChartBuilder::on(&panels[3])
        .caption(
            format!("{scene}: the soil's memory under the left track at the end"),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(x_lo - 0.1..x_hi + 0.1, -top * 1.1..0.0)?;
    ch.configure_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc("ground x from the hull's start, m")
        .y_desc("deepest depth so far, mm (down)")
        .draw()?;
    ch.draw_series(LineSeries::new(
        sim.memory.iter().map(|p| (p.0, -p.1)),
        BLUE.stroke_width(2),
    ))?
    .label("simulation (grid nodes under the track)")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 15, y)], BLUE.stroke_width(2)));
    for ((name, _, m), c) in refs.iter().zip(colours) {
        ch.draw_series(LineSeries::new(
            m.iter().map(|p| (p.0, -p.1)),
            c.stroke_width(1),
        ))?
        .label(name.as_str())
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 15, y)], c.stroke_width(2)));
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()?;
    root.present()?;
    Ok(())
}
