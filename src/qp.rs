//! The only module that talks to clarabel: convex QPs
//! minimize ½ xᵀPx + qᵀx  subject to  A_eq x = b_eq,  A_in x ≤ b_in.
//!
//! Matrices are given as triplets (row, col, value); repeated entries add up. P may be given
//! as its upper triangle or in full (clarabel reads the upper triangle only: entries below the
//! diagonal are dropped here, after their transposes have been added, see library-notes.md).
//! Duals follow clarabel's convention Px + q + A_eqᵀ y + A_inᵀ z = 0 with z ≥ 0.
//!
//! A family of QPs without inequality rows ([`QpSolver`] on a structure with `m_in = 0`) is one
//! linear KKT system per QP, which clarabel's interior-point method solves in zero iterations by
//! factoring it once. [`QpSolver`] does that factorization itself with clarabel's QDLDL: the
//! quasi-definite [P + δI, Aᵀ; A, −δI] (δ = [`KKT_DELTA`]) is factored with the expected pivot
//! signs (n positive, m negative), the solution is refined against the unregularized system, and
//! a factorization is reused while P and A keep their values (an SQP's second-order correction
//! changes only q and b). A pivot of the wrong sign means P is not positive definite on the null
//! space of A (the QP is not convex): status `NumericalError`, as clarabel reports it.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};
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
        // entries by column, then by row within each column, repeats in listed order: two
        // stable counting sorts (by row, then by column), linear in the entries
        let by_row = counting_sort(rows, (0..r.len()).map(|i| (r[i], i)));
        let order = counting_sort(cols, by_row.iter().map(|&i| (c[i], i)));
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
        let mut nz = Vec::new();
        self.values_into(&[vals], &mut nz);
        nz
    }

    /// [`Pattern::values`] into `nz` (its storage reused), the listed values given in
    /// consecutive parts.
    fn values_into(&self, parts: &[&[f64]], nz: &mut Vec<f64>) {
        nz.clear();
        nz.resize(self.rowval.len(), 0.0);
        let mut map = &self.map[..];
        for part in parts {
            let (head, rest) = map.split_at(part.len().min(map.len()));
            for (&m, &v) in head.iter().zip(*part) {
                nz[m] += v;
            }
            map = rest;
        }
    }

    /// y = K x for the symmetric matrix whose upper triangle has the compressed values `nz`,
    /// into `y` (its storage reused).
    fn sym_mul_into(&self, nz: &[f64], x: &[f64], y: &mut Vec<f64>) {
        y.clear();
        y.resize(self.rows, 0.0);
        for j in 0..self.cols {
            let (xj, mut yj) = (x[j], 0.0);
            let column = self.colptr[j]..self.colptr[j + 1];
            for (&i, &v) in self.rowval[column.clone()].iter().zip(&nz[column]) {
                y[i] += v * xj;
                if i != j {
                    yj += v * x[i];
                }
            }
            y[j] += yj;
        }
    }

    fn matrix(&self, vals: &[f64]) -> CscMatrix<f64> {
        CscMatrix::new(self.rows, self.cols, self.colptr.clone(), self.rowval.clone(), self.values(vals))
    }
}

/// The items of `keyed` ((key, item) pairs, keys below `keys`) ordered by key, stably.
fn counting_sort(keys: usize, keyed: impl Iterator<Item = (usize, usize)> + Clone) -> Vec<usize> {
    let mut start = vec![0usize; keys + 1];
    for (k, _) in keyed.clone() {
        start[k + 1] += 1;
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut out = vec![0usize; start[keys]];
    for (k, item) in keyed {
        out[start[k]] = item;
        start[k] += 1;
    }
    out
}

/// The structure of a family of QPs that differ only in their numbers (SQP subproblems):
/// minimize ½ pᵀPp + qᵀp s.t. A_eq p = b_eq, A_in p ≤ b_in. `p_rows`/`p_cols` list the upper
/// triangle of P (row ≤ col); the lists fix the order in which values are given to
/// [`QpSolver::solve`].
#[derive(Debug, Clone, PartialEq)]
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
    /// the direct path when there are no inequality rows
    kkt: Option<KktSystem>,
}

