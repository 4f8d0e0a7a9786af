//! Progress of long computations, reported to the caller: the library never prints.
//!
//! Collection, training and task runs take a [`ProgressFn`] and call it as they go; the
//! examples turn the reports into progress bars (or plain lines when stderr is not a
//! terminal). Pass [`NO_PROGRESS`] to hear nothing.

/// Which long computation a [`Progress`] report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Open-loop data collection; `done` and `total` count samples.
    Collecting,
    /// Offline training; `done` and `total` count epochs.
    Training,
    /// Independent runs of a study (the benchmark); `done` and `total` count runs.
    Runs,
}

/// One progress report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// What is running.
    pub stage: Stage,
    /// Units done so far.
    pub done: u64,
    /// Units in all.
    pub total: u64,
    /// Seconds of simulated time per unit (collection), for reports in simulated minutes.
    pub seconds_per_unit: f64,
    /// The latest training loss, if training.
    pub loss: Option<f64>,
}

/// Where progress reports go. It is called from worker threads, hence `Sync`.
pub type ProgressFn<'a> = &'a (dyn Fn(Progress) + Sync);

/// A [`ProgressFn`] that ignores every report.
pub const NO_PROGRESS: ProgressFn<'static> = &|_| {};
