//! The plots beside the 3D view (egui_plot): tracking error, disturbance force and its estimate, height above the
//! deck with the deck's heave, control force with its saturation, and the navigation's error where it estimates.
//! Each shades the gust windows, draws a cursor at the current time, overlays the comparison run (dashed orange)
//! and the run before the last edit (grey), both under the shown run's lines, and sets the time where it is clicked
//! or dragged. Each plot's legend is a line of coloured names beside its title, in the panel's own text size, so
//! it is readable at 1× and never covers a curve.

use super::state::{AppState, RunView};
use egui::{Color32, RichText};
use egui_plot::{Line, LineStyle, Plot, PlotPoints, Span, VLine};

/// Axis colours: x, y, z (and the norm in white).
const AXIS_COLORS: [Color32; 3] = [
    Color32::from_rgb(235, 90, 80),
    Color32::from_rgb(90, 200, 110),
    Color32::from_rgb(90, 150, 240),
];
const NORM_COLOR: Color32 = Color32::from_rgb(240, 240, 240);
/// The compared run's lines (and its figures in the readouts).
pub(super) const COMPARE_COLOR: Color32 = Color32::from_rgb(250, 190, 60);
/// The run before the last edit: grey, under everything else.
const BEFORE_COLOR: Color32 = Color32::from_rgb(140, 140, 150);
/// The overlaid runs' lines: drawn first and wider than the shown run's, so where the runs coincide the shown run's
/// line lies on top with the overlay at its edges.
const OVERLAY_WIDTH: f32 = 2.6;
const GUST_FILL: Color32 = Color32::from_rgba_premultiplied(60, 24, 80, 70);
const SAT_FILL: Color32 = Color32::from_rgba_premultiplied(90, 30, 20, 60);
const CURSOR_COLOR: Color32 = Color32::from_rgb(255, 230, 80);
const LIMIT_COLOR: Color32 = Color32::from_rgb(200, 80, 60);

/// A run drawn under the shown one: its name in the legends, its colour, whether dashed.
struct Overlay<'v> {
    view: &'v RunView,
    tag: String,
    color: Color32,
    dashed: bool,
}

