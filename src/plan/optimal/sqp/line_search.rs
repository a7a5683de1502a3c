//! The backtracking (Armijo) line search on the ℓ1 merit ([`super::merit`]), with a
//! second-order correction of the full step and a feasibility restoration (the states
//! re-simulated under the trial control, [`Nlp::project`]). A *relaxed* search (the watchdog's,
//! [`super::driver::Watchdog`]) takes the restored full step without the merit test when the
//! plain one and its correction fail, provided it lowers the objective.

use std::time::Instant;

use super::merit::Merit;
use super::settings::LINE_SEARCH_TRIALS;
use super::subproblem::qp_linear;
use super::termination::primal;
use super::timers::{Phase, SqpTimings, timed};
use crate::plan::optimal::nlp::{Linearization, Nlp, Values};
use crate::qp::{QpSolver, QpStatus, QpStructure};

/// The values at x, None when the model cannot be evaluated there.
pub(super) fn values_at<N: Nlp>(nlp: &N, x: &[f64]) -> Option<Values> {
    let mut v = Values::default();
    nlp.values(x, &mut v).then_some(v)
}

/// A trial point accepted by the line search.
pub(super) struct Accepted {
    pub(super) x: Vec<f64>,
    /// its largest constraint violation
    pub(super) primal: f64,
    pub(super) alpha: f64,
    /// the states were re-simulated (restoration)
    pub(super) restored: bool,
    /// the second-order correction was taken
    pub(super) corrected: bool,
    /// the restored full step of a relaxed search, taken without the merit test
    pub(super) relaxed: bool,
}

/// A line search from x along the QP step p.
pub(super) struct LineSearch<'a, N> {
    pub(super) nlp: &'a N,
    /// the QP structure (for the second-order correction's right-hand sides)
    pub(super) s: &'a QpStructure,
    pub(super) lin: &'a Linearization,
    pub(super) x: &'a [f64],
    pub(super) p: &'a [f64],
    pub(super) merit: Merit,
    /// the ρ of the step's QP (the correction solves the same QP)
    pub(super) rho: f64,
    /// an elastic step takes no correction
    pub(super) elastic: bool,
    /// the restored full step is taken whatever its merit if it lowers the objective, when the
    /// plain full step and its correction are refused (the watchdog's relaxed step)
    pub(super) relaxed: bool,
}

/// What one trial of the plain point and its correction found, and the seconds spent on values
/// and on the QP.
type Trial = (Option<(Vec<f64>, f64)>, bool, f64, f64);

impl<N: Nlp + Sync> LineSearch<'_, N> {
    /// Halves α from 1 until a trial is accepted (at most [`LINE_SEARCH_TRIALS`] times).
    ///
    /// With `speculate` (after a restored step the next trials are usually restored too) the
    /// restoration, a sequential re-simulation, runs on one core while the plain trial and
    /// its correction run on the other. The decisions are those of trying them in turn.
    pub(super) fn run(
        &self,
        qp: &mut QpSolver,
        speculate: bool,
        timers: &mut SqpTimings,
    ) -> Option<Accepted> {
        let mut alpha = 1.0;
        for _ in 0..LINE_SEARCH_TRIALS {
            let trial: Vec<f64> = self.x.iter().zip(self.p).map(|(x, p)| x + alpha * p).collect();
            let t0 = Instant::now();
            let ((found, soc, t_search, t_qp), speculative) = if speculate {
                let (a, b) = rayon::join(
                    || self.plain_then_corrected(qp, &trial, alpha),
                    || self.restore(&trial),
                );
                (a, Some(b))
            } else {
                (self.plain_then_corrected(qp, &trial, alpha), None)
            };
            let restored_trial = match found {
                Some(_) => None,
                None => Some(speculative.unwrap_or_else(|| self.restore(&trial))),
            };
            // the restoration's time (beside the trial when speculative) is the search's
            timers.add(Phase::Qp, t_qp);
            timers.add(Phase::Search, (t0.elapsed().as_secs_f64() - t_qp).max(t_search));
            timers.projections += usize::from(speculate || restored_trial.is_some());
            if let Some((x, primal)) = found {
                let (restored, relaxed) = (false, false);
                return Some(Accepted { x, primal, alpha, restored, corrected: soc, relaxed });
            }
            if let Some((x, v)) = restored_trial.flatten() {
                // the relaxed step: the restored full step, if it lowers the objective
                let relaxed = self.relaxed && alpha == 1.0 && v.f < self.lin.values.f;
                if relaxed || self.merit.accepts(&v, alpha) {
                    let primal = primal(&v);
                    return Some(Accepted {
                        x,
                        primal,
                        alpha,
                        restored: true,
                        corrected: false,
                        relaxed,
                    });
                }
            }
            alpha *= 0.5;
        }
        None
    }

    /// The plain trial, then (full step only) the second-order correction: the same QP with
    /// the constraints' values at the trial point, c(x + p) − A p, which counters the Maratos
    /// effect. Returns the accepted point and its primal violation, whether it is the corrected
    /// one, and the seconds spent on values and on the QP.
    fn plain_then_corrected(&self, qp: &mut QpSolver, trial: &[f64], alpha: f64) -> Trial {
        let ok = |v: &Values| self.merit.accepts(v, alpha);
        let (vt, mut t_search) = timed(|| values_at(self.nlp, trial));
        if let Some(v) = vt.as_ref().filter(|v| ok(v)) {
            return (Some((trial.to_vec(), primal(v))), false, t_search, 0.0);
        }
        let mut t_qp = 0.0;
        if alpha == 1.0
            && !self.elastic
            && let Some(vt) = vt
        {
            let (s, lin, p) = (self.s, self.lin, self.p);
            let mut beq = vt.c_eq.clone();
            for ((&r, &c), &v) in s.eq_rows.iter().zip(&s.eq_cols).zip(&lin.a_eq) {
                beq[r] -= v * p[c];
            }
            let mut bin = vt.c_in.clone();
            for ((&r, &c), &v) in s.in_rows.iter().zip(&s.in_cols).zip(&lin.a_in) {
                bin[r] -= v * p[c];
            }
            beq.iter_mut().for_each(|v| *v = -*v);
            bin.iter_mut().for_each(|v| *v = -*v);
            let c_hat: Vec<f64> = beq.iter().map(|v| -v).collect();
            let qq = qp_linear(s, lin, self.rho, &c_hat);
            // the step's QP (P and A) was the last one `qp` solved
            let soc;
            (soc, t_qp) = timed(|| qp.resolve(&qq, &beq, &bin));
            if matches!(soc.status, QpStatus::Solved | QpStatus::AlmostSolved) {
                let t2: Vec<f64> = self.x.iter().zip(&soc.x).map(|(x, p)| x + p).collect();
                let (good, t) =
                    timed(|| values_at(self.nlp, &t2).filter(|v| ok(v)).map(|v| primal(&v)));
                t_search += t;
                if let Some(pr) = good {
                    return (Some((t2, pr)), true, t_search, t_qp);
                }
            }
        }
        (None, false, t_search, t_qp)
    }

    /// Restoration: the trial's control step kept, its states re-simulated; the point and its
    /// values (None when either cannot be had).
    fn restore(&self, trial: &[f64]) -> Option<(Vec<f64>, Values)> {
        let proj = self.nlp.project(trial)?;
        let v = values_at(self.nlp, &proj)?;
        Some((proj, v))
    }
}
