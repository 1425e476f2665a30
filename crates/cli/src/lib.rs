//! The `tracksim` command line: argument parsing (clap), the commands, their tables and their JSON.
//! Every command returns `anyhow::Result`; [`main`] is the one place that prints an error and picks
//! the exit code (0 success, 1 failure; clap's own usage errors exit 2).

mod bench;
mod commands;
mod expect;
mod output;
mod plate_test;
mod progress;
mod scenes;
mod simulate;
pub mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Rigid multibody simulator of tracked vehicles: road-wheel loads and track-pad pressures at rest.
#[derive(Parser, Debug)]
#[command(name = "tracksim", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The main job: settle a scene (the paper vehicle when none is given), print the summary, check
    /// the scene's expectations and write its outputs. A folder runs every scene in it.
    Run(commands::RunArgs),
    /// Settle a scene in the multibody simulation; loads against the analytic statics.
    Settle(commands::SettleArgs),
    /// Load and validate a scene, and check that it has a static equilibrium.
    Check(commands::CheckArgs),
    /// Analytic static equilibrium: arm angles, wheel loads, hull pose.
    Statics(commands::StaticsArgs),
    /// Plots and a Markdown summary from a recording.
    Report(commands::ReportArgs),
    /// Find the torsion-bar free angles that hold the hull level at a clearance.
    Design(commands::DesignArgs),
    /// The bevameter: a plate pressed into soil and unloaded; pressure against sinkage.
    PlateTest(plate_test::PlateTestArgs),
    /// Time to settle: medians over repeated runs, with 1 and 2 threads.
    Bench(bench::BenchArgs),
    /// Road-arm stiffness against arm angle for every station (eq 2, 3, 5; Figure 4).
    Stiffness(commands::StiffnessArgs),
    /// Run a parameter sweep (or a shard of one), or merge its results (`sweep merge DIR`).
    Sweep(sweep::SweepArgs),
}

/// Parse the arguments, run the command, print any error with its causes, and give the exit code.
pub fn main() -> ExitCode {
    if let Err(msg) = cpu_runs_this_build() {
        eprintln!("error: {msg}");
        return ExitCode::FAILURE;
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => commands::run(a),
        Command::Settle(a) => commands::settle(a),
        Command::Check(a) => commands::check(a),
        Command::Statics(a) => commands::statics(a),
        Command::Design(a) => commands::design(a),
        Command::Stiffness(a) => commands::stiffness(a),
        Command::Bench(a) => bench::bench(a),
        Command::Report(a) => commands::report(a),
        Command::PlateTest(a) => plate_test::plate_test(a),
        Command::Sweep(a) => sweep::sweep(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`tracksim statics --json | head`) is not a failure of ours.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            // Stopped by a signal: 128 + its number (130 for SIGINT, 143 for SIGTERM), as a shell
            // reports a process the signal ended, after the run finished what it writes.
            match simulate::STOP_SIGNAL.load(std::sync::atomic::Ordering::SeqCst) {
                sig @ 1..=127 => ExitCode::from(128 + sig as u8),
                _ => ExitCode::FAILURE,
            }
        }
    }
}

/// The workspace builds for x86-64-v3 (`.cargo/config.toml`). On an x86-64 CPU without AVX2 and
/// FMA the first such instruction would kill the process with SIGILL: say why instead, before any.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
fn cpu_runs_this_build() -> Result<(), String> {
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        Ok(())
    } else {
        Err(
            "this tracksim was built for x86-64-v3 (AVX2 and FMA), which this CPU does not have: \
             delete the [target] table in the repository's .cargo/config.toml and build again"
                .into(),
        )
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
fn cpu_runs_this_build() -> Result<(), String> {
    Ok(())
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    use std::io::ErrorKind::BrokenPipe;
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == BrokenPipe)
            || c.downcast_ref::<serde_json::Error>()
                .is_some_and(|j| j.io_error_kind() == Some(BrokenPipe))
    })
}
