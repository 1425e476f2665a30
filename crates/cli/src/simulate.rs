//! `settle` and `run`: a scene settled in the multibody simulation, against its analytic statics and
//! its own expectations.

use anyhow::{Context, Result};
use serde::Serialize;
use tracksim_scene::{InitialPose, Scene};
use tracksim_sim::{Diagnostics, HullPoseReport, SettleReport, SimOptions, Simulation};
use tracksim_statics::Equilibrium;

use crate::expect::{self, Verdict};
use crate::output::{Table, pct};
use crate::progress::Progress;

/// How to run a scene, from the command line.
#[derive(Clone, Debug, Default)]
pub struct RunChoices {
    /// Worker threads (None: the scene's).
    pub threads: Option<u32>,
    /// Start from the analytic equilibrium.
    pub from_statics: bool,
    /// Start from a drop.
    pub from_drop: bool,
    /// Without the scene's track (`--no-track`): a `[drive]` section is then skipped.
    pub no_track: bool,
    /// No progress output.
    pub quiet: bool,
    /// Record the run to this MCAP file (else the scene's `outputs.mcap`, if any).
    pub mcap: Option<std::path::PathBuf>,
}

/// Set by SIGINT (Ctrl-C) or SIGTERM (a scheduler's stop, `kill`): the run stops at the next step
/// and finishes what it writes.
pub static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The signal that set [`INTERRUPTED`] (0 while none came): the exit code is 128 + it.
pub static STOP_SIGNAL: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

/// Route SIGINT and SIGTERM to [`INTERRUPTED`] (once per process). A second one ends the process
/// at once, by the signal's default action.
pub fn catch_ctrl_c() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    use std::sync::atomic::{AtomicBool, Ordering};
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let armed = std::sync::Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM] {
            // If a handler cannot be installed the default (immediate exit) stays: no worse than
            // before. The conditional default first: it acts only once `armed` is set.
            let _ = signal_hook::flag::register_conditional_default(sig, armed.clone());
            let _ = signal_hook::flag::register(sig, armed.clone());
            // SAFETY: the action only stores to atomics, which is async-signal-safe.
            let _ = unsafe {
                signal_hook::low_level::register(sig, move || {
                    STOP_SIGNAL.store(sig, Ordering::SeqCst);
                    INTERRUPTED.store(true, Ordering::SeqCst);
                })
            };
        }
    });
}

/// A settled scene, with its analytic statics and its expectations checked.
pub struct SimRun {
    /// The simulation's report.
    pub report: SettleReport,
    /// The analytic equilibrium (None when it has none).
    pub statics: Option<Equilibrium>,
    /// The scene's expectations.
    pub verdicts: Vec<Verdict>,
    /// The drive-over after settling, when the scene has a `[drive]` and the track was simulated.
    pub drive: Option<tracksim_sim::DriveReport>,
}

impl SimRun {
    /// True when every expectation holds.
    pub fn passed(&self) -> bool {
        self.verdicts.iter().all(|v| v.pass)
    }

    /// An error saying why, when the vehicle did not settle or its verification failed (the
    /// criteria that did not hold, and where).
    pub fn settled_or_error(&self, scene: &Scene) -> Result<()> {
        let r = &self.report;
        if r.settled {
            return Ok(());
        }
        let when = if r.verification.is_some() {
            "it met the settle criteria, but its verification at the physical settings failed"
                .to_string()
        } else {
            format!(
                "not within settle.max_time_s = {} s",
                scene.settle.max_time_s
            )
        };
        anyhow::bail!(
            "{}: the vehicle did not settle ({when}): {}",
            scene.source.path,
            r.not_settled_because.join("; ")
        )
    }
}

/// What watches a run's steps: the progress output, the recording and Ctrl-C.
struct RunObserver<'a> {
    progress: Progress,
    /// How a step's position (simulated time or distance) shows: [`Progress::update`] or
    /// [`Progress::update_distance`].
    show: fn(&mut Progress, f64, f64),
    recorder: &'a mut Option<tracksim_record::Recorder>,
    record_error: Option<tracksim_record::RecordError>,
}

