//! One function per subcommand.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use tracksim_record::atomic::write_whole;
use tracksim_scene::{Scene, Side};
use tracksim_statics::{DesignTarget, stiffness};

use crate::output::{self, Table};
use crate::scenes;
use crate::simulate::{self, RunChoices};

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scene file, or a folder to run every scene in it (default: the embedded paper vehicle).
    pub scene: Option<PathBuf>,
    #[command(flatten)]
    pub sim: SimArgs,
    /// One JSON object on stdout instead of the summary (single scenes only).
    #[arg(long)]
    pub json: bool,
    /// Folder for a single scene's outputs, `settle.json` and `run.mcap` (default:
    /// `out/<scene name>/`; the scene's `[outputs]` paths, or `--mcap`, take precedence).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct SettleArgs {
    /// Scene file.
    pub scene: PathBuf,
    #[command(flatten)]
    pub sim: SimArgs,
    /// One JSON object on stdout instead of the table (progress and logs go to stderr).
    #[arg(long)]
    pub json: bool,
}

/// Options of every simulation command.
#[derive(Args, Debug, Clone)]
pub struct SimArgs {
    /// Solver threads (default: the scene's `solver.threads`), 1 to 256.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(tracksim_scene::limits::MAX_THREADS)))]
    pub threads: Option<u32>,
    /// Start from the analytic equilibrium instead of the scene's start pose.
    #[arg(long)]
    pub from_statics: bool,
    /// Start from a drop (`settle.drop_height_m` above the analytic pose, hull level) instead of
    /// the scene's start pose.
    #[arg(long, conflicts_with = "from_statics")]
    pub from_drop: bool,
    /// Leave the scene's track out: settle the vehicle on its road wheels (a `[drive]` is then
    /// skipped).
    #[arg(long, conflicts_with = "track")]
    pub no_track: bool,
    /// Simulate the scene's track (the default when it has one; kept for scripts).
    #[arg(long)]
    pub track: bool,
    /// Record the run to this MCAP file (overrides the scene's outputs.mcap).
    #[arg(long, value_name = "OUT.mcap")]
    pub mcap: Option<PathBuf>,
}

impl SimArgs {
    fn choices(&self, quiet: bool) -> Result<RunChoices> {
        simulate::catch_ctrl_c();
        Ok(RunChoices {
            threads: self.threads,
            from_statics: self.from_statics,
            from_drop: self.from_drop,
            no_track: self.no_track,
            quiet,
            mcap: self.mcap.clone(),
        })
    }
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A recording made by `run` or `settle --mcap`.
    pub recording: PathBuf,
    /// Folder for the plots and the Markdown summary (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// A measured instrumented-pad trace (CSV, docs/instrumented-pad.md) to overlay on the
    /// drive-over plot and compare wheel by wheel.
    #[arg(long, value_name = "FILE.csv")]
    pub measured: Option<PathBuf>,
}

pub fn report(a: ReportArgs) -> Result<()> {
    let summary = tracksim_report::report_with(&a.recording, &a.out, a.measured.as_deref())?;
    for p in &summary.pictures {
        println!("wrote {}", p.display());
    }
    println!("wrote {}", summary.markdown.display());
    Ok(())
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Scene file.
    pub scene: PathBuf,
}

#[derive(Args, Debug)]
pub struct StaticsArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The strand tensions at each sprocket, N, for the statics with the track (a braked sprocket
    /// can hold two, e.g. those of a verified simulation state): a JSON file
    /// `{"left": {"top_n": 16000, "bottom_n": 15000}, "right": {"top_n": …, "bottom_n": …}}`.
    /// Without it each side's one tension comes from its idler's balance on the tensioner.
    #[arg(long, value_name = "FILE.json")]
    pub strand_tensions: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct DesignArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Target clearance under the belly, m (default: vehicle.hull.clearance_m).
    #[arg(long)]
    pub clearance_m: Option<f64>,
    /// Target wheel loads, N, comma separated: one per station of a side (both sides), or one per
    /// station (left from the front, then right). Without it: the smallest change of the free angles.
    #[arg(long, value_delimiter = ',', num_args = 1..)]
    pub target_loads_n: Option<Vec<f64>>,
    /// Write the scene with the new free angles here (comments and layout kept).
    #[arg(long)]
    pub write: Option<PathBuf>,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct StiffnessArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Arm-angle step of the table, degrees.
    #[arg(long, default_value_t = 5.0)]
    pub step_deg: f64,
    /// Only this station (`L3`, `R1`).
    #[arg(long)]
    pub station: Option<String>,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

fn print_json(value: &impl Serialize) -> Result<()> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, value)?;
    writeln!(out)?;
    Ok(())
}

