//! Running a campaign: runs in parallel on a rayon pool, progress on the terminal, a journal of finished rows so an
//! interrupted campaign keeps its work, `--resume`, shards and their merge, and the files of a result.
//!
//! Files of a result folder: `campaign.json` (what it is), `runs.csv` (one row per run, sorted by id),
//! `aggregate.json`, `dispersion.png`. While a campaign runs, finished rows are appended to `runs.journal.csv`; on an
//! interrupt the rows so far are written to `runs.csv` and the folder can be resumed.

use super::{Aggregate, Campaign, RunRow, aggregate, fly_run, parse_rows, rows_csv};
use crate::output::{self, OutputError};
use crate::scenario::{ControllerKind, Scenario};
use crate::ship::ShipGeometry;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Why a campaign could not run or be merged.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// Writing a file failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A file of a result folder is missing or malformed.
    #[error("{0}")]
    Invalid(String),
    /// `runs.csv` could not be read.
    #[error(transparent)]
    Csv(#[from] super::CsvError),
}

/// What to run.
pub struct Options<'a> {
    /// The base scenario (with its `[dispersion]`).
    pub scenario: &'a Scenario,
    /// The controller.
    pub controller: ControllerKind,
    /// Runs of the whole campaign.
    pub runs: usize,
    /// Campaign seed.
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
    /// `Some([k, m])` for shard k of m.
    pub shard: Option<[usize; 2]>,
    /// The result folder.
    pub out: &'a Path,
    /// Keep the rows already in the folder and run only the missing ones.
    pub resume: bool,
    /// Set from outside (Ctrl-C) to stop starting new runs.
    pub interrupt: &'a AtomicBool,
    /// Show progress on stderr.
    pub progress: bool,
}

/// What a campaign gave.
pub struct Outcome {
    /// The rows, sorted by id.
    pub rows: Vec<RunRow>,
    /// Whether it stopped early (then `runs.csv` holds the finished rows and no aggregate is written).
    pub interrupted: bool,
    /// The aggregate, when complete.
    pub aggregate: Option<Aggregate>,
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, BatchError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| BatchError::Invalid(format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| BatchError::Invalid(format!("{}: {e}", path.display())))
}

fn read_rows_if_present(path: &Path, gusts: usize) -> Result<Vec<RunRow>, BatchError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(parse_rows(&text, gusts, &path.display().to_string())?),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(BatchError::Invalid(format!(
            "cannot read {}: {e}",
            path.display()
        ))),
    }
}

/// Writes a complete result: runs.csv, aggregate.json, dispersion.png and campaign.json.
pub fn write_result(
    dir: &Path,
    campaign: &Campaign,
    scenario: &Scenario,
    rows: &[RunRow],
) -> Result<Aggregate, BatchError> {
    let gusts = scenario.wind.gusts.len();
    let agg = aggregate(rows, campaign.seed, &campaign.controller);
    output::write_atomic(&dir.join("runs.csv"), rows_csv(rows, gusts).as_bytes())?;
    let mut json = serde_json::to_string_pretty(&agg).expect("an aggregate always serialises");
    json.push('\n');
    output::write_atomic(&dir.join("aggregate.json"), json.as_bytes())?;
    let title = format!(
        "{} touchdowns, {}: {:.1} % landed",
        rows.iter()
            .filter(|r| r.figure("touchdown_error_m").is_finite())
            .count(),
        campaign.controller,
        100.0 * agg.success_rate
    );
    super::plot::dispersion_png(
        &dir.join("dispersion.png"),
        rows,
        &ShipGeometry::new(&scenario.ship),
        &title,
    )?;
    write_campaign(dir, campaign)?;
    Ok(agg)
}

fn write_campaign(dir: &Path, campaign: &Campaign) -> Result<(), BatchError> {
    let mut json = serde_json::to_string_pretty(campaign).expect("a campaign always serialises");
    json.push('\n');
    output::write_atomic(&dir.join("campaign.json"), json.as_bytes())?;
    Ok(())
}

