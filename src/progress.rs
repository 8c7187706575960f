//! Progress on stderr for long commands (indicatif): a bar that appears once a command has
//! run for a second, with the fraction done, a message and the time left; nothing when
//! stderr is not a terminal or with `--quiet`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

static QUIET: AtomicBool = AtomicBool::new(false);

/// `--quiet`: no progress bars for the rest of the process.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// A progress bar shown after a second.
#[derive(Debug)]
pub struct Bar {
    what: &'static str,
    start: Instant,
    bar: Option<indicatif::ProgressBar>,
}

impl Bar {
    /// A bar for `what` (its label), not shown yet.
    pub fn new(what: &'static str) -> Self {
        Bar {
            what,
            start: Instant::now(),
            bar: None,
        }
    }

    /// The fraction done (0 to 1) and a message.
    pub fn set(&mut self, fraction: f64, message: &str) {
        if QUIET.load(Ordering::Relaxed) {
            return;
        }
        if self.bar.is_none() && self.start.elapsed().as_secs_f64() > 1.0 {
            let b = indicatif::ProgressBar::with_draw_target(
                Some(1000),
                indicatif::ProgressDrawTarget::stderr(),
            );
            let template = format!(
                "{} {{bar:30}} {{percent}}% {{msg}} (eta {{eta}})",
                self.what
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
                b.set_style(style);
            }
            self.bar = Some(b);
        }
        if let Some(b) = &self.bar {
            b.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
            b.set_message(message.to_string());
        }
    }

    /// Clears the bar.
    pub fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}

/// A spinner with the elapsed time, for a command with no measure of how far it is (a build,
/// an eigen solve): shown after a second, cleared when dropped or finished.
#[derive(Debug)]
pub struct Spinner {
    bar: indicatif::ProgressBar,
}

impl Spinner {
    /// A spinner labelled `what`, drawn from a background thread once a second has passed.
    pub fn new(what: &str) -> Self {
        let bar = if QUIET.load(Ordering::Relaxed) {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr())
        };
        let (later, what) = (bar.clone(), what.to_string());
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs(1));
            if later.is_finished() {
                return;
            }
            if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} {elapsed}")
            {
                later.set_style(style);
            }
            later.set_message(what);
            later.enable_steady_tick(std::time::Duration::from_millis(120));
        });
        Spinner { bar }
    }

    /// Clears the spinner.
    pub fn finish(self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        if !self.bar.is_finished() {
            self.bar.finish_and_clear();
        }
    }
}
