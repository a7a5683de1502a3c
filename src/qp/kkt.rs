//! The direct path for QPs without inequality rows: one linear KKT system per QP.
//!
//! The quasi-definite [P + δI, Aᵀ; A, −δI] (δ = [`KKT_DELTA`]) is factored with the expected
//! pivot signs (n positive, m negative), the solution is refined against the unregularized
//! system, and a factorization is reused while P and A keep their values (an SQP's second-order
//! correction changes only q and b). A pivot of the wrong sign means P is not positive definite
//! on the null space of A (the QP is not convex): status `NumericalError`, as clarabel reports it.
//! The factorization is [`Ldl`]'s: QDLDL's ordering and arithmetic, with the work that depends
//! on the pattern alone done once per structure.

use super::clarabel::amd_ordering;
use super::csc::Pattern;
use super::ldl::Ldl;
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
    /// the symbolic factorization (once per structure) with the last numeric factor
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
    /// work vectors of the solve's refinement
    work: Refinement,
}

/// The vectors of one solve's iterative refinement, kept between solves.
#[derive(Default)]
struct Refinement {
    rhs: Vec<f64>,
    kx: Vec<f64>,
    r: Vec<f64>,
    r_new: Vec<f64>,
    trial: Vec<f64>,
}

impl KktSystem {
    pub(super) fn new(s: &QpStructure) -> KktSystem {
        let (n, m) = (s.n, s.m_eq);
        // P is given by its upper triangle; the factor and K·x read only that one
        debug_assert!(s.p_rows.iter().zip(&s.p_cols).all(|(r, c)| r <= c));
        let mut rows = s.p_rows.clone();
        let mut cols = s.p_cols.clone();
        rows.extend_from_slice(&s.eq_cols);
        cols.extend(s.eq_rows.iter().map(|r| n + r));
        rows.extend(0..n + m);
        cols.extend(0..n + m);
        let pattern = Pattern::new(n + m, n + m, &rows, &cols);
        KktSystem {
            pattern,
            factor: None,
            factored: false,
            next_nz: vec![],
            diagonal: vec![],
            nz: vec![],
            k_nz: vec![],
            work: Refinement::default(),
        }
    }

    /// The ordering and symbolic factorization, so that the first solve only factors
    /// numerically. Leaves nothing to reuse.
    pub(super) fn prepare(&mut self, n: usize) {
        if self.factor.is_none() {
            self.factor = amd_ordering(&self.pattern).and_then(|p| Ldl::new(&self.pattern, p, n));
        }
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
        self.prepare(n);
        let ok = self.factor.as_mut().is_some_and(|f| f.factor(&self.nz));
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
        let Refinement { rhs, kx, r, r_new, trial } = &mut self.work;
        rhs.clear();
        rhs.extend(q.iter().map(|v| -v).chain(b.iter().copied()));
        let scale = 1.0 + rhs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut x = rhs.clone();
        factor.solve(&mut x);
        // refinement against the unregularized matrix until the residual reaches round-off
        // (1e-12 + 1e-13‖rhs‖∞, clarabel's tolerances) or stops shrinking (halving at least)
        let tol = 1e-12 + 1e-13 * scale;
        let (pattern, k_nz) = (&self.pattern, &self.k_nz);
        // r = rhs − K x in place of r, and its ∞-norm
        let mut residual = |x: &[f64], r: &mut Vec<f64>| -> f64 {
            pattern.sym_mul_into(k_nz, x, kx);
            r.clear();
            r.extend(rhs.iter().zip(kx.iter()).map(|(a, b)| a - b));
            let norm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if norm.is_finite() { norm } else { f64::INFINITY }
        };
        let mut res = residual(&x, r);
        for _ in 0..10 {
            if res <= tol {
                break;
            }
            factor.solve(r);
            trial.clear();
            trial.extend(x.iter().zip(r.iter()).map(|(x, d)| x + d));
            let res_new = residual(trial, r_new);
            if !(res_new < res) {
                break;
            }
            let shrank = res_new <= 0.5 * res;
            std::mem::swap(&mut x, trial);
            std::mem::swap(r, r_new);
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
