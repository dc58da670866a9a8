//! `shipland sweep`: a campaign at every point of a grid of scenario overrides (`--grid controller.kd=2.0,4.0`),
//! every point flown with the same campaign seed (so the same per-run seeds and dispersion draws: the points differ
//! only by the swept values), on one rayon pool.
//!
//! Files: `sweep.csv` (one row per grid point: the values, the success rate with its Wilson 95 % interval, touchdown
//! error and maximum tracking error percentiles), `heatmap.png` for a two-parameter grid (touchdown p95, first
//! parameter down, second across), and per point `point-NNN/` with its `runs.csv`, `aggregate.json` and realised
//! `scenario.toml`. Byte-identical at any thread count: each run depends only on its point, the seed and its id, and
//! the rows are gathered in order. While it flies, `sweep.journal.csv` keeps every finished run ([`JOURNAL`]): a
//! sweep stopped by Ctrl-C (or killed) is completed by the same command with `--resume`, with results
//! byte-identical to an uninterrupted sweep (rows are written with the shortest round-trip digits and read back
//! exactly).

use super::{Aggregate, RunRow, aggregate, fly_run, rows_csv};
use crate::output::{self, OutDir, OutputError};
use crate::overrides::{Override, OverrideError, scenario_with_overrides};
use crate::scenario::{ControllerKind, Scenario, ScenarioError};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The most grid points one sweep may have.
pub const MAX_POINTS: usize = 10_000;

/// The heatmap's file name.
pub const HEATMAP: &str = "heatmap.png";

/// The files and folders of a sweep's result (see [`crate::output::clear_results`]): `sweep --force` clears them
/// before it writes, so no point of an earlier, larger sweep stays beside the new ones.
pub const RESULT: &[&str] = &[
    "sweep.csv",
    "sweep.journal.csv",
    HEATMAP,
    "point-*",
    crate::provenance::SCENARIO_FILE,
    crate::provenance::MANIFEST_FILE,
];

/// Why a sweep could not run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--grid` could not be read.
    #[error("--grid {text}: {message}")]
    Grid {
        /// The `--grid` as given.
        text: String,
        /// What is wrong.
        message: String,
    },
    /// A grid point's scenario is not valid.
    #[error("grid point {point} ({values}): {source}")]
    Point {
        /// The point's index.
        point: usize,
        /// Its values, `key=value` joined by spaces.
        values: String,
        /// Why.
        source: ScenarioError,
    },
    /// The request is not valid.
    #[error("{0}")]
    Invalid(String),
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Stopped by a signal: the finished runs are in the journal.
    #[error(
        "interrupted after {done} of {total} landings: {} keeps them; complete the sweep with the same command and \
         --resume",
        journal.display()
    )]
    Interrupted {
        /// Runs finished (in the journal).
        done: usize,
        /// Runs of the whole sweep.
        total: usize,
        /// The journal.
        journal: std::path::PathBuf,
    },
}

/// One swept parameter: its key path and values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The key path, as given.
    pub key: String,
    /// The values' TOML texts, as given.
    pub values: Vec<String>,
    /// One override per value.
    pub sets: Vec<Override>,
}

