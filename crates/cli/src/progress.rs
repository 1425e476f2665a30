//! Progress of long runs on stderr: a bar on a terminal once a run has taken a second, plain lines
//! (every tenth of the way) when stderr is not a terminal, as in CI.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Reports the progress of one run.
pub struct Progress {
    label: String,
    started: Instant,
    bar: Option<ProgressBar>,
    terminal: bool,
    quiet: bool,
    next_line_fraction: f64,
}

const SHOW_AFTER: Duration = Duration::from_secs(1);

impl Progress {
    /// A reporter for the run called `label`; `quiet` silences it altogether.
    pub fn new(label: &str, quiet: bool) -> Progress {
        Progress {
            label: label.to_string(),
            started: Instant::now(),
            bar: None,
            terminal: std::io::stderr().is_terminal(),
            quiet,
            next_line_fraction: 0.1,
        }
    }

    /// Simulated time `t_s` reached, `fraction` of the longest run done.
    pub fn update(&mut self, t_s: f64, fraction: f64) {
        if self.quiet || self.started.elapsed() < SHOW_AFTER {
            return;
        }
        if self.terminal {
            let bar = self.bar.get_or_insert_with(|| {
                let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
                bar.set_style(
                    ProgressStyle::with_template("{prefix} [{bar:30}] {msg} ({elapsed})")
                        .expect("valid template")
                        .progress_chars("=> "),
                );
                bar.set_prefix(self.label.clone());
                bar
            });
            bar.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
            bar.set_message(format!("t = {t_s:.2} s"));
        } else if fraction >= self.next_line_fraction {
            eprintln!(
                "{}: t = {t_s:.2} s ({:.0} % of the time limit)",
                self.label,
                100.0 * fraction
            );
            while self.next_line_fraction <= fraction {
                self.next_line_fraction += 0.1;
            }
        }
    }

    /// Distance `distance_m` driven, `fraction` of the drive done.
    pub fn update_distance(&mut self, distance_m: f64, fraction: f64) {
        if self.quiet || self.started.elapsed() < SHOW_AFTER {
            return;
        }
        if self.terminal {
            self.update(0.0, fraction);
            if let Some(bar) = &self.bar {
                bar.set_message(format!("{distance_m:.2} m"));
            }
        } else if fraction >= self.next_line_fraction {
            eprintln!(
                "{}: {distance_m:.2} m driven ({:.0} %, {:.0} s wall)",
                self.label,
                100.0 * fraction,
                self.started.elapsed().as_secs_f64()
            );
            while self.next_line_fraction <= fraction {
                self.next_line_fraction += 0.1;
            }
        }
    }

    /// The run is over.
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}
