//! The desktop app's state that needs no window: the shown run (and a second one to compare), the time cursor and
//! playback, the camera mode, the layers, the scenario being edited with its validation messages, and the re-run
//! requests. Everything here is plain data and plain functions, so the tests drive it without a display;
//! [`compute`] is the re-run itself (the worker thread calls it, and so does [`AppState::rerun_blocking`]).
//!
//! One idea a file: `run_view` (a finished run as shown, its plotted series), `rerun` (requests, the worker's
//! [`compute`], answers), `playback` (the time cursor), `draft` (the scenario being edited); here the state itself
//! and its camera.

mod draft;
mod playback;
mod rerun;
mod run_view;

pub use draft::{errors_under, is_under, sections};
pub use playback::{Jump, Playback, SPEED_RANGE};
pub use rerun::{RerunError, RunRequest, RunResponse, compute};
pub use run_view::{MAX_PLOT_POINTS, PlotData, RunView, Series, decimate, gear_height_over_deck_m};

use super::orbit::Orbit;
use crate::render::{Camera, CameraKind, DrawOptions, Layers, SceneSnapshot};
use crate::scenario::{ControllerKind, FieldError, Scenario};

/// Which camera draws the 3D view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraMode {
    /// One of the renderer's cameras (overview, chase, deck).
    Preset(CameraKind),
    /// Orbiting the UAV, moving with it.
    Follow,
    /// Free orbit, pan and zoom (starts from the camera shown before).
    Free,
}

impl CameraMode {
    /// The modes in the order of the keys 1 to 5.
    pub const ALL: [CameraMode; 5] = [
        CameraMode::Preset(CameraKind::Overview),
        CameraMode::Preset(CameraKind::Chase),
        CameraMode::Preset(CameraKind::Deck),
        CameraMode::Follow,
        CameraMode::Free,
    ];

    /// The name shown in the panel.
    pub fn name(self) -> &'static str {
        match self {
            CameraMode::Preset(k) => k.name(),
            CameraMode::Follow => "follow",
            CameraMode::Free => "free",
        }
    }
}

/// Everything the app shows and edits, without a window.
#[derive(Debug)]
pub struct AppState {
    /// The run shown (none until the first run is done).
    pub shown: Option<RunView>,
    /// The comparison run, when one is asked for.
    pub compare: Option<RunView>,
    /// The controller of the comparison run.
    pub compare_kind: Option<ControllerKind>,
    /// The run shown before the last edit of the scenario (drawn under the shown run on the plots, to see what
    /// the edit changed); none before the first edit.
    pub before: Option<RunView>,
    /// Draw [`AppState::before`] on the plots.
    pub show_before: bool,
    /// The scenario being edited.
    pub draft: Scenario,
    /// The draft's validation problems (shown inline; empty when valid).
    pub draft_errors: Vec<FieldError>,
    /// Re-run after each valid edit.
    pub auto_rerun: bool,
    /// The draft changed since the last request.
    pub dirty: bool,
    /// Time cursor and playback.
    pub playback: Playback,
    /// The camera.
    pub camera: CameraMode,
    /// The free camera's state.
    pub orbit: Orbit,
    /// The follow camera's state (target on the UAV).
    pub follow: Orbit,
    /// What the 3D view draws.
    pub layers: Layers,
    /// Title, legend and marker labels in the 3D view.
    pub labels: bool,
    /// The deck inset in the overview.
    pub inset: bool,
    /// The help window is open.
    pub help_open: bool,
    /// Width over height of the 3D view (last drawn).
    pub view_aspect: f32,
    /// The path of the Load/Save TOML field.
    pub toml_path: String,
    /// The newest request sent, if its answer has not come.
    pub pending: Option<u64>,
    /// A message for the status line (load/save results, simulation errors).
    pub status: String,
    next_id: u64,
    /// The id of the run shown.
    shown_id: u64,
}

impl AppState {
    /// The state before any run: `scenario` as the draft, paused, overview camera, every layer.
    pub fn new(scenario: Scenario) -> AppState {
        let draft_errors = scenario.validate().err().unwrap_or_default();
        AppState {
            shown: None,
            compare: None,
            compare_kind: None,
            before: None,
            show_before: true,
            draft: scenario,
            draft_errors,
            auto_rerun: true,
            dirty: false,
            playback: Playback {
                t_s: 0.0,
                playing: false,
                speed: 1.0,
            },
            camera: CameraMode::Preset(CameraKind::Overview),
            orbit: Orbit::default(),
            follow: Orbit::follow_default(),
            layers: Layers::ALL,
            labels: true,
            inset: true,
            help_open: false,
            view_aspect: 1.5,
            toml_path: "scenario.toml".into(),
            pending: None,
            status: String::new(),
            next_id: 1,
            shown_id: 0,
        }
    }

    /// Switches the camera; the free camera starts from the camera shown before.
    pub fn select_camera(&mut self, mode: CameraMode) {
        if mode == CameraMode::Free
            && self.camera != CameraMode::Free
            && let Some(cam) = self.current_camera(self.view_aspect)
        {
            self.orbit = Orbit::from_camera(&cam);
        }
        self.camera = mode;
    }

    /// The snapshot of the shown run at the cursor.
    pub fn snapshot(&self) -> Option<SceneSnapshot> {
        Some(self.shown.as_ref()?.scene.snapshot(self.playback.t_s))
    }

    /// The camera that draws the 3D view now, for a view of aspect `aspect`.
    pub fn current_camera(&self, aspect: f32) -> Option<Camera> {
        let v = self.shown.as_ref()?;
        let snap = v.scene.snapshot(self.playback.t_s);
        Some(match self.camera {
            CameraMode::Preset(k) => Camera::of(k, &v.scene, &snap, aspect),
            CameraMode::Follow => {
                let mut o = self.follow;
                o.target_m = snap.uav_position_m;
                o.exaggeration = glam::Vec3::ONE;
                o.camera()
            }
            CameraMode::Free => self.orbit.camera(),
        })
    }

    /// How the renderer draws the 3D view now (camera, layers, labels), and the snapshot it draws.
    pub fn draw_options(&self, aspect: f32) -> Option<(DrawOptions, SceneSnapshot)> {
        let snap = self.snapshot()?;
        let kind = match self.camera {
            CameraMode::Preset(k) => k,
            _ => CameraKind::Overview,
        };
        let mut opts = DrawOptions::new(kind);
        opts.inset = self.inset && self.camera == CameraMode::Preset(CameraKind::Overview);
        opts.labels = self.labels;
        opts.layers = self.layers;
        if !matches!(self.camera, CameraMode::Preset(_)) {
            opts.camera_override = self.current_camera(aspect);
            opts.camera_name = Some(self.camera.name());
        }
        Some((opts, snap))
    }
}