/// δ of the quasi-definite KKT matrix [P + δI, Aᵀ; A, −δI] (iterative refinement removes its
/// effect on the solution).
pub const KKT_DELTA: f64 = 1e-9;

/// The KKT matrix of an equality-constrained QP family, its QDLDL factor and the values it was
/// factored for.
struct KktSystem {
    /// upper triangle of the (n + m)² KKT matrix, listed as P's entries, then Aᵀ's, then the
    /// whole diagonal (the ±δ)
    pattern: Pattern,
    factor: Option<QDLDLFactorisation<f64>>,
    /// whether `nz` holds the values of a successful factorization
    factored: bool,
    /// the next regularized values, compared with `nz` before refactoring
    next_nz: Vec<f64>,
    /// ±δ on the diagonal (n of +δ, then m of −δ)
    diagonal: Vec<f64>,
    /// compressed values of the regularized KKT matrix (handed to QDLDL), and of the
    /// unregularized one (for refinement)
    nz: Vec<f64>,
    k_nz: Vec<f64>,
    /// 0, 1, …, nnz − 1: every compressed value is updated at a refactorization
    all: Vec<usize>,
    /// per listed P entry: whether it is on the diagonal; the number of listed A entries
    p_diagonal: Vec<bool>,
    a_len: usize,
}

impl KktSystem {
    fn new(s: &QpStructure) -> KktSystem {
        let (n, m) = (s.n, s.m_eq);
        let mut rows = s.p_rows.clone();
        let mut cols = s.p_cols.clone();
        rows.extend_from_slice(&s.eq_cols);
        cols.extend(s.eq_rows.iter().map(|r| n + r));
        rows.extend(0..n + m);
        cols.extend(0..n + m);
        let pattern = Pattern::new(n + m, n + m, &rows, &cols);
        let all = (0..pattern.rowval.len()).collect();
        let p_diagonal = s.p_rows.iter().zip(&s.p_cols).map(|(r, c)| r == c).collect();
        KktSystem { pattern, factor: None, factored: false, next_nz: vec![], diagonal: vec![], nz: vec![], k_nz: vec![], all, p_diagonal, a_len: s.eq_rows.len() }
    }

    /// Factors the KKT matrix for (P, A) unless it already is; false when the factorization
    /// fails or a pivot has the wrong sign.
    fn factor(&mut self, n: usize, m: usize, p: &[f64], a: &[f64]) -> bool {
        let delta = |i: usize| if i < n { KKT_DELTA } else { -KKT_DELTA };
        if self.diagonal.len() != n + m {
            self.diagonal = (0..n + m).map(delta).collect();
        }
        // the factorization depends on the compressed values only: unchanged values (a
        // second-order correction changes only q and b) keep the factor
        self.pattern.values_into(&[p, a, &self.diagonal], &mut self.next_nz);
        if self.factor.is_some() && self.factored && self.next_nz == self.nz {
            return true;
        }
        std::mem::swap(&mut self.nz, &mut self.next_nz);
        // the unregularized matrix: the same nonzeros without the ±δ on the diagonal
        self.k_nz.clone_from(&self.nz);
        let diag = p.len() + a.len();
        for (i, &slot) in self.pattern.map[diag..].iter().enumerate() {
            self.k_nz[slot] -= delta(i);
        }
        self.factored = false;
        let ok = match self.factor.as_mut() {
            Some(f) => {
                f.update_values(&self.all, &self.nz);
                f.refactor().is_ok()
            }
            None => {
                let signs: Vec<i8> = (0..n + m).map(|i| if i < n { 1 } else { -1 }).collect();
                let settings = QDLDLSettingsBuilder::default().Dsigns(signs).build().ok();
                let csc = CscMatrix::new(n + m, n + m, self.pattern.colptr.clone(), self.pattern.rowval.clone(), self.nz.clone());
                match QDLDLFactorisation::new(&csc, settings) {
                    Ok(f) => {
                        self.factor = Some(f);
                        true
                    }
                    Err(_) => false,
                }
            }
        };
        // QDLDL replaces a pivot of the wrong sign (or a vanishing one) by ±δ and counts it
        let ok = ok && self.factor.as_ref().is_some_and(|f| f.regularize_count() == 0);
        if ok {
            self.factored = true;
        }
        ok
    }