fn solve(scene: &Scene) -> Result<tracksim_statics::Equilibrium> {
    tracksim_statics::solve(&scene.vehicle)
        .with_context(|| format!("{}: no static equilibrium", scene.source.path))
}

pub fn run(a: RunArgs) -> Result<()> {
    if let Some(dir) = a.scene.as_deref().filter(|p| p.is_dir()) {
        if a.json {
            bail!(
                "--json takes a single scene, not the folder {}",
                dir.display()
            );
        }
        if a.sim.mcap.is_some() {
            bail!(
                "--mcap takes a single scene, not the folder {}",
                dir.display()
            );
        }
        return run_folder(dir, &a.sim.choices(true)?);
    }
    if a.out.is_some() && a.scene.as_deref().is_some_and(Path::is_dir) {
        bail!("--out takes a single scene");
    }
    let scene = scenes::load(a.scene.as_deref())?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    let mut choices = a.sim.choices(false)?;
    if choices.mcap.is_none() && scene.outputs.mcap.is_none() {
        choices.mcap = Some(dir.join("run.mcap"));
    }
    if let Some(m) = &choices.mcap {
        create_parent(m)?;
    }
    let run = simulate::settle_scene(&scene, &choices)?;
    let json = simulate::settle_json(&scene, &run);
    let json_path = scene
        .outputs
        .json
        .as_ref()
        .map_or_else(|| dir.join("settle.json"), PathBuf::from);
    create_parent(&json_path)?;
    let text = serde_json::to_string_pretty(&json)? + "\n";
    write_whole(&json_path, text.as_bytes())
        .with_context(|| format!("{}: writing {}", scene.source.path, json_path.display()))?;
    eprintln!("wrote {}", json_path.display());
    if a.json {
        print_json(&json)?;
    } else {
        print!("{}", simulate::settle_table(&scene, &run));
        if run.verdicts.is_empty() {
            println!("(the scene has no [expect] section)");
        } else {
            print!("{}", simulate::verdict_lines(&run));
        }
    }
    run.settled_or_error(&scene)?;
    if !run.passed() {
        let failed = run.verdicts.iter().filter(|v| !v.pass).count();
        bail!(
            "{}: {failed} of {} expectations failed",
            scene.source.path,
            run.verdicts.len()
        );
    }
    Ok(())
}

/// Create the folder an output file goes into, when it has one.
fn create_parent(file: &Path) -> Result<()> {
    match file.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the output folder {}", dir.display())),
        None => Ok(()),
    }
}

/// Every `*.toml` in a folder but the sweep files (`*.sweep.toml`), one verdict line each; fails
/// when any scene fails.
fn run_folder(dir: &Path, choices: &RunChoices) -> Result<()> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter(|p| {
            // A sweep file (docs/sweeps.md) is not a scene: `tracksim sweep` runs it.
            let sweep = p.to_string_lossy().ends_with(".sweep.toml");
            if sweep {
                println!("skip {}: a sweep file (tracksim sweep)", p.display());
            }
            !sweep
        })
        .collect();
    paths.sort();
    if paths.is_empty() {
        bail!("{}: no scene files (*.toml)", dir.display());
    }
    let mut failed = 0;
    for path in &paths {
        let outcome = scenes::load(Some(path))
            .and_then(|scene| Ok((simulate::settle_scene(&scene, choices)?, scene)));
        match outcome {
            Ok((run, _scene)) => {
                let r = &run.report;
                let bad: Vec<_> = run
                    .verdicts
                    .iter()
                    .filter(|v| !v.pass)
                    .map(|v| format!("{}: {} (expected {})", v.name, v.measured, v.limit))
                    .collect();
                let pass = bad.is_empty() && !run.verdicts.is_empty() && r.settled;
                if !pass {
                    failed += 1;
                }
                println!(
                    "{} {}: {} in {:.2} s simulated ({} steps, {:.2} s wall), {}",
                    if pass { "PASS" } else { "FAIL" },
                    path.display(),
                    if r.settled { "settled" } else { "not settled" },
                    r.settle_sim_s,
                    r.steps,
                    r.wall_s,
                    if !r.settled {
                        r.not_settled_because.join("; ")
                    } else if run.verdicts.is_empty() {
                        "no [expect] section".to_string()
                    } else if bad.is_empty() {
                        format!("{} expectations hold", run.verdicts.len())
                    } else {
                        bad.join("; ")
                    }
                );
            }
            Err(e) => {
                failed += 1;
                println!(
                    "FAIL {}: {}",
                    path.display(),
                    format!("{e:#}").replace('\n', " ")
                );
            }
        }
    }
    if failed > 0 {
        bail!("{failed} of {} scenes failed", paths.len());
    }
    println!("all {} scenes pass", paths.len());
    Ok(())
}

