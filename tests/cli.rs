//! The command line as a user meets it: bad input exits non-zero with a one-paragraph message naming the problem,
//! no panic, and no output folder left behind; a good run writes both files.

mod common;

use common::{PAPER, bin};
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    common::scratch("cli", name)
}

fn run_bad(dir: &Path, case: &str, text: Option<&str>, must_mention: &[&str]) {
    let file = dir.join(format!("{case}.toml"));
    if let Some(t) = text {
        std::fs::write(&file, t).unwrap();
    }
    let out = dir.join(format!("out-{case}"));
    let o = Command::new(bin())
        .args(["run", "--scenario"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{case}: accepted");
    assert!(!stderr.contains("panicked"), "{case}: {stderr}");
    assert!(!out.exists(), "{case}: left {} behind", out.display());
    assert!(
        stderr.contains(&*file.display().to_string()),
        "{case}: message does not name the file: {stderr}"
    );
    for m in must_mention {
        assert!(stderr.contains(m), "{case}: message lacks `{m}`: {stderr}");
    }
}

#[test]
fn bad_input_is_a_clear_error_and_leaves_nothing_behind() {
    let d = scratch("bad");
    run_bad(&d, "malformed", Some("this is [not toml\n"), &["TOML"]);
    run_bad(
        &d,
        "unknown",
        Some(&format!("{PAPER}\n[simulation_typo]\nx = 1\n")),
        &["simulation_typo"],
    );
    run_bad(
        &d,
        "negmass",
        Some(&PAPER.replace("mass_kg = 40.0", "mass_kg = -40.0")),
        &["uav.mass_kg", "-40", "> 0"],
    );
    run_bad(
        &d,
        "nangain",
        Some(&PAPER.replace("kd = 4.0", "kd = nan")),
        &["controller.kd", "NaN"],
    );
    run_bad(&d, "missing", None, &["cannot read"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn unwritable_output_is_an_error() {
    let d = scratch("unwritable");
    let blocker = d.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let o = Command::new(bin())
        .args(["run", "--preset", "paper", "--out"])
        .arg(blocker.join("sub"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("output folder") && !stderr.contains("panicked"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn run_writes_trajectory_and_summary() {
    let d = scratch("good");
    let o = Command::new(bin())
        .args(["run", "--preset", "paper", "--controller", "smc", "--out"])
        .arg(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "t_s",
        "pos_x_m",
        "err_x_m",
        "dist_x_n",
        "dist_hat_x_n",
        "fcmd_x_n",
        "fapp_x_n",
        "deck_z_m",
    ] {
        assert!(header.split(',').any(|c| c == col), "missing column {col}");
    }
    // 100 Hz rows over about 55 s
    let rows = csv.lines().count() - 1;
    assert!((5400..5700).contains(&rows), "{rows} rows");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["controller"], "smc");
    assert!(json["observer"].is_null());
    assert!(json["touchdown"]["sink_rate_mps"].is_f64());
    // no temporary files are left
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    // trajectory.csv, summary.json and the provenance: scenario.toml and manifest.json
    assert_eq!(names.len(), 4, "{names:?}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Regression: `shipland preset paper | head -1` panicked on the broken pipe. With the reader gone before it writes,
/// the program ends quietly with status 0.
#[test]
fn closed_stdout_ends_quietly() {
    for args in [
        &["preset", "paper"][..],
        &["compare", "--preset", "paper"][..],
    ] {
        let mut child = Command::new(bin())
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the only read end: every write now fails with EPIPE
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    }
}
