//! Everything that calls clarabel: one-off QPs, a reusable interior-point solver whose data is
//! updated in place, and QDLDL's ordering for the direct KKT path of [`super::kkt`].
//!
//! clarabel reads the upper triangle of P only; its duals follow the convention
//! Px + q + Aᵀz = 0 over the stacked rows [A_eq; A_in] with the zero cone on the equality rows
//! and the nonnegative cone on the inequality rows.

use ::clarabel::algebra::CscMatrix;
use ::clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};
use ::clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use super::csc::Pattern;
use super::{Qp, QpSolution, QpStatus, QpStructure, Triplets};

/// clarabel's settings for rpl's QPs: quiet, tolerances tightened for SQP use. A solver whose
/// data is updated in place (`presolve = false`) keeps its structural zeros, so the sparsity
/// pattern stays fixed.
fn settings(presolve: bool) -> Option<DefaultSettings<f64>> {
    let mut b = DefaultSettingsBuilder::default();
    b.verbose(false).tol_gap_abs(1e-12).tol_gap_rel(1e-12).tol_feas(1e-12).max_iter(200);
    if !presolve {
        b.presolve_enable(false).input_sparse_dropzeros(false);
    }
    b.build().ok()
}

/// The cones of `m_eq` equality rows followed by `m_in` inequality rows.
fn cones(m_eq: usize, m_in: usize) -> Vec<SupportedConeT<f64>> {
    let mut cones = Vec::new();
    if m_eq > 0 {
        cones.push(SupportedConeT::ZeroConeT(m_eq));
    }
    if m_in > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(m_in));
    }
    cones
}

/// The solution of a finished solve, its duals split into equality and inequality rows.
fn solution(solver: &DefaultSolver<f64>, m_eq: usize) -> QpSolution {
    let sol = &solver.solution;
    QpSolution {
        status: map_status(sol.status),
        x: sol.x.clone(),
        y: sol.z[..m_eq].to_vec(),
        z: sol.z[m_eq..].to_vec(),
        iterations: sol.iterations,
    }
}

/// Solves one QP from scratch (presolve on).
pub(super) fn solve_once(qp: &Qp) -> QpSolution {
    let n = qp.n;
    let (meq, min) = (qp.b_eq.len(), qp.b_in.len());
    let mut p = Triplets::default();
    for ((&r, &c), &v) in qp.p.rows.iter().zip(&qp.p.cols).zip(&qp.p.vals) {
        if r <= c {
            p.push(r, c, v);
        } else if !qp.p_full {
            p.push(c, r, v);
        }
    }
    let pm = CscMatrix::new_from_triplets(n, n, p.rows, p.cols, p.vals);
    let mut a = Triplets::default();
    for ((&r, &c), &v) in qp.a_eq.rows.iter().zip(&qp.a_eq.cols).zip(&qp.a_eq.vals) {
        a.push(r, c, v);
    }
    for ((&r, &c), &v) in qp.a_in.rows.iter().zip(&qp.a_in.cols).zip(&qp.a_in.vals) {
        a.push(meq + r, c, v);
    }
    let am = CscMatrix::new_from_triplets(meq + min, n, a.rows, a.cols, a.vals);
    let mut b = qp.b_eq.clone();
    b.extend_from_slice(&qp.b_in);
    let failed = || QpSolution::failed(QpStatus::NumericalError, n, meq, min);
    let Some(settings) = settings(true) else {
        return failed();
    };
    let mut solver = match DefaultSolver::new(&pm, &qp.q, &am, &b, &cones(meq, min), settings) {
        Ok(s) => s,
        Err(_) => return failed(),
    };
    solver.solve();
    solution(&solver, meq)
}

/// The compressed matrix of `pattern` for values listed in its order.
fn matrix(pattern: &Pattern, vals: &[f64]) -> CscMatrix<f64> {
    let (colptr, rowval) = (pattern.colptr.clone(), pattern.rowval.clone());
    CscMatrix::new(pattern.rows, pattern.cols, colptr, rowval, pattern.values(vals))
}

/// A reusable clarabel solver for one [`QpStructure`]: the first solve builds it (presolve off,
/// structural zeros kept, so the pattern never changes); later solves only overwrite P, q, A
/// and b (`update_P/q/A/b`), reusing the symbolic factorization of the KKT system.
pub(super) struct Reusable {
    p_pat: Pattern,
    a_pat: Pattern,
    n: usize,
    m_eq: usize,
    m_in: usize,
    solver: Option<DefaultSolver<f64>>,
}