pub fn settle(a: SettleArgs) -> Result<()> {
    let scene = scenes::load(Some(&a.scene))?;
    let run = simulate::settle_scene(&scene, &a.sim.choices(false)?)?;
    if a.json {
        print_json(&simulate::settle_json(&scene, &run))?;
    } else {
        print!("{}", simulate::settle_table(&scene, &run));
    }
    run.settled_or_error(&scene)
}

pub fn check(a: CheckArgs) -> Result<()> {
    let scene = scenes::load(Some(&a.scene))?;
    let eq = solve(&scene)?;
    // Every geometric check the simulation makes (the loop over the wheels at the start pose, the
    // guide between the twin discs, the idler on the loop, …) is made by building it: a scene
    // that `check` accepts builds.
    tracksim_sim::Simulation::new(
        &scene,
        &tracksim_sim::SimOptions {
            threads: Some(1),
            ..tracksim_sim::SimOptions::default()
        },
    )
    .with_context(|| format!("{}: building the simulation", scene.source.path))?;
    println!(
        "{}: ok: {} stations, {} kg, static clearance {:.3} m, pitch {:+.3}°, roll {:+.3}°{}",
        scene.source.path,
        scene.vehicle.stations.len(),
        (scene.vehicle.mass_kg()).round(),
        eq.pose.clearance_m,
        eq.pose.pitch_rad.to_degrees(),
        eq.pose.roll_rad.to_degrees(),
        if scene.track.is_some() {
            ", with a track"
        } else {
            ""
        }
    );
    Ok(())
}

pub fn statics(a: StaticsArgs) -> Result<()> {
    use output::TrackStatics;
    use tracksim_statics::{PerSideStrandTensions, StrandTensions, track};

    /// `--strand-tensions`: exactly `left` and `right`, each exactly `top_n` and `bottom_n`, finite
    /// and not negative; every error names the file and the key.
    fn read_strand_tensions(path: &Path) -> Result<PerSideStrandTensions> {
        let file = path.display();
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("--strand-tensions: cannot read {file}"))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("--strand-tensions: {file} is not JSON"))?;
        /// `v` as an object with only `keys`.
        fn object<'v>(
            v: &'v serde_json::Value,
            file: &std::path::Display,
            key: &str,
            keys: &[&str],
        ) -> Result<&'v serde_json::Map<String, serde_json::Value>> {
            let Some(o) = v.as_object() else {
                bail!("--strand-tensions: {file}: {key}: must be an object with {keys:?}");
            };
            if let Some(k) = o.keys().find(|k| !keys.contains(&k.as_str())) {
                bail!("--strand-tensions: {file}: {key}: unknown key `{k}` (expected {keys:?})");
            }
            Ok(o)
        }
        let root = object(&v, &file, "the top level", &["left", "right"])?;
        let side = |name: &str| -> Result<StrandTensions> {
            let Some(s) = root.get(name) else {
                bail!("--strand-tensions: {file}: missing key `{name}`");
            };
            let s = object(s, &file, name, &["top_n", "bottom_n"])?;
            let value = |k: &str| -> Result<f64> {
                match s.get(k).and_then(serde_json::Value::as_f64) {
                    Some(t) if t.is_finite() && t >= 0.0 => Ok(t),
                    Some(t) => bail!(
                        "--strand-tensions: {file}: {name}.{k}: must be a tension of 0 N or more, got {t}"
                    ),
                    None if s.contains_key(k) => bail!(
                        "--strand-tensions: {file}: {name}.{k}: must be a number of newtons, got {}",
                        s[k]
                    ),
                    None => bail!("--strand-tensions: {file}: missing key `{name}.{k}`"),
                }
            };
            Ok(StrandTensions {
                top_n: value("top_n")?,
                bottom_n: value("bottom_n")?,
            })
        };
        Ok(PerSideStrandTensions {
            left: side("left")?,
            right: side("right")?,
        })
    }

    let scene = scenes::load(Some(&a.scene))?;
    let eq = solve(&scene)?;
    let given = a
        .strand_tensions
        .as_deref()
        .map(read_strand_tensions)
        .transpose()?;
    let with_track = match (&scene.track, given) {
        (None, None) => None,
        (None, Some(_)) => bail!("--strand-tensions: {} has no [track]", scene.source.path),
        (Some(t), None) => Some(match track::solve_with_track(&scene.vehicle, t) {
            Ok(eq) => TrackStatics::Solved {
                eq,
                given_from: None,
            },
            // The bare statics still hold: print them, and say why the track's are missing.
            Err(e) => {
                let msg = format!("{}: {e}", scene.source.path);
                eprintln!("warning: no statics with the track: {msg}");
                TrackStatics::Failed(msg)
            }
        }),
        (Some(t), Some(g)) => Some(TrackStatics::Solved {
            eq: track::solve_with_track_tensions(&scene.vehicle, t, g).with_context(|| {
                format!(
                    "{}: no static equilibrium with the track at the strand tensions of {}",
                    scene.source.path,
                    a.strand_tensions
                        .as_deref()
                        .unwrap_or(Path::new(""))
                        .display()
                )
            })?,
            given_from: a.strand_tensions.as_ref().map(|p| p.display().to_string()),
        }),
    };
    if a.json {
        print_json(&output::statics_json_with_track(
            &scene,
            &eq,
            with_track.as_ref(),
        ))
    } else {
        print!(
            "{}",
            output::statics_table(&scene, &eq, with_track.as_ref())
        );
        Ok(())
    }
}

