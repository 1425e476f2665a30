//! `tracksim report`: a recording read back (with the `mcap` crate) and summarised in PNG plots
//! (plotters, with an embedded font so no system fonts are needed) and a Markdown file.
//!
//! [`report`] writes into the output directory:
//! - `wheel-loads.png`: per station, the simulated load of each side, the analytic statics, and,
//!   when the scene refers to a reference table (the paper's Table 1), its measured left, right
//!   and average loads and its calculated load;
//! - `settling.png`: the settling history, wheel loads and hull pitch/roll against time;
//! - `stiffness-ratio.png`: `c/c_s` against the arm angle for every station (Figure 4 of the
//!   paper, eq (5); for a hybrid unit the torsion bar's share);
//! - `report.md`: the tables and the pictures.
//!
//! [`sensitivity::sensitivity_png`] draws a sweep's sensitivity figure (`tracksim sweep merge`).
//!
//! The scene is loaded again from the text kept in the recording's `scene` metadata. Every file is
//! written whole or not at all (a temporary name, then a rename).
//!
//! ```no_run
//! let summary = tracksim_report::report("run.mcap", "run-report")?;
//! println!("{}", summary.markdown.display());
//! # Ok::<(), tracksim_report::ReportError>(())
//! ```

#![warn(missing_docs)]

mod error;
pub mod pad;
mod plots;
pub mod read;
pub mod sensitivity;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use serde::Serialize;
use tracksim_scene::{Scene, Side};
use tracksim_statics::Equilibrium;

pub use error::ReportError;
pub use read::Recording;

/// File names written by [`report`].
pub const WHEEL_LOADS_PNG: &str = "wheel-loads.png";
/// The settling history.
pub const SETTLING_PNG: &str = "settling.png";
/// Figure 4.
pub const STIFFNESS_PNG: &str = "stiffness-ratio.png";
/// The Markdown summary.
pub const REPORT_MD: &str = "report.md";

/// One station's loads in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StationRow {
    /// `L3`.
    pub label: String,
    /// `left` or `right`.
    pub side: String,
    /// 1 at the front.
    pub index: usize,
    /// Last recorded wheel load, N.
    pub simulated_load_n: f64,
    /// Last recorded arm angle, degrees.
    pub simulated_beta_deg: f64,
    /// Analytic statics, N (None when the statics have no solution).
    pub analytic_load_n: Option<f64>,
    /// Analytic arm angle, degrees.
    pub analytic_beta_deg: Option<f64>,
    /// Reference table: measured on this station's side, N.
    pub measured_n: Option<f64>,
    /// Reference table: measured average of both sides, N.
    pub measured_average_n: Option<f64>,
    /// Reference table: calculated, N.
    pub calculated_n: Option<f64>,
}

/// What [`report`] wrote and found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReportSummary {
    /// The recording read.
    pub recording: PathBuf,
    /// Scene name.
    pub scene: String,
    /// `complete`, `interrupted`, `failed` (or `unknown`).
    pub status: String,
    /// Simulated time of the last series sample, s.
    pub end_time_s: f64,
    /// The Markdown summary.
    pub markdown: PathBuf,
    /// The PNGs, in the order listed in the crate documentation.
    pub pictures: Vec<PathBuf>,
    /// Per station, in the scene's order.
    pub stations: Vec<StationRow>,
    /// Largest `|simulated/analytic − 1|` over the stations.
    pub max_load_error_vs_analytic_rel: Option<f64>,
    /// The instrumented pad's drive-over, when the recording has one.
    pub pad: Option<pad::PadAnalysis>,
}

