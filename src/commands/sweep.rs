//! `rpl sweep SCENARIO.toml --planner P --vary … [--set …] [--out DIR] [--jobs N]` (docs/scripting.md):
//! one planner over the grid of all combinations of the `--vary` values, in parallel.
//!
//! * The grid, the range rules and the validation of points are [`crate::sweep`]'s: every point is
//!   validated before anything runs, and an invalid point exits 2 naming the point.
//! * `--planner all` exits 2: a sweep has one row per point, so one planner (run one sweep per
//!   planner to compare them).
//! * `--jobs N` threads (default: all cores; `RAYON_NUM_THREADS` is honoured when `--jobs` is not
//!   given); `--jobs 0` exits 2. The output does not depend on N.
//! * Output: `DIR/summary.csv` only (no trajectories), default `out/<scenario name>/sweep`,
//!   written atomically once every point has run. Its header is the varied keys as spelled, then
//!   the summary columns; one row per point in grid order. A point's summary fields are exactly
//!   the row `rpl plan --planner P --set KEY=VALUE…` writes for it (`solve_seconds` aside): a point
//!   that produced no plan (a singularity) has its status and empty result fields.
//! * A progress bar on stderr, unless `--quiet` or stderr is not a terminal; a one-line report on
//!   stdout unless `--quiet`. The planners' messages and (`--verbose`) iterations go to stderr
//!   through [`Console`].
//! * Exit 0 when every point succeeded; 1 (status `sweep_failed`) naming the failed points
//!   otherwise, after summary.csv is written.

use std::io::IsTerminal;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::progress::Console;
use crate::config::{SweepConfig, Verbosity};
use crate::error::{Error, Result};
use crate::output::{atomic, csv_io};
use crate::plan::PlanOptions;
use crate::sweep::{self, PointOutcome, Sweep};
use crate::trajectory::{Status, Summary};

/// Failed points listed by name in the error message; the rest are counted.
const LISTED_FAILURES: usize = 10;

pub fn run(config: &SweepConfig) -> Result<()> {
    let started = Instant::now();
    let planner = sweep::planner_name(config.planner)?;
    let pool = sweep::thread_pool(config.jobs)?;
    let sweep = pool.install(|| Sweep::load(&config.scenario, &config.overrides, &config.vary))?;
    let dir =
        config.out.clone().unwrap_or_else(|| Path::new("out").join(&sweep.name).join("sweep"));

    let bar = progress_bar(sweep.len as u64, config.verbosity);
    let options = PlanOptions::observed(Arc::new(Console::under(bar.clone(), config.verbosity)));
    let outcomes = sweep.run(planner, &options, &pool, &|| bar.inc(1));
    bar.finish_and_clear();
    let mut outcomes = outcomes?;

    let path = dir.join("summary.csv");
    let bytes = summary_bytes(&sweep, &mut outcomes)?;
    atomic::write(&path, bytes)?;

    let failed: Vec<usize> =
        (0..outcomes.len()).filter(|&i| outcomes[i].failure.is_some()).collect();
    if config.verbosity != Verbosity::Quiet {
        println!(
            "sweep {} ({planner}): {} points, {} failed, {} wall on {} threads; wrote {}",
            sweep.name,
            outcomes.len(),
            failed.len(),
            seconds(started.elapsed()),
            pool.current_num_threads(),
            path.display()
        );
    }
    if failed.is_empty() {
        return Ok(());
    }
    let mut listed: Vec<String> = failed
        .iter()
        .take(LISTED_FAILURES)
        .map(|&i| {
            format!(
                "point {} ({}): {}",
                i + 1,
                sweep.describe(i),
                outcomes[i].failure.clone().unwrap_or_default()
            )
        })
        .collect();
    if failed.len() > LISTED_FAILURES {
        listed.push(format!(
            "and {} more (see {})",
            failed.len() - LISTED_FAILURES,
            path.display()
        ));
    }
    Err(Error::Failed {
        status: "sweep_failed".into(),
        message: format!(
            "{} of {} points failed: {}",
            failed.len(),
            outcomes.len(),
            listed.join("; ")
        ),
    })
}

fn seconds(d: Duration) -> String {
    format!("{:.2} s", d.as_secs_f64())
}

/// A bar on stderr, hidden when quiet or when stderr is not a terminal.
fn progress_bar(len: u64, verbosity: Verbosity) -> ProgressBar {
    let target = if verbosity == Verbosity::Quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    if let Ok(style) =
        ProgressStyle::with_template("sweep {bar:40} {pos}/{len} points, {elapsed} (eta {eta})")
    {
        bar.set_style(style);
    }
    bar
}

/// The summary row with its result fields emptied and `status` set: for a point whose row
/// cannot be written (a non-finite figure).
fn blank(summary: &Summary, status: Status) -> Summary {
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    Summary::failed(
        &summary.scenario,
        summary.planner,
        status,
        finite(summary.horizon),
        summary.iterations,
        finite(summary.solve_seconds),
    )
}

/// The bytes of the sweep's summary.csv. A row with a non-finite figure is written blank with
/// status `numerical_error`, and its point counts as failed.
fn summary_bytes(sweep: &Sweep, outcomes: &mut [PointOutcome]) -> Result<Vec<u8>> {
    let mut header: Vec<String> = sweep.axes.iter().map(|a| a.key.clone()).collect();
    header.extend(Summary::COLUMNS.iter().map(|c| c.to_string()));
    let mut records = Vec::with_capacity(outcomes.len());
    for outcome in outcomes.iter_mut() {
        // a failed point keeps its row with its status and empty numeric fields (docs/outputs.md),
        // also when it produced a plan (limit_violated, an unconverged optimal)
        if outcome.failure.is_some() {
            outcome.summary = blank(&outcome.summary, outcome.summary.status);
        }
        let fields = match csv_io::summary_record(&outcome.summary) {
            Ok(fields) => fields,
            Err(e) => {
                let status = e.plan_status().unwrap_or(Status::NumericalError);
                outcome.summary = blank(&outcome.summary, status);
                outcome.failure.get_or_insert_with(|| e.to_string());
                csv_io::summary_record(&outcome.summary)?
            }
        };
        let mut record = outcome.values.clone();
        record.extend(fields);
        records.push(record);
    }
    csv_io::table_bytes(&header, &records)
}
