//! The local planner (Section IV-A, eq. 13): at each instant ζ̇ minimizes the kinetic energy.
//! θ̇ is affine in ζ̇, so the minimizer has a closed form (the minimum-norm one).

use std::time::Instant;

use super::metrics::{self, Objective};
use super::{PlanOptions, PlanOutput, Planner};
use crate::error::Result;
use crate::model::Scalar;
use crate::reactionless::{Affine, Problem, ZetaLaw, integrate, sample_plan};

/// Instantaneous KE minimum.
#[derive(Debug, Clone, Copy, Default)]
pub struct Local;

/// The unbounded law: ζ̇ = argmin ½ θ̇ᵀHθ̇, minimum norm.
pub struct LocalMin;

impl ZetaLaw for LocalMin {
    fn zeta<D: Scalar>(&self, _: &Problem, affine: &Affine<D>, _: D) -> Vec<D> {
        affine.local_minimizer()
    }
}

impl Planner for Local {
    fn name(&self) -> &'static str {
        "local"
    }

    fn plan(&self, problem: &Problem, _options: &PlanOptions) -> Result<PlanOutput> {
        let start = Instant::now();
        let law = LocalMin;
        let thetas = integrate(problem, &law)?;
        let trajectory = sample_plan(problem, &law, &thetas)?;
        let seconds = start.elapsed().as_secs_f64();
        let summary = metrics::summarize(problem, self.name(), "ok", &trajectory, Objective::KeIntegral, 0, seconds);
        Ok(PlanOutput { trajectory, summary })
    }
}
