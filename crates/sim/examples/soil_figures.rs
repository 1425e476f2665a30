//! Figure of docs/soil.md ("Coupled to the vehicle"): the paper vehicle settled on its bare road
//! wheels on each of the three issue soils; the rut profile along the left wheel line (sinkage of
//! the nodes under the wheel centres' y, against x), one curve per soil, with the closed-form
//! sinkage of a rigid wheel at rest (Bekker's wheel with `W/2` on each half of its arc) under the
//! mean wheel load as a dashed level. Prints each wheel's sinkage against that closed form.
//!
//! `cargo run --release -p tracksim-sim --example soil_figures [OUT_DIR] [FONT.ttf]` (defaults
//! `docs/img`, DejaVu Sans).

mod common;

use plotters::prelude::*;
use tracksim_scene::{InitialPose, SoilPatch, soil::named_soil};
use tracksim_sim::{SimOptions, Simulation};

type Res = Result<(), Box<dyn std::error::Error>>;

const SOILS: [&str; 3] = ["sandy_loam_lll_15", "dry_sand", "clayey_soil_thai_38"];

fn main() -> Res {
    let out = common::figure_output()?;

    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let mut curves = Vec::new();
    for soil in SOILS {
        let mut scene = tracksim_scene::load(path)?;
        scene.track = None;
        scene.solver.dt_s = 1.0 / 240.0;
        scene.terrain.soil_patches = vec![SoilPatch {
            soil: named_soil(soil).ok_or("soil")?,
            x_min_m: -5.0,
            x_max_m: 5.0,
            y_min_m: -2.5,
            y_max_m: 2.5,
            node_spacing_m: 0.05,
        }];
        let opts = SimOptions {
            initial_pose: Some(InitialPose::Statics),
            ..SimOptions::default()
        };
        let mut sim = Simulation::new(&scene, &opts)?;
        let r = sim.settle(|_, _| {})?;
        let s = r.soil.clone().ok_or("no soil report")?;
        let grid = &sim.soil().ok_or("no soil")?.grids()[0];
        let y = scene.vehicle.stations[0].wheel_y_m;
        let iy = grid.node_at(0.0, y).ok_or("wheel line off the grid")? / grid.nx();
        let sink = grid.sinkage_map();
        let profile: Vec<(f64, f64)> = (0..grid.nx())
            .map(|ix| {
                let i = iy * grid.nx() + ix;
                (grid.node_xy(i).0, -1e3 * sink[i])
            })
            .collect();
        let load = r.stations.iter().map(|s| s.load_n).sum::<f64>() / r.stations.len() as f64;
        let w = &scene.vehicle.stations[0].wheel;
        let soil_p = &scene.terrain.soil_patches[0].soil;
        // A wheel at rest is carried by both halves of its arc; Wong's formula is for the front
        // half of a rolling wheel: at rest each half takes W/2.
        let z_static = |q: f64| {
            tracksim_soil::closed_form::rigid_wheel_sinkage_m(
                soil_p,
                w.width_m,
                2.0 * w.radius_m,
                0.5 * q,
            )
        };
        let z_wheel = z_static(load);
        let soil_c = sim.soil().ok_or("no soil")?;
        let mut dev: f64 = 0.0;
        for (st, (name, b)) in r.stations.iter().zip(soil_c.body_states()) {
            let zc = z_static(st.load_n);
            dev = dev.max((b.max_sinkage_m / zc - 1.0).abs());
            println!(
                "  {name}: load {:.0} N, max sinkage {:.1} mm, static rigid wheel {:.1} mm ({:+.1} %)",
                st.load_n,
                1e3 * b.max_sinkage_m,
                1e3 * zc,
                100.0 * (b.max_sinkage_m / zc - 1.0)
            );
        }
        println!(
            "  largest deviation from the static rigid wheel: {:.1} %",
            100.0 * dev
        );
        println!(
            "{soil}: settled {} at {:.2} s; sinkage max {:.1} mm, mean {:.1} mm; static rigid wheel {:.1} mm at the mean {:.0} N; peak {:.0} kPa; reaction/weight − 1 = {:+.2e}",
            r.settled,
            r.settle_sim_s,
            1e3 * s.max_sinkage_m,
            1e3 * s.mean_sinkage_m,
            1e3 * z_wheel,
            load,
            1e-3 * s.peak_pressure_pa,
            s.normal_force_n / r.weight_n - 1.0
        );
        curves.push((soil, profile, z_wheel));
    }

    let file = format!("{out}/soil-wheel-ruts.png");
    let root = BitMapBackend::new(&file, (1000, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let zmin = curves
        .iter()
        .flat_map(|c| c.1.iter().map(|p| p.1))
        .fold(0.0, f64::min)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Paper vehicle on bare road wheels: rut under the left wheel line",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-3.0..3.5, zmin..10.0)?;
    chart
        .configure_mesh()
        .x_desc("x (m, forward)")
        .y_desc("surface (mm)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (k, (soil, profile, z_wheel)) in curves.iter().enumerate() {
        let c: RGBColor = match k {
            0 => BLUE,
            1 => RED,
            _ => RGBColor(0, 140, 0),
        };
        chart
            .draw_series(LineSeries::new(profile.iter().copied(), c.stroke_width(2)))?
            .label(*soil)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        let level = -1e3 * z_wheel;
        chart.draw_series(DashedLineSeries::new(
            [(-3.0, level), (3.5, level)],
            6,
            4,
            c.stroke_width(1),
        ))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    println!("wrote {file}");
    Ok(())
}
