//! Results you can trace and share (issue 15): provenance (`scenario.toml`, `manifest.json`, the summary's versions),
//! `--set` overrides, the scripting options (`--json`, `--quiet`, `--require-landed`, `--help`), `batch` refusing a
//! non-empty folder, `sweep`, `run --mcap` and `report --format svg`, all through the binary as a user runs it.

mod common;

use common::{bin, read, scratch};
use std::path::Path;
use std::process::{Command, Output};

fn sh(args: &[&str], out: &Path) -> Output {
    Command::new(bin())
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(p)).unwrap()
}

/// A run's folder holds the realised scenario and a manifest; flying the saved scenario.toml again (without the
/// `--set` or `--controller` that made it) gives a byte-identical summary.json, which names the version and schema.
#[test]
fn a_saved_scenario_flies_the_same_landing_again() {
    let d = scratch("share", "provenance");
    let o = sh(
        &[
            "run",
            "--preset",
            "paper",
            "--controller",
            "smc",
            "--set",
            "wind.gusts[0].peak_mps=[0.0, 12.0, -4.0]",
        ],
        &d.join("a"),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let saved = d.join("a").join("scenario.toml");
    let toml: toml::Table = std::fs::read_to_string(&saved).unwrap().parse().unwrap();
    // the override and the controller flown are in the saved scenario
    assert_eq!(
        toml["wind"]["gusts"][0]["peak_mps"].as_array().unwrap()[1].as_float(),
        Some(12.0)
    );
    assert_eq!(toml["controller"]["kind"].as_str(), Some("smc"));
    let o = Command::new(bin())
        .args(["run", "--scenario"])
        .arg(&saved)
        .arg("--out")
        .arg(d.join("b"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        read(&d.join("a/summary.json")),
        read(&d.join("b/summary.json"))
    );
    assert_eq!(
        read(&d.join("a/trajectory.csv")),
        read(&d.join("b/trajectory.csv"))
    );
    let s = json(&d.join("a/summary.json"));
    assert_eq!(s["shipland_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(s["schema_version"], shipland::provenance::SCHEMA_VERSION);
    let m = json(&d.join("a/manifest.json"));
    assert_eq!(m["shipland_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(m["command"], "run");
    assert_eq!(m["controller"], "smc");
    assert_eq!(m["seed"], 1);
    let line: Vec<&str> = m["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        line.contains(&"wind.gusts[0].peak_mps=[0.0, 12.0, -4.0]"),
        "{line:?}"
    );
    // built from a git checkout here, so the revision is a 40-digit commit
    let rev = m["source_revision"].as_str().unwrap_or_default();
    assert!(
        rev.len() == 40 && rev.bytes().all(|b| b.is_ascii_hexdigit()),
        "{rev}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// `rerun` writes the realised scenario of the run it replays (its dispersion drawn, the run's seed): flown again it
/// gives the replayed summary byte for byte, and it has no [dispersion] left to draw from.
#[test]
fn rerun_writes_the_drawn_scenario() {
    let d = scratch("share", "rerun");
    let o = sh(
        &[
            "batch",
            "--preset",
            "paper",
            "--seed",
            "4",
            "--runs",
            "2",
            "--threads",
            "1",
        ],
        &d.join("c"),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["scenario.toml", "manifest.json"] {
        assert!(d.join("c").join(f).is_file(), "the campaign lacks {f}");
    }
    let o = Command::new(bin())
        .arg("rerun")
        .arg(d.join("c"))
        .args(["--run", "1", "--out"])
        .arg(d.join("r"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("r/scenario.toml")).unwrap();
    assert!(!text.contains("[dispersion]"), "{text}");
    let seed = shipland::batch::run_seed(4, 1);
    assert!(text.contains(&format!("seed = {seed}")), "{text}");
    let o = Command::new(bin())
        .args(["run", "--scenario"])
        .arg(d.join("r/scenario.toml"))
        .arg("--out")
        .arg(d.join("again"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        read(&d.join("r/summary.json")),
        read(&d.join("again/summary.json"))
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// `--set` changes the flight; a misspelt key, an index past the end and a value out of range are refused with exit
/// 2, the path named, and no folder made.
#[test]
fn overrides_change_the_flight_and_bad_ones_are_refused() {
    let d = scratch("share", "set");
    let o = sh(
        &["run", "--preset", "paper", "--set", "uav.mass_kg=44.0"],
        &d.join("heavy"),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = sh(&["run", "--preset", "paper"], &d.join("nominal"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(
        read(&d.join("heavy/trajectory.csv")),
        read(&d.join("nominal/trajectory.csv"))
    );
    for (set, must) in [
        ("wind.gusts[1].peek_mps=1.0", "peek_mps"),
        ("wind.gusts[7].peak_mps=1.0", "wind.gusts[7]"),
        ("uav.mass_kg=-3.0", "uav.mass_kg"),
        ("uav.mass_kg", "KEY.PATH=VALUE"),
        ("uav.mass_kg=[1.0,", "not a TOML value"),
    ] {
        let out = d.join("bad");
        let o = sh(&["run", "--preset", "paper", "--set", set], &out);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(must), "{set}: {}", stderr(&o));
        assert!(!out.exists(), "{set}: the folder was made");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `--json` prints exactly summary.json; `--quiet` prints nothing; `--require-landed` exits 0 on the paper landing
/// and 3 on a UAV too weak for a 30 m/s headwind (its files written all the same).
#[test]
fn scripting_options() {
    let d = scratch("share", "script");
    let o = sh(&["run", "--preset", "paper", "--json"], &d.join("a"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(o.stdout, read(&d.join("a/summary.json")));
    let o = sh(
        &["run", "--preset", "paper", "--quiet", "--require-landed"],
        &d.join("b"),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", stderr(&o));
    let o = sh(
        &[
            "run",
            "--preset",
            "paper",
            "--require-landed",
            "--set",
            "uav.max_control_force_n=440.0",
            "--set",
            "wind.steady_mps=[-30.0, 0.0, -10.0]",
        ],
        &d.join("c"),
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("--require-landed"), "{}", stderr(&o));
    assert_ne!(json(&d.join("c/summary.json"))["outcome"], "landed");
    let o = Command::new(bin()).arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    for name in shipland::scenario::PRESET_NAMES
        .iter()
        .copied()
        .chain(["smc-dob", "smc", "pid"])
    {
        assert!(help.contains(name), "--help lacks {name}: {help}");
    }
    let o = Command::new(bin())
        .args(["run", "--help"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("sea-state-5-point-force"));
    let _ = std::fs::remove_dir_all(&d);
}

/// A campaign into a folder that holds files is refused (they stay as they were) unless `--force` or `--resume`.
#[test]
fn batch_into_a_non_empty_folder_needs_resume_or_force() {
    let d = scratch("share", "nonempty");
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    let args = [
        "batch",
        "--preset",
        "paper",
        "--runs",
        "2",
        "--threads",
        "1",
    ];
    let o = sh(&args, &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("not empty")
            && e.contains("notes.txt")
            && e.contains("--resume")
            && e.contains("--force"),
        "{e}"
    );
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["notes.txt"]);
    let o = sh(&[&args[..], &["--force"]].concat(), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("aggregate.json").is_file() && d.join("notes.txt").is_file());
    // and a finished campaign resumes to the same result
    let before = read(&d.join("runs.csv"));
    let o = sh(&[&args[..], &["--resume"]].concat(), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&d.join("runs.csv")), before);
    let _ = std::fs::remove_dir_all(&d);
}

/// A 2 x 2 sweep: one row per point in grid order with the values swept, the same seeds at every point, a success
/// rate inside its Wilson interval, a heatmap, and the same bytes at 1 and 2 threads.
#[test]
fn a_sweep_is_the_same_at_any_thread_count() {
    let d = scratch("share", "sweep");
    for t in ["1", "2"] {
        let o = sh(
            &[
                "sweep",
                "--preset",
                "paper",
                "--controller",
                "smc",
                "--grid",
                "controller.kd=2.0,4.0",
                "--grid",
                "controller.kp=0.8,1.2",
                "--runs",
                "3",
                "--seed",
                "2",
                "--threads",
                t,
            ],
            &d.join(t),
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let csv = String::from_utf8(read(&d.join("1/sweep.csv"))).unwrap();
    assert_eq!(csv.as_bytes(), read(&d.join("2/sweep.csv")));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(
        lines[0]
            .starts_with("point,controller.kd,controller.kp,controller,runs,landed,success_rate,")
    );
    let want = [
        ("2.0", "0.8"),
        ("2.0", "1.2"),
        ("4.0", "0.8"),
        ("4.0", "1.2"),
    ];
    for (i, (line, (kd, kp))) in lines[1..].iter().zip(want).enumerate() {
        let c: Vec<&str> = line.split(',').collect();
        assert_eq!(
            (c[0], c[1], c[2], c[3], c[4]),
            (&*i.to_string(), kd, kp, "smc", "3"),
            "{line}"
        );
        let (rate, lo, hi): (f64, f64, f64) = (
            c[6].parse().unwrap(),
            c[7].parse().unwrap(),
            c[8].parse().unwrap(),
        );
        assert!(lo <= rate && rate <= hi, "{line}");
        assert_eq!(rate, c[5].parse::<f64>().unwrap() / 3.0, "{line}");
    }
    let png = read(&d.join("1/heatmap.png"));
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // the same seeds at every point: the seed column of each point's runs.csv is the same
    let seeds = |p: &str| -> Vec<String> {
        String::from_utf8(read(&d.join("1").join(p).join("runs.csv")))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().to_string())
            .collect()
    };
    assert_eq!(seeds("point-000"), seeds("point-003"));
    let point: toml::Table = std::fs::read_to_string(d.join("1/point-003/scenario.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(point["controller"]["kd"].as_float(), Some(4.0));
    assert_eq!(point["controller"]["kp"].as_float(), Some(1.2));
    let _ = std::fs::remove_dir_all(&d);
}

/// `run --mcap` writes an MCAP log that the mcap crate reads back: the Foxglove schemas, two transforms per logged
/// sample (world→uav, world→ship), the first UAV transform at the first row's position, and the scene once.
#[test]
fn the_mcap_log_reads_back() {
    let d = scratch("share", "mcap");
    let o = sh(&["run", "--preset", "paper", "--mcap"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = read(&d.join("landing.mcap"));
    let rows = String::from_utf8(read(&d.join("trajectory.csv"))).unwrap();
    let first: Vec<f64> = rows
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .take(4)
        .map(|v| v.parse().unwrap())
        .collect();
    let samples = rows.lines().count() - 1;
    let mut per_topic = std::collections::BTreeMap::<String, usize>::new();
    let mut schemas = std::collections::BTreeSet::new();
    let mut first_uav: Option<serde_json::Value> = None;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *per_topic.entry(m.channel.topic.clone()).or_default() += 1;
        if let Some(s) = &m.channel.schema {
            schemas.insert(s.name.clone());
        }
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if m.channel.topic == "/tf" && v["child_frame_id"] == "uav" && first_uav.is_none() {
            first_uav = Some(v);
        }
    }
    assert!(
        schemas.contains("foxglove.FrameTransform") && schemas.contains("foxglove.SceneUpdate"),
        "{schemas:?}"
    );
    assert_eq!(per_topic["/tf"], 2 * samples);
    for t in ["/errors", "/forces", "/wind", "/observer"] {
        assert_eq!(per_topic[t], samples, "{t}");
    }
    for t in ["/scene/ship", "/scene/uav", "/scene/glide_slope"] {
        assert_eq!(per_topic[t], 1, "{t}");
    }
    let uav = first_uav.unwrap();
    // trajectory.csv rounds to 6 decimals
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let got = uav["translation"][axis].as_f64().unwrap();
        assert!(
            (got - first[k + 1]).abs() <= 5e-7,
            "{axis}: {got} vs {}",
            first[k + 1]
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `report --format svg` writes the seven figures as SVG with their text as `<text>` elements, and report.html
/// inlines them as SVG.
#[test]
fn report_figures_as_svg_keep_text_as_text() {
    let d = scratch("share", "svg");
    let o = sh(
        &[
            "report",
            "--preset",
            "paper",
            "--controllers",
            "smc",
            "--format",
            "svg",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for f in shipland::report::FIGURE_FILES {
        let svg = d.join(f.replace(".png", ".svg"));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{f}"
        );
        assert!(
            text.matches("<text").count() >= 10,
            "{f}: too few text elements"
        );
        assert!(!d.join(f).exists(), "{f} written as PNG too");
    }
    // a label the figures always carry, as text
    let te = std::fs::read_to_string(d.join("tracking_error.svg")).unwrap();
    let texts: Vec<&str> = te
        .split("</text>")
        .filter_map(|chunk| chunk.rsplit_once("<text").map(|(_, t)| t))
        .filter_map(|t| t.split_once('>').map(|(_, body)| body.trim()))
        .collect();
    assert!(
        texts.contains(&"Gust 1") && texts.contains(&"Gust 2"),
        "tracking_error.svg has no gust labels as text: {texts:?}"
    );
    let html = std::fs::read_to_string(d.join("report.html")).unwrap();
    assert!(html.contains("data:image/svg+xml;base64,"));
    let md = std::fs::read_to_string(d.join("report.md")).unwrap();
    assert!(md.contains("](tracking_error.svg)"));
    // and it says what they are (it said "the PNGs" whatever the format)
    assert!(
        md.contains("the figures are the SVGs next to this file"),
        "{md}"
    );
    assert!(!md.contains("PNG"), "{md}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The video's progress line: frames, share and an ETA from the mean time per frame so far.
#[cfg(feature = "render")]
#[test]
fn video_progress_says_frames_and_eta() {
    assert_eq!(
        shipland::render::video_progress_line(120, 600, 4.0),
        "video: frame 120/600 (20 %), 4.0 s, ETA 16 s"
    );
    assert_eq!(
        shipland::render::video_progress_line(600, 600, 20.0),
        "video: frame 600/600 (100 %), 20.0 s, ETA 0 s"
    );
}

/// With `XDG_RUNTIME_DIR` unset, `render` gives Mesa a private runtime folder, so its error line does not appear.
#[cfg(feature = "render")]
#[test]
fn render_without_xdg_runtime_dir_prints_no_mesa_error() {
    let d = scratch("share", "xdg");
    let o = Command::new(bin())
        .env_remove("XDG_RUNTIME_DIR")
        .args([
            "render", "--preset", "paper", "--width", "160", "--height", "90", "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("XDG_RUNTIME_DIR"), "{}", stderr(&o));
    assert!(d.join("scene.png").is_file() && d.join("manifest.json").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

/// Regression: `report --controllers pid` titled the sliding-surface figure "m = 0 kg, λ_min(K_d) = 0.0": with no
/// sliding-mode run there is no bound, and the title claims none; with one, it gives the run's mass and gain.
#[test]
fn the_sliding_surface_title_claims_no_bound_for_pid_alone() {
    use shipland::report::figures::sliding_surface_title;
    let t = sliding_surface_title(&[]);
    assert!(
        !t.contains("m = 0") && !t.contains("0.0 1/s") && t.contains("no ultimate bound"),
        "{t}"
    );
    let s = shipland::scenario::Scenario::paper();
    let runs = shipland::report::fly_all(&s, &[shipland::scenario::ControllerKind::Smc]).unwrap();
    let u = shipland::report::uub_check(&s, &runs[0]).unwrap();
    let t = sliding_surface_title(std::slice::from_ref(&u));
    assert!(
        t.contains(&format!("m = {:.0} kg", u.mass_kg)) && u.mass_kg == s.uav.mass_kg,
        "{t}"
    );
}

/// `trajectory.csv`'s last row was 2 ms after the one before (the run stopped `post_touchdown_s` after a contact
/// between log instants): the run now ends on a log instant, so every row is one log period after its predecessor,
/// the last row is the state at the end of the run (`summary.json`'s `sim_time_s`), and the earlier rows are
/// unchanged (the extra steps only come after them).
#[test]
fn every_trajectory_row_is_at_the_log_rate_and_the_last_is_the_runs_end() {
    let out = scratch("share", "log-rate");
    let o = sh(&["run", "--preset", "paper"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = String::from_utf8(read(&out.join("trajectory.csv"))).unwrap();
    let t: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    // the paper preset logs at 100 Hz; t_s is written with 6 decimals, so a period is 0.01 s to 1e-6
    for (i, w) in t.windows(2).enumerate() {
        assert!(
            (w[1] - w[0] - 0.01).abs() < 2e-6,
            "row {}: t {} after {}",
            i + 2,
            w[1],
            w[0]
        );
    }
    let s = json(&out.join("summary.json"));
    let end = s["sim_time_s"].as_f64().unwrap();
    assert!(
        (t.last().unwrap() - end).abs() < 1e-6,
        "last row {} vs end {end}",
        t.last().unwrap()
    );
    // 3 s after contact, at most one log period more
    let contact = s["touchdown"]["time_s"].as_f64().unwrap();
    assert!(
        end - contact >= 3.0 - 1e-9 && end - contact < 3.01 + 1e-9,
        "{contact} → {end}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// Two processes cannot write one sweep folder at once: while another holds its lock (here this test, through the
/// same `FolderLock` a campaign takes), `sweep` into it is refused with exit 2 naming the holder; once the lock is
/// released the same command runs, and leaves no lock file behind.
#[test]
fn a_sweep_folder_is_locked_while_it_is_written() {
    let d = scratch("share", "sweep-lock");
    let args = [
        "sweep",
        "--preset",
        "paper",
        "--controller",
        "smc",
        "--grid",
        "controller.kd=2.0,4.0",
        "--runs",
        "1",
        "--seed",
        "2",
        "--threads",
        "1",
        "--force",
    ];
    let lock = shipland::batch::campaign::FolderLock::acquire(&d).unwrap();
    let o = sh(&args, &d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains("is writing to") && msg.contains(&format!("process {}", std::process::id())),
        "{msg}"
    );
    assert!(
        !d.join("sweep.csv").exists(),
        "the refused sweep wrote its table"
    );
    drop(lock);
    let o = sh(&args, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("sweep.csv").exists());
    assert!(
        !d.join(shipland::batch::campaign::LOCK).exists(),
        "the lock file stayed"
    );
    let _ = std::fs::remove_dir_all(&d);
}
