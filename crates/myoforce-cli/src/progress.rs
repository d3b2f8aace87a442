//! Progress of a long trial (`run`, `demo`, `inverse-dynamics`) on stderr: a bar on a
//! terminal, and when stderr is not a terminal a line at every tenth of the frames and at
//! least every 10 s. Trials of fewer than [`PROGRESS_FRAMES`] frames show nothing (they take
//! seconds at most). Warnings printed while a bar is shown go through it ([`eprint_line`]).

use indicatif::{ProgressBar, ProgressStyle};
use myoforce_trial::{FrameData, FrameSink, TrialError, TrialInfo};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Trials of at least this many frames show their progress.
pub const PROGRESS_FRAMES: usize = 20_000;

/// The longest time between two progress lines when stderr is not a terminal.
const LINE_EVERY: Duration = Duration::from_secs(10);

/// The bar being shown, through which warnings are printed.
static BAR: Mutex<Option<ProgressBar>> = Mutex::new(None);

/// Prints a line on stderr, through the progress bar while one is shown.
pub fn eprint_line(line: &str) {
    match BAR.lock().ok().as_deref().and_then(|b| b.as_ref()) {
        Some(bar) => bar.println(line),
        None => eprintln!("{line}"),
    }
}

/// A sink showing how many of a trial's frames are done.
pub struct Progress {
    total: usize,
    done: usize,
    /// where stderr is not a terminal: when the last line was printed, the tenths printed
    lines: Option<(Instant, usize)>,
    /// on a terminal: the bar (also in [`BAR`])
    bar: Option<ProgressBar>,
    started: Instant,
}

impl Progress {
    pub fn new() -> Self {
        Progress {
            total: 0,
            done: 0,
            lines: None,
            bar: None,
            started: Instant::now(),
        }
    }

    fn line(&self) {
        let s = self.started.elapsed().as_secs_f64();
        eprintln!(
            "frame {} of {} ({} %), {s:.0} s",
            self.done,
            self.total,
            self.done * 100 / self.total.max(1)
        );
    }

    fn clear_bar(&mut self) {
        self.bar = None;
        if let Ok(mut b) = BAR.lock() {
            if let Some(bar) = b.take() {
                bar.finish_and_clear();
            }
        }
    }
}

impl FrameSink for Progress {
    fn begin(&mut self, trial: &TrialInfo) -> Result<(), TrialError> {
        self.clear_bar();
        (self.total, self.done) = (trial.times.len(), 0);
        self.started = Instant::now();
        self.lines = None;
        if self.total < PROGRESS_FRAMES {
            return Ok(());
        }
        if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(self.total as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} frames, {elapsed} (about {eta} left)",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            if let Ok(mut b) = BAR.lock() {
                *b = Some(bar.clone());
            }
            self.bar = Some(bar);
        } else {
            self.lines = Some((Instant::now(), 0));
        }
        Ok(())
    }

    fn frame(&mut self, _trial: &TrialInfo, _frame: &FrameData) -> Result<(), TrialError> {
        self.done += 1;
        if self.total < PROGRESS_FRAMES {
            return Ok(());
        }
        if let Some((last, tenths)) = self.lines {
            let now_tenths = self.done * 10 / self.total;
            if now_tenths > tenths || last.elapsed() >= LINE_EVERY {
                self.line();
                self.lines = Some((Instant::now(), now_tenths));
            }
        } else if let Some(bar) = &self.bar {
            // indicatif redraws at most 20 times a second
            bar.set_position(self.done as u64);
        }
        Ok(())
    }

    fn finish(&mut self, _trial: &TrialInfo) -> Result<(), TrialError> {
        self.clear_bar();
        Ok(())
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        // a run that failed midway leaves no bar behind
        self.clear_bar();
    }
}
