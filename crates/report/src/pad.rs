//! The instrumented pad's trace (`/pad`) analysed: each road wheel's passage over the pad, its
//! peak platform-up force and pressure, the tension per run of the track, compared with the settled
//! state; a measured trace (CSV) read and overlaid, aligned by distance (the paper's Figure 8).
//! See `docs/instrumented-pad.md`.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use serde::Serialize;
use serde_json::Value;
use tracksim_record::pad::PadMsg;

use crate::{ReportError, plots};

/// The Figure 8 style plot.
pub const PAD_PNG: &str = "pad-drive-over.png";

/// Width of the centred moving average applied to the simulated trace before peaks and run
/// statistics are taken, s (a 10 Hz-class low-pass, like a strain-gauge amplifier's): the force
/// and tension read from the solver carry a step-to-step jitter of the light shoes.
pub const FILTER_S: f64 = 0.1;

/// A passage counts while the filtered platform-up force exceeds this fraction of the smallest
/// expected wheel peak.
pub const PASSAGE_THRESHOLD_REL: f64 = 0.5;

/// One road wheel's passage over the pad.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WheelPassage {
    /// Station label (`L3`).
    pub station: String,
    /// 1 at the front.
    pub index: usize,
    /// Distance driven at the peak, m.
    pub distance_m: f64,
    /// Simulated time at the peak, s.
    pub time_s: f64,
    /// Peak of the filtered platform-up force while this wheel was on the pad, N.
    pub peak_platform_up_n: f64,
    /// Peak of the filtered mean pressure in that passage, Pa.
    pub peak_pressure_pa: f64,
    /// The wheel's settled load, N.
    pub settled_load_n: f64,
    /// Share of a wheel's load a shoe carries when centred under it, from the settled shoe forces.
    pub centred_share: f64,
    /// `settled_load_n × centred_share`, N.
    pub expected_n: f64,
    /// `peak / expected − 1`.
    pub error_rel: f64,
}

/// The tension while the pad was in one run of the track.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunTension {
    /// `bottom`, `top`, `sprocket`, `idler`, `front`, `rear`.
    pub run: String,
    /// Samples in the run.
    pub samples: usize,
    /// Median of the filtered tension, N.
    pub median_n: f64,
    /// Smallest and largest filtered tension, N.
    pub min_n: f64,
    /// See `min_n`.
    pub max_n: f64,
}

/// A measured wheel peak against the simulated one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasuredComparison {
    /// Station label.
    pub station: String,
    /// Simulated peak, N.
    pub simulated_n: f64,
    /// Measured peak, N (None when the measured trace has fewer peaks).
    pub measured_n: Option<f64>,
    /// `simulated / measured − 1`.
    pub difference_rel: Option<f64>,
    /// Measured peak's distance after alignment, m.
    pub measured_distance_m: Option<f64>,
}

/// The analysis of a drive-over.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PadAnalysis {
    /// `left` or `right`.
    pub side: String,
    /// Shoe number.
    pub shoe: u32,
    /// Samples in the drive.
    pub samples: usize,
    /// Distance driven, m.
    pub distance_m: f64,
    /// Moving-average width, s.
    pub filter_s: f64,
    /// Share a centred shoe carries of the wheel's load (settled shoe forces).
    pub centred_share: f64,
    /// The settled wheel that gave it, and its offset from the shoe centre, m.
    pub centred_share_from: (String, f64),
    /// One per road wheel of the side, front first, when the pad passed under it.
    pub passages: Vec<WheelPassage>,
    /// Separate road-wheel passages counted in the trace (filtered force above the threshold while
    /// a road wheel is on the pad).
    pub peaks_counted: usize,
    /// Whether the passages come front wheel first, each after the one before.
    pub peaks_in_order: bool,
    /// Per run of the track.
    pub runs: Vec<RunTension>,
    /// The settled top-run tension (median over the settled top-run shoes' links), N.
    pub settled_top_run_tension_n: Option<f64>,
    /// Drive top-run median over the settled one, minus 1.
    pub top_run_vs_settled_rel: Option<f64>,
    /// Largest change of the filtered tension between two samples, N.
    pub max_tension_step_n: f64,
    /// Largest time between two samples, s.
    pub max_sample_gap_s: f64,
    /// The measured comparison, when a CSV was given.
    pub measured: Option<Vec<MeasuredComparison>>,
}

