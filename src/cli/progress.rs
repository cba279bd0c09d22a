//! Progress on stderr for the commands that can run past a second (compile, plan, the
//! refinement's probes, the rollouts): at a terminal, one bar redrawn in place (the stage,
//! done of total, elapsed, an estimate; indicatif, ticking on its own so that a long search
//! shows its time passing); elsewhere, one line per finished stage (`explore: 0.21 s`,
//! `rollouts: 200 in 0.52 s`); nothing with `--quiet`. Progress never changes what a command
//! computes or prints on stdout.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static QUIET: AtomicBool = AtomicBool::new(false);

/// `--quiet`: no progress at all.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// The stage being reported: its name, when it started, its total.
struct Stage {
    name: String,
    started: Instant,
    total: usize,
}

/// One command's progress. [`Reporter::update`] is what the library's progress callbacks
/// call: `(stage, done, total)`; a new stage name ends the one before.
pub struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    lines: bool,
    stage: Mutex<Option<Stage>>,
}

impl Reporter {
    /// A bar at a terminal, lines elsewhere, nothing under `--quiet`.
    pub fn new() -> Self {
        let quiet = QUIET.load(Ordering::Relaxed);
        let tty = std::io::stderr().is_terminal();
        Self::with(!quiet && tty, !quiet && !tty)
    }

    fn with(bar: bool, lines: bool) -> Self {
        let bar = bar.then(|| {
            let b = indicatif::ProgressBar::with_draw_target(
                None,
                indicatif::ProgressDrawTarget::stderr(),
            );
            let style = indicatif::ProgressStyle::with_template(
                "{prefix:>14} [{bar:30}] {pos}/{len} {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("#> ");
            b.set_style(style);
            b
        });
        Reporter {
            bar,
            lines,
            stage: Mutex::new(None),
        }
    }

    /// `done` of `total` of `stage`.
    pub fn update(&self, stage: &str, done: usize, total: usize) {
        if self.bar.is_none() && !self.lines {
            return;
        }
        let mut cur = self.stage.lock().unwrap_or_else(|e| e.into_inner());
        let new = cur.as_ref().is_none_or(|s| s.name != stage);
        if new {
            if let Some(prev) = cur.take() {
                self.line(&prev);
            }
            if let Some(b) = &self.bar {
                b.reset();
            }
        }
        let s = cur.get_or_insert_with(|| Stage {
            name: stage.to_string(),
            started: Instant::now(),
            total,
        });
        s.total = total;
        if let Some(b) = &self.bar {
            // Sized before the new stage's name is drawn.
            b.set_length(total as u64);
            b.set_position(done as u64);
            if new {
                b.set_prefix(stage.to_string());
                // Ticking from the first stage on: the elapsed time moves during a long one.
                b.enable_steady_tick(Duration::from_millis(200));
            }
        }
    }

    /// Ends the last stage (its line when not at a terminal) and clears the bar.
    pub fn finish(&self) {
        let mut cur = self.stage.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(prev) = cur.take() {
            self.line(&prev);
        }
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }

    fn line(&self, s: &Stage) {
        if self.lines {
            eprintln!("{}", stage_line(&s.name, s.total, s.started.elapsed()));
        }
    }
}

impl Default for Reporter {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for Reporter {
    fn drop(&mut self) {
        self.finish();
    }
}

/// The line of a finished stage: `explore: 0.21 s`, `rollouts: 200 in 0.52 s`.
fn stage_line(name: &str, total: usize, took: Duration) -> String {
    let s = took.as_secs_f64();
    if total > 1 {
        format!("{name}: {total} in {s:.2} s")
    } else {
        format!("{name}: {s:.2} s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_line_gives_the_count_only_when_there_are_several() {
        let t = Duration::from_millis(1234);
        assert_eq!(stage_line("explore", 1, t), "explore: 1.23 s");
        assert_eq!(stage_line("rollouts", 200, t), "rollouts: 200 in 1.23 s");
    }

    #[test]
    fn a_quiet_reporter_keeps_no_stage() {
        let r = Reporter::with(false, false);
        r.update("explore", 0, 1);
        assert!(r.stage.lock().unwrap().is_none());
        let r = Reporter::with(false, true);
        r.update("explore", 0, 1);
        r.update("preconditions", 3, 72);
        let s = r.stage.lock().unwrap();
        assert_eq!(
            s.as_ref().map(|s| (s.name.as_str(), s.total)),
            Some(("preconditions", 72))
        );
    }
}
