//! `tracksim bench`: the time to a trusted static equilibrium, measured as users feel it — build the
//! world and settle it, repeated, medians reported — with 1 and 2 solver threads.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use tracksim_scene::Scene;
use tracksim_sim::{SettleReport, SimOptions, Simulation, core_round_trip_ns};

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
    #[arg(long, value_delimiter = ',', default_value = "1,2", value_parser = clap::value_parser!(u32).range(1..=i64::from(tracksim_scene::limits::MAX_THREADS)))]
    pub threads: Vec<u32>,
    /// Settle without the scenes' tracks.
    #[arg(long, conflicts_with = "track")]
    pub no_track: bool,
    /// Simulate the scenes' tracks (the default when a scene has one; kept for scripts).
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
    /// Median over the rounds of the 1-thread wall time over this one (present when 1 thread is
    /// among the counts measured): above 1, this count is faster.
    speedup_vs_1_thread: Option<f64>,
    /// Fastest and slowest over the rounds of [`core_round_trip_ns`], measured before each round,
    /// ns: how near the machine's two cores were while this scene ran (the same for every thread
    /// count of a scene).
    core_round_trip_ns_min: Option<f64>,
    core_round_trip_ns_max: Option<f64>,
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

/// One round's wall time and settle report for one thread count.
struct Sample {
    wall_s: f64,
    report: SettleReport,
}

fn settle_once(scene: &Scene, threads: u32) -> Result<Sample> {
    let options = SimOptions {
        threads: Some(threads),
        ..SimOptions::default()
    };
    let t0 = Instant::now();
    let mut sim = Simulation::new(scene, &options)
        .with_context(|| format!("{}: building", scene.source.path))?;
    let report = sim
        .settle(|_, _| {})
        .with_context(|| format!("{}: settling", scene.source.path))?;
    Ok(Sample {
        wall_s: t0.elapsed().as_secs_f64(),
        report,
    })
}

/// Runs one scene `repeats` rounds; each round settles it once at every thread count, in turn
/// (the order reversed every other round), so that every thread count sees the same minutes of a
/// shared machine and a burst of outside load cannot fall on one count alone. The speedup over
/// 1 thread is the median of the rounds' own ratios, a paired comparison.
fn bench_scene(scene: &Scene, threads: &[u32], repeats: usize) -> Result<Vec<BenchRun>> {
    let mut samples: Vec<Vec<Sample>> = threads.iter().map(|_| Vec::new()).collect();
    let mut round_trips_ns = Vec::with_capacity(repeats);
    for round in 0..repeats {
        round_trips_ns.extend(core_round_trip_ns());
        let order: Vec<usize> = if round % 2 == 0 {
            (0..threads.len()).collect()
        } else {
            (0..threads.len()).rev().collect()
        };
        for i in order {
            samples[i].push(settle_once(scene, threads[i])?);
        }
        // Progress: a round of a tracked scene takes seconds.
        let walls: Vec<String> = threads
            .iter()
            .zip(&samples)
            .map(|(n, s)| format!("{n} thread(s) {:.3} s", s[round].wall_s))
            .collect();
        eprintln!(
            "{} round {}/{repeats}: {}",
            scene.name,
            round + 1,
            walls.join(", ")
        );
    }
    let one_thread = threads.iter().position(|&t| t == 1);
    round_trips_ns.sort_by(f64::total_cmp);
    let (rt_min, rt_max) = (
        round_trips_ns.first().copied(),
        round_trips_ns.last().copied(),
    );
    let mut runs = Vec::with_capacity(threads.len());
    for (i, &n) in threads.iter().enumerate() {
        let mut walls: Vec<f64> = samples[i].iter().map(|s| s.wall_s).collect();
        let mut per_step: Vec<f64> = samples[i]
            .iter()
            .map(|s| 1e3 * s.wall_s / s.report.steps.max(1) as f64)
            .collect();
        let speedup_vs_1_thread = one_thread.map(|j| {
            let mut ratios: Vec<f64> = samples[j]
                .iter()
                .zip(&samples[i])
                .map(|(one, this)| one.wall_s / this.wall_s)
                .collect();
            median(&mut ratios)
        });
        let wall_median = median(&mut walls);
        eprintln!(
            "{} on {n} thread(s): {wall_median:.4} s median of {repeats}{}",
            scene.name,
            rt_min
                .zip(rt_max)
                .map_or_else(String::new, |(lo, hi)| format!(
                    " (cores' round trip {lo:.0}–{hi:.0} ns)"
                ))
        );
        let report = &samples[i].last().expect("at least one repeat").report;
        runs.push(BenchRun {
            scene: scene.name.clone(),
            threads: n,
            wall_s_median: wall_median,
            wall_s_min: walls[0],
            wall_s_max: walls[walls.len() - 1],
            speedup_vs_1_thread,
            core_round_trip_ns_min: rt_min,
            core_round_trip_ns_max: rt_max,
            initial_pose: report.initial_pose,
            steps: report.steps,
            settle_sim_s: report.settle_sim_s,
            step_ms_median: median(&mut per_step),
            real_time_factor: report.settle_sim_s / wall_median,
            bodies: report.bodies,
            repeats,
            settled: report.settled,
        });
    }
    Ok(runs)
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
        if a.no_track {
            scene.track = None;
        }
        runs.extend(bench_scene(&scene, &a.threads, a.repeats)?);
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
        "vs_1_thread",
        "core_rt_ns",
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
            r.speedup_vs_1_thread
                .map_or_else(|| "-".to_string(), |x| format!("{x:.2}x")),
            r.core_round_trip_ns_min
                .zip(r.core_round_trip_ns_max)
                .map_or_else(|| "-".to_string(), |(lo, hi)| format!("{lo:.0}-{hi:.0}")),
            r.settled.to_string(),
        ]);
    }
    print!("{}", t.render());
    Ok(())
}