impl<'a> RunObserver<'a> {
    fn new(
        progress: Progress,
        show: fn(&mut Progress, f64, f64),
        recorder: &'a mut Option<tracksim_record::Recorder>,
    ) -> RunObserver<'a> {
        RunObserver {
            progress,
            show,
            recorder,
            record_error: None,
        }
    }

    /// One step done, at `position`, `fraction` of the run: show it and record it; false stops
    /// the run (a recording error, Ctrl-C).
    fn step(&mut self, sim: &Simulation, position: f64, fraction: f64) -> bool {
        (self.show)(&mut self.progress, position, fraction);
        if let Some(r) = self.recorder.as_mut()
            && let Err(e) = r.record(sim)
        {
            self.record_error = Some(e);
            return false;
        }
        !INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst)
    }

    /// The run is over: clear the progress; the recording's error, if there was one.
    fn end(mut self, scene: &Scene) -> Result<()> {
        self.progress.finish();
        match self.record_error {
            Some(e) => {
                Err(anyhow::Error::from(e).context(format!("{}: recording", scene.source.path)))
            }
            None => Ok(()),
        }
    }
}

/// A run stopped by `e` (Ctrl-C or an error): finish its recording, if any, with what was
/// simulated, marked interrupted or failed.
fn finish_stopped(
    recorder: Option<tracksim_record::Recorder>,
    sim: &Simulation,
    e: &tracksim_sim::SimError,
) -> Result<()> {
    if let Some(mut r) = recorder {
        r.record_now(sim)?;
        let status = if matches!(e, tracksim_sim::SimError::Interrupted { .. }) {
            tracksim_record::RunStatus::Interrupted
        } else {
            tracksim_record::RunStatus::Failed(e.to_string())
        };
        let path = r.finish_with(status, &serde_json::Value::Null)?;
        eprintln!(
            "wrote {} (what was simulated until the run stopped)",
            path.display()
        );
    }
    Ok(())
}

