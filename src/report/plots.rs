//! A small, reusable plotting layer on top of `plotters`: stacked time-series panels that share a time axis, with
//! shaded and labelled windows (gusts) and vertical event markers, rendered in memory and written as PNG atomically.
//!
//! ```no_run
//! use shipland::report::plots::{Panel, Series, TimeSeriesFigure, Window, write_time_series, BLUE};
//! let points: Vec<(f64, f64)> = (0..100).map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin())).collect();
//! let fig = TimeSeriesFigure {
//!     title: "A sine".into(),
//!     panels: vec![Panel::new("y (m)", vec![Series::new("sin t", BLUE, points)])],
//!     windows: vec![Window::new("Gust 1", 2.0, 3.0)],
//!     ..TimeSeriesFigure::default()
//! };
//! write_time_series(std::path::Path::new("sine.png"), &fig).unwrap();
//! ```
//!
//! Text is drawn in DejaVu Sans, embedded in the binary: no system font library is needed.

use super::text::TextBackend;
use crate::output::{OutputError, write_atomic};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

pub use plotters::style::RGBColor;

/// The font family name the embedded font is registered under.
pub const FONT_FAMILY: &str = "sans-serif";

/// DejaVu Sans (assets/fonts), embedded once for every figure and the 3D renderer's text.
pub static FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Black, for true values and text.
pub const BLACK: RGBColor = RGBColor(0, 0, 0);
/// The grey of nominal (reference) paths.
pub const GREY: RGBColor = RGBColor(128, 128, 128);
/// The green of `smc-dob`.
pub const GREEN: RGBColor = RGBColor(20, 160, 40);
/// The blue of `smc`.
pub const BLUE: RGBColor = RGBColor(31, 100, 200);
/// The purple of `pid`.
pub const PURPLE: RGBColor = RGBColor(150, 60, 170);
/// Red, for targets, limits and bounds.
pub const RED: RGBColor = RGBColor(220, 20, 30);
/// Orange, for a second estimate or bound.
pub const ORANGE: RGBColor = RGBColor(235, 130, 0);

/// The fill of a shaded window.
const WINDOW_FILL: RGBColor = RGBColor(255, 228, 170);

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The embedded font could not be parsed (a broken build).
    #[error("the embedded font assets/fonts/DejaVuSans.ttf could not be loaded")]
    Font,
    /// plotters failed to draw.
    #[error("drawing {what}: {message}")]
    Draw {
        /// The figure.
        what: String,
        /// plotters' message.
        message: String,
    },
    /// The PNG encoder failed.
    #[error("encoding {what} as PNG: {message}")]
    Encode {
        /// The figure.
        what: String,
        /// The encoder's message.
        message: String,
    },
    /// A figure was asked for with nothing in it.
    #[error("figure {0} has no panels or no points to plot")]
    Empty(String),
    /// The file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Registers the embedded font with plotters (once per process).
pub fn register_font() -> Result<(), PlotError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_TTF).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// The text style of the embedded font at `size_px`.
pub fn font(size_px: u32) -> TextStyle<'static> {
    (FONT_FAMILY, size_px).into_font().color(&BLACK)
}

/// A plotters error as a [`PlotError::Draw`] for the figure `what`.
pub fn draw_err<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw {
        what: what.to_string(),
        message: e.to_string(),
    }
}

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
        }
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

/// A drawing area of the in-memory bitmap backend, its text drawn by [`TextBackend`].
pub type Area<'a> = DrawingArea<TextBackend<BitMapBackend<'a>>, Shift>;

/// Renders a picture of `size_px` drawn by `draw` (on a white background) and returns the PNG bytes.
pub fn render_png(
    what: &str,
    size_px: (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), PlotError>,
) -> Result<Vec<u8>, PlotError> {
    register_font()?;
    let (w, h) = size_px;
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root =
            TextBackend::new(BitMapBackend::with_buffer(&mut rgb, (w, h))).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(what))?;
        draw(&root)?;
        root.present().map_err(draw_err(what))?;
    }
    encode_png(what, w, h, &rgb)
}

