//! `shipland report` on the paper preset: every figure is a real, non-blank PNG of the stated size with the colours
//! it promises, the report's table holds the summaries' numbers, the UUB check holds for smc-dob and the report says
//! so with its numbers, the HTML inlines the very PNGs, the output is byte-identical run to run, and
//! `--controllers` is validated.

use shipland::metrics;
use shipland::report::{self, FIGURE_FILES, FIGURE_SIZE_PX};
use shipland::scenario::{ControllerKind, Scenario};
use shipland::sim;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("shipland-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Decodes a PNG into (width, height, RGB bytes).
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec
        .read_info()
        .unwrap_or_else(|e| panic!("{} is not a valid PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size().expect("a decodable image size")];
    let info = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{} is not a valid PNG: {e}", path.display()));
    assert_eq!(
        info.color_type,
        png::ColorType::Rgb,
        "{}: 8-bit RGB expected",
        path.display()
    );
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Fraction of pixels matching a colour test.
fn fraction(rgb: &[u8], test: impl Fn(i32, i32, i32) -> bool) -> f64 {
    let n = rgb.len() / 3;
    let hits = rgb
        .chunks_exact(3)
        .filter(|p| test(p[0] as i32, p[1] as i32, p[2] as i32))
        .count();
    hits as f64 / n as f64
}

fn green(r: i32, g: i32, b: i32) -> bool {
    g > 120 && g > r + 50 && g > b + 30
}
fn red(r: i32, g: i32, b: i32) -> bool {
    r > 150 && r > g + 80 && r > b + 80
}
fn grey(r: i32, g: i32, b: i32) -> bool {
    (r - g).abs() < 12 && (g - b).abs() < 12 && r > 90 && r < 200
}
fn blue(r: i32, g: i32, b: i32) -> bool {
    b > 150 && b > r + 80 && b > g + 40
}
fn purple(r: i32, g: i32, b: i32) -> bool {
    r > 110 && b > 130 && g < 100
}

/// The cells of the markdown table that follows `<!-- table: NAME -->`.
fn table(md: &str, name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let marker = format!("<!-- table: {name} -->");
    let start = md
        .find(&marker)
        .unwrap_or_else(|| panic!("report.md has no {marker}"));
    let mut lines = md[start + marker.len()..]
        .lines()
        .skip_while(|l| l.trim().is_empty())
        .take_while(|l| l.starts_with('|'));
    let cells = |l: &str| -> Vec<String> {
        l.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_string())
            .collect()
    };
    let header = cells(lines.next().expect("a header row"));
    let _rule = lines.next();
    (header, lines.map(cells).collect())
}

/// Asserts a printed number matches `value` to its printed precision.
fn assert_cell(cell: &str, value: f64, what: &str) {
    let printed: f64 = cell
        .parse()
        .unwrap_or_else(|_| panic!("{what}: `{cell}` is not a number"));
    let decimals = cell.split('.').nth(1).map_or(0, str::len) as i32;
    let tol = 0.5 * 10f64.powi(-decimals) + 1e-9;
    assert!(
        (printed - value).abs() <= tol,
        "{what}: report says {cell}, the run gives {value}"
    );
}

#[test]
fn paper_report_writes_real_figures_and_the_runs_numbers() {
    let dir = scratch("paper");
    let scenario = Scenario::paper();
    let rep = report::write_report(&dir, &scenario, &ControllerKind::ALL).unwrap();

    // every figure: a valid PNG of the stated size, not blank
    let (w, h) = FIGURE_SIZE_PX;
    for f in FIGURE_FILES {
        let (fw, fh, rgb) = decode(&dir.join(f));
        assert_eq!((fw, fh), (w, h), "{f}: size");
        let distinct: BTreeSet<(u8, u8, u8)> = rgb
            .chunks_exact(3)
            .map(|p| (p[0] / 8, p[1] / 8, p[2] / 8))
            .collect();
        assert!(
            distinct.len() >= 64,
            "{f}: only {} colour bins",
            distinct.len()
        );
        let ink = fraction(&rgb, |r, g, b| r + g + b < 3 * 235);
        assert!(ink > 0.03, "{f}: only {:.1} % of pixels drawn", 100.0 * ink);
        // each controller's curve shows (the three colours), except on the observer's figure (smc-dob only)
        let min = 1e-4;
        assert!(fraction(&rgb, green) > min, "{f}: no smc-dob green");
        if f != "disturbance_estimate.png" {
            assert!(fraction(&rgb, blue) > min, "{f}: no smc blue");
        }
        if !matches!(f, "disturbance_estimate.png" | "sliding_surface.png") {
            assert!(fraction(&rgb, purple) > min, "{f}: no pid purple");
        }
    }
    let (_, _, traj) = decode(&dir.join("trajectory_3d.png"));
    for (name, test) in [
        ("red star", red as fn(i32, i32, i32) -> bool),
        ("grey nominal", grey),
    ] {
        assert!(fraction(&traj, test) > 1e-4, "trajectory_3d.png: no {name}");
    }

    // the summary table holds the summaries, recomputed here from independent runs
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let (header, rows) = table(&md, "summary");
    assert_eq!(rows.len(), 3, "one row per controller");
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("summary table lacks column `{name}`: {header:?}"))
    };
    for kind in ControllerKind::ALL {
        let run = sim::run(&scenario, kind).unwrap();
        let s = metrics::summarize(&run, scenario.simulation.seed);
        let row = rows
            .iter()
            .find(|r| r[0] == kind.name())
            .unwrap_or_else(|| panic!("no row for {}", kind.name()));
        let what = |c: &str| format!("{} `{c}`", kind.name());
        assert_eq!(row[col("outcome")], s.outcome.name());
        let td = s
            .touchdown
            .as_ref()
            .expect("the paper's landings all touch down");
        for (c, v) in [
            ("touchdown t (s)", td.time_s),
            ("touchdown error (m)", td.position_error_m),
            ("sink rate (m/s)", td.sink_rate_mps),
            ("rel. speed (m/s)", td.relative_speed_mps),
            ("RMS error (m)", s.tracking.rms_error_m),
            ("max error (m)", s.tracking.max_error_m),
            ("max force (N)", s.control.max_force_n),
            ("saturated (%)", 100.0 * s.control.saturated_fraction),
        ] {
            assert_cell(&row[col(c)], v, &what(c));
        }
        assert_eq!(s.tracking.gusts.len(), 2);
        for g in &s.tracking.gusts {
            let c = format!("max error {} (m)", g.name);
            assert_cell(&row[col(&c)], g.max_error_m.unwrap(), &what(&c));
            let c = format!("RMS error {} (m)", g.name);
            assert_cell(&row[col(&c)], g.rms_error_m.unwrap(), &what(&c));
        }
        let c = "observer RMS error (N)";
        match &s.observer {
            Some(o) => assert_cell(&row[col(c)], o.rms_error_n, &what(c)),
            None => assert_eq!(row[col(c)], "–", "{}", what(c)),
        }
    }

    // the UUB check holds for smc-dob, with a bound that is not vacuous, and the report says so with the numbers
    let u = rep
        .uub
        .iter()
        .find(|u| u.controller == "smc-dob")
        .expect("a UUB check of smc-dob");
    assert!(u.holds, "{u:#?}");
    assert_eq!(u.windows.len(), 3, "approach and two gusts");
    for w in &u.windows {
        assert!(w.loop_mismatch.holds, "{}: {w:#?}", w.name);
        assert!(w.max_s_mps <= w.loop_mismatch.bound_mps, "{w:#?}");
        // the bound is tight enough to mean something: the surface uses over half of it
        assert!(
            w.max_s_mps >= 0.5 * w.loop_mismatch.bound_mps,
            "{}: ‖s‖ {} uses little of the bound {}",
            w.name,
            w.max_s_mps,
            w.loop_mismatch.bound_mps
        );
        assert!(w.loop_mismatch.delta_n >= w.estimation.delta_n - 1e-9);
    }
    let (uh, urows) = table(&md, "uub");
    let ucol = |name: &str| uh.iter().position(|h| h == name).unwrap();
    let approach = urows
        .iter()
        .find(|r| r[0] == "smc-dob" && r[1] == "approach")
        .expect("smc-dob approach row");
    let a = &u.windows[0];
    assert_cell(&approach[ucol("max ‖s‖ (m/s)")], a.max_s_mps, "max ‖s‖");
    assert_cell(
        &approach[ucol("δ/(m λ) (m/s)")],
        a.loop_mismatch.bound_mps,
        "bound",
    );
    assert_cell(
        &approach[ucol("δ_d = sup‖F_d − F̂_d‖ (N)")],
        a.estimation.delta_n,
        "δ_d",
    );
    assert_eq!(approach[ucol("holds with δ")], "yes");
    let verdict = md
        .lines()
        .find(|l| l.starts_with("`smc-dob` (m = "))
        .expect("a verdict paragraph for smc-dob");
    assert!(verdict.contains("**holds**"), "{verdict}");
    assert!(
        verdict.contains(&format!("{:.4} m/s", a.max_s_mps))
            && verdict.contains(&format!("{:.4} m/s", a.loop_mismatch.bound_mps)),
        "{verdict}"
    );
    for c in ["smc-dob", "smc", "pid"] {
        assert!(md.contains(&format!("| {c} |")), "report.md lacks {c}");
    }
    for f in FIGURE_FILES {
        assert!(
            md.contains(&format!("]({f})")),
            "report.md does not show {f}"
        );
    }

    // report.html: the same report, every figure inlined as the very PNG bytes
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    for f in FIGURE_FILES {
        let png = std::fs::read(dir.join(f)).unwrap();
        let uri = format!("src=\"data:image/png;base64,{}\"", report::base64(&png));
        assert!(html.contains(&uri), "report.html does not inline {f}");
    }
    assert!(html.contains("<table id=\"summary\">") && html.contains("<td>smc-dob</td>"));

    // deterministic: a second report is byte-identical
    let dir2 = scratch("paper-again");
    report::write_report(&dir2, &scenario, &ControllerKind::ALL).unwrap();
    for f in FIGURE_FILES.iter().chain(&["report.md", "report.html"]) {
        assert!(
            std::fs::read(dir.join(f)).unwrap() == std::fs::read(dir2.join(f)).unwrap(),
            "{f} differs between two identical reports"
        );
    }
    // nothing but the report's files, no temporaries left
    let names: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let want: BTreeSet<String> = FIGURE_FILES
        .iter()
        .chain(&["report.md", "report.html"])
        .map(|s| s.to_string())
        .collect();
    assert_eq!(names, want);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&dir2);
}