/// The drive-over's analysis, its plot and its Markdown section, when the recording has a `/pad`
/// series with a drive.
fn pad_section(
    rec: &Recording,
    scene: &Scene,
    out: &Path,
    measured: Option<&Path>,
) -> Result<Option<(pad::PadAnalysis, PathBuf, String)>, ReportError> {
    if rec.pad.is_empty() {
        if let Some(m) = measured {
            return Err(ReportError::Content {
                file: rec.path.clone(),
                message: format!(
                    "no /pad series (the scene has no [track.instrumented_pad] or the track was not simulated): nothing to compare {} with",
                    m.display()
                ),
            });
        }
        return Ok(None);
    }
    let summary = rec
        .result
        .as_ref()
        .map(|r| r.summary.clone())
        .unwrap_or(serde_json::Value::Null);
    let settle_end = summary["settle_sim_s"].as_f64().unwrap_or(0.0);
    if summary["drive"].is_null() {
        if let Some(m) = measured {
            return Err(ReportError::Content {
                file: rec.path.clone(),
                message: format!(
                    "the recording has no drive-over (no `drive` in its summary): nothing to compare {} with",
                    m.display()
                ),
            });
        }
        return Ok(None);
    }
    let speed = summary["drive"]["speed_mps"].as_f64().unwrap_or(1.0);
    let pad_length = scene.track.as_ref().map_or(0.15, |t| t.pad_length_m);
    let mut a = pad::analyse(&rec.pad, &summary, settle_end, pad_length, &rec.path)?;
    let trace = measured
        .map(|m| pad::MeasuredTrace::read(m, speed))
        .transpose()?;
    let shift = trace.as_ref().map(|m| {
        let (rows, shift) = pad::compare(&a, m);
        a.measured = Some(rows);
        shift
    });
    let png = out.join(pad::PAD_PNG);
    let title = format!(
        "{}: instrumented pad ({} shoe {}) drive-over",
        scene.name, a.side, a.shoe
    );
    pad::plot(
        &png,
        &title,
        &rec.pad,
        settle_end,
        &a,
        trace.as_ref().zip(shift),
    )?;
    let mut md = String::new();
    let _ = writeln!(md, "\n## Instrumented pad: drive-over (Figure 8)\n");
    let _ = writeln!(
        md,
        "Pad: {} shoe {}, {} samples over {:.2} m driven; traces filtered with a {:.2} s centred \
         moving average. Centred share of a wheel's load on one shoe: {:.3} (settled wheel {}, \
         {:+.1} mm off the shoe centre). Road-wheel passages counted: {}; in order: {}.\n",
        a.side,
        a.shoe,
        a.samples,
        a.distance_m,
        a.filter_s,
        a.centred_share,
        a.centred_share_from.0,
        a.centred_share_from.1 * 1e3,
        a.peaks_counted,
        if a.peaks_in_order { "yes" } else { "**no**" }
    );
    let _ = writeln!(
        md,
        "| wheel | distance m | peak platform up kN | settled load kN | expected kN | difference | peak pressure kPa |\n|---|---|---|---|---|---|---|"
    );
    for p in &a.passages {
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:+.1} % | {:.0} |",
            p.station,
            p.distance_m,
            p.peak_platform_up_n * 1e-3,
            p.settled_load_n * 1e-3,
            p.expected_n * 1e-3,
            p.error_rel * 100.0,
            p.peak_pressure_pa * 1e-3
        );
    }
    let _ = writeln!(
        md,
        "\n| run | samples | median tension kN | min kN | max kN |\n|---|---|---|---|---|"
    );
    for r in &a.runs {
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.2} | {:.2} |",
            r.run,
            r.samples,
            r.median_n * 1e-3,
            r.min_n * 1e-3,
            r.max_n * 1e-3
        );
    }
    if let (Some(s), Some(e)) = (a.settled_top_run_tension_n, a.top_run_vs_settled_rel) {
        let _ = writeln!(
            md,
            "\nSettled top-run tension {:.2} kN; the drive's top-run median is {:+.1} % from it. Largest step of the filtered tension between samples: {:.2} kN; largest gap between samples {:.4} s.",
            s * 1e-3,
            e * 100.0,
            a.max_tension_step_n * 1e-3,
            a.max_sample_gap_s
        );
    }
    if let (Some(rows), Some(t)) = (&a.measured, &trace) {
        let _ = writeln!(
            md,
            "\nMeasured trace `{}`, shifted {:+.3} m so that its first peak falls on the simulated first peak.\n\n| wheel | simulated kN | measured kN | simulated − measured | measured at m |\n|---|---|---|---|---|",
            t.path.display(),
            shift.unwrap_or(0.0)
        );
        for r in rows {
            let _ = writeln!(
                md,
                "| {} | {:.2} | {} | {} | {} |",
                r.station,
                r.simulated_n * 1e-3,
                r.measured_n
                    .map_or("–".into(), |v| format!("{:.2}", v * 1e-3)),
                r.difference_rel
                    .map_or("–".into(), |v| format!("{:+.1} %", v * 100.0)),
                r.measured_distance_m
                    .map_or("–".into(), |v| format!("{v:.2}"))
            );
        }
    }
    let _ = writeln!(md, "\n![pad drive-over]({})", pad::PAD_PNG);
    Ok(Some((a, png, md)))
}

