//! The ℓ1 merit function φ = f + ν(‖c_eq‖₁ + ‖max(0, c_in)‖₁) and its Armijo test.

use crate::plan::optimal::nlp::Values;

/// ‖c_eq‖₁ + ‖max(0, c_in)‖₁.
pub(super) fn violation(v: &Values) -> f64 {
    v.c_eq.iter().map(|c| c.abs()).sum::<f64>() + v.c_in.iter().map(|c| c.max(0.0)).sum::<f64>()
}

/// φ = f + ν·violation of the point with values `v`, for weight ν.
pub(super) fn phi(v: &Values, nu: f64) -> f64 {
    v.f + nu * violation(v)
}

/// φ at the iterate and its directional derivative along the step, for weight ν.
#[derive(Debug, Clone, Copy)]
pub(super) struct Merit {
    pub(super) nu: f64,
    pub(super) phi0: f64,
    pub(super) dphi: f64,
}

impl Merit {
    /// The merit of the iterate with values `v0`, gradient `grad` and step `p`: the
    /// directional derivative is ∇fᵀp − ν‖c‖₁ (clipped at 0).
    pub(super) fn new(nu: f64, v0: &Values, grad: &[f64], p: &[f64]) -> Merit {
        let viol0 = violation(v0);
        let phi0 = v0.f + nu * viol0;
        let gp: f64 = grad.iter().zip(p).map(|(g, p)| g * p).sum();
        Merit { nu, phi0, dphi: (gp - nu * viol0).min(0.0) }
    }

    /// Whether a trial point with values `v` at step length `alpha` decreases φ enough
    /// (Armijo, c = 1e-4), or leaves it unchanged to round-off.
    pub(super) fn accepts(&self, v: &Values, alpha: f64) -> bool {
        let phi = phi(v, self.nu);
        phi <= self.phi0 + 1e-4 * alpha * self.dphi
            || (phi - self.phi0).abs() <= 1e-14 * self.phi0.abs().max(1.0)
    }
}

/// The ℓ1 merit weight ν for a step whose multipliers reach `lam_max` in magnitude, given the
/// last iteration's weight `nu`: 1.5·`lam_max` (so that the step descends on the merit) plus half
/// of the last weight's excess over that (Powell's update, Lecture Notes in Math. 630, 1978;
/// docs/planners.md, Globalization). Kept far above the multipliers, ν turns the merit into a
/// feasibility measure: the line search refuses the restorations (their RK4 states leave defects
/// of their own) and cuts every step whose defects grow quadratically along it, and the SQP
/// crawls.
pub(super) fn merit_weight(nu: f64, lam_max: f64) -> f64 {
    (1.5 * lam_max).max(0.5 * (nu + 1.5 * lam_max))
}
