//! `touchdown.png`: the last seconds before and after contact (gear height, deck motion, sink rate) and the top view
//! of the deck with the touchdown points.

use super::color::controller_color;
use super::common::{draw_series_legend, main_run, series_of, star, star_swatch, touchdown_time};
use crate::plot::{
    self, BLACK, BLUE, GREY, Marker, ORANGE, Panel, PlotError, RED, Series, draw_err, draw_panel,
    font, titled,
};
use crate::report::ControllerRun;
use crate::scenario::Scenario;
use crate::ship::ShipMotion;
use crate::sim::Sample;
use plotters::coord::Shift;
use plotters::prelude::*;

/// `touchdown.png`: gear height, deck heave, relative sink rate over the last seconds, and the top view of the deck.
pub(super) fn touchdown<DB: DrawingBackend>(
    what: &str,
    root: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    runs: &[ControllerRun],
) -> Result<(), PlotError> {
    let ship = ShipMotion::new(&scenario.ship, scenario.nominal_touchdown_s());
    let t_td = touchdown_time(runs);
    let t_end = runs.iter().map(|r| r.run.sim_time_s).fold(0.0, f64::max);
    let x_range = (t_td - 6.0, t_end);
    let body = titled(
        what,
        root,
        &format!(
            "Touchdown: the last {:.0} s (first contact of {} at t = {t_td:.2} s)",
            x_range.1 - x_range.0,
            main_run(runs).run.controller
        ),
    )?;
    let cells = body.split_evenly((2, 2));
    let last = |r: &ControllerRun| -> Vec<Sample> {
        r.run
            .samples
            .iter()
            .filter(|s| s.t_s >= x_range.0 - 0.05)
            .copied()
            .collect()
    };
    let markers: Vec<Marker> = runs
        .iter()
        .filter_map(|r| r.summary.touchdown.as_ref().map(|t| (r, t)))
        .take(1)
        .map(|(r, t)| Marker {
            label: format!("{} contact ", r.run.controller),
            t_s: t.time_s,
        })
        .collect();
    let height = Panel::new(
        "gear above deck (m)",
        runs.iter()
            .map(|r| series_of(r, &last(r), "", |s| s.gear_height_above_deck_m))
            .collect(),
    );
    draw_panel(
        what,
        &cells[0],
        &height,
        x_range,
        &[],
        &markers,
        Some("time (s)"),
        true,
    )?;
    let main = last(main_run(runs));
    // the deck's heave (m) above its roll and pitch (°): one unit per axis
    let heave = Panel::new(
        "deck heave (m)",
        vec![Series::new(
            "heave",
            BLACK,
            plot::points(&main, |s| s.t_s, |s| s.deck_heave_m),
        )],
    );
    let angles = Panel::new(
        "deck pitch, roll (°)",
        vec![
            Series::new(
                "pitch",
                ORANGE,
                plot::points(&main, |s| s.t_s, |s| s.deck_pitch_deg),
            )
            .dashed(),
            Series::new(
                "roll",
                BLUE,
                plot::points(&main, |s| s.t_s, |s| s.deck_roll_deg),
            )
            .dashed(),
        ],
    );
    let h = cells[1].dim_in_pixel().1;
    let (top, bottom) = cells[1].split_vertically(h * 45 / 100);
    draw_panel(what, &top, &heave, x_range, &[], &markers, None, true)?;
    draw_panel(
        what,
        &bottom,
        &angles,
        x_range,
        &[],
        &markers,
        Some("time (s)"),
        false,
    )?;
    let mut sink: Vec<Series> = runs
        .iter()
        .map(|r| {
            let s = last(r);
            let pts: Vec<(f64, f64)> = s
                .windows(2)
                .map(|w| {
                    let dt = w[1].t_s - w[0].t_s;
                    (
                        0.5 * (w[0].t_s + w[1].t_s),
                        -(w[1].gear_height_above_deck_m - w[0].gear_height_above_deck_m) / dt,
                    )
                })
                .collect();
            let at = r.summary.touchdown.as_ref().map_or(String::new(), |t| {
                format!(": {:.3} m/s at contact", t.sink_rate_mps)
            });
            Series::new(
                format!("{}{at}", r.run.controller),
                controller_color(&r.run.controller),
                pts,
            )
        })
        .collect();
    let v = scenario.approach.touchdown_sink_rate_mps;
    sink.push(
        Series::new(
            format!("reference {v:.2} m/s"),
            GREY,
            vec![(x_range.0, v), (x_range.1, v)],
        )
        .dashed(),
    );
    let sink_panel = Panel::new("sink rate rel. deck (m/s)", sink);
    draw_panel(
        what,
        &cells[2],
        &sink_panel,
        x_range,
        &[],
        &markers,
        Some("time (s)"),
        true,
    )?;
    let w = cells[3].dim_in_pixel().0;
    let (deck, zoom) = cells[3].split_horizontally(w * 64 / 100);
    deck_top_view(what, &deck, scenario, &ship, runs, x_range.0, None)?;
    let max_err = runs
        .iter()
        .filter_map(|r| r.summary.touchdown.as_ref().map(|t| t.position_error_m))
        .fold(0.0, f64::max);
    let half = (1.4 * max_err).max(0.05);
    deck_top_view(what, &zoom, scenario, &ship, runs, x_range.0, Some(half))
}

