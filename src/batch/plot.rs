//! `dispersion.png`: the touchdown points of a campaign on a top view of the flight deck, with the target and the
//! 1σ and 2σ ellipses of the landed runs.

use super::{RunRow, sigma_ellipse, touchdown_covariance};
use crate::output::OutputError;
use crate::ship::ShipGeometry;
use plotters::prelude::*;
use std::path::Path;

/// Draws the dispersion plot of `rows` (touchdown points relative to the target, deck frame) into a PNG at `path`,
/// written atomically.
pub fn dispersion_png(
    path: &Path,
    rows: &[RunRow],
    deck: &ShipGeometry,
    title: &str,
) -> Result<(), OutputError> {
    let what = "dispersion.png";
    let png = crate::plot::render_png(what, (1400, 1000), |root| {
        draw(root, rows, deck, title).map_err(crate::plot::draw_err(what))
    })
    .map_err(|e| OutputError::File {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })?;
    crate::output::write_atomic(path, &png)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    rows: &[RunRow],
    deck: &ShipGeometry,
    title: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let root = root.margin(10, 0, 0, 0).titled(title, ("sans-serif", 30))?;
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 * 11 / 20);
    let pts: Vec<(f64, f64, &str)> = rows
        .iter()
        .map(|r| {
            (
                r.figure("longitudinal_error_m"),
                r.figure("lateral_error_m"),
                r.outcome.as_str(),
            )
        })
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    // left: the whole flight deck (and any point off it)
    let stern = -deck.length_m / 2.0 - deck.target_ship_m.x;
    let fwd = stern + deck.deck_length_m;
    let (port, stbd) = (
        deck.beam_m / 2.0 - deck.target_ship_m.y,
        -deck.beam_m / 2.0 - deck.target_ship_m.y,
    );
    let (mut x0, mut x1, mut y0, mut y1) = (stern - 1.0, fwd + 1.0, stbd - 1.0, port + 1.0);
    for p in &pts {
        x0 = x0.min(p.0 - 0.5);
        x1 = x1.max(p.0 + 0.5);
        y0 = y0.min(p.1 - 0.5);
        y1 = y1.max(p.1 + 0.5);
    }
    panel(
        &left,
        &pts,
        rows,
        [x0, x1, y0, y1],
        Some([stern, fwd, stbd, port]),
        "flight deck (top view)",
        1.0,
        "m",
    )?;
    // right: zoomed on the touchdown points, in centimetres
    let r = pts
        .iter()
        .map(|p| p.0.abs().max(p.1.abs()))
        .fold(0.01, f64::max)
        * 1.25;
    panel(
        &right,
        &pts,
        rows,
        [-r, r, -r, r],
        None,
        "zoom on the touchdown points",
        100.0,
        "cm",
    )?;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    pts: &[(f64, f64, &str)],
    rows: &[RunRow],
    range_m: [f64; 4],
    deck_m: Option<[f64; 4]>,
    caption: &str,
    scale: f64,
    unit: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let [x0, x1, y0, y1] = range_m.map(|v| v * scale);
    // equal aspect, so that the 1σ and 2σ ellipses keep their shape: the caption first (drawn once), then the chart
    // built once to measure its plotting area and again on the ranges that give both axes the same scale
    let body = area.titled(caption, ("sans-serif", 24))?;
    let build = |xr: (f64, f64), yr: (f64, f64)| {
        ChartBuilder::on(&body)
            .margin(15)
            .margin_right(30)
            .x_label_area_size(55)
            .y_label_area_size(75)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
    };
    let plot_px = build((x0, x1), (y0, y1))?.plotting_area().dim_in_pixel();
    let (xr, yr) = match deck_m.map(|v| v.map(|x| x * scale)) {
        // the legend (18 px text) goes in a band above the deck, off it: the deck, the target, the outcomes drawn
        // and the two ellipses make at most 8 rows
        Some([.., port]) => {
            let rows = 2
                + [
                    "landed",
                    "off_target",
                    "hard_landing",
                    "missed_deck",
                    "crashed",
                ]
                .iter()
                .filter(|o| pts.iter().any(|p| p.2 == **o))
                .count()
                + 2;
            let band_px = crate::plot::plotters_legend_band_px(rows, 18.0);
            crate::plot::equal_aspect_with_band((x0, x1), (y0, y1), plot_px, port, band_px, true)
        }
        None => crate::plot::equal_aspect((x0, x1), (y0, y1), plot_px),
    };
    let mut chart = build(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc(format!("along the deck, forward of the target ({unit})"))
        .y_desc(format!("across the deck, to port ({unit})"))
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()?;
    if let Some([a, b, c, d]) = deck_m.map(|v| v.map(|x| x * scale)) {
        let deck_colour = RGBColor(205, 210, 215);
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, c), (b, d)],
            deck_colour.filled(),
        )))?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, c), (b, d)],
                BLACK.stroke_width(2),
            )))?
            .label("flight deck")
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 16, y + 6)], deck_colour.filled())
            });
    }
    // the target: a red star under the points, and its outline over them and the ellipses (a cluster of landed points hid it)
    let star: Vec<(i32, i32)> = (0..10)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 + i as f64 * std::f64::consts::PI / 5.0;
            let r = if i % 2 == 0 { 14.0 } else { 6.0 };
            ((r * a.cos()) as i32, (-r * a.sin()) as i32)
        })
        .collect();
    let small: Vec<(i32, i32)> = star.iter().map(|p| (p.0 / 2, p.1 / 2)).collect();
    let mut outline = star.clone();
    outline.push(star[0]);
    chart
        .draw_series(std::iter::once(
            EmptyElement::at((0.0, 0.0)) + Polygon::new(star, RED.filled()),
        ))?
        .label("target")
        .legend(move |(x, y)| {
            EmptyElement::at((x + 8, y)) + Polygon::new(small.clone(), RED.filled())
        });
    for (outcome, colour) in [
        ("landed", RGBColor(30, 140, 60)),
        ("off_target", RGBColor(0, 150, 170)),
        ("hard_landing", RGBColor(230, 140, 0)),
        ("missed_deck", RGBColor(120, 60, 200)),
        ("crashed", RGBColor(200, 0, 0)),
    ] {
        let series: Vec<(f64, f64)> = pts
            .iter()
            .filter(|p| p.2 == outcome)
            .map(|p| (p.0 * scale, p.1 * scale))
            .collect();
        if series.is_empty() {
            continue;
        }
        let n = series.len();
        chart
            .draw_series(
                series
                    .into_iter()
                    .map(move |p| Circle::new(p, 3, colour.filled())),
            )?
            .label(format!("{outcome} ({n})"))
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, colour.filled()));
    }
    let landed: Vec<RunRow> = rows
        .iter()
        .filter(|r| r.outcome == "landed")
        .cloned()
        .collect();
    if let Some((m, c)) = touchdown_covariance(&landed) {
        for (k, style) in [
            (1.0, BLUE.stroke_width(3)),
            (2.0, BLUE.mix(0.6).stroke_width(2)),
        ] {
            let ellipse: Vec<(f64, f64)> = sigma_ellipse(m, c, k, 120)
                .into_iter()
                .map(|(x, y)| (x * scale, y * scale))
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(ellipse, style)))?
                .label(format!("{k:.0}σ ellipse (landed)"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
    }
    // last: the target's outline over the points and the ellipses
    chart.draw_series(std::iter::once(
        EmptyElement::at((0.0, 0.0)) + PathElement::new(outline, RED.stroke_width(2)),
    ))?;
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}