/// A measured pad trace (CSV, `docs/instrumented-pad.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredTrace {
    /// The file.
    pub path: PathBuf,
    /// Distance, m (given, or time × the drive's speed).
    pub distance_m: Vec<f64>,
    /// Platform force, N.
    pub force_n: Vec<f64>,
    /// Link tension, N (when the file has it).
    pub tension_n: Option<Vec<f64>>,
}

fn csv_err(path: &Path, line: usize, column: Option<&str>, message: String) -> ReportError {
    ReportError::Csv {
        file: path.to_path_buf(),
        line,
        column: column.map(str::to_string),
        message,
    }
}

impl MeasuredTrace {
    /// Read a measured trace. Comma separated, `#` starts a comment line, a header row naming the
    /// columns: `distance_m` or `time_s` (one of them), `platform_up_n` (or `force_n`), and
    /// optionally `link_tension_n` (or `tension_n`); other columns are ignored. A `time_s` column
    /// is turned into distance with `speed_mps` (the simulated drive's commanded speed).
    pub fn read(path: &Path, speed_mps: f64) -> Result<MeasuredTrace, ReportError> {
        let text = std::fs::read_to_string(path).map_err(|source| ReportError::Io {
            file: path.to_path_buf(),
            what: "reading the measured trace",
            source,
        })?;
        let mut header: Option<(usize, Vec<String>)> = None;
        let (mut d, mut f, mut t) = (Vec::new(), Vec::new(), Vec::new());
        let mut cols: Option<(usize, bool, usize, Option<usize>)> = None;
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            let Some((_, names)) = &header else {
                let names: Vec<String> = cells.iter().map(|c| c.to_string()).collect();
                let find = |n: &[&str]| names.iter().position(|c| n.contains(&c.as_str()));
                let (x, is_time) = match (find(&["distance_m"]), find(&["time_s"])) {
                    (Some(x), _) => (x, false),
                    (None, Some(x)) => (x, true),
                    (None, None) => {
                        return Err(csv_err(
                            path,
                            line_no,
                            None,
                            format!(
                                "the header needs a `distance_m` or a `time_s` column, found: {}",
                                names.join(", ")
                            ),
                        ));
                    }
                };
                let Some(fc) = find(&["platform_up_n", "force_n"]) else {
                    return Err(csv_err(
                        path,
                        line_no,
                        None,
                        format!(
                            "the header needs a `platform_up_n` (or `force_n`) column, found: {}",
                            names.join(", ")
                        ),
                    ));
                };
                let tc = find(&["link_tension_n", "tension_n"]);
                cols = Some((x, is_time, fc, tc));
                header = Some((line_no, names));
                continue;
            };
            let (x, is_time, fc, tc) = cols.expect("set with the header");
            if cells.len() != names.len() {
                return Err(csv_err(
                    path,
                    line_no,
                    None,
                    format!(
                        "{} fields, the header has {} ({})",
                        cells.len(),
                        names.len(),
                        names.join(", ")
                    ),
                ));
            }
            let num = |c: usize| -> Result<f64, ReportError> {
                let v: f64 = cells[c].parse().map_err(|_| {
                    csv_err(
                        path,
                        line_no,
                        Some(&names[c]),
                        format!("`{}` is not a number", cells[c]),
                    )
                })?;
                if !v.is_finite() {
                    return Err(csv_err(
                        path,
                        line_no,
                        Some(&names[c]),
                        format!("`{}` is not a finite number", cells[c]),
                    ));
                }
                Ok(v)
            };
            let xv = num(x)?;
            let xv = if is_time { xv * speed_mps } else { xv };
            if let Some(&last) = d.last()
                && xv < last
            {
                return Err(csv_err(
                    path,
                    line_no,
                    Some(&names[x]),
                    format!(
                        "{} goes back ({} after {})",
                        names[x],
                        cells[x],
                        if is_time { last / speed_mps } else { last }
                    ),
                ));
            }
            d.push(xv);
            f.push(num(fc)?);
            if let Some(tc) = tc {
                t.push(num(tc)?);
            }
        }
        if header.is_none() {
            return Err(csv_err(path, 1, None, "no header row".into()));
        }
        if d.len() < 2 {
            return Err(csv_err(
                path,
                text.lines().count().max(1),
                None,
                "fewer than two data rows".into(),
            ));
        }
        Ok(MeasuredTrace {
            path: path.to_path_buf(),
            distance_m: d,
            force_n: f,
            tension_n: cols.and_then(|c| c.3).map(|_| t),
        })
    }
}

