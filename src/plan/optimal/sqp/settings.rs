//! The SQP's settings and the constants of its globalization.

/// The SQP settings.
#[derive(Debug, Clone, Copy)]
pub struct SqpSettings {
    pub max_iterations: usize,
    pub tolerance: f64,
}

/// How often the elastic weight is raised tenfold when the ℓ1 violation stalls at it before the
/// bounds are declared infeasible.
pub(super) const ELASTIC_RAISES: usize = 2;

/// The smallest and largest weight ρ of the augmented-Lagrangian term.
pub(super) const RHO_MIN: f64 = 1e-2;
pub(super) const RHO_MAX: f64 = 1e4;

/// The largest component (rad, rad/s) an exact-Hessian step may have before the convex model's
/// step replaces it.
pub(super) const STEP_CAP: f64 = 5.0;

/// A step the line search cut to this or less (four halvings) is part of a crawl, which the
/// next iteration may end with the watchdog's relaxed step. The paper scenario's steps are never
/// cut below 1/4, so its iterates do not depend on the watchdog.
pub(super) const CRAWL_STEP: f64 = 0.0625;

/// At most this many step halvings in the line search.
pub(super) const LINE_SEARCH_TRIALS: usize = 40;
