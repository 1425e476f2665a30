//! The report's pictures, drawn with plotters into a pixel buffer and written as PNG (atomically).

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::ReportError;

/// DejaVu Sans, subset (see `assets/README.md`): text renders without system fonts.
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");
const FAMILY: &str = "sans-serif";

pub(crate) const WIDTH: u32 = 1200;
pub(crate) const HEIGHT: u32 = 700;

/// Station colours, by index along the side (the right side's curves reuse them, dashed).
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

pub(crate) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn register_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the embedded font is a valid TrueType font"));
    });
}

/// A font of the embedded family.
pub(crate) fn font(size: u32) -> FontDesc<'static> {
    FontDesc::new(FontFamily::Name(FAMILY), size as f64, FontStyle::Normal)
}

/// Draw into an RGB buffer with `draw`, then write it to `path` as PNG (via a temporary file
/// renamed into place).
pub(crate) fn render_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(
        &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    ) -> Result<(), Box<dyn std::error::Error>>,
) -> Result<(), ReportError> {
    register_font();
    let plot_err = |e: Box<dyn std::error::Error>| ReportError::Plot {
        file: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(Box::new(e)))?;
        draw(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(Box::new(e)))?;
    }
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, size.0, size.1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        let mut w = enc.write_header().map_err(|e| plot_err(Box::new(e)))?;
        w.write_image_data(&buf)
            .map_err(|e| plot_err(Box::new(e)))?;
    }
    crate::write_atomic(path, &png_bytes)
}