impl<'v> Overlay<'v> {
    fn line(&self, pts: &'v [egui_plot::PlotPoint]) -> Line<'v> {
        let l = line(&self.tag, pts, self.color, OVERLAY_WIDTH);
        if self.dashed { l.style(dash()) } else { l }
    }

    fn key(&self, what: &str) -> Key {
        Key {
            name: format!("{what} {}", self.tag),
            color: self.color,
            dashed: self.dashed,
        }
    }
}

/// One legend entry: a name in its line's colour, marked solid or dashed.
struct Key {
    name: String,
    color: Color32,
    dashed: bool,
}

fn key(name: &str, color: Color32, dashed: bool) -> Key {
    Key {
        name: name.to_string(),
        color,
        dashed,
    }
}

/// The four plots (five with the navigation's) stacked in the space given.
pub fn plots_ui(ui: &mut egui::Ui, state: &mut AppState) {
    let Some(view) = state.shown.as_ref() else {
        ui.centered_and_justified(|ui| ui.label("flying the first landing…"));
        return;
    };
    let t = state.playback.t_s;
    let end = view.end_s();
    let gap = ui.spacing().item_spacing.y;
    let has_nav = !view.plots.nav_error_m[0].is_empty();
    let n_plots = if has_nav { 5.0 } else { 4.0 };
    // each plot's title row (wrapping to two lines when its legend is long) and the caption under them
    let title_h = 2.0 * ui.text_style_height(&egui::TextStyle::Body);
    let h = ((ui.available_height() - n_plots * (2.0 * gap + title_h) - 24.0) / n_plots).max(60.0);
    let mut new_t = None;
    let link = ui.scope_id().with("time_axis");
    let mut overlays = Vec::new();
    if let Some(b) = state.before.as_ref().filter(|_| state.show_before) {
        overlays.push(Overlay {
            view: b,
            tag: "before".into(),
            color: BEFORE_COLOR,
            dashed: false,
        });
    }
    if let Some(c) = state.compare.as_ref() {
        overlays.push(Overlay {
            view: c,
            tag: c.run.controller.clone(),
            color: COMPARE_COLOR,
            dashed: true,
        });
    }
    let overlays = &overlays;
    let frame = PlotFrame {
        h,
        end,
        t,
        link,
        view,
    };

    let mut keys = Vec::new();
    for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
        keys.push(key(name, AXIS_COLORS[k], false));
    }
    keys.push(key("|e|", NORM_COLOR, false));
    keys.extend(overlays.iter().map(|o| o.key("|e|")));
    new_t = new_t.or(frame.show(
        ui,
        "plot_error",
        "Position tracking error (to the touchdown)",
        "m",
        &keys,
        move |p| {
            for o in overlays {
                p.line(o.line(&o.view.plots.error_norm_m));
            }
            for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
                p.line(line(name, &view.plots.error_m[k], AXIS_COLORS[k], 1.2));
            }
            p.line(line("|e|", &view.plots.error_norm_m, NORM_COLOR, 1.8));
        },
    ));

    let has_est = !view.plots.estimate_n[0].is_empty();
    let mut keys = Vec::new();
    for (k, name) in ["dx", "dy", "dz"].into_iter().enumerate() {
        keys.push(key(name, AXIS_COLORS[k], false));
    }
    if has_est {
        keys.push(key("estimates", NORM_COLOR, true));
    }
    // an overlaid run shows its estimate of dx where it has one (the observer's behaviour is what differs between
    // controllers), else its true dx
    let overlay_dx = |o: &Overlay<'_>| -> &'static str {
        if o.view.plots.estimate_n[0].is_empty() {
            "dx"
        } else {
            "est. dx"
        }
    };
    keys.extend(overlays.iter().map(|o| o.key(overlay_dx(o))));
    new_t = new_t.or(frame.show(
        ui,
        "plot_dist",
        "Disturbance force: true (solid), estimated (dashed)",
        "N",
        &keys,
        move |p| {
            for o in overlays {
                let est = &o.view.plots.estimate_n[0];
                let series = if est.is_empty() {
                    &o.view.plots.disturbance_n[0]
                } else {
                    est
                };
                p.line(o.line(series));
            }
            for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
                p.line(line(
                    &format!("d{name}"),
                    &view.plots.disturbance_n[k],
                    AXIS_COLORS[k],
                    1.4,
                ));
                if !view.plots.estimate_n[k].is_empty() {
                    p.line(
                        line(
                            &format!("est. d{name}"),
                            &view.plots.estimate_n[k],
                            AXIS_COLORS[k].gamma_multiply(0.8),
                            1.4,
                        )
                        .style(dash()),
                    );
                }
            }
        },
    ));

    let mut keys = vec![
        key("above deck", NORM_COLOR, false),
        key("deck heave", AXIS_COLORS[2], false),
    ];
    keys.extend(overlays.iter().map(|o| o.key("above deck")));
    new_t = new_t.or(frame.show(
        ui,
        "plot_height",
        "Gear height above the deck (over it only), deck heave",
        "m",
        &keys,
        move |p| {
            for o in overlays {
                for part in &o.view.plots.gear_above_deck_m {
                    p.line(o.line(part));
                }
            }
            for part in &view.plots.gear_above_deck_m {
                p.line(line("above deck", part, NORM_COLOR, 1.6));
            }
            p.line(line(
                "deck heave",
                &view.plots.deck_heave_m,
                AXIS_COLORS[2],
                1.4,
            ));
        },
    ));

    let mut keys = vec![
        key("|F| applied", NORM_COLOR, false),
        key("|F| commanded", AXIS_COLORS[0], true),
        key("limit", LIMIT_COLOR, true),
    ];
    keys.extend(overlays.iter().map(|o| o.key("|F| applied")));
    new_t = new_t.or(frame.show(
        ui,
        "plot_force",
        "Control force |F| and its saturation",
        "N",
        &keys,
        move |p| {
            for (a, b) in &view.plots.saturated_s {
                p.span(Span::new("", *a..=*b).fill(SAT_FILL).border_width(0.0));
            }
            for o in overlays {
                p.line(o.line(&o.view.plots.force_applied_n));
            }
            // solid applied, dashed command: the meaning the report's control_force figure gives them
            p.line(
                line(
                    "|F| commanded",
                    &view.plots.force_cmd_n,
                    AXIS_COLORS[0],
                    1.2,
                )
                .style(dash()),
            );
            p.line(line(
                "|F| applied",
                &view.plots.force_applied_n,
                NORM_COLOR,
                1.6,
            ));
            let lim = view.plots.max_force_n;
            p.line(
                Line::new("limit", PlotPoints::new(vec![[0.0, lim], [end, lim]]))
                    .color(LIMIT_COLOR)
                    .style(LineStyle::dashed_loose()),
            );
        },
    ));
    if has_nav {
        let mut keys = Vec::new();
        for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
            keys.push(key(name, AXIS_COLORS[k], false));
        }
        keys.push(key("±3σ", NORM_COLOR, true));
        new_t = new_t.or(frame.show(
            ui,
            "plot_nav",
            "Navigation: estimate − truth (solid), ±3σ (dashed)",
            "m",
            &keys,
            move |p| {
                for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
                    p.line(line(
                        &format!("est. {name} error"),
                        &view.plots.nav_error_m[k],
                        AXIS_COLORS[k],
                        1.4,
                    ));
                    let band = &view.plots.nav_3sigma_m[k];
                    let neg: Vec<[f64; 2]> = band.iter().map(|p| [p.x, -p.y]).collect();
                    p.line(line(&format!("±3σ {name}"), band, AXIS_COLORS[k], 1.0).style(dash()));
                    p.line(
                        Line::new(format!("±3σ {name}"), PlotPoints::new(neg))
                            .color(AXIS_COLORS[k])
                            .width(1.0)
                            .style(dash()),
                    );
                }
            },
        ));
    }
    ui.label(
        RichText::new(
            "shaded: gust windows (purple), saturation (red); click or drag a plot to set the time",
        )
        .small()
        .weak(),
    );
    if let Some(t) = new_t {
        state.playback.playing = false;
        state.set_time(t);
    }
}

