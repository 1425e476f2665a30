//! Two threads against one on the tracked reference scenes, against how near the machine's two
//! cores were (docs/simulation.md, "Two threads against one"; docs/img/threads.png).
//!
//! Each round settles each scene once on 1 thread and once on 2 (the order swapped every other
//! round), each settle just after a reading of [`tracksim_sim::core_round_trip_ns`]. The figure puts
//! every 2-thread settle at its reading, its wall time over the median of the scene's 1-thread
//! settles.
//!
//! `cargo run --release -p tracksim-sim --example threads [OUT_DIR] [FONT.ttf]` (defaults
//! `docs/img`, DejaVu Sans). Environment: `ROUNDS` (12); `CSV` where the numbers go
//! (`/tmp/threads.csv`); `PLOT_ONLY=1` redraws the figure from `CSV` without measuring.

mod common;

use common::median;

use std::fmt::Write as _;
use std::time::Instant;

use plotters::prelude::*;
use tracksim_sim::{SimOptions, Simulation, core_round_trip_ns};

type Res<T = ()> = Result<T, Box<dyn std::error::Error>>;

const SCENES: [&str; 3] = [
    "paper-7wheel-torsion",
    "heavy-6wheel-hybrid",
    "m113-double-pin",
];

/// One settle.
struct Run {
    scene: String,
    round: usize,
    threads: u32,
    round_trip_ns: f64,
    wall_s: f64,
}

fn measure(rounds: usize) -> Res<Vec<Run>> {
    let mut runs = Vec::new();
    for name in SCENES {
        let path = format!("{}/../../scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let scene = tracksim_scene::load(&path)?;
        for round in 0..rounds {
            let order: [u32; 2] = if round % 2 == 0 { [1, 2] } else { [2, 1] };
            for threads in order {
                let round_trip_ns = core_round_trip_ns().ok_or("one core: nothing to compare")?;
                let options = SimOptions {
                    threads: Some(threads),
                    ..SimOptions::default()
                };
                let t0 = Instant::now();
                let report = Simulation::new(&scene, &options)?.settle(|_, _| {})?;
                let wall_s = t0.elapsed().as_secs_f64();
                if !report.settled {
                    return Err(format!("{name} did not settle").into());
                }
                eprintln!(
                    "{name} round {round} on {threads} thread(s): {wall_s:.3} s after a {round_trip_ns:.0} ns round trip"
                );
                runs.push(Run {
                    scene: name.into(),
                    round,
                    threads,
                    round_trip_ns,
                    wall_s,
                });
            }
        }
    }
    Ok(runs)
}

fn write_csv(runs: &[Run], file: &str) -> Res {
    let mut s = String::from("scene,round,threads,round_trip_ns,wall_s\n");
    for r in runs {
        writeln!(
            s,
            "{},{},{},{:.1},{:.5}",
            r.scene, r.round, r.threads, r.round_trip_ns, r.wall_s
        )?;
    }
    std::fs::write(file, s)?;
    Ok(())
}

fn read_csv(file: &str) -> Res<Vec<Run>> {
    let text = std::fs::read_to_string(file)?;
    let mut runs = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 5 {
            return Err(format!("{file}: bad line {line:?}").into());
        }
        runs.push(Run {
            scene: f[0].into(),
            round: f[1].parse()?,
            threads: f[2].parse()?,
            round_trip_ns: f[3].parse()?,
            wall_s: f[4].parse()?,
        });
    }
    Ok(runs)
}

/// Per scene: the 2-thread settles as (round trip ns, wall over the 1-thread median).
fn ratios(runs: &[Run], scene: &str) -> Vec<(f64, f64)> {
    let one: Vec<f64> = runs
        .iter()
        .filter(|r| r.scene == scene && r.threads == 1)
        .map(|r| r.wall_s)
        .collect();
    let one = median(&one);
    runs.iter()
        .filter(|r| r.scene == scene && r.threads == 2)
        .map(|r| (r.round_trip_ns, r.wall_s / one))
        .collect()
}

