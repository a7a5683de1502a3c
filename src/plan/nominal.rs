//! The nominal planner (Section III): ζ̇(t) = `plan.zeta`, constant.

use std::time::Instant;

use super::metrics::{self, Objective};
use super::{PlanOptions, PlanOutput, Planner};
use crate::error::Result;
use crate::model::Scalar;
use crate::reactionless::{Problem, ZetaLaw, plan_law};

/// ζ̇ = `plan.zeta` at every instant.
#[derive(Debug, Clone, Copy, Default)]
pub struct Nominal;

/// ζ̇ = the given constant (the nominal law; also the optimal planner's fallback guess).
pub struct Constant<'a>(pub &'a [f64]);

impl ZetaLaw for Constant<'_> {
    fn open_loop_into<D: Scalar>(&self, _: D, zeta: &mut Vec<D>) -> bool {
        zeta.clear();
        zeta.extend(self.0.iter().map(|&z| D::c(z)));
        true
    }
}

impl Planner for Nominal {
    fn name(&self) -> &'static str {
        "nominal"
    }

    fn plan(&self, problem: &Problem, _options: &PlanOptions) -> Result<PlanOutput> {
        let start = Instant::now();
        let law = Constant(&problem.scenario.plan.zeta);
        let trajectory = plan_law(problem, &law)?;
        let seconds = start.elapsed().as_secs_f64();
        let summary = metrics::summarize(problem, self.name(), "ok", &trajectory, Objective::KeIntegral, 0, seconds);
        Ok(PlanOutput { trajectory, summary })
    }
}
