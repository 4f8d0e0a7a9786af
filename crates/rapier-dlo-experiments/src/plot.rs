//! PNG figures: grids of line/point panels and heat-map tables, drawn with plotters.
//!
//! Owns drawing only; callers hand it plain `(x, y)` series. Text uses the DejaVu Sans font
//! shipped in `assets/` (its licence is beside it), so no system font library is needed.

use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// An error while drawing a figure.
#[derive(Debug, thiserror::Error)]
#[error("{file}: cannot draw figure: {message}")]
pub struct PlotError {
    /// The PNG file.
    pub file: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A polyline.
    Line,
    /// Dots.
    Dots,
    /// Larger filled circles (targets, desired points).
    BigDots,
}

/// One series of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// RGB colour.
    pub color: (u8, u8, u8),
    /// How it is drawn.
    pub mark: Mark,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A line series.
    pub fn line(label: &str, color: (u8, u8, u8), points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.to_string(),
            color,
            mark: Mark::Line,
            points,
        }
    }

    /// The same series drawn with another mark.
    pub fn with_mark(mut self, mark: Mark) -> Self {
        self.mark = mark;
        self
    }
}

/// One panel of a figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Same scale on both axes (for drawings in space).
    pub equal_aspect: bool,
    /// A logarithmic horizontal axis (points at x <= 0 are left out).
    pub log_x: bool,
    /// A logarithmic vertical axis (points at y <= 0 are left out).
    pub log_y: bool,
}

/// Colours used across the crate's figures: the library's pictures' own, so a run looks the
/// same in a plot and in a picture.
pub use rapier_dlo::render::colors;

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // The font is compiled in and known to parse; a failure would only lose the text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// Whether a point can be drawn on the panel's axes.
fn drawable(panel: &Panel, p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!panel.log_x || p.0 > 0.0) && (!panel.log_y || p.1 > 0.0)
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    if panel.log_x || panel.log_y {
        // Pad by a factor on a log axis: bound the logarithms, then map back.
        let (fx, fy) = (
            |v: f64, log: bool| if log { v.log10() } else { v },
            |v: f64, log: bool| if log { 10f64.powf(v) } else { v },
        );
        let log = Panel {
            series: panel
                .series
                .iter()
                .map(|s| Series {
                    points: s
                        .points
                        .iter()
                        .filter(|p| drawable(panel, p))
                        .map(|p| (fx(p.0, panel.log_x), fx(p.1, panel.log_y)))
                        .collect(),
                    ..s.clone()
                })
                .collect(),
            equal_aspect: false,
            ..Panel::default()
        };
        let ((x0, x1), (y0, y1)) = bounds(&log);
        let (x, y) = (panel.log_x, panel.log_y);
        return ((fy(x0, x), fy(x1, x)), (fy(y0, y), fy(y1, y)));
    }
    let pts = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| drawable(panel, p));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let span = (b - a).max(1e-9);
        (a - 0.05 * span, b + 0.05 * span)
    };
    let ((mut x0, mut x1), (mut y0, mut y1)) = (pad(x0, x1), pad(y0, y1));
    if panel.equal_aspect {
        let half = 0.5 * (x1 - x0).max(y1 - y0);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1, y0, y1) = (cx - half, cx + half, cy - half, cy + half);
    }
    ((x0, x1), (y0, y1))
}

/// Registers the font and creates the PNG's directory; returns the error maker for `path`.
fn prepare(path: &Path) -> Result<impl Fn(String) -> PlotError + '_, PlotError> {
    register_font();
    let err = move |message: String| PlotError {
        file: path.to_path_buf(),
        message,
    };
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    Ok(err)
}

/// Draws `panels` in a grid of `columns` columns into a PNG of `panel_size` pixels per panel.
pub fn draw_grid(
    path: &Path,
    title: &str,
    panels: &[Panel],
    columns: usize,
    panel_size: (u32, u32),
) -> Result<(), PlotError> {
    let err = prepare(path)?;
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (
        panel_size.0 * columns as u32,
        panel_size.1 * rows as u32 + 40,
    );
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 24))
        .map_err(|e| err(e.to_string()))?;
    for (area, panel) in root.split_evenly((rows, columns)).iter().zip(panels) {
        draw_panel(area, panel).map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
}

fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), Box<dyn std::error::Error>> {
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(60);
    match (panel.log_x, panel.log_y) {
        (true, true) => draw_series(
            builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?,
            panel,
        ),
        (true, false) => draw_series(
            builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?,
            panel,
        ),
        (false, true) => draw_series(
            builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?,
            panel,
        ),
        (false, false) => draw_series(builder.build_cartesian_2d(x0..x1, y0..y1)?, panel),
    }
}

/// A tick value to three significant digits without float noise: `1e-4`, not `9.999999e-5`
/// (log axes place ticks at computed powers of ten), and `0`, not `-5.55e-17` (linear axes
/// step to zero by sums); plain decimals from 0.001 to 9999.
fn tick_label(v: f64) -> String {
    // No axis of these figures spans values this small: it is a zero that rounding missed.
    if v.abs() < 1e-12 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    let trim = |text: String| {
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    };
    if (-3..4).contains(&magnitude) {
        let decimals = (2 - magnitude).max(0) as usize;
        return trim(format!("{v:.decimals$}"));
    }
    let mut exponent = magnitude;
    let mut mantissa = v / 10f64.powi(exponent);
    if (mantissa.abs() * 100.0).round() >= 1000.0 {
        // 9.999 rounds up to the next power of ten.
        mantissa /= 10.0;
        exponent += 1;
    }
    format!("{}e{exponent}", trim(format!("{mantissa:.2}")))
}

fn draw_series<'a, X, Y>(
    mut chart: ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>,
    panel: &Panel,
) -> Result<(), Box<dyn std::error::Error>>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 12))
        .x_label_formatter(&|v: &f64| tick_label(*v))
        .y_label_formatter(&|v: &f64| tick_label(*v))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let mut legend = false;
    for s in &panel.series {
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let pts = s.points.iter().copied().filter(|p| drawable(panel, p));
        let drawn = match s.mark {
            Mark::Line => chart.draw_series(LineSeries::new(pts, color.stroke_width(2)))?,
            Mark::Dots => chart.draw_series(pts.map(|p| Circle::new(p, 2, color.filled())))?,
            Mark::BigDots => chart.draw_series(pts.map(|p| Circle::new(p, 5, color.filled())))?,
        };
        if !s.label.is_empty() {
            legend = true;
            drawn.label(s.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(3))
            });
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 12))
            .draw()?;
    }
    Ok(())
}

/// One cell of a [`draw_heat_map`]: a value in `[0, 1]` that sets the colour, and the lines of
/// text written on it.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatCell {
    /// The value, 0 to 1 (red to green).
    pub value: f64,
    /// Text lines, centred; the first larger.
    pub lines: Vec<String>,
}

/// The colour of a heat-map value: red (0) through pale yellow (0.5) to green (1).
fn heat_colour(value: f64) -> RGBColor {
    let v = value.clamp(0.0, 1.0);
    let mix = |a: f64, b: f64, t: f64| (a + (b - a) * t) as u8;
    let (from, to, t) = if v < 0.5 {
        ((215.0, 80.0, 70.0), (250.0, 235.0, 160.0), v / 0.5)
    } else {
        ((250.0, 235.0, 160.0), (90.0, 185.0, 100.0), (v - 0.5) / 0.5)
    };
    RGBColor(
        mix(from.0, to.0, t),
        mix(from.1, to.1, t),
        mix(from.2, to.2, t),
    )
}

