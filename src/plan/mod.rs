//! The planners, behind one [`Planner`] interface, all built on the reactionless core:
//! [`nominal`] (ζ̇ = `plan.zeta`), [`local`] (instantaneous KE minimum, Section IV-A) and the
//! optimal-control planner (Section IV-B).
//!
//! [`PlannerKind`] names the planners of this build; its registry (the `registry!` table below)
//! is the one place a planner is listed. Planners print nothing: what they report while they work
//! goes to the [`Observer`] of their [`PlanOptions`].

pub mod local;
pub mod metrics;
pub mod nominal;
pub mod observe;
pub mod optimal;
pub mod run;

use std::any::Any;
use std::fmt;
use std::sync::Arc;

use crate::error::Result;
use crate::model::RobotModel;
use crate::reactionless::{Problem, ZetaLaw, plan_law_into};
use crate::trajectory::{Collect, SampleSink, SinkFactory, Summary, Trajectory};
use metrics::Figures;
pub use observe::{Iteration, Message, Observer, Silent, SolveSetup};

/// Declares [`PlannerKind`] from the registry's rows: `Kind = "name" => constructor`.
macro_rules! registry {
    ($($(#[$doc:meta])* $kind:ident = $name:literal => $planner:expr,)+) => {
        /// A planner of this build. Its name ([`PlannerKind::as_str`]) is the `planner` column
        /// of summary.csv, the planner's output folder and its `--planner` value.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum PlannerKind {
            $($(#[$doc])* $kind,)+
        }

        impl PlannerKind {
            /// Every planner, in the order `--planner all` runs them and summary.csv lists them.
            pub const ALL: &'static [PlannerKind] = &[$(PlannerKind::$kind),+];

            /// The planner's name.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $(PlannerKind::$kind => $name,)+
                }
            }

            /// The planner itself.
            pub fn planner(self) -> Box<dyn Planner + Send + Sync> {
                match self {
                    $(PlannerKind::$kind => Box::new($planner),)+
                }
            }
        }
    };
}

// The registry: one row per planner, in `--planner all` order. Registering a planner is a row
// here and the planner's own module.
registry! {
    /// ζ̇ = `plan.zeta` (Section III)
    Nominal = "nominal" => nominal::Nominal,
    /// the instantaneous kinetic-energy minimum (Section IV-A)
    Local = "local" => local::Local,
    /// optimal control of ζ̇(t) (Section IV-B)
    Optimal = "optimal" => optimal::Optimal,
}

impl PlannerKind {
    /// The planner called `name`, if this build has one.
    pub fn parse(name: &str) -> Option<PlannerKind> {
        PlannerKind::ALL.iter().copied().find(|k| k.as_str() == name)
    }

    /// Its position in `--planner all` order.
    pub fn rank(self) -> usize {
        PlannerKind::ALL.iter().position(|&k| k == self).unwrap_or(PlannerKind::ALL.len())
    }
}

impl fmt::Display for PlannerKind {
    /// The name, padded like a string (`{:<8}`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.as_str())
    }
}

/// Compares with the name (`planner == "local"`), as a script reading summary.csv would.
impl PartialEq<&str> for PlannerKind {
    fn eq(&self, name: &&str) -> bool {
        self.as_str() == *name
    }
}

/// What every planner is told besides the problem.
#[derive(Clone)]
pub struct PlanOptions {
    /// sees the planner's progress and messages ([`Silent`] by default)
    pub observer: Arc<dyn Observer>,
    /// where the rows of the plans go ([`Collect`] by default: into [`PlanOutput::trajectory`])
    pub sinks: Arc<dyn SinkFactory>,
}

impl PlanOptions {
    /// Options whose progress and messages go to `observer`.
    pub fn observed(observer: Arc<dyn Observer>) -> PlanOptions {
        PlanOptions { observer, sinks: Arc::new(Collect) }
    }

    /// These options with the rows going to sinks of `sinks`.
    pub fn with_sinks(self, sinks: Arc<dyn SinkFactory>) -> PlanOptions {
        PlanOptions { sinks, ..self }
    }
}

impl Default for PlanOptions {
    fn default() -> PlanOptions {
        PlanOptions::observed(Arc::new(Silent))
    }
}

impl fmt::Debug for PlanOptions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PlanOptions").finish_non_exhaustive()
    }
}

