//! `tracksim sweep SWEEP.toml` and `tracksim sweep merge DIR` (docs/sweeps.md): the plan from
//! `tracksim-sweep`, every case's scene loaded through `tracksim-scene` before any case runs, this
//! shard's cases run (in parallel with `--jobs`), one JSON per case written whole, the done ones
//! skipped; the merge's CSV, summary and sensitivity figure.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde::Serialize;
use tracksim_record::atomic::{write_whole, write_whole_unsynced};
use tracksim_scene::Scene;
use tracksim_sweep::edit::{self, KeyPath};
use tracksim_sweep::results::{CaseHeader, CaseJson, Manifest, Parameters};
use tracksim_sweep::{Case, RunKind, Shard, ShardSource, SweepFile};

use crate::output::{self, TrackStatics};
use crate::simulate::{self, INTERRUPTED, RunChoices};

#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep file (docs/sweeps.md).
    #[arg(required = true)]
    pub sweep: Option<PathBuf>,
    /// The results folder (default: `out/sweeps/<sweep name>/`); shards of one sweep share it.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only the cases k with k mod N = I. Without it: from SLURM_ARRAY_TASK_ID (less
    /// SLURM_ARRAY_TASK_MIN) of SLURM_ARRAY_TASK_COUNT, else from JOB_COMPLETION_INDEX of
    /// --shard-count (or TRACKSIM_SHARD_COUNT), else every case.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// The number of shards when the index comes from JOB_COMPLETION_INDEX (a Kubernetes Indexed
    /// Job's completions).
    #[arg(long, value_name = "N")]
    pub shard_count: Option<usize>,
    /// Cases run at once on this machine; with more than one, each simulation uses one solver
    /// thread.
    #[arg(long, short = 'j', default_value_t = 1, value_name = "J")]
    pub jobs: usize,
}

#[derive(Subcommand, Debug)]
pub enum SweepCommand {
    /// Merge a results folder: `sweep.csv` (every case), `summary.md` (what failed and why, the
    /// goal) and `sensitivity.png` (each wheel load and the hull pitch against each key).
    Merge(MergeArgs),
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The results folder of `tracksim sweep`.
    pub dir: PathBuf,
    /// Also write the sensitivity figure here (e.g. for the docs).
    #[arg(long, value_name = "FILE.png")]
    pub figure: Option<PathBuf>,
}

pub fn sweep(a: SweepArgs) -> Result<()> {
    if let Some(SweepCommand::Merge(m)) = a.command {
        return merge(m);
    }
    let path = a.sweep.clone().expect("clap requires the sweep file");
    if a.jobs == 0 {
        bail!("--jobs: must be at least 1");
    }
    let plan = Plan::load(&path)?;
    let (shard, source) = Shard::resolve(a.shard, a.shard_count, |k| std::env::var(k).ok())?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join("sweeps").join(&plan.name));
    std::fs::create_dir_all(dir.join("cases"))
        .with_context(|| format!("creating the results folder {}", dir.display()))?;
    let manifest = plan.manifest();
    match Manifest::read(&dir)? {
        Some(old) => {
            if let Some(what) = old.differs_from(&manifest) {
                bail!(
                    "{}: holds the results of another plan ({what} differ from {}'s): give another --out, or delete the folder",
                    dir.display(),
                    path.display()
                );
            }
        }
        None => {
            let p = Manifest::path(&dir);
            write_whole(&p, manifest.to_json().as_bytes())
                .with_context(|| format!("writing {}", p.display()))?;
        }
    }
    let mine: Vec<&Case> = plan.cases.iter().filter(|c| shard.takes(c.index)).collect();
    let todo: Vec<&Case> = mine
        .iter()
        .copied()
        .filter(|c| {
            !tracksim_sweep::results::case_is_done(&manifest.case_path(&dir, c.index), c.index)
        })
        .collect();
    eprintln!(
        "sweep {}: {} cases ({} of {}), shard {shard}{}: {} cases, {} done already, {} to run with {} job{}",
        plan.name,
        plan.cases.len(),
        plan.run.name(),
        plan.scene_file.display(),
        match source {
            ShardSource::Flag => " (--shard)",
            ShardSource::Slurm => " (from SLURM_ARRAY_TASK_ID)",
            ShardSource::Kubernetes => " (from JOB_COMPLETION_INDEX)",
            ShardSource::Whole => "",
        },
        mine.len(),
        mine.len() - todo.len(),
        todo.len(),
        a.jobs,
        if a.jobs == 1 { "" } else { "s" }
    );
    if plan.run.simulates() {
        simulate::catch_ctrl_c();
    }
    let threads = (a.jobs > 1).then_some(1);
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let tally = Mutex::new(Tally::default());
    let first_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..a.jobs.min(todo.len().max(1)) {
            s.spawn(|| {
                while !stop.load(Ordering::SeqCst) && !INTERRUPTED.load(Ordering::SeqCst) {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(case) = todo.get(i) else { break };
                    match plan.run_case(case, threads, &dir) {
                        Ok(Some(status)) => tally.lock().unwrap().add(&status),
                        Ok(None) => break, // interrupted: no result written
                        Err(e) => {
                            stop.store(true, Ordering::SeqCst);
                            first_error.lock().unwrap().get_or_insert(e);
                        }
                    }
                }
            });
        }
    });
    if let Some(e) = first_error.into_inner().unwrap() {
        return Err(e);
    }
    let t = tally.into_inner().unwrap();
    let ran = t.ok + t.not_settled + t.failed;
    if INTERRUPTED.load(Ordering::SeqCst) {
        bail!(
            "interrupted: shard {shard} ran {ran} of its {} cases left; run the same command again to resume",
            todo.len()
        );
    }
    println!(
        "shard {shard}: ran {ran} cases ({} ok, {} not settled, {} failed), skipped {} done already; results in {}",
        t.ok,
        t.not_settled,
        t.failed,
        mine.len() - todo.len(),
        dir.display()
    );
    Ok(())
}