impl Reusable {
    pub(super) fn new(s: &QpStructure) -> Reusable {
        let p_pat = Pattern::new(s.n, s.n, &s.p_rows, &s.p_cols);
        let mut rows = s.eq_rows.clone();
        rows.extend(s.in_rows.iter().map(|r| r + s.m_eq));
        let mut cols = s.eq_cols.clone();
        cols.extend_from_slice(&s.in_cols);
        let a_pat = Pattern::new(s.m_eq + s.m_in, s.n, &rows, &cols);
        Reusable { p_pat, a_pat, n: s.n, m_eq: s.m_eq, m_in: s.m_in, solver: None }
    }

    fn failed(&self) -> QpSolution {
        QpSolution::failed(QpStatus::NumericalError, self.n, self.m_eq, self.m_in)
    }

    /// Solves with values listed in the structure's order.
    pub(super) fn solve(&mut self, p: &[f64], q: &[f64], a: &[f64], b: &[f64]) -> QpSolution {
        let mut updated = false;
        if let Some(solver) = self.solver.as_mut() {
            let pv = self.p_pat.values(p);
            let av = self.a_pat.values(a);
            updated = solver.update_P(&pv).is_ok()
                && solver.update_q(&q.to_vec()).is_ok()
                && solver.update_A(&av).is_ok()
                && solver.update_b(&b.to_vec()).is_ok();
        }
        if !updated {
            let Some(settings) = settings(false) else {
                return self.failed();
            };
            let pm = matrix(&self.p_pat, p);
            let am = matrix(&self.a_pat, a);
            match DefaultSolver::new(&pm, q, &am, b, &cones(self.m_eq, self.m_in), settings) {
                Ok(s) => self.solver = Some(s),
                Err(_) => return self.failed(),
            }
        }
        let Some(solver) = self.solver.as_mut() else {
            return self.failed();
        };
        solver.solve();
        solution(solver, self.m_eq)
    }

    /// Solves again with the P and A of the last solve and new q and b.
    pub(super) fn resolve(&mut self, q: &[f64], b: &[f64]) -> QpSolution {
        let Some(solver) = self.solver.as_mut() else {
            return self.failed();
        };
        if solver.update_q(&q.to_vec()).is_err() || solver.update_b(&b.to_vec()).is_err() {
            return self.failed();
        }
        solver.solve();
        solution(solver, self.m_eq)
    }
}

/// QDLDL's fill-reducing ordering (AMD) of the square matrix with the compressed upper
/// triangle `pattern`: `perm[k]` is the original index of row k of the permuted matrix. It
/// depends on the pattern alone (the values are not read).
pub(super) fn amd_ordering(pattern: &Pattern) -> Option<Vec<usize>> {
    let settings = QDLDLSettingsBuilder::default().logical(true).build().ok();
    let (colptr, rowval) = (pattern.colptr.clone(), pattern.rowval.clone());
    let ones = vec![1.0; rowval.len()];
    let csc = CscMatrix::new(pattern.rows, pattern.cols, colptr, rowval, ones);
    QDLDLFactorisation::new(&csc, settings).ok().map(|f| f.perm)
}

fn map_status(s: SolverStatus) -> QpStatus {
    match s {
        SolverStatus::Solved => QpStatus::Solved,
        SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            QpStatus::Infeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => QpStatus::Unbounded,
        SolverStatus::MaxIterations | SolverStatus::MaxTime => QpStatus::MaxIterations,
        _ => QpStatus::NumericalError,
    }
}

/// QDLDL's factorization and solve of the quasi-definite matrix with the compressed upper
/// triangle (`pattern`, `nz`), n positive pivots then m negative ones: x = K⁻¹b, or None when
/// QDLDL fails or regularizes a pivot (the reference of `super::ldl`'s tests).
#[cfg(test)]
pub(super) fn qdldl_solve(pattern: &Pattern, nz: &[f64], n: usize, b: &[f64]) -> Option<Vec<f64>> {
    let signs: Vec<i8> = (0..pattern.cols).map(|i| if i < n { 1 } else { -1 }).collect();
    let settings = QDLDLSettingsBuilder::default().Dsigns(signs).build().ok();
    let (colptr, rowval) = (pattern.colptr.clone(), pattern.rowval.clone());
    let csc = CscMatrix::new(pattern.rows, pattern.cols, colptr, rowval, nz.to_vec());
    let mut f = QDLDLFactorisation::new(&csc, settings).ok()?;
    if f.regularize_count() > 0 {
        return None;
    }
    let mut x = b.to_vec();
    f.solve(&mut x);
    Some(x)
}