/// Settle one scene, recording it when asked.
pub fn settle_scene(scene: &Scene, choices: &RunChoices) -> Result<SimRun> {
    let mut scene = scene.clone();
    if scene.drive.is_some() && choices.no_track && !choices.quiet {
        eprintln!(
            "{}: --no-track: settling only, without the scene's [drive] (the drive-over needs the track)",
            scene.source.path
        );
    }
    if choices.no_track {
        scene.track = None;
    }
    let scene = &scene;
    let options = SimOptions {
        initial_pose: if choices.from_statics {
            Some(InitialPose::Statics)
        } else if choices.from_drop {
            Some(InitialPose::Drop)
        } else {
            None
        },
        threads: choices.threads,
        ..SimOptions::default()
    };
    let mut sim = Simulation::new(scene, &options)
        .with_context(|| format!("{}: building the simulation", scene.source.path))?;
    let statics = analytic_statics(scene);
    let mcap = choices
        .mcap
        .clone()
        .or_else(|| scene.outputs.mcap.as_ref().map(std::path::PathBuf::from));
    let mut recorder = match &mcap {
        Some(path) => {
            let options = tracksim_record::RecorderOptions::from_scene(scene);
            let mut r =
                tracksim_record::Recorder::create(path, scene, options).with_context(|| {
                    format!("{}: recording to {}", scene.source.path, path.display())
                })?;
            // Each station's `statics_load_n`: the loads the settle JSON compares with.
            if let Some(eq) = &statics {
                r.set_statics_loads(eq.stations.iter().map(|s| s.load_n).collect())?;
            }
            r.record(&sim)?;
            Some(r)
        }
        None => None,
    };
    let progress = Progress::new(&scene.name, choices.quiet);
    let mut observer = RunObserver::new(progress, Progress::update, &mut recorder);
    let result = sim.settle_observed(|sim, t, fraction| observer.step(sim, t, fraction));
    observer.end(scene)?;
    let report = match result {
        Ok(report) => report,
        Err(e) => {
            finish_stopped(recorder, &sim, &e)?;
            return Err(anyhow::Error::from(e).context(format!("{}: settling", scene.source.path)));
        }
    };
    let drive = match (&scene.drive, sim.has_track()) {
        (Some(d), true) => {
            if !report.settled {
                if let Some(r) = recorder {
                    let path = r.finish_with(
                        tracksim_record::RunStatus::Failed("did not settle".into()),
                        &serde_json::Value::Null,
                    )?;
                    eprintln!("wrote {} (the settle only)", path.display());
                }
                anyhow::bail!(
                    "{}: the vehicle did not settle within settle.max_time_s = {} s: no drive-over from an unsettled start",
                    scene.source.path,
                    scene.settle.max_time_s
                );
            }
            let label = format!("{} drive {:.1} m", scene.name, d.distance_m);
            let progress = Progress::new(&label, choices.quiet);
            let mut observer = RunObserver::new(progress, Progress::update_distance, &mut recorder);
            let result = sim.drive(d, |sim, distance, fraction| {
                observer.step(sim, distance, fraction)
            });
            observer.end(scene)?;
            match result {
                Ok(r) => Some(r),
                Err(e) => {
                    finish_stopped(recorder, &sim, &e)?;
                    return Err(anyhow::Error::from(e)
                        .context(format!("{}: driving over the pad", scene.source.path)));
                }
            }
        }
        _ => None,
    };
    let verdicts = expect::evaluate(scene, &report, statics.as_ref());
    let run = SimRun {
        report,
        statics,
        verdicts,
        drive,
    };
    if let Some(mut r) = recorder {
        r.record_now(&sim)?;
        let path = r.finish(&settle_json(scene, &run))?;
        if !choices.quiet {
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(run)
}

/// The analytic answer of the model simulated, which the settle JSON (`analytic_load_n`), the
/// table, the expectations and the recording (`statics_load_n`) compare with: the statics with
/// the track when the track runs (their `load_n` is `load_with_track_n`), else the bare statics;
/// on soil the same, on rigid ground. None when the statics have no answer for the scene.
pub fn analytic_statics(scene: &Scene) -> Option<Equilibrium> {
    tracksim_statics::solve_model(&scene.vehicle, scene.track.as_ref()).ok()
}

/// `settle --json`: a contract read by other tools. Keys may be added, never removed.
#[derive(Serialize)]
pub struct SettleJson {
    scene: String,
    scene_file: String,
    settled: bool,
    /// The settle criteria (or the verification limits) that did not hold, in words.
    not_settled_because: Vec<String>,
    initial_pose: &'static str,
    settle_sim_s: f64,
    wall_s: f64,
    steps: u64,
    dt_s: f64,
    bodies: usize,
    joints: usize,
    threads: u32,
    weight_n: f64,
    ground_reaction_n: f64,
    hull: HullPoseReport,
    /// What `analytic_*` come from: `"statics_with_track"` when the track ran, else `"statics"`.
    analytic_model: &'static str,
    analytic_hull: Option<AnalyticHullJson>,
    stations: Vec<SettleStationJson>,
    diagnostics: Diagnostics,
    /// The track's own results (null without a track).
    track: Option<tracksim_sim::TrackReport>,
    /// The soil's results (null without soil patches).
    soil: Option<tracksim_sim::SoilReport>,
    /// What moved while the settled vehicle was held at its physical settings (null when it did
    /// not settle).
    verification: Option<tracksim_sim::VerificationReport>,
    /// The drive-over after settling (null without a `[drive]` or without the track).
    drive: Option<tracksim_sim::DriveReport>,
    expectations: Vec<Verdict>,
}

#[derive(Serialize)]
struct AnalyticHullJson {
    pitch_deg: f64,
    roll_deg: f64,
    heave_m: f64,
    clearance_m: f64,
}

#[derive(Serialize)]
struct SettleStationJson {
    side: &'static str,
    index: usize,
    beta_deg: f64,
    load_n: f64,
    spring_torque_nm: f64,
    analytic_load_n: Option<f64>,
    analytic_beta_deg: Option<f64>,
    load_error_rel: Option<f64>,
}

/// The JSON of a settled scene.
pub fn settle_json(scene: &Scene, run: &SimRun) -> SettleJson {
    let r = &run.report;
    SettleJson {
        scene: scene.name.clone(),
        scene_file: scene.source.path.clone(),
        settled: r.settled,
        not_settled_because: r.not_settled_because.clone(),
        initial_pose: r.initial_pose,
        settle_sim_s: r.settle_sim_s,
        wall_s: r.wall_s,
        steps: r.steps,
        dt_s: r.dt_s,
        bodies: r.bodies,
        joints: r.joints,
        threads: r.threads,
        weight_n: r.weight_n,
        ground_reaction_n: r.ground_reaction_n,
        hull: r.hull.clone(),
        analytic_model: if r.track.is_some() {
            "statics_with_track"
        } else {
            "statics"
        },
        analytic_hull: run.statics.as_ref().map(|eq| AnalyticHullJson {
            pitch_deg: eq.pose.pitch_rad.to_degrees(),
            roll_deg: eq.pose.roll_rad.to_degrees(),
            heave_m: eq.hull_cg_height_m,
            clearance_m: eq.pose.clearance_m,
        }),
        stations: r
            .stations
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let a = run.statics.as_ref().map(|eq| &eq.stations[i]);
                SettleStationJson {
                    side: s.side,
                    index: s.index,
                    beta_deg: s.beta_deg,
                    load_n: s.load_n,
                    spring_torque_nm: s.spring_torque_nm,
                    analytic_load_n: a.map(|a| a.load_n),
                    analytic_beta_deg: a.map(|a| a.beta_rad.to_degrees()),
                    load_error_rel: a.map(|a| (s.load_n - a.load_n) / a.load_n),
                }
            })
            .collect(),
        diagnostics: r.diagnostics.clone(),
        track: r.track.clone(),
        soil: r.soil.clone(),
        verification: r.verification.clone(),
        drive: run.drive.clone(),
        expectations: run.verdicts.clone(),
    }
}

