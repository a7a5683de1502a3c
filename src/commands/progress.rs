//! The commands' [`Observer`]: a planner's progress and messages on stderr (docs/scripting.md,
//! `--quiet` and `--verbose`).
//!
//! * a spinner per planner run (`rpl plan` only) while it works, drawn only when stderr is a
//!   terminal and neither `--quiet` nor `--verbose` is given;
//! * with `--verbose`, the optimal planner's setup and one table row per SQP iteration;
//! * unless `--quiet`, the planners' messages: a warning once per command run, and why a plan
//!   did not converge.

use std::io::IsTerminal;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::config::Verbosity;
use crate::plan::{Iteration, Message, Observer, PlannerKind, SolveSetup};

/// Prints what the planners report, as the command's verbosity asks.
pub struct Console {
    verbosity: Verbosity,
    /// draw a spinner for each planner run
    spinners: bool,
    /// the bar the messages are printed above: the running planner's spinner, or the caller's
    bar: Mutex<Option<ProgressBar>>,
    /// the warnings printed so far
    warned: Mutex<Vec<String>>,
}

impl Console {
    /// For `rpl plan`: a spinner while each planner runs.
    pub fn new(verbosity: Verbosity) -> Console {
        let spinners = verbosity == Verbosity::Normal && std::io::stderr().is_terminal();
        Console { verbosity, spinners, bar: Mutex::new(None), warned: Mutex::new(Vec::new()) }
    }

    /// For planner runs under the caller's own progress bar (`rpl sweep`): no spinners, and
    /// the messages are printed above `bar`.
    pub fn under(bar: ProgressBar, verbosity: Verbosity) -> Console {
        Console {
            verbosity,
            spinners: false,
            bar: Mutex::new(Some(bar)),
            warned: Mutex::new(Vec::new()),
        }
    }

    /// Prints `line` on stderr, above the bar when one is drawn.
    fn print(&self, line: &str) {
        match lock(&self.bar).as_ref() {
            Some(bar) => bar.suspend(|| note!("{line}")),
            None => note!("{line}"),
        }
    }
}

/// The value behind `m`, also when a thread panicked holding it (the value is only a bar or a
/// list of printed lines, always whole).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl Observer for Console {
    fn started(&self, planner: PlannerKind) {
        if !self.spinners {
            return;
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template(&format!("{{spinner}} {planner}: {{msg}} [{{elapsed}}]"))
        {
            bar.set_style(style);
        }
        *lock(&self.bar) = Some(bar);
    }

    fn solve_started(&self, planner: PlannerKind, s: &SolveSetup) {
        if self.verbosity == Verbosity::Verbose {
            self.print(&format!(
                "{planner}: {} intervals x {} LGR points, tolerance {:.1e}",
                s.intervals, s.degree, s.tolerance
            ));
            self.print(&format!(
                "{:>5} {:>16} {:>11} {:>11} {:>11} {:>8} {:>16}",
                "iter", "objective", "primal", "dual", "compl", "step", "merit"
            ));
        }
    }

    fn iteration(&self, _planner: PlannerKind, r: &Iteration) {
        if self.verbosity == Verbosity::Verbose {
            self.print(&format!(
                "{:>5} {:>16.10} {:>11.3e} {:>11.3e} {:>11.3e} {:>8.4} {:>16.10}{}",
                r.iter,
                r.objective,
                r.primal,
                r.dual,
                r.complementarity,
                r.step,
                r.merit,
                notes(r)
            ));
        }
        if self.spinners
            && let Some(bar) = lock(&self.bar).as_ref()
        {
            bar.set_message(format!(
                "SQP iteration {}  J = {:.8}  KKT = {:.2e}",
                r.iter, r.objective, r.kkt
            ));
            bar.tick();
        }
    }

    fn message(&self, planner: PlannerKind, message: &Message<'_>) {
        if self.verbosity == Verbosity::Quiet {
            return;
        }
        match *message {
            Message::Warning(text) => {
                let mut warned = lock(&self.warned);
                if !warned.iter().any(|w| w == text) {
                    warned.push(text.to_string());
                    drop(warned);
                    self.print(&format!("warning: {text}"));
                }
            }
            Message::Unconverged { status, reason } => {
                self.print(&format!("{planner}: {status}: {reason}"))
            }
        }
    }

    fn finished(&self, _planner: PlannerKind) {
        if self.spinners
            && let Some(bar) = lock(&self.bar).take()
        {
            bar.finish_and_clear();
        }
    }
}

/// The `--verbose` row's notes on how its step was taken (docs/planners.md, the SQP's
/// iteration table).
fn notes(r: &Iteration) -> String {
    [
        (r.restored, " restored"),
        (r.corrected, " corrected"),
        (r.relaxed, " relaxed"),
        (r.returned, " back"),
        (r.elastic, " elastic"),
    ]
    .iter()
    .filter(|(on, _)| *on)
    .map(|(_, note)| *note)
    .collect()
}