/// Centred moving average over `width_s` of `v` sampled at `t`.
fn smooth(t: &[f64], v: &[f64], width_s: f64) -> Vec<f64> {
    let n = v.len();
    let mut out = Vec::with_capacity(n);
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0);
    for i in 0..n {
        while hi < n && t[hi] <= t[i] + 0.5 * width_s {
            sum += v[hi];
            hi += 1;
        }
        while t[lo] < t[i] - 0.5 * width_s {
            sum -= v[lo];
            lo += 1;
        }
        out.push(sum / (hi - lo) as f64);
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Contiguous ranges where `v > threshold`.
fn segments(v: &[f64], threshold: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &x) in v.iter().enumerate() {
        match (x > threshold, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, v.len()));
    }
    out
}

/// The settled state from the run summary (the `settle --json` object in `/result`).
struct Settled {
    /// (label, index, load) of the pad's side, front first.
    wheels: Vec<(String, usize, f64)>,
    share: f64,
    share_from: (String, f64),
    top_run_tension_n: Option<f64>,
}

fn settled(summary: &Value, side: &str, file: &Path) -> Result<Settled, ReportError> {
    let missing = |what: &str| ReportError::Content {
        file: file.to_path_buf(),
        message: format!("the run summary in /result has no {what}: cannot compare the pad trace"),
    };
    let stations = summary["stations"]
        .as_array()
        .ok_or_else(|| missing("stations"))?;
    let letter = if side == "left" { 'L' } else { 'R' };
    let wheels: Vec<(String, usize, f64)> = stations
        .iter()
        .filter(|s| s["side"] == side)
        .filter_map(|s| {
            let i = s["index"].as_u64()? as usize;
            Some((format!("{letter}{i}"), i, s["load_n"].as_f64()?))
        })
        .collect();
    let track = &summary["track"];
    let on = track["wheel_on_shoe"][side]
        .as_array()
        .ok_or_else(|| missing("track.wheel_on_shoe"))?;
    // Per wheel: the shoe that carries most of it, its share and its offset; the share at
    // centring is that of the wheel standing most nearly centred on a shoe.
    let mut best: Option<(f64, f64, String)> = None;
    for (label, _, _) in &wheels {
        let mine: Vec<(f64, f64)> = on
            .iter()
            .filter(|w| w["station"] == label.as_str())
            .filter_map(|w| Some((w["force_n"].as_f64()?, w["offset_m"].as_f64()?)))
            .collect();
        let total: f64 = mine.iter().map(|m| m.0).sum();
        if let Some(&(f, off)) = mine.iter().max_by(|a, b| a.0.total_cmp(&b.0))
            && total > 0.0
            && best.as_ref().is_none_or(|b| off.abs() < b.1.abs())
        {
            best = Some((f / total, off, label.clone()));
        }
    }
    let (share, off, from) = best.ok_or_else(|| missing("wheel forces on the shoes"))?;
    let runs = track["shoe_run"][side].as_array();
    let tension = track["tension_n"][side].as_array();
    let top_run_tension_n = match (runs, tension) {
        (Some(runs), Some(t)) => {
            let nb = t.len();
            let v: Vec<f64> = runs
                .iter()
                .enumerate()
                .filter(|(_, r)| *r == "top")
                .filter_map(|(k, _)| {
                    let a = t.get((2 * k + nb - 1) % nb)?.as_f64()?;
                    let b = t.get(2 * k)?.as_f64()?;
                    Some(0.5 * (a + b))
                })
                .collect();
            (!v.is_empty()).then(|| median(v))
        }
        _ => None,
    };
    Ok(Settled {
        wheels,
        share,
        share_from: (from, off),
        top_run_tension_n,
    })
}

