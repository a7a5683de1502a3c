//! Elastic mode. When a linearization is infeasible the iteration switches to the elastic QP:
//! nonnegative slacks v on every inequality, A_in p − v ≤ −c_in, −v ≤ 0, and ρ_el Σ v added to
//! the model (ρ_el the merit weight, fixed once elastic mode starts): its step decreases the ℓ1
//! infeasibility. If the elastic problem becomes stationary while a constraint is still
//! violated, the weight is raised tenfold (at most [`ELASTIC_RAISES`] times), and then the
//! bounds cannot all be met: status `infeasible`, naming the worst constraint.

use super::driver::Sqp;
use super::merit::violation;
use super::settings::ELASTIC_RAISES;
use super::subproblem::{Step, qp_linear};
use super::termination::primal;
use crate::plan::optimal::nlp::{Nlp, Values};
use crate::qp::{QpSolver, QpStructure};

/// The elastic QP's structure: the inequality rows get slacks v ≥ 0 (rows −v ≤ 0 appended).
fn elastic_structure(s: &QpStructure) -> QpStructure {
    let mut e = s.clone();
    let n = s.n;
    e.n = n + s.m_in;
    for r in 0..s.m_in {
        e.in_rows.push(r);
        e.in_cols.push(n + r);
    }
    for r in 0..s.m_in {
        e.in_rows.push(s.m_in + r);
        e.in_cols.push(n + r);
    }
    e.m_in = 2 * s.m_in;
    e
}

/// The state of elastic mode across iterations.
#[derive(Default)]
pub(super) struct Elastic {
    /// the elastic QP's solver, built when elastic mode first starts
    pub(super) qp: Option<QpSolver>,
    /// the elastic weight, raised only when the violation stalls at it (raising it at every
    /// elastic iteration makes the merit and the QP's linear cost explode until the QP fails)
    rho: Option<f64>,
    raises: usize,
    /// consecutive elastic iterations whose violation did not decrease
    stall: usize,
}

/// Elastic mode's state at one iterate, to go back to ([`Elastic::mark`], [`Elastic::reset`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct ElasticMark {
    started: bool,
    rho: Option<f64>,
    raises: usize,
    stall: usize,
}

impl Elastic {
    /// The state to go back to.
    pub(super) fn mark(&self) -> ElasticMark {
        let Elastic { qp, rho, raises, stall } = self;
        ElasticMark { started: qp.is_some(), rho: *rho, raises: *raises, stall: *stall }
    }

    /// Back to a marked state (the elastic QP's solver is dropped if elastic mode had not
    /// started there).
    pub(super) fn reset(&mut self, mark: ElasticMark) {
        if !mark.started {
            self.qp = None;
        }
        (self.rho, self.raises, self.stall) = (mark.rho, mark.raises, mark.stall);
    }

    /// After an elastic step from a violation `viol_before` (step length α, largest component
    /// `pmax`) to an iterate with values `v`: whether the elastic iterations have stalled for
    /// good (the weight was raised as often as it may be).
    pub(super) fn stalled(
        &mut self,
        viol_before: f64,
        v: &Values,
        pmax: f64,
        alpha: f64,
        tol: f64,
    ) -> bool {
        // stationary in the elastic problem but still violated: the bounds cannot all hold
        let viol = violation(v);
        if primal(v) > tol && (viol_before - viol) <= 1e-6 * viol_before.max(1e-12) {
            self.stall += 1;
        } else {
            self.stall = 0;
        }
        let stalled = self.stall >= 3 || (pmax * alpha <= 1e-10 && primal(v) > tol);
        if stalled && self.raises < ELASTIC_RAISES {
            self.rho = self.rho.map(|w| 10.0 * w);
            self.raises += 1;
            self.stall = 0;
            return false;
        }
        stalled
    }
}

impl<N: Nlp + Sync> Sqp<'_, N> {
    /// Replaces an infeasible step by the elastic QP's (the same P and ρ), and raises the merit
    /// weight to the elastic weight.
    pub(super) fn elastic_step(&mut self, step: &mut Step, b_eq: &[f64], b_in: &[f64]) {
        let m_in = self.s.m_in;
        let rho_el = *self.elastic.rho.get_or_insert(self.nu.max(1.0) * 10.0);
        let Sqp { elastic, s, lin, timers, .. } = &mut *self;
        let eqp = elastic.qp.get_or_insert_with(|| QpSolver::new(&elastic_structure(s)));
        let mut q = qp_linear(s, lin, step.rho, &lin.values.c_eq);
        q.extend(std::iter::repeat_n(rho_el, m_in));
        let mut ain = lin.a_in.clone();
        ain.extend(std::iter::repeat_n(-1.0, m_in));
        ain.extend(std::iter::repeat_n(-1.0, m_in));
        let mut bin = b_in.to_vec();
        bin.extend(std::iter::repeat_n(0.0, m_in));
        let mut sol = timers.qp_solve(|| eqp.solve(&step.p, &q, &lin.a_eq, b_eq, &ain, &bin));
        sol.x.truncate(s.n);
        sol.z.truncate(m_in);
        step.sol = sol;
        step.elastic = true;
        self.nu = self.nu.max(rho_el);
    }

    /// The reason the bounds cannot all be met: the worst inequality at the iterate.
    pub(super) fn infeasibility_reason(&self) -> String {
        let worst = self
            .lin
            .values
            .c_in
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |b, (i, &c)| if c > b.1 { (i, c) } else { b });
        format!(
            "the bounds cannot all be met: {} is still exceeded by {:.3e} where the elastic iterations stalled",
            self.nlp.describe_inequality(worst.0),
            worst.1
        )
    }
}
