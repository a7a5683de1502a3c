//! The direct path for QPs without inequality rows: one linear KKT system per QP.
//!
//! The quasi-definite [P + δI, Aᵀ; A, −δI] (δ = [`KKT_DELTA`]) is factored with the expected
//! pivot signs (n positive, m negative), the solution is refined against the unregularized
//! system, and a factorization is reused while P and A keep their values (an SQP's second-order
//! correction changes only q and b). A pivot of the wrong sign means P is not positive definite
//! on the null space of A (the QP is not convex): status `NumericalError`, as clarabel reports it.

use super::clarabel::Ldl;
use super::csc::Pattern;
use super::{QpStatus, QpStructure};

/// δ of the quasi-definite KKT matrix [P + δI, Aᵀ; A, −δI] (iterative refinement removes its
/// effect on the solution).
pub const KKT_DELTA: f64 = 1e-9;

/// The KKT matrix of an equality-constrained QP family, its factor and the values it was
/// factored for.
pub(super) struct KktSystem {
    /// upper triangle of the (n + m)² KKT matrix, listed as P's entries, then Aᵀ's, then the
    /// whole diagonal (the ±δ)
    pattern: Pattern,
    factor: Option<Ldl>,
    /// whether `nz` holds the values of a successful factorization
    pub(super) factored: bool,
    /// the next regularized values, compared with `nz` before refactoring
    next_nz: Vec<f64>,
    /// ±δ on the diagonal (n of +δ, then m of −δ)
    diagonal: Vec<f64>,
    /// compressed values of the regularized KKT matrix (the factored one), and of the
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
    pub(super) fn new(s: &QpStructure) -> KktSystem {
        let (n, m) = (s.n, s.m_eq);
        let mut rows = s.p_rows.clone();
        let mut cols = s.p_cols.clone();
        rows.extend_from_slice(&s.eq_cols);
        cols.extend(s.eq_rows.iter().map(|r| n + r));
        rows.extend(0..n + m);
        cols.extend(0..n + m);
        let pattern = Pattern::new(n + m, n + m, &rows, &cols);
        let all = (0..pattern.nnz()).collect();
        let p_diagonal = s.p_rows.iter().zip(&s.p_cols).map(|(r, c)| r == c).collect();
        KktSystem {
            pattern,
            factor: None,
            factored: false,
            next_nz: vec![],
            diagonal: vec![],
            nz: vec![],
            k_nz: vec![],
            all,
            p_diagonal,
            a_len: s.eq_rows.len(),
        }
    }

    /// The ordering and symbolic factorization, done on [P = I, A = 0] (quasi-definite whatever
    /// the pattern), so that the first solve only refactors. Leaves nothing to reuse.
    pub(super) fn prepare(&mut self, n: usize, m: usize) {
        let p: Vec<f64> = self.p_diagonal.iter().map(|&d| if d { 1.0 } else { 0.0 }).collect();
        let a = vec![0.0; self.a_len];
        self.factor(n, m, &p, &a);
        // a factor of [P = I, A = 0] is no QP's
        self.factored = false;
    }

    /// Factors the KKT matrix for (P, A) unless it already is; false when the factorization
    /// fails or a pivot has the wrong sign.
    pub(super) fn factor(&mut self, n: usize, m: usize, p: &[f64], a: &[f64]) -> bool {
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
            Some(f) => f.refactor(&self.all, &self.nz),
            None => match Ldl::new(&self.pattern, &self.nz, n, m) {
                Some(f) => {
                    self.factor = Some(f);
                    true
                }
                None => false,
            },
        };
        // QDLDL replaces a pivot of the wrong sign (or a vanishing one) by ±δ and counts it
        let ok = ok && self.factor.as_ref().is_some_and(|f| f.regularized() == 0);
        if ok {
            self.factored = true;
        }
        ok
    }

    /// Solves [P Aᵀ; A 0][x; y] = [−q; b] with the current factor and iterative refinement.
    pub(super) fn solve(
        &mut self,
        n: usize,
        q: &[f64],
        b: &[f64],
    ) -> Option<(Vec<f64>, Vec<f64>, QpStatus)> {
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
