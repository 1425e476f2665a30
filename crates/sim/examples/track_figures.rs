//! Figures and tables of docs/track.md: settle the paper vehicle with its track, plot the settled
//! shoe positions (coloured by ground force) and the tension around the loop, and print the wheel
//! loads with and without the track beside the statics and Table 1.
//!
//! `cargo run -p tracksim-sim --example track_figures [OUT_DIR] [FONT.ttf]` (defaults `docs/img`,
//! DejaVu Sans).

mod common;

use plotters::prelude::*;
use tracksim_scene::InitialPose;
use tracksim_sim::{SimOptions, Simulation};

type Res = Result<(), Box<dyn std::error::Error>>;

fn main() -> Res {
    let out = common::figure_output()?;

    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/paper-7wheel-torsion.toml"
    );
    let mut scene = tracksim_scene::load(path)?;
    scene.settle.max_time_s = 3.0;
    let opts = SimOptions {
        initial_pose: Some(InitialPose::Statics),
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(&scene, &opts)?;
    let r = sim.settle(|_, _| {})?;
    let t = r.track.clone().ok_or("no track")?;

    // Shoe positions (left loop), world x–z, coloured by ground force.
    let shoes: Vec<(String, [f64; 3])> = sim
        .bodies()
        .filter(|b| b.name.starts_with("shoe_L"))
        .map(|b| {
            let p = b.pose.translation.vector;
            (b.name.to_string(), [p.x, p.y, p.z])
        })
        .collect();
    let wheels: Vec<[f64; 3]> = sim
        .bodies()
        .filter(|b| {
            b.name.starts_with("wheel_L")
                || b.name.starts_with("idler_L")
                || b.name.starts_with("sprocket_L")
                || b.name.starts_with("roller_L")
        })
        .map(|b| {
            let p = b.pose.translation.vector;
            [p.x, p.z, 0.0]
        })
        .collect();
    {
        let file = format!("{out}/track-shoes.png");
        let root = BitMapBackend::new(&file, (1200, 420)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut c = ChartBuilder::on(&root)
            .caption(
                "paper vehicle, left track settled: shoe centres (red: on the ground, size ∝ ground force)",
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(-3.6f64..4.0, -0.1f64..1.2)?;
        c.configure_mesh()
            .x_desc("world x, m")
            .y_desc("world z, m")
            .draw()?;
        c.draw_series(
            wheels
                .iter()
                .map(|p| Circle::new((p[0], p[1]), 3, BLACK.filled())),
        )?;
        let fmax = t
            .shoe_ground_force_n
            .left
            .iter()
            .copied()
            .fold(1.0, f64::max);
        c.draw_series(shoes.iter().enumerate().map(|(k, (_, p))| {
            let f = t.shoe_ground_force_n.left[k];
            let size = 2 + (10.0 * f / fmax) as i32;
            let col = if f > 100.0 { RED } else { BLUE };
            Circle::new((p[0], p[2]), size, col.filled())
        }))?;
        root.present()?;
    }
    plot_tension(&out, &t)?;

    // Loads: with the track, without it, the statics (bare and track-augmented), Table 1.
    let mut bare = scene.clone();
    bare.track = None;
    let mut sim0 = Simulation::new(&bare, &SimOptions::default())?;
    let r0 = sim0.settle(|_, _| {})?;
    let eq = sim.statics().ok_or("statics")?.clone();
    let teq = sim.track_statics().ok_or("track statics")?.clone();
    let table = scene.reference.clone().ok_or("table")?;
    println!(
        "| station | with track (L) | without track | statics (bare) | statics (on track, hull-borne track weight) | Table 1 measured L/R | Table 1 calculated |"
    );
    println!("|---|---|---|---|---|---|---|");
    for i in 0..7 {
        let row = &table.rows[i];
        println!(
            "| {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} / {:.0} | {:.0} |",
            i + 1,
            r.stations[i].load_n,
            r0.stations[i].load_n,
            eq.stations[i].load_n,
            teq.stations[i].load_n,
            row.left_n,
            row.right_n,
            row.calculated_n
        );
    }
    let side: f64 = r.stations[..7].iter().map(|s| s.load_n).sum();
    println!(
        "sum of the left wheel loads: with track {:.0} N, without {:.0} N; weight {:.0} N (with track), ground reaction {:.0} N; tensioner {:.0} N",
        side,
        r0.stations[..7].iter().map(|s| s.load_n).sum::<f64>(),
        r.weight_n,
        r.ground_reaction_n,
        t.tensioner_force_n.left
    );
    println!(
        "settle: settled {} {:.2} s sim, {} steps, {:.2} s wall; gap {:.3} mm; pen {:.3} mm; top strand {:.0} N vs balance {:.0} N",
        r.settled,
        r.settle_sim_s,
        r.steps,
        r.wall_s,
        1e3 * t.max_pin_gap_m,
        1e3 * t.max_penetration_m,
        t.idler_top_strand_tension_n.left,
        t.idler_balance_tension_n.left
    );
    Ok(())
}

/// The tension at each pin around the left loop, with the tensioner's balance.
fn plot_tension(out: &str, t: &tracksim_sim::TrackReport) -> Res {
    let file = format!("{out}/track-tension.png");
    let root = BitMapBackend::new(&file, (1200, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let tl = &t.tension_n.left;
    let tmax = tl.iter().copied().fold(0.0, f64::max) * 1.1;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!(
                "tension at each pin, left loop (pins 1–{} from the rear road wheel, forwards along the bottom run); tensioner {:.1} kN",
                tl.len(),
                t.tensioner_force_n.left / 1e3
            ),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..tl.len() as f64, 0f64..tmax / 1e3)?;
    c.configure_mesh()
        .x_desc("pin")
        .y_desc("tension, kN")
        .draw()?;
    c.draw_series(LineSeries::new(
        tl.iter()
            .enumerate()
            .map(|(j, v)| (j as f64 + 1.0, v / 1e3)),
        &BLUE,
    ))?;
    let k = t.idler_balance_tension_n.left;
    c.draw_series(LineSeries::new(
        [(0.0, k / 1e3), (tl.len() as f64, k / 1e3)],
        RED.stroke_width(1),
    ))?
    .label("tensioner balance (top strand)")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED));
    c.configure_series_labels().border_style(BLACK).draw()?;
    root.present()?;
    Ok(())
}