#[test]
fn report_cli_validates_controllers_and_flies_only_those_chosen() {
    let bin = env!("CARGO_BIN_EXE_shipland");
    let bad = scratch("cli-bad");
    let o = Command::new(bin)
        .args([
            "report",
            "--preset",
            "paper",
            "--controllers",
            "smc,lqr",
            "--out",
        ])
        .arg(&bad)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("lqr") && err.contains("smc-dob, smc, pid"),
        "the message must name the bad value and the choices: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !bad.exists(),
        "a refused report left {} behind",
        bad.display()
    );

    let out = scratch("cli-two");
    let o = Command::new(bin)
        .args([
            "report",
            "--preset",
            "paper",
            "--controllers",
            "pid,smc",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let (_, rows) = table(&md, "summary");
    let names: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(names, ["pid", "smc"]);

    for f in FIGURE_FILES {
        let (w, h, _) = decode(&out.join(f));
        assert_eq!((w, h), FIGURE_SIZE_PX, "{f}");
    }
    let _ = std::fs::remove_dir_all(&bad);
    let _ = std::fs::remove_dir_all(&out);
}

/// The count `shipland report` prints is the figures it wrote: a multirotor's report has vehicle.png beside the seven
/// of every report, and the CLI said "and 7 figures" whatever it wrote (regression).
#[test]
fn report_cli_counts_the_figures_it_wrote() {
    let out = scratch("cli-count");
    let o = Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args([
            "report",
            "--preset",
            "paper-multirotor",
            "--controllers",
            "smc-dob",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pngs = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert_eq!(pngs, FIGURE_FILES.len() + 1, "the seven and vehicle.png");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains(&format!("report.md, report.html and {pngs} figures")),
        "{pngs} PNGs written; it said: {stdout}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// A multirotor's report adds `vehicle.png` (attitude desired and flown, tilt, rotor speeds against their limits, gear
/// load), listed in report.md; its limits are drawn as red dashed lines, and the point-force report has no such file.
/// The rotor speeds must lie between the limits the figure draws: every logged rotor speed within [ω_min, ω_max] of the
/// scenario (the motor lag cannot leave them; 1e-9 is rounding).
#[test]
fn multirotor_report_adds_the_vehicle_figure() {
    let dir = scratch("multirotor");
    let scenario = Scenario::preset("paper-multirotor").unwrap();
    let rep = report::write_report(&dir, &scenario, &[ControllerKind::SmcDob]).unwrap();
    let (w, h, rgb) = decode(&dir.join("vehicle.png"));
    assert_eq!((w, h), (FIGURE_SIZE_PX.0, FIGURE_SIZE_PX.1 * 3 / 2));
    let ink = fraction(&rgb, |r, g, b| r + g + b < 3 * 235);
    assert!(ink > 0.03, "only {:.1} % of pixels drawn", 100.0 * ink);
    assert!(fraction(&rgb, red) > 0.0005, "the limits are not drawn");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("vehicle.png"));
    let _ = rep;
    let run = sim::run(&scenario, ControllerKind::SmcDob).unwrap();
    let m = scenario.uav.multirotor.as_ref().unwrap();
    let vt = &run.vehicle_telemetry;
    for i in 1..=m.rotors.len() {
        let c = vt.index(&format!("rotor_{i}_radps")).unwrap();
        for row in 0..run.samples.len() {
            let wv = vt.value(row, c);
            assert!(
                wv >= m.min_rotor_speed_radps - 1e-9 && wv <= m.max_rotor_speed_radps + 1e-9,
                "rotor {i}: {wv} rad/s"
            );
        }
    }
    let paper = scratch("paper-no-vehicle");
    report::write_report(&paper, &Scenario::paper(), &[ControllerKind::SmcDob]).unwrap();
    assert!(!paper.join("vehicle.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&paper);
}