/// A drawing area of the SVG backend.
pub type SvgArea<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Renders a picture of `size_px` drawn by `draw` (on a white background) as SVG, with text as `<text>` elements in
/// the embedded font's family (so an editor can restyle it).
pub fn render_svg(
    what: &str,
    size_px: (u32, u32),
    draw: impl FnOnce(&SvgArea) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    register_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size_px).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(what))?;
        draw(&root)?;
        root.present().map_err(draw_err(what))?;
    }
    Ok(super::text::svg_with_scripts(&svg))
}

/// The SVG text of a time-series figure.
pub fn time_series_svg(what: &str, fig: &TimeSeriesFigure) -> Result<String, PlotError> {
    render_svg(what, fig.size_px, |root| draw_time_series(what, root, fig))
}

/// Encodes 8-bit RGB pixels as PNG.
pub fn encode_png(what: &str, w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, PlotError> {
    let enc_err = |e: png::EncodingError| PlotError::Encode {
        what: what.to_string(),
        message: e.to_string(),
    };
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // the strongest DEFLATE level, with png's adaptive filter choice for it
        enc.set_compression(png::Compression::High);
        let mut writer = enc.write_header().map_err(enc_err)?;
        writer.write_image_data(rgb).map_err(enc_err)?;
    }
    Ok(out)
}

