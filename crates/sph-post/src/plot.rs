//! PNG charts of post-processed results: line and point series, bar histograms, linear or
//! logarithmic axes. Rendered in memory with `plotters` and the embedded DejaVu Sans font (no
//! system fonts needed), then written atomically like every other output file
//! ([`crate::output::write_atomically`]).
//!
//! ```no_run
//! use sph_post::plot::Chart;
//! let profile = [(0.0, 0.0), (0.01, 2.0e-6), (0.02, 3.5e-6)];
//! Chart::new("Liquid volume by height", "z (m)", "volume (m^3)")
//!     .line("t = 0.1 s", &profile)
//!     .write_png(std::path::Path::new("profile.png"), 800, 500)?;
//! # Ok::<(), sph_post::output::OutputError>(())
//! ```

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use crate::output::{OutputError, write_atomically};

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Style {
    /// Points joined by straight lines, in the given order.
    Line,
    /// Unjoined markers.
    Points,
    /// Bars `(lo, hi, value)`: a rectangle from `lo` to `hi` on the x axis, from zero (or the
    /// axis floor on a log axis) to `value`.
    Bars,
}

/// One labelled series of a [`Chart`].
#[derive(Clone, Debug)]
struct Series {
    label: String,
    style: Style,
    /// `(x, y)` for lines and points; `(lo, value)` with `hi` in `widths` for bars.
    points: Vec<(f64, f64)>,
    /// Bar right edges (bars only).
    right: Vec<f64>,
}

