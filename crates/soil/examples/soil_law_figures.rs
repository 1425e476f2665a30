//! Draw the figures of `docs/soil.md`: the simulated plate test against Bekker's law, and the
//! dragged track plate's thrust against the Janosi–Hanamoto closed form.
//!
//! `cargo run -p tracksim-soil --example soil_law_figures [OUT_DIR] [FONT.ttf]` (defaults `docs/img`
//! and DejaVu Sans from `/usr/share/fonts`).

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use tracksim_soil::closed_form;
use tracksim_soil::experiments::{
    DragConfig, Phase, PlateTestConfig, TrackPlateConfig, drag_track_plate, plate_sinkage_test,
};
use tracksim_soil::named_soil;

type Res = Result<(), Box<dyn std::error::Error>>;

fn main() -> Res {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "docs/img".into());
    let font = args
        .next()
        .unwrap_or_else(|| "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into());
    let bytes: &'static [u8] = Box::leak(std::fs::read(&font)?.into_boxed_slice());
    register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| "bad font")?;
    std::fs::create_dir_all(&out)?;
    plate_figure(&format!("{out}/soil-plate-test.png"))?;
    thrust_figure(&format!("{out}/soil-janosi-thrust.png"))?;
    Ok(())
}

fn plate_figure(path: &str) -> Res {
    let soils = ["sandy_loam_lll_15", "clayey_soil_thai_38"];
    let widths = [0.05, 0.2];
    let root = BitMapBackend::new(path, (1100, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (panel, name) in panels.iter().zip(soils) {
        let soil = named_soil(name).ok_or("soil")?;
        let runs: Vec<_> = widths
            .iter()
            .map(|&b| plate_sinkage_test(&soil, &PlateTestConfig::new(b, 0.4, 0.05)))
            .collect();
        let p_max = runs
            .iter()
            .flat_map(|r| r.samples.iter().map(|s| s.pressure_pa))
            .fold(0.0, f64::max)
            / 1e3;
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("plate test, {name}"), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..52.0, 0.0..p_max * 1.08)?;
        chart
            .configure_mesh()
            .x_desc("sinkage z, mm")
            .y_desc("pressure p, kPa")
            .label_style(("sans-serif", 14))
            .draw()?;
        let colours = [BLUE, RED];
        for (r, colour) in runs.iter().zip(colours) {
            let b = r.plate_width_m;
            chart
                .draw_series(LineSeries::new(
                    (1..=100).map(|k| {
                        let z = 0.05 * k as f64 / 100.0;
                        (z * 1e3, closed_form::bekker_pressure_pa(&soil, b, z) / 1e3)
                    }),
                    colour.stroke_width(1),
                ))?
                .label(format!("Bekker (k_c/b + k_φ)·zⁿ, b = {b} m"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            chart
                .draw_series(
                    r.samples
                        .iter()
                        .enumerate()
                        .filter(|(k, s)| s.phase == Phase::Unload || k % 10 == 9)
                        .map(|(_, s)| {
                            Circle::new(
                                (s.sinkage_m * 1e3, s.pressure_pa / 1e3),
                                3,
                                colour.filled(),
                            )
                        }),
                )?
                .label(format!("grid, B × L = {b} × 0.4 m (load, unload)"))
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()?;
    }
    root.present()?;
    println!("wrote {path}");
    Ok(())
}

fn thrust_figure(path: &str) -> Res {
    let soils = [
        ("sandy_loam_lll_15", BLUE),
        ("clayey_soil_thai_38", RED),
        ("dry_sand", GREEN),
    ];
    let (b, l, p) = (0.3, 1.0, 40e3);
    let w = p * b * l;
    let root = BitMapBackend::new(path, (700, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("thrust of a {b} × {l} m plate at {} kPa", p / 1e3),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, 0.0..8.0)?;
    chart
        .configure_mesh()
        .x_desc("slip i")
        .y_desc("thrust F, kN")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (name, colour) in soils {
        let soil = named_soil(name).ok_or("soil")?;
        chart
            .draw_series(LineSeries::new(
                (1..=100).map(|k| {
                    let i = k as f64 / 100.0;
                    (i, closed_form::janosi_thrust_n(&soil, b, l, w, i) / 1e3)
                }),
                colour.stroke_width(1),
            ))?
            .label(format!("{name}: Janosi–Hanamoto closed form"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        let plate = TrackPlateConfig::new(b, l, w);
        let points: Vec<(f64, f64)> = [0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0]
            .iter()
            .map(|&i| {
                (
                    i,
                    drag_track_plate(&soil, &DragConfig::new(plate, i)).thrust_n / 1e3,
                )
            })
            .collect();
        chart
            .draw_series(points.iter().map(|&pt| Circle::new(pt, 4, colour.filled())))?
            .label(format!("{name}: grid, dragged plate"))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    root.present()?;
    println!("wrote {path}");
    Ok(())
}
