//! One planner run as the commands see it: the summary row, the plan to write (if any) and why
//! the run counts as failed (if it does). `rpl plan` and `rpl sweep` both go through
//! [`run_planner`].

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::{
    Iteration, Message, Observer, PlanOptions, PlanOutput, PlannerKind, SolveSetup, metrics,
};
use crate::error::Result;
use crate::reactionless::Problem;
use crate::scenario::Scenario;
use crate::trajectory::{Status, Summary};

/// The outcome of one planner run.
pub struct Run {
    pub summary: Summary,
    /// the plan to write (None when it failed, or did not converge and is not accepted)
    pub output: Option<PlanOutput>,
    /// why the run counts as failed (exit 1), if it does
    pub failure: Option<String>,
}

/// Runs planner `kind` on a validated scenario, between the observer's `started` and
/// `finished`. Never panics on a failing plan: the failure is in the returned run.
pub fn run_planner(
    scenario: &Scenario,
    kind: PlannerKind,
    options: &PlanOptions,
    accept_unconverged: bool,
) -> Result<Run> {
    options.observer.started(kind);
    let run = run_observed(scenario, kind, options, accept_unconverged);
    options.observer.finished(kind);
    run
}

/// Passes every event on to the run's observer, counting the SQP iterations it reports (all
/// rounds), so that a run that ends in an error still reports how many it took, and keeping why
/// a solve did not converge, for the run's failure (which `--quiet` still prints).
struct Counting {
    inner: Arc<dyn Observer>,
    iterations: AtomicUsize,
    unconverged: std::sync::Mutex<Option<String>>,
}

impl Observer for Counting {
    fn started(&self, planner: PlannerKind) {
        self.inner.started(planner);
    }

    fn solve_started(&self, planner: PlannerKind, setup: &SolveSetup) {
        self.inner.solve_started(planner, setup);
    }

    fn iteration(&self, planner: PlannerKind, row: &Iteration) {
        // row 0 of each solve is its starting point
        if row.iter > 0 {
            self.iterations.fetch_add(1, Ordering::Relaxed);
        }
        self.inner.iteration(planner, row);
    }

    fn message(&self, planner: PlannerKind, message: &Message<'_>) {
        if let Message::Unconverged { reason, .. } = message {
            let mut kept =
                self.unconverged.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            *kept = Some(reason.to_string());
        }
        self.inner.message(planner, message);
    }

    fn finished(&self, planner: PlannerKind) {
        self.inner.finished(planner);
    }
}