/// Analyse the drive part of a pad trace. `summary` is the run's `/result` summary; `settle_end_s`
/// the simulated time the drive started; `pad_length_m` the pad's length along the track.
pub fn analyse(
    pad: &[PadMsg],
    summary: &Value,
    settle_end_s: f64,
    pad_length_m: f64,
    file: &Path,
) -> Result<PadAnalysis, ReportError> {
    let drive: Vec<&PadMsg> = pad.iter().filter(|m| m.time_s > settle_end_s).collect();
    let first = drive.first().ok_or_else(|| ReportError::Content {
        file: file.to_path_buf(),
        message: "the /pad series has no samples after the settle: no drive-over recorded".into(),
    })?;
    let side = first.side.clone();
    let st = settled(summary, &side, file)?;
    let t: Vec<f64> = drive.iter().map(|m| m.time_s).collect();
    let up = smooth(
        &t,
        &drive.iter().map(|m| m.platform_up_n).collect::<Vec<_>>(),
        FILTER_S,
    );
    let pr = smooth(
        &t,
        &drive.iter().map(|m| m.pressure_pa).collect::<Vec<_>>(),
        FILTER_S,
    );
    let ten = smooth(
        &t,
        &drive.iter().map(|m| m.link_tension_n).collect::<Vec<_>>(),
        FILTER_S,
    );
    let letter = if side == "left" { 'L' } else { 'R' };
    let mut passages = Vec::new();
    for (label, index, load) in &st.wheels {
        let body = format!("wheel_{label}");
        let mut peak: Option<usize> = None;
        for (i, m) in drive.iter().enumerate() {
            if m.on_pad.split(',').any(|b| b == body) && peak.is_none_or(|p| up[i] > up[p]) {
                peak = Some(i);
            }
        }
        let Some(p) = peak else { continue };
        let window = drive
            .iter()
            .enumerate()
            .filter(|(_, m)| m.on_pad.split(',').any(|b| b == body))
            .map(|(i, _)| pr[i])
            .fold(0.0, f64::max);
        let expected = load * st.share;
        passages.push(WheelPassage {
            station: format!("{letter}{index}"),
            index: *index,
            distance_m: drive[p].distance_m,
            time_s: drive[p].time_s,
            peak_platform_up_n: up[p],
            peak_pressure_pa: window,
            settled_load_n: *load,
            centred_share: st.share,
            expected_n: expected,
            error_rel: up[p] / expected - 1.0,
        });
    }
    let peaks_in_order = passages.len() == st.wheels.len()
        && passages
            .windows(2)
            .all(|w| w[0].index < w[1].index && w[0].distance_m < w[1].distance_m);
    let min_expected = st
        .wheels
        .iter()
        .map(|w| w.2 * st.share)
        .fold(f64::INFINITY, f64::min);
    // Road-wheel passages only: the idler and the rollers press on the platform too.
    let bottom_up: Vec<f64> = drive
        .iter()
        .zip(&up)
        .map(|(m, u)| {
            if m.on_pad.split(',').any(|b| b.starts_with("wheel_")) {
                *u
            } else {
                0.0
            }
        })
        .collect();
    // Segments closer than a pad length (in distance) are one passage: a wheel rolling off the
    // pad's edge can touch it again for a moment.
    let segs = segments(&bottom_up, PASSAGE_THRESHOLD_REL * min_expected);
    let pad_len = pad_length_m;
    let mut peaks_counted = 0;
    let mut last_end: Option<f64> = None;
    for (a, b) in segs {
        let (da, db) = (drive[a].distance_m, drive[b - 1].distance_m);
        if last_end.is_none_or(|e| da - e > pad_len) {
            peaks_counted += 1;
        }
        last_end = Some(db);
    }
    let mut runs: Vec<RunTension> = Vec::new();
    for run in ["top", "idler", "front", "bottom", "rear", "sprocket"] {
        let v: Vec<f64> = drive
            .iter()
            .zip(&ten)
            .filter(|(m, _)| m.run == run)
            .map(|(_, x)| *x)
            .collect();
        if v.is_empty() {
            continue;
        }
        runs.push(RunTension {
            run: run.into(),
            samples: v.len(),
            min_n: v.iter().copied().fold(f64::INFINITY, f64::min),
            max_n: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            median_n: median(v),
        });
    }
    let top = runs.iter().find(|r| r.run == "top").map(|r| r.median_n);
    let max_step = ten
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let max_gap = t.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    Ok(PadAnalysis {
        shoe: first.shoe,
        side,
        samples: drive.len(),
        distance_m: drive.last().map_or(0.0, |m| m.distance_m),
        filter_s: FILTER_S,
        centred_share: st.share,
        centred_share_from: st.share_from,
        passages,
        peaks_counted,
        peaks_in_order,
        runs,
        top_run_vs_settled_rel: match (top, st.top_run_tension_n) {
            (Some(a), Some(b)) => Some(a / b - 1.0),
            _ => None,
        },
        settled_top_run_tension_n: st.top_run_tension_n,
        max_tension_step_n: max_step,
        max_sample_gap_s: max_gap,
        measured: None,
    })
}