/// Read `mcap_path` and write the plots and `report.md` into `out_dir` (created if missing).
pub fn report(
    mcap_path: impl AsRef<Path>,
    out_dir: impl AsRef<Path>,
) -> Result<ReportSummary, ReportError> {
    report_with(mcap_path, out_dir, None)
}

/// [`report`], and, when the recording has an instrumented pad's drive-over, its analysis and the
/// Figure 8 style plot ([`pad::PAD_PNG`]), with the measured trace `measured` (CSV) overlaid.
pub fn report_with(
    mcap_path: impl AsRef<Path>,
    out_dir: impl AsRef<Path>,
    measured: Option<&Path>,
) -> Result<ReportSummary, ReportError> {
    let rec = Recording::read(mcap_path.as_ref())?;
    let out = out_dir.as_ref();
    std::fs::create_dir_all(out).map_err(|source| ReportError::Io {
        file: out.to_path_buf(),
        what: "creating the report directory",
        source,
    })?;
    let scene = rec.scene()?;
    // The statics of the model the run simulated: on its track when it ran on it (a `/track`
    // series), as the settle JSON and the recording's `statics_load_n`.
    let on_track = rec.message_counts.get("/track").is_some_and(|&n| n > 0);
    let statics =
        tracksim_statics::solve_model(&scene.vehicle, scene.track.as_ref().filter(|_| on_track))
            .ok();
    let rows = station_rows(&rec, &scene, statics.as_ref())?;
    let mut pictures = vec![
        out.join(WHEEL_LOADS_PNG),
        out.join(SETTLING_PNG),
        out.join(STIFFNESS_PNG),
    ];
    plot_wheel_loads(&pictures[0], &scene, &rows)?;
    plot_settling(&pictures[1], &rec)?;
    plot_stiffness(&pictures[2], &scene, &rows)?;
    let pad = pad_section(&rec, &scene, out, measured)?;
    if let Some((_, p, _)) = &pad {
        pictures.push(p.clone());
    }
    let max_err = rows
        .iter()
        .map(|r| {
            r.analytic_load_n
                .map(|a| (r.simulated_load_n / a - 1.0).abs())
        })
        .collect::<Option<Vec<f64>>>()
        .map(|v| v.into_iter().fold(0.0, f64::max));
    let summary = ReportSummary {
        recording: rec.path.clone(),
        scene: scene.name.clone(),
        status: rec.status().to_string(),
        end_time_s: rec.stations.last().map_or(0.0, |s| s.time_s),
        markdown: out.join(REPORT_MD),
        pictures,
        stations: rows,
        max_load_error_vs_analytic_rel: max_err,
        pad: pad.as_ref().map(|p| p.0.clone()),
    };
    let mut md = markdown(&rec, &scene, statics.as_ref(), &summary);
    if let Some((_, _, text)) = &pad {
        md.push_str(text);
    }
    write_atomic(&summary.markdown, md.as_bytes())?;
    Ok(summary)
}

/// Write `bytes` to `path` whole or not at all ([`tracksim_record::atomic`]).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    tracksim_record::atomic::write_whole(path, bytes).map_err(|e| ReportError::Io {
        file: e.file,
        what: e.what,
        source: e.source,
    })
}

fn station_rows(
    rec: &Recording,
    scene: &Scene,
    statics: Option<&Equilibrium>,
) -> Result<Vec<StationRow>, ReportError> {
    let last = rec.stations.last().ok_or_else(|| ReportError::Content {
        file: rec.path.clone(),
        message: "no /stations messages: nothing was simulated".into(),
    })?;
    if last.stations.len() != scene.vehicle.stations.len() {
        return Err(ReportError::Content {
            file: rec.path.clone(),
            message: format!(
                "/stations has {} stations, the recorded scene {}",
                last.stations.len(),
                scene.vehicle.stations.len()
            ),
        });
    }
    Ok(last
        .stations
        .iter()
        .zip(&scene.vehicle.stations)
        .enumerate()
        .map(|(i, (m, st))| {
            let reference = scene
                .reference
                .as_ref()
                .and_then(|t| t.rows.iter().find(|r| r.station == st.index));
            let a = statics.map(|eq| &eq.stations[i]);
            StationRow {
                label: m.label.clone(),
                side: m.side.clone(),
                index: st.index,
                simulated_load_n: m.load_n,
                simulated_beta_deg: m.beta_deg,
                analytic_load_n: a.map(|a| a.load_n),
                analytic_beta_deg: a.map(|a| a.beta_rad.to_degrees()),
                measured_n: reference.map(|r| match st.side {
                    Side::Left => r.left_n,
                    Side::Right => r.right_n,
                }),
                measured_average_n: reference.map(|r| r.average_n),
                calculated_n: reference.map(|r| r.calculated_n),
            }
        })
        .collect())
}