/// A chart: title, axis labels, axis scales and its series, written as PNG by
/// [`Chart::write_png`]. Series take the colours of a fixed palette in the order they are added.
#[derive(Clone, Debug)]
pub struct Chart {
    title: String,
    x_label: String,
    y_label: String,
    log_x: bool,
    log_y: bool,
    series: Vec<Series>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

impl Chart {
    /// An empty chart with its title and axis labels (units belong in the labels).
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            series: Vec::new(),
        }
    }

    /// A base-10 logarithmic x axis (every x must then be positive).
    pub fn log_x(mut self) -> Self {
        self.log_x = true;
        self
    }

    /// A base-10 logarithmic y axis (every y must then be positive; bars start at the floor).
    pub fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }

    /// Adds points `(x, y)` joined by lines.
    pub fn line(self, label: &str, points: &[(f64, f64)]) -> Self {
        self.push(label, Style::Line, points.to_vec(), Vec::new())
    }

    /// Adds unjoined points `(x, y)`.
    pub fn points(self, label: &str, points: &[(f64, f64)]) -> Self {
        self.push(label, Style::Points, points.to_vec(), Vec::new())
    }

    /// Adds bars `(lo, hi, value)` (a histogram: `lo < hi` on the x axis).
    pub fn bars(self, label: &str, bars: &[(f64, f64, f64)]) -> Self {
        let points = bars.iter().map(|b| (b.0, b.2)).collect();
        let right = bars.iter().map(|b| b.1).collect();
        self.push(label, Style::Bars, points, right)
    }

    fn push(mut self, label: &str, style: Style, points: Vec<(f64, f64)>, right: Vec<f64>) -> Self {
        self.series.push(Series { label: label.into(), style, points, right });
        self
    }

    /// Checks every value and returns the data ranges `(x_lo, x_hi, y_lo, y_hi)` in axis
    /// coordinates (log10 on a log axis).
    fn ranges(&self, path: &Path) -> Result<(f64, f64, f64, f64), OutputError> {
        let plot_err = |message: String| OutputError::Plot { path: path.to_path_buf(), message };
        let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            for (index, (&(x, y), right)) in
                s.points.iter().zip(s.right.iter().map(Some).chain(std::iter::repeat(None))).enumerate()
            {
                for value in [x, y].into_iter().chain(right.copied()) {
                    if !value.is_finite() {
                        return Err(OutputError::NotFinite { field: s.label.clone(), index, value });
                    }
                }
                let xs = [Some(x), right.copied()];
                for x in xs.into_iter().flatten() {
                    if self.log_x && x <= 0.0 {
                        return Err(plot_err(format!("series {}: x = {x} on a log axis", s.label)));
                    }
                    let x = if self.log_x { x.log10() } else { x };
                    x_lo = x_lo.min(x);
                    x_hi = x_hi.max(x);
                }
                if self.log_y && y <= 0.0 {
                    if s.style == Style::Bars {
                        continue; // an empty bar on a log axis is simply not drawn
                    }
                    return Err(plot_err(format!("series {}: y = {y} on a log axis", s.label)));
                }
                let y = if self.log_y { y.log10() } else { y };
                y_lo = y_lo.min(y);
                y_hi = y_hi.max(y);
                if s.style == Style::Bars && !self.log_y {
                    y_lo = y_lo.min(0.0);
                }
            }
        }
        if !x_lo.is_finite() || !y_lo.is_finite() {
            return Err(plot_err("nothing to plot: every series is empty".into()));
        }
        let pad = |lo: f64, hi: f64| {
            let span = hi - lo;
            let m = if span > 0.0 { 0.05 * span } else { 0.5 * lo.abs().max(1e-300) };
            (lo - m, hi + m)
        };
        let (x_lo, x_hi) = pad(x_lo, x_hi);
        let (y_lo, y_hi) = pad(y_lo, y_hi);
        Ok((x_lo, x_hi, y_lo, y_hi))
    }

    /// Renders the chart (`width` x `height` pixels, each from 200 to 8000) and writes it as a
    /// PNG file, atomically.
    ///
    /// Errors: [`OutputError::NotFinite`] (a NaN or infinite value, naming the series and
    /// index), [`OutputError::Plot`] (no data, a non-positive value on a log axis, a size out
    /// of range, a rendering failure), [`OutputError::Io`].
    pub fn write_png(&self, path: &Path, width: u32, height: u32) -> Result<(), OutputError> {
        let plot_err = |message: String| OutputError::Plot { path: path.to_path_buf(), message };
        if !(200..=8000).contains(&width) || !(200..=8000).contains(&height) {
            return Err(plot_err(format!("size {width} x {height} outside 200..=8000 pixels")));
        }
        let (x_lo, x_hi, y_lo, y_hi) = self.ranges(path)?;
        register_font();
        let mut rgb = vec![255u8; width as usize * height as usize * 3];
        self.render(&mut rgb, (width, height), (x_lo, x_hi, y_lo, y_hi)).map_err(plot_err)?;
        write_atomically(path, |w| {
            let mut encoder = png::Encoder::new(w, width, height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            encoder.set_compression(png::Compression::Best);
            encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
            encoder
                .write_header()
                .and_then(|mut writer| writer.write_image_data(&rgb))
                .map_err(|e| plot_err(format!("PNG encoding: {e}")))
        })
    }

    fn render(&self, rgb: &mut [u8], size: (u32, u32), range: (f64, f64, f64, f64)) -> Result<(), String> {
        let (x_lo, x_hi, y_lo, y_hi) = range;
        let (log_x, log_y) = (self.log_x, self.log_y);
        let to_x = move |x: f64| if log_x { x.log10() } else { x };
        let to_y = move |y: f64| if log_y { y.log10() } else { y };
        let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)
            .map_err(|e| e.to_string())?;
        let fmt = |log: bool| move |v: &f64| if log { format!("{:.0e}", 10f64.powf(*v)) } else { tick(*v) };
        let (fx, fy) = (fmt(log_x), fmt(log_y));
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, s) in self.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let anno = match s.style {
                Style::Line => chart
                    .draw_series(LineSeries::new(
                        s.points.iter().map(|&(x, y)| (to_x(x), to_y(y))),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| e.to_string())?,
                Style::Points => chart
                    .draw_series(
                        s.points.iter().map(|&(x, y)| Circle::new((to_x(x), to_y(y)), 3, color.filled())),
                    )
                    .map_err(|e| e.to_string())?,
                Style::Bars => {
                    let base = if log_y { y_lo } else { 0.0 };
                    chart
                        .draw_series(
                            s.points.iter().zip(&s.right).filter(|((_, v), _)| !log_y || *v > 0.0).map(
                                |(&(lo, v), &hi)| {
                                    Rectangle::new(
                                        [(to_x(lo), base), (to_x(hi), to_y(v))],
                                        color.mix(0.6).filled(),
                                    )
                                },
                            ),
                        )
                        .map_err(|e| e.to_string())?
                }
            };
            if !s.label.is_empty() {
                anno.label(s.label.clone())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled()));
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())
    }
}

/// A linear-axis tick label: plain with trailing zeros trimmed, scientific when very large or
/// small.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.into() }
    }
}

/// Registers DejaVu Sans as plotters' "sans-serif" once per process.
fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TrueType file; a failure would only lose the text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}