#[derive(Default)]
struct Tally {
    ok: usize,
    not_settled: usize,
    failed: usize,
}

impl Tally {
    fn add(&mut self, status: &str) {
        match status {
            "ok" => self.ok += 1,
            "not_settled" => self.not_settled += 1,
            _ => self.failed += 1,
        }
    }
}

/// A sweep ready to run: its file, its base scene, its keys and its cases, every case's scene
/// checked.
pub struct Plan {
    pub name: String,
    sweep_file: PathBuf,
    scene_file: PathBuf,
    scene_text: String,
    base: toml_edit::DocumentMut,
    keys: Vec<KeyPath>,
    pub run: RunKind,
    goal: Option<tracksim_sweep::Goal>,
    pub cases: Vec<Case>,
}

impl Plan {
    /// Read the sweep file and its scene, plan the cases, and load every case's scene through the
    /// scene's own validation: any error (the file's, an unknown key, a value the scene refuses)
    /// comes here, before a case runs.
    pub fn load(path: &Path) -> Result<Plan> {
        let file = SweepFile::load(path)?;
        let shown = path.display().to_string();
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().trim_end_matches(".sweep").to_string())
                .unwrap_or_else(|| "sweep".into())
        });
        let scene_file = path.parent().unwrap_or(Path::new("")).join(&file.scene);
        let scene_text = std::fs::read_to_string(&scene_file).with_context(|| {
            format!(
                "{shown}: scene: cannot read the base scene {}",
                scene_file.display()
            )
        })?;
        let base_scene = tracksim_scene::load_str(
            &scene_file.display().to_string(),
            &scene_text,
            scene_file.parent(),
        )
        .with_context(|| format!("{shown}: scene: the base scene does not load"))?;
        match file.run {
            RunKind::StaticsWithTrack | RunKind::TrackedSettle | RunKind::Drive
                if base_scene.track.is_none() =>
            {
                bail!(
                    "{shown}: run: `{}` needs a scene with a [track]; {} has none",
                    file.run.name(),
                    scene_file.display()
                )
            }
            RunKind::Drive if base_scene.drive.is_none() => bail!(
                "{shown}: run: `drive` needs a scene with a [drive]; {} has none",
                scene_file.display()
            ),
            _ => {}
        }
        let mut base: toml_edit::DocumentMut = scene_text
            .parse()
            .with_context(|| format!("{}: not TOML", scene_file.display()))?;
        if file.run == RunKind::Statics {
            // The statics on the road wheels do not read the track, whose loading (the loop's
            // wrap) would cost a statics case 30 times its own time: the cases go without it,
            // and the base scene above validated it once.
            if let Some(i) = file.vary.iter().position(|v| {
                v.key == "track" || v.key.starts_with("track.") || v.key.starts_with("track[")
            }) {
                bail!(
                    "{shown}: vary[{i}].key: `{}`: run = \"statics\" (on the road wheels) does not read the track; use run = \"statics_with_track\"",
                    file.vary[i].key
                );
            }
            base.remove("track");
        }
        let cases = tracksim_sweep::cases(&file, &shown)?;
        let mut keys = Vec::new();
        for (i, v) in file.vary.iter().enumerate() {
            let key = KeyPath::parse(&v.key)
                .map_err(|m| anyhow::anyhow!("{shown}: vary[{i}].key: {m}"))?;
            // Alone, at its first value: does the scene know the key?
            let mut doc = base.clone();
            let value = &cases[0].values[i];
            let existed = edit::set(&mut doc, &key, value)
                .map_err(|m| anyhow::anyhow!("{shown}: vary[{i}].key: {m}"))?;
            if !existed
                && let Err(e) = tracksim_scene::load_str(
                    &scene_file.display().to_string(),
                    &doc.to_string(),
                    scene_file.parent(),
                )
            {
                bail!(
                    "{shown}: vary[{i}].key: `{key}` is not a key of the scene: {} says: {e}",
                    scene_file.display()
                );
            }
            keys.push(key);
        }
        let plan = Plan {
            name,
            sweep_file: path.to_path_buf(),
            scene_file,
            scene_text,
            base,
            keys,
            run: file.run,
            goal: file.goal,
            cases,
        };
        for case in &plan.cases {
            plan.scene(case)?;
        }
        Ok(plan)
    }

    fn manifest(&self) -> Manifest {
        Manifest::new(
            &self.name,
            &self.sweep_file.display().to_string(),
            &self.scene_file.display().to_string(),
            &self.scene_text,
            self.run,
            self.keys.iter().map(|k| k.to_string()).collect(),
            self.goal,
            &self.cases,
        )
    }

    fn parameters(&self, case: &Case) -> String {
        self.keys
            .iter()
            .zip(&case.values)
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Case `case`'s scene: the base text with its values, loaded and validated.
    pub fn scene(&self, case: &Case) -> Result<Scene> {
        let mut doc = self.base.clone();
        for (k, v) in self.keys.iter().zip(&case.values) {
            edit::set(&mut doc, k, v).map_err(|m| anyhow::anyhow!("{m}"))?;
        }
        let mut scene = tracksim_scene::load_str(
            &format!("{} [case {}]", self.scene_file.display(), case.index),
            &doc.to_string(),
            self.scene_file.parent(),
        )
        .with_context(|| {
            format!(
                "{}: case {} ({}): the scene refuses it",
                self.sweep_file.display(),
                case.index,
                self.parameters(case)
            )
        })?;
        // A case writes its one JSON and records nothing.
        scene.outputs.mcap = None;
        scene.outputs.json = None;
        Ok(scene)
    }

    /// Run one case and write its JSON whole; the status, or `None` when Ctrl-C stopped it (then
    /// nothing is written).
    pub fn run_case(
        &self,
        case: &Case,
        threads: Option<u32>,
        dir: &Path,
    ) -> Result<Option<String>> {
        let scene = self.scene(case)?;
        let header = |status: &str, error: Option<String>| CaseHeader {
            sweep: self.name.clone(),
            case: case.index,
            run: self.run,
            status: status.to_string(),
            error,
            parameters: Parameters(
                self.keys
                    .iter()
                    .map(|k| k.to_string())
                    .zip(case.values.iter().cloned())
                    .collect(),
            ),
        };
        let (text, status) = match self.run {
            RunKind::Statics | RunKind::StaticsWithTrack => {
                match statics_json(&scene, self.run == RunKind::StaticsWithTrack) {
                    Ok(json) => (case_json(&header("ok", None), Some(&json)), "ok"),
                    Err(e) => (
                        case_json::<()>(&header("failed", Some(format!("{e:#}"))), None),
                        "failed",
                    ),
                }
            }
            kind => {
                let mut scene = scene;
                if kind == RunKind::TrackedSettle {
                    scene.drive = None;
                }
                let choices = RunChoices {
                    threads,
                    no_track: kind == RunKind::BareSettle,
                    quiet: true,
                    ..RunChoices::default()
                };
                match simulate::settle_scene(&scene, &choices) {
                    Ok(run) => {
                        let json = simulate::settle_json(&scene, &run);
                        let (status, error) = if run.report.settled {
                            ("ok", None)
                        } else {
                            (
                                "not_settled",
                                Some(run.report.not_settled_because.join("; ")),
                            )
                        };
                        (case_json(&header(status, error), Some(&json)), status)
                    }
                    Err(_) if INTERRUPTED.load(Ordering::SeqCst) => return Ok(None),
                    Err(e) => (
                        case_json::<()>(&header("failed", Some(format!("{e:#}"))), None),
                        "failed",
                    ),
                }
            }
        };
        let path = tracksim_sweep::results::case_path(dir, case.index, self.cases.len());
        // A statics case takes about 0.3 ms and a sync about 1 ms or more: those files are not
        // synced one by one (a shard started again checks each file it finds: `case_is_done`).
        if self.run.simulates() {
            write_whole(&path, text.as_bytes())
        } else {
            write_whole_unsynced(&path, text.as_bytes())
        }
        .with_context(|| format!("writing {}", path.display()))?;
        if self.run.simulates() {
            eprintln!("case {}: {status} ({})", case.index, self.parameters(case));
        }
        Ok(Some(status.to_string()))
    }
}

