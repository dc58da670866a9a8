//! Drawing one time-series panel: its mesh, the shaded windows and markers with their labels, the series clipped to
//! the range, and the legend where it covers nothing.

use super::color::{BLACK, WINDOW_EDGE, WINDOW_FILL};
use super::legend::{
    LEGEND_INSET_PX, corner, draw_legend, free_corner, legend_entries, legend_size, panel_obstacles,
};
use super::{
    Legend, LineKind, Marker, Panel, PlotError, Window, decimate, draw_err, event_label_row_px,
    event_labels, font, tick_decimals, tick_label, top_with_band,
};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Pixels between the lowest row of event labels and the top of the data.
const LABEL_BAND_PAD_PX: i32 = 4;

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
    // The windows' and markers' labels sit in a band above the data: the y range grows until the band holds their
    // rows, so no curve nor limit line runs through a label.
    let y1_data = y1;
    let mut y1 = y1;
    let mut label_band_px = 0;
    if labels {
        let chart = build(y1).map_err(&e)?;
        let rows = event_labels(windows, markers, x_range, |t| {
            chart.backend_coord(&(t, y1)).0
        })
        .iter()
        .map(|l| l.row + 1)
        .max()
        .unwrap_or(0);
        let plot = chart.plotting_area().get_pixel_range();
        let plot_h = (plot.1.end - plot.1.start) as f64;
        let band = (rows as i32 * event_label_row_px() + LABEL_BAND_PAD_PX) as f64;
        if rows > 0 && plot_h > band + 20.0 {
            y1 = top_with_band(y0, y1, plot_h, band);
            label_band_px = band as i32;
        }
    }
    // The legend goes in the first corner (the panel's choice first) below the labels' band where it covers no
    // series; where every corner is taken, the y range grows until the band above the data holds it.
    let legend = legend_entries(panel);
    let mut placement = None;
    if !legend.is_empty() && panel.legend != Legend::Hidden {
        let chart = build(y1).map_err(&e)?;
        let (w, h) = legend_size(&legend);
        let plot = chart.plotting_area().get_pixel_range();
        let obstacles = panel_obstacles(panel, (x_range, y1), windows, markers, labels, |p| {
            chart.backend_coord(&p)
        });
        placement = free_corner(
            panel.legend,
            (
                plot.0.start,
                plot.1.start + label_band_px,
                plot.0.end,
                plot.1.end,
            ),
            (w, h),
            &obstacles,
        );
        if placement.is_none() && panel.y_range.is_none() {
            let plot_h = (plot.1.end - plot.1.start) as f64;
            // the legend sits under the labels' band: both bands above the data, measured from the data's top
            // (growing the already grown range by the legend's band alone left it short by L·B/H pixels, and the
            // bound lines of sliding_surface.png ran through the legends' last rows)
            let band = (label_band_px + h + 2 * LEGEND_INSET_PX) as f64;
            if plot_h > band + 20.0 {
                y1 = top_with_band(y0, y1_data, plot_h, band);
                let chart = build(y1).map_err(&e)?;
                let obstacles =
                    panel_obstacles(panel, (x_range, y1), windows, markers, labels, |p| {
                        chart.backend_coord(&p)
                    });
                placement = free_corner(
                    panel.legend,
                    (
                        plot.0.start,
                        plot.1.start + label_band_px,
                        plot.0.end,
                        plot.1.end,
                    ),
                    (w, h),
                    &obstacles,
                );
            }
        }
        // nothing free even so: the panel's own corner
        if placement.is_none() {
            placement = Some(corner(
                panel.legend,
                (
                    plot.0.start,
                    plot.1.start + label_band_px,
                    plot.0.end,
                    plot.1.end,
                ),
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
    // each window's edges, so that two windows that meet (one gust's window ending where the next one's starts)
    // show where one ends
    for w in windows {
        for t in [w.start_s, w.end_s] {
            if t > x_range.0 && t < x_range.1 {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        [(t, y0), (t, y1)],
                        WINDOW_EDGE.stroke_width(1),
                    )))
                    .map_err(&e)?;
            }
        }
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
        if s.markers {
            let color = s.color;
            chart
                .draw_series(
                    s.points
                        .iter()
                        .filter(|p| p.0.is_finite() && p.1.is_finite() && p.1 >= y0 && p.1 <= y1)
                        .map(|&p| Circle::new(p, 5, color.filled())),
                )
                .map_err(&e)?;
        }
    }
    if let Some(rect) = placement {
        draw_legend(what, area, &legend, rect)?;
    }
    Ok(())
}