fn run_observed(
    scenario: &Scenario,
    kind: PlannerKind,
    options: &PlanOptions,
    accept_unconverged: bool,
) -> Result<Run> {
    let counting = Arc::new(Counting {
        inner: Arc::clone(&options.observer),
        iterations: AtomicUsize::new(0),
        unconverged: std::sync::Mutex::new(None),
    });
    let options = &PlanOptions { observer: counting.clone(), sinks: Arc::clone(&options.sinks) };
    let problem = Problem::new(scenario);
    problem.check_rows()?;
    let start = std::time::Instant::now();
    match kind.planner().plan(&problem, options) {
        Ok(out) => {
            if let Some(what) = metrics::non_finite(&out) {
                let (iterations, seconds) = (out.summary.iterations, out.summary.solve_seconds);
                let summary =
                    metrics::failed(&problem, kind, Status::NumericalError, iterations, seconds);
                let failure = Some(format!("{kind}: numerical_error: {what}"));
                return Ok(Run { summary, output: None, failure });
            }
            let status = out.summary.status;
            let failure = match status {
                s if s.is_success() => None,
                Status::LimitViolated => Some(format!(
                    "{kind}: limit_violated: {}",
                    out.figures.bound_violation().unwrap_or_default()
                )),
                _ if accept_unconverged => None,
                s => {
                    let kept = counting.unconverged.lock().map(|r| r.clone()).unwrap_or_default();
                    let why = kept.map(|r| format!("{r}; ")).unwrap_or_default();
                    Some(format!(
                        "{kind}: {s}: the plan did not converge ({why}use --accept-unconverged to write it anyway)"
                    ))
                }
            };
            let keep = failure.is_none() || status == Status::LimitViolated;
            Ok(Run { summary: out.summary.clone(), output: keep.then_some(out), failure })
        }
        Err(e) => match e.plan_status() {
            Some(status) => {
                let seconds = start.elapsed().as_secs_f64();
                let iterations = counting.iterations.load(Ordering::Relaxed);
                let summary = metrics::failed(&problem, kind, status, iterations, seconds);
                Ok(Run { summary, output: None, failure: Some(format!("{kind}: {e}")) })
            }
            None => Err(e),
        },
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::sync::{Arc, Mutex};

    use super::*;
    use crate::plan::nominal::ZETA_STEP;
    use crate::plan::{Iteration, Message, Observer, SolveSetup};
    use crate::scenario::{self, Override};

    /// Writes down every event, one line each.
    #[derive(Default)]
    struct Record(Mutex<Vec<String>>);

    impl Record {
        fn push(&self, line: String) {
            self.0.lock().expect("not poisoned").push(line);
        }
    }

    impl Observer for Record {
        fn started(&self, planner: PlannerKind) {
            self.push(format!("started {planner}"));
        }

        fn solve_started(&self, planner: PlannerKind, s: &SolveSetup) {
            self.push(format!("{planner}: {} x {}, {:e}", s.intervals, s.degree, s.tolerance));
        }

        fn iteration(&self, planner: PlannerKind, row: &Iteration) {
            assert!(row.kkt >= row.primal.max(row.dual).max(row.complementarity), "{row:?}");
            self.push(format!("{planner}: iteration {}", row.iter));
        }

        fn message(&self, planner: PlannerKind, message: &Message<'_>) {
            match message {
                Message::Warning(text) => self.push(format!("{planner}: warning {text}")),
                Message::Unconverged { status, reason } => {
                    self.push(format!("{planner}: {status} {reason}"))
                }
            }
        }

        fn finished(&self, planner: PlannerKind) {
            self.push(format!("finished {planner}"));
        }
    }

    fn scenario(name: &str, sets: &[&str]) -> Scenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"));
        let overrides: Vec<Override> =
            sets.iter().map(|s| Override::parse(s).expect("a --set")).collect();
        scenario::load(&path, &overrides).expect("a valid scenario")
    }

    /// Runs `kind` on `scenario` and returns the run and what the observer saw.
    fn observed(scenario: &Scenario, kind: PlannerKind, accept: bool) -> (Run, Vec<String>) {
        let record = Arc::new(Record::default());
        let options = PlanOptions::observed(record.clone());
        let run = run_planner(scenario, kind, &options, accept).expect("a run");
        let events = record.0.lock().expect("not poisoned").clone();
        (run, events)
    }

    #[test]
    fn an_optimal_run_reports_its_setup_its_iterations_and_why_it_stopped() {
        let sc = scenario("paper", &["optimal.max_iterations=2"]);
        let (run, events) = observed(&sc, PlannerKind::Optimal, true);
        assert_eq!(run.summary.status, Status::MaxIterations);
        assert!(run.failure.is_none() && run.output.is_some(), "accepted");
        assert_eq!(events.len(), 7, "{events:#?}");
        assert_eq!(
            events[..5],
            [
                "started optimal",
                "optimal: 30 x 3, 1e-8",
                "optimal: iteration 0",
                "optimal: iteration 1",
                "optimal: iteration 2",
            ]
        );
        let reason = "optimal: max_iterations no convergence in 2 SQP iterations (KKT residual ";
        assert!(events[5].starts_with(reason), "{events:#?}");
        assert_eq!(events[6], "finished optimal");
        // not accepted: the same events, and the run fails naming its status
        let (run, again) = observed(&sc, PlannerKind::Optimal, false);
        assert_eq!(again, events);
        let failure = run.failure.expect("a failure");
        let want = "optimal: max_iterations: the plan did not converge (no convergence in 2 SQP \
                    iterations (KKT residual ";
        assert!(failure.starts_with(want), "{failure}");
        assert!(failure.ends_with("; use --accept-unconverged to write it anyway)"), "{failure}");
    }

    #[test]
    fn a_run_without_a_plan_still_counts_its_sqp_iterations() {
        // arm 1 at full reach: 3 iterations, then the iterate's plan cannot be integrated
        let sets =
            ["target.grapple.0=[3.4999,0.5]", "target.tumble_rate=0", "optimal.max_iterations=3"];
        let (run, events) = observed(&scenario("paper", &sets), PlannerKind::Optimal, true);
        assert!(run.output.is_none(), "no plan");
        assert_eq!(run.summary.status, Status::MaxIterations);
        assert_eq!(run.summary.iterations, 3);
        assert_eq!(events.iter().filter(|e| e.contains(": iteration ")).count(), 4, "0 to 3");
        let failure = run.failure.expect("a failure");
        assert!(failure.contains("its plan cannot be integrated"), "{failure}");
        // a run with a plan: the observer's count is the planner's own
        let (run, events) = observed(&scenario("paper", &[]), PlannerKind::Optimal, false);
        let reported = events.iter().filter(|e| e.contains(": iteration ") && !e.ends_with(" 0"));
        assert_eq!(run.summary.iterations, reported.count());
    }

    #[test]
    fn nominal_warns_through_the_observer_when_zeta_is_not_zero() {
        let sc = scenario("paper", &["plan.zeta=[0.001, 0.0]"]);
        let (run, events) = observed(&sc, PlannerKind::Nominal, false);
        assert_eq!(run.summary.status, Status::Ok);
        let warning = format!("nominal: warning {ZETA_STEP}");
        assert_eq!(events, ["started nominal", warning.as_str(), "finished nominal"]);
        let (_, events) = observed(&scenario("paper", &[]), PlannerKind::Nominal, false);
        assert_eq!(events, ["started nominal", "finished nominal"]);
    }

    #[test]
    fn a_run_that_fails_is_finished_too_and_keeps_its_status() {
        let (run, events) = observed(&scenario("singular", &[]), PlannerKind::Nominal, false);
        assert_eq!(events, ["started nominal", "finished nominal"]);
        assert_eq!(run.summary.status, Status::DegenerateZetaLaw);
        assert!(run.output.is_none() && run.summary.objective.is_none());
        let failure = run.failure.expect("a failure");
        assert!(failure.starts_with("nominal: degenerate_zeta_law at t = "), "{failure}");
    }
}