/// Draws one time-series panel into `area`: shaded windows, markers, the series, a legend. The x axis is captioned
/// only when `x_label` is given (the bottom panel of a stack); the windows' and markers' labels only where `labels`
/// is true (their shading and lines always).
#[allow(clippy::too_many_arguments)]
pub fn draw_panel<DB: DrawingBackend>(
    what: &str,
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x_range: (f64, f64),
    windows: &[Window],
    markers: &[Marker],
    x_label: Option<&str>,
    labels: bool,
) -> Result<(), PlotError> {
    let e = draw_err(what);
    let (y0, y1) = panel.fitted_y_range(x_range);
    let build = |y1: f64| {
        ChartBuilder::on(area)
            .margin(8)
            // room for the last tick label, centred on the axis' end
            .margin_right(26)
            .x_label_area_size(if x_label.is_some() { 48 } else { 26 })
            .y_label_area_size(92)
            .build_cartesian_2d(x_range.0..x_range.1, y0..y1)
    };
    // The legend goes in the first corner (the panel's choice first) where it covers no series nor a label; where
    // every corner is taken, the y range grows until the band above the data holds it.
    let legend = legend_entries(panel);
    let mut placement = None;
    let mut y1 = y1;
    if !legend.is_empty() && panel.legend != Legend::Hidden {
        let chart = build(y1).map_err(&e)?;
        let (w, h) = legend_size(&legend);
        let plot = chart.plotting_area().get_pixel_range();
        let obstacles = panel_obstacles(panel, (x_range, y1), windows, markers, labels, |p| {
            chart.backend_coord(&p)
        });
        placement = free_corner(
            panel.legend,
            (plot.0.start, plot.1.start, plot.0.end, plot.1.end),
            (w, h),
            &obstacles,
        );
        if placement.is_none() && panel.y_range.is_none() {
            let plot_h = (plot.1.end - plot.1.start) as f64;
            let band = (h + 2 * LEGEND_INSET_PX) as f64;
            if plot_h > band + 20.0 {
                y1 = top_with_band(y0, y1, plot_h, band);
                let chart = build(y1).map_err(&e)?;
                let obstacles =
                    panel_obstacles(panel, (x_range, y1), windows, markers, labels, |p| {
                        chart.backend_coord(&p)
                    });
                placement = free_corner(
                    panel.legend,
                    (plot.0.start, plot.1.start, plot.0.end, plot.1.end),
                    (w, h),
                    &obstacles,
                );
            }
        }
        // nothing free even so: the panel's own corner
        if placement.is_none() {
            placement = Some(corner(
                panel.legend,
                (plot.0.start, plot.1.start, plot.0.end, plot.1.end),
                (w, h),
            ));
        }
    }
    let mut chart = build(y1).map_err(&e)?;
    let (dx, dy) = (
        tick_decimals(x_range.1 - x_range.0, 12),
        tick_decimals(y1 - y0, 6),
    );
    let fx = move |v: &f64| tick_label(*v, dx);
    let fy = move |v: &f64| tick_label(*v, dy);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .y_desc(panel.y_label.as_str())
        .label_style(font(16))
        .axis_desc_style(font(17))
        .y_labels(6)
        .x_labels(12);
    if let Some(x) = x_label {
        mesh.x_desc(x);
    }
    mesh.draw().map_err(&e)?;

    for w in windows {
        let (a, b) = (w.start_s.max(x_range.0), w.end_s.min(x_range.1));
        if b <= a {
            continue;
        }
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, y0), (b, y1)],
                WINDOW_FILL.mix(0.55).filled(),
            )))
            .map_err(&e)?;
    }
    for m in markers {
        if m.t_s < x_range.0 || m.t_s > x_range.1 {
            continue;
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(m.t_s, y0), (m.t_s, y1)],
                6,
                4,
                BLACK.mix(0.6).stroke_width(1),
            ))
            .map_err(&e)?;
    }
    if labels {
        let placed = event_labels(windows, markers, x_range, |t| {
            chart.backend_coord(&(t, y1)).0
        });
        for l in placed {
            let h = if l.right_anchored {
                plotters::style::text_anchor::HPos::Right
            } else {
                plotters::style::text_anchor::HPos::Left
            };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((l.t_s, y1))
                        + Text::new(
                            l.text.to_string(),
                            (0, l.row as i32 * event_label_row_px()),
                            font(l.size_px).pos(plotters::style::text_anchor::Pos::new(
                                h,
                                plotters::style::text_anchor::VPos::Top,
                            )),
                        ),
                ))
                .map_err(&e)?;
        }
    }

    for s in &panel.series {
        // plotters does not clip lines to the plot: what lies outside the range runs along its edge
        let clipped: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(x, y)| (x, y.clamp(y0, y1)))
            .collect();
        let pts = decimate(&clipped, |p| chart.backend_coord(&p));
        let style = s.color.stroke_width(s.width_px);
        match s.line {
            LineKind::Solid => chart.draw_series(LineSeries::new(pts, style)),
            LineKind::Dashed => chart.draw_series(DashedLineSeries::new(pts, 10, 6, style)),
        }
        .map_err(&e)?;
    }
    if let Some(rect) = placement {
        draw_legend(what, area, &legend, rect)?;
    }
    Ok(())
}

/// The legend's text size.
pub const LEGEND_FONT_PX: u32 = 15;
/// The legend's distance from the plot's edge.
pub const LEGEND_INSET_PX: i32 = 6;
const LEGEND_MARGIN_PX: i32 = 8;
const LEGEND_SWATCH_PX: i32 = 24;

/// The labelled series of a panel: (label, colour, width, line).
fn legend_entries(panel: &Panel) -> Vec<(&str, RGBColor, u32, LineKind)> {
    panel
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| (s.label.as_str(), s.color, s.width_px.max(2), s.line))
        .collect()
}

fn legend_row_px() -> i32 {
    (super::text::layout("Ag", LEGEND_FONT_PX as f32).height_px() * 1.15).ceil() as i32
}

/// The legend box's size in pixels.
fn legend_size(entries: &[(&str, RGBColor, u32, LineKind)]) -> (i32, i32) {
    let text_w = entries
        .iter()
        .map(|(l, ..)| {
            super::text::layout(l, LEGEND_FONT_PX as f32)
                .width_px
                .ceil() as i32
        })
        .max()
        .unwrap_or(0);
    (
        text_w + LEGEND_SWATCH_PX + 3 * LEGEND_MARGIN_PX,
        entries.len() as i32 * legend_row_px() + LEGEND_MARGIN_PX,
    )
}