/// The measured trace's wheel peaks, aligned so that its first peak falls on the simulated first
/// peak's distance: (aligned distance, force) per peak, and the shift applied, m.
fn measured_peaks(m: &MeasuredTrace, first_sim_d: f64) -> (Vec<(f64, f64)>, f64) {
    let max = m.force_n.iter().copied().fold(0.0, f64::max);
    let segs = segments(&m.force_n, PASSAGE_THRESHOLD_REL * max);
    let mut peaks: Vec<(f64, f64)> = segs
        .iter()
        .map(|&(a, b)| {
            let (i, f) = (a..b)
                .map(|i| (i, m.force_n[i]))
                .max_by(|x, y| x.1.total_cmp(&y.1))
                .expect("non-empty segment");
            (m.distance_m[i], f)
        })
        .collect();
    let shift = peaks.first().map_or(0.0, |p| first_sim_d - p.0);
    for p in &mut peaks {
        p.0 += shift;
    }
    (peaks, shift)
}

/// Compare the measured peaks with the simulated passages, wheel by wheel in order; returns the
/// comparison and the distance shift applied to the measured trace.
pub fn compare(a: &PadAnalysis, m: &MeasuredTrace) -> (Vec<MeasuredComparison>, f64) {
    let first = a.passages.first().map_or(0.0, |p| p.distance_m);
    let (peaks, shift) = measured_peaks(m, first);
    let rows = a
        .passages
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mp = peaks.get(i);
            MeasuredComparison {
                station: p.station.clone(),
                simulated_n: p.peak_platform_up_n,
                measured_n: mp.map(|x| x.1),
                difference_rel: mp.map(|x| p.peak_platform_up_n / x.1 - 1.0),
                measured_distance_m: mp.map(|x| x.0),
            }
        })
        .collect();
    (rows, shift)
}

