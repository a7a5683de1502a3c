//! The QP subproblem of one iteration:
//! min ½ pᵀBp + ∇fᵀp + ½ρ‖A_eq p + c_eq‖² s.t. c_eq + A_eq p = 0, c_in + A_in p ≤ 0,
//! on a [`QpSolver`] whose sparsity pattern is fixed for all iterations.
//!
//! B is the Gauss–Newton matrix JᵣᵀJᵣ on the first iteration of a cold start (ρ = 0), and the
//! exact Hessian of the Lagrangian on every other one. The augmented-Lagrangian term vanishes on
//! the linearized constraints, so it leaves the QP's solution unchanged while making it convex:
//! ρ is first a tenth of the last ρ that worked, then once [`RHO_MAX`], while clarabel rejects
//! the QP or returns a step along which the model curves downwards (a sign that it was
//! nonconvex). When neither works, the reduced Hessian is indefinite, which no ρ mends, and B
//! is replaced by its block-wise PSD part; so is a step beyond [`STEP_CAP`]. The PSD part is
//! solved with ρ = 0 first; when its clipped (zero) curvature leaves the KKT system singular,
//! so that the solve cannot be refined to round-off, again with the iteration's first ρ.

use super::augment::Augment;
use super::driver::Sqp;
use super::settings::{RHO_MAX, RHO_MIN, STEP_CAP};
use super::timers::{Phase, timed};
use crate::plan::optimal::nlp::{Curvature, Linearization, Nlp};
use crate::qp::{QpSolution, QpSolver, QpStatus, QpStructure};

/// The work of an SQP solve that depends only on the problem's structure: the
/// augmented-Lagrangian pattern and the QP solver's patterns. (The KKT ordering and symbolic
/// factorization, [`QpSolver::prepare`], the longest part, is left to [`super::solve`], which
/// does it beside the first linearization.)
pub struct Prepared {
    /// the structure it was prepared for
    structure: QpStructure,
    /// the same with the augmented-Lagrangian pairs in P
    pub(super) augmented: QpStructure,
    pub(super) aug: Augment,
    pub(super) qp: QpSolver,
}

impl Prepared {
    pub fn new(s: &QpStructure) -> Prepared {
        let aug = Augment::new(s);
        let mut augmented = s.clone();
        aug.extend(&mut augmented);
        let qp = QpSolver::new(&augmented);
        Prepared { structure: s.clone(), augmented, aug, qp }
    }

    /// Whether it was prepared for the structure `s`.
    pub fn matches(&self, s: &QpStructure) -> bool {
        self.structure == *s
    }
}

/// The QP model of one iteration: which B, the ρ tried first with its A_eqᵀA_eq values, and the
/// convexified exact Hessian once a QP has needed it.
pub(super) struct Model {
    /// B is the exact Hessian (else the Gauss–Newton matrix)
    exact: bool,
    rho_first: f64,
    aug_first: Vec<f64>,
    convex: Option<Vec<f64>>,
}

/// The step of one iteration: the QP's solution, the ρ and P it was solved with (a
/// second-order correction and elastic mode solve with the same), and whether it is elastic.
pub(super) struct Step {
    pub(super) sol: QpSolution,
    pub(super) rho: f64,
    pub(super) p: Vec<f64>,
    pub(super) elastic: bool,
}

/// Whether pᵀPp ≥ 0 (to round-off) for the symmetric P listed by its upper triangle
/// (`s.p_rows`, `s.p_cols`, `vals`): the QP model does not curve downwards along p.
fn convex_along(s: &QpStructure, vals: &[f64], p: &[f64]) -> bool {
    let (mut sum, mut scale) = (0.0, 0.0);
    for ((&r, &c), &v) in s.p_rows.iter().zip(&s.p_cols).zip(vals) {
        let term = if r == c { v * p[r] * p[r] } else { 2.0 * v * p[r] * p[c] };
        sum += term;
        scale += term.abs();
    }
    sum >= -1e-12 * scale
}

/// The QP's linear term q = ∇f + ρA_eqᵀc.
pub(super) fn qp_linear(s: &QpStructure, lin: &Linearization, rho: f64, c_eq: &[f64]) -> Vec<f64> {
    let mut q = lin.grad.clone();
    for ((&r, &c), &v) in s.eq_rows.iter().zip(&s.eq_cols).zip(&lin.a_eq) {
        q[c] += rho * v * c_eq[r];
    }
    q
}

/// ρ A_eqᵀA_eq listed in the order of the augmented pattern.
fn aug_values(aug: &Augment, a_eq: &[f64], rho: f64) -> Vec<f64> {
    let mut v = Vec::with_capacity(aug.pairs);
    aug.append_values(a_eq, rho, &mut v);
    v
}

