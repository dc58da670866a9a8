//! What a figure is made of: labelled series, panels with their y axes, shaded windows and event markers, and the
//! figure of panels stacked over a shared time axis; drawn on any backend, or rendered to PNG or SVG.

use super::{PlotError, draw_err, draw_panel, font, render_png, render_svg};
use crate::output::write_atomic;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// How a series' line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    /// A continuous line.
    Solid,
    /// Dashes.
    Dashed,
}

/// One labelled curve of (x, y) points (x is time in seconds for time-series panels).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; an empty label leaves the series out of the legend.
    pub label: String,
    /// Line colour.
    pub color: RGBColor,
    /// Line width in pixels.
    pub width_px: u32,
    /// Solid or dashed.
    pub line: LineKind,
    /// The points, in order; non-finite values are skipped.
    pub points: Vec<(f64, f64)>,
    /// A filled circle at every point (for a few measured points joined by a line: the line alone hides where the
    /// measurements are).
    pub markers: bool,
}

impl Series {
    /// A solid line of width 2.
    pub fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            color,
            width_px: 2,
            line: LineKind::Solid,
            points,
            markers: false,
        }
    }

    /// The same series with a marker at every point.
    pub fn with_markers(mut self) -> Series {
        self.markers = true;
        self
    }

    /// The same series, dashed.
    pub fn dashed(mut self) -> Series {
        self.line = LineKind::Dashed;
        self
    }

    /// The same series with another line width.
    pub fn width(mut self, width_px: u32) -> Series {
        self.width_px = width_px;
        self
    }
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top right (the default).
    #[default]
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
    /// No legend.
    Hidden,
}

/// One panel: a y axis with its label (units included) and its series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption of the y axis, with units, e.g. `"e_x (m)"`.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Fixed y range; `None` fits the data with a margin.
    pub y_range: Option<(f64, f64)>,
    /// Where the legend goes.
    pub legend: Legend,
    /// The fitted y range looks at the points from this time on (a start-up transient before it is drawn clipped
    /// at the panel's edge instead of setting the scale); `None`: all.
    pub fit_from_s: Option<f64>,
}

impl Panel {
    /// A panel fitted to its data.
    pub fn new(y_label: impl Into<String>, series: Vec<Series>) -> Panel {
        Panel {
            y_label: y_label.into(),
            series,
            y_range: None,
            legend: Legend::UpperRight,
            fit_from_s: None,
        }
    }

    /// The same panel with its y range fitted to the points from `t_s` on.
    pub fn fit_from(mut self, t_s: f64) -> Panel {
        self.fit_from_s = Some(t_s);
        self
    }

    /// The same panel with its legend elsewhere.
    pub fn legend(mut self, legend: Legend) -> Panel {
        self.legend = legend;
        self
    }

    /// The same panel with a fixed y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Panel {
        self.y_range = Some((lo, hi));
        self
    }

    /// The y range of the data within `x_range`, with a 6 % margin (or the fixed range).
    pub fn fitted_y_range(&self, x_range: (f64, f64)) -> (f64, f64) {
        if let Some(r) = self.y_range {
            return r;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let from = self.fit_from_s.map_or(x_range.0, |t| t.max(x_range.0));
        for s in &self.series {
            for &(x, y) in &s.points {
                if x >= from && x <= x_range.1 && y.is_finite() {
                    lo = lo.min(y);
                    hi = hi.max(y);
                }
            }
        }
        if !lo.is_finite() {
            return (-1.0, 1.0);
        }
        let span = hi - lo;
        let pad = if span > 1e-12 {
            0.06 * span
        } else {
            0.5 * lo.abs().max(1e-3)
        };
        (lo - pad, hi + pad)
    }
}

/// A shaded, labelled interval of the time axis (a gust).
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// Label drawn at its top, e.g. `"Gust 1"`.
    pub label: String,
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
}

impl Window {
    /// A window from `start_s` to `end_s`.
    pub fn new(label: impl Into<String>, start_s: f64, end_s: f64) -> Window {
        Window {
            label: label.into(),
            start_s,
            end_s,
        }
    }
}

/// A vertical dashed line at an instant, labelled (e.g. the touchdown).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Label drawn next to the line.
    pub label: String,
    /// The instant (s).
    pub t_s: f64,
}

/// A figure of panels stacked over a shared time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeriesFigure {
    /// Title over the panels.
    pub title: String,
    /// Caption of the shared x axis.
    pub x_label: String,
    /// Shown time range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Shaded windows, on every panel.
    pub windows: Vec<Window>,
    /// Vertical markers, on every panel.
    pub markers: Vec<Marker>,
    /// Whether the windows' and markers' labels are drawn on the top panel only (their lines and shading are on
    /// every panel): for a stack whose panels share many events, where repeating them would only add clutter.
    pub event_labels_on_top_only: bool,
    /// Size of the PNG in pixels.
    pub size_px: (u32, u32),
}