/// Splits `text` at the commas outside brackets, braces and quotes (`[0.0, 1.0],[2.0, 3.0]` is two values).
fn split_values(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (mut depth, mut quoted, mut cur) = (0i32, false, String::new());
    for c in text.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '{' if !quoted => depth += 1,
            ']' | '}' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(std::mem::take(&mut cur).trim().to_string());
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

impl Axis {
    /// Parses `KEY.PATH=V1,V2,...`.
    pub fn parse(text: &str) -> Result<Axis, SweepError> {
        let err = |message: String| SweepError::Grid {
            text: text.to_string(),
            message,
        };
        let Some((key, values)) = text.split_once('=') else {
            return Err(err(
                "expected KEY.PATH=V1,V2,..., such as controller.kd=2.0,4.0".into(),
            ));
        };
        let key = key.trim().to_string();
        let values = split_values(values);
        if values.iter().any(String::is_empty) {
            return Err(err(
                "an empty value (values are separated by single commas)".into(),
            ));
        }
        let mut seen = std::collections::HashSet::new();
        if let Some(dup) = values.iter().find(|v| !seen.insert(v.as_str())) {
            return Err(err(format!("the value {dup} is given twice")));
        }
        let sets = values
            .iter()
            .map(|v| Override::parse(&format!("{key}={v}")))
            .collect::<Result<Vec<_>, OverrideError>>()
            .map_err(|e| err(e.message))?;
        Ok(Axis { key, values, sets })
    }
}

/// What to sweep.
pub struct Options<'a> {
    /// The base scenario's TOML text.
    pub base_toml: &'a str,
    /// Where it came from (a file or `preset NAME`), for messages.
    pub origin: &'a str,
    /// `--set` overrides applied before the grid's.
    pub sets: &'a [Override],
    /// `--seed`, replacing the scenario's seed at every point.
    pub seed: Option<u64>,
    /// The parameters, first outermost.
    pub axes: &'a [Axis],
    /// The controller (default: each point's scenario's).
    pub controller: Option<ControllerKind>,
    /// Runs per point.
    pub runs: usize,
    /// Worker threads.
    pub threads: usize,
    /// The result folder.
    pub out: &'a Path,
    /// Progress on stderr.
    pub progress: bool,
    /// Continue the sweep whose journal the folder holds (its finished runs are kept).
    pub resume: bool,
    /// Set (by a signal handler) to stop: no new run starts, the journal keeps the finished ones.
    pub interrupt: &'a AtomicBool,
}

/// The journal's file name: while a sweep flies, every finished run is appended to it (`POINT,` and its
/// `runs.csv` line), flushed as it comes, under a first line that identifies the sweep (see [`fingerprint`]); an
/// interrupted or killed sweep resumes from it with `--resume`, and a finished one removes it.
pub const JOURNAL: &str = "sweep.journal.csv";

/// What identifies a sweep: an FNV-1a hash of the runs per point and every point's controller and realised
/// scenario. A journal of another sweep is never resumed.
pub fn fingerprint(
    runs: usize,
    points: &[(Vec<usize>, Scenario)],
    kinds: &[ControllerKind],
) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |b: &[u8]| {
        for &x in b {
            h ^= u64::from(x);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(runs.to_string().as_bytes());
    for ((_, s), k) in points.iter().zip(kinds) {
        eat(b"\0");
        eat(k.name().as_bytes());
        eat(s.to_toml_string().as_bytes());
    }
    format!("# shipland sweep {h:016x}")
}

/// The finished runs a journal holds for this sweep: `(point, run id) → row`, each checked against its point (run
/// id below `runs`, the run's own seed, a known outcome); a damaged line (a cut-off last line of a killed sweep) is
/// left out and flown again.
fn read_journal(
    text: &str,
    header: &str,
    runs: usize,
    points: &[(Vec<usize>, Scenario)],
    kinds: &[ControllerKind],
) -> Result<std::collections::BTreeMap<(usize, usize), RunRow>, String> {
    let mut lines = text.split_inclusive('\n');
    if lines.next().map(str::trim_end) != Some(header) {
        return Err(
            "it is the journal of another sweep (other grid, runs, controller or scenario)".into(),
        );
    }
    let mut out = std::collections::BTreeMap::new();
    for line in lines {
        if !line.ends_with('\n') {
            continue;
        }
        let Some((p, rest)) = line.split_once(',') else {
            continue;
        };
        let Ok(p) = p.parse::<usize>() else { continue };
        let Some(((_, s), kind)) = points.get(p).zip(kinds.get(p)) else {
            continue;
        };
        let Ok(row) = super::parse_line(rest, s.wind.gusts.len()) else {
            continue;
        };
        let campaign = super::Campaign {
            runs,
            seed: s.simulation.seed,
            controller: kind.name().to_string(),
            shard: None,
            scenario_toml: String::new(),
        };
        if campaign.check_row(&row).is_ok() {
            out.insert((p, row.id), row);
        }
    }
    Ok(out)
}

/// One grid point's result.
#[derive(Debug, Clone)]
pub struct Point {
    /// Index in the grid (first axis outermost).
    pub index: usize,
    /// The value index on each axis.
    pub at: Vec<usize>,
    /// Its realised base scenario (before the dispersion's draws).
    pub scenario: Scenario,
    /// The controller flown.
    pub controller: ControllerKind,
    /// Its rows, sorted by id.
    pub rows: Vec<RunRow>,
    /// Their aggregate.
    pub aggregate: Aggregate,
}

/// The value indices of every grid point, first axis outermost.
pub fn grid_points(sizes: &[usize]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new()];
    for &n in sizes {
        out = out
            .into_iter()
            .flat_map(|p| {
                (0..n).map(move |i| {
                    let mut q = p.clone();
                    q.push(i);
                    q
                })
            })
            .collect();
    }
    out
}

