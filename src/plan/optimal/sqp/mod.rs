//! Sequential quadratic programming for the transcribed problem ([`Nlp`]).
//!
//! Each iteration linearizes the constraints and solves, with clarabel, the QP subproblem
//! min ½ pᵀBp + ∇fᵀp + ½ρ‖A_eq p + c_eq‖² s.t. c_eq + A_eq p = 0, c_in + A_in p ≤ 0
//! on a [`crate::qp::QpSolver`] whose sparsity pattern is fixed for all iterations. B is the
//! Gauss–Newton matrix JᵣᵀJᵣ (J = ½‖r‖²) on the first iteration of a cold start, and the exact
//! Hessian of the Lagrangian (residual and constraint curvature included, [`Nlp::hessian`]) on
//! every other one. The augmented-Lagrangian term vanishes on the linearized constraints, so it
//! leaves the QP's solution unchanged while making it convex (ρ starts at a tenth of the last ρ
//! that worked; when clarabel rejects the QP, ρ = 1e4 is tried once; when that fails too, the
//! reduced Hessian is indefinite, which no ρ mends, and B is replaced by its block-wise PSD
//! part). The step is globalized by a backtracking (Armijo) line search on the ℓ1 merit
//! φ = f + ν(‖c_eq‖₁ + ‖max(0, c_in)‖₁), ν ≥ 1.5·max|multiplier| and otherwise halved towards that, with a second-order
//! correction of the full step and a feasibility restoration (the states re-simulated under the
//! trial control, [`Nlp::project`]). When a linearization is infeasible the iteration switches to
//! the elastic QP (nonnegative slacks v on every inequality, ρ Σ v added to the model, ρ = the
//! merit weight): its step decreases the ℓ1 infeasibility. If the elastic problem becomes
//! stationary while a constraint is still violated, the bounds cannot all be met: status
//! `infeasible`, naming the worst constraint.
//!
//! **Termination** on the unscaled KKT residuals at the iterate, with multipliers y (defects) and
//! z ≥ 0 (inequalities) from the last QP:
//! stationarity ‖∇f + A_eqᵀy + A_inᵀz‖∞ ≤ tol, primal max(‖c_eq‖∞, ‖max(0, c_in)‖∞) ≤ tol,
//! complementarity max_i |z_i c_in,i| ≤ tol (tol = `optimal.tolerance`, default 1e-8).
//!
//! * [`driver`]: the iterations;
//! * [`subproblem`]: the QP model, its ρ and convexification;
//! * [`augment`]: the pattern and values of ρA_eqᵀA_eq;
//! * [`merit`] and [`line_search`]: the globalization;
//! * [`elastic`]: elastic mode and the infeasibility verdict;
//! * [`termination`]: the KKT residuals;
//! * [`settings`], [`solution`], [`timers`]: what goes in and what comes out.

mod augment;
mod driver;
mod elastic;
mod line_search;
mod merit;
mod settings;
mod solution;
mod subproblem;
mod termination;
mod timers;

#[cfg(doc)]
use crate::plan::optimal::nlp::Nlp;
pub use driver::solve;
pub use settings::SqpSettings;
pub use solution::{IterInfo, SqpResult, SqpStatus};
pub use subproblem::Prepared;
pub use termination::Kkt;
pub use timers::{Phase, SqpTimings};
