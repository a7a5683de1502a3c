//! The only module that talks to clarabel: convex QPs
//! minimize ½ xᵀPx + qᵀx  subject to  A_eq x = b_eq,  A_in x ≤ b_in.
//!
//! Matrices are given as triplets (row, col, value); repeated entries add up. P may be given
//! as its upper triangle or in full (clarabel reads the upper triangle only: entries below the
//! diagonal are dropped here, after their transposes have been added, see library-notes.md).
//! Duals follow clarabel's convention Px + q + A_eqᵀ y + A_inᵀ z = 0 with z ≥ 0.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// clarabel's settings for rpl's QPs: quiet, tolerances tightened for SQP use. A solver whose
/// data is updated in place (`presolve = false`) keeps its structural zeros, so the sparsity
/// pattern stays fixed.
fn settings(presolve: bool) -> Option<clarabel::solver::DefaultSettings<f64>> {
    let mut b = DefaultSettingsBuilder::default();
    b.verbose(false).tol_gap_abs(1e-12).tol_gap_rel(1e-12).tol_feas(1e-12).max_iter(200);
    if !presolve {
        b.presolve_enable(false).input_sparse_dropzeros(false);
    }
    b.build().ok()
}

/// Sparse matrix in triplet form.
#[derive(Debug, Clone, Default)]
pub struct Triplets {
    pub rows: Vec<usize>,
    pub cols: Vec<usize>,
    pub vals: Vec<f64>,
}

impl Triplets {
    pub fn push(&mut self, r: usize, c: usize, v: f64) {
        self.rows.push(r);
        self.cols.push(c);
        self.vals.push(v);
    }
}

/// One QP.
#[derive(Debug, Clone, Default)]
pub struct Qp {
    pub n: usize,
    /// symmetric P: give the upper triangle, or the full matrix with `p_full = true`
    pub p: Triplets,
    pub p_full: bool,
    pub q: Vec<f64>,
    pub a_eq: Triplets,
    pub b_eq: Vec<f64>,
    pub a_in: Triplets,
    pub b_in: Vec<f64>,
}

/// How the solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpStatus {
    Solved,
    /// solved to clarabel's reduced accuracy
    AlmostSolved,
    /// a certificate proves the constraints cannot all hold
    Infeasible,
    /// the objective is unbounded below
    Unbounded,
    MaxIterations,
    NumericalError,
}

/// The solution and multipliers.
#[derive(Debug, Clone)]
pub struct QpSolution {
    pub status: QpStatus,
    pub x: Vec<f64>,
    /// multipliers of the equality rows
    pub y: Vec<f64>,
    /// multipliers (≥ 0) of the inequality rows
    pub z: Vec<f64>,
    pub iterations: u32,
}

impl Qp {
    /// Solves the QP with clarabel (quiet, default tolerances tightened for SQP use).
    pub fn solve(&self) -> QpSolution {
        let n = self.n;
        let (meq, min) = (self.b_eq.len(), self.b_in.len());
        let mut p = Triplets::default();
        for ((&r, &c), &v) in self.p.rows.iter().zip(&self.p.cols).zip(&self.p.vals) {
            if r <= c {
                p.push(r, c, v);
            } else if !self.p_full {
                p.push(c, r, v);
            }
        }
        let pm = CscMatrix::new_from_triplets(n, n, p.rows, p.cols, p.vals);
        let mut a = Triplets::default();
        for ((&r, &c), &v) in self.a_eq.rows.iter().zip(&self.a_eq.cols).zip(&self.a_eq.vals) {
            a.push(r, c, v);
        }
        for ((&r, &c), &v) in self.a_in.rows.iter().zip(&self.a_in.cols).zip(&self.a_in.vals) {
            a.push(meq + r, c, v);
        }
        let am = CscMatrix::new_from_triplets(meq + min, n, a.rows, a.cols, a.vals);
        let mut b = self.b_eq.clone();
        b.extend_from_slice(&self.b_in);
        let mut cones = Vec::new();
        if meq > 0 {
            cones.push(SupportedConeT::ZeroConeT(meq));
        }
        if min > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(min));
        }
        let failed = |status| QpSolution { status, x: vec![0.0; n], y: vec![0.0; meq], z: vec![0.0; min], iterations: 0 };
        let Some(settings) = settings(true) else { return failed(QpStatus::NumericalError) };
        let mut solver = match DefaultSolver::new(&pm, &self.q, &am, &b, &cones, settings) {
            Ok(s) => s,
            Err(_) => return failed(QpStatus::NumericalError),
        };
        solver.solve();
        let sol = &solver.solution;
        QpSolution {
            status: map_status(sol.status),
            x: sol.x.clone(),
            y: sol.z[..meq].to_vec(),
            z: sol.z[meq..].to_vec(),
            iterations: sol.iterations,
        }
    }
}