impl<N: Nlp + Sync> Sqp<'_, N> {
    /// The model of an iteration: with `exact`, the exact Hessian at (x, y, z) into `self.b`,
    /// beside ρ_first A_eqᵀA_eq (it needs the linearization only). False when the model's
    /// curvature cannot be evaluated.
    pub(super) fn model(&mut self, exact: bool) -> Option<Model> {
        // the ρ the QP tries first: the last one that worked, relaxed tenfold (exact Hessian),
        // or none (the convex Gauss–Newton model)
        let rho_first = if exact { (self.rho / 10.0).max(RHO_MIN) } else { 0.0 };
        let aug_first = if exact {
            let Sqp { nlp, ws, x, y, z, b, aug, lin, timers, .. } = &mut *self;
            let ((ok, seconds), values) = rayon::join(
                || timed(|| nlp.hessian(x, y, z, false, ws, b)),
                || aug_values(aug, &lin.a_eq, rho_first),
            );
            timers.add(Phase::Linearize, seconds);
            if !ok {
                return None;
            }
            values
        } else {
            // the convex model takes no augmentation (ρ = 0)
            vec![0.0; self.aug.pairs]
        };
        Some(Model { exact, rho_first, aug_first, convex: None })
    }

    /// Forms the convexified exact Hessian unless it is there: rare (a capped step, or no ρ
    /// that makes the exact QP convex), and its eigen-decompositions cost a tenth of the
    /// Hessian. Should it fail, the Gauss–Newton matrix at x serves (formed here when the
    /// linearization left it out).
    fn convexify(&mut self, model: &mut Model) {
        if model.convex.is_some() {
            return;
        }
        let Sqp { nlp, ws, x, y, z, lin, timers, b, .. } = &mut *self;
        let mut convex = Vec::new();
        let (ok, seconds) = timed(|| nlp.hessian(x, y, z, true, ws, &mut convex));
        timers.add(Phase::Linearize, seconds);
        model.convex = Some(if ok {
            convex
        } else if lin.gauss_newton.is_empty() {
            let mut gn = Linearization::default();
            if nlp.linearize(x, Curvature::GaussNewton, ws, &mut gn) {
                gn.gauss_newton
            } else {
                vec![0.0; b.len()]
            }
        } else {
            lin.gauss_newton.clone()
        });
    }

    /// The QP's P = B + ρA_eqᵀA_eq, B exact or (with `convex`) convexified: the Gauss–Newton
    /// matrix in a model that is not exact.
    pub(super) fn qp_hessian(&mut self, model: &mut Model, rho: f64, convex: bool) -> Vec<f64> {
        if convex && model.exact {
            self.convexify(model);
        }
        let b: &[f64] = match (convex, model.exact) {
            (false, _) => &self.b,
            (true, false) => &self.lin.gauss_newton,
            (true, true) => model.convex.as_deref().unwrap_or(&[]),
        };
        let mut p = Vec::with_capacity(self.b.len() + self.aug.pairs);
        p.extend_from_slice(b);
        if rho == model.rho_first {
            p.extend_from_slice(&model.aug_first);
        } else {
            p.extend(aug_values(&self.aug, &self.lin.a_eq, rho));
        }
        p
    }

    /// Solves the QP with the convexified B and weight ρ.
    fn convex_solve(&mut self, model: &mut Model, rho: f64, b_eq: &[f64], b_in: &[f64]) -> Step {
        let p = self.qp_hessian(model, rho, true);
        let q = qp_linear(&self.s, &self.lin, rho, &self.lin.values.c_eq);
        let Sqp { qp, lin, timers, .. } = &mut *self;
        let sol = timers.qp_solve(|| qp.solve(&p, &q, &lin.a_eq, b_eq, &lin.a_in, b_in));
        Step { sol, rho, p, elastic: false }
    }

    /// The step of the iteration's model; `self.rho` becomes the ρ that worked. An
    /// `Infeasible` step means the linearized constraints cannot all hold (elastic mode).
    pub(super) fn step(&mut self, model: &mut Model, b_eq: &[f64], b_in: &[f64]) -> Step {
        if !model.exact {
            return self.convex_solve(model, 0.0, b_eq, b_in);
        }
        // the last ρ that worked, relaxed tenfold, then once the largest: a reduced Hessian
        // that is indefinite on the linearized constraints is beyond any ρ, and every rejected
        // attempt costs clarabel a whole factorization
        let rho_first = model.rho_first;
        let mut found = None;
        let mut infeasible = None;
        for r in [rho_first, RHO_MAX].into_iter().filter(|&r| r == rho_first || rho_first < RHO_MAX)
        {
            let p = self.qp_hessian(model, r, false);
            let q = qp_linear(&self.s, &self.lin, r, &self.lin.values.c_eq);
            let Sqp { qp, lin, timers, s, .. } = &mut *self;
            let sol = timers.qp_solve(|| qp.solve(&p, &q, &lin.a_eq, b_eq, &lin.a_in, b_in));
            // clarabel does not check convexity: on a nonconvex QP it can return a stationary
            // point that is no minimizer (an uphill step with huge multipliers, which then
            // inflate the merit weight for good). A step along which the model curves
            // downwards reveals that: counted as rejected.
            if matches!(sol.status, QpStatus::Solved | QpStatus::AlmostSolved)
                && convex_along(s, &p, &sol.x)
            {
                found = Some((r, sol, p));
                break;
            }
            if sol.status == QpStatus::Infeasible {
                // the linearized constraints are infeasible whatever P is: elastic mode
                infeasible = Some(sol);
                break;
            }
        }
        // a step beyond STEP_CAP means the exact model is barely convex along it (its
        // multipliers explode with it and the merit weight never recovers): take the convex
        // model's step instead
        let capped = |sol: &QpSolution| sol.x.iter().all(|v| v.abs() <= STEP_CAP);
        match (found, infeasible) {
            (Some((r, sol, p)), _) if capped(&sol) => {
                self.rho = r;
                Step { sol, rho: r, p, elastic: false }
            }
            (Some((r, _, _)), _) => {
                self.rho = r;
                self.convex_solve(model, r, b_eq, b_in)
            }
            (None, Some(sol)) => {
                let p = self.qp_hessian(model, 0.0, true);
                Step { sol, rho: 0.0, p, elastic: false }
            }
            (None, None) => {
                let step = self.convex_solve(model, 0.0, b_eq, b_in);
                if matches!(step.sol.status, QpStatus::Solved | QpStatus::AlmostSolved) {
                    step
                } else {
                    self.convex_solve(model, rho_first, b_eq, b_in)
                }
            }
        }
    }
}
