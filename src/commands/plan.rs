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
use crate::plan::{self, PlanOptions};
pub use crate::plan::run::{ALL_PLANNERS, Run, run_planner};
use crate::scenario::{self, Scenario};
use crate::trajectory::Summary;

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
    println!("scenario {} (T = {} s, {} samples)", scenario.name, csv_io::format_f64(scenario.plan.horizon), scenario.plan.samples);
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