fn dash() -> LineStyle {
    LineStyle::Dashed { length: 6.0 }
}

fn line<'a>(name: &str, pts: &'a [egui_plot::PlotPoint], color: Color32, width: f32) -> Line<'a> {
    Line::new(name, PlotPoints::Borrowed(pts))
        .color(color)
        .width(width)
}

fn shade(p: &mut egui_plot::PlotUi<'_>, view: &RunView) {
    for (_name, a, b) in &view.gust_windows_s {
        // unnamed: no legend entry (the caption under the plots says what the shading is); the border marks each
        // window's edges, so two windows that touch (Gust 1 ending where Gust 2 starts) stay two
        p.span(
            Span::new("", *a..=*b)
                .fill(GUST_FILL)
                .border_width(1.0)
                .border_color(Color32::from_rgb(150, 90, 190)),
        );
    }
}

/// The time axis's steps: the labelled step is the smallest 1-2-5 number that cuts `range_s` into at most 7 parts
/// (so at least 2.8), with unlabelled grid lines at a fifth of it and at five times it.
/// egui_plot's own powers of ten label only 0 and 100 s on sea-state-6's 118 s plots.
pub fn time_steps_s(range_s: f64) -> [f64; 3] {
    if !(range_s.is_finite() && range_s > 0.0) {
        return [0.2, 1.0, 5.0];
    }
    let raw = range_s / 7.0;
    let decade = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|s| *s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * decade);
    [step / 5.0, step, step * 5.0]
}

/// What every plot shares: its height, the time axis, the cursor, the gust windows.
struct PlotFrame<'v> {
    h: f32,
    end: f64,
    t: f64,
    link: egui::Id,
    view: &'v RunView,
}

impl<'v> PlotFrame<'v> {
    /// One plot with its title and legend above it; returns the time clicked or dragged to, if any.
    fn show(
        &self,
        ui: &mut egui::Ui,
        id: &str,
        title: &str,
        unit: &str,
        keys: &[Key],
        body: impl FnOnce(&mut egui_plot::PlotUi<'v>) + 'v,
    ) -> Option<f64> {
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new(title).strong());
            for k in keys {
                let mark = if k.dashed { "- -" } else { "—" };
                ui.label(RichText::new(format!("{mark} {}", k.name)).color(k.color));
            }
        });
        let (view, t) = (self.view, self.t);
        let resp = Plot::new(id)
            .height(self.h)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .allow_double_click_reset(false)
            .include_x(0.0)
            .include_x(self.end)
            .link_axis(self.link, [true, false])
            .x_grid_spacer(egui_plot::uniform_grid_spacer(|input| {
                time_steps_s(input.bounds.1 - input.bounds.0)
            }))
            // the shared time axis, named under each plot; a label every step of `time_steps_s`
            .custom_x_axes(vec![
                egui_plot::AxisHints::new_x()
                    .label("time (s)")
                    .label_spacing(30.0..=45.0),
            ])
            // tick labels down to 14 points apart: the plots are short, and egui_plot's steps are powers of ten
            .custom_y_axes(vec![
                egui_plot::AxisHints::new_y()
                    .label(unit.to_string())
                    .label_spacing(14.0..=22.0)
                    .min_thickness(40.0),
            ])
            .show(ui, move |p| {
                shade(p, view);
                body(p);
                p.vline(VLine::new("", t).color(CURSOR_COLOR).width(1.5));
            });
        let r = &resp.response;
        if r.clicked() || r.dragged() {
            r.interact_pointer_pos()
                .map(|pos| resp.transform.value_from_position(pos).x)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::time_steps_s;

    #[test]
    fn the_time_axis_is_labelled_every_1_2_or_5_units_in_at_most_seven_steps() {
        // sea-state-6's 118 s: every 20 s (6 labels), where egui_plot's decades gave 0 and 100 only; the paper's
        // 53 s: every 10 s; a 2.4 s zoom: every 0.5 s. The labelled step is the middle one.
        for (range, step) in [
            (118.0, 20.0),
            (53.0, 10.0),
            (2.4, 0.5),
            (70.0, 10.0),
            (700.0, 100.0),
        ] {
            let s = time_steps_s(range);
            assert!(
                (s[1] - step).abs() < 1e-9,
                "{range} s: step {} (expected {step})",
                s[1]
            );
            let parts = range / s[1];
            assert!(
                (2.8..=7.0 + 1e-9).contains(&parts),
                "{range} s in {parts} steps"
            );
        }
        assert_eq!(time_steps_s(f64::NAN), [0.2, 1.0, 5.0]);
    }
}
