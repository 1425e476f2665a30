//! The sensitivity figure of a sweep (`tracksim sweep merge`): each wheel's load and the hull's
//! pitch against each varied key, one column of panels per key, in the report's style.

use std::path::Path;

use plotters::prelude::*;

use crate::ReportError;
use crate::plots;

/// What the figure shows, over the cases with a result (every vector as long as `pitch_deg`).
#[derive(Debug, Clone)]
pub struct SensitivityData<'a> {
    /// The title.
    pub title: &'a str,
    /// Each varied key and its value per case.
    pub keys: &'a [(String, Vec<f64>)],
    /// Each station's label (`L1`…, `R1`…) and its load per case, N.
    pub loads_n: &'a [(String, Vec<f64>)],
    /// The hull's pitch per case, degrees.
    pub pitch_deg: &'a [f64],
}

/// The range of finite values, widened a little (and made non-empty).
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.05 * lo.abs().max(1e-3)
    };
    (lo - pad, hi + pad)
}

/// Write the sensitivity figure to `path` (PNG, written whole): a row of wheel-load panels (kN,
/// the station's colour by its index along the side, the left side filled, the right side hollow)
/// above a row of hull-pitch panels, one column per key.
pub fn sensitivity_png(path: &Path, data: &SensitivityData<'_>) -> Result<(), ReportError> {
    let columns = data.keys.len().max(1);
    let panel_w = match columns {
        0..=2 => 600,
        3..=4 => 420,
        _ => 330,
    };
    let size = ((panel_w * columns as u32).max(900), 820);
    let (load_lo, load_hi) = span(
        data.loads_n
            .iter()
            .flat_map(|s| s.1.iter().map(|q| q * 1e-3)),
    );
    let (pitch_lo, pitch_hi) = span(data.pitch_deg.iter().copied());
    plots::render_png(path, size, |root| {
        let root = root.titled(data.title, plots::font(24))?;
        let (top, bottom) = root.split_vertically(size.1 as i32 / 2 - 10);
        let tops = top.split_evenly((1, columns));
        let bottoms = bottom.split_evenly((1, columns));
        for (c, (key, x)) in data.keys.iter().enumerate() {
            let (x_lo, x_hi) = span(x.iter().copied());
            let mut chart = ChartBuilder::on(&tops[c])
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(if c == 0 { 60 } else { 45 })
                .build_cartesian_2d(x_lo..x_hi, load_lo..load_hi)?;
            chart
                .configure_mesh()
                .x_labels(5)
                .y_labels(6)
                .y_desc(if c == 0 { "wheel load, kN" } else { "" })
                .label_style(plots::font(13))
                .axis_desc_style(plots::font(15))
                .draw()?;
            for (label, q) in data.loads_n {
                let index: usize = label[1..].parse().unwrap_or(1);
                let col = plots::colour(index.saturating_sub(1));
                let filled = label.starts_with('L');
                let points = x
                    .iter()
                    .zip(q)
                    .filter(|(_, q)| q.is_finite())
                    .map(move |(&x, &q)| {
                        let style = if filled {
                            col.mix(0.7).filled()
                        } else {
                            col.stroke_width(1)
                        };
                        Circle::new((x, q * 1e-3), 2, style)
                    });
                let drawn = chart.draw_series(points)?;
                if c == 0 && filled {
                    drawn
                        .label(format!("station {index}"))
                        .legend(move |(x, y)| Circle::new((x + 8, y), 4, col.filled()));
                }
            }
            if c == 0 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperLeft)
                    .label_font(plots::font(12))
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()?;
            }
            let mut chart = ChartBuilder::on(&bottoms[c])
                .margin(10)
                .x_label_area_size(55)
                .y_label_area_size(if c == 0 { 60 } else { 45 })
                .build_cartesian_2d(x_lo..x_hi, pitch_lo..pitch_hi)?;
            chart
                .configure_mesh()
                .x_labels(5)
                .y_labels(6)
                .x_desc(key.as_str())
                .y_desc(if c == 0 { "hull pitch, °" } else { "" })
                .label_style(plots::font(13))
                .axis_desc_style(plots::font(15))
                .draw()?;
            chart.draw_series(
                x.iter()
                    .zip(data.pitch_deg)
                    .filter(|(_, p)| p.is_finite())
                    .map(|(&x, &p)| Circle::new((x, p), 2, RGBColor(60, 60, 60).mix(0.6).filled())),
            )?;
        }
        Ok(())
    })
}
