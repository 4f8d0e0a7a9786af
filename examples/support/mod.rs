//! What the examples share: the terminal. The library never prints; it reports progress
//! through a callback and messages through the `log` facade, and this module shows both.
#![allow(dead_code)]

use indicatif::{ProgressBar, ProgressStyle};
use rapier_dlo::common::progress::{Progress, Stage};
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

impl Reporter {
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

    /// Shows one progress report; pass `&|p| reporter.report(p)` as the library's callback.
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

/// Fails (so the program exits non-zero) when any run ended in a physics failure, listing
/// them; `failures` holds each run's failure, if any.
pub fn ensure_no_failed_runs<'a>(
    failures: impl IntoIterator<Item = Option<&'a str>>,
) -> anyhow::Result<()> {
    let (mut runs, mut failed) = (0, Vec::new());
    for f in failures {
        runs += 1;
        failed.extend(f);
    }
    anyhow::ensure!(
        failed.is_empty(),
        "{} of {runs} runs failed: {}",
        failed.len(),
        failed.join("; ")
    );
    Ok(())
}

/// Fails (so the program exits non-zero) when the collection dropped episodes whose physics
/// failed; the data set, already saved, lists them in its sidecar.
pub fn ensure_no_dropped_episodes(data: &rapier_dlo::learn::Dataset) -> anyhow::Result<()> {
    let dropped = &data.meta.dropped_episodes;
    anyhow::ensure!(
        dropped.is_empty(),
        "{} of {} collection episodes were dropped (the physics failed; listed in the sidecar): {}",
        dropped.len(),
        data.meta.episodes,
        dropped
            .iter()
            .map(|d| format!("episode {}: {}", d.episode, d.reason))
            .collect::<Vec<_>>()
            .join("; ")
    );
    Ok(())
}
