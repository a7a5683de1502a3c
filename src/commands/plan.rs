//! `rpl plan`: load the scenario, run the chosen planners, write each plan atomically, print a
//! short summary, and exit 1 when any planner failed (docs/outputs.md). The planners' progress
//! and messages go to stderr through [`Console`].
//!
//! Layout: a single planner writes `DIR/trajectory.csv`, `DIR/summary.csv` and
//! `DIR/scenario.toml` (the effective scenario after `--set`, so the run can be reproduced and
//! plotted); `all` writes `DIR/<planner>/{trajectory,summary}.csv` for each planner,
//! `DIR/summary.csv` with one row per planner, and `DIR/scenario.toml`. A planner that produced
//! no plan (singularity, no convergence) gets its summary row and no trajectory.csv.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::progress::Console;
use crate::config::{PlanConfig, PlannerChoice, Verbosity};
use crate::error::{Error, Result};
use crate::output::atomic::{Batch, Staged};
use crate::output::csv_io::{self, TrajectoryFile, TrajectoryFiles};
use crate::output::simulation;
pub use crate::plan::run::{Run, run_planner};
use crate::plan::{PlanOptions, PlanOutput, PlannerKind};
use crate::scenario::{self, Scenario};
use crate::trajectory::Summary;

fn default_out(scenario: &Scenario, choice: PlannerChoice) -> PathBuf {
    let base = Path::new("out").join(&scenario.name);
    match choice {
        PlannerChoice::All => base,
        PlannerChoice::One(kind) => base.join(kind.as_str()),
    }
}

pub fn run(config: &PlanConfig) -> Result<()> {
    // the scenario as read (a URDF scenario keeps its URDF description, which the simulator of
    // --verify builds its own robot from) and as the planners take it
    let read = scenario::load_any(&config.scenario, &config.overrides)?;
    let scenario = read.clone().into_scenario();
    // bad input before anything is planned or written: a task along a row of C dependent by
    // construction (docs/spatial.md)
    crate::reactionless::Problem::new(&scenario).check_rows()?;
    let kinds = config.planner.kinds();
    let dir = config.out.clone().unwrap_or_else(|| default_out(&scenario, config.planner));
    let options = PlanOptions::observed(Arc::new(Console::new(config.verbosity)));

    let single = config.planner != PlannerChoice::All;
    let folder = |kind: PlannerKind| if single { dir.clone() } else { dir.join(kind.as_str()) };
    let mut outputs = vec![dir.join("summary.csv"), dir.join("scenario.toml")];
    for &kind in &kinds {
        outputs.push(folder(kind).join("trajectory.csv"));
        if !single {
            outputs.push(folder(kind).join("summary.csv"));
        }
        if config.verify {
            outputs.extend(simulation::paths(&folder(kind)));
        }
    }
    super::check_outputs(&outputs)?;
    check_not_input(&config.scenario, &dir.join("scenario.toml"))?;
    // each plan's rows stream to a temporary trajectory.csv as they are produced; the batch
    // below renames them into place with the summaries once every planner is done
    let mut runs = Vec::with_capacity(kinds.len());
    for &kind in &kinds {
        let files = TrajectoryFiles { path: folder(kind).join("trajectory.csv") };
        let options = options.clone().with_sinks(Arc::new(files));
        runs.push(run_planner(&scenario, kind, &options, config.accept_unconverged)?);
    }

    let mut batch = Batch::new();
    for run in &mut runs {
        let sub = folder(run.summary.planner);
        match &mut run.output {
            Some(out) => batch.add_staged(staged(out)?),
            // a failed planner must not leave an earlier run's plan looking current
            None => batch.remove(sub.join("trajectory.csv")),
        }
        // nor an earlier plan's verification beside a new plan (--verify writes this one's)
        batch.remove(sub.join("simulation.csv"));
        batch.remove(sub.join("verification.csv"));
        if !single {
            batch.add(
                sub.join("summary.csv"),
                csv_io::summary_bytes(std::slice::from_ref(&run.summary))?,
            );
        }
    }
    let rows: Vec<Summary> = runs.iter().map(|r| r.summary.clone()).collect();
    batch.add(dir.join("summary.csv"), csv_io::summary_bytes(&rows)?);
    batch.add(dir.join("scenario.toml"), scenario.source.clone().into_bytes());
    batch.commit()?;

    if config.verbosity != Verbosity::Quiet {
        print_summary(&scenario, &rows, &dir);
    }
    let mut failures: Vec<String> = runs.iter().filter_map(|r| r.failure.clone()).collect();
    if config.verify {
        for run in &runs {
            if run.output.is_some() {
                // the plan as written: its rows went to the file, which reads back exactly
                let sub = folder(run.summary.planner);
                let plan = csv_io::read_trajectory(&sub.join("trajectory.csv"))?;
                if let Err(e) = super::simulate::verify(&read, &plan, &sub, config.verbosity) {
                    if e.is_bad_input() {
                        return Err(e);
                    }
                    failures.push(format!("{}: {e}", run.summary.planner));
                }
            }
        }
    }
    if failures.is_empty() { Ok(()) } else { Err(Error::Runs(failures)) }
}

/// Bad input when `written` (the scenario.toml of --out) is the scenario file being planned:
/// rpl writes the scenario as planned there (its `--set`s applied, its comments gone), which
/// would replace the user's file.
fn check_not_input(scenario: &Path, written: &Path) -> Result<()> {
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same(scenario, written) {
        return Err(Error::Argument(format!(
            "--out: {} is the scenario being planned, which rpl would replace with the scenario as planned \
             (choose another --out)",
            written.display()
        )));
    }
    Ok(())
}

/// The streamed trajectory.csv of a plan, complete and waiting to be renamed into place.
fn staged(out: &mut PlanOutput) -> Result<Staged> {
    match out.rows.take().map(|rows| rows.downcast::<TrajectoryFile>()) {
        Some(Ok(file)) => file.finish(),
        _ => Err(Error::Failed {
            status: "numerical_error".into(),
            message: "the plan's rows did not go to its trajectory.csv".into(),
        }),
    }
}

fn fmt(x: Option<f64>, prec: usize) -> String {
    x.map_or_else(|| "-".to_string(), |v| format!("{v:.prec$}"))
}

fn fmt_e(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), |v| format!("{v:.1e}"))
}

fn print_summary(scenario: &Scenario, rows: &[Summary], dir: &Path) {
    say!(
        "scenario {} (T = {} s, {} samples)",
        scenario.name,
        csv_io::format_f64(scenario.plan.horizon),
        scenario.plan.samples
    );
    say!(
        "{:<8} {:<18} {:>10} {:>12} {:>10} {:>10} {:>9} {:>9} {:>8}",
        "planner",
        "status",
        "objective",
        "ke_integral",
        "energy_J",
        "peak_W",
        "max|w0|",
        "capture",
        "time_s"
    );
    for r in rows {
        say!(
            "{:<8} {:<18} {:>10} {:>12} {:>10} {:>10} {:>9} {:>9} {:>8.3}",
            r.planner,
            r.status,
            fmt(r.objective, 6),
            fmt(r.ke_integral, 6),
            fmt(r.actuator_energy, 6),
            fmt(r.peak_power, 6),
            fmt_e(r.max_base_rate),
            fmt_e(r.capture_pos_err),
            r.solve_seconds
        );
    }
    say!("wrote {}", dir.display());
}