    /// Solves [P Aᵀ; A 0][x; y] = [−q; b] with the current factor and iterative refinement.
    fn solve(&mut self, n: usize, q: &[f64], b: &[f64]) -> Option<(Vec<f64>, Vec<f64>, QpStatus)> {
        let factor = self.factor.as_mut()?;
        let rhs: Vec<f64> = q.iter().map(|v| -v).chain(b.iter().copied()).collect();
        let scale = 1.0 + rhs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut x = rhs.clone();
        factor.solve(&mut x);
        // refinement against the unregularized matrix until the residual reaches round-off
        // (1e-12 + 1e-13‖rhs‖∞, clarabel's tolerances) or stops shrinking (halving at least)
        let tol = 1e-12 + 1e-13 * scale;
        let (pattern, k_nz) = (&self.pattern, &self.k_nz);
        let mut kx = Vec::with_capacity(rhs.len());
        // r = rhs − K x in place of r, and its ∞-norm
        let mut residual = |x: &[f64], r: &mut Vec<f64>| -> f64 {
            pattern.sym_mul_into(k_nz, x, &mut kx);
            r.clear();
            r.extend(rhs.iter().zip(&kx).map(|(a, b)| a - b));
            let norm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if norm.is_finite() { norm } else { f64::INFINITY }
        };
        let mut r = Vec::with_capacity(rhs.len());
        let mut r_new = Vec::with_capacity(rhs.len());
        let mut trial = Vec::with_capacity(rhs.len());
        let mut res = residual(&x, &mut r);
        for _ in 0..10 {
            if res <= tol {
                break;
            }
            factor.solve(&mut r);
            trial.clear();
            trial.extend(x.iter().zip(&r).map(|(x, d)| x + d));
            let res_new = residual(&trial, &mut r_new);
            if !(res_new < res) {
                break;
            }
            let shrank = res_new <= 0.5 * res;
            std::mem::swap(&mut x, &mut trial);
            std::mem::swap(&mut r, &mut r_new);
            res = res_new;
            if !shrank {
                break;
            }
        }
        let status = if res <= 1e-10 * scale {
            QpStatus::Solved
        } else if res <= 1e-8 * scale {
            QpStatus::AlmostSolved
        } else {
            QpStatus::NumericalError
        };
        let y = x.split_off(n);
        Some((x, y, status))
    }
}

impl QpSolver {
    pub fn new(s: &QpStructure) -> QpSolver {
        let kkt = (s.m_in == 0).then(|| KktSystem::new(s));
        if kkt.is_some() {
            // clarabel's patterns are not needed
            let empty = Pattern::new(0, 0, &[], &[]);
            return QpSolver { p_pat: empty.clone(), a_pat: empty, n: s.n, m_eq: s.m_eq, m_in: 0, solver: None, kkt };
        }
        let p_pat = Pattern::new(s.n, s.n, &s.p_rows, &s.p_cols);
        let mut rows = s.eq_rows.clone();
        rows.extend(s.in_rows.iter().map(|r| r + s.m_eq));
        let mut cols = s.eq_cols.clone();
        cols.extend_from_slice(&s.in_cols);
        let a_pat = Pattern::new(s.m_eq + s.m_in, s.n, &rows, &cols);
        QpSolver { p_pat, a_pat, n: s.n, m_eq: s.m_eq, m_in: s.m_in, solver: None, kkt }
    }