/// The readable summary of a settled scene.
pub fn settle_table(scene: &Scene, run: &SimRun) -> String {
    let r = &run.report;
    let mut out = format!(
        "scene {} ({}), {} bodies, {} joints, {} thread(s), start: {}\n",
        scene.name, scene.source.path, r.bodies, r.joints, r.threads, r.initial_pose
    );
    let analytic = if r.track.is_some() {
        "statics with the track"
    } else {
        "statics"
    };
    // The reference's measured wheel loads (Table 1's left and right columns), side by side.
    let measured = |side: &str, index: usize| {
        let row = scene
            .reference
            .as_ref()?
            .rows
            .iter()
            .find(|r| r.station == index)?;
        Some(if side == "left" {
            row.left_n
        } else {
            row.right_n
        })
    };
    let mut head = vec![
        "station",
        "beta_deg",
        "load_N",
        "analytic_N",
        "diff_%",
        "torque_Nm",
    ];
    if scene.reference.is_some() {
        head.extend(["measured_N", "vs_measured_%"]);
    }
    let mut t = Table::new(&head);
    for (i, s) in r.stations.iter().enumerate() {
        let a = run.statics.as_ref().map(|eq| eq.stations[i].load_n);
        let mut row = vec![
            s.label.clone(),
            format!("{:.3}", s.beta_deg),
            format!("{:.1}", s.load_n),
            a.map_or("-".into(), |a| format!("{a:.1}")),
            a.map_or("-".into(), |a| pct(s.load_n, a)),
            format!("{:.0}", s.spring_torque_nm),
        ];
        if scene.reference.is_some() {
            let m = measured(s.side, s.index);
            row.push(m.map_or("-".into(), |m| format!("{m:.0}")));
            row.push(m.map_or("-".into(), |m| pct(s.load_n, m)));
        }
        t.row(row);
    }
    out.push_str(&format!(
        "analytic: the {analytic}{}\n",
        scene
            .reference
            .as_ref()
            .map_or(String::new(), |r| format!("; measured: {}", r.source))
    ));
    out.push_str(&t.render());
    out.push_str(&format!(
        "hull: pitch {:+.4}°, roll {:+.4}°, CG height {:.4} m, clearance {:.4} m",
        r.hull.pitch_deg, r.hull.roll_deg, r.hull.heave_m, r.hull.clearance_m
    ));
    if let Some(eq) = &run.statics {
        out.push_str(&format!(
            " (analytic: pitch {:+.4}°, roll {:+.4}°, CG height {:.4} m)",
            eq.pose.pitch_rad.to_degrees(),
            eq.pose.roll_rad.to_degrees(),
            eq.hull_cg_height_m
        ));
    }
    out.push_str(&format!(
        "\nground reaction {:.1} N for a weight of {:.1} N ({})\n",
        r.ground_reaction_n,
        r.weight_n,
        pct(r.ground_reaction_n, r.weight_n)
    ));
    out.push_str(&format!(
        "{} after {:.3} s simulated, {} steps of {:.4} s, {:.3} s wall\n",
        if r.settled { "settled" } else { "NOT settled" },
        r.settle_sim_s,
        r.steps,
        r.dt_s,
        r.wall_s
    ));
    for why in &r.not_settled_because {
        out.push_str(&format!("  not settled: {why}\n"));
    }
    if let Some(v) = &r.verification {
        out.push_str(&verification_line(v));
    }
    if let Some(s) = &r.soil {
        out.push_str(&soil_lines(s));
    }
    out.push_str(&format!(
        "diagnostics: spring law {:.1e}, hull speed {:.1e} m/s, load drift {:.1e}\n",
        r.diagnostics.max_spring_law_error_rel,
        r.diagnostics.max_hull_speed_mps,
        r.diagnostics.load_drift_rel
    ));
    if let Some(d) = &run.drive {
        out.push_str(&format!(
            "drive-over: {:.3} m in {:.2} s simulated ({} steps, {:.1} s wall) at {:.4} m/s mean ({:.4} m/s commanded), largest pin gap {:.2} mm\n",
            d.distance_m,
            d.drive_sim_s,
            d.steps,
            d.wall_s,
            d.mean_speed_mps,
            d.speed_mps,
            d.max_pin_gap_m * 1e3
        ));
    }
    out
}

