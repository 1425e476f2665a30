//! The figure and table of docs/soil.md, "Against the 2D reference" (issue 21, item 3): each
//! tracked reference vehicle settled on each soil (the soil test's settings: the analytic start, a
//! 1/240 s step in 4 substeps, 48 PGS iterations, 64 for the hybrid), its shoes' sinkage and pad
//! pressure along the left track against the independent 2D reference
//! (`tracksim_statics::bekker_track`, lined up with the simulated shoes), and the settle report's
//! `vs_reference`.
//!
//! `cargo run --release -p tracksim-sim --example soil_reference [OUT_DIR] [FONT.ttf]` (defaults
//! `docs/img`, DejaVu Sans; from the workspace root). Writes `OUT_DIR/soil-reference.png` and
//! `OUT_DIR/soil-reference.csv` and prints the Markdown table. Nine settles on two threads: some
//! 3 CPU minutes. From the environment: `ONLY=M113,paper` runs only those vehicles, `SPACING` sets
//! the grid's node spacing, m (default 0.05, the soil test's), `DEFAULTS=1` settles at the solver's
//! defaults instead (the scene's `[track.solver]` and `[track.settle]` removed).

mod common;

use plotters::prelude::*;
use tracksim_scene::{Scene, SoilPatch};
use tracksim_sim::{SettleReport, SimOptions, Simulation};
use tracksim_soil::named_soil;

type Res<T = ()> = Result<T, Box<dyn std::error::Error>>;
/// Shoes along the left track: (x in the hull frame, sinkage, pad pressure).
type Shoes = Vec<(f64, f64, f64)>;

const VEHICLES: [(&str, &str, u32); 3] = [
    ("paper-7wheel-torsion", "paper", 48),
    ("heavy-6wheel-hybrid", "hybrid", 64),
    ("m113-double-pin", "M113", 48),
];
const SOILS: [(&str, &str); 3] = [
    ("sandy_loam_lll_15", "sandy loam"),
    ("dry_sand", "dry sand"),
    ("clayey_soil_thai_38", "clay"),
];

/// One settled case: the report and the left shoes' (x in the hull frame, sinkage, pad pressure).
struct Case {
    vehicle: &'static str,
    soil: &'static str,
    report: SettleReport,
    left: Shoes,
}

fn scene(file: &str, soil: &str, pgs: u32) -> Res<Scene> {
    let mut s = tracksim_scene::load(format!("scenes/{file}.toml"))?;
    s.terrain.soil_patches = vec![SoilPatch {
        soil: named_soil(soil).ok_or("soil")?,
        x_min_m: -5.0,
        x_max_m: 5.0,
        y_min_m: -2.5,
        y_max_m: 2.5,
        node_spacing_m: std::env::var("SPACING").map_or(0.05, |v| v.parse().expect("SPACING")),
    }];
    let t = s.track.as_mut().ok_or("a tracked scene")?;
    if std::env::var("DEFAULTS").is_ok() {
        t.solver = Default::default();
        t.settle = Default::default();
    } else {
        t.solver.internal_pgs_iterations = Some(pgs);
        t.solver.dt_s = Some(1.0 / 240.0);
        t.solver.substeps = Some(4);
    }
    Ok(s)
}

fn run(file: &str, soil: &str, pgs: u32) -> Res<(SettleReport, Shoes)> {
    let s = scene(file, soil, pgs)?;
    let opts = SimOptions {
        initial_pose: Some(tracksim_scene::InitialPose::Statics),
        threads: Some(1),
        ..Default::default()
    };
    let mut sim = Simulation::new(&s, &opts)?;
    let r = sim.settle(|_, _| {})?;
    let soil_r = r.soil.as_ref().ok_or("soil report")?;
    let x0 = sim.hull_state().origin_m[0];
    let n = s.track.as_ref().map_or(0, |t| t.shoes_per_side as usize);
    let left: Shoes = sim
        .shoe_positions_m()
        .iter()
        .take(n)
        .zip(
            soil_r
                .shoe_sinkage_m
                .left
                .iter()
                .zip(&soil_r.shoe_pressure_pa.left),
        )
        .filter(|(_, (z, _))| **z > 0.0)
        .map(|(p, (z, q))| (p[0] - x0, *z, *q))
        .collect();
    Ok((r, left))
}

fn main() -> Res {
    let out = common::figure_output()?;
    let only = std::env::var("ONLY").ok();
    let jobs: Vec<(&str, &'static str, u32, &str, &'static str)> = VEHICLES
        .iter()
        .filter(|v| only.as_ref().is_none_or(|o| o.split(',').any(|n| n == v.1)))
        .flat_map(|&(f, v, p)| SOILS.iter().map(move |&(s, sn)| (f, v, p, s, sn)))
        .collect();
    let cases: Vec<Case> = std::thread::scope(|scope| {
        let workers: Vec<_> = jobs
            .chunks(jobs.len().div_ceil(2))
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(f, v, p, s, sn)| {
                            let (report, left) =
                                run(f, s, p).unwrap_or_else(|e| panic!("{v} on {sn}: {e}"));
                            let soil_n = report.soil.as_ref().map_or(0.0, |s| s.normal_force_n);
                            eprintln!(
                                "{v} on {sn}: settled {} at {:.2} s ({:.0} s wall), soil reaction {:+.3} %",
                                report.settled,
                                report.settle_sim_s,
                                report.wall_s,
                                100.0 * (soil_n / report.weight_n - 1.0),
                            );
                            Case {
                                vehicle: v,
                                soil: sn,
                                report,
                                left,
                            }
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("worker"))
            .collect()
    });
    table(&cases);
    csv(&format!("{out}/soil-reference.csv"), &cases)?;
    plot(&format!("{out}/soil-reference.png"), &cases)?;
    println!("wrote {out}/soil-reference.png and {out}/soil-reference.csv");
    Ok(())
}