#[derive(Serialize)]
struct DesignJson {
    scene: String,
    clearance_m: f64,
    mode: &'static str,
    implied_hull_cg_x_m: Option<f64>,
    stations: Vec<DesignStationJson>,
    statics: output::StaticsJson,
    written: Option<String>,
}

#[derive(Serialize)]
struct DesignStationJson {
    side: &'static str,
    index: usize,
    beta_deg: f64,
    beta0_before_deg: f64,
    beta0_deg: f64,
    load_n: f64,
    load_correction_n: f64,
}

pub fn design(a: DesignArgs) -> Result<()> {
    let scene = scenes::load(Some(&a.scene))?;
    let clearance = match a.clearance_m.or(scene.vehicle.hull.design_clearance_m) {
        Some(c) if c.is_finite() && c > 0.0 => c,
        Some(c) => bail!("--clearance-m: must be a positive number of metres, got {c}"),
        None => bail!(
            "{}: no target clearance: give --clearance-m or set vehicle.hull.clearance_m",
            scene.source.path
        ),
    };
    let target = match &a.target_loads_n {
        Some(q) => DesignTarget::Loads(q.clone()),
        None => DesignTarget::Automatic,
    };
    let d = tracksim_statics::design(&scene.vehicle, clearance, &target)
        .with_context(|| format!("{}: design", scene.source.path))?;
    let mut designed = scene.clone();
    designed.vehicle = d.vehicle.clone();
    let written = match &a.write {
        Some(out) => {
            write_free_angles(&scene, &d.free_angles_rad, out)?;
            Some(out.display().to_string())
        }
        None => None,
    };
    let eq = &d.equilibrium;
    if a.json {
        return print_json(&DesignJson {
            scene: scene.name.clone(),
            clearance_m: clearance,
            mode: match target {
                DesignTarget::Automatic => "automatic",
                DesignTarget::Loads(_) => "target_loads",
            },
            implied_hull_cg_x_m: d.implied_hull_cg_x_m,
            stations: scene
                .vehicle
                .stations
                .iter()
                .enumerate()
                .map(|(i, st)| DesignStationJson {
                    side: st.side.name(),
                    index: st.index,
                    beta_deg: eq.stations[i].beta_rad.to_degrees(),
                    beta0_before_deg: d.free_angles_rad[i].0.to_degrees(),
                    beta0_deg: d.free_angles_rad[i].1.to_degrees(),
                    load_n: d.design_loads_n[i],
                    load_correction_n: d.load_correction_n[i],
                })
                .collect(),
            statics: output::statics_json(&designed, eq),
            written,
        });
    }
    println!(
        "design of {} for a level hull at a clearance of {clearance} m ({})",
        scene.source.path,
        match target {
            DesignTarget::Automatic => "smallest change of the free angles from the scene's",
            DesignTarget::Loads(_) => "target loads",
        }
    );
    let mut t = Table::new(&[
        "station",
        "beta_deg",
        "beta0_was",
        "beta0_deg",
        "change_deg",
        "load_N",
        "correction_N",
    ]);
    for (i, st) in scene.vehicle.stations.iter().enumerate() {
        let (was, now) = d.free_angles_rad[i];
        t.row(vec![
            st.label(),
            format!("{:.4}", eq.stations[i].beta_rad.to_degrees()),
            format!("{:.4}", was.to_degrees()),
            format!("{:.6}", now.to_degrees()),
            format!("{:+.4}", (now - was).to_degrees()),
            format!("{:.0}", d.design_loads_n[i]),
            format!("{:+.1}", d.load_correction_n[i]),
        ]);
    }
    print!("{}", t.render());
    if let Some(x) = d.implied_hull_cg_x_m {
        println!(
            "the target loads balance unchanged with the hull's centre of gravity at x = {x:.4} m (the scene has {:.4} m)",
            scene.vehicle.hull.cg_m.x
        );
    }
    println!(
        "check by statics: clearance {:.6} m, pitch {:+.2e}°, roll {:+.2e}°",
        eq.pose.clearance_m,
        eq.pose.pitch_rad.to_degrees(),
        eq.pose.roll_rad.to_degrees()
    );
    if let Some(w) = written {
        println!("wrote {w}");
    }
    Ok(())
}

