//! The egui panels: readouts (the compared run's beside the shown one's), time, camera, layers, the comparison run,
//! the help window, the keyboard shortcuts, and the 3D view's mouse handling. The scenario editor is
//! [`super::editor`].

use super::orbit::Orbit;
use super::state::{AppState, CameraMode, Jump, SPEED_RANGE};
use crate::render::CameraKind;
use crate::scenario::ControllerKind;
use egui::{Color32, Key, RichText};

/// What the panels ask of the window this frame.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct UiActions {
    /// Send a re-run request.
    pub rerun: bool,
    /// Write a screenshot.
    pub screenshot: bool,
}

/// The keyboard shortcuts, as the help window lists them.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "play / pause"),
    ("Left / Right", "step one logged sample back / forward"),
    ("Shift + Left / Right", "one second back / forward"),
    ("Home / End", "start / end of the run"),
    ("G / H", "jump to Gust 1 / Gust 2"),
    ("T", "jump to the touchdown"),
    ("[ / ]", "slower / faster (×0.5 / ×2)"),
    ("1 2 3", "overview, chase, deck cameras"),
    ("4", "follow the UAV (orbit about it)"),
    ("5", "free camera"),
    ("left drag", "orbit (switches a preset camera to free)"),
    ("right or middle drag", "pan"),
    ("wheel", "zoom"),
    ("R", "re-run the edited scenario"),
    (
        "F12",
        "screenshot: a PNG of the window (--screenshot FILE, else shipland-N.png here)",
    ),
    ("F1", "this help"),
];

pub(super) const ERROR_COLOR: Color32 = Color32::from_rgb(255, 110, 100);
/// The compared run's figures, in the colour of its lines on the plots.
const COMPARE_TEXT: Color32 = super::plots::COMPARE_COLOR;

/// Keyboard shortcuts (ignored while a text field has the focus).
pub fn handle_keys(ctx: &egui::Context, state: &mut AppState, actions: &mut UiActions) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    let (pressed, shift) = ctx.input(|i| {
        let keys = [
            Key::Space,
            Key::ArrowLeft,
            Key::ArrowRight,
            Key::Home,
            Key::End,
            Key::G,
            Key::H,
            Key::T,
            Key::OpenBracket,
            Key::CloseBracket,
            Key::Num1,
            Key::Num2,
            Key::Num3,
            Key::Num4,
            Key::Num5,
            Key::R,
            Key::F12,
            Key::F1,
        ];
        let mut out = Vec::new();
        for k in keys {
            if i.key_pressed(k) {
                out.push(k);
            }
        }
        (out, i.modifiers.shift)
    });
    for k in pressed {
        match k {
            Key::Space => state.toggle_play(),
            Key::ArrowLeft | Key::ArrowRight => {
                let sign = if k == Key::ArrowLeft { -1 } else { 1 };
                let frames = if shift {
                    (1.0 / state.frame_s()).round() as i64
                } else {
                    1
                };
                state.step(sign * frames);
            }
            Key::Home => state.jump(Jump::Start),
            Key::End => state.jump(Jump::End),
            Key::G => state.jump(Jump::Gust(0)),
            Key::H => state.jump(Jump::Gust(1)),
            Key::T => state.jump(Jump::Touchdown),
            Key::OpenBracket => state.set_speed(state.playback.speed * 0.5),
            Key::CloseBracket => state.set_speed(state.playback.speed * 2.0),
            Key::Num1 | Key::Num2 | Key::Num3 | Key::Num4 | Key::Num5 => {
                let i = [Key::Num1, Key::Num2, Key::Num3, Key::Num4, Key::Num5]
                    .iter()
                    .position(|x| *x == k)
                    .unwrap_or(0);
                state.select_camera(CameraMode::ALL[i]);
            }
            Key::R => actions.rerun = true,
            Key::F12 => actions.screenshot = true,
            Key::F1 => state.help_open = !state.help_open,
            _ => {}
        }
    }
}

/// The left panel's sections.
pub fn side_panel_ui(ui: &mut egui::Ui, state: &mut AppState, actions: &mut UiActions) {
    egui::ScrollArea::vertical().show(ui, |ui| {
        ui.horizontal(|ui| {
            ui.heading("shipland");
            if ui.button("Help (F1)").clicked() {
                state.help_open = !state.help_open;
            }
        });
        egui::CollapsingHeader::new("Readouts")
            .default_open(true)
            .show(ui, |ui| readouts_ui(ui, state));
        if let Some(v) = state.shown.as_ref().filter(|v| v.run.decision.is_some()) {
            egui::CollapsingHeader::new("Landing decision")
                .default_open(true)
                .show(ui, |ui| {
                    super::deck_panel::deck_ui(ui, v, state.playback.t_s)
                });
        }
        egui::CollapsingHeader::new("Time")
            .default_open(true)
            .show(ui, |ui| time_ui(ui, state));
        egui::CollapsingHeader::new("Camera")
            .default_open(true)
            .show(ui, |ui| camera_ui(ui, state));
        egui::CollapsingHeader::new("Layers")
            .default_open(false)
            .show(ui, |ui| layers_ui(ui, state));
        egui::CollapsingHeader::new("Scenario")
            .default_open(true)
            .show(ui, |ui| super::editor::scenario_ui(ui, state, actions));
        egui::CollapsingHeader::new("Compare")
            .default_open(false)
            .show(ui, |ui| compare_ui(ui, state, actions));
    });
}

