//! The iteration driver: the first linearization, then per iteration the KKT check, the QP
//! step ([`super::subproblem`], [`super::elastic`]), the line search ([`super::line_search`])
//! and the linearization at the new iterate; and the watchdog ([`Watchdog`]) that ends a crawl
//! of short steps.

use super::augment::Augment;
use super::elastic::{Elastic, ElasticMark};
use super::line_search::{Accepted, LineSearch, values_at};
use super::merit::{Merit, merit_weight, phi, violation};
use super::settings::{CRAWL_STEP, SqpSettings};
use super::solution::{IterInfo, SqpResult, SqpStatus};
use super::subproblem::{Prepared, Step};
use super::termination::{Kkt, kkt, primal};
use super::timers::{Phase, SqpTimings, timed};
use crate::plan::optimal::nlp::{Curvature, Linearization, Nlp, Values};
use crate::qp::{QpSolver, QpStatus, QpStructure};

/// Values that mark an iterate the model cannot be evaluated at.
fn not_evaluated() -> Values {
    Values { f: f64::NAN, ke: f64::NAN, c_eq: vec![], c_in: vec![] }
}

/// The state of one SQP solve.
pub(super) struct Sqp<'a, N: Nlp> {
    pub(super) nlp: &'a N,
    pub(super) ws: &'a mut N::Workspace,
    pub(super) settings: SqpSettings,
    /// the NLP's structure with the augmented-Lagrangian pairs in P
    pub(super) s: QpStructure,
    pub(super) aug: Augment,
    pub(super) qp: QpSolver,
    pub(super) elastic: Elastic,
    pub(super) timers: SqpTimings,
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) z: Vec<f64>,
    /// the linearization at x
    pub(super) lin: Linearization,
    /// the exact Hessian of the Lagrangian at (x, y, z), in the order of the NLP's P
    pub(super) b: Vec<f64>,
    /// the merit weight ν ≥ 1.5·max|multiplier| ([`merit_weight`])
    pub(super) nu: f64,
    /// the last augmented-Lagrangian weight that made the exact QP convex
    pub(super) rho: f64,
    /// the point before a relaxed step, until the next iteration judges the step
    pub(super) watchdog: Option<Box<Watchdog>>,
    /// the present crawl has had a relaxed step that failed (reset by a step longer than
    /// [`CRAWL_STEP`])
    pub(super) relax_spent: bool,
}

/// The watchdog (Chamberlain, Powell, Lemaréchal & Pedersen, Math. Programming Study 16,
/// 1982; docs/planners.md, Globalization). After a step the ℓ1 merit cut to [`CRAWL_STEP`] or
/// less (a crawl, typically where the restored full step lowers the objective but the
/// restoration's own defects raise the merit), a search whose plain full step and correction
/// fail takes the restored full step without the merit test if it lowers the objective: the
/// relaxed step. The iterate before it is kept here, as the iteration found it. The SQP returns
/// to it and searches normally from there, with no other relaxed step until the crawl ends,
/// when the relaxed point cannot be linearized, when the iteration after the relaxed step
/// fails or does not bring the merit below the kept iterate's (Armijo, at the weight ν then),
/// and when the iterations run out with the kept iterate's merit the lower.
pub(super) struct Watchdog {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    lin: Linearization,
    nu: f64,
    rho: f64,
    elastic: ElasticMark,
    last: LastStep,
    /// the merit's directional derivative along the relaxed step, at the weight of its iteration
    dphi: f64,
}

/// How an iteration ended.
enum Flow {
    Next,
    /// the step was negligible and no trial decreased the merit: the last iterate stands
    /// (unless it is a relaxed step's, [`Watchdog`])
    Stop,
    Done(Box<SqpResult>),
}

/// What the table reports of the last step.
#[derive(Default, Clone, Copy)]
struct LastStep {
    alpha: f64,
    restored: bool,
    corrected: bool,
    /// the watchdog's relaxed step, taken without the merit test
    relaxed: bool,
    /// the watchdog went back to the iterate before a relaxed step
    returned: bool,
}