/// `statics --json` of a case's scene: the bare statics, and with `with_track` the track's when it
/// has one.
pub fn statics_json(scene: &Scene, with_track: bool) -> Result<output::StaticsJson> {
    let eq = tracksim_statics::solve(&scene.vehicle)
        .with_context(|| format!("{}: no static equilibrium", scene.source.path))?;
    let track = scene.track.as_ref().filter(|_| with_track).map(|t| {
        match tracksim_statics::track::solve_with_track(&scene.vehicle, t) {
            Ok(eq) => TrackStatics::Solved {
                eq,
                given_from: None,
            },
            Err(e) => TrackStatics::Failed(format!("{}: {e}", scene.source.path)),
        }
    });
    Ok(output::statics_json_with_track(scene, &eq, track.as_ref()))
}

fn case_json<T: Serialize>(header: &CaseHeader, result: Option<&T>) -> String {
    serde_json::to_string_pretty(&CaseJson {
        sweep_case: header,
        result,
    })
    .expect("a case's JSON serialises")
        + "\n"
}

fn merge(a: MergeArgs) -> Result<()> {
    let merged = tracksim_sweep::merge::merge(&a.dir)?;
    let csv = a.dir.join("sweep.csv");
    write_whole(&csv, &merged.csv()).with_context(|| format!("writing {}", csv.display()))?;
    let summary = merged.summary();
    let md = a.dir.join("summary.md");
    write_whole(&md, summary.as_bytes()).with_context(|| format!("writing {}", md.display()))?;
    let s = merged.sensitivity();
    let title = format!(
        "{}: wheel loads and hull pitch against each key ({} cases, {})",
        merged.manifest.sweep,
        s.pitch_deg.len(),
        merged.manifest.run.name()
    );
    let data = tracksim_report::sensitivity::SensitivityData {
        title: &title,
        keys: &s.keys,
        loads_n: &s.loads_n,
        pitch_deg: &s.pitch_deg,
    };
    let mut pictures = vec![a.dir.join("sensitivity.png")];
    pictures.extend(a.figure.clone());
    if !s.keys.is_empty() {
        for p in &pictures {
            tracksim_report::sensitivity::sensitivity_png(p, &data)?;
        }
    }
    print!("{summary}");
    println!("\nwrote {}", csv.display());
    println!("wrote {}", md.display());
    if s.keys.is_empty() {
        println!("no sensitivity figure: no numeric key with a result");
    } else {
        for p in &pictures {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// A sweep's cases as numbers, for the benchmarks: plan `path` and run every statics case in
/// memory (edit, load, solve, JSON), without writing; returns the number of cases.
#[doc(hidden)]
pub fn statics_cases_in_memory(path: &Path) -> Result<usize> {
    let plan = Plan::load(path)?;
    let mut n = 0;
    for c in &plan.cases {
        let scene = plan.scene(c)?;
        let json = statics_json(&scene, false)?;
        n += serde_json::to_vec(&json)?.len().min(1);
    }
    Ok(n)
}

impl std::fmt::Debug for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Plan({}, {} cases)", self.name, self.cases.len())
    }
}
