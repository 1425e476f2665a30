//! What the figure examples share: their command line (`[OUT_DIR] [FONT.ttf]`, defaults
//! `docs/img` and DejaVu Sans) and the font registration plotters needs.

use plotters::style::{FontStyle, register_font};

/// Read `[OUT_DIR] [FONT.ttf]` from the command line, register the font as plotters'
/// `sans-serif`, create the output folder and return it.
pub fn figure_output() -> Result<String, Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "docs/img".into());
    let font = args
        .next()
        .unwrap_or_else(|| "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into());
    let bytes: &'static [u8] = Box::leak(std::fs::read(&font)?.into_boxed_slice());
    register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| "bad font")?;
    std::fs::create_dir_all(&out)?;
    Ok(out)
}
