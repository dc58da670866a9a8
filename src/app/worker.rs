//! The simulation thread: re-run requests in through a channel, finished runs out through another. When several
//! requests are waiting, only the newest is flown. The UI thread never waits on it: it sends, then polls for answers
//! each frame, and the worker wakes the event loop when an answer is ready.

use super::state::{RerunError, RunRequest, RunResponse, compute};
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::thread::JoinHandle;

/// The simulation thread and its two channels.
pub struct Worker {
    requests: Option<Sender<RunRequest>>,
    responses: Receiver<RunResponse>,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the thread; `wake` is called (on the worker's thread) after each answer is sent.
    pub fn spawn(wake: impl Fn() + Send + 'static) -> Worker {
        let (req_tx, req_rx) = mpsc::channel::<RunRequest>();
        let (resp_tx, resp_rx) = mpsc::channel::<RunResponse>();
        let thread = std::thread::Builder::new()
            .name("shipland-sim".into())
            .spawn(move || {
                while let Ok(mut req) = req_rx.recv() {
                    // latest request wins
                    loop {
                        match req_rx.try_recv() {
                            Ok(newer) => req = newer,
                            Err(TryRecvError::Empty) => break,
                            Err(TryRecvError::Disconnected) => return,
                        }
                    }
                    let id = req.id;
                    let resp =
                        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| compute(&req)))
                            .unwrap_or_else(|_| RunResponse {
                                id,
                                result: Err(RerunError::Sim("the simulation panicked".into())),
                            });
                    if resp_tx.send(resp).is_err() {
                        return;
                    }
                    wake();
                }
            })
            .ok();
        Worker {
            requests: Some(req_tx),
            responses: resp_rx,
            thread,
        }
    }

    /// Queues a request (never blocks).
    pub fn submit(&self, req: RunRequest) {
        if let Some(tx) = &self.requests {
            let _ = tx.send(req);
        }
    }

    /// An answer, if one is ready (never blocks).
    pub fn try_recv(&self) -> Option<RunResponse> {
        self.responses.try_recv().ok()
    }

    /// Waits for the next answer (tests and `--exit-after-frames` start-up only).
    pub fn recv_blocking(&self) -> Option<RunResponse> {
        self.responses.recv().ok()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // closing the request channel ends the thread after its current run
        self.requests = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
