//! The desktop app (feature `app`): `shipland view` opens a window in which an engineer explores a landing: plays
//! it back and forth in time, looks from any side, edits a gust or a gain and sees the new landing a moment later,
//! with the plots beside it.
//!
//! Two threads. The UI thread runs winit's event loop, egui, and the same [`crate::render::Renderer`] as the
//! headless pictures (drawing into a texture that egui shows); the simulation thread ([`worker`]) flies re-run
//! requests and sends the finished runs back, the newest request winning. The UI never waits on it.
//!
//! - [`state`]: everything the app shows and edits, with no window (the tests drive it); [`state::compute`] is
//!   the re-run;
//! - [`worker`]: the simulation thread;
//! - [`orbit`]: the free and follow cameras;
//! - [`panels`], [`plots`]: the egui panels, plots, help and keyboard shortcuts; `editor`: the scenario editor
//!   (each value with its key path, an invalid one's rule beside its field);
//! - [`deck_panel`]: the landing decision's live status (holding, descending, waved off; the predicted window);
//! - [`window`]: the window, surface, frame loop and screenshots.

pub mod deck_panel;
mod editor;
pub mod orbit;
pub mod panels;
pub mod plots;
pub mod state;
pub mod window;
pub mod worker;

use crate::render::RenderError;
use crate::scenario::{ControllerKind, Scenario};
use std::path::PathBuf;

/// Why the app could not run.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// No display to open a window on.
    #[error(
        "cannot open a window: {0}. Is DISPLAY set? Without a display, run it under a virtual X server: \
         `xvfb-run -a -s \"-screen 0 1600x900x24\" shipland view ...` (Debian/Ubuntu packages `xvfb xauth \
         libxcursor1 libxi6 libxkbcommon-x11-0`); on Wayland it needs XWayland"
    )]
    NoDisplay(String),
    /// The window's surface could not be made or configured.
    #[error("the window's graphics surface: {0}")]
    Surface(String),
    /// No adapter or device (the renderer's messages, which name the packages to install).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The screenshot could not be written.
    #[error("screenshot: {0}")]
    Screenshot(String),
    /// A bad option.
    #[error("{0}")]
    Option(String),
    /// The first run failed, so there is nothing to show (with `--exit-after-frames`, which would wait forever).
    #[error("the landing could not be flown: {0}")]
    FirstRun(String),
}

/// What `shipland view` is asked for.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// The scenario (already loaded and validated, as `shipland run` loads it).
    pub scenario: Scenario,
    /// A second controller whose run is overlaid on the plots.
    pub compare: Option<ControllerKind>,
    /// Where F12 (and `exit_after_frames`) write the screenshot.
    pub screenshot: Option<PathBuf>,
    /// Take the screenshot (if asked) and exit after this many frames drawn with the first run shown.
    pub exit_after_frames: Option<u64>,
    /// Play the first run from its start as soon as it is shown (`--play`).
    pub play: bool,
    /// Window size in logical pixels.
    pub size: (u32, u32),
    /// Resize the window through several sizes, minimise and restore it while drawing (a test of the surface's
    /// reconfiguration; with `exit_after_frames`).
    pub resize_cycle: bool,
}

/// What a session did (printed by `shipland view` on exit).
#[derive(Debug, Clone, PartialEq)]
pub struct ViewReport {
    /// The adapter used.
    pub adapter: String,
    /// Frames drawn with a run shown.
    pub frames: usize,
    /// Their mean wall time.
    pub mean_frame_s: f64,
    /// The files written (screenshots).
    pub files: Vec<PathBuf>,
    /// The distinct sizes the window's surface was configured at.
    pub surface_sizes: Vec<(u32, u32)>,
    /// The time on screen when the app ended (the playback cursor, s).
    pub shown_t_s: f64,
}

/// Runs the app until its window closes (or `exit_after_frames` frames are drawn).
pub fn run_viewer(opts: ViewOptions) -> Result<ViewReport, AppError> {
    if opts.size.0 < 320 || opts.size.1 < 240 || opts.size.0 > 8192 || opts.size.1 > 8192 {
        return Err(AppError::Option(format!(
            "window size {}x{}: --width must be in [320, 8192] and --height in [240, 8192]",
            opts.size.0, opts.size.1
        )));
    }
    if let Some(p) = &opts.screenshot {
        let dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."));
        if !dir.is_dir() {
            return Err(AppError::Option(format!(
                "--screenshot {}: the folder {} does not exist",
                p.display(),
                dir.display()
            )));
        }
    }
    if opts.exit_after_frames == Some(0) {
        return Err(AppError::Option(
            "--exit-after-frames 0: must be at least 1".into(),
        ));
    }
    let display_set = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|x| !x.is_empty()));
    if !display_set {
        return Err(AppError::NoDisplay(
            "neither DISPLAY nor WAYLAND_DISPLAY is set".into(),
        ));
    }
    let event_loop = winit::event_loop::EventLoop::<window::Wake>::with_user_event()
        .build()
        .map_err(|e| AppError::NoDisplay(e.to_string()))?;
    let mut viewer = window::Viewer::new(opts, event_loop.create_proxy());
    event_loop
        .run_app(&mut viewer)
        .map_err(|e| AppError::NoDisplay(e.to_string()))?;
    if let Some(e) = viewer.error.take() {
        return Err(e);
    }
    let n = viewer.frame_times_s.len();
    Ok(ViewReport {
        adapter: viewer.adapter_name().unwrap_or("none").to_string(),
        frames: n,
        mean_frame_s: if n == 0 {
            0.0
        } else {
            viewer.frame_times_s.iter().sum::<f64>() / n as f64
        },
        files: viewer.written.clone(),
        surface_sizes: viewer.surface_sizes(),
        shown_t_s: viewer.shown_t_s(),
    })
}
