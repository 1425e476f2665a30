//! `tracksim-fuzz`: the supervisor and its worker processes (docs/reliability.md).
//!
//! `tracksim-fuzz run --inputs N [--seed S] [--jobs J] [--time-limit-s T] [--alloc-budget-mb M]
//! [--out DIR] [CORPUS…]` starts `J` workers, each taking the inputs `k ≡ j (mod J)`. A worker
//! prints `start k` and `done k STAGE` for each input; a panic is caught and reported as
//! `panic k MESSAGE`. The supervisor restarts a worker that dies (an abort, an allocation past the
//! budget: the worker's allocator refuses it and the process aborts) or that says nothing for `T`
//! seconds (a hang), records the input it was on, and goes on with the next. At the end it writes
//! `DIR/summary.json` and one `DIR/findings/KIND-K.toml` per finding, and exits 1 if there was one.

use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use serde::Serialize;

/// The worker's allocator: the system's, refusing any allocation that would take the process's
/// live heap past the budget (0: no budget). A refusal aborts the worker ("memory allocation of
/// N bytes failed"), which the supervisor records as over budget.
struct Budgeted;

static LIVE_BYTES: AtomicUsize = AtomicUsize::new(0);
static BUDGET_BYTES: AtomicUsize = AtomicUsize::new(0);