/// A written plan: its rows, its figures and its summary row (status included).
#[derive(Debug)]
pub struct PlanOutput {
    /// the rows, when the sink collected them ([`Collect`], the default); no samples otherwise
    pub trajectory: Trajectory,
    /// the sink the rows went to when it was not [`Collect`]'s (a trajectory.csv to commit):
    /// its opener takes it back by downcasting
    pub rows: Rows,
    /// the figures and checks accumulated over the rows
    pub figures: Figures,
    pub summary: Summary,
}

impl PlanOutput {
    pub fn new(problem: &Problem, written: Written, summary: Summary) -> PlanOutput {
        let (trajectory, rows, figures) = written.into_parts(problem);
        PlanOutput { trajectory, rows, figures, summary }
    }
}

/// The sink of a plan's rows, taken back as [`Any`] by the code that opened it.
pub type Rows = Option<Box<dyn Any + Send>>;

/// The rows of one plan, gone to their sink, and the figures accumulated on the way.
pub struct Written {
    pub sink: Box<dyn SampleSink>,
    pub figures: Figures,
}

impl fmt::Debug for Written {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Written").field("figures", &self.figures).finish_non_exhaustive()
    }
}

impl Written {
    /// Integrates and samples `law` ([`plan_law_into`]) into a sink of `sinks`, accumulating
    /// the figures as the rows pass.
    pub fn plan<L: ZetaLaw>(
        problem: &Problem,
        law: &L,
        sinks: &dyn SinkFactory,
    ) -> Result<Written> {
        let robot = problem.robot;
        let mut sink = sinks.open(robot.n_joints(), robot.n_arms(), problem.space())?;
        let mut figures = Figures::default();
        let preparer = sink.preparer();
        plan_law_into(problem, law, preparer.as_deref(), &mut |s, prepared| {
            figures.add(problem, &s);
            match prepared {
                Some(bytes) => sink.push_prepared(s, bytes),
                None => sink.push(s),
            }
        })?;
        Ok(Written { sink, figures })
    }

    /// The rows as a [`Trajectory`] when the sink collected them (and no sink), else no
    /// samples and the sink itself; and the figures.
    pub fn into_parts(self, problem: &Problem) -> (Trajectory, Rows, Figures) {
        let (n_joints, n_arms) = (problem.robot.n_joints(), problem.robot.n_arms());
        match self.sink.into_any().downcast::<Trajectory>() {
            Ok(t) => (*t, None, self.figures),
            Err(sink) => {
                let none = Trajectory::empty(n_joints, n_arms, problem.space());
                (none, Some(sink), self.figures)
            }
        }
    }
}

/// A reactionless planner. `plan` returns `Err` only when no plan could be produced at all
/// (a singularity, a numerical breakdown); a plan with a bad status (limit_violated,
/// max_iterations) is an `Ok` whose summary carries the status.
pub trait Planner {
    /// Which planner this is (its name in summary.csv and folder names).
    fn kind(&self) -> PlannerKind;
    fn plan(&self, problem: &Problem, options: &PlanOptions) -> Result<PlanOutput>;
}

/// The planner called `name`, if there is one.
pub fn by_name(name: &str) -> Option<Box<dyn Planner + Send + Sync>> {
    PlannerKind::parse(name).map(PlannerKind::planner)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_registry_lists_each_planner_once_and_builds_it() {
        use PlannerKind::{Local, Nominal, Optimal};
        assert_eq!(PlannerKind::ALL, [Nominal, Local, Optimal]);
        for (i, &kind) in PlannerKind::ALL.iter().enumerate() {
            assert_eq!(kind.planner().kind(), kind, "the row of {kind} builds its own planner");
            assert_eq!(PlannerKind::parse(kind.as_str()), Some(kind));
            assert_eq!(by_name(kind.as_str()).map(|p| p.kind()), Some(kind));
            assert_eq!(kind.rank(), i);
        }
        let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.as_str()).collect();
        assert_eq!(names, ["nominal", "local", "optimal"]);
        assert_eq!(PlannerKind::parse("all"), None);
        assert_eq!(PlannerKind::parse("Nominal"), None);
        assert!(by_name("newton").is_none());
        assert_eq!(format!("{Local:<8}|{Optimal}"), "local   |optimal");
        assert!(Local == "local" && Local != "optimal");
    }
}