fn side_rows<'a>(rows: &'a [StationRow], side: &'a str) -> impl Iterator<Item = &'a StationRow> {
    rows.iter().filter(move |r| r.side == side)
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn plot_wheel_loads(path: &Path, scene: &Scene, rows: &[StationRow]) -> Result<(), ReportError> {
    let n = rows.iter().map(|r| r.index).max().unwrap_or(0);
    let value = |side: &str, f: &dyn Fn(&StationRow) -> Option<f64>| -> Vec<Option<f64>> {
        (1..=n)
            .map(|i| side_rows(rows, side).find(|r| r.index == i).and_then(f))
            .collect()
    };
    let mut series: Vec<(String, RGBColor, Vec<Option<f64>>)> = vec![
        (
            "simulated, left".into(),
            RGBColor(31, 119, 180),
            value("left", &|r| Some(r.simulated_load_n)),
        ),
        (
            "simulated, right".into(),
            RGBColor(120, 175, 220),
            value("right", &|r| Some(r.simulated_load_n)),
        ),
        (
            "analytic statics, left".into(),
            RGBColor(44, 160, 44),
            value("left", &|r| r.analytic_load_n),
        ),
    ];
    let has_reference = rows.iter().any(|r| r.measured_n.is_some());
    let reference = scene.reference.as_ref().map_or("", |t| t.source.as_str());
    if has_reference {
        series.push((
            format!("{reference}: measured, left"),
            RGBColor(214, 39, 40),
            value("left", &|r| r.measured_n),
        ));
        series.push((
            format!("{reference}: measured, right"),
            RGBColor(240, 140, 140),
            value("right", &|r| r.measured_n),
        ));
        series.push((
            format!("{reference}: measured average"),
            RGBColor(148, 103, 189),
            value("left", &|r| r.measured_average_n),
        ));
    }
    let calculated = value("left", &|r| r.calculated_n);
    let y_max = series
        .iter()
        .flat_map(|s| s.2.iter().flatten())
        .chain(calculated.iter().flatten())
        .fold(0.0f64, |a, &b| a.max(b))
        * 1.45e-3;
    let title = format!("{}: wheel loads per station", scene.name);
    plots::render_png(path, (plots::WIDTH, plots::HEIGHT), |root| -> DrawResult {
        let mut chart = ChartBuilder::on(root)
            .caption(title, plots::font(26))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.5f64..(n as f64 + 0.5), 0.0f64..y_max.max(1.0))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|x| format!("{}", x.round() as i64))
            .x_desc("station (1 = front)")
            .y_desc("vertical wheel load, kN")
            .label_style(plots::font(16))
            .axis_desc_style(plots::font(18))
            .draw()?;
        let k = series.len() as f64;
        let w = 0.8 / k;
        for (j, (name, col, vals)) in series.iter().enumerate() {
            let col = *col;
            let bars = vals.iter().enumerate().filter_map(|(i, v)| {
                v.map(|v| {
                    let x0 = (i + 1) as f64 - 0.4 + j as f64 * w;
                    Rectangle::new([(x0, 0.0), (x0 + w * 0.92, v * 1e-3)], col.filled())
                })
            });
            chart
                .draw_series(bars)?
                .label(name.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], col.filled()));
        }
        if calculated.iter().any(Option::is_some) {
            let marks = calculated.iter().enumerate().filter_map(|(i, v)| {
                v.map(|v| {
                    let x = (i + 1) as f64;
                    PathElement::new(
                        vec![(x - 0.42, v * 1e-3), (x + 0.42, v * 1e-3)],
                        BLACK.stroke_width(3),
                    )
                })
            });
            chart
                .draw_series(marks)?
                .label(format!("{reference}: calculated"))
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 14, y)], BLACK.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(plots::font(15))
            .draw()?;
        Ok(())
    })
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-6 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn plot_settling(path: &Path, rec: &Recording) -> Result<(), ReportError> {
    let t_end = rec.stations.last().map_or(1.0, |s| s.time_s).max(1e-3);
    let t0 = rec.stations.first().map_or(0.0, |s| s.time_s);
    let n = rec.stations.first().map_or(0, |s| s.stations.len());
    let (l_lo, l_hi) = range(
        rec.stations
            .iter()
            .flat_map(|m| m.stations.iter().map(|s| s.load_n * 1e-3)),
    );
    let (p_lo, p_hi) = range(
        rec.hull
            .iter()
            .flat_map(|h| [h.pitch_deg, h.roll_deg].into_iter()),
    );
    let scene = rec.meta("scene", "name").unwrap_or("recording").to_string();
    let status = rec.status().to_string();
    plots::render_png(path, (plots::WIDTH, 900), |root| -> DrawResult {
        let (top, bottom) = root.split_vertically(520);
        let mut chart = ChartBuilder::on(&top)
            .caption(
                format!("{scene}: settling history ({status})"),
                plots::font(26),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t_end, l_lo.max(0.0)..l_hi)?;
        chart
            .configure_mesh()
            .x_desc("simulated time, s")
            .y_desc("wheel load, kN")
            .label_style(plots::font(16))
            .axis_desc_style(plots::font(18))
            .draw()?;
        for k in 0..n {
            let Some(first) = rec.stations.first() else {
                break;
            };
            let s = &first.stations[k];
            let col = plots::colour(s.index.saturating_sub(1) as usize);
            let pts: Vec<(f64, f64)> = rec
                .stations
                .iter()
                .map(|m| (m.time_s, m.stations[k].load_n * 1e-3))
                .collect();
            let label = s.label.clone();
            if s.side == "left" {
                chart
                    .draw_series(LineSeries::new(pts, col.stroke_width(2)))?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2))
                    });
            } else {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, col.stroke_width(1)))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(plots::font(14))
            .draw()?;
        root.draw(&Text::new(
            "solid: left side (legend), dashed: right side",
            (100, 500),
            plots::font(14),
        ))?;

        let mut chart = ChartBuilder::on(&bottom)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t_end, p_lo..p_hi)?;
        chart
            .configure_mesh()
            .x_desc("simulated time, s")
            .y_desc("hull angle, degrees")
            .label_style(plots::font(16))
            .axis_desc_style(plots::font(18))
            .draw()?;
        let pitch: Vec<(f64, f64)> = rec.hull.iter().map(|h| (h.time_s, h.pitch_deg)).collect();
        let roll: Vec<(f64, f64)> = rec.hull.iter().map(|h| (h.time_s, h.roll_deg)).collect();
        chart
            .draw_series(LineSeries::new(pitch, RED.stroke_width(2)))?
            .label("pitch (positive nose down)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(roll, BLUE.stroke_width(2)))?
            .label("roll (positive right side down)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(plots::font(14))
            .draw()?;
        Ok(())
    })
}

