//! The paper's Results section as pictures and a table: `shipland report` flies the scenario with each chosen
//! controller, checks the sliding surface against the ultimate bound of the paper's Lyapunov inequality, and writes
//! seven PNG figures, `report.md` and `report.html` (the same, with the images inline).
//!
//! Every number in the report comes from the runs (through [`crate::metrics::summarize`] and [`uub_check`]); nothing
//! is copied from the paper's text.
//!
//! The figures are drawn with [`crate::plot`], the plotting layer shared with the other studies.
//!
//! - [`figures`]: the figures of the report, one file each, and their registry.
//! - [`navigation`]: the navigation figure of a landing flown with estimates.
//! - [`deck`]: the landing decision's figure (the deck's motion, the predicted windows, the decisions, the touchdown).
//! - `uub`: the check of the ultimate bound ([`uub_check`]) and its section of the report.
//! - `document`: the report's blocks ([`report_blocks`]) and `report.md` ([`to_markdown`]).
//! - `html`: `report.html` ([`to_html`]).
//! - here: flying the runs ([`fly_all`]) and writing the whole set ([`write_report_as`]).

pub mod deck;
mod document;
pub mod figures;
mod html;
pub mod navigation;
mod uub;

pub use document::{Block, report_blocks, summary_header, summary_row, to_markdown};
pub use html::{base64, to_html};
pub use uub::{BoundCheck, OBSERVER_CONVERGENCE_S, UubCheck, UubWindow, uub_blocks, uub_check};

use crate::metrics::{self, Summary};
use crate::output::{self, OutputError};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::{self, Run, SimError};
use std::path::{Path, PathBuf};

pub use crate::plot::PlotError;

/// Why a report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A run could not be set up.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// No controller was chosen.
    #[error("no controllers to report: choose at least one of smc-dob, smc, pid")]
    NoControllers,
}

/// One controller's landing and its summary.
#[derive(Debug, Clone)]
pub struct ControllerRun {
    /// The run.
    pub run: Run,
    /// Its summary figures.
    pub summary: Summary,
}

/// Flies `scenario` with each of `kinds`, in order.
pub fn fly_all(
    scenario: &Scenario,
    kinds: &[ControllerKind],
) -> Result<Vec<ControllerRun>, ReportError> {
    kinds
        .iter()
        .map(|&k| {
            let run = sim::run(scenario, k)?;
            let summary = metrics::summarize(&run, scenario.simulation.seed);
            Ok(ControllerRun { run, summary })
        })
        .collect()
}

/// The file names of the seven figures, in the report's order (those of [`figures::Figure::ALWAYS`]).
pub const FIGURE_FILES: [&str; 7] = {
    let mut files = [""; 7];
    let mut i = 0;
    while i < files.len() {
        files[i] = figures::Figure::ALWAYS[i].file();
        i += 1;
    }
    files
};

/// Size of every figure in pixels.
pub const FIGURE_SIZE_PX: (u32, u32) = (1600, 900);

/// What [`write_report`] made.
#[derive(Debug, Clone)]
pub struct Report {
    /// The runs, in the order flown.
    pub runs: Vec<ControllerRun>,
    /// The UUB checks of the sliding-mode runs.
    pub uub: Vec<UubCheck>,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// Flies the scenario with `kinds` and writes the seven figures, `report.md` and `report.html` into `dir` (made if
/// needed). Each file is written atomically; the figures are rendered before anything is written.
pub fn write_report(
    dir: &Path,
    scenario: &Scenario,
    kinds: &[ControllerKind],
) -> Result<Report, ReportError> {
    write_report_as(dir, scenario, kinds, figures::FigureFormat::Png)
}

/// [`write_report`] with the figures in `format` (`report.md` and `report.html` refer to them by their names).
pub fn write_report_as(
    dir: &Path,
    scenario: &Scenario,
    kinds: &[ControllerKind],
    format: figures::FigureFormat,
) -> Result<Report, ReportError> {
    if kinds.is_empty() {
        return Err(ReportError::NoControllers);
    }
    let runs = fly_all(scenario, kinds)?;
    let uub: Vec<UubCheck> = runs.iter().filter_map(|r| uub_check(scenario, r)).collect();
    let images = figures::render_all_as(scenario, &runs, &uub, format)?;
    let mut blocks = report_blocks(scenario, &runs, &uub, format.ext());
    for b in &mut blocks {
        if let Block::Figure(file, _) = b {
            *file = format.file_name(file);
        }
    }
    let md = to_markdown(&blocks);
    let html = to_html(
        &format!("shipland report: {}", scenario.name),
        &blocks,
        &images,
    );
    // every file is written into a temporary folder first and moved into place at the end, so that an error, a
    // signal, or a kill leaves either the whole set or none of it (a killed run's temporary folder is swept by the
    // next run into the folder)
    let guard = output::OutDir::create(dir)?;
    let staging = dir.join(format!(".report.{}.tmp", std::process::id()));
    let _staging_on_signal = output::RemoveOnSignal::new(&staging);
    let staged = (|| -> Result<Vec<(PathBuf, PathBuf)>, ReportError> {
        std::fs::create_dir(&staging).map_err(|source| output::OutputError::Folder {
            path: staging.clone(),
            source,
        })?;
        let mut moves = Vec::new();
        let texts = [
            ("report.md", md.as_bytes()),
            ("report.html", html.as_bytes()),
        ];
        for (name, bytes) in images
            .iter()
            .map(|(n, b)| (n.as_str(), b.as_slice()))
            .chain(texts)
        {
            let tmp = staging.join(name);
            std::fs::write(&tmp, bytes).map_err(|source| output::OutputError::File {
                path: dir.join(name),
                source,
            })?;
            moves.push((tmp, dir.join(name)));
        }
        Ok(moves)
    })();
    let moves = match staged {
        Ok(m) => m,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&staging);
            return Err(e);
        }
    };
    let mut files = Vec::new();
    let mut placed = Vec::new();
    for (tmp, dest) in moves {
        // a signal now removes what was already moved as well
        placed.push(output::RemoveOnSignal::new(&dest));
        if let Err(source) = output::rename_into_place(&tmp, &dest) {
            let _ = std::fs::remove_dir_all(&staging);
            for f in &files {
                let _ = std::fs::remove_file(f);
            }
            return Err(output::OutputError::File { path: dest, source }.into());
        }
        files.push(dest);
    }
    let _ = std::fs::remove_dir(&staging);
    drop(placed);
    guard.keep();
    Ok(Report { runs, uub, files })
}