/// A pixel rectangle (x0, y0, x1, y1), inclusive.
pub type PxRect = (i32, i32, i32, i32);

/// The legend's rectangle in a corner of the plot `plot`.
fn corner(at: Legend, plot: PxRect, (w, h): (i32, i32)) -> PxRect {
    let i = LEGEND_INSET_PX;
    let (x0, y0) = match at {
        Legend::UpperLeft => (plot.0 + i, plot.1 + i),
        Legend::LowerLeft => (plot.0 + i, plot.3 - i - h),
        Legend::LowerRight => (plot.2 - i - w, plot.3 - i - h),
        Legend::UpperRight | Legend::Hidden => (plot.2 - i - w, plot.1 + i),
    };
    (x0, y0, x0 + w, y0 + h)
}

/// What the legend must not cover, in pixels: each series' segments (with its half width) and the boxes of the
/// windows' and markers' labels.
pub enum Obstacle {
    /// A line from one point to another, `half_width` px each side.
    Segment((i32, i32), (i32, i32), i32),
    /// A rectangle.
    Rect(PxRect),
}

fn panel_obstacles(
    panel: &Panel,
    (x_range, y_top): ((f64, f64), f64),
    windows: &[Window],
    markers: &[Marker],
    labels: bool,
    to_px: impl Fn((f64, f64)) -> (i32, i32),
) -> Vec<Obstacle> {
    let mut out = Vec::new();
    for s in &panel.series {
        let pts = decimate(&s.points, &to_px);
        let hw = (s.width_px as i32 + 1) / 2 + 1;
        for w in pts.windows(2) {
            out.push(Obstacle::Segment(to_px(w[0]), to_px(w[1]), hw));
        }
        if let [p] = pts.as_slice() {
            let q = to_px(*p);
            out.push(Obstacle::Segment(q, q, hw));
        }
    }
    if labels {
        let top = to_px((x_range.0, y_top)).1;
        for l in event_labels(windows, markers, x_range, |t| to_px((t, y_top)).0) {
            let y = top + l.row as i32 * event_label_row_px();
            out.push(Obstacle::Rect((l.x0_px, y, l.x1_px, y + l.height_px)));
        }
    }
    out
}

/// One window's or marker's label, placed: a window's starts at the window's start (or the plot's left edge), a
/// marker's ends at its line; `row` counts down from the plot's top.
#[derive(Debug, Clone, PartialEq)]
pub struct EventLabel<'a> {
    /// The text.
    pub text: &'a str,
    /// Its font size.
    pub size_px: u32,
    /// The anchor's time.
    pub t_s: f64,
    /// Whether the text ends at the anchor (a marker's) rather than starting there (a window's).
    pub right_anchored: bool,
    /// The text's left and right pixel columns.
    pub x0_px: i32,
    /// See `x0_px`.
    pub x1_px: i32,
    /// The text's height.
    pub height_px: i32,
    /// The row, 0 at the plot's top.
    pub row: usize,
}

/// The pixel gap kept between two labels on one row.
pub const EVENT_LABEL_GAP_PX: i32 = 6;

/// The height of a row of event labels.
pub fn event_label_row_px() -> i32 {
    (super::text::layout("Ag", 16.0).height_px() * 1.1).ceil() as i32
}