/// Top view of the flight deck in the deck frame (origin at the target), with the gear's track and touchdown points.
fn deck_top_view<DB: DrawingBackend>(
    what: &str,
    area: &DrawingArea<DB, Shift>,
    scenario: &Scenario,
    ship: &ShipMotion,
    runs: &[ControllerRun],
    t_from: f64,
    zoom_half_m: Option<f64>,
) -> Result<(), PlotError> {
    let e = draw_err(what);
    let c = &scenario.ship;
    let x0 = -c.target_from_stern_m[0];
    let x1 = c.deck_length_m - c.target_from_stern_m[0];
    let hb = c.beam_m / 2.0;
    let (y0, y1) = (
        -hb - c.target_from_stern_m[1],
        hb - c.target_from_stern_m[1],
    );
    // equal aspect: a metre along the deck spans as many pixels as a metre across it
    let need = match zoom_half_m {
        Some(h) => ((-h, h), (-h, h)),
        None => ((x0 - 2.0, x1 + 2.0), (y0 - 2.0, y1 + 2.0)),
    };
    let caption = match zoom_half_m {
        // the axes' extents follow the cell's shape (equal scales), so the caption names none
        Some(_) => "Zoom around the target (equal scales)".to_string(),
        None => "Top view of the flight deck (deck frame, origin at the target)".to_string(),
    };
    let body = area.titled(&caption, font(17)).map_err(&e)?;
    let build = |xr: (f64, f64), yr: (f64, f64)| {
        ChartBuilder::on(&body)
            .margin(8)
            .margin_right(20)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
    };
    let plot_px = build(need.0, need.1)
        .map_err(&e)?
        .plotting_area()
        .dim_in_pixel();
    let (xr, yr) = if zoom_half_m.is_none() {
        // the legend (a row per touchdown and the target, 14 px text) goes in a band below the deck, off the deck
        // and its tracks
        let entries = 2 + runs
            .iter()
            .filter(|r| r.summary.touchdown.is_some())
            .count();
        let band_px = plot::plotters_legend_band_px(entries, 14.0);
        plot::equal_aspect_with_band(need.0, need.1, plot_px, y0, band_px, false)
    } else {
        plot::equal_aspect(need.0, need.1, plot_px)
    };
    let mut chart = build(xr, yr).map_err(&e)?;
    // tick labels with the decimals the spacing needs, never "-0.0"
    let x_ticks = if zoom_half_m.is_some() { 5 } else { 10 };
    let (dx, dy) = (
        plot::tick_decimals(xr.1 - xr.0, x_ticks),
        plot::tick_decimals(yr.1 - yr.0, 10),
    );
    let fx = move |v: &f64| plot::tick_label(*v, dx);
    let fy = move |v: &f64| plot::tick_label(*v, dy);
    chart
        .configure_mesh()
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(220, 220, 220))
        .x_desc("along the deck, forward (m)")
        .y_desc("across, port (m)")
        .label_style(font(14))
        .axis_desc_style(font(15))
        .x_labels(x_ticks)
        .draw()
        .map_err(&e)?;
    let inside = |p: (f64, f64)| p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1;
    if zoom_half_m.is_some() {
        chart
            .plotting_area()
            .fill(&RGBColor(205, 212, 222).mix(0.6))
            .map_err(&e)?;
    }
    let deck_shapes = zoom_half_m.is_none();
    if deck_shapes {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x1, y1)],
                RGBColor(205, 212, 222).filled(),
            )))
            .map_err(&e)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
                BLACK.stroke_width(2),
            )))
            .map_err(&e)?;
        // hangar face and its label; stern label
        chart
            .draw_series([
                Text::new(
                    "hangar",
                    (x1 - 0.3, y1 - 0.4),
                    font(15).transform(FontTransform::Rotate90),
                ),
                Text::new("stern", (x0 + 0.3, y1 - 0.4), font(15)),
            ])
            .map_err(&e)?;
    }
    // the radius within which a touchdown is on the spot (`touchdown.target_radius_m`: outside it the outcome is
    // `off_target`), dashed around the target where the view holds it
    let radius_m = scenario.touchdown.target_radius_m();
    if zoom_half_m.is_none_or(|h| radius_m <= h) {
        let ring: Vec<(f64, f64)> = (0..=96)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 96.0;
                (radius_m * a.cos(), radius_m * a.sin())
            })
            .collect();
        chart
            .draw_series(DashedLineSeries::new(ring, 6, 4, RED.stroke_width(2)))
            .map_err(&e)?
            .label(format!(
                "on target: within {radius_m:.2} m (touchdown.target_radius_m)"
            ))
            .legend(|(x, y)| PathElement::new(vec![(x + 2, y), (x + 22, y)], RED.stroke_width(2)));
    }
    // the target under the tracks and the touchdown points, so a touchdown on it stays visible
    chart
        .draw_series(std::iter::once(
            EmptyElement::at((0.0, 0.0)) + star(11.0, RED.mix(0.9).filled()),
        ))
        .map_err(&e)?
        .label("target")
        .legend(star_swatch);
    let target_ship = ship.geometry.target_ship_m;
    for r in runs {
        let col = controller_color(&r.run.controller);
        let track: Vec<(f64, f64)> = r
            .run
            .samples
            .iter()
            .filter(|s| s.t_s >= t_from)
            .map(|s| {
                let st = ship.state(s.t_s);
                let p = st.world_from_ship.inverse() * (s.position_m - st.origin_m) - target_ship;
                (p.x, p.y)
            })
            .filter(|&p| inside(p))
            .collect();
        chart
            .draw_series(LineSeries::new(track, col.stroke_width(1)))
            .map_err(&e)?;
        if let Some(t) = &r.summary.touchdown {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (t.longitudinal_error_m, t.lateral_error_m),
                    6,
                    col.filled(),
                )))
                .map_err(&e)?
                .label(format!(
                    "{}: error {:.3} m (along {:+.3}, across {:+.3})",
                    r.run.controller, t.position_error_m, t.longitudinal_error_m, t.lateral_error_m
                ))
                .legend(move |(x, y)| Circle::new((x + 12, y), 5, col.filled()));
        }
    }
    if zoom_half_m.is_some() {
        return Ok(());
    }
    draw_series_legend(what, &mut chart, SeriesLabelPosition::LowerLeft, 14)
}
