//! The terminal of the command-line tools (the `dlo` binary and the examples): the library
//! never prints; it reports progress through a callback and messages through the `log` facade,
//! and this module shows both, and turns failed runs and dropped episodes into a non-zero exit.
//! Only with the `cli` feature (indicatif); nothing else in the harness uses it.

use indicatif::{ProgressBar, ProgressStyle};
use rapier_dlo::common::progress::{Progress, ProgressSink, Stage};
use rapier_dlo::sim::RunOptions;
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Sends `log` records of level info and above to stderr.
pub fn init_logging() {
    struct Stderr;
    impl log::Log for Stderr {
        fn enabled(&self, m: &log::Metadata) -> bool {
            m.level() <= log::Level::Info
        }
        fn log(&self, r: &log::Record) {
            if self.enabled(r.metadata()) {
                eprintln!("{}", r.args());
            }
        }
        fn flush(&self) {}
    }
    static LOGGER: Stderr = Stderr;
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
}

/// Progress on stderr: a bar on a terminal, otherwise a plain line every 10% or 10 s.
pub struct Reporter {
    state: Mutex<State>,
    terminal: bool,
}

struct State {
    stage: Option<Stage>,
    bar: Option<ProgressBar>,
    last_line: Instant,
    last_tenth: u64,
}

impl Default for Reporter {
    fn default() -> Self {
        Self::new()
    }
}

impl Reporter {
    /// A reporter on stderr; also sends `log` records there ([`init_logging`]).
    pub fn new() -> Self {
        init_logging();
        Reporter {
            state: Mutex::new(State {
                stage: None,
                bar: None,
                last_line: Instant::now(),
                last_tenth: 0,
            }),
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// Run options that report here, with no setup of the app's own.
    pub fn options(&self) -> RunOptions<'_> {
        RunOptions {
            progress: self,
            ..RunOptions::default()
        }
    }

    /// Shows one progress report; `&reporter` is itself the library's progress callback.
    pub fn report(&self, p: Progress) {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if s.stage != Some(p.stage) {
            if let Some(bar) = s.bar.take() {
                bar.finish_and_clear();
            }
            s.stage = Some(p.stage);
            s.last_tenth = 0;
            s.last_line = Instant::now();
            if self.terminal {
                let bar = ProgressBar::new(p.total);
                bar.set_style(
                    ProgressStyle::with_template(match p.stage {
                        Stage::Collecting => "collecting {bar:40} {msg} eta {eta}",
                        Stage::Training => "training {bar:40} epoch {pos}/{len} {msg} eta {eta}",
                        Stage::Runs => "running {bar:40} {pos}/{len} runs eta {eta}",
                    })
                    .expect("valid template"),
                );
                s.bar = Some(bar);
            }
        }
        let text = describe(&p);
        if let Some(bar) = &s.bar {
            bar.set_position(p.done);
            bar.set_message(text);
            if p.done >= p.total {
                bar.finish_and_clear();
                s.bar = None;
                s.stage = None;
            }
            return;
        }
        let tenth = 10 * p.done / p.total.max(1);
        if tenth > s.last_tenth || s.last_line.elapsed() >= Duration::from_secs(10) {
            s.last_tenth = tenth;
            s.last_line = Instant::now();
            eprintln!("{text} ({}%)", 100 * p.done / p.total.max(1));
        }
        if p.done >= p.total {
            s.stage = None;
        }
    }
}

impl ProgressSink for Reporter {
    fn report(&self, progress: Progress) {
        Reporter::report(self, progress)
    }
}

fn describe(p: &Progress) -> String {
    match p.stage {
        Stage::Collecting => format!(
            "collecting: {:.1} of {:.1} simulated min",
            p.done as f64 * p.seconds_per_unit / 60.0,
            p.total as f64 * p.seconds_per_unit / 60.0
        ),
        Stage::Training => format!(
            "training: epoch {}/{}, loss {:.4}",
            p.done,
            p.total,
            p.loss.unwrap_or(f64::NAN)
        ),
        Stage::Runs => format!("runs: {} of {}", p.done, p.total),
    }
}

/// Why a tool exits non-zero after its runs completed and their outputs were written.
#[derive(Debug, thiserror::Error)]
pub enum RunsFailed {
    /// Runs whose physics failed (a weld pulled open, a blow-up), each with its failure.
    #[error("{} of {runs} runs failed: {}", .failed.len(), .failed.join("; "))]
    Runs {
        /// How many runs there were.
        runs: usize,
        /// The failed runs' failures.
        failed: Vec<String>,
    },
    /// Collection episodes dropped because their physics failed (listed in the sidecar too).
    #[error(
        "{} of {episodes} collection episodes were dropped (the physics failed; listed in the \
         sidecar): {}", .dropped.len(), .dropped.join("; ")
    )]
    Episodes {
        /// How many episodes the collection ran.
        episodes: usize,
        /// Each dropped episode, as `episode K: reason`.
        dropped: Vec<String>,
    },
}

/// Fails when any run ended in a physics failure, listing them; `failures` holds each run's
/// failure, if any.
pub fn ensure_no_failed_runs<'a>(
    failures: impl IntoIterator<Item = Option<&'a str>>,
) -> Result<(), RunsFailed> {
    let (mut runs, mut failed) = (0, Vec::new());
    for f in failures {
        runs += 1;
        failed.extend(f.map(str::to_string));
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(RunsFailed::Runs { runs, failed })
    }
}

/// Fails when the collection dropped episodes whose physics failed; the data set, already
/// saved, lists them in its sidecar.
pub fn ensure_no_dropped_episodes(data: &rapier_dlo::learn::Dataset) -> Result<(), RunsFailed> {
    let dropped = &data.meta.dropped_episodes;
    if dropped.is_empty() {
        return Ok(());
    }
    Err(RunsFailed::Episodes {
        episodes: data.meta.episodes,
        dropped: dropped
            .iter()
            .map(|d| format!("episode {}: {}", d.episode, d.reason))
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_runs_are_counted_and_listed() {
        assert!(ensure_no_failed_runs([None, None]).is_ok());
        let e = ensure_no_failed_runs([None, Some("weld gap 3 mm at step 40"), None]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "1 of 3 runs failed: weld gap 3 mm at step 40"
        );
    }
}