/// Figure 4: `c/c_s` against β over each station's travel (bump to rebound stop), with `c_s` at
/// the static angle (analytic, else the last simulated angle).
fn plot_stiffness(path: &Path, scene: &Scene, rows: &[StationRow]) -> Result<(), ReportError> {
    struct Curve {
        label: String,
        index: usize,
        left: bool,
        points: Vec<(f64, f64)>,
        static_beta_deg: f64,
    }
    let curves: Vec<Curve> = scene
        .vehicle
        .stations
        .iter()
        .zip(rows)
        .map(|(st, r)| {
            let bs = r
                .analytic_beta_deg
                .unwrap_or(r.simulated_beta_deg)
                .to_radians();
            let (lo, hi) = (st.arm.bump_stop_rad, st.arm.rebound_stop_rad);
            let pts = (0..=200)
                .map(|k| lo + (hi - lo) * k as f64 / 200.0)
                .map(|b| {
                    (
                        b.to_degrees(),
                        tracksim_statics::stiffness::stiffness_ratio(st, b, bs),
                    )
                })
                .filter(|p| p.1.is_finite())
                .collect();
            Curve {
                label: r.label.clone(),
                index: r.index,
                left: r.side == "left",
                points: pts,
                static_beta_deg: bs.to_degrees(),
            }
        })
        .collect();
    let (x_lo, x_hi) = range(curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
    let (y_lo, y_hi) = range(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
    let (y_lo, y_hi) = (y_lo.max(0.0), y_hi.min(5.0));
    let title = format!("{}: c/c_s against arm angle (eq 5, Figure 4)", scene.name);
    plots::render_png(path, (plots::WIDTH, plots::HEIGHT), |root| -> DrawResult {
        let mut chart = ChartBuilder::on(root)
            .caption(title, plots::font(26))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
        chart
            .configure_mesh()
            .x_desc("arm angle β below the hull's horizontal, degrees")
            .y_desc("c / c_s")
            .label_style(plots::font(16))
            .axis_desc_style(plots::font(18))
            .draw()?;
        for Curve {
            label,
            index,
            left,
            points: pts,
            static_beta_deg: bs,
        } in &curves
        {
            let col = plots::colour(index.saturating_sub(1));
            let pts: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|p| p.1 >= y_lo && p.1 <= y_hi)
                .collect();
            if *left {
                chart
                    .draw_series(LineSeries::new(pts, col.stroke_width(2)))?
                    .label(format!("{label} (β_s = {bs:.2}°)"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2))
                    });
            } else {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, col.stroke_width(1)))?;
            }
            chart.draw_series(std::iter::once(Circle::new((*bs, 1.0), 4, col.filled())))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(plots::font(14))
            .draw()?;
        Ok(())
    })
}