/// Draws a table of coloured cells, `cells[row][column]` (`None`: not run, left grey), with
/// the row labels on the left and the column labels on top, into a PNG.
pub fn draw_heat_map(
    path: &Path,
    title: &str,
    rows: &[String],
    columns: &[String],
    cells: &[Vec<Option<HeatCell>>],
) -> Result<(), PlotError> {
    let err = prepare(path)?;
    let (label_w, header_h, title_h, cell_w, cell_h) = (230i32, 70i32, 44i32, 112i32, 46i32);
    let size = (
        (label_w + cell_w * columns.len() as i32 + 10) as u32,
        (title_h + header_h + cell_h * rows.len() as i32 + 10) as u32,
    );
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)?;
        let font = |size: f64, h: plotters::style::text_anchor::HPos| {
            ("sans-serif", size).into_font().color(&BLACK).pos(
                plotters::style::text_anchor::Pos::new(
                    h,
                    plotters::style::text_anchor::VPos::Center,
                ),
            )
        };
        let centred = |size: f64| font(size, plotters::style::text_anchor::HPos::Center);
        root.draw(&Text::new(
            title.to_string(),
            (size.0 as i32 / 2, title_h / 2),
            centred(20.0),
        ))?;
        for (c, name) in columns.iter().enumerate() {
            // Column names are long: break them at their hyphens, over three lines at most.
            let words: Vec<&str> = name.split('-').collect();
            let per_line = words.len().div_ceil(3).max(1);
            let lines: Vec<String> = words.chunks(per_line).map(|w| w.join("-")).collect();
            let x = label_w + cell_w * c as i32 + cell_w / 2;
            for (k, line) in lines.iter().enumerate() {
                let y = title_h + header_h - 12 - 17 * (lines.len() - 1 - k) as i32;
                root.draw(&Text::new(line.clone(), (x, y), centred(14.0)))?;
            }
        }
        for (r, name) in rows.iter().enumerate() {
            let y = title_h + header_h + cell_h * r as i32;
            root.draw(&Text::new(
                name.clone(),
                (8, y + cell_h / 2),
                font(15.0, plotters::style::text_anchor::HPos::Left),
            ))?;
            for c in 0..columns.len() {
                let x = label_w + cell_w * c as i32;
                let corners = [(x + 1, y + 1), (x + cell_w - 1, y + cell_h - 1)];
                let Some(cell) = cells
                    .get(r)
                    .and_then(|row| row.get(c))
                    .and_then(Option::as_ref)
                else {
                    root.draw(&Rectangle::new(corners, RGBColor(225, 225, 225).filled()))?;
                    continue;
                };
                root.draw(&Rectangle::new(corners, heat_colour(cell.value).filled()))?;
                let n = cell.lines.len() as i32;
                for (k, line) in cell.lines.iter().enumerate() {
                    let dy = (2 * k as i32 - (n - 1)) * 9;
                    let size = if k == 0 { 16.0 } else { 12.0 };
                    root.draw(&Text::new(
                        line.clone(),
                        (x + cell_w / 2, y + cell_h / 2 + dy),
                        centred(size),
                    ))?;
                }
            }
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_no_float_noise() {
        let cases = [
            (9.999999e-5, "1e-4"),
            (1e-4, "1e-4"),
            (2.5e-5, "2.5e-5"),
            (0.001, "0.001"),
            (0.0100000002, "0.01"),
            (0.5, "0.5"),
            (1.0, "1"),
            (12.5, "12.5"),
            (40.0, "40"),
            (1e5, "1e5"),
            (-0.25, "-0.25"),
            (0.0, "0"),
            (-5.55e-17, "0"),
            (1.11e-16, "0"),
            (1e-6, "1e-6"),
        ];
        for (value, label) in cases {
            assert_eq!(tick_label(value), label, "{value}");
        }
    }

    #[test]
    fn a_heat_map_has_a_cell_per_row_and_column_and_grey_for_missing_ones() {
        let dir = std::env::temp_dir().join(format!("rapier-dlo-heat-{}", std::process::id()));
        let path = dir.join("heat.png");
        let cell = |v: f64| {
            Some(HeatCell {
                value: v,
                lines: vec![format!("{v}"), "[0, 1]".into()],
            })
        };
        let rows = ["a".to_string(), "b".to_string()];
        let columns = ["x-y".to_string(), "z".to_string(), "w".to_string()];
        let cells = vec![vec![cell(0.0), cell(0.5), cell(1.0)], vec![None, cell(0.2)]];
        draw_heat_map(&path, "t", &rows, &columns, &cells).unwrap();
        let png = std::fs::read(&path).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let dim = |at: usize| u32::from_be_bytes(png[at..at + 4].try_into().unwrap());
        assert_eq!(
            (dim(16), dim(20)),
            (230 + 3 * 112 + 10, 44 + 70 + 2 * 46 + 10)
        );
        assert_eq!(heat_colour(1.0), RGBColor(90, 185, 100));
        assert_eq!(heat_colour(-1.0), RGBColor(215, 80, 70));
        std::fs::remove_dir_all(&dir).ok();
    }
}