/// A fixed sparsity pattern given as a list of (row, col) positions, in a fixed order, possibly
/// with repeats. `values` maps values listed in the same order onto the compressed-column
/// nonzeros (repeats add up), so a matrix can be refilled without rebuilding its structure.
#[derive(Debug, Clone)]
pub struct Pattern {
    pub rows: usize,
    pub cols: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    /// position of each listed entry among the nonzeros
    map: Vec<usize>,
}

impl Pattern {
    pub fn new(rows: usize, cols: usize, r: &[usize], c: &[usize]) -> Pattern {
        // entries by column (a counting sort), then by row within each column
        let mut count = vec![0usize; cols + 1];
        for &cj in c {
            count[cj + 1] += 1;
        }
        for j in 0..cols {
            count[j + 1] += count[j];
        }
        let mut order = vec![0usize; r.len()];
        let mut next = count.clone();
        for (i, &cj) in c.iter().enumerate() {
            order[next[cj]] = i;
            next[cj] += 1;
        }
        for j in 0..cols {
            order[count[j]..count[j + 1]].sort_unstable_by_key(|&i| (r[i], i));
        }
        let mut colptr = vec![0usize; cols + 1];
        let mut rowval = Vec::with_capacity(r.len());
        let mut map = vec![0usize; r.len()];
        let mut last: Option<(usize, usize)> = None;
        for &i in &order {
            let key = (c[i], r[i]);
            if last != Some(key) {
                rowval.push(r[i]);
                colptr[c[i] + 1] += 1;
                last = Some(key);
            }
            map[i] = rowval.len() - 1;
        }
        for j in 0..cols {
            colptr[j + 1] += colptr[j];
        }
        Pattern { rows, cols, colptr, rowval, map }
    }

    /// Number of listed entries.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// The compressed nonzeros for values listed in pattern order.
    pub fn values(&self, vals: &[f64]) -> Vec<f64> {
        let mut nz = vec![0.0; self.rowval.len()];
        for (&m, &v) in self.map.iter().zip(vals) {
            nz[m] += v;
        }
        nz
    }

    fn matrix(&self, vals: &[f64]) -> CscMatrix<f64> {
        CscMatrix::new(self.rows, self.cols, self.colptr.clone(), self.rowval.clone(), self.values(vals))
    }
}

/// The structure of a family of QPs that differ only in their numbers (SQP subproblems):
/// minimize ½ pᵀPp + qᵀp s.t. A_eq p = b_eq, A_in p ≤ b_in. `p_rows`/`p_cols` list the upper
/// triangle of P (row ≤ col); the lists fix the order in which values are given to
/// [`QpSolver::solve`].
#[derive(Debug, Clone)]
pub struct QpStructure {
    pub n: usize,
    pub p_rows: Vec<usize>,
    pub p_cols: Vec<usize>,
    pub m_eq: usize,
    pub eq_rows: Vec<usize>,
    pub eq_cols: Vec<usize>,
    pub m_in: usize,
    pub in_rows: Vec<usize>,
    pub in_cols: Vec<usize>,
}

/// A reusable clarabel solver for one [`QpStructure`]: the first solve builds it (presolve off,
/// structural zeros kept, so the pattern never changes); later solves only overwrite P, q, A
/// and b (`update_P/q/A/b`), reusing the symbolic factorization of the KKT system.
pub struct QpSolver {
    p_pat: Pattern,
    a_pat: Pattern,
    n: usize,
    m_eq: usize,
    m_in: usize,
    solver: Option<DefaultSolver<f64>>,
}

impl QpSolver {
    pub fn new(s: &QpStructure) -> QpSolver {
        let p_pat = Pattern::new(s.n, s.n, &s.p_rows, &s.p_cols);
        let mut rows = s.eq_rows.clone();
        rows.extend(s.in_rows.iter().map(|r| r + s.m_eq));
        let mut cols = s.eq_cols.clone();
        cols.extend_from_slice(&s.in_cols);
        let a_pat = Pattern::new(s.m_eq + s.m_in, s.n, &rows, &cols);
        QpSolver { p_pat, a_pat, n: s.n, m_eq: s.m_eq, m_in: s.m_in, solver: None }
    }

