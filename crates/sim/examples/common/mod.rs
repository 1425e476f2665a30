//! What the figure examples share: their command line (`[OUT_DIR] [FONT.ttf]`, defaults
//! `docs/img` and DejaVu Sans), the font registration plotters needs, and the median of timings.

use plotters::style::{FontStyle, register_font};

/// Read `[OUT_DIR] [FONT.ttf]` from the command line, register the font as plotters'
/// `sans-serif`, create the output folder and return it. Not every example takes its output so.
#[allow(dead_code)]
pub fn figure_output() -> Result<String, Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "docs/img".into());
    let font = args.next().unwrap_or_else(|| DEFAULT_FONT.into());
    register_sans_serif(&font)?;
    std::fs::create_dir_all(&out)?;
    Ok(out)
}

/// The default font of the figures.
pub const DEFAULT_FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Register the TrueType font at `path` as plotters' `sans-serif`.
pub fn register_sans_serif(path: &str) -> Result<(), Box<dyn std::error::Error>> {
    let bytes: &'static [u8] = Box::leak(
        std::fs::read(path)
            .map_err(|e| format!("{path}: {e}"))?
            .into_boxed_slice(),
    );
    register_font("sans-serif", FontStyle::Normal, bytes)
        .map_err(|_| format!("{path}: bad font"))?;
    Ok(())
}

/// The median of `v` (NaN when empty). Not every example takes medians.
#[allow(dead_code)]
pub fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}