    /// Does the work that depends only on the structure ahead of the first solve: on the KKT path,
    /// QDLDL's ordering and symbolic factorization, on [P = I, A = 0] (quasi-definite whatever the
    /// pattern); the first solve then only refactors. Nothing on the clarabel path.
    pub fn prepare(&mut self) {
        let Some(kkt) = self.kkt.as_mut() else { return };
        let (n, m) = (self.n, self.m_eq);
        let p: Vec<f64> = kkt.p_diagonal.iter().map(|&d| if d { 1.0 } else { 0.0 }).collect();
        let a = vec![0.0; kkt.a_len];
        kkt.factor(n, m, &p, &a);
        // a factor of [P = I, A = 0] is no QP's: nothing for `resolve` to reuse
        kkt.factored = false;
    }

    /// Solves with values listed in the structure's order.
    pub fn solve(&mut self, p: &[f64], q: &[f64], a_eq: &[f64], b_eq: &[f64], a_in: &[f64], b_in: &[f64]) -> QpSolution {
        let (n, meq, min) = (self.n, self.m_eq, self.m_in);
        let failed = |status| QpSolution { status, x: vec![0.0; n], y: vec![0.0; meq], z: vec![0.0; min], iterations: 0 };
        if let Some(kkt) = self.kkt.as_mut() {
            if !kkt.factor(n, meq, p, a_eq) {
                return failed(QpStatus::NumericalError);
            }
            return match kkt.solve(n, q, b_eq) {
                Some((x, y, status)) => QpSolution { status, x, y, z: vec![], iterations: 0 },
                None => failed(QpStatus::NumericalError),
            };
        }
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

impl QpSolver {
    /// Solves again with the P and A of the last [`QpSolver::solve`] and new q and b (a
    /// second-order correction): the KKT path reuses its factorization as it stands, without
    /// re-reading P and A. `NumericalError` when there was no successful solve to reuse.
    pub fn resolve(&mut self, q: &[f64], b_eq: &[f64], b_in: &[f64]) -> QpSolution {
        let (n, meq, min) = (self.n, self.m_eq, self.m_in);
        let failed = |status| QpSolution { status, x: vec![0.0; n], y: vec![0.0; meq], z: vec![0.0; min], iterations: 0 };
        if let Some(kkt) = self.kkt.as_mut() {
            if !kkt.factored {
                return failed(QpStatus::NumericalError);
            }
            return match kkt.solve(n, q, b_eq) {
                Some((x, y, status)) => QpSolution { status, x, y, z: vec![], iterations: 0 },
                None => failed(QpStatus::NumericalError),
            };
        }
        let Some(solver) = self.solver.as_mut() else { return failed(QpStatus::NumericalError) };
        let mut b = b_eq.to_vec();
        b.extend_from_slice(b_in);
        if solver.update_q(&q.to_vec()).is_err() || solver.update_b(&b).is_err() {
            return failed(QpStatus::NumericalError);
        }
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
    fn resolve_matches_a_full_solve_with_the_same_matrices() {
        // min ½xᵀPx + q·x s.t. x0 + x1 + x2 = b (KKT path), and with x0 ≤ c (clarabel path)
        let p = [2.0, 1.0, 3.0, 0.5];
        for m_in in [0, 1] {
            let s = QpStructure {
                n: 3,
                p_rows: vec![0, 1, 2, 0],
                p_cols: vec![0, 1, 2, 1],
                m_eq: 1,
                eq_rows: vec![0, 0, 0],
                eq_cols: vec![0, 1, 2],
                m_in,
                in_rows: vec![0; m_in],
                in_cols: vec![0; m_in],
            };
            let (a_in, b_in) = (vec![1.0; m_in], vec![0.2; m_in]);
            let mut reused = QpSolver::new(&s);
            reused.prepare();
            // nothing solved yet (a prepared ordering is no solve): nothing to reuse
            assert_eq!(reused.resolve(&[0.0; 3], &[1.0], &b_in).status, QpStatus::NumericalError);
            let first = reused.solve(&p, &[1.0, -1.0, 0.5], &[1.0; 3], &[1.0], &a_in, &b_in);
            assert_eq!(first.status, QpStatus::Solved);
            let (q, b) = ([-0.3, 0.8, 0.1], [-2.0]);
            let again = reused.resolve(&q, &b, &b_in);
            let fresh = QpSolver::new(&s).solve(&p, &q, &[1.0; 3], &b, &a_in, &b_in);
            assert_eq!(again.status, QpStatus::Solved);
            for i in 0..3 {
                assert!((again.x[i] - fresh.x[i]).abs() < 1e-9, "m_in {m_in}: {:?} vs {:?}", again.x, fresh.x);
            }
            assert!((again.y[0] - fresh.y[0]).abs() < 1e-9);
            // the first solution differs: the reuse did solve the new QP
            assert!((again.x[0] - first.x[0]).abs() > 1e-3);
        }
    }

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

    /// Without inequality rows the direct KKT path gives clarabel's answers (solution and
    /// multipliers), reuses its factor when only q and b change, and refuses a QP whose P is not
    /// positive definite (as clarabel refuses one that is not positive semidefinite).
    #[test]
    fn kkt_path_matches_clarabel_and_refuses_nonconvex_qps() {
        // min ½xᵀPx + qᵀx s.t. x0 + x1 + x2 = b0, x1 − x2 = b1
        let s = QpStructure {
            n: 3,
            p_rows: vec![0, 1, 2, 0, 1],
            p_cols: vec![0, 1, 2, 1, 2],
            m_eq: 2,
            eq_rows: vec![0, 0, 0, 1, 1],
            eq_cols: vec![0, 1, 2, 1, 2],
            m_in: 0,
            in_rows: vec![],
            in_cols: vec![],
        };
        let a = [1.0, 1.0, 1.0, 1.0, -1.0];
        let p = [2.0, 1.0, 3.0, 0.5, -0.2];
        let mut solver = QpSolver::new(&s);
        for (q, b) in [([1.0, -1.0, 0.5], [1.0, 0.3]), ([0.0, 2.0, -1.0], [-0.5, 0.0])] {
            let sol = solver.solve(&p, &q, &a, &b, &[], &[]);
            let mut one = Qp { n: 3, q: q.to_vec(), b_eq: b.to_vec(), ..Default::default() };
            for ((&r, &c), &v) in s.p_rows.iter().zip(&s.p_cols).zip(&p) {
                one.p.push(r, c, v);
            }
            for ((&r, &c), &v) in s.eq_rows.iter().zip(&s.eq_cols).zip(&a) {
                one.a_eq.push(r, c, v);
            }
            let fresh = one.solve();
            assert_eq!(sol.status, QpStatus::Solved);
            assert_eq!(fresh.status, QpStatus::Solved);
            for i in 0..3 {
                assert!((sol.x[i] - fresh.x[i]).abs() < 1e-8, "{:?} vs {:?}", sol.x, fresh.x);
            }
            for i in 0..2 {
                assert!((sol.y[i] - fresh.y[i]).abs() < 1e-8, "{:?} vs {:?}", sol.y, fresh.y);
            }
            // stationarity Px + q + Aᵀy = 0 and feasibility Ax = b, to round-off
            let mut g = q.to_vec();
            for ((&r, &c), &v) in s.p_rows.iter().zip(&s.p_cols).zip(&p) {
                g[r] += v * sol.x[c];
                if r != c {
                    g[c] += v * sol.x[r];
                }
            }
            let mut ax = [0.0; 2];
            for ((&r, &c), &v) in s.eq_rows.iter().zip(&s.eq_cols).zip(&a) {
                g[c] += v * sol.y[r];
                ax[r] += v * sol.x[c];
            }
            assert!(g.iter().all(|v| v.abs() < 1e-12), "stationarity {g:?}");
            assert!((ax[0] - b[0]).abs() < 1e-12 && (ax[1] - b[1]).abs() < 1e-12, "feasibility {ax:?}");
        }
        // negative curvature along the null space of A, (−2, 1, 1): 4·(−3) + 1 + 1 < 0
        let sol = solver.solve(&[-3.0, 1.0, 1.0, 0.0, 0.0], &[0.0; 3], &a, &[1.0, 0.0], &[], &[]);
        assert_eq!(sol.status, QpStatus::NumericalError);
    }
}