fn readouts_ui(ui: &mut egui::Ui, state: &AppState) {
    let Some(v) = &state.shown else {
        ui.label("flying the first landing…");
        return;
    };
    let outcome_color = |name: &str| {
        if name == "landed" {
            Color32::from_rgb(110, 220, 120)
        } else {
            ERROR_COLOR
        }
    };
    ui.label(RichText::new(format!("{} scenario", v.scenario.name)).weak());
    let rows = v.readouts();
    // the compared controller's figures in a column beside the shown run's, row by row
    let compare = state.compare.as_ref().map(|c| c.readouts());
    let n_cols = if compare.is_some() { 3 } else { 2 };
    egui::Grid::new("readouts")
        .num_columns(n_cols)
        .striped(compare.is_some())
        .show(ui, |ui| {
            ui.label("");
            ui.label(RichText::new(&v.run.controller).strong());
            if let Some(c) = &state.compare {
                ui.label(
                    RichText::new(&c.run.controller)
                        .strong()
                        .color(COMPARE_TEXT),
                );
            }
            ui.end_row();
            for (label, value) in &rows {
                ui.label(label);
                let other = compare.as_ref().map(|c| {
                    c.iter()
                        .find(|(l, _)| l == label)
                        .map_or("—", |(_, x)| x.as_str())
                });
                if label == "Outcome" {
                    ui.label(RichText::new(value).strong().color(outcome_color(value)));
                    if let Some(o) = other {
                        ui.label(RichText::new(o).strong().color(outcome_color(o)));
                    }
                } else {
                    ui.label(value);
                    if let Some(o) = other {
                        ui.label(RichText::new(o).color(COMPARE_TEXT));
                    }
                }
                ui.end_row();
            }
            if v.summary.navigation.is_some()
                && let Some((e, s3)) = v.nav_error_at(state.playback.t_s)
            {
                ui.label("  now");
                ui.label(format!("{e:.3} m (3σ {s3:.3} m)"));
                if let Some(Some((e, s3))) = state
                    .compare
                    .as_ref()
                    .map(|c| c.nav_error_at(state.playback.t_s))
                {
                    ui.label(RichText::new(format!("{e:.3} m (3σ {s3:.3} m)")).color(COMPARE_TEXT));
                }
                ui.end_row();
            }
        });
    let s = &v.summary;
    if let Some(r) = &s.reason {
        ui.add(
            egui::Label::new(RichText::new(format!("{}: {r}", v.run.controller)).small()).wrap(),
        );
    }
    if let Some(r) = state
        .compare
        .as_ref()
        .and_then(|c| c.summary.reason.as_ref().map(|r| (c, r)))
    {
        ui.add(
            egui::Label::new(
                RichText::new(format!("{}: {}", r.0.run.controller, r.1))
                    .small()
                    .color(COMPARE_TEXT),
            )
            .wrap(),
        );
    }
}

fn time_ui(ui: &mut egui::Ui, state: &mut AppState) {
    let end = state.end_s();
    ui.horizontal(|ui| {
        let label = if state.playback.playing {
            "Pause"
        } else {
            "Play"
        };
        if ui.button(label).clicked() {
            state.toggle_play();
        }
        if ui
            .button("< step")
            .on_hover_text("one logged sample back (Left)")
            .clicked()
        {
            state.step(-1);
        }
        if ui
            .button("step >")
            .on_hover_text("one logged sample forward (Right)")
            .clicked()
        {
            state.step(1);
        }
        ui.label(format!("t = {:.2} s", state.playback.t_s));
    });
    let mut t = state.playback.t_s;
    let slider = ui.add(
        egui::Slider::new(&mut t, 0.0..=end.max(1e-3))
            .text("s")
            .fixed_decimals(2),
    );
    // The slider rounds the value it shows to its two decimals and reports that as a change in every frame where
    // the cursor is between them: only a change the user made (a drag, a click, keys or typing in its focused
    // value) moves the cursor and pauses. (Taking every `changed()` stopped Play after one frame.)
    if slider_moved_by_user(&slider, t, state.playback.t_s) {
        state.playback.playing = false;
        state.set_time(t);
    }
    let mut speed = state.playback.speed;
    if ui
        .add(
            egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                .logarithmic(true)
                .text("× speed")
                .fixed_decimals(2),
        )
        .changed()
    {
        state.set_speed(speed);
    }
    ui.horizontal(|ui| {
        ui.label("Jump:");
        for (label, j) in [
            ("Gust 1", Jump::Gust(0)),
            ("Gust 2", Jump::Gust(1)),
            ("Touchdown", Jump::Touchdown),
        ] {
            let enabled = state.jump_time(j).is_some();
            if ui.add_enabled(enabled, egui::Button::new(label)).clicked() {
                state.jump(j);
            }
        }
    });
}