/// Rewrite `free_angle_deg` of every station in the scene's own text (comments kept), then write
/// the file whole or not at all.
fn write_free_angles(scene: &Scene, angles: &[(f64, f64)], out: &Path) -> Result<()> {
    let mut doc: toml_edit::DocumentMut = scene
        .source
        .text
        .parse()
        .with_context(|| format!("{}: re-reading the scene", scene.source.path))?;
    let round = |rad: f64| (rad.to_degrees() * 1e6).round() / 1e6;
    let left: Vec<f64> = scene
        .vehicle
        .stations
        .iter()
        .zip(angles)
        .filter(|(s, _)| s.side == Side::Left)
        .map(|(_, a)| round(a.1))
        .collect();
    let right: Vec<f64> = scene
        .vehicle
        .stations
        .iter()
        .zip(angles)
        .filter(|(s, _)| s.side == Side::Right)
        .map(|(_, a)| round(a.1))
        .collect();
    let vehicle = doc["vehicle"]
        .as_table_mut()
        .context("scene has no [vehicle] table")?;
    let mirrored = !vehicle.contains_key("right");
    if mirrored && left.iter().zip(&right).any(|(l, r)| (l - r).abs() > 1e-6) {
        bail!(
            "the designed free angles differ between the sides, but {} mirrors the left side: give [[vehicle.right]] explicitly to write them",
            scene.source.path
        );
    }
    let mut set = |side: &str, values: &[f64]| -> Result<()> {
        let arr = vehicle
            .get_mut(side)
            .and_then(|i| i.as_array_of_tables_mut())
            .with_context(|| format!("vehicle.{side} is not an array of tables"))?;
        for (t, v) in arr.iter_mut().zip(values) {
            t["free_angle_deg"] = toml_edit::value(*v);
        }
        Ok(())
    };
    set("left", &left)?;
    if !mirrored {
        set("right", &right)?;
    }
    Ok(write_whole(out, doc.to_string().as_bytes())?)
}

#[derive(Serialize)]
struct StiffnessJson {
    scene: String,
    rolling_resistance_coefficient: f64,
    stations: Vec<StiffnessStationJson>,
}

#[derive(Serialize)]
struct StiffnessStationJson {
    side: &'static str,
    index: usize,
    unit: &'static str,
    static_beta_deg: f64,
    beta0_deg: f64,
    static_stiffness_n_per_m: f64,
    points: Vec<StiffnessPointJson>,
}

