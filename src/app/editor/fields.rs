//! The editor's fields: a value edited with its key path, its problem framed and written beside it.

use super::super::panels::ERROR_COLOR;
use crate::app::state::{errors_under, is_under};
use crate::scenario::{Axes3, FieldError};
use egui::{DragValue, RichText};

/// The scenario editor's fields. Each value is edited with its key path; a problem at that path is shown beside its
/// field (a red frame and the rule it breaks, the command line's whole message on hover). The paths shown are
/// remembered, so the problems no field holds are listed after the fields ([`Fields::rest`]).
pub(super) struct Fields<'e> {
    errors: &'e [FieldError],
    /// The key paths of the fields drawn, and of the problems already listed.
    shown: Vec<String>,
    /// Some value was edited this frame.
    pub(super) changed: bool,
}

impl<'e> Fields<'e> {
    pub(super) fn new(errors: &'e [FieldError]) -> Self {
        Fields {
            errors,
            shown: Vec::new(),
            changed: false,
        }
    }

    /// Frames `rect` (the field at `path`) in red and writes its problems beside it, if it has any.
    pub(super) fn mark(&mut self, ui: &mut egui::Ui, rect: egui::Rect, path: &str) {
        self.shown.push(path.to_string());
        let errs: Vec<&FieldError> = errors_under(self.errors, path).collect();
        if errs.is_empty() {
            return;
        }
        ui.painter().rect_stroke(
            rect.expand(2.0),
            2.0,
            egui::Stroke::new(1.5, ERROR_COLOR),
            egui::StrokeKind::Outside,
        );
        let short: Vec<String> = errs
            .iter()
            .map(|e| format!("must be {}", e.allowed))
            .collect();
        let full: Vec<String> = errs.iter().map(|e| e.to_string()).collect();
        ui.add(egui::Label::new(RichText::new(short.join("; ")).color(ERROR_COLOR)).wrap())
            .on_hover_text(full.join("\n"));
    }

    /// A number.
    pub(super) fn num<T: egui::emath::Numeric>(
        &mut self,
        ui: &mut egui::Ui,
        path: &str,
        v: &mut T,
        speed: f64,
    ) {
        ui.horizontal(|ui| {
            let r = ui.add(drag(v, speed));
            self.changed |= r.changed();
            self.mark(ui, r.rect, path);
        });
    }

    /// Three numbers (x y z).
    pub(super) fn vec3(&mut self, ui: &mut egui::Ui, path: &str, v: &mut [f64; 3], speed: f64) {
        ui.horizontal(|ui| {
            let mut rect = egui::Rect::NOTHING;
            for x in v.iter_mut() {
                let r = ui.add(drag(x, speed));
                self.changed |= r.changed();
                rect = rect.union(r.rect);
            }
            self.mark(ui, rect, path);
        });
    }

    /// A gain per axis.
    pub(super) fn axes3(&mut self, ui: &mut egui::Ui, path: &str, a: &mut Axes3, speed: f64) {
        let mut v = a.to_array();
        let before = self.changed;
        self.changed = false;
        self.vec3(ui, path, &mut v, speed);
        if self.changed {
            *a = Axes3::PerAxis(v);
        }
        self.changed |= before;
    }

    /// A value that may be left out: a box to give it (starting from `default`), then the number.
    pub(super) fn opt_num<T: egui::emath::Numeric>(
        &mut self,
        ui: &mut egui::Ui,
        path: &str,
        v: &mut Option<T>,
        default: T,
        speed: f64,
        absent: &str,
    ) {
        ui.horizontal(|ui| {
            let mut on = v.is_some();
            if ui.checkbox(&mut on, "").on_hover_text(absent).changed() {
                *v = on.then_some(v.unwrap_or(default));
                self.changed = true;
            }
            match v.as_mut() {
                Some(x) => {
                    let r = ui.add(drag(x, speed));
                    self.changed |= r.changed();
                    self.mark(ui, r.rect, path);
                }
                None => {
                    let r = ui.label(RichText::new(absent).weak());
                    self.mark(ui, r.rect, path);
                }
            }
        });
    }

    /// One of a few choices, for the key at `path`.
    pub(super) fn choice<T: PartialEq + Copy>(
        &mut self,
        ui: &mut egui::Ui,
        path: &str,
        v: &mut T,
        options: &[(T, &str)],
    ) {
        let name = options.iter().find(|(o, _)| o == v).map_or("?", |(_, n)| n);
        ui.horizontal(|ui| {
            let r = egui::ComboBox::from_id_salt(path)
                .selected_text(name)
                .show_ui(ui, |ui| {
                    for (o, n) in options {
                        self.changed |= ui.selectable_value(v, *o, *n).changed();
                    }
                });
            self.mark(ui, r.response.rect, path);
        });
    }

    /// Lists the problems under `prefix` (everything for "") that no field drawn so far holds.
    pub(super) fn rest(&mut self, ui: &mut egui::Ui, prefix: &str) {
        let left: Vec<&FieldError> = self
            .errors
            .iter()
            .filter(|e| prefix.is_empty() || is_under(&e.path, prefix))
            .filter(|e| !self.shown.iter().any(|p| is_under(&e.path, p)))
            .collect();
        for e in left {
            ui.add(egui::Label::new(RichText::new(e.to_string()).color(ERROR_COLOR)).wrap());
            self.shown.push(e.path.clone());
        }
    }
}

/// A number field: whole numbers without decimals, others with as many as they need up to 6 (the noise densities
/// are 1e-4 and smaller).
pub(super) fn drag<T: egui::emath::Numeric>(v: &mut T, speed: f64) -> DragValue<'_> {
    let d = DragValue::new(v).speed(speed);
    if T::INTEGRAL {
        d.fixed_decimals(0)
    } else {
        d.max_decimals(6)
    }
}

/// A labelled row of a two-column grid.
pub(super) fn row(ui: &mut egui::Ui, label: &str, f: impl FnOnce(&mut egui::Ui)) {
    ui.label(label);
    f(ui);
    ui.end_row();
}

/// A section that may be absent: a box to fit it (`make` gives it its documented defaults), then its fields.
pub(super) fn optional_section<T>(
    ui: &mut egui::Ui,
    f: &mut Fields,
    label: &str,
    v: &mut Option<T>,
    make: impl FnOnce() -> Option<T>,
) {
    let mut on = v.is_some();
    if ui.checkbox(&mut on, label).changed() {
        *v = if on { make() } else { None };
        f.changed = true;
    }
}