/// The labels of the windows and markers shown in `x_range`, each on the first row (from the top) where it keeps
/// [`EVENT_LABEL_GAP_PX`] from every label already there, taken from left to right: close events (a go, its window
/// and a wave-off a second later) stack instead of printing over each other. `x_px` maps a time to its pixel
/// column. Labels that overlap nothing stay on row 0, where they always were.
pub fn event_labels<'a>(
    windows: &'a [Window],
    markers: &'a [Marker],
    x_range: (f64, f64),
    x_px: impl Fn(f64) -> i32,
) -> Vec<EventLabel<'a>> {
    let mut out: Vec<EventLabel<'a>> = Vec::new();
    let mut add = |text: &'a str, size_px: u32, t_s: f64, right_anchored: bool| {
        let l = super::text::layout(text, size_px as f32);
        let (w, h) = (l.width_px.ceil() as i32, l.height_px().ceil() as i32);
        let px = x_px(t_s);
        let (x0_px, x1_px) = if right_anchored {
            (px - w, px)
        } else {
            (px, px + w)
        };
        out.push(EventLabel {
            text,
            size_px,
            t_s,
            right_anchored,
            x0_px,
            x1_px,
            height_px: h,
            row: 0,
        });
    };
    for w in windows {
        if w.end_s > x_range.0 && w.start_s < x_range.1 {
            add(&w.label, 16, w.start_s.max(x_range.0), false);
        }
    }
    for m in markers {
        if m.t_s >= x_range.0 && m.t_s <= x_range.1 {
            add(&m.label, 15, m.t_s, true);
        }
    }
    let mut order: Vec<usize> = (0..out.len()).collect();
    order.sort_by_key(|&i| (out[i].x0_px, i));
    let mut row_ends: Vec<i32> = Vec::new();
    for i in order {
        let l = &mut out[i];
        let row = row_ends
            .iter()
            .position(|&end| end + EVENT_LABEL_GAP_PX <= l.x0_px)
            .unwrap_or(row_ends.len());
        if row == row_ends.len() {
            row_ends.push(l.x1_px);
        } else {
            row_ends[row] = l.x1_px;
        }
        l.row = row;
    }
    out
}

/// Whether a segment (thickened by `hw`) meets the rectangle `r`.
fn segment_meets(a: (i32, i32), b: (i32, i32), hw: i32, r: PxRect) -> bool {
    let (x0, y0, x1, y1) = (
        (r.0 - hw) as f64,
        (r.1 - hw) as f64,
        (r.2 + hw) as f64,
        (r.3 + hw) as f64,
    );
    // Liang–Barsky clipping of the segment to the grown rectangle
    let (ax, ay) = (a.0 as f64, a.1 as f64);
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Whether the rectangle `r` is clear of every obstacle.
pub fn clear_of(r: PxRect, obstacles: &[Obstacle]) -> bool {
    obstacles.iter().all(|o| match *o {
        Obstacle::Segment(a, b, hw) => !segment_meets(a, b, hw, r),
        Obstacle::Rect(q) => q.2 < r.0 || q.0 > r.2 || q.3 < r.1 || q.1 > r.3,
    })
}

/// The first corner (`preferred` first, then upper right, upper left, lower right, lower left) where a legend of
/// `size` covers nothing.
fn free_corner(
    preferred: Legend,
    plot: PxRect,
    size: (i32, i32),
    obstacles: &[Obstacle],
) -> Option<PxRect> {
    [
        preferred,
        Legend::UpperRight,
        Legend::UpperLeft,
        Legend::LowerRight,
        Legend::LowerLeft,
    ]
    .into_iter()
    .map(|c| corner(c, plot, size))
    .find(|&r| clear_of(r, obstacles))
}

/// Draws a legend box at `rect` (pixels of `area`): a swatch of each series' line and its label.
fn draw_legend<DB: DrawingBackend>(
    what: &str,
    area: &DrawingArea<DB, Shift>,
    entries: &[(&str, RGBColor, u32, LineKind)],
    rect: PxRect,
) -> Result<(), PlotError> {
    let e = draw_err(what);
    // `rect` is in the backend's pixels, the area's coordinates are from its corner
    let base = area.get_base_pixel();
    let rect = (
        rect.0 - base.0,
        rect.1 - base.1,
        rect.2 - base.0,
        rect.3 - base.1,
    );
    area.draw(&Rectangle::new(
        [(rect.0, rect.1), (rect.2, rect.3)],
        WHITE.mix(0.9).filled(),
    ))
    .map_err(&e)?;
    area.draw(&Rectangle::new(
        [(rect.0, rect.1), (rect.2, rect.3)],
        BLACK.mix(0.4),
    ))
    .map_err(&e)?;
    let row = legend_row_px();
    for (k, &(label, color, width, line)) in entries.iter().enumerate() {
        let y = rect.1 + LEGEND_MARGIN_PX / 2 + row * k as i32 + row / 2;
        let x = rect.0 + LEGEND_MARGIN_PX;
        let st = color.stroke_width(width);
        let swatch = vec![(x, y), (x + LEGEND_SWATCH_PX, y)];
        match line {
            LineKind::Solid => area.draw(&PathElement::new(swatch, st)),
            LineKind::Dashed => {
                area.draw(&plotters::element::DashedPathElement::new(swatch, 7, 4, st))
            }
        }
        .map_err(&e)?;
        area.draw(&Text::new(
            label.to_string(),
            (x + LEGEND_SWATCH_PX + LEGEND_MARGIN_PX, y),
            font(LEGEND_FONT_PX).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))
        .map_err(&e)?;
    }
    Ok(())
}

/// Ranges for an equal-aspect plot: each covers its `need` range and is centred on it, and the one with room to
/// spare grows so that a unit spans as many pixels along x as along y in a plot area of `plot_px` pixels.
pub fn equal_aspect(
    x_need: (f64, f64),
    y_need: (f64, f64),
    plot_px: (u32, u32),
) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (plot_px.0.max(1) as f64, plot_px.1.max(1) as f64);
    let units_per_px = ((x_need.1 - x_need.0) / w).max((y_need.1 - y_need.0) / h);
    let (cx, cy) = (0.5 * (x_need.0 + x_need.1), 0.5 * (y_need.0 + y_need.1));
    let (hx, hy) = (0.5 * units_per_px * w, 0.5 * units_per_px * h);
    ((cx - hx, cx + hx), (cy - hy, cy + hy))
}