/// The scenarios of every grid point, validated (before anything is flown or written).
pub fn point_scenarios(opts: &Options) -> Result<Vec<(Vec<usize>, Scenario)>, SweepError> {
    if opts.axes.is_empty() {
        return Err(SweepError::Invalid(
            "a sweep needs at least one --grid KEY=V1,V2,...".into(),
        ));
    }
    let mut keys = std::collections::HashSet::new();
    if let Some(a) = opts.axes.iter().find(|a| !keys.insert(a.key.as_str())) {
        return Err(SweepError::Invalid(format!(
            "--grid {}: the key is swept twice",
            a.key
        )));
    }
    let sizes: Vec<usize> = opts.axes.iter().map(|a| a.values.len()).collect();
    let n = sizes.iter().try_fold(1usize, |acc, &s| acc.checked_mul(s));
    match n {
        Some(n) if n <= MAX_POINTS => {}
        _ => {
            return Err(SweepError::Invalid(format!(
                "the grid has {} points: at most {MAX_POINTS}",
                sizes
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(" x ")
            )));
        }
    }
    grid_points(&sizes)
        .into_iter()
        .enumerate()
        .map(|(index, at)| {
            let mut sets = opts.sets.to_vec();
            sets.extend(at.iter().zip(opts.axes).map(|(&i, a)| a.sets[i].clone()));
            let mut s =
                scenario_with_overrides(opts.base_toml, opts.origin, &sets).map_err(|source| {
                    SweepError::Point {
                        point: index,
                        values: point_label(opts.axes, &at),
                        source,
                    }
                })?;
            if let Some(seed) = opts.seed {
                s.simulation.seed = seed;
            }
            super::check_dispersion(&s).map_err(|e| {
                SweepError::Invalid(format!(
                    "grid point {index} ({}): {e}",
                    point_label(opts.axes, &at)
                ))
            })?;
            Ok((at, s))
        })
        .collect()
}

