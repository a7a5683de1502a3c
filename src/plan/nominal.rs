//! The nominal planner (Section III): ζ̇(t) = `plan.zeta`, constant.

use std::time::Instant;

use super::metrics::Objective;
use super::{Message, PlanOptions, PlanOutput, Planner, PlannerKind, Written};
use crate::error::Result;
use crate::model::Scalar;
use crate::reactionless::{Problem, ZetaLaw};
use crate::trajectory::Status;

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

/// The warning of a nominal plan whose ζ̇ is not zero.
pub const ZETA_STEP: &str =
    "plan.zeta is not zero: the nominal plan starts the arms with a velocity step";

impl Planner for Nominal {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Nominal
    }

    fn plan(&self, problem: &Problem, options: &PlanOptions) -> Result<PlanOutput> {
        let zeta = &problem.scenario.plan.zeta;
        if zeta.iter().any(|&z| z != 0.0) {
            options.observer.message(self.kind(), &Message::Warning(ZETA_STEP));
        }
        let start = Instant::now();
        // the law's components of ζ̇ (docs/spatial.md "Rows dependent by construction")
        let law = problem.rows.reduce_zeta(zeta);
        let written = Written::plan(problem, &Constant(&law), &*options.sinks)?;
        let seconds = start.elapsed().as_secs_f64();
        let ke = Objective::KeIntegral;
        let summary = written.figures.summary(problem, self.kind(), Status::Ok, ke, 0, seconds);
        Ok(PlanOutput::new(problem, written, summary))
    }
}