/// [`equal_aspect`], keeping at least `band_px` pixels between `edge` and the y range's end beyond it (the top if
/// `above`, else the bottom): room for a legend off the data. The band is measured at the scale of the ranges it
/// makes, so it is settled in a few rounds (the scale changes only when the y range comes to bind).
pub fn equal_aspect_with_band(
    x_need: (f64, f64),
    y_need: (f64, f64),
    plot_px: (u32, u32),
    edge: f64,
    band_px: f64,
    above: bool,
) -> ((f64, f64), (f64, f64)) {
    let (mut xr, mut yr) = equal_aspect(x_need, y_need, plot_px);
    let mut y_need = y_need;
    for _ in 0..3 {
        let per_px = (yr.1 - yr.0) / plot_px.1.max(1) as f64;
        if above {
            y_need.1 = y_need.1.max(edge + band_px * per_px);
        } else {
            y_need.0 = y_need.0.min(edge - band_px * per_px);
        }
        (xr, yr) = equal_aspect(x_need, y_need, plot_px);
    }
    (xr, yr)
}

/// The height to leave for plotters' own legend box (`configure_series_labels`) of `rows` entries in `font_px`
/// text: its rows are 1.25 lines each with a 10 px margin round them, 5 px from the plot's edge, and 7 px to spare.
pub fn plotters_legend_band_px(rows: usize, font_px: f64) -> f64 {
    rows as f64 * font_px * 1.25 + 2.0 * 10.0 + 12.0
}

/// The top of the y range `[y0, y1]` grown so that, in a plot `plot_h_px` tall, the data keep their span below a
/// band of `band_px` at the top.
pub fn top_with_band(y0: f64, y1: f64, plot_h_px: f64, band_px: f64) -> f64 {
    y0 + (y1 - y0) * plot_h_px / (plot_h_px - band_px).max(1.0)
}

/// Decimals that tell apart ticks about `span / n` apart.
pub fn tick_decimals(span: f64, n: usize) -> usize {
    let step = span.abs() / n.max(1) as f64;
    if !(step > 0.0 && step.is_finite()) {
        return 1;
    }
    (-(step.log10().floor())).clamp(0.0, 6.0) as usize
}

