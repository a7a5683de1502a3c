//! What the SQP reports: its status, one row of the iteration table per iteration, and the
//! result of a solve.

use super::termination::Kkt;
use super::timers::SqpTimings;
use crate::plan::optimal::nlp::Values;

/// How the SQP ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SqpStatus {
    Converged,
    MaxIterations,
    Infeasible,
    NumericalError,
}

impl SqpStatus {
    /// The summary.csv status word.
    pub fn word(self) -> &'static str {
        match self {
            SqpStatus::Converged => "converged",
            SqpStatus::MaxIterations => "max_iterations",
            SqpStatus::Infeasible => "infeasible",
            SqpStatus::NumericalError => "numerical_error",
        }
    }
}

/// One row of the iteration table.
#[derive(Debug, Clone, Copy)]
pub struct IterInfo {
    pub iter: usize,
    /// the last step re-simulated the states (feasibility restoration)
    pub restored: bool,
    /// the last step took a second-order correction
    pub corrected: bool,
    /// the last step was the watchdog's relaxed step (taken without the merit test)
    pub relaxed: bool,
    /// the iterate is the one before a relaxed step: the watchdog went back to it
    pub returned: bool,
    pub objective: f64,
    pub kkt: Kkt,
    /// step length α of the last step (0 before the first)
    pub step: f64,
    pub merit: f64,
    pub elastic: bool,
    pub qp_iterations: u32,
}

/// The result: the last iterate (always returned), its status and figures.
#[derive(Debug, Clone)]
pub struct SqpResult {
    pub timings: SqpTimings,
    pub x: Vec<f64>,
    /// the multipliers of the last QP (equalities, inequalities), for a warm start
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub status: SqpStatus,
    pub iterations: usize,
    pub kkt: Kkt,
    pub values: Values,
    /// why the solve did not converge, for the user
    pub reason: Option<String>,
}
