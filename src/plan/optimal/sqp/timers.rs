//! Where an SQP solve's wall time goes, by phase, and how many QPs and restorations it took.

use std::time::Instant;

/// A phase of the SQP whose wall time is booked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// values, derivatives and QP Hessians
    Linearize,
    /// QP solves (subproblems, retries, second-order corrections)
    Qp,
    /// line-search trial points and restorations
    Search,
    /// the work done beside the linearization of a likely solution (the written plan); it
    /// overlaps `Linearize`, so the phases add up to more than the SQP's wall time
    Beside,
}

impl Phase {
    fn index(self) -> usize {
        match self {
            Phase::Linearize => 0,
            Phase::Qp => 1,
            Phase::Search => 2,
            Phase::Beside => 3,
        }
    }
}

/// Seconds per [`Phase`], QP solves and restorations of one or more SQP solves.
#[derive(Debug, Clone, Copy, Default)]
pub struct SqpTimings {
    seconds: [f64; 4],
    /// QP subproblems solved (second-order corrections, which reuse a factorization, excluded)
    pub qp_solves: usize,
    /// restorations tried (re-simulations of the states)
    pub projections: usize,
}

impl SqpTimings {
    /// The seconds booked on `phase`.
    pub fn seconds(&self, phase: Phase) -> f64 {
        self.seconds[phase.index()]
    }

    /// Books `seconds` on `phase`.
    pub fn add(&mut self, phase: Phase, seconds: f64) {
        self.seconds[phase.index()] += seconds;
    }

    /// Adds another solve's timings to these.
    pub fn accumulate(&mut self, other: &SqpTimings) {
        for (s, o) in self.seconds.iter_mut().zip(other.seconds) {
            *s += o;
        }
        self.qp_solves += other.qp_solves;
        self.projections += other.projections;
    }

    /// Runs a QP solve, booking its time on [`Phase::Qp`] and counting it.
    pub(super) fn qp_solve<T>(&mut self, f: impl FnOnce() -> T) -> T {
        let (r, seconds) = timed(f);
        self.add(Phase::Qp, seconds);
        self.qp_solves += 1;
        r
    }
}

/// f's result and the seconds it took.
pub(super) fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = Instant::now();
    let r = f();
    (r, t0.elapsed().as_secs_f64())
}
