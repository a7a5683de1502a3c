//! Termination on the unscaled KKT residuals at the iterate, with multipliers y (defects) and
//! z ≥ 0 (inequalities) from the last QP: stationarity ‖∇f + A_eqᵀy + A_inᵀz‖∞, primal
//! max(‖c_eq‖∞, ‖max(0, c_in)‖∞) and complementarity max_i |z_i c_in,i|, each ≤ tol.

use crate::plan::optimal::nlp::{Linearization, Values};
use crate::qp::QpStructure;

/// The unscaled KKT residuals at an iterate.
#[derive(Debug, Clone, Copy, Default)]
pub struct Kkt {
    pub stationarity: f64,
    pub primal: f64,
    pub complementarity: f64,
}

impl Kkt {
    pub fn max(&self) -> f64 {
        self.stationarity.max(self.primal).max(self.complementarity)
    }

    /// Whether every residual is within `tol`.
    pub(super) fn within(&self, tol: f64) -> bool {
        self.stationarity <= tol && self.primal <= tol && self.complementarity <= tol
    }
}

/// The largest constraint violation max(‖c_eq‖∞, ‖max(0, c_in)‖∞).
pub(super) fn primal(v: &Values) -> f64 {
    let eq = v.c_eq.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    eq.max(v.c_in.iter().fold(0.0f64, |m, c| m.max(*c)))
}

/// y ↦ Aᵀy for a matrix listed as (rows, cols, vals).
fn add_transpose_times(out: &mut [f64], rows: &[usize], cols: &[usize], vals: &[f64], y: &[f64]) {
    for ((&r, &c), &v) in rows.iter().zip(cols).zip(vals) {
        out[c] += v * y[r];
    }
}

/// The KKT residuals of the linearization `lin` for the multipliers (y, z).
pub(super) fn kkt(s: &QpStructure, lin: &Linearization, y: &[f64], z: &[f64]) -> Kkt {
    let mut g = lin.grad.clone();
    add_transpose_times(&mut g, &s.eq_rows, &s.eq_cols, &lin.a_eq, y);
    add_transpose_times(&mut g, &s.in_rows, &s.in_cols, &lin.a_in, z);
    let stationarity = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let complementarity =
        lin.values.c_in.iter().zip(z).fold(0.0f64, |m, (c, z)| m.max((c * z).abs()));
    Kkt { stationarity, primal: primal(&lin.values), complementarity }
}
