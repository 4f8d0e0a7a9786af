//! Progress of long computations, reported to the caller: the library never prints.
//!
//! Collection, training and task runs take a [`ProgressFn`] and report to it as they go; the
//! examples turn the reports into progress bars (or plain lines when stderr is not a
//! terminal). Pass `&()` to hear nothing, as Rapier takes `&()` for no hooks and no events.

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

/// Where progress reports go. Closures `Fn(Progress) + Sync` are sinks, and `()` is the sink
/// that hears nothing. Reports come from worker threads, hence `Sync`.
///
/// ```
/// use rapier_dlo::common::progress::{Progress, ProgressFn, ProgressSink, Stage};
/// let report = Progress { stage: Stage::Runs, done: 1, total: 2, seconds_per_unit: 0.0, loss: None };
/// let count = std::sync::atomic::AtomicU64::new(0);
/// let counting = |p: Progress| { count.fetch_add(p.done, std::sync::atomic::Ordering::Relaxed); };
/// for sink in [&counting as ProgressFn<'_>, &()] {
///     sink.report(report);
/// }
/// assert_eq!(count.into_inner(), 1);
/// ```
pub trait ProgressSink: Sync {
    /// Receives one report.
    fn report(&self, progress: Progress);
}

impl<F: Fn(Progress) + Sync> ProgressSink for F {
    fn report(&self, progress: Progress) {
        self(progress)
    }
}

impl ProgressSink for () {
    fn report(&self, _: Progress) {}
}

/// How long computations take their [`ProgressSink`].
pub type ProgressFn<'a> = &'a dyn ProgressSink;
