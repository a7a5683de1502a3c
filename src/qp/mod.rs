//! Convex QPs for the planners:
//! minimize ½ xᵀPx + qᵀx  subject to  A_eq x = b_eq,  A_in x ≤ b_in.
//!
//! * [`clarabel`]: the only code that calls clarabel (one-off solves, the reusable
//!   interior-point solver, QDLDL's ordering);
//! * [`kkt`]: the direct KKT path for QP families without inequality rows;
//! * [`csc`]: compressed-column patterns refilled with values listed in a fixed order.
//!
//! Matrices are given as triplets (row, col, value); repeated entries add up. P may be given
//! as its upper triangle or in full (clarabel reads the upper triangle only: entries below the
//! diagonal are dropped here, after their transposes have been added).
//! Duals follow clarabel's convention Px + q + A_eqᵀ y + A_inᵀ z = 0 with z ≥ 0.
//!
//! A family of QPs without inequality rows ([`QpSolver`] on a structure with `m_in = 0`) is one
//! linear KKT system per QP, which clarabel's interior-point method solves in zero iterations by
//! factoring it once. [`QpSolver`] then does that factorization itself ([`kkt`], [`ldl`]: QDLDL's
//! algorithm with its pattern work done once), and reuses it while P and A keep their values.

mod clarabel;
pub mod csc;
mod kkt;
mod ldl;

pub use kkt::KKT_DELTA;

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

impl QpSolution {
    /// No solution: zeros of the QP's sizes and `status`.
    fn failed(status: QpStatus, n: usize, m_eq: usize, m_in: usize) -> QpSolution {
        QpSolution {
            status,
            x: vec![0.0; n],
            y: vec![0.0; m_eq],
            z: vec![0.0; m_in],
            iterations: 0,
        }
    }
}

impl Qp {
    /// Solves the QP with clarabel (quiet, default tolerances tightened for SQP use).
    pub fn solve(&self) -> QpSolution {
        clarabel::solve_once(self)
    }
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

/// A reusable solver for one [`QpStructure`]: the direct KKT path ([`kkt`]) when there are no
/// inequality rows, else a clarabel solver built at the first solve and updated in place after.
pub struct QpSolver {
    n: usize,
    m_eq: usize,
    m_in: usize,
    path: Path,
}

/// How a [`QpSolver`] solves.
enum Path {
    Kkt(Box<kkt::KktSystem>),
    Clarabel(Box<clarabel::Reusable>),
}

impl QpSolver {
    pub fn new(s: &QpStructure) -> QpSolver {
        let path = if s.m_in == 0 {
            Path::Kkt(Box::new(kkt::KktSystem::new(s)))
        } else {
            Path::Clarabel(Box::new(clarabel::Reusable::new(s)))
        };
        QpSolver { n: s.n, m_eq: s.m_eq, m_in: s.m_in, path }
    }

    fn failed(&self) -> QpSolution {
        QpSolution::failed(QpStatus::NumericalError, self.n, self.m_eq, self.m_in)
    }

    /// Does the work that depends only on the structure ahead of the first solve: on the KKT
    /// path, the ordering and symbolic factorization of the KKT matrix; the first solve then
    /// only factors numerically. Nothing on the clarabel path.
    pub fn prepare(&mut self) {
        if let Path::Kkt(kkt) = &mut self.path {
            kkt.prepare(self.n);
        }
    }

    /// Solves with values listed in the structure's order.
    pub fn solve(
        &mut self,
        p: &[f64],
        q: &[f64],
        a_eq: &[f64],
        b_eq: &[f64],
        a_in: &[f64],
        b_in: &[f64],
    ) -> QpSolution {
        let (n, meq) = (self.n, self.m_eq);
        match &mut self.path {
            Path::Kkt(kkt) => {
                if !kkt.factor(n, meq, p, a_eq) {
                    return self.failed();
                }
                self.kkt_solution(q, b_eq)
            }
            Path::Clarabel(solver) => {
                let mut a = a_eq.to_vec();
                a.extend_from_slice(a_in);
                let mut b = b_eq.to_vec();
                b.extend_from_slice(b_in);
                solver.solve(p, q, &a, &b)
            }
        }
    }

    /// Solves again with the P and A of the last [`QpSolver::solve`] and new q and b (a
    /// second-order correction): the KKT path reuses its factorization as it stands, without
    /// re-reading P and A. `NumericalError` when there was no successful solve to reuse.
    pub fn resolve(&mut self, q: &[f64], b_eq: &[f64], b_in: &[f64]) -> QpSolution {
        match &mut self.path {
            Path::Kkt(kkt) => {
                if !kkt.factored {
                    return self.failed();
                }
                self.kkt_solution(q, b_eq)
            }
            Path::Clarabel(solver) => {
                let mut b = b_eq.to_vec();
                b.extend_from_slice(b_in);
                solver.resolve(q, &b)
            }
        }
    }

    /// The KKT path's solution with its present factor.
    fn kkt_solution(&mut self, q: &[f64], b_eq: &[f64]) -> QpSolution {
        let n = self.n;
        let Path::Kkt(kkt) = &mut self.path else {
            return self.failed();
        };
        match kkt.solve(n, q, b_eq) {
            Some((x, y, status)) => QpSolution { status, x, y, z: vec![], iterations: 0 },
            None => self.failed(),
        }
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
                assert!(
                    (again.x[i] - fresh.x[i]).abs() < 1e-9,
                    "m_in {m_in}: {:?} vs {:?}",
                    again.x,
                    fresh.x
                );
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
        for (q, b, c, off) in [
            ([1.0, -1.0], 1.0, 10.0, 0.0),
            ([0.0, 0.0], 2.0, 0.5, 0.3),
            ([-1.0, 2.0], -1.0, 3.0, 0.0),
        ] {
            let sol = solver.solve(&[1.0, 1.0, off], &q, &[1.0, 1.0], &[b], &[1.0], &[c]);
            let mut one =
                Qp { n: 2, q: q.to_vec(), b_eq: vec![b], b_in: vec![c], ..Default::default() };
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
            assert!(
                (ax[0] - b[0]).abs() < 1e-12 && (ax[1] - b[1]).abs() < 1e-12,
                "feasibility {ax:?}"
            );
        }
        // negative curvature along the null space of A, (−2, 1, 1): 4·(−3) + 1 + 1 < 0
        let sol = solver.solve(&[-3.0, 1.0, 1.0, 0.0, 0.0], &[0.0; 3], &a, &[1.0, 0.0], &[], &[]);
        assert_eq!(sol.status, QpStatus::NumericalError);
    }
}