/// A tick label with `decimals` decimals, never "-0".
pub fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// The finite points of a line, keeping a point only once it is at least 2 pixels (in `to_px`'s mapping) from the
/// last kept one, and always the last: thick lines drawn through many points per pixel only draw noise.
pub fn decimate(
    points: &[(f64, f64)],
    to_px: impl Fn((f64, f64)) -> (i32, i32),
) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len().min(4096));
    let mut last_px: Option<(i32, i32)> = None;
    let mut pending: Option<(f64, f64)> = None;
    for &p in points {
        if !(p.0.is_finite() && p.1.is_finite()) {
            continue;
        }
        let px = to_px(p);
        match last_px {
            Some(l) if (px.0 - l.0).abs() + (px.1 - l.1).abs() < 2 => pending = Some(p),
            _ => {
                out.push(p);
                last_px = Some(px);
                pending = None;
            }
        }
    }
    out.extend(pending);
    out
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

    /// A go, its window and a wave-off a few pixels later (the `sea-state-6` decision) would print over each other
    /// on one line: they take three rows (the wave-off's label, ending 17 px right of the go, starts left of the
    /// go's, so it takes the top row), no two labels of a row closer than the gap, while a far event stays on row 0
    /// where it was drawn before the layout.
    #[test]
    fn close_event_labels_stack_and_far_ones_stay_on_the_top_row() {
        let windows = vec![Window::new("window 1", 50.0, 56.0)];
        let markers = vec![
            Marker {
                label: "go".into(),
                t_s: 50.0,
            },
            Marker {
                label: "wave-off".into(),
                t_s: 53.4,
            },
            Marker {
                label: "touchdown".into(),
                t_s: 250.0,
            },
        ];
        // 5 px per second, as in the deck figure
        let labels = event_labels(&windows, &markers, (40.0, 280.0), |t| {
            (5.0 * t).round() as i32
        });
        let row = |text: &str| labels.iter().find(|l| l.text == text).unwrap().row;
        assert_eq!(row("touchdown"), 0);
        assert_eq!(row("wave-off"), 0);
        let mut close = [row("wave-off"), row("go"), row("window 1")];
        close.sort();
        assert_eq!(close, [0, 1, 2]);
        for a in &labels {
            // each box is the text's own width, anchored where its event is
            let width = crate::report::text::layout(a.text, a.size_px as f32)
                .width_px
                .ceil() as i32;
            assert_eq!(a.x1_px - a.x0_px, width, "{a:?}");
            for b in &labels {
                if a.text != b.text && a.row == b.row {
                    assert!(
                        a.x1_px + EVENT_LABEL_GAP_PX <= b.x0_px
                            || b.x1_px + EVENT_LABEL_GAP_PX <= a.x0_px,
                        "{a:?} and {b:?} share a row"
                    );
                }
            }
        }
    }

    #[test]
    fn tick_labels_have_enough_decimals_and_no_negative_zero() {
        assert_eq!(tick_decimals(50.0, 12), 0);
        assert_eq!(tick_decimals(0.6, 6), 1);
        assert_eq!(tick_decimals(0.06, 6), 2);
        assert_eq!(tick_label(-0.0001, 2), "0.00");
        assert_eq!(tick_label(-0.25, 2), "-0.25");
    }

    #[test]
    fn decimate_keeps_shape_and_the_last_point() {
        let pts: Vec<(f64, f64)> = (0..1000).map(|i| (i as f64 * 0.001, 0.0)).collect();
        // one pixel per 0.01: 1000 points over 100 px, keep one per 2 px
        let d = decimate(&pts, |(x, y)| ((x * 100.0) as i32, (y * 100.0) as i32));
        assert!(d.len() >= 50 && d.len() <= 52, "{}", d.len());
        assert_eq!(d.last(), pts.last());
        let with_nan = [(0.0, f64::NAN), (1.0, 1.0)];
        assert_eq!(decimate(&with_nan, |_| (0, 0)), vec![(1.0, 1.0)]);
    }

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
