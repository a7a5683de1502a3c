//! One planner run as the commands see it: the summary row, the plan to write (if any) and why
//! the run counts as failed (if it does). `rpl plan` and `rpl sweep` both go through [`run_planner`].

use super::{PlanOptions, PlanOutput, by_name, metrics};
use crate::error::{Error, Result};
use crate::reactionless::Problem;
use crate::scenario::Scenario;
use crate::trajectory::Summary;

/// The planners `all` runs, in summary order.
pub const ALL_PLANNERS: [&str; 3] = ["nominal", "local", "optimal"];

/// The outcome of one planner run.
pub struct Run {
    pub summary: Summary,
    /// the plan to write (None when it failed, or did not converge and is not accepted)
    pub output: Option<PlanOutput>,
    /// why the run counts as failed (exit 1), if it does
    pub failure: Option<String>,
}

/// Runs planner `name` on a validated scenario. Never panics on a failing plan: the failure
/// is in the returned run.
pub fn run_planner(scenario: &Scenario, name: &str, options: &PlanOptions, accept_unconverged: bool) -> Result<Run> {
    let problem = Problem::new(scenario);
    let planner = by_name(name).ok_or_else(|| Error::Argument(format!("unknown planner {name}")))?;
    let start = std::time::Instant::now();
    match planner.plan(&problem, options) {
        Ok(out) => {
            if let Some(what) = metrics::non_finite(&out) {
                let summary = metrics::failed(&problem, name, "numerical_error", out.summary.iterations, out.summary.solve_seconds);
                return Ok(Run { summary, output: None, failure: Some(format!("{name}: numerical_error: {what}")) });
            }
            let status = out.summary.status.clone();
            let failure = match status.as_str() {
                "ok" | "converged" => None,
                "limit_violated" => Some(format!(
                    "{name}: limit_violated: {}",
                    metrics::bound_violation(&problem, &out.trajectory).unwrap_or_default()
                )),
                _ if accept_unconverged => None,
                s => Some(format!("{name}: {s}: the plan did not converge (use --accept-unconverged to write it anyway)")),
            };
            let keep = failure.is_none() || status == "limit_violated";
            Ok(Run { summary: out.summary.clone(), output: keep.then_some(out), failure })
        }
        Err(e) => match e.status() {
            Some(status) => {
                let summary = metrics::failed(&problem, name, status, 0, start.elapsed().as_secs_f64());
                Ok(Run { summary, output: None, failure: Some(format!("{name}: {e}")) })
            }
            None => Err(e),
        },
    }
}

