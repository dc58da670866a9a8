//! The desktop app: its re-run logic driven through the window-less state (a gust edit changes the plotted error;
//! an invalid edit gives the command line's message and keeps the shown run), the worker thread (newest request
//! wins, the UI never blocks), and the real window under Xvfb with lavapipe (the screenshot shows the 3D scene and
//! the panels with their plots).

#![cfg(feature = "app")]

use shipland::app::state::{AppState, Jump, RerunError, RunRequest, compute};
use shipland::app::worker::Worker;
use shipland::scenario::{ControllerKind, Scenario};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

fn tmp_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper scenario flown by `kind`, shown in a fresh state.
fn shown_state(kind: ControllerKind) -> AppState {
    let mut state = AppState::new(Scenario::paper());
    state.draft.controller.kind = kind;
    state.rerun_blocking().expect("the paper scenario flies");
    state
}

/// How far gust `i` moves the plotted error away from where it was at the onset: the largest change of any axis's
/// plotted error in the gust's window (smc has a steady offset from the steady wind, which the gust's norm hides).
fn gust_excess_m(v: &shipland::app::state::RunView, i: usize) -> f64 {
    let (_, a, b) = &v.gust_windows_s[i];
    v.plots
        .error_m
        .iter()
        .map(|axis| {
            let at_onset = axis.iter().find(|p| p.x >= *a).map_or(0.0, |p| p.y);
            axis.iter()
                .filter(|p| p.x >= *a && p.x <= *b)
                .map(|p| (p.y - at_onset).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn doubling_gust_1_roughly_doubles_the_plotted_error_it_causes() {
    // smc without the observer: the error a gust adds follows the gust's size
    let mut state = shown_state(ControllerKind::Smc);
    let before = state.shown.as_ref().unwrap();
    let e1 = before.max_plotted_error_in_gust_m(0).unwrap();
    let x1 = gust_excess_m(before, 0);
    assert!(x1 > 0.05, "smc's error moves by {x1} m in Gust 1");
    let first_id = state.shown_id();

    // the edit the panel makes: Gust 1's peak vector, doubled
    let p = state.draft.wind.gusts[0].peak_mps;
    state.draft.wind.gusts[0].peak_mps = p.map(|v| 2.0 * v);
    state.draft_changed();
    assert!(state.dirty && state.draft_errors.is_empty());
    state.rerun_blocking().expect("the doubled gust is valid");
    assert!(
        state.shown_id() > first_id,
        "the new run replaced the shown one"
    );
    let after = state.shown.as_ref().unwrap();
    assert_eq!(after.scenario.wind.gusts[0].peak_mps, p.map(|v| 2.0 * v));
    let e1_new = after.max_plotted_error_in_gust_m(0).unwrap();
    let x1_new = gust_excess_m(after, 0);
    let ratio = x1_new / x1;
    println!(
        "smc in Gust 1: max error {e1:.4} -> {e1_new:.4} m, change from the onset {x1:.4} -> {x1_new:.4} m (x{ratio:.2})"
    );
    assert!(
        e1_new > e1 + 0.05,
        "the plotted error grew: {e1} -> {e1_new}"
    );
    assert!(
        (1.6..=2.6).contains(&ratio),
        "doubling Gust 1 scaled the error it causes by {ratio:.2} ({x1:.4} -> {x1_new:.4} m)"
    );
    // the plotted series is what the summary says (decimation keeps the peaks)
    let summary_e1 = after.summary.tracking.gusts[0]
        .max_error_m
        .expect("the approach flies through Gust 1");
    assert!(
        (e1_new - summary_e1).abs() <= 0.02 * summary_e1 + 1e-3,
        "plotted {e1_new} vs summary {summary_e1}"
    );
    assert!(after.plots.error_norm_m.len() <= shipland::app::state::MAX_PLOT_POINTS);
}

#[test]
fn an_invalid_edit_shows_the_cli_message_and_keeps_the_shown_run() {
    let mut state = shown_state(ControllerKind::SmcDob);
    let id = state.shown_id();
    let shown_before = state.shown.as_ref().unwrap().summary.clone();

    state.draft.wind.gusts[0].rise_s = -1.0;
    state.draft_changed();
    let inline: Vec<String> = state
        .errors_at("wind.gusts[0]")
        .map(|e| e.to_string())
        .collect();
    assert_eq!(
        inline,
        vec!["`wind.gusts[0].rise_s` = -1: must be a finite number > 0 and <= 600".to_string()],
        "the message shown beside Gust 1's fields"
    );
    assert_eq!(state.errors_at("wind.gusts[1]").count(), 0);
    // the field's own path holds it (the panel frames that field and writes the rule beside it); a path that is
    // only a prefix of the key's name does not
    let errors = state.draft_errors.clone();
    let at = |p: &str| shipland::app::state::errors_under(&errors, p).count();
    assert_eq!(at("wind.gusts[0].rise_s"), 1);
    assert_eq!(at("wind.gusts[0].rise"), 0);
    assert_eq!(at("wind.gusts[0].hold_s"), 0);
    match state.rerun_blocking() {
        Err(RerunError::Invalid(errors)) => assert_eq!(errors.len(), 1),
        other => panic!("an invalid edit re-ran: {other:?}"),
    }
    assert_eq!(state.shown_id(), id, "the shown run is kept");
    assert_eq!(state.shown.as_ref().unwrap().summary, shown_before);

    // the same words as `shipland run --scenario` prints for that file
    let dir = tmp_dir("app-invalid");
    let file = dir.join("bad.toml");
    std::fs::write(&file, state.draft.to_toml_string()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(["run", "--scenario"])
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&inline[0]), "CLI said: {stderr}");

    // fixing it re-runs
    state.draft.wind.gusts[0].rise_s = 1.5;
    state.draft_changed();
    assert!(state.draft_errors.is_empty());
    state.rerun_blocking().unwrap();
    assert!(state.shown_id() > id);
}

#[test]
fn an_edit_keeps_the_run_it_replaced_for_the_before_overlay_and_the_compared_readouts_line_up() {
    let mut state = shown_state(ControllerKind::SmcDob);
    assert!(state.before.is_none(), "no edit yet, nothing to overlay");
    let first = state.shown.as_ref().unwrap().summary.clone();

    let p = state.draft.wind.gusts[0].peak_mps;
    state.draft.wind.gusts[0].peak_mps = p.map(|v| 2.0 * v);
    state.draft_changed();
    state.rerun_blocking().unwrap();
    let before = state.before.as_ref().expect("the replaced run is kept");
    assert_eq!(
        before.summary, first,
        "the overlay is the run before the edit"
    );
    assert_eq!(before.scenario.wind.gusts[0].peak_mps, p);

    // another comparison controller re-flies the same scenario: the run before the edit stays what it was
    state.compare_kind = Some(ControllerKind::Smc);
    state.rerun_blocking().unwrap();
    assert_eq!(state.before.as_ref().unwrap().summary, first);

    // the compared run's readouts have the shown run's labels in the same order (the panel sets them side by side),
    // and their figures are the summary's
    let shown = state.shown.as_ref().unwrap();
    let compare = state
        .compare
        .as_ref()
        .expect("smc was flown beside smc-dob");
    let (a, b) = (shown.readouts(), compare.readouts());
    let labels = |r: &[(String, String)]| r.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(labels(&a), labels(&b));
    for (v, rows) in [(shown, &a), (compare, &b)] {
        let td = v.summary.touchdown.as_ref().expect("both land");
        let row = |l: &str| &rows.iter().find(|x| x.0 == l).unwrap().1;
        assert_eq!(row("Outcome"), v.summary.outcome.name());
        assert!(row("Position error").starts_with(&format!("{:.3} m", td.position_error_m)));
        assert!(row("Sink rate").starts_with(&format!("{:.3} m/s", td.sink_rate_mps)));
        assert_eq!(
            row("  in Gust 1"),
            &format!("{:.3} m", v.summary.tracking.gusts[0].max_error_m.unwrap())
        );
    }
    // smc has no observer: Gust 1 moves it more than smc-dob, so the two columns differ where they should
    assert!(
        compare.summary.tracking.gusts[0].max_error_m > shown.summary.tracking.gusts[0].max_error_m,
        "smc in Gust 1 {:?} vs smc-dob {:?}",
        compare.summary.tracking.gusts[0].max_error_m,
        shown.summary.tracking.gusts[0].max_error_m
    );
}

#[test]
fn the_sections_the_panel_fits_take_their_documented_defaults_and_fly() {
    use shipland::app::state::sections;
    let mut state = AppState::new(Scenario::paper());
    // the seaway: sea state 5's Hs and T0 from the table the sea model cites
    let sea = sections::sea().expect("sea state 5 parses");
    assert_eq!(sea.hs_t0(), shipland::sea::sea_state(5));
    // turbulence: MIL-F-8785C's light level, the filters' floor at 10 ft as MIL-HDBK-1797
    let turb = sections::turbulence().expect("turbulence parses");
    assert_eq!(
        turb.intensity,
        Some(shipland::wind::TurbulenceIntensity::Light)
    );
    assert!((turb.min_altitude_m - 10.0 * 0.3048).abs() < 1e-12);
    // the sensors paper-rtk fits, the estimate flown, and a quiescent decision that listens to the broadcast
    state.draft.ship.sea = Some(sea);
    state.draft.wind.turbulence = Some(turb);
    state.draft.sensors.imu = sections::imu();
    state.draft.sensors.gnss = sections::gnss();
    state.draft.sensors.ship = sections::ship_broadcast();
    state.draft.sensors.vision = sections::vision();
    assert!(state.draft.sensors.imu.is_some() && state.draft.sensors.vision.is_some());
    state.draft.navigation.kind = shipland::nav::NavigationKind::Ekf;
    state.draft.landing_decision.kind = shipland::deck::DecisionKind::Quiescent;
    state.draft_changed();
    // the one check that spans sections: a decision that may wait needs the run to last the wait (the panel shows
    // the run's end beside the decision's fields for it)
    let paths: Vec<&str> = state.draft_errors.iter().map(|e| e.path.as_str()).collect();
    assert_eq!(paths, vec!["simulation.end_time_s"]);
    state.draft.simulation.end_time_s = 150.0;
    state.draft_changed();
    assert_eq!(
        state.draft_errors,
        vec![],
        "every section the panel fits is valid together"
    );
    state.rerun_blocking().expect("the edited scenario flies");
    let v = state.shown.as_ref().unwrap();
    assert!(
        v.summary.navigation.is_some(),
        "the EKF flew: the readouts have its error"
    );
    assert!(v.readouts().iter().any(|r| r.0 == "Estimate − truth"));
}

#[test]
fn time_controls_stay_within_the_run() {
    let mut state = shown_state(ControllerKind::SmcDob);
    let td = state
        .shown
        .as_ref()
        .unwrap()
        .run
        .touchdown
        .as_ref()
        .unwrap()
        .time_s;
    // the first run is shown at the touchdown
    assert!((state.playback.t_s - td).abs() < 1e-9);
    state.jump(Jump::Gust(1));
    assert_eq!(state.playback.t_s, 20.0);
    state.step(3);
    assert!(
        (state.playback.t_s - 20.03).abs() < 1e-9,
        "{}",
        state.playback.t_s
    );
    state.step(-10_000);
    assert_eq!(state.playback.t_s, 0.0);
    state.set_speed(100.0);
    assert_eq!(state.playback.speed, 10.0);
    state.set_speed(0.0);
    assert_eq!(state.playback.speed, 0.1);
    state.set_speed(2.0);
    state.toggle_play();
    state.advance(0.5);
    assert!((state.playback.t_s - 1.0).abs() < 1e-9);
    state.advance(1e6);
    assert_eq!(state.playback.t_s, state.end_s());
    assert!(!state.playback.playing, "playback stops at the end");
    state.set_time(f64::NAN);
    assert_eq!(state.playback.t_s, 0.0);
}

#[test]
fn the_worker_flies_the_newest_request_and_submitting_never_blocks() {
    let wakes = Arc::new(AtomicUsize::new(0));
    let w = wakes.clone();
    let worker = Worker::spawn(move || {
        w.fetch_add(1, Ordering::SeqCst);
    });
    let mut scenario = Scenario::paper();
    let mut submit_s = 0.0;
    for id in 1..=4u64 {
        scenario.wind.gusts[0].peak_mps[1] = 3.0 * id as f64;
        let t = Instant::now();
        worker.submit(RunRequest {
            id,
            scenario: scenario.clone(),
            compare: (id == 4).then_some(ControllerKind::Smc),
        });
        submit_s += t.elapsed().as_secs_f64();
        if id == 1 {
            // the worker takes request 1 and flies it (over 0.1 s); 2, 3, 4 arrive meanwhile
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    // submitting never waits on the flight in progress: the four submissions return while request 1 still flies
    // (the worker answers only the newest of 2, 3 and 4 below); how long they took is printed, not asserted
    println!("submitting 4 requests took {submit_s:.4} s");
    let mut answers = Vec::new();
    while answers.last() != Some(&4) {
        let resp = worker.recv_blocking().expect("the worker answers");
        let (main, compare) = resp.result.expect("valid requests fly");
        if resp.id == 4 {
            assert_eq!(main.scenario.wind.gusts[0].peak_mps[1], 12.0);
            assert_eq!(compare.expect("compare asked").kind, ControllerKind::Smc);
        }
        answers.push(resp.id);
    }
    // the one in flight, then the newest: requests 2 and 3, superseded while waiting, are never flown
    assert!(answers == [1, 4] || answers == [4], "flew {answers:?}");
    // each answer wakes the UI, right after it is sent
    let t1 = Instant::now();
    while wakes.load(Ordering::SeqCst) < answers.len() && t1.elapsed() < Duration::from_secs(2) {
        std::thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(wakes.load(Ordering::SeqCst), answers.len());

    // an invalid request answers with the validation messages
    let mut bad = Scenario::paper();
    bad.controller.observer_gain = -1.0;
    let resp = compute(&RunRequest {
        id: 9,
        scenario: bad,
        compare: None,
    });
    match resp.result {
        Err(RerunError::Invalid(e)) => assert!(e[0].path == "controller.observer_gain"),
        other => panic!("{other:?}"),
    }
}

/// Counts of a region of an RGB image.
struct Region {
    n: usize,
    distinct: usize,
    top_share: f64,
    pixels: Vec<[u8; 3]>,
}

fn region(rgb: &[u8], w: u32, x: (u32, u32), y: (u32, u32)) -> Region {
    let mut counts = std::collections::HashMap::new();
    let mut pixels = Vec::new();
    for yy in y.0..y.1 {
        for xx in x.0..x.1 {
            let i = ((yy * w + xx) * 3) as usize;
            let p = [rgb[i], rgb[i + 1], rgb[i + 2]];
            *counts.entry(p).or_insert(0usize) += 1;
            pixels.push(p);
        }
    }
    let n = pixels.len();
    Region {
        n,
        distinct: counts.len(),
        top_share: *counts.values().max().unwrap_or(&0) as f64 / n.max(1) as f64,
        pixels,
    }
}

impl Region {
    fn share(&self, f: impl Fn(i32, i32, i32) -> bool) -> f64 {
        self.pixels
            .iter()
            .filter(|p| f(p[0] as i32, p[1] as i32, p[2] as i32))
            .count() as f64
            / self.n as f64
    }
    fn count(&self, f: impl Fn(i32, i32, i32) -> bool) -> usize {
        self.pixels
            .iter()
            .filter(|p| f(p[0] as i32, p[1] as i32, p[2] as i32))
            .count()
    }
}

fn xvfb_run() -> PathBuf {
    for dir in ["/usr/bin", "/usr/local/bin", "/bin"] {
        let p = Path::new(dir).join("xvfb-run");
        if p.exists() {
            return p;
        }
    }
    panic!(
        "xvfb-run is not installed: the desktop app's test opens a real window on a virtual X server. Install it \
         with `apt-get install xvfb xauth libxcursor1 libxi6 libxkbcommon-x11-0` (and mesa-vulkan-drivers for \
         the adapter), or run scripts/install-deps.sh"
    );
}

/// Runs `shipland view --preset paper --screenshot PNG --exit-after-frames 120 EXTRA` under xvfb-run on a
/// 1600x900 screen; returns its stdout and wall time, and fails the test if it fails or hangs.
fn view_under_xvfb(png: &Path, extra: &[&str]) -> (String, f64) {
    // one at a time: `xvfb-run -a` picks a free display number by looking for lock files, which two runs started
    // at once can both pick
    static XVFB: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = XVFB.lock().unwrap_or_else(|e| e.into_inner());
    let xvfb = xvfb_run();
    let t0 = Instant::now();
    let mut cmd = Command::new(xvfb);
    cmd.args(["-a", "-s", "-screen 0 1600x900x24"])
        .arg(env!("CARGO_BIN_EXE_shipland"))
        .args(["view", "--preset", "paper", "--screenshot"])
        .arg(png)
        .args(["--exit-after-frames", "120"])
        .args(extra)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        cmd.env("XDG_RUNTIME_DIR", "/tmp");
    }
    let mut child = cmd.spawn().expect("xvfb-run starts");
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t0.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("shipland view did not exit within 120 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "shipland view under xvfb-run failed ({}): {stdout}{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    (stdout, wall_s)
}

#[test]
fn the_window_survives_resizing_and_minimising() {
    let dir = tmp_dir("app-resize");
    let png = dir.join("app.png");
    let (out, _) = view_under_xvfb(&png, &["--resize-cycle"]);
    println!("{out}");
    let sizes = out
        .lines()
        .find_map(|l| l.strip_prefix("surface sizes: "))
        .unwrap_or_else(|| panic!("no surface sizes in {out}"));
    for s in ["1600x900", "960x540", "320x240"] {
        assert!(sizes.contains(s), "the surface was never {s}: {sizes}");
    }
    // back at its size, and still drawing the scene
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1600, 900));
    let rgb = img.into_raw();
    let scene = region(&rgb, 1600, (380, 1000), (80, 880));
    assert!(scene.distinct >= 200 && scene.top_share < 0.9);
}

#[test]
fn the_window_under_xvfb_shows_the_scene_and_the_plots() {
    let dir = tmp_dir("app-xvfb");
    let png = dir.join("app.png");
    let (out, wall_s) = view_under_xvfb(&png, &[]);
    // the wall time is a benchmark figure (BENCHMARKS.md), printed here, not asserted: timing is not a test
    println!("shipland view, 120 frames under Xvfb: {wall_s:.1} s\n{out}");

    let img = image::open(&png)
        .unwrap_or_else(|e| panic!("{}: {e}", png.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    assert_eq!((w, h), (1600, 900), "the screenshot is the window's size");
    let rgb = img.into_raw();

    // the side panel (left): dark theme with text
    let panel = region(&rgb, w, (10, 280), (40, 860));
    // the 3D view (middle, between the panels)
    let scene = region(&rgb, w, (380, 1000), (80, 880));
    // the plots (right)
    let plots = region(&rgb, w, (1100, 1590), (30, 880));
    for (name, r) in [("panel", &panel), ("scene", &scene), ("plots", &plots)] {
        println!(
            "{name}: {} distinct colours, most common {:.1} %",
            r.distinct,
            r.top_share * 100.0
        );
        assert!(r.distinct >= 200, "{name}: only {} colours", r.distinct);
        assert!(
            r.top_share < 0.9,
            "{name}: {:.1} % one colour",
            r.top_share * 100.0
        );
    }
    let lum = |r: &Region| {
        r.pixels
            .iter()
            .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
            .sum::<f64>()
            / r.n as f64
    };
    assert!(lum(&panel) < 80.0, "the panel is dark: {}", lum(&panel));
    assert!(
        panel.count(|r, g, b| r.max(g).max(b) > 140) > 2000,
        "the panel has text"
    );

    // the sky at the top of the view, the sea at its bottom left, the green actual path
    let sky = region(&rgb, w, (380, 1000), (80, 250));
    let sea = region(&rgb, w, (360, 720), (680, 880));
    let sky_share = sky.share(|r, _g, b| b > r + 20 && r > 150);
    let sea_share = sea.share(|r, _g, b| b > r + 20 && r < 150 && b > 100);
    println!("sky {sky_share:.2}, sea {sea_share:.2}");
    assert!(
        sky_share > 0.4,
        "sky covers {sky_share:.2} of the top of the view"
    );
    assert!(
        sea_share > 0.4,
        "sea covers {sea_share:.2} of the bottom of the view"
    );
    let green = scene.count(|r, g, b| g > 120 && g > r + 50 && g > b + 30);
    assert!(green > 300, "the actual path: {green} green pixels");

    // the plots' coloured lines and the white error norm
    let coloured =
        plots.count(|r, g, b| r.max(g).max(b) > 150 && r.max(g).max(b) - r.min(g).min(b) > 60);
    let white = plots.count(|r, g, b| r.min(g).min(b) > 200);
    println!("plots: {coloured} coloured, {white} white pixels");
    assert!(coloured > 2000, "plot lines: {coloured} coloured pixels");
    assert!(white > 1000, "plot lines: {white} white pixels");
    assert!(lum(&plots) < 80.0, "plot backgrounds are dark");
}

#[test]
fn view_without_a_display_says_how_to_run_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(["view", "--preset", "paper", "--exit-after-frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot open a window") && stderr.contains("xvfb-run"),
        "{stderr}"
    );
    // a bad scenario file gives `shipland run`'s message, before any window
    let dir = tmp_dir("app-bad-file");
    let file = dir.join("nope.toml");
    let view = Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(["view", "--scenario"])
        .arg(&file)
        .output()
        .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(["run", "--scenario"])
        .arg(&file)
        .args(["--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!view.status.success());
    assert_eq!(
        String::from_utf8_lossy(&view.stderr),
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn save_and_load_the_draft_as_toml() {
    let dir = tmp_dir("app-toml");
    let file = dir.join("edited.toml");
    let mut state = AppState::new(Scenario::paper());
    state.draft.wind.gusts[1].peak_mps = [1.0, -7.5, 2.0];
    state.draft.controller.observer_gain = 12.5;
    state.draft_changed();
    state.save_toml(&file).unwrap();
    let mut other = AppState::new(Scenario::paper());
    other.load_toml(&file).unwrap();
    assert_eq!(other.draft, state.draft);
    assert!(other.dirty, "a loaded scenario is marked for a re-run");
    // a file the CLI rejects is rejected with the CLI's message, and the draft is kept
    std::fs::write(&file, "name = \"x\"\nbogus = 1\n").unwrap();
    let err = other.load_toml(&file).unwrap_err();
    let cli = Scenario::from_file(&file).unwrap_err().to_string();
    assert_eq!(err, cli);
    assert_eq!(other.draft, state.draft);
}

/// Pixels of `rgba` (packed RGBA) for which `f(r, g, b)` holds.
fn count_rgba(rgba: &[u8], f: impl Fn(i32, i32, i32) -> bool) -> usize {
    rgba.chunks_exact(4)
        .filter(|p| f(p[0] as i32, p[1] as i32, p[2] as i32))
        .count()
}

#[test]
fn the_apps_cameras_and_layers_draw_through_the_headless_renderer() {
    use shipland::app::state::CameraMode;
    use shipland::render::{CameraKind, Capture, Gpu};
    let mut state = shown_state(ControllerKind::SmcDob);
    let gpu = Gpu::headless().expect("an adapter (install mesa-vulkan-drivers)");
    let (w, h) = (640u32, 360u32);
    let aspect = w as f32 / h as f32;
    state.view_aspect = aspect;
    let mut cap = Capture::new(&gpu, w, h, false).unwrap();
    let mut frame = |state: &AppState| {
        let (opts, snap) = state.draw_options(aspect).unwrap();
        let mut out = Vec::new();
        cap.frame(
            &gpu,
            &state.shown.as_ref().unwrap().scene,
            &snap,
            &opts,
            &mut out,
        )
        .unwrap();
        out
    };
    let diff = |a: &[u8], b: &[u8]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (*x as i32 - *y as i32).unsigned_abs() as u64)
            .sum::<u64>() as f64
            / a.len() as f64
    };

    // the free camera starts where the overview was: the same picture (without the overview's deck inset, and
    // with the subtitle naming the camera)
    state.inset = false;
    state.labels = false;
    let overview = frame(&state);
    state.select_camera(CameraMode::Free);
    assert_eq!(state.camera, CameraMode::Free);
    let free = frame(&state);
    let d = diff(&overview, &free);
    assert!(
        d < 1.0,
        "free camera's first picture differs by {d:.2} a channel"
    );
    // orbiting moves it
    state.orbit.rotate(200.0, 0.0, h as f32);
    let turned = frame(&state);
    assert!(
        diff(&overview, &turned) > 5.0,
        "an orbit changes the picture"
    );

    // following the UAV: its orange body is in the view, at Gust 1
    state.select_camera(CameraMode::Follow);
    state.jump(Jump::Gust(0));
    let follow = frame(&state);
    let png = shipland::render::capture::encode_png(&follow, w, h, true).unwrap();
    std::fs::write(tmp_dir("app-cameras").join("follow.png"), png).unwrap();
    let orange = count_rgba(&follow, |r, g, b| r > 200 && g > 110 && g < 200 && b < 80);
    assert!(orange > 100, "the followed UAV: {orange} orange pixels");

    // layers: the actual path (green) goes with its toggle
    state.select_camera(CameraMode::Preset(CameraKind::Overview));
    state.jump(Jump::Touchdown);
    let green = |rgba: &[u8]| count_rgba(rgba, |r, g, b| g > 120 && g > r + 50 && g > b + 30);
    let with_path = green(&frame(&state));
    state.layers.actual = false;
    let without = green(&frame(&state));
    assert!(
        with_path > 500 && without < with_path / 20,
        "green pixels {with_path} with the path, {without} without"
    );
}

/// The time a `view` printed on exit (`shown t = X s`), and its mean frame time (s).
fn shown_t_and_frame_s(out: &str) -> (f64, f64) {
    let t = out
        .lines()
        .find_map(|l| {
            l.strip_prefix("shown t = ")?
                .strip_suffix(" s")?
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no `shown t = X s` in {out}"));
    let frame_ms: f64 = out
        .lines()
        .find_map(|l| {
            l.rsplit(", ")
                .next()?
                .strip_suffix(" ms a frame")?
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no frame time in {out}"));
    (t, frame_ms * 1e-3)
}

/// Regression (issue 27): Play stopped itself after one frame (the time slider rounds to two decimals, egui reports
/// the rounding as a change, and a change paused). With `--play` the cursor starts at 0 and advances by each frame's
/// wall time at 1× speed, so after 120 frames it is at least their drawing time (the frames also wait for the
/// display, so the cursor runs ahead of the drawing time, never behind it) or at the end; without it, it stays
/// where the app opens (not at 0: at the touchdown).
#[test]
fn play_keeps_playing() {
    let dir = tmp_dir("app-play");
    let (out, _) = view_under_xvfb(&dir.join("play.png"), &["--play"]);
    let (t, frame_s) = shown_t_and_frame_s(&out);
    // where playback stops: the run's last logged instant (the summary's end, on the 100 Hz log grid)
    let run = Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(["run", "--preset", "paper", "--json", "--out"])
        .arg(dir.join("run"))
        .output()
        .unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let end_s = (summary["sim_time_s"].as_f64().unwrap() * 100.0).floor() / 100.0;
    // 120 frames of at least `frame_s` each (the app advances by at most MAX_PLAYBACK_STEP_S a frame: 0.25 s), less
    // the first few before the run is shown, or the end if sooner. A Play that stops after one frame shows at most
    // 0.25 s, far below this on any renderer (lavapipe: 80-130 ms a frame, so 8-13 s).
    let expected = (100.0 * frame_s.min(0.25)).min(end_s - 0.01);
    assert!(
        t >= expected,
        "shown t = {t} s after 120 frames of {frame_s} s (end {end_s} s): {out}"
    );
    let (out, _) = view_under_xvfb(&dir.join("still.png"), &[]);
    let (still, _) = shown_t_and_frame_s(&out);
    let (again, _) = shown_t_and_frame_s(&view_under_xvfb(&dir.join("still2.png"), &[]).0);
    assert_eq!(still, again, "the cursor moved without --play: {out}");
    let _ = std::fs::remove_dir_all(&dir);
}