#[derive(Serialize)]
struct StiffnessPointJson {
    beta_deg: f64,
    /// Eq (2), the torsion bar's secant stiffness with rolling resistance f.
    c_eq2_n_per_m: f64,
    /// Eq (3), without rolling resistance.
    c_eq3_n_per_m: f64,
    /// Eq (5), c/c_s.
    c_ratio: f64,
    /// Tangent wheel rate of the whole unit.
    wheel_rate_n_per_m: f64,
    /// Tangent rate over its static value.
    wheel_rate_ratio: f64,
    /// Spring share of the wheel load on a level hull.
    spring_load_n: f64,
}

pub fn stiffness(a: StiffnessArgs) -> Result<()> {
    // At most 18 000 rows a station over the 180° an arm can swing.
    if !(a.step_deg.is_finite() && a.step_deg >= 0.01) {
        bail!(
            "--step-deg: must be at least 0.01 degrees, got {}",
            a.step_deg
        );
    }
    let scene = scenes::load(Some(&a.scene))?;
    let eq = solve(&scene)?;
    let f = scene.vehicle.rolling_resistance_coefficient;
    let mut stations = Vec::new();
    for (st, l) in scene.vehicle.stations.iter().zip(&eq.stations) {
        if a.station
            .as_deref()
            .is_some_and(|s| !s.eq_ignore_ascii_case(&st.label()))
        {
            continue;
        }
        let bs = l.beta_rad;
        let rate_s = stiffness::wheel_rate_n_per_m(st, bs);
        let mut points = Vec::new();
        let (lo, hi) = (
            st.arm.bump_stop_rad.to_degrees(),
            st.arm.rebound_stop_rad.to_degrees(),
        );
        let mut beta_deg = (lo / a.step_deg).ceil() * a.step_deg;
        while beta_deg <= hi + 1e-9 {
            let b = beta_deg.to_radians();
            let rate = stiffness::wheel_rate_n_per_m(st, b);
            points.push(StiffnessPointJson {
                beta_deg,
                c_eq2_n_per_m: stiffness::torsion_bar_stiffness_n_per_m(st, b, f),
                c_eq3_n_per_m: stiffness::torsion_bar_stiffness_no_rolling_n_per_m(st, b),
                c_ratio: stiffness::stiffness_ratio(st, b, bs),
                wheel_rate_n_per_m: rate,
                wheel_rate_ratio: rate / rate_s,
                spring_load_n: stiffness::spring_load_n(st, b),
            });
            beta_deg += a.step_deg;
        }
        stations.push(StiffnessStationJson {
            side: st.side.name(),
            index: st.index,
            unit: st.spring.kind(),
            static_beta_deg: bs.to_degrees(),
            beta0_deg: st.spring.bar().free_angle_rad.to_degrees(),
            static_stiffness_n_per_m: l.secant_stiffness_n_per_m.unwrap_or(rate_s),
            points,
        });
    }
    if let Some(s) = &a.station
        && stations.is_empty()
    {
        bail!("--station {s}: no such station (stations are named L1..Ln and R1..Rn)");
    }
    if a.json {
        return print_json(&StiffnessJson {
            scene: scene.name.clone(),
            rolling_resistance_coefficient: f,
            stations,
        });
    }
    println!(
        "road-arm stiffness of {} (c: the torsion bar's secant stiffness, eq 2 with f = {f}, eq 3 with f = 0; c/c_s: eq 5; rate: tangent dQ/dw of the whole unit)",
        scene.source.path
    );
    for s in &stations {
        println!(
            "\n{}{} ({}): static β_s = {:.3}°, β0 = {:.3}°, c_s = {:.0} N/m",
            if s.side == "left" { 'L' } else { 'R' },
            s.index,
            s.unit,
            s.static_beta_deg,
            s.beta0_deg,
            s.static_stiffness_n_per_m
        );
        let mut t = Table::new(&[
            "beta_deg",
            "c_eq2_N/m",
            "c_eq3_N/m",
            "c/c_s",
            "rate_N/m",
            "rate/rate_s",
            "spring_load_N",
        ]);
        for p in &s.points {
            t.row(vec![
                format!("{:.1}", p.beta_deg),
                format!("{:.0}", p.c_eq2_n_per_m),
                format!("{:.0}", p.c_eq3_n_per_m),
                format!("{:.4}", p.c_ratio),
                format!("{:.0}", p.wheel_rate_n_per_m),
                format!("{:.4}", p.wheel_rate_ratio),
                format!("{:.0}", p.spring_load_n),
            ]);
        }
        print!("{}", t.render());
    }
    Ok(())
}