/// Runs (or resumes) a campaign into `opts.out`.
pub fn run(opts: &Options) -> Result<Outcome, BatchError> {
    let gusts = opts.scenario.wind.gusts.len();
    let campaign = Campaign {
        runs: opts.runs,
        seed: opts.seed,
        controller: opts.controller.name().to_string(),
        shard: opts.shard,
        scenario_toml: opts.scenario.to_toml_string(),
    };
    output::prepare_dir(opts.out)?;
    let journal_path = opts.out.join("runs.journal.csv");
    let mut done: BTreeMap<usize, RunRow> = BTreeMap::new();
    if opts.resume {
        let path = opts.out.join("campaign.json");
        let old: Campaign = read_json(&path)?;
        if old != campaign {
            return Err(BatchError::Invalid(format!(
                "{} describes another campaign (runs {}, seed {}, controller {}, shard {:?}, or another scenario): \
                 resume with the same options, or use a new --out folder",
                path.display(),
                old.runs,
                old.seed,
                old.controller,
                old.shard
            )));
        }
        for r in read_rows_if_present(&opts.out.join("runs.csv"), gusts)?
            .into_iter()
            .chain(read_rows_if_present(&journal_path, gusts)?)
        {
            if campaign.ids().contains(&r.id) {
                done.insert(r.id, r);
            }
        }
    }
    write_campaign(opts.out, &campaign)?;
    let todo: Vec<usize> = campaign.ids().filter(|i| !done.contains_key(i)).collect();

    // the journal: every finished row, appended as it comes, so that even a killed process leaves its work
    let mut journal = std::fs::File::create(&journal_path).map_err(|source| OutputError::File {
        path: journal_path.clone(),
        source,
    })?;
    let mut head = super::csv_header(gusts);
    head.push('\n');
    for r in done.values() {
        head.push_str(&super::csv_line(r));
    }
    journal
        .write_all(head.as_bytes())
        .map_err(|source| OutputError::File {
            path: journal_path.clone(),
            source,
        })?;
    let journal = Mutex::new(journal);

    let total = todo.len();
    let finished = AtomicUsize::new(0);
    let bar = (opts.progress && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} landings ({per_sec}, eta {eta})",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        b
    });
    let step = (total / 10).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| {
            BatchError::Invalid(format!("cannot start {} worker threads: {e}", opts.threads))
        })?;
    let new_rows: Vec<Option<RunRow>> = pool.install(|| {
        todo.par_iter()
            .map(|&id| {
                if opts.interrupt.load(Ordering::Relaxed) {
                    return None;
                }
                let row = fly_run(opts.scenario, opts.controller, opts.seed, id);
                if let Ok(mut j) = journal.lock() {
                    let _ = j.write_all(super::csv_line(&row).as_bytes());
                }
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                match &bar {
                    Some(b) => b.inc(1),
                    None if opts.progress && (n.is_multiple_of(step) || n == total) => {
                        eprintln!("{n}/{total} landings done")
                    }
                    None => {}
                }
                Some(row)
            })
            .collect()
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    for r in new_rows.into_iter().flatten() {
        done.insert(r.id, r);
    }
    let rows: Vec<RunRow> = done.into_values().collect();
    let interrupted = rows.len() < campaign.ids().len();
    let aggregate = if interrupted {
        output::write_atomic(
            &opts.out.join("runs.csv"),
            rows_csv(&rows, gusts).as_bytes(),
        )?;
        None
    } else {
        Some(write_result(opts.out, &campaign, opts.scenario, &rows)?)
    };
    drop(journal);
    let _ = std::fs::remove_file(&journal_path);
    Ok(Outcome {
        rows,
        interrupted,
        aggregate,
    })
}

/// Merges shard folders into one result in `out`, identical to the unsharded campaign's.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Aggregate, BatchError> {
    if dirs.is_empty() {
        return Err(BatchError::Invalid(
            "batch-merge needs at least one shard folder".into(),
        ));
    }
    let mut base: Option<(Campaign, Scenario)> = None;
    let mut rows: BTreeMap<usize, RunRow> = BTreeMap::new();
    for d in dirs {
        let path = d.join("campaign.json");
        let c: Campaign = read_json(&path)?;
        let scenario = Scenario::from_toml_str(
            &c.scenario_toml,
            &format!("{} (scenario_toml)", path.display()),
        )
        .map_err(|e| BatchError::Invalid(e.to_string()))?;
        if let Some((b, _)) = &base
            && (b.runs, b.seed, &b.controller, &b.scenario_toml)
                != (c.runs, c.seed, &c.controller, &c.scenario_toml)
        {
            return Err(BatchError::Invalid(format!(
                "{} belongs to another campaign than {} (runs, seed, controller or scenario differ)",
                path.display(),
                dirs[0].display()
            )));
        }
        let csv = d.join("runs.csv");
        let text = std::fs::read_to_string(&csv)
            .map_err(|e| BatchError::Invalid(format!("cannot read {}: {e}", csv.display())))?;
        for r in parse_rows(&text, scenario.wind.gusts.len(), &csv.display().to_string())? {
            if let Some(prev) = rows.insert(r.id, r) {
                return Err(BatchError::Invalid(format!(
                    "run {} appears in more than one shard ({})",
                    prev.id,
                    d.display()
                )));
            }
        }
        base.get_or_insert((c, scenario));
    }
    let (mut campaign, scenario) = base.expect("at least one folder");
    let missing: Vec<usize> = (0..campaign.runs)
        .filter(|i| !rows.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(BatchError::Invalid(format!(
            "{} of {} runs are missing from these shards (first: {}): merge every shard, and resume interrupted ones",
            missing.len(),
            campaign.runs,
            shown.join(", ")
        )));
    }
    campaign.shard = None;
    output::prepare_dir(out)?;
    let rows: Vec<RunRow> = rows.into_values().collect();
    write_result(out, &campaign, &scenario, &rows)
}

/// Reads a result folder's campaign and the scenario of run `id`, for an exact replay.
pub fn replay_scenario(dir: &Path, id: usize) -> Result<(Campaign, Scenario, u64), BatchError> {
    let path = dir.join("campaign.json");
    let c: Campaign = read_json(&path)?;
    if id >= c.runs {
        return Err(BatchError::Invalid(format!(
            "--run {id}: the campaign in {} has runs 0 to {}",
            dir.display(),
            c.runs - 1
        )));
    }
    let base = Scenario::from_toml_str(
        &c.scenario_toml,
        &format!("{} (scenario_toml)", path.display()),
    )
    .map_err(|e| BatchError::Invalid(e.to_string()))?;
    let seed = super::run_seed(c.seed, id);
    let (s, _) = super::sample_scenario(&base, seed);
    Ok((c, s, seed))
}