/// The Figure 8 style plot: platform-up force and link tension against distance, simulated
/// (filtered) and measured (shifted by `shift_m`).
pub fn plot(
    path: &Path,
    title: &str,
    pad: &[PadMsg],
    settle_end_s: f64,
    a: &PadAnalysis,
    measured: Option<(&MeasuredTrace, f64)>,
) -> Result<(), ReportError> {
    let drive: Vec<&PadMsg> = pad.iter().filter(|m| m.time_s > settle_end_s).collect();
    let t: Vec<f64> = drive.iter().map(|m| m.time_s).collect();
    let d: Vec<f64> = drive.iter().map(|m| m.distance_m).collect();
    let up = smooth(
        &t,
        &drive.iter().map(|m| m.platform_up_n).collect::<Vec<_>>(),
        FILTER_S,
    );
    let ten = smooth(
        &t,
        &drive.iter().map(|m| m.link_tension_n).collect::<Vec<_>>(),
        FILTER_S,
    );
    let mut f_max = up.iter().copied().fold(1.0, f64::max);
    let mut t_max = ten.iter().copied().fold(1.0, f64::max);
    let mut x_max = d.last().copied().unwrap_or(1.0);
    let mut x_min = 0.0f64;
    if let Some((m, s)) = measured {
        f_max = m.force_n.iter().copied().fold(f_max, f64::max);
        if let Some(tn) = &m.tension_n {
            t_max = tn.iter().copied().fold(t_max, f64::max);
        }
        x_max = x_max.max(m.distance_m.last().copied().unwrap_or(0.0) + s);
        x_min = x_min.min(m.distance_m.first().copied().unwrap_or(0.0) + s);
    }
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    plots::render_png(path, (plots::WIDTH, 900), |root| {
        let (top, bottom) = root.split_vertically(560);
        let mut c = ChartBuilder::on(&top)
            .caption(title, plots::font(24))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x_min..x_max, 0.0..f_max * 1.25e-3)?;
        c.configure_mesh()
            .x_desc("distance driven, m")
            .y_desc("wheel load on the pad (platform up), kN")
            .label_style(plots::font(15))
            .axis_desc_style(plots::font(17))
            .draw()?;
        c.draw_series(LineSeries::new(
            d.iter().zip(&up).map(|(x, y)| (*x, y * 1e-3)),
            blue.stroke_width(2),
        ))?
        .label(format!("simulated ({:.2} s moving average)", FILTER_S))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2)));
        for p in &a.passages {
            c.draw_series(std::iter::once(Circle::new(
                (p.distance_m, p.peak_platform_up_n * 1e-3),
                4,
                blue.filled(),
            )))?;
            c.draw_series(std::iter::once(Text::new(
                p.station.clone(),
                (p.distance_m, p.peak_platform_up_n * 1.08e-3),
                plots::font(15),
            )))?;
            c.draw_series(std::iter::once(PathElement::new(
                vec![
                    (p.distance_m - 0.15, p.expected_n * 1e-3),
                    (p.distance_m + 0.15, p.expected_n * 1e-3),
                ],
                BLACK.stroke_width(2),
            )))?;
        }
        if let Some((m, s)) = measured {
            c.draw_series(LineSeries::new(
                m.distance_m
                    .iter()
                    .zip(&m.force_n)
                    .map(|(x, y)| (x + s, y * 1e-3)),
                red.stroke_width(2),
            ))?
            .label(format!(
                "measured ({}, shifted {:+.2} m)",
                m.path
                    .file_name()
                    .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
                s
            ))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], red.stroke_width(2)));
        }
        c.draw_series(std::iter::once(PathElement::new(
            vec![(x_min, -1.0), (x_min, -1.0)],
            BLACK.stroke_width(2),
        )))?
        .label("settled wheel load × centred share")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(plots::font(14))
            .draw()?;

        let mut c = ChartBuilder::on(&bottom)
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(x_min..x_max, 0.0..t_max * 1.2e-3)?;
        c.configure_mesh()
            .x_desc("distance driven, m")
            .y_desc("link tension, kN")
            .label_style(plots::font(15))
            .axis_desc_style(plots::font(17))
            .draw()?;
        c.draw_series(LineSeries::new(
            d.iter().zip(&ten).map(|(x, y)| (*x, y * 1e-3)),
            blue.stroke_width(2),
        ))?;
        // The run the pad is in, labelled where it stays in it for at least 0.15 m.
        let mut start = 0;
        for i in 1..=drive.len() {
            if i == drive.len() || drive[i].run != drive[start].run {
                let (a, b) = (drive[start].distance_m, drive[i - 1].distance_m);
                if b - a >= 0.15 {
                    c.draw_series(std::iter::once(Text::new(
                        drive[start].run.clone(),
                        (a, t_max * 0.08e-3),
                        plots::font(14),
                    )))?;
                    c.draw_series(std::iter::once(PathElement::new(
                        vec![(a, t_max * 0.04e-3), (b, t_max * 0.04e-3)],
                        BLACK.stroke_width(1),
                    )))?;
                }
                start = i;
            }
        }
        if let Some((m, s)) = measured
            && let Some(tn) = &m.tension_n
        {
            c.draw_series(LineSeries::new(
                m.distance_m.iter().zip(tn).map(|(x, y)| (x + s, y * 1e-3)),
                red.stroke_width(2),
            ))?;
        }
        Ok(())
    })
}
