//! A scene's `[expect]` section checked against a settled run.

use tracksim_scene::{Expectations, Scene};
use tracksim_sim::SettleReport;
use tracksim_statics::Equilibrium;

/// One expectation, measured.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Verdict {
    /// What was expected, in the scene's words (`expect.loads_vs_statics_rel`).
    pub name: String,
    /// What the run gave.
    pub measured: String,
    /// The limit.
    pub limit: String,
    /// Whether it holds.
    pub pass: bool,
}

fn verdict(name: &str, measured: String, limit: String, pass: bool) -> Verdict {
    Verdict {
        name: format!("expect.{name}"),
        measured,
        limit,
        pass,
    }
}

/// Largest relative difference between the run's loads and `reference` (vehicle order).
fn max_rel(report: &SettleReport, reference: &[f64]) -> f64 {
    report
        .stations
        .iter()
        .zip(reference)
        .map(|(s, r)| ((s.load_n - r) / r).abs())
        .fold(0.0, f64::max)
}

/// Check every expectation the scene gives. `statics` is the analytic equilibrium of the model that
/// ran, when it exists: with the track when the track was simulated. `loads_vs_reference_rel`
/// applies to runs without the track only.
pub fn evaluate(
    scene: &Scene,
    report: &SettleReport,
    statics: Option<&Equilibrium>,
) -> Vec<Verdict> {
    let tracked = report.track.is_some();
    let e: &Expectations = scene.expect.for_run(tracked);
    let mut out = Vec::new();
    let no_statics = || "no analytic equilibrium".to_string();
    if let Some(want) = e.settled {
        out.push(verdict(
            "settled",
            report.settled.to_string(),
            want.to_string(),
            report.settled == want,
        ));
    }
    if let Some(t) = e.settle_within_s {
        let ok = report.settled && report.settle_sim_s <= t;
        out.push(verdict(
            "settle_within_s",
            format!("{:.3} s", report.settle_sim_s),
            format!("≤ {t} s"),
            ok,
        ));
    }
    if let Some(tol) = e.loads_vs_statics_rel {
        let v = match statics {
            Some(eq) => {
                let r: Vec<f64> = eq.stations.iter().map(|s| s.load_n).collect();
                let m = max_rel(report, &r);
                verdict(
                    "loads_vs_statics_rel",
                    format!("{:.4} %", 100.0 * m),
                    format!("≤ {:.4} %", 100.0 * tol),
                    m <= tol,
                )
            }
            None => verdict(
                "loads_vs_statics_rel",
                no_statics(),
                format!("≤ {:.4} %", 100.0 * tol),
                false,
            ),
        };
        out.push(v);
    }
    if let Some(tol) = e.ground_reaction_vs_weight_rel {
        let m = ((report.ground_reaction_n - report.weight_n) / report.weight_n).abs();
        out.push(verdict(
            "ground_reaction_vs_weight_rel",
            format!("{:.4} %", 100.0 * m),
            format!("≤ {:.4} %", 100.0 * tol),
            m <= tol,
        ));
    }
    for (name, tol, sim, analytic) in [
        (
            "pitch_vs_statics_deg",
            e.pitch_vs_statics_deg,
            report.hull.pitch_deg,
            statics.map(|s| s.pose.pitch_rad.to_degrees()),
        ),
        (
            "roll_vs_statics_deg",
            e.roll_vs_statics_deg,
            report.hull.roll_deg,
            statics.map(|s| s.pose.roll_rad.to_degrees()),
        ),
    ] {
        if let Some(tol) = tol {
            out.push(match analytic {
                Some(a) => {
                    let d = (sim - a).abs();
                    verdict(
                        name,
                        format!("{d:.5}° ({sim:+.4}° vs {a:+.4}°)"),
                        format!("≤ {tol}°"),
                        d <= tol,
                    )
                }
                None => verdict(name, no_statics(), format!("≤ {tol}°"), false),
            });
        }
    }
    for (name, band, v) in [
        ("pitch_deg", e.pitch_band_deg, report.hull.pitch_deg),
        ("roll_deg", e.roll_band_deg, report.hull.roll_deg),
    ] {
        if let Some([lo, hi]) = band {
            out.push(verdict(
                name,
                format!("{v:+.4}°"),
                format!("in [{lo}°, {hi}°]"),
                (lo..=hi).contains(&v),
            ));
        }
    }
    if let Some(tol) = e.max_spring_law_error_rel {
        let m = report.diagnostics.max_spring_law_error_rel;
        out.push(verdict(
            "max_spring_law_error_rel",
            format!("{m:.2e}"),
            format!("≤ {tol:.2e}"),
            m <= tol,
        ));
    }
    if let Some((loads, tol)) = &e.loads_n {
        let m = max_rel(report, loads);
        out.push(verdict(
            "loads_n",
            format!("{:.3} %", 100.0 * m),
            format!("≤ {:.3} %", 100.0 * tol),
            m <= *tol,
        ));
    }
    // The reference's calculated column is a bare-vehicle statics: it applies to runs without
    // the track (a tracked run's loads carry the track's weight and tension).
    if let (Some(tol), Some(table), false) = (e.loads_vs_reference_rel, &scene.reference, tracked) {
        let r: Vec<f64> = scene
            .vehicle
            .stations
            .iter()
            .map(|st| {
                table
                    .rows
                    .iter()
                    .find(|r| r.station == st.index)
                    .map_or(f64::NAN, |r| r.calculated_n)
            })
            .collect();
        let m = max_rel(report, &r);
        out.push(verdict(
            "loads_vs_reference_rel",
            format!("{:.3} %", 100.0 * m),
            format!("≤ {:.3} %", 100.0 * tol),
            m <= tol,
        ));
    }
    out
}