    /// Solves with values listed in the structure's order.
    pub fn solve(&mut self, p: &[f64], q: &[f64], a_eq: &[f64], b_eq: &[f64], a_in: &[f64], b_in: &[f64]) -> QpSolution {
        let (n, meq, min) = (self.n, self.m_eq, self.m_in);
        let failed = |status| QpSolution { status, x: vec![0.0; n], y: vec![0.0; meq], z: vec![0.0; min], iterations: 0 };
        let mut a = a_eq.to_vec();
        a.extend_from_slice(a_in);
        let mut b = b_eq.to_vec();
        b.extend_from_slice(b_in);
        let mut updated = false;
        if let Some(solver) = self.solver.as_mut() {
            let pv = self.p_pat.values(p);
            let av = self.a_pat.values(&a);
            updated = solver.update_P(&pv).is_ok()
                && solver.update_q(&q.to_vec()).is_ok()
                && solver.update_A(&av).is_ok()
                && solver.update_b(&b).is_ok();
        }
        if !updated {
            let mut cones = Vec::new();
            if meq > 0 {
                cones.push(SupportedConeT::ZeroConeT(meq));
            }
            if min > 0 {
                cones.push(SupportedConeT::NonnegativeConeT(min));
            }
            let Some(settings) = settings(false) else { return failed(QpStatus::NumericalError) };
            let pm = self.p_pat.matrix(p);
            let am = self.a_pat.matrix(&a);
            match DefaultSolver::new(&pm, q, &am, &b, &cones, settings) {
                Ok(s) => self.solver = Some(s),
                Err(_) => return failed(QpStatus::NumericalError),
            }
        }
        let Some(solver) = self.solver.as_mut() else { return failed(QpStatus::NumericalError) };
        solver.solve();
        let sol = &solver.solution;
        let status = map_status(sol.status);
        QpSolution { status, x: sol.x.clone(), y: sol.z[..meq].to_vec(), z: sol.z[meq..].to_vec(), iterations: sol.iterations }
    }
}

fn map_status(s: SolverStatus) -> QpStatus {
    match s {
        SolverStatus::Solved => QpStatus::Solved,
        SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => QpStatus::Infeasible,
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => QpStatus::Unbounded,
        SolverStatus::MaxIterations | SolverStatus::MaxTime => QpStatus::MaxIterations,
        _ => QpStatus::NumericalError,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reusable solver gives the same answers as one-off solves when only numbers change.
    #[test]
    fn reused_solver_matches_fresh_solves() {
        // min ½(x0² + x1²) + q·x  s.t. x0 + x1 = b, x0 ≤ c
        let s = QpStructure {
            n: 2,
            p_rows: vec![0, 1, 0],
            p_cols: vec![0, 1, 1],
            m_eq: 1,
            eq_rows: vec![0, 0],
            eq_cols: vec![0, 1],
            m_in: 1,
            in_rows: vec![0],
            in_cols: vec![0],
        };
        let mut solver = QpSolver::new(&s);
        for (q, b, c, off) in [([1.0, -1.0], 1.0, 10.0, 0.0), ([0.0, 0.0], 2.0, 0.5, 0.3), ([-1.0, 2.0], -1.0, 3.0, 0.0)] {
            let sol = solver.solve(&[1.0, 1.0, off], &q, &[1.0, 1.0], &[b], &[1.0], &[c]);
            let mut one = Qp { n: 2, q: q.to_vec(), b_eq: vec![b], b_in: vec![c], ..Default::default() };
            one.p.push(0, 0, 1.0);
            one.p.push(1, 1, 1.0);
            one.p.push(0, 1, off);
            one.a_eq.push(0, 0, 1.0);
            one.a_eq.push(0, 1, 1.0);
            one.a_in.push(0, 0, 1.0);
            let fresh = one.solve();
            assert_eq!(sol.status, QpStatus::Solved);
            for i in 0..2 {
                assert!((sol.x[i] - fresh.x[i]).abs() < 1e-8, "{:?} vs {:?}", sol.x, fresh.x);
            }
        }
    }
}