fn kn(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{:.2}", v * 1e-3))
}

fn pct(a: f64, b: Option<f64>) -> String {
    b.map_or("–".into(), |b| format!("{:+.3}", (a / b - 1.0) * 100.0))
}

fn markdown(
    rec: &Recording,
    scene: &Scene,
    statics: Option<&Equilibrium>,
    s: &ReportSummary,
) -> String {
    let mut md = String::new();
    let m = |r: &str, k: &str| rec.meta(r, k).unwrap_or("–").to_string();
    let _ = writeln!(md, "# tracksim report: {}\n", scene.name);
    let _ = writeln!(md, "{}\n", scene.description);
    let _ = writeln!(md, "| | |\n|---|---|");
    let _ = writeln!(md, "| recording | `{}` |", rec.path.display());
    let _ = writeln!(md, "| status | **{}** |", s.status);
    if let Some(r) = &rec.result
        && !r.reason.is_empty()
    {
        let _ = writeln!(md, "| reason | {} |", r.reason);
    }
    let _ = writeln!(md, "| scene file | `{}` |", m("scene", "path"));
    let _ = writeln!(md, "| tracksim | {} |", m("tracksim", "tracksim_version"));
    let _ = writeln!(md, "| simulated | {:.3} s |", s.end_time_s);
    let _ = writeln!(
        md,
        "| solver | dt {} s, {} substeps, {} PGS iterations, contact {} Hz / ζ {}, {} thread(s) |",
        m("solver", "dt_s"),
        m("solver", "substeps"),
        m("solver", "internal_pgs_iterations"),
        m("solver", "contact_natural_frequency_hz"),
        m("solver", "contact_damping_ratio"),
        m("tracksim", "threads"),
    );
    if let Some(summary) = rec.result.as_ref().map(|r| &r.summary)
        && let Some(settled) = summary.get("settled").and_then(|v| v.as_bool())
    {
        {
            let t = summary.get("settle_sim_s").and_then(|v| v.as_f64());
            let _ = writeln!(
                md,
                "| settled | {}{} |",
                if settled { "yes" } else { "**no**" },
                t.map_or(String::new(), |t| format!(", after {t:.3} s simulated"))
            );
        }
    }
    if let (Some(h), Some(g)) = (rec.hull.last(), rec.ground.last()) {
        let _ = writeln!(
            md,
            "| hull | pitch {:+.4}°, roll {:+.4}°, clearance {:.4} m, CG height {:.4} m{} |",
            h.pitch_deg,
            h.roll_deg,
            h.clearance_m,
            h.height_m,
            statics.map_or(String::new(), |eq| format!(
                " (analytic: pitch {:+.4}°, roll {:+.4}°, clearance {:.4} m)",
                eq.pose.pitch_rad.to_degrees(),
                eq.pose.roll_rad.to_degrees(),
                eq.pose.clearance_m
            ))
        );
        let _ = writeln!(
            md,
            "| ground reaction | {:.1} N for a weight of {:.1} N ({:+.4} %) |",
            g.ground_reaction_n,
            g.weight_n,
            g.reaction_error_rel * 100.0
        );
    }
    let _ = writeln!(md, "\n## Wheel loads\n");
    let reference = scene.reference.as_ref().map(|t| t.source.clone());
    let _ = writeln!(
        md,
        "Loads in kN at the end of the recording; Δ against the analytic statics{}.\n",
        reference.as_ref().map_or(String::new(), |r| format!(
            " and against the measured average of `{r}` (the paper's Table 1 as printed, with its print defects)"
        ))
    );
    let mut head =
        "| station | simulated L | simulated R | analytic L | analytic R | Δ L % | Δ R % |"
            .to_string();
    let mut rule = "|---|---:|---:|---:|---:|---:|---:|".to_string();
    if reference.is_some() {
        head.push_str(
            " measured L | measured R | measured avg | calculated | sim avg vs measured avg % |",
        );
        rule.push_str("---:|---:|---:|---:|---:|");
    }
    let _ = writeln!(md, "{head}\n{rule}");
    let n = s.stations.iter().map(|r| r.index).max().unwrap_or(0);
    let (mut tot_l, mut tot_r) = (0.0, 0.0);
    for i in 1..=n {
        let l = side_rows(&s.stations, "left").find(|r| r.index == i);
        let r = side_rows(&s.stations, "right").find(|r| r.index == i);
        let sim = |x: Option<&StationRow>| x.map(|x| x.simulated_load_n);
        tot_l += sim(l).unwrap_or(0.0);
        tot_r += sim(r).unwrap_or(0.0);
        let d = |x: Option<&StationRow>| {
            x.map_or("–".into(), |x| pct(x.simulated_load_n, x.analytic_load_n))
        };
        let _ = write!(
            md,
            "| {i} | {} | {} | {} | {} | {} | {} |",
            kn(sim(l)),
            kn(sim(r)),
            kn(l.and_then(|x| x.analytic_load_n)),
            kn(r.and_then(|x| x.analytic_load_n)),
            d(l),
            d(r)
        );
        if reference.is_some() {
            let avg = match (sim(l), sim(r)) {
                (Some(a), Some(b)) => Some(0.5 * (a + b)),
                (a, b) => a.or(b),
            };
            let _ = write!(
                md,
                " {} | {} | {} | {} | {} |",
                kn(l.and_then(|x| x.measured_n)),
                kn(r.and_then(|x| x.measured_n)),
                kn(l.or(r).and_then(|x| x.measured_average_n)),
                kn(l.or(r).and_then(|x| x.calculated_n)),
                avg.map_or("–".into(), |a| pct(
                    a,
                    l.or(r).and_then(|x| x.measured_average_n)
                ))
            );
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "| **total** | {:.2} | {:.2} | | | | |{}",
        tot_l * 1e-3,
        tot_r * 1e-3,
        if reference.is_some() {
            " | | | | |"
        } else {
            ""
        }
    );
    if let Some(e) = s.max_load_error_vs_analytic_rel {
        let _ = writeln!(
            md,
            "\nLargest difference from the analytic statics: {:.4} %.",
            e * 100.0
        );
    }
    let _ = writeln!(md, "\n![wheel loads]({WHEEL_LOADS_PNG})\n");
    let _ = writeln!(md, "## Settling history\n");
    let _ = writeln!(
        md,
        "Wheel loads and hull pitch and roll against simulated time ({} samples).\n\n![settling]({SETTLING_PNG})\n",
        rec.stations.len()
    );
    let _ = writeln!(md, "## Stiffness ratio (Figure 4)\n");
    let _ = writeln!(
        md,
        "`c/c_s` of eq (5) against the arm angle over each station's travel (bump to rebound stop), \
         `c_s` at the static angle β_s (dot; the analytic statics' angle). For a hybrid unit this is \
         its torsion bar's share.\n\n![c/c_s]({STIFFNESS_PNG})"
    );
    md
}
