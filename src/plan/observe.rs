//! What a planner reports while it works. The library prints nothing: a planner hands its
//! progress and its messages to the [`Observer`] of its [`PlanOptions`](super::PlanOptions), and
//! whoever drives it decides what to show (the commands draw a progress bar on a terminal and
//! print the `--verbose` iteration table, docs/scripting.md).
//!
//! A run of [`run_planner`](super::run::run_planner) reports, in order: [`Observer::started`],
//! then whatever the planner reports, then [`Observer::finished`]. Planners may run on several
//! threads at once (a sweep), so an observer is `Send + Sync`.

use super::PlannerKind;
use crate::trajectory::Status;

/// The size and tolerance of an optimal solve, reported before its first iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveSetup {
    /// collocation intervals N
    pub intervals: usize,
    /// LGR points per interval
    pub degree: usize,
    /// the unscaled KKT tolerance
    pub tolerance: f64,
}

/// The figures of one SQP iteration (docs/planners.md, the SQP and its termination).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    /// the iteration number, 0 for the starting point
    pub iter: usize,
    /// J at the iterate
    pub objective: f64,
    /// primal infeasibility
    pub primal: f64,
    /// dual infeasibility (stationarity of the Lagrangian)
    pub dual: f64,
    /// complementarity
    pub complementarity: f64,
    /// the line-search step taken
    pub step: f64,
    /// the ℓ1 merit function at the iterate
    pub merit: f64,
    /// the QP was solved in elastic mode
    pub elastic: bool,
    /// the step re-simulated the states under its control (feasibility restoration)
    pub restored: bool,
    /// the step took a second-order correction
    pub corrected: bool,
    /// the step was the watchdog's relaxed step, taken without the merit test
    pub relaxed: bool,
    /// the watchdog went back to this iterate, the one before a relaxed step that failed
    pub returned: bool,
    /// the KKT residual the termination test compares with the tolerance
    pub kkt: f64,
}

/// Something a planner tells the user.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message<'a> {
    /// a setting that makes the plan other than the user may expect
    Warning(&'a str),
    /// why a plan ended without converging, with its status
    Unconverged { status: Status, reason: &'a str },
}

/// Receives a planner's progress. Every method does nothing by default.
pub trait Observer: Send + Sync {
    /// `planner` starts on a problem.
    fn started(&self, _planner: PlannerKind) {}

    /// An optimal solve is set up; its iterations follow.
    fn solve_started(&self, _planner: PlannerKind, _setup: &SolveSetup) {}

    /// One SQP iteration is done.
    fn iteration(&self, _planner: PlannerKind, _row: &Iteration) {}

    /// `planner` has something to tell the user.
    fn message(&self, _planner: PlannerKind, _message: &Message<'_>) {}

    /// `planner` is done, whatever the outcome.
    fn finished(&self, _planner: PlannerKind) {}
}

/// The observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}