/// The median over the rounds of each round's own 1-thread over 2-thread wall time.
fn paired_speedup(runs: &[Run], scene: &str) -> f64 {
    let wall = |round, threads| {
        runs.iter()
            .find(|r| r.scene == scene && r.round == round && r.threads == threads)
            .map(|r| r.wall_s)
    };
    let mut rounds: Vec<usize> = runs
        .iter()
        .filter(|r| r.scene == scene)
        .map(|r| r.round)
        .collect();
    rounds.sort_unstable();
    rounds.dedup();
    let ratios: Vec<f64> = rounds
        .into_iter()
        .filter_map(|k| Some(wall(k, 1)? / wall(k, 2)?))
        .collect();
    median(&ratios)
}

fn plot(runs: &[Run], file: &str) -> Res {
    let root = BitMapBackend::new(file, (1000, 620)).into_drawing_area();
    root.fill(&WHITE)?;
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(230, 120, 20),
        RGBColor(40, 150, 60),
    ];
    let all: Vec<(f64, f64)> = SCENES.iter().flat_map(|s| ratios(runs, s)).collect();
    let x_max = all.iter().map(|p| p.0).fold(100.0, f64::max) * 1.3;
    let x_min = all.iter().map(|p| p.0).fold(x_max, f64::min) * 0.7;
    let y_max = all.iter().map(|p| p.1).fold(1.2, f64::max) * 1.05;
    let y_min = all.iter().map(|p| p.1).fold(0.7, f64::min) * 0.95;
    let mut c = ChartBuilder::on(&root)
        .caption(
            "2 threads against 1: wall time to settle, against the cores' round trip just before",
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((x_min..x_max).log_scale(), y_min..y_max)?;
    c.configure_mesh()
        .x_desc("round trip between the two cores before the 2-thread settle, ns (log)")
        .y_desc("2-thread wall / median 1-thread wall (under 1: faster)")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.2}"))
        .draw()?;
    c.draw_series(LineSeries::new(
        [(x_min, 1.0), (x_max, 1.0)],
        BLACK.mix(0.6).stroke_width(1),
    ))?
    .label("as fast as 1 thread")
    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.6)));
    for (scene, col) in SCENES.iter().zip(colours) {
        let pts = ratios(runs, scene);
        let won = pts.iter().filter(|p| p.1 < 1.0).count();
        c.draw_series(
            pts.iter()
                .map(|p| Circle::new(*p, 5, ShapeStyle::from(col).filled())),
        )?
        .label(format!(
            "{scene}: faster in {won} of {}, paired median speedup {:.2}x",
            pts.len(),
            paired_speedup(runs, scene)
        ))
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, ShapeStyle::from(col).filled()));
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() -> Res {
    let out = common::figure_output()?;
    let csv = std::env::var("CSV").unwrap_or_else(|_| "/tmp/threads.csv".into());
    let runs = if std::env::var("PLOT_ONLY").is_ok_and(|v| v == "1") {
        read_csv(&csv)?
    } else {
        let rounds = match std::env::var("ROUNDS") {
            Ok(v) => v.parse().map_err(|e| format!("ROUNDS={v}: {e}"))?,
            Err(_) => 12,
        };
        let runs = measure(rounds)?;
        write_csv(&runs, &csv)?;
        runs
    };
    for scene in SCENES {
        let pts = ratios(&runs, scene);
        println!(
            "{scene}: 2 threads faster in {} of {} settles; paired median speedup {:.3}x",
            pts.iter().filter(|p| p.1 < 1.0).count(),
            pts.len(),
            paired_speedup(&runs, scene)
        );
    }
    let file = format!("{out}/threads.png");
    plot(&runs, &file)?;
    println!("wrote {file} and {csv}");
    Ok(())
}