/// Runs the SQP from x0. `report` sees every iteration; `beside` runs beside the linearization
/// at every new iterate that is feasible to tolerance (likely the solution), so that the caller
/// can prepare what it will want of that iterate on the core the linearization leaves idle.
///
/// The QP Hessian is the Gauss–Newton matrix JᵣᵀJᵣ at the first iteration; afterwards it is the
/// exact Hessian of the Lagrangian, convexified by an augmented-Lagrangian term
/// ([`super::subproblem`]). `warm` gives starting multipliers (y, z) from an earlier solve of a
/// problem of the same structure; with them the first QP takes the exact Hessian too.
///
/// `prepared` is the structure-only work of [`Prepared::new`] done ahead (for example beside
/// the initial guess); when it is None or was prepared for another structure, it is done here.
/// The QP ordering is done beside the first linearization. `ws` is the NLP's workspace for
/// this solve.
#[allow(clippy::too_many_arguments)]
pub fn solve<N: Nlp + Sync>(
    nlp: &N,
    ws: &mut N::Workspace,
    x0: Vec<f64>,
    warm: Option<(Vec<f64>, Vec<f64>)>,
    settings: SqpSettings,
    prepared: Option<Prepared>,
    mut report: impl FnMut(&IterInfo),
    beside: impl FnMut(&[f64]) + Send,
) -> SqpResult {
    let s0 = nlp.structure();
    let prepared = prepared.filter(|p| p.matches(s0));
    let Prepared { aug, qp: ready, augmented: s, .. } =
        prepared.unwrap_or_else(|| Prepared::new(s0));
    let (y, z) = match warm {
        Some((y, z)) if y.len() == s.m_eq && z.len() == s.m_in => (y, z),
        _ => (vec![0.0; s.m_eq], vec![0.0; s.m_in]),
    };
    let warm_started = y.iter().chain(&z).any(|v| *v != 0.0);
    let mut timers = SqpTimings::default();
    // the QP's symbolic factorization (an ordering of the KKT matrix, which depends only on its
    // pattern) beside the first linearization
    let mut lin = Linearization::default();
    let (qp, (ok, seconds)) = rayon::join(
        || {
            let mut q = ready;
            q.prepare();
            q
        },
        || timed(|| nlp.linearize(&x0, Curvature::GaussNewton, ws, &mut lin)),
    );
    timers.add(Phase::Linearize, seconds);
    let mut sqp = Sqp {
        nlp,
        ws,
        settings,
        s,
        aug,
        qp,
        elastic: Elastic::default(),
        timers,
        x: x0,
        y,
        z,
        lin,
        b: Vec::new(),
        nu: 1.0,
        rho: 1.0,
        watchdog: None,
        relax_spent: false,
    };
    if !ok {
        sqp.lin.values = not_evaluated();
        let reason = "the model cannot be evaluated at the initial guess";
        return sqp.fail(SqpStatus::NumericalError, 0, Kkt::default(), reason);
    }
    sqp.run(warm_started, &mut report, beside)
}