fn camera_ui(ui: &mut egui::Ui, state: &mut AppState) {
    ui.horizontal_wrapped(|ui| {
        for (i, m) in CameraMode::ALL.into_iter().enumerate() {
            if ui
                .selectable_label(state.camera == m, format!("{} {}", i + 1, m.name()))
                .clicked()
            {
                state.select_camera(m);
            }
        }
    });
    ui.label(
        RichText::new("drag: orbit · right drag: pan · wheel: zoom")
            .small()
            .weak(),
    );
}

fn layers_ui(ui: &mut egui::Ui, state: &mut AppState) {
    let l = &mut state.layers;
    ui.checkbox(&mut l.nominal, "Nominal path");
    ui.checkbox(&mut l.actual, "Actual path");
    ui.checkbox(&mut l.glide_slope, "Glide slope");
    ui.checkbox(&mut l.gusts, "Gust markers");
    ui.checkbox(&mut l.ship, "Ship");
    ui.checkbox(&mut l.sea_grid, "Sea grid");
    ui.checkbox(&mut l.shadows, "Shadows");
    ui.checkbox(&mut l.waves, "Waves");
    ui.checkbox(&mut state.labels, "Labels (title, legend, markers)");
    ui.checkbox(&mut state.inset, "Deck inset (overview)");
}

fn compare_ui(ui: &mut egui::Ui, state: &mut AppState, actions: &mut UiActions) {
    ui.label("Fly a second controller on the same scenario: its numbers beside the first in the readouts, its lines dashed on the plots.");
    let before = state.compare_kind;
    ui.horizontal_wrapped(|ui| {
        ui.selectable_value(&mut state.compare_kind, None, "none");
        for k in ControllerKind::ALL {
            ui.selectable_value(&mut state.compare_kind, Some(k), k.name());
        }
    });
    if state.compare_kind != before {
        if state.compare_kind.is_none() {
            state.compare = None;
        } else {
            actions.rerun = true;
        }
    }
}

/// The help window.
pub fn help_ui(ctx: &egui::Context, state: &mut AppState) {
    let mut open = state.help_open;
    egui::Window::new("Keyboard and mouse")
        .open(&mut open)
        .resizable(false)
        .collapsible(false)
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    for (k, what) in SHORTCUTS {
                        ui.label(RichText::new(*k).monospace().strong());
                        ui.label(*what);
                        ui.end_row();
                    }
                });
        });
    state.help_open = open;
}

/// The 3D view's mouse: left drag orbits (a preset camera becomes the free camera from where it was), right or
/// middle drag pans, the wheel zooms. `aspect` is the view's width over height.
pub fn scene_input(ui: &egui::Ui, response: &egui::Response, state: &mut AppState, aspect: f32) {
    let h = response.rect.height();
    let primary = response.dragged_by(egui::PointerButton::Primary);
    let secondary = response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle);
    let scroll = if response.hovered() {
        ui.input(|i| i.smooth_scroll_delta.y)
    } else {
        0.0
    };
    if !(primary || secondary || scroll != 0.0) {
        return;
    }
    if let CameraMode::Preset(_) = state.camera
        && let Some(cam) = state.current_camera(aspect)
    {
        state.orbit = Orbit::from_camera(&cam);
        state.camera = CameraMode::Free;
    }
    let d = response.drag_delta();
    let o = match state.camera {
        CameraMode::Follow => &mut state.follow,
        _ => &mut state.orbit,
    };
    if primary {
        o.rotate(d.x, d.y, h);
    }
    if secondary {
        o.pan(d.x, d.y, h);
    }
    if scroll != 0.0 {
        o.zoom(scroll / 50.0);
    }
}

/// `CameraKind` of a mode for the renderer's options.
pub fn preset_of(mode: CameraMode) -> CameraKind {
    match mode {
        CameraMode::Preset(k) => k,
        _ => CameraKind::Overview,
    }
}

/// Whether a time slider's change is the user's: the pointer on it, its keyboard focus, or a value off the
/// cursor by more than the slider's own rounding to two decimals (half of 0.01 s).
fn slider_moved_by_user(r: &egui::Response, slider_t_s: f64, cursor_t_s: f64) -> bool {
    r.changed()
        && (r.is_pointer_button_down_on()
            || r.dragged()
            || r.has_focus()
            || (slider_t_s - cursor_t_s).abs() > 0.005 + 1e-9)
}
