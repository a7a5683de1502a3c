//! The only module that talks to clarabel: convex QPs
//! minimize ½ xᵀPx + qᵀx  subject to  A_eq x = b_eq,  A_in x ≤ b_in.
//!
//! Matrices are given as triplets (row, col, value); repeated entries add up. P may be given
//! as its upper triangle or in full (clarabel reads the upper triangle only: entries below the
//! diagonal are dropped here, after their transposes have been added, see library-notes.md).
//! Duals follow clarabel's convention Px + q + A_eqᵀ y + A_inᵀ z = 0 with z ≥ 0.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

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
        let settings = match DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12)
            .max_iter(200)
            .build()
        {
            Ok(s) => s,
            Err(_) => return failed(QpStatus::NumericalError),
        };
        let mut solver = match DefaultSolver::new(&pm, &self.q, &am, &b, &cones, settings) {
            Ok(s) => s,
            Err(_) => return failed(QpStatus::NumericalError),
        };
        solver.solve();
        let sol = &solver.solution;
        let status = match sol.status {
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => QpStatus::Infeasible,
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => QpStatus::Unbounded,
            SolverStatus::MaxIterations | SolverStatus::MaxTime => QpStatus::MaxIterations,
            _ => QpStatus::NumericalError,
        };
        QpSolution {
            status,
            x: sol.x.clone(),
            y: sol.z[..meq].to_vec(),
            z: sol.z[meq..].to_vec(),
            iterations: sol.iterations,
        }
    }
}
