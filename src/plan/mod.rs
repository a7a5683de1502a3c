//! The planners, behind one [`Planner`] interface, all built on the reactionless core:
//! [`nominal`] (ζ̇ = `plan.zeta`), [`local`] (instantaneous KE minimum, Section IV-A) and the
//! optimal-control planner (Section IV-B).

pub mod local;
pub mod metrics;
pub mod nominal;
pub mod run;
pub mod optimal;

use crate::config::Verbosity;
use crate::error::Result;
use crate::reactionless::Problem;
use crate::trajectory::{Summary, Trajectory};

/// What every planner is told besides the problem.
#[derive(Debug, Clone, Default)]
pub struct PlanOptions {
    pub verbosity: Verbosity,
}

/// A written plan: its samples and its summary row (status included).
#[derive(Debug, Clone)]
pub struct PlanOutput {
    pub trajectory: Trajectory,
    pub summary: Summary,
}

/// A reactionless planner. `plan` returns `Err` only when no plan could be produced at all
/// (a singularity, a numerical breakdown); a plan with a bad status (limit_violated,
/// max_iterations) is an `Ok` whose summary carries the status.
pub trait Planner {
    /// The planner's name in summary.csv and folder names.
    fn name(&self) -> &'static str;
    fn plan(&self, problem: &Problem, options: &PlanOptions) -> Result<PlanOutput>;
}

/// The planner called `name`, if there is one.
pub fn by_name(name: &str) -> Option<Box<dyn Planner + Send + Sync>> {
    match name {
        "nominal" => Some(Box::new(nominal::Nominal)),
        "local" => Some(Box::new(local::Local)),
        "optimal" => Some(Box::new(optimal::Optimal)),
        _ => None,
    }
}
