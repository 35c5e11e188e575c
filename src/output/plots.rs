//! Plots in the manner of the paper's Figures 4–7: one panel per joint, time on the x-axis.
//!
//! Every figure is written twice, as PNG (bitmap backend) and SVG. Text uses DejaVu Sans embedded
//! in the binary, so plotting needs no system fonts.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Samples `(t, y)`.
    pub points: Vec<(f64, f64)>,
    /// Dashed (reference lines such as the set-point).
    pub dashed: bool,
}

/// One panel (a joint) of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Y-axis label with unit.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

/// A figure: a title and panels stacked vertically.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem, e.g. `positions`.
    pub name: String,
    /// Title drawn above the panels.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

const WIDTH: u32 = 900;
const PANEL_HEIGHT: u32 = 260;
const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

fn register_fonts() {
    static FONTS: Once = Once::new();
    FONTS.call_once(|| {
        // The embedded font is valid TrueType; a failure would only lose the text.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

type PlotResult<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(&figure.title, ("sans-serif", 22))
        .map_err(|e| e.to_string())?;
    let areas = root.split_evenly((figure.panels.len(), 1));
    for (area, panel) in areas.iter().zip(&figure.panels) {
        let all = panel.series.iter().flat_map(|s| s.points.iter());
        let (mut t0, mut t1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(t, y) in all {
            t0 = t0.min(t);
            t1 = t1.max(t);
            if y.is_finite() {
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if t0 >= t1 {
            t1 = t0 + 1.0;
        }
        if y0 > y1 {
            (y0, y1) = (-1.0, 1.0);
        }
        let pad = if y1 > y0 {
            0.08 * (y1 - y0)
        } else {
            0.1 * y0.abs().max(1e-3)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, (y0 - pad)..(y1 + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, series) in panel.series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            let style = ShapeStyle::from(&color).stroke_width(2);
            let points = series.points.iter().copied();
            let drawn = if series.dashed {
                chart.draw_series(DashedLineSeries::new(points, 6, 4, style))
            } else {
                chart.draw_series(LineSeries::new(points, style))
            };
            drawn
                .map_err(|e| e.to_string())?
                .label(&series.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Render a figure to `<dir>/<name>.png` and `<dir>/<name>.svg`; returns the paths written.
///
/// Each file is rendered in memory and then written atomically.
pub fn render(figure: &Figure, dir: &Path) -> PlotResult<Vec<PathBuf>> {
    register_fonts();
    let height = PANEL_HEIGHT * figure.panels.len().max(1) as u32 + 40;

    let mut svg = String::new();
    draw(
        SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area(),
        figure,
    )?;
    let svg_path = dir.join(format!("{}.svg", figure.name));
    super::write_atomically(&svg_path, svg.as_bytes())?;

    let mut pixels = vec![0u8; (WIDTH * height * 3) as usize];
    draw(
        BitMapBackend::with_buffer(&mut pixels, (WIDTH, height)).into_drawing_area(),
        figure,
    )?;
    let mut png = Vec::new();
    {
        let encoder = image_png_encoder(&mut png, WIDTH, height);
        encoder(&pixels)?;
    }
    let png_path = dir.join(format!("{}.png", figure.name));
    super::write_atomically(&png_path, &png)?;
    Ok(vec![png_path, svg_path])
}

/// A PNG encoder for an RGB8 buffer.
fn image_png_encoder(
    out: &mut Vec<u8>,
    width: u32,
    height: u32,
) -> impl FnOnce(&[u8]) -> PlotResult<()> + '_ {
    move |pixels| {
        let mut encoder = png::Encoder::new(out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(pixels)?;
        writer.finish()?;
        Ok(())
    }
}