impl<N: Nlp + Sync> Sqp<'_, N> {
    /// The iterations, from the first linearization.
    fn run(
        mut self,
        warm_started: bool,
        report: &mut impl FnMut(&IterInfo),
        mut beside: impl FnMut(&[f64]) + Send,
    ) -> SqpResult {
        let max = self.settings.max_iterations;
        let mut last = LastStep::default();
        let first_kkt = Kkt {
            stationarity: f64::INFINITY,
            primal: primal(&self.lin.values),
            complementarity: 0.0,
        };
        for iter in 0..=max {
            let k = if iter == 0 { first_kkt } else { kkt(&self.s, &self.lin, &self.y, &self.z) };
            let merit = phi(&self.lin.values, self.nu);
            report(&IterInfo {
                iter,
                restored: last.restored,
                corrected: last.corrected,
                relaxed: last.relaxed,
                returned: last.returned,
                objective: self.lin.values.f,
                kkt: k,
                step: last.alpha,
                merit,
                elastic: self.elastic.qp.is_some(),
                qp_iterations: 0,
            });
            if iter > 0 && k.within(self.settings.tolerance) {
                return self.finish(SqpStatus::Converged, iter, k, None);
            }
            if iter == max {
                break;
            }
            // the exact Hessian every iteration but the first of a cold start (a frozen or
            // Gauss–Newton Hessian needs tens to hundreds of iterations here)
            let exact = iter > 0 || warm_started;
            match self.iterate(iter, exact, k, &mut last, &mut beside) {
                Flow::Next => {}
                // the iteration after a relaxed step failed: back to the point before it
                Flow::Stop | Flow::Done(_) if self.watchdog.is_some() => {
                    self.watch_failed(&mut last)
                }
                Flow::Stop => break,
                Flow::Done(result) => return *result,
            }
        }
        if self.watchdog.as_ref().is_some_and(|w| !self.below(w)) {
            // the relaxed step was not judged: the kept iterate, if its merit is the lower
            self.watch_failed(&mut last);
        }
        let k = kkt(&self.s, &self.lin, &self.y, &self.z);
        let reason =
            format!("no convergence in {max} SQP iterations (KKT residual {:.3e})", k.max());
        self.finish(SqpStatus::MaxIterations, max, k, Some(reason))
    }

    /// One iteration from x (KKT residuals `k`): the QP step, the line search, the new iterate
    /// and its linearization.
    fn iterate(
        &mut self,
        iter: usize,
        exact: bool,
        k: Kkt,
        last: &mut LastStep,
        beside: &mut (impl FnMut(&[f64]) + Send),
    ) -> Flow {
        let b_eq: Vec<f64> = self.lin.values.c_eq.iter().map(|c| -c).collect();
        let b_in: Vec<f64> = self.lin.values.c_in.iter().map(|c| -c).collect();
        // the weights and elastic mode as the iteration finds them, for the watchdog
        let found = (self.nu, self.rho, self.elastic.mark());
        let Some(mut model) = self.model(exact) else {
            return Flow::Done(Box::new(self.fail(
                SqpStatus::NumericalError,
                iter,
                k,
                "the model's curvature cannot be evaluated",
            )));
        };
        let mut step = self.step(&mut model, &b_eq, &b_in);
        if step.sol.status == QpStatus::Infeasible {
            self.elastic_step(&mut step, &b_eq, &b_in);
        }
        match step.sol.status {
            QpStatus::Solved | QpStatus::AlmostSolved => {}
            QpStatus::Infeasible => {
                let reason = "the linearized constraints are infeasible";
                return Flow::Done(Box::new(self.fail(SqpStatus::Infeasible, iter, k, reason)));
            }
            _ => {
                return Flow::Done(Box::new(self.fail(
                    SqpStatus::NumericalError,
                    iter,
                    k,
                    "the QP subproblem could not be solved",
                )));
            }
        }
        let lam_max = step.sol.y.iter().chain(&step.sol.z).fold(0.0f64, |m, v| m.max(v.abs()));
        if !step.elastic {
            self.nu = merit_weight(self.nu, lam_max);
        }
        let merit = Merit::new(self.nu, &self.lin.values, &self.lin.grad, &step.sol.x);
        let viol_before = violation(&self.lin.values);
        // a crawl: the last step was cut to CRAWL_STEP or less
        let crawling = iter > 0 && last.alpha <= CRAWL_STEP;
        let search = LineSearch {
            nlp: self.nlp,
            s: &self.s,
            lin: &self.lin,
            x: &self.x,
            p: &step.sol.x,
            merit,
            rho: step.rho,
            elastic: step.elastic,
            relaxed: crawling && !step.elastic && !self.relax_spent && self.watchdog.is_none(),
        };
        let speculate = iter == 0 || last.restored;
        let accepted = search.run(&mut self.qp, speculate, &mut self.timers);
        let pmax = step.sol.x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let Some(accepted) = accepted else {
            if pmax <= 1e-12 {
                return Flow::Stop;
            }
            let reason = "the line search found no decrease of the merit function";
            return Flow::Done(Box::new(self.fail(SqpStatus::NumericalError, iter, k, reason)));
        };
        let alpha = accepted.alpha;
        let before = accepted.relaxed.then(|| self.watch(found, *last, merit.dphi));
        let long = alpha > CRAWL_STEP && !accepted.relaxed;
        if let Some(result) = self.advance(accepted, &step, iter, k, last, beside) {
            if before.is_none() {
                return Flow::Done(Box::new(result));
            }
            // the relaxed point cannot be linearized: back to the point before it
            self.watchdog = before;
            self.watch_failed(last);
            return Flow::Next;
        }
        if let Some(watchdog) = &self.watchdog {
            // the iteration after a relaxed step: kept only if the merit fell below the point
            // before it
            if !self.below(watchdog) {
                self.watch_failed(last);
                return Flow::Next;
            }
            self.watchdog = None;
        }
        if before.is_some() {
            self.watchdog = before;
        } else if long {
            // the crawl is over
            self.relax_spent = false;
        }
        if step.elastic
            && self.elastic.stalled(
                viol_before,
                &self.lin.values,
                pmax,
                alpha,
                self.settings.tolerance,
            )
        {
            let reason = self.infeasibility_reason();
            let k = kkt(&self.s, &self.lin, &self.y, &self.z);
            return Flow::Done(Box::new(self.finish(
                SqpStatus::Infeasible,
                iter + 1,
                k,
                Some(reason),
            )));
        }
        Flow::Next
    }

    /// The present iterate, kept before a relaxed step whose merit derivative is `dphi`, with
    /// the weights ν, ρ and elastic mode's state `found` as its iteration found them.
    fn watch(&self, found: (f64, f64, ElasticMark), last: LastStep, dphi: f64) -> Box<Watchdog> {
        let (nu, rho, elastic) = found;
        Box::new(Watchdog {
            x: self.x.clone(),
            y: self.y.clone(),
            z: self.z.clone(),
            lin: self.lin.clone(),
            nu,
            rho,
            elastic,
            last,
            dphi,
        })
    }

    /// Whether the present iterate's merit (at the present ν) is below the kept iterate's by
    /// the Armijo amount of the relaxed step.
    fn below(&self, kept: &Watchdog) -> bool {
        phi(&self.lin.values, self.nu) <= phi(&kept.lin.values, self.nu) + 1e-4 * kept.dphi
    }

    /// Back to the iterate before the relaxed step (its linearization, multipliers, weights and
    /// elastic state), to search normally from there.
    fn watch_failed(&mut self, last: &mut LastStep) {
        self.relax_spent = true;
        if let Some(w) = self.watchdog.take() {
            let Watchdog { x, y, z, lin, nu, rho, elastic, last: before, .. } = *w;
            (self.x, self.y, self.z, self.lin, self.nu, self.rho) = (x, y, z, lin, nu, rho);
            self.elastic.reset(elastic);
            *last = LastStep { returned: true, ..before };
        }
    }

    /// Moves to the accepted point: the multipliers step by α towards the QP's, and the new
    /// iterate is linearized (beside the caller's `beside` when it is feasible to tolerance).
    /// A result when the model cannot be evaluated there.
    fn advance(
        &mut self,
        accepted: Accepted,
        step: &Step,
        iter: usize,
        k: Kkt,
        last: &mut LastStep,
        beside: &mut (impl FnMut(&[f64]) + Send),
    ) -> Option<SqpResult> {
        let Accepted { x, primal: trial_primal, alpha, restored, corrected, relaxed, .. } =
            accepted;
        self.x = x;
        for (yi, qi) in self.y.iter_mut().zip(&step.sol.y) {
            *yi += alpha * (qi - *yi);
        }
        for (zi, qi) in self.z.iter_mut().zip(&step.sol.z) {
            *zi += alpha * (qi - *zi);
        }
        *last = LastStep { alpha, restored, corrected, relaxed, returned: false };
        let likely_solution = !step.elastic && trial_primal <= self.settings.tolerance;
        let Sqp { nlp, ws, x, lin, timers, .. } = &mut *self;
        let ((ok, t_lin), ((), t_beside)) = rayon::join(
            // the next iteration takes the exact Hessian: no Gauss–Newton matrix
            || timed(|| nlp.linearize(x, Curvature::None, ws, lin)),
            || {
                timed(|| {
                    if likely_solution {
                        beside(x)
                    }
                })
            },
        );
        timers.add(Phase::Linearize, t_lin);
        timers.add(Phase::Beside, t_beside);
        if ok {
            return None;
        }
        let (values, seconds) = timed(|| values_at(self.nlp, &self.x));
        self.timers.add(Phase::Search, seconds);
        self.lin.values = values.unwrap_or_else(not_evaluated);
        let reason = "the model cannot be evaluated at the new iterate";
        Some(self.fail(SqpStatus::NumericalError, iter + 1, k, reason))
    }

    /// A result at the present iterate with its multipliers.
    fn finish(
        &mut self,
        status: SqpStatus,
        iterations: usize,
        kkt: Kkt,
        reason: Option<String>,
    ) -> SqpResult {
        SqpResult {
            timings: self.timers,
            x: std::mem::take(&mut self.x),
            y: std::mem::take(&mut self.y),
            z: std::mem::take(&mut self.z),
            status,
            iterations,
            kkt,
            values: std::mem::take(&mut self.lin.values),
            reason,
        }
    }

    /// A failed result at the present iterate, without multipliers.
    fn fail(&mut self, status: SqpStatus, iterations: usize, kkt: Kkt, reason: &str) -> SqpResult {
        let mut result = self.finish(status, iterations, kkt, Some(reason.to_string()));
        result.y = vec![];
        result.z = vec![];
        result
    }
}