/// `key=value` of each axis at a point, joined by spaces.
fn point_label(axes: &[Axis], at: &[usize]) -> String {
    axes.iter()
        .zip(at)
        .map(|(a, &i)| format!("{}={}", a.key, a.values[i]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Flies every grid point's campaign and writes the result folder (which must not hold another result; the caller
/// checks). Returns the points in grid order.
pub fn run(opts: &Options) -> Result<Vec<Point>, SweepError> {
    if opts.runs == 0 || opts.runs > super::MAX_RUNS {
        return Err(SweepError::Invalid(format!(
            "--runs {}: must be in 1 to {}",
            opts.runs,
            super::MAX_RUNS
        )));
    }
    if opts.threads == 0 {
        return Err(SweepError::Invalid(
            "--threads 0: must be at least 1".into(),
        ));
    }
    let scenarios = point_scenarios(opts)?;
    let total = scenarios.len() * opts.runs;
    if total > super::MAX_RUNS {
        return Err(SweepError::Invalid(format!(
            "{} points x --runs {} = {total} landings: at most {} in one sweep",
            scenarios.len(),
            opts.runs,
            super::MAX_RUNS
        )));
    }
    let kinds: Vec<ControllerKind> = scenarios
        .iter()
        .map(|(_, s)| opts.controller.unwrap_or(s.controller.kind))
        .collect();
    let header = fingerprint(opts.runs, &scenarios, &kinds);
    let journal_path = opts.out.join(JOURNAL);
    let mut done = std::collections::BTreeMap::new();
    if opts.resume {
        let text = std::fs::read_to_string(&journal_path).map_err(|_| {
            SweepError::Invalid(format!(
                "--resume: {} holds no {JOURNAL}, so there is no unfinished sweep to resume there",
                opts.out.display()
            ))
        })?;
        done = read_journal(&text, &header, opts.runs, &scenarios, &kinds).map_err(|why| {
            SweepError::Invalid(format!(
                "--resume: {}: {why}; resume with the same options, or use a new --out folder",
                journal_path.display()
            ))
        })?;
    }
    let dir = OutDir::create(opts.out)?;
    // the journal: the header and the runs kept, replaced whole, then appended to as runs finish
    let mut text = format!("{header}\n");
    for (&(p, _), row) in &done {
        text.push_str(&format!("{p},{}", super::csv_line(row)));
    }
    output::write_atomic(&journal_path, text.as_bytes())?;
    let journal = std::sync::Mutex::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&journal_path)
            .map_err(|source| OutputError::File {
                path: journal_path.clone(),
                source,
            })?,
    );
    dir.keep();
    let threads = opts
        .threads
        .min(super::campaign::max_threads())
        .min(total.max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Invalid(format!("cannot start {threads} worker threads: {e}")))?;
    let finished = AtomicUsize::new(0);
    let step = (total / 20).max(1);
    let failure = super::campaign::FirstFailure::default();
    let new_rows: Vec<Option<RunRow>> = pool.install(|| {
        (0..total)
            .into_par_iter()
            .map(|job| {
                let (p, id) = (job / opts.runs, job % opts.runs);
                if let Some(row) = done.get(&(p, id)) {
                    return Some(row.clone());
                }
                if opts.interrupt.load(Ordering::Relaxed) || failure.stopped() {
                    return None;
                }
                let s = &scenarios[p].1;
                let row = fly_run(s, kinds[p], s.simulation.seed, id);
                let line = format!("{p},{}", super::csv_line(&row));
                failure.note(match journal.lock() {
                    Ok(mut f) => f.write_all(line.as_bytes()).and_then(|()| f.flush()),
                    Err(_) => Err(std::io::Error::other("the journal's lock is poisoned")),
                });
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                if opts.progress && (n.is_multiple_of(step) || n == total) {
                    output::stderr_line(&format!("{n}/{total} landings done"));
                }
                Some(row)
            })
            .collect()
    });
    if let Some(source) = failure.into_failure() {
        return Err(SweepError::Output(OutputError::File {
            path: journal_path,
            source,
        }));
    }
    let kept = new_rows.iter().filter(|r| r.is_some()).count();
    if kept < total {
        return Err(SweepError::Interrupted {
            done: kept,
            total,
            journal: journal_path,
        });
    }
    let rows: Vec<RunRow> = new_rows.into_iter().flatten().collect();
    let mut points = Vec::with_capacity(scenarios.len());
    for (index, ((at, scenario), rows)) in scenarios
        .into_iter()
        .zip(rows.chunks(opts.runs))
        .enumerate()
    {
        let controller = kinds[index];
        let aggregate = aggregate(rows, scenario.simulation.seed, controller.name());
        points.push(Point {
            index,
            at,
            scenario,
            controller,
            rows: rows.to_vec(),
            aggregate,
        });
    }
    for p in &points {
        let sub = opts.out.join(format!("point-{:03}", p.index));
        output::prepare_dir(&sub)?;
        let gusts = p.scenario.wind.gusts.len();
        output::write_atomic(&sub.join("runs.csv"), rows_csv(&p.rows, gusts).as_bytes())?;
        let mut json =
            serde_json::to_string_pretty(&p.aggregate).expect("an aggregate always serialises");
        json.push('\n');
        output::write_atomic(&sub.join("aggregate.json"), json.as_bytes())?;
        output::write_atomic(
            &sub.join(crate::provenance::SCENARIO_FILE),
            crate::provenance::scenario_toml(&p.scenario).as_bytes(),
        )?;
    }
    output::write_atomic(
        &opts.out.join("sweep.csv"),
        sweep_csv(opts.axes, &points).as_bytes(),
    )?;
    if opts.axes.len() == 2 {
        heatmap_png(&opts.out.join(HEATMAP), opts.axes, &points)?;
    }
    // every run is in the points' runs.csv now
    drop(journal);
    let _ = std::fs::remove_file(&journal_path);
    Ok(points)
}

/// The columns of `sweep.csv` after the swept keys.
pub const SWEEP_COLUMNS: &[&str] = &[
    "controller",
    "runs",
    "landed",
    "success_rate",
    "success_rate_ci95_lo",
    "success_rate_ci95_hi",
    "touchdown_error_p50_m",
    "touchdown_error_p95_m",
    "touchdown_error_p99_m",
    "max_tracking_error_p50_m",
    "max_tracking_error_p95_m",
    "max_tracking_error_p99_m",
];

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `sweep.csv`: a header (`point`, the swept keys, [`SWEEP_COLUMNS`]) and one row per grid point. Numbers are written
/// with the shortest digits that read back exactly; a percentile over no touchdowns is empty.
pub fn sweep_csv(axes: &[Axis], points: &[Point]) -> String {
    let mut out = String::from("point");
    for a in axes {
        out.push(',');
        out.push_str(&csv_field(&a.key));
    }
    for c in SWEEP_COLUMNS {
        out.push(',');
        out.push_str(c);
    }
    out.push('\n');
    for p in points {
        let a = &p.aggregate;
        let _ = write!(out, "{}", p.index);
        for (axis, &i) in axes.iter().zip(&p.at) {
            let _ = write!(out, ",{}", csv_field(&axis.values[i]));
        }
        let landed = a.counts.get("landed").copied().unwrap_or(0);
        let _ = write!(
            out,
            ",{},{},{landed},{},{},{}",
            p.controller.name(),
            a.runs,
            a.success_rate,
            a.success_rate_ci95[0],
            a.success_rate_ci95[1]
        );
        for s in [&a.touchdown_error_m, &a.max_tracking_error_m] {
            match s {
                Some(s) => {
                    let _ = write!(out, ",{},{},{}", s.p50, s.p95, s.p99);
                }
                None => out.push_str(",,,"),
            }
        }
        out.push('\n');
    }
    out
}

/// A sequential colour for `t` in [0, 1]: pale yellow (0) through orange to dark red (1), ColorBrewer's YlOrRd
/// stops, so a larger touchdown error reads as a darker cell.
fn error_color(t: f64) -> plotters::style::RGBColor {
    const STOPS: [(f64, f64, f64); 3] = [
        (255.0, 255.0, 204.0),
        (253.0, 141.0, 60.0),
        (128.0, 0.0, 38.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (i, u) = if t < 0.5 {
        (0, t / 0.5)
    } else {
        (1, (t - 0.5) / 0.5)
    };
    let lerp = |a: f64, b: f64| (a + (b - a) * u).round() as u8;
    let (p, q) = (STOPS[i], STOPS[i + 1]);
    plotters::style::RGBColor(lerp(p.0, q.0), lerp(p.1, q.1), lerp(p.2, q.2))
}

/// Where `v` lies in `[lo, hi]` (0 for an empty range).
fn unit_position(v: f64, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo { (v - lo) / (hi - lo) } else { 0.0 }
}

/// `heatmap.png` of a two-parameter sweep: one cell per grid point, coloured by the touchdown error's p95 (the
/// figure that varies over a grid where every point lands; a colour bar in metres beside it; grey where no run
/// touched down) and labelled with the success rate, its Wilson interval and the p95.
pub fn heatmap_png(path: &Path, axes: &[Axis], points: &[Point]) -> Result<(), OutputError> {
    use crate::plot::{draw_err, font, render_png};
    use plotters::prelude::*;
    let what = HEATMAP;
    let (rows, cols) = (axes[0].values.len(), axes[1].values.len());
    let p95s: Vec<f64> = points
        .iter()
        .filter_map(|p| p.aggregate.touchdown_error_m.as_ref().map(|t| t.p95))
        .filter(|v| v.is_finite())
        .collect();
    let range = (
        p95s.iter().copied().fold(f64::INFINITY, f64::min),
        p95s.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let range = if p95s.is_empty() {
        (0.0, 1.0)
    } else if range.1 > range.0 {
        range
    } else {
        (range.0, range.0 + 1e-3)
    };
    let png = render_png(what, (1300, 900), |root| {
        let e = draw_err(what);
        let controller = points.first().map_or("", |p| p.controller.name());
        let runs = points.first().map_or(0, |p| p.aggregate.runs);
        let area = root
            .titled(
                &format!(
                    "Touchdown error p95 per grid point ({controller}, {runs} runs each; text: success rate, its 95 % CI)"
                ),
                font(24),
            )
            .map_err(&e)?;
        let (grid_area, bar_area) = area.split_horizontally(1120);
        let mut chart = ChartBuilder::on(&grid_area)
            .margin(20)
            .x_label_area_size(70)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..cols as f64, 0.0..rows as f64)
            .map_err(&e)?;
        let xs = axes[1].values.clone();
        let ys = axes[0].values.clone();
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(cols * 2 + 1)
            .y_labels(rows * 2 + 1)
            .x_label_formatter(&|v| {
                let i = v - 0.5;
                if (i - i.round()).abs() < 1e-9 && i >= 0.0 {
                    xs.get(i.round() as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|v| {
                let i = v - 0.5;
                if (i - i.round()).abs() < 1e-9 && i >= 0.0 {
                    ys.get(i.round() as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .x_desc(axes[1].key.as_str())
            .y_desc(axes[0].key.as_str())
            .label_style(font(20))
            .axis_desc_style(font(22))
            .draw()
            .map_err(&e)?;
        for p in points {
            let (r, c) = (p.at[0] as f64, p.at[1] as f64);
            let a = &p.aggregate;
            let p95 = a.touchdown_error_m.as_ref().map(|t| t.p95);
            let t = p95.map(|v| unit_position(v, range));
            let fill = t.map_or(RGBColor(200, 200, 200), error_color);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(c, r), (c + 1.0, r + 1.0)],
                    fill.filled(),
                )))
                .map_err(&e)?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(c, r), (c + 1.0, r + 1.0)],
                    WHITE.stroke_width(2),
                )))
                .map_err(&e)?;
            let lines = [
                p95.map_or("no touchdown".into(), |v| format!("touchdown p95 {v:.4} m")),
                format!("{:.1} % landed", 100.0 * a.success_rate),
                format!(
                    "95 % CI {:.1} to {:.1} %",
                    100.0 * a.success_rate_ci95[0],
                    100.0 * a.success_rate_ci95[1]
                ),
            ];
            // white text on the dark end of the scale
            let ink = if t.is_some_and(|t| t > 0.6) { WHITE } else { BLACK };
            for (k, line) in lines.iter().enumerate() {
                let style = font(if k == 0 { 24 } else { 18 })
                    .color(&ink)
                    .pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    ));
                chart
                    .draw_series(std::iter::once(Text::new(
                        line.clone(),
                        (c + 0.5, r + 0.62 - 0.12 * k as f64),
                        style,
                    )))
                    .map_err(&e)?;
            }
        }
        // the colour bar: the p95 scale in metres
        let mut bar = ChartBuilder::on(&bar_area)
            .margin(20)
            .margin_top(40)
            .x_label_area_size(70)
            .y_label_area_size(100)
            .build_cartesian_2d(0.0..1.0, range.0..range.1)
            .map_err(&e)?;
        let dy = crate::plot::tick_decimals(range.1 - range.0, 6);
        let fy = move |v: &f64| crate::plot::tick_label(*v, dy);
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(7)
            .y_label_formatter(&fy)
            .y_desc("touchdown error p95 (m)")
            .label_style(font(18))
            .axis_desc_style(font(20))
            .draw()
            .map_err(&e)?;
        let n = 120;
        bar.draw_series((0..n).map(|k| {
            let (a, b) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
            let lo = range.0 + a * (range.1 - range.0);
            let hi = range.0 + b * (range.1 - range.0);
            Rectangle::new([(0.0, lo), (1.0, hi)], error_color(0.5 * (a + b)).filled())
        }))
        .map_err(&e)?;
        Ok(())
    })
    .map_err(|e| OutputError::File {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })?;
    output::write_atomic(path, &png)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The heatmap's scale is ColorBrewer's YlOrRd from its first stop to its last, darker with every step (so a
    /// larger p95 never reads as a lighter cell), and a point's place on it is its share of the grid's p95 range.
    #[test]
    fn the_heatmap_scale_darkens_with_the_error() {
        assert_eq!(error_color(0.0), plotters::style::RGBColor(255, 255, 204));
        assert_eq!(error_color(1.0), plotters::style::RGBColor(128, 0, 38));
        let lum = |c: plotters::style::RGBColor| {
            0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
        };
        for k in 0..100 {
            let (a, b) = (
                error_color(k as f64 / 100.0),
                error_color((k + 1) as f64 / 100.0),
            );
            assert!(lum(b) < lum(a), "step {k}: {a:?} -> {b:?}");
        }
        assert!((unit_position(0.03, (0.01, 0.05)) - 0.5).abs() < 1e-12);
        assert_eq!(unit_position(0.03, (0.03, 0.03)), 0.0);
    }

    /// Values split at top-level commas only, so vectors and tables can be swept.
    #[test]
    fn grid_values_split_outside_brackets() {
        assert_eq!(split_values("2.0,4.0"), ["2.0", "4.0"]);
        assert_eq!(
            split_values("[0.0, 1.0],[2.0, 3.0]"),
            ["[0.0, 1.0]", "[2.0, 3.0]"]
        );
        assert_eq!(split_values("\"a,b\",c"), ["\"a,b\"", "c"]);
        let a = Axis::parse("controller.kd=2.0,4.0").unwrap();
        assert_eq!(a.values, ["2.0", "4.0"]);
        assert!(Axis::parse("controller.kd").is_err());
        assert!(Axis::parse("controller.kd=2.0,,4.0").is_err());
        assert!(Axis::parse("controller.kd=2.0,2.0").is_err());
    }

    /// The grid is the Cartesian product with the first axis outermost.
    #[test]
    fn grid_points_are_the_product_first_axis_outermost() {
        assert_eq!(
            grid_points(&[2, 3]),
            vec![
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 0],
                vec![1, 1],
                vec![1, 2]
            ]
        );
        assert_eq!(grid_points(&[3]).len(), 3);
    }

    /// A grid value that makes an invalid scenario is refused before anything is flown, naming the point and key.
    #[test]
    fn an_invalid_grid_point_is_refused_up_front() {
        let axes = [Axis::parse("uav.mass_kg=40.0,-1.0").unwrap()];
        let out = std::env::temp_dir().join(format!("shipland-sweep-bad-{}", std::process::id()));
        let opts = Options {
            base_toml: crate::scenario::PAPER_TOML,
            origin: "preset paper",
            sets: &[],
            seed: None,
            axes: &axes,
            controller: None,
            runs: 1,
            threads: 1,
            out: &out,
            progress: false,
            resume: false,
            interrupt: &AtomicBool::new(false),
        };
        let e = run(&opts).unwrap_err().to_string();
        assert!(
            e.contains("grid point 1") && e.contains("uav.mass_kg"),
            "{e}"
        );
        assert!(!out.exists());
    }
}
