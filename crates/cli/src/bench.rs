//! `tracksim bench`: the time to a trusted static equilibrium, measured as users feel it — build the
//! world and settle it, repeated, medians reported — with 1 and 2 solver threads.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use tracksim_sim::{SimOptions, Simulation};

use crate::output::Table;
use crate::scenes;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Scene files.
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    /// Runs per scene and thread count; the median is reported.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Thread counts to measure.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<u32>,
    /// Settle without the scenes' tracks (the default for now).
    #[arg(long, conflicts_with = "track")]
    pub no_track: bool,
    /// Simulate the scenes' tracks too (from each scene's start pose; docs/track.md).
    #[arg(long)]
    pub track: bool,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// One scene at one thread count.
#[derive(Serialize)]
pub struct BenchRun {
    scene: String,
    threads: u32,
    /// Median wall time of building the world and settling it, s.
    wall_s_median: f64,
    /// Fastest and slowest of the repeats, s.
    wall_s_min: f64,
    wall_s_max: f64,
    /// The start pose the scene settles from: `drop` or `statics`.
    initial_pose: &'static str,
    steps: u64,
    settle_sim_s: f64,
    /// Median wall time per step, ms.
    step_ms_median: f64,
    /// Simulated seconds per wall second (median run).
    real_time_factor: f64,
    bodies: usize,
    repeats: usize,
    settled: bool,
}

#[derive(Serialize)]
struct BenchJson {
    runs: Vec<BenchRun>,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

pub fn bench(a: BenchArgs) -> Result<()> {
    if a.repeats == 0 {
        bail!("--repeats: must be at least 1");
    }
    if a.threads.contains(&0) {
        bail!("--threads: every thread count must be at least 1");
    }
    let mut runs = Vec::new();
    for path in &a.scenes {
        let mut scene = scenes::load(Some(path))?;
        if !a.track {
            scene.track = None;
        }
        for &threads in &a.threads {
            let options = SimOptions {
                threads: Some(threads),
                ..SimOptions::default()
            };
            let mut walls = Vec::with_capacity(a.repeats);
            let mut per_step = Vec::with_capacity(a.repeats);
            let mut last = None;
            for _ in 0..a.repeats {
                let t0 = Instant::now();
                let mut sim = Simulation::new(&scene, &options)
                    .with_context(|| format!("{}: building", scene.source.path))?;
                let report = sim
                    .settle(|_, _| {})
                    .with_context(|| format!("{}: settling", scene.source.path))?;
                let wall = t0.elapsed().as_secs_f64();
                walls.push(wall);
                per_step.push(1e3 * wall / report.steps.max(1) as f64);
                last = Some(report);
            }
            let report = last.expect("at least one repeat");
            let wall_median = median(&mut walls);
            eprintln!(
                "{} on {threads} thread(s): {wall_median:.4} s median of {}",
                scene.name, a.repeats
            );
            runs.push(BenchRun {
                scene: scene.name.clone(),
                threads,
                wall_s_median: wall_median,
                wall_s_min: walls[0],
                wall_s_max: walls[walls.len() - 1],
                initial_pose: report.initial_pose,
                steps: report.steps,
                settle_sim_s: report.settle_sim_s,
                step_ms_median: median(&mut per_step),
                real_time_factor: report.settle_sim_s / wall_median,
                bodies: report.bodies,
                repeats: a.repeats,
                settled: report.settled,
            });
        }
    }
    if a.json {
        let mut out = std::io::stdout().lock();
        serde_json::to_writer_pretty(&mut out, &BenchJson { runs })?;
        use std::io::Write;
        writeln!(out)?;
        return Ok(());
    }
    let mut t = Table::new(&[
        "scene",
        "threads",
        "bodies",
        "start",
        "steps",
        "sim_s",
        "wall_s_median",
        "step_ms",
        "real_time_x",
        "settled",
    ]);
    for r in &runs {
        t.row(vec![
            r.scene.clone(),
            r.threads.to_string(),
            r.bodies.to_string(),
            r.initial_pose.to_string(),
            r.steps.to_string(),
            format!("{:.3}", r.settle_sim_s),
            format!("{:.4}", r.wall_s_median),
            format!("{:.3}", r.step_ms_median),
            format!("{:.1}", r.real_time_factor),
            r.settled.to_string(),
        ]);
    }
    print!("{}", t.render());
    Ok(())
}
