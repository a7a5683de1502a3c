//! `rpl plan`: load the scenario, run the chosen planners, write each plan atomically, print a
//! short summary, and exit 1 when any planner failed (interface.md).
//!
//! Layout: a single planner writes `DIR/trajectory.csv`, `DIR/summary.csv` and
//! `DIR/scenario.toml` (the effective scenario after `--set`, so the run can be reproduced and
//! plotted); `all` writes `DIR/<planner>/{trajectory,summary}.csv` for each planner,
//! `DIR/summary.csv` with one row per planner, and `DIR/scenario.toml`. A planner that produced
//! no plan (singularity, no convergence) gets its summary row and no trajectory.csv.

use std::path::{Path, PathBuf};

use crate::config::{PlanConfig, PlannerChoice, Verbosity};
use crate::error::{Error, Result};
use crate::output::atomic::Batch;
use crate::output::csv_io;
use crate::plan::{self, PlanOptions, PlanOutput, metrics};
use crate::reactionless::Problem;
use crate::scenario::{self, Scenario};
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
    let planner = plan::by_name(name).ok_or_else(|| Error::Argument(format!("unknown planner {name}")))?;
    let start = std::time::Instant::now();
    match planner.plan(&problem, options) {
        Ok(out) => {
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

fn default_out(scenario: &Scenario, choice: PlannerChoice) -> PathBuf {
    let base = Path::new("out").join(&scenario.name);
    match choice {
        PlannerChoice::All => base,
        PlannerChoice::Nominal => base.join("nominal"),
        PlannerChoice::Local => base.join("local"),
        PlannerChoice::Optimal => base.join("optimal"),
    }
}

/// The planner names a choice stands for.
pub fn planner_names(choice: PlannerChoice) -> Vec<&'static str> {
    match choice {
        PlannerChoice::All => ALL_PLANNERS.iter().copied().filter(|n| plan::by_name(n).is_some()).collect(),
        PlannerChoice::Nominal => vec!["nominal"],
        PlannerChoice::Local => vec!["local"],
        PlannerChoice::Optimal => vec!["optimal"],
    }
}

pub fn run(config: &PlanConfig) -> Result<()> {
    let scenario = scenario::load(&config.scenario, &config.overrides)?;
    let names = planner_names(config.planner);
    let dir = config.out.clone().unwrap_or_else(|| default_out(&scenario, config.planner));
    let options = PlanOptions { verbosity: config.verbosity };
    if names.contains(&"nominal") && scenario.plan.zeta.iter().any(|&z| z != 0.0) && config.verbosity != Verbosity::Quiet {
        eprintln!("warning: plan.zeta is not zero: the nominal plan starts the arms with a velocity step");
    }

    let mut runs = Vec::with_capacity(names.len());
    for name in &names {
        runs.push(run_planner(&scenario, name, &options, config.accept_unconverged)?);
    }

    let mut batch = Batch::new();
    let mut stale = Vec::new();
    let single = config.planner != PlannerChoice::All;
    for run in &runs {
        let sub = if single { dir.clone() } else { dir.join(&run.summary.planner) };
        match &run.output {
            Some(out) => batch.add(sub.join("trajectory.csv"), csv_io::trajectory_bytes(&out.trajectory)?),
            None => stale.push(sub.join("trajectory.csv")),
        }
        if !single {
            batch.add(sub.join("summary.csv"), csv_io::summary_bytes(std::slice::from_ref(&run.summary))?);
        }
    }
    let rows: Vec<Summary> = runs.iter().map(|r| r.summary.clone()).collect();
    batch.add(dir.join("summary.csv"), csv_io::summary_bytes(&rows)?);
    batch.add(dir.join("scenario.toml"), scenario.source.clone().into_bytes());
    batch.commit()?;
    for path in stale {
        // a failed planner must not leave an earlier run's plan looking current
        if path.exists() {
            std::fs::remove_file(&path).map_err(|source| Error::Write { path: path.clone(), source })?;
        }
    }

    if config.verbosity != Verbosity::Quiet {
        print_summary(&scenario, &rows, &dir);
    }
    let mut failures: Vec<String> = runs.iter().filter_map(|r| r.failure.clone()).collect();
    if config.verify {
        for run in &runs {
            if let Some(out) = &run.output {
                let sub = if single { dir.clone() } else { dir.join(&run.summary.planner) };
                if let Err(e) = super::simulate::verify(&scenario, &out.trajectory, &sub, config.verbosity) {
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

fn fmt(x: Option<f64>, prec: usize) -> String {
    x.map_or_else(|| "-".to_string(), |v| format!("{v:.prec$}"))
}

fn fmt_e(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), |v| format!("{v:.1e}"))
}

fn print_summary(scenario: &Scenario, rows: &[Summary], dir: &Path) {
    println!("scenario {} (T = {} s, {} samples)", scenario.name, scenario.plan.horizon, scenario.plan.samples);
    println!(
        "{:<8} {:<18} {:>10} {:>12} {:>10} {:>10} {:>9} {:>9} {:>8}",
        "planner", "status", "objective", "ke_integral", "energy_J", "peak_W", "max|w0|", "capture", "time_s"
    );
    for r in rows {
        println!(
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
    println!("wrote {}", dir.display());
}
