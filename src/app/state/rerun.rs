//! The re-run: the request the draft makes ([`AppState::make_request`]), the worker's [`compute`], and the answer
//! taken in ([`AppState::accept`]).

use super::{AppState, Jump, RunView};
use crate::scenario::{ControllerKind, FieldError, Scenario};

/// Why a re-run gave no new run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RerunError {
    /// The edited scenario is invalid: the same messages as the command line's.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<FieldError>),
    /// The simulation failed.
    #[error("simulation: {0}")]
    Sim(String),
}

/// A re-run asked of the worker.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// Increasing id: the newest answer wins.
    pub id: u64,
    /// The scenario to fly (its controller kind flies the main run).
    pub scenario: Scenario,
    /// A second controller to fly for comparison.
    pub compare: Option<ControllerKind>,
}

/// The worker's answer.
#[derive(Debug)]
pub struct RunResponse {
    /// The request's id.
    pub id: u64,
    /// The main run and the comparison run.
    pub result: Result<(RunView, Option<RunView>), RerunError>,
}

/// The re-run: validates the scenario (the command line's messages), flies it with its controller and, if asked,
/// with a second controller. A pure function of the request; the worker thread calls it.
pub fn compute(req: &RunRequest) -> RunResponse {
    let result = (|| {
        req.scenario.validate().map_err(RerunError::Invalid)?;
        let main = RunView::fly(&req.scenario, req.scenario.controller.kind)?;
        let compare = match req.compare {
            Some(kind) => Some(RunView::fly(&req.scenario, kind)?),
            None => None,
        };
        Ok((main, compare))
    })();
    RunResponse { id: req.id, result }
}

impl AppState {
    /// A request to fly the draft, or its validation problems (then nothing is sent and the shown run stays).
    pub fn make_request(&mut self) -> Result<RunRequest, Vec<FieldError>> {
        self.draft_changed();
        self.dirty = false;
        if !self.draft_errors.is_empty() {
            return Err(self.draft_errors.clone());
        }
        let id = self.next_id;
        self.next_id += 1;
        self.pending = Some(id);
        Ok(RunRequest {
            id,
            scenario: self.draft.clone(),
            compare: self.compare_kind,
        })
    }

    /// Takes the worker's answer: a newer run replaces the shown one (the time cursor stays where it was, within
    /// the new run; on the first run it goes to the touchdown); an older answer is dropped. The replaced run
    /// becomes [`AppState::before`] when the new one flew another scenario.
    pub fn accept(&mut self, resp: RunResponse) {
        if resp.id < self.shown_id {
            return;
        }
        if self.pending == Some(resp.id) {
            self.pending = None;
        }
        match resp.result {
            Ok((main, compare)) => {
                let first = self.shown.is_none();
                self.status = format!(
                    "{} with {}: {} ({:.2} s to compute)",
                    main.scenario.name,
                    main.run.controller,
                    main.summary.outcome.name(),
                    main.compute_s
                );
                self.shown_id = resp.id;
                // a run of an edited scenario keeps the one it replaces as "before"; a re-run of the same scenario
                // (another comparison controller) keeps the older "before"
                if let Some(old) = self.shown.take()
                    && old.scenario != main.scenario
                {
                    self.before = Some(old);
                }
                self.shown = Some(main);
                self.compare = compare;
                if first {
                    self.jump(Jump::Touchdown);
                } else {
                    self.set_time(self.playback.t_s);
                }
            }
            Err(e) => {
                self.status = format!("re-run failed: {e}");
                if let RerunError::Invalid(errors) = e {
                    self.draft_errors = errors;
                }
            }
        }
    }

    /// Flies the draft on this thread and shows the result (the tests' re-run; the app uses the worker).
    pub fn rerun_blocking(&mut self) -> Result<(), RerunError> {
        let req = self.make_request().map_err(RerunError::Invalid)?;
        let resp = compute(&req);
        let err = resp.result.as_ref().err().cloned();
        self.accept(resp);
        match err {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The id of the request whose run is shown (0 before any).
    pub fn shown_id(&self) -> u64 {
        self.shown_id
    }
}