// SAFETY: defers to `System` for every allocation it lets through, and counts their sizes.
unsafe impl GlobalAlloc for Budgeted {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let budget = BUDGET_BYTES.load(Ordering::Relaxed);
        let live = LIVE_BYTES.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        if budget > 0 && live > budget {
            LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        // SAFETY: the caller's layout, passed on.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: allocated by `System` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Budgeted = Budgeted;

#[derive(Parser)]
#[command(about = "A mutation fuzzer on tracksim scene files")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(clap::Args, Clone)]
struct Common {
    /// Seed of the run: input k of seed S is the same on every machine.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Scenes to mutate (files or folders; default: scenes/ and tests/vehicles/).
    corpus: Vec<PathBuf>,
    /// Allocation budget of a worker process, MiB.
    #[arg(long, default_value_t = 2048)]
    alloc_budget_mb: usize,
    /// For the harness's own tests: input 0 misbehaves (`panic`, `abort`, `hang`, `stall`, `alloc`)
    /// instead of running, so that the supervisor's detection of each is tested.
    #[arg(long, hide = true)]
    inject: Option<String>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run inputs 0..N under the supervisor.
    Run {
        #[command(flatten)]
        common: Common,
        /// Inputs to run.
        #[arg(long)]
        inputs: u64,
        /// The first input's number: a long run goes on where an earlier one stopped.
        #[arg(long, default_value_t = 0)]
        first: u64,
        /// Worker processes.
        #[arg(long, default_value_t = 1)]
        jobs: u64,
        /// Time limit of one input, s: past it the input counts as a hang.
        #[arg(long, default_value_t = 60.0)]
        time_limit_s: f64,
        /// Where the summary and the findings go.
        #[arg(long, default_value = "target/fuzz")]
        out: PathBuf,
    },
    /// One input, by number, through the stages: prints the mutations, the text and the outcome.
    Show {
        #[command(flatten)]
        common: Common,
        /// The input's number.
        #[arg(long)]
        input: u64,
    },
    /// A worker (started by `run`): inputs from, from + step, … below to.
    #[command(hide = true)]
    Worker {
        #[command(flatten)]
        common: Common,
        #[arg(long)]
        from: u64,
        #[arg(long)]
        step: u64,
        #[arg(long)]
        to: u64,
    },
}

fn default_corpus(c: &[PathBuf]) -> Vec<PathBuf> {
    if c.is_empty() {
        vec![PathBuf::from("scenes"), PathBuf::from("tests/vehicles")]
    } else {
        c.to_vec()
    }
}

fn main() -> ExitCode {
    match run_cli() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_cli() -> Result<ExitCode> {
    match Cli::parse().command {
        Cmd::Worker {
            common,
            from,
            step,
            to,
        } => {
            worker(&common, from, step, to)?;
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Show { common, input: k } => {
            let corpus = tracksim_fuzz::corpus(&default_corpus(&common.corpus))?;
            let donors = tracksim_fuzz::donors(&corpus);
            let (i, text, applied) = tracksim_fuzz::input(common.seed, k, &corpus, &donors);
            println!(
                "# input {k} of seed {}: {}",
                common.seed,
                corpus[i].path.display()
            );
            for a in &applied {
                println!("# {a}");
            }
            println!("{text}");
            let o = tracksim_fuzz::exercise(&text, corpus[i].path.parent());
            println!("# outcome: {:?}: {}", o.stage, o.message);
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Run {
            common,
            inputs,
            first,
            jobs,
            time_limit_s,
            out,
        } => supervise(&common, first, inputs, jobs.max(1), time_limit_s, &out),
    }
}

/// The worker: each input's outcome on stdout, one line each.
fn worker(c: &Common, from: u64, step: u64, to: u64) -> Result<()> {
    let corpus = tracksim_fuzz::corpus(&default_corpus(&c.corpus))?;
    if corpus.is_empty() {
        bail!("no scenes in the corpus");
    }
    let donors = tracksim_fuzz::donors(&corpus);
    // Panics are findings, reported by the line below, not by the default hook's backtrace.
    std::panic::set_hook(Box::new(|_| {}));
    BUDGET_BYTES.store(c.alloc_budget_mb << 20, Ordering::Relaxed);
    let mut out = std::io::stdout().lock();
    let mut k = from;
    while k < to {
        let (i, text, _) = tracksim_fuzz::input(c.seed, k, &corpus, &donors);
        writeln!(out, "start {k}")?;
        out.flush()?;
        if k == 0 {
            match c.inject.as_deref() {
                Some("panic") => {
                    let r = std::panic::catch_unwind(|| panic!("injected"));
                    if r.is_err() {
                        writeln!(out, "panic {k} injected")?;
                        out.flush()?;
                        k += step;
                        continue;
                    }
                }
                Some("abort") => std::process::abort(),
                // A hang that spins (caught by its CPU time) and one that blocks (by the wall
                // time backstop).
                Some("hang") => loop {
                    std::hint::black_box(k);
                },
                Some("stall") => loop {
                    std::thread::sleep(Duration::from_secs(1));
                },
                Some("alloc") => {
                    let v: Vec<u8> = Vec::with_capacity((c.alloc_budget_mb + 1) << 20);
                    std::hint::black_box(v);
                }
                _ => {}
            }
        }
        let base = corpus[i].path.parent().map(Path::to_path_buf);
        let r = std::panic::catch_unwind(|| tracksim_fuzz::exercise(&text, base.as_deref()));
        match r {
            Ok(o) => writeln!(out, "done {k} {}", serde_json::to_string(&o.stage)?)?,
            Err(p) => {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                writeln!(out, "panic {k} {}", msg.replace('\n', " "))?
            }
        }
        out.flush()?;
        k += step;
    }
    Ok(())
}

/// A finding: an input that did not end with a stage.
#[derive(Serialize, Clone)]
struct Finding {
    kind: &'static str,
    input: u64,
    scene: String,
    mutations: Vec<String>,
    message: String,
}

#[derive(Serialize)]
struct Summary {
    seed: u64,
    /// The inputs run: `first` to `first + inputs − 1` once the run is complete.
    first: u64,
    inputs: u64,
    complete: bool,
    /// Every input below this one is done: where a stopped run goes on (`--first`).
    resume_from: u64,
    corpus: Vec<String>,
    jobs: u64,
    time_limit_s: f64,
    alloc_budget_mb: usize,
    elapsed_s: f64,
    inputs_per_s: f64,
    stages: BTreeMap<String, u64>,
    findings: Vec<Finding>,
}

/// One worker process and the lines it prints.
struct Worker {
    child: Child,
    lines: mpsc::Receiver<String>,
    /// The last 400 lines it wrote to stderr (read as they come, so that it never blocks on them).
    stderr: std::sync::Arc<std::sync::Mutex<std::collections::VecDeque<String>>>,
    /// The input it last started and has not finished.
    current: Option<u64>,
    next: u64,
    last_line: Instant,
    /// The worker's CPU time when it started its current input, s.
    cpu_at_start_s: Option<f64>,
}

/// A process's CPU time (user and system, all its threads), s, from `/proc/PID/stat` (in units of
/// USER_HZ, 100 a second on Linux); `None` where there is no `/proc`.
fn cpu_time_s(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name in parentheses: state is field 3, utime 14, stime 15.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

impl Worker {
    /// Whether the current input has used up the time limit: its CPU time where the system
    /// reports it (so that a worker starved on a shared machine is not taken for a hang), or
    /// else its wall time; and in any case ten times the limit in wall time (a worker that
    /// blocks without using the CPU).
    fn over_limit(&self, limit: Duration) -> bool {
        let wall = self.last_line.elapsed();
        if wall > 10 * limit {
            return true;
        }
        match (self.cpu_at_start_s, cpu_time_s(self.child.id())) {
            (Some(start), Some(now)) => now - start > limit.as_secs_f64(),
            _ => wall > limit,
        }
    }
}

fn spawn(c: &Common, from: u64, step: u64, to: u64) -> Result<Worker> {
    let exe = std::env::current_exe()?;
    let mut cmd = Command::new(exe);
    cmd.arg("worker")
        .args(["--seed", &c.seed.to_string()])
        .args(["--alloc-budget-mb", &c.alloc_budget_mb.to_string()])
        .args(["--from", &from.to_string()])
        .args(["--step", &step.to_string()])
        .args(["--to", &to.to_string()])
        .args(c.inject.iter().flat_map(|i| ["--inject", i]))
        .args(&c.corpus)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().context("starting a worker")?;
    let stdout: ChildStdout = child.stdout.take().expect("piped");
    let stderr = std::sync::Arc::new(std::sync::Mutex::new(std::collections::VecDeque::new()));
    let err_pipe = child.stderr.take().expect("piped");
    let tail = stderr.clone();
    std::thread::spawn(move || {
        for line in BufReader::new(err_pipe).lines().map_while(Result::ok) {
            let mut t = tail.lock().expect("not poisoned");
            if t.len() == 400 {
                t.pop_front();
            }
            t.push_back(line);
        }
    });
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    Ok(Worker {
        child,
        lines: rx,
        stderr,
        current: None,
        next: from,
        last_line: Instant::now(),
        cpu_at_start_s: None,
    })
}

fn supervise(
    c: &Common,
    first: u64,
    inputs: u64,
    jobs: u64,
    limit_s: f64,
    out: &Path,
) -> Result<ExitCode> {
    let end = first + inputs;
    let corpus = tracksim_fuzz::corpus(&default_corpus(&c.corpus))?;
    if corpus.is_empty() {
        bail!("no scenes in the corpus");
    }
    let donors = tracksim_fuzz::donors(&corpus);
    let limit = Duration::from_secs_f64(limit_s);
    let started = Instant::now();
    let mut stages: BTreeMap<String, u64> = BTreeMap::new();
    let mut findings: Vec<Finding> = Vec::new();
    let mut done = 0u64;
    let mut workers: Vec<Option<Worker>> = (0..jobs)
        .map(|j| {
            (j < inputs)
                .then(|| spawn(c, first + j, jobs, end))
                .transpose()
        })
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(out.join("findings"))
        .with_context(|| format!("creating {}", out.display()))?;
    // The summary so far, written whole (a long run that is stopped keeps its count).
    let write_summary = |done: u64,
                         resume_from: u64,
                         stages: &BTreeMap<String, u64>,
                         findings: &[Finding],
                         complete|
     -> Result<Summary> {
        let elapsed_s = started.elapsed().as_secs_f64();
        let mut findings = findings.to_vec();
        findings.sort_by_key(|f| f.input);
        let summary = Summary {
            seed: c.seed,
            first,
            inputs: done,
            complete,
            resume_from,
            corpus: corpus
                .iter()
                .map(|s| s.path.display().to_string())
                .collect(),
            jobs,
            time_limit_s: limit_s,
            alloc_budget_mb: c.alloc_budget_mb,
            elapsed_s,
            inputs_per_s: done as f64 / elapsed_s,
            stages: stages.clone(),
            findings,
        };
        let path = out.join("summary.json");
        let temp = out.join(".summary.json.tmp");
        std::fs::write(&temp, serde_json::to_string_pretty(&summary)? + "\n")
            .with_context(|| format!("writing {}", temp.display()))?;
        std::fs::rename(&temp, &path).with_context(|| format!("writing {}", path.display()))?;
        Ok(summary)
    };
    let finding = |kind, k: u64, message: String| {
        let (i, _, mutations) = tracksim_fuzz::input(c.seed, k, &corpus, &donors);
        Finding {
            kind,
            input: k,
            scene: corpus[i].path.display().to_string(),
            mutations,
            message,
        }
    };
    let mut last_report = Instant::now();
    while workers.iter().any(Option::is_some) {
        for (j, slot) in workers.iter_mut().enumerate() {
            let Some(w) = slot else { continue };
            let mut restart_from = None;
            match w.lines.recv_timeout(Duration::from_millis(20)) {
                Ok(line) => {
                    w.last_line = Instant::now();
                    let mut parts = line.splitn(3, ' ');
                    let (tag, k) = (parts.next(), parts.next().and_then(|k| k.parse().ok()));
                    let rest = parts.next().unwrap_or("").to_string();
                    match (tag, k) {
                        (Some("start"), Some(k)) => {
                            w.current = Some(k);
                            w.cpu_at_start_s = cpu_time_s(w.child.id());
                        }
                        (Some("done"), Some(k)) => {
                            *stages
                                .entry(rest.trim_matches('"').to_string())
                                .or_default() += 1;
                            w.current = None;
                            w.next = k + jobs;
                            done += 1;
                        }
                        (Some("panic"), Some(k)) => {
                            findings.push(finding("panic", k, rest));
                            w.current = None;
                            w.next = k + jobs;
                            done += 1;
                        }
                        _ => {}
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if let Some(k) = w.current
                        && w.over_limit(limit)
                    {
                        let _ = w.child.kill();
                        let _ = w.child.wait();
                        findings.push(finding(
                            "hang",
                            k,
                            format!("no answer within {limit_s} s of CPU time"),
                        ));
                        done += 1;
                        restart_from = Some(k + jobs);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    let status = w.child.wait()?;
                    // Let the stderr reader take the last lines.
                    std::thread::sleep(Duration::from_millis(50));
                    let stderr: String = w
                        .stderr
                        .lock()
                        .expect("not poisoned")
                        .iter()
                        .cloned()
                        .collect::<Vec<_>>()
                        .join("\n");
                    match w.current {
                        Some(k) => {
                            let kind = if stderr.contains("memory allocation of") {
                                "over_budget"
                            } else {
                                "abort"
                            };
                            let tail: String = stderr
                                .lines()
                                .find(|l| l.contains("memory allocation of"))
                                .or_else(|| stderr.lines().last())
                                .unwrap_or("")
                                .to_string();
                            findings.push(finding(kind, k, format!("{status}: {tail}")));
                            done += 1;
                            restart_from = Some(k + jobs);
                        }
                        None if status.success() => {
                            *slot = None;
                            continue;
                        }
                        None => bail!("worker {j} failed between inputs: {status}: {stderr}"),
                    }
                }
            }
            if let Some(from) = restart_from {
                *slot = (from < end)
                    .then(|| spawn(c, from, jobs, end))
                    .transpose()?;
            }
        }
        if last_report.elapsed() > Duration::from_secs(30) {
            last_report = Instant::now();
            eprintln!(
                "{done} of {inputs} inputs, {:.1} per second, {} findings",
                done as f64 / started.elapsed().as_secs_f64(),
                findings.len()
            );
            let resume_from = workers
                .iter()
                .flatten()
                .map(|w| w.current.unwrap_or(w.next))
                .min()
                .unwrap_or(end);
            write_summary(done, resume_from, &stages, &findings, false)?;
        }
    }
    let summary = write_summary(done, end, &stages, &findings, true)?;
    for f in &summary.findings {
        let (_, text, _) = tracksim_fuzz::input(c.seed, f.input, &corpus, &donors);
        let path = out
            .join("findings")
            .join(format!("{}-{}.toml", f.kind, f.input));
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    let path = out.join("summary.json");
    let elapsed_s = summary.elapsed_s;
    println!(
        "{done} inputs in {elapsed_s:.0} s ({:.1} per second): {:?}; {} findings (summary: {})",
        summary.inputs_per_s,
        summary.stages,
        findings.len(),
        path.display()
    );
    Ok(if findings.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
