//! What an NLP is to the SQP ([`super::sqp`]):
//!
//! minimize f(x) subject to c_eq(x) = 0, c_in(x) ≤ 0,
//!
//! its sizes and sparsity ([`QpStructure`]: the variables, the rows, the listed entries of the
//! Jacobians and of the Hessian's upper triangle), and evaluations of values, first derivatives
//! and the Hessian of the Lagrangian f + yᵀc_eq + zᵀc_in, each into storage the caller owns. What
//! an evaluation keeps for a later one at the same point (a transcription's point jets and
//! curvature blocks) lives in the caller's [`Nlp::Workspace`].

use crate::qp::QpStructure;

/// Objective and constraint values at one point x.
#[derive(Debug, Clone, Default)]
pub struct Values {
    /// ½‖r‖² = J
    pub f: f64,
    /// the ∫KE part of f
    pub ke: f64,
    /// equality residuals (defects), = 0 at a feasible x
    pub c_eq: Vec<f64>,
    /// inequality residuals, ≤ 0 at a feasible x
    pub c_in: Vec<f64>,
}

/// Values and first derivatives at x (and, when asked, the Gauss–Newton Hessian), all listed in
/// the fixed order of [`Nlp::structure`].
#[derive(Debug, Clone, Default)]
pub struct Linearization {
    pub values: Values,
    pub grad: Vec<f64>,
    pub a_eq: Vec<f64>,
    pub a_in: Vec<f64>,
    /// upper triangle of the Gauss–Newton Hessian JᵣᵀJᵣ (positive semidefinite) with
    /// [`Curvature::GaussNewton`], else empty
    pub gauss_newton: Vec<f64>,
}

/// Which Hessian approximation a linearization forms beside the first derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curvature {
    /// none (the SQP takes the exact Hessian of [`Nlp::hessian`] at this point)
    None,
    /// the Gauss–Newton matrix JᵣᵀJᵣ of the objective's residuals
    GaussNewton,
}

/// A sparse NLP as the SQP sees it.
pub trait Nlp {
    /// What evaluations keep between calls (caches keyed by the point); one per solve.
    type Workspace: Send;

    /// An empty workspace for this problem.
    fn workspace(&self) -> Self::Workspace;

    /// Sizes and sparsity: the order in which every derivative is listed.
    fn structure(&self) -> &QpStructure;

    /// The values at x into `out`; false when the model cannot be evaluated at x (a singular
    /// partitioning), `out` then unusable.
    fn values(&self, x: &[f64], out: &mut Values) -> bool;

    /// Values, first derivatives and the Hessian approximation `curvature` at x into `out`;
    /// false when the model cannot be evaluated at x.
    fn linearize(
        &self,
        x: &[f64],
        curvature: Curvature,
        ws: &mut Self::Workspace,
        out: &mut Linearization,
    ) -> bool;

    /// The exact Hessian of the Lagrangian at x for the multipliers y (equalities) and
    /// z (inequalities), or with `convex` the same made positive semidefinite block by block
    /// (eigenvalues clipped at 0), into `out` in the order of the structure's P.
    fn hessian(
        &self,
        x: &[f64],
        y: &[f64],
        z: &[f64],
        convex: bool,
        ws: &mut Self::Workspace,
        out: &mut Vec<f64>,
    ) -> bool;

    /// x with its states replaced by a re-simulation of its control (feasibility restoration);
    /// None when that is impossible.
    fn project(&self, x: &[f64]) -> Option<Vec<f64>>;

    /// A human-readable name of inequality row `row`, for infeasibility reports.
    fn describe_inequality(&self, row: usize) -> String;
}