/// What the verification measured, in one line.
fn verification_line(v: &tracksim_sim::VerificationReport) -> String {
    let mut line = format!(
        "verified at the physical settings over {:.2} s: loads moved {:.3} % (wheel {}), hull {:.3} mm",
        v.hold_s,
        100.0 * v.load_change_rel,
        v.load_change_station,
        1e3 * v.hull_drift_m
    );
    if let (Some(t), Some(s), Some(g)) = (v.tension_change_rel, v.max_shoe_drift_m, v.max_pin_gap_m)
    {
        line.push_str(&format!(
            ", tensions {:.3} %, shoes {:.3} mm, pins ≤ {:.3} mm",
            100.0 * t,
            1e3 * s,
            1e3 * g
        ));
    }
    line.push_str(if v.passed { ": passed\n" } else { ": FAILED\n" });
    line
}

/// The soil summary of a settled scene (per shoe with a track, per wheel without).
fn soil_lines(s: &tracksim_sim::SoilReport) -> String {
    let mut out = format!(
        "soil {}: sinkage max {:.1} mm, mean {:.1} mm",
        s.name,
        1e3 * s.max_sinkage_m,
        1e3 * s.mean_sinkage_m
    );
    if let Some(z0) = s.uniform_track_sinkage_m {
        out.push_str(&format!(
            " (uniform track z0 {:.1} mm over l = {:.3} m: {})",
            1e3 * z0,
            s.track_contact_length_m.unwrap_or(0.0),
            pct(s.mean_sinkage_m, z0)
        ));
    }
    out.push_str(&format!(
        "; rut {:.1} mm; pressure peak {:.1} kPa, mean {:.1} kPa",
        1e3 * s.max_rut_depth_m,
        1e-3 * s.peak_pressure_pa,
        1e-3 * s.mean_pressure_pa
    ));
    if let Some(mmp) = s.rowland_mmp_pa {
        out.push_str(&format!(", Rowland MMP {:.1} kPa", 1e-3 * mmp));
    }
    out.push_str(&format!(
        "; soil reaction {:.1} N over {:.3} m²; {:.1} % of it on nodes below their memory (memory excess {:.1} %)\n",
        s.normal_force_n,
        s.contact_area_m2,
        100.0 * s.unloading_load_fraction,
        100.0 * s.memory_excess_rel
    ));
    if let (Some(r), Some(v)) = (&s.reference, &s.vs_reference) {
        out.push_str(&format!(
            "against the 2D reference (mean sinkage {:.1} mm, max pad pressure {:.1} kPa, hull {:.1} mm lower than on rigid ground): mean sinkage {:+.1} %, shoes RMS {:.1} % of the mean over {} shoes, max pad pressure {:+.1} %, hull sinkage {:+.1} mm, pitch {:+.2}°\n",
            1e3 * r.mean_sinkage_m,
            1e-3 * r.max_pressure_pa,
            1e3 * r.hull_sinkage_m,
            100.0 * v.mean_sinkage_rel,
            100.0 * v.shoe_sinkage_rms_rel,
            v.shoes_compared,
            100.0 * v.max_pressure_rel,
            1e3 * v.hull_sinkage_diff_m,
            v.hull_pitch_diff_deg
        ));
    }
    if let Some(e) = &s.reference_error {
        out.push_str(&format!("no 2D reference: {e}\n"));
    }
    for (side, z, p) in [
        ("left", &s.shoe_sinkage_m.left, &s.shoe_pressure_pa.left),
        ("right", &s.shoe_sinkage_m.right, &s.shoe_pressure_pa.right),
    ] {
        let on: Vec<String> = z
            .iter()
            .zip(p)
            .enumerate()
            .filter(|(_, (z, _))| **z > 0.0)
            .map(|(k, (z, p))| format!("{}:{:.1}mm/{:.0}kPa", k + 1, 1e3 * z, 1e-3 * p))
            .collect();
        out.push_str(&format!(
            "  {side} {}s on the soil (sinkage/pressure): {}\n",
            s.per,
            if on.is_empty() {
                "none".into()
            } else {
                on.join(" ")
            }
        ));
    }
    out
}

/// The expectations, one line each.
pub fn verdict_lines(run: &SimRun) -> String {
    let mut out = String::new();
    for v in &run.verdicts {
        out.push_str(&format!(
            "{} {}: {} (expected {})\n",
            if v.pass { "pass" } else { "FAIL" },
            v.name,
            v.measured,
            v.limit
        ));
    }
    out
}