impl Default for TimeSeriesFigure {
    fn default() -> Self {
        TimeSeriesFigure {
            title: String::new(),
            x_label: "time (s)".into(),
            x_range: None,
            panels: Vec::new(),
            windows: Vec::new(),
            markers: Vec::new(),
            event_labels_on_top_only: false,
            size_px: (1600, 900),
        }
    }
}

impl TimeSeriesFigure {
    /// The shown time range: the fixed one, or that of all points.
    pub fn fitted_x_range(&self) -> (f64, f64) {
        if let Some(r) = self.x_range {
            return r;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &self.panels {
            for s in &p.series {
                for &(x, _) in &s.points {
                    if x.is_finite() {
                        lo = lo.min(x);
                        hi = hi.max(x);
                    }
                }
            }
        }
        if !lo.is_finite() || hi <= lo {
            (0.0, 1.0)
        } else {
            (lo, hi)
        }
    }
}

/// The SVG text of a time-series figure.
pub fn time_series_svg(what: &str, fig: &TimeSeriesFigure) -> Result<String, PlotError> {
    render_svg(what, fig.size_px, |root| draw_time_series(what, root, fig))
}

/// Draws a figure's title and returns the area under it.
pub fn titled<DB: DrawingBackend>(
    what: &str,
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, PlotError> {
    if title.is_empty() {
        return Ok(area.clone());
    }
    area.titled(title, font(24)).map_err(draw_err(what))
}

/// Draws the panels of `fig` stacked in `area`.
pub fn draw_time_series<DB: DrawingBackend>(
    what: &str,
    area: &DrawingArea<DB, Shift>,
    fig: &TimeSeriesFigure,
) -> Result<(), PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError::Empty(what.to_string()));
    }
    let body = titled(what, area, &fig.title)?;
    let x_range = fig.fitted_x_range();
    let rows = body.split_evenly((fig.panels.len(), 1));
    for (i, (panel, row)) in fig.panels.iter().zip(&rows).enumerate() {
        let last = i + 1 == fig.panels.len();
        draw_panel(
            what,
            row,
            panel,
            x_range,
            &fig.windows,
            &fig.markers,
            last.then_some(fig.x_label.as_str()),
            i == 0 || !fig.event_labels_on_top_only,
        )?;
    }
    Ok(())
}

/// The PNG bytes of a time-series figure.
pub fn time_series_png(what: &str, fig: &TimeSeriesFigure) -> Result<Vec<u8>, PlotError> {
    render_png(what, fig.size_px, |root| draw_time_series(what, root, fig))
}

/// Renders a time-series figure and writes it to `path` atomically (temporary file, then rename).
pub fn write_time_series(path: &Path, fig: &TimeSeriesFigure) -> Result<(), PlotError> {
    let what = path.display().to_string();
    let png = time_series_png(&what, fig)?;
    write_atomic(path, &png)?;
    Ok(())
}

/// Points (t, f(sample)) of a slice, for building series.
pub fn points<T>(items: &[T], t: impl Fn(&T) -> f64, f: impl Fn(&T) -> f64) -> Vec<(f64, f64)> {
    items.iter().map(|s| (t(s), f(s))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::GREEN;

    #[test]
    fn a_time_series_figure_is_a_png_of_its_size_with_the_window_shaded() {
        let pts: Vec<(f64, f64)> = (0..500)
            .map(|i| (i as f64 * 0.02, (i as f64 * 0.02).sin()))
            .collect();
        let fig = TimeSeriesFigure {
            title: "sine".into(),
            panels: vec![Panel::new("y (m)", vec![Series::new("sin t", GREEN, pts)])],
            windows: vec![Window::new("Gust 1", 2.0, 4.0)],
            size_px: (640, 360),
            ..TimeSeriesFigure::default()
        };
        let png = time_series_png("sine", &fig).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size().expect("a decodable image size")];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (640, 360));
        let px: Vec<&[u8]> = buf[..info.buffer_size()].chunks_exact(3).collect();
        let n = px.len() as f64;
        let shaded = px
            .iter()
            .filter(|p| p[0] > 245 && p[1] > 225 && p[1] < 245 && p[2] > 180 && p[2] < 215)
            .count() as f64;
        // the window spans a fifth of the 10 s axis of a panel that fills most of the picture
        assert!(shaded / n > 0.05 && shaded / n < 0.25, "{}", shaded / n);
        let green = px
            .iter()
            .filter(|p| p[1] > 120 && p[1] as i32 > p[0] as i32 + 50)
            .count() as f64;
        assert!(green / n > 0.002, "{}", green / n);
        let empty = TimeSeriesFigure::default();
        assert!(matches!(
            time_series_png("empty", &empty),
            Err(PlotError::Empty(_))
        ));
    }
}