fn table(cases: &[Case]) {
    println!(
        "| vehicle | soil | settled | mean sinkage sim / ref | shoes RMS / ref mean | max pad pressure sim / ref | hull sinkage sim − ref | pitch sim − ref | load below memory |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for c in cases {
        let s = c.report.soil.as_ref().expect("soil");
        match (&s.reference, &s.vs_reference) {
            (Some(r), Some(v)) => println!(
                "| {} | {} | {} | {:.1} / {:.1} mm ({:+.0} %) | {:.0} % | {:.0} / {:.0} kPa ({:+.0} %) | {:+.1} mm | {:+.2}° | {:.0} % |",
                c.vehicle,
                c.soil,
                if c.report.settled { "yes" } else { "no" },
                1e3 * r.mean_sinkage_m * (1.0 + v.mean_sinkage_rel),
                1e3 * r.mean_sinkage_m,
                100.0 * v.mean_sinkage_rel,
                100.0 * v.shoe_sinkage_rms_rel,
                1e-3 * r.max_pressure_pa * (1.0 + v.max_pressure_rel),
                1e-3 * r.max_pressure_pa,
                100.0 * v.max_pressure_rel,
                1e3 * v.hull_sinkage_diff_m,
                v.hull_pitch_diff_deg,
                100.0 * s.unloading_load_fraction,
            ),
            _ => println!(
                "| {} | {} | no reference: {} |",
                c.vehicle,
                c.soil,
                s.reference_error.as_deref().unwrap_or("?")
            ),
        }
    }
}

fn csv(file: &str, cases: &[Case]) -> Res {
    let mut out = String::from("vehicle,soil,source,x_m,sinkage_m,pressure_pa\n");
    for c in cases {
        for &(x, z, p) in &c.left {
            out.push_str(&format!(
                "{},{},simulation,{x},{z},{p}\n",
                c.vehicle, c.soil
            ));
        }
        if let Some(r) = c.report.soil.as_ref().and_then(|s| s.reference.as_ref()) {
            let l = &r.shoe_x_m.left;
            for (k, x) in l.iter().enumerate() {
                out.push_str(&format!(
                    "{},{},reference,{x},{},{}\n",
                    c.vehicle, c.soil, r.shoe_sinkage_m.left[k], r.shoe_pressure_pa.left[k]
                ));
            }
        }
    }
    std::fs::write(file, out)?;
    Ok(())
}

fn plot(file: &str, cases: &[Case]) -> Res {
    let root = BitMapBackend::new(file, (1800, 1500)).into_drawing_area();
    root.fill(&WHITE)?;
    let rows = root.split_evenly((VEHICLES.len() * 2, SOILS.len()));
    for (k, c) in cases.iter().enumerate() {
        let (vi, si) = (k / SOILS.len(), k % SOILS.len());
        let reference = c.report.soil.as_ref().and_then(|s| s.reference.as_ref());
        let ref_pts: Vec<(f64, f64, f64)> = reference
            .map(|r| {
                (0..r.shoe_x_m.left.len())
                    .map(|i| {
                        (
                            r.shoe_x_m.left[i],
                            r.shoe_sinkage_m.left[i],
                            r.shoe_pressure_pa.left[i],
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        let xs = c.left.iter().chain(&ref_pts).map(|p| p.0);
        let (x_lo, x_hi) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        for (row, (what, unit, scale, pick)) in [
            ("sinkage", "mm", 1e3, 1usize),
            ("pad pressure", "kPa", 1e-3, 2usize),
        ]
        .into_iter()
        .enumerate()
        {
            let get = |p: &(f64, f64, f64)| scale * if pick == 1 { p.1 } else { p.2 };
            let top = c.left.iter().chain(&ref_pts).map(get).fold(0.0, f64::max) * 1.1;
            let panel = &rows[(2 * vi + row) * SOILS.len() + si];
            let mut ch = ChartBuilder::on(panel)
                .caption(
                    format!("{} on {}: {what}, left track", c.vehicle, c.soil),
                    ("sans-serif", 16),
                )
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(x_lo - 0.1..x_hi + 0.1, 0.0..top.max(1e-9))?;
            ch.configure_mesh()
                .light_line_style(TRANSPARENT)
                .x_desc("x along the hull, m (front right)")
                .y_desc(format!("{what}, {unit}"))
                .draw()?;
            ch.draw_series(LineSeries::new(
                ref_pts.iter().map(|p| (p.0, get(p))),
                RED.stroke_width(2),
            ))?
            .label("2D reference")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 15, y)], RED.stroke_width(2)));
            ch.draw_series(
                c.left
                    .iter()
                    .map(|p| Circle::new((p.0, get(p)), 3, BLUE.filled())),
            )?
            .label("simulation (each shoe)")
            .legend(|(x, y)| Circle::new((x + 7, y), 3, BLUE.filled()));
            ch.configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}
