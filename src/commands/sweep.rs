//! `rpl sweep SCENARIO.toml --planner P --vary … [--set …] [--out DIR] [--jobs N] [--resume]
//! [--shard I/N]` and `rpl sweep --merge DIR… [--out DIR]` (docs/scripting.md): planners over
//! the grid of all combinations of the `--vary` values, in parallel, each finished task (one
//! planner on one point) journaled as it completes.
//!
//! * The grid, the range rules, the validation of points, shards and the journal's format are
//!   [`crate::sweep`]'s: every point is validated before anything runs or is written, and an
//!   invalid point exits 2 naming the point.
//! * `--planner all` runs every planner of the registry ([`PlannerKind::ALL`]: nominal, local,
//!   optimal) on every point: one row per point and planner, in that order within a point.
//! * `--jobs N` threads (default: all cores; `RAYON_NUM_THREADS` is honoured when `--jobs` is not
//!   given), at most the sweep's points or tasks, or the cores, whichever is most
//!   ([`sweep::thread_pool`]); `--jobs 0` exits 2. The output does not depend on N.
//! * The journal `DIR/summary.csv.journal` is created (replacing an earlier one) before the
//!   first task runs, and gets each task's row as soon as it finishes. It is kept after the run:
//!   it is what `--resume` continues and what `--merge` joins (a finished journal resumes to
//!   nothing to do).
//! * `--resume` checks that the journal is this sweep's (planner, shard, grid, scenario; exit 2
//!   naming the first difference), cuts a torn last line, and runs only the tasks it lacks. With
//!   no journal it runs everything.
//! * Output: `DIR/summary.csv` only (no trajectories), default `out/<scenario name>/sweep`
//!   (`…/sweep/shard-I-of-N` for a shard), written atomically once every task has run, from
//!   the journal's rows and the new ones. Its header is the varied keys as spelled, then the
//!   summary columns; one row per point (and planner) in grid order. A point's summary fields are
//!   exactly the row `rpl plan --planner P --set KEY=VALUE…` writes for it (`solve_seconds`
//!   aside): a point that produced no plan (a singularity) has its status and empty result fields.
//! * `--merge DIR…` joins the journals of a sweep's shards (refusing overlaps, gaps and
//!   journals of other sweeps, exit 2) into `DIR/summary.csv` and a whole-grid journal, by
//!   default in `out/<scenario name>/sweep`.
//! * A progress bar on stderr, unless `--quiet` or stderr is not a terminal; a one-line report on
//!   stdout unless `--quiet`. The planners' messages and (`--verbose`) iterations go to stderr
//!   through [`Console`], above the bar.
//! * Exit 0 when every task succeeded; 1 (status `sweep_failed`) naming the failed points
//!   otherwise, after summary.csv is written.

use std::collections::HashSet;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::progress::Console;
use crate::config::{MergeConfig, SweepConfig, Verbosity};
use crate::error::{Error, Result};
use crate::output::journal::Appender;
use crate::output::{atomic, csv_io, journal as journal_file};
use crate::plan::{PlanOptions, PlannerKind};
use crate::sweep::{self, Identity, Journal, Row, Shard, Sweep, Task, journal};
use crate::trajectory::Discard;

/// Failed points listed by name in the error message; the rest are counted.
const LISTED_FAILURES: usize = 10;

fn default_out(name: &str, shard: Shard) -> PathBuf {
    let sweep = Path::new("out").join(name).join("sweep");
    if shard.is_whole() {
        sweep
    } else {
        sweep.join(format!("shard-{}-of-{}", shard.index(), shard.count()))
    }
}

pub fn run(config: &SweepConfig) -> Result<()> {
    let started = Instant::now();
    let planners = sweep::planners(config.planner);
    let label = config.planner.as_str();
    let shard = config.shard.unwrap_or(Shard::WHOLE);
    // the pool validates every point of the grid, then runs this shard's tasks: a thread more
    // than both could never run (docs/outputs.md, "rpl sweep")
    let len = sweep::grid_len(&sweep::parse_axes(&config.vary)?)?;
    let pool = sweep::thread_pool(config.jobs, len.max(shard.len(len) * planners.len()))?;
    let sweep = pool.install(|| Sweep::load(&config.scenario, &config.overrides, &config.vary))?;
    let dir = config.out.clone().unwrap_or_else(|| default_out(&sweep.name, shard));
    let identity = Identity::new(&sweep, config.planner, shard);
    super::check_outputs(&[dir.join("summary.csv"), journal::path(&dir)])?;

    let (resumed, appender) = open_journal(config, &sweep, &identity, &dir)?;
    let done: HashSet<(usize, PlannerKind)> =
        resumed.iter().map(|r| (r.point, r.planner)).collect();
    let tasks: Vec<Task> = shard
        .points(sweep.len)
        .flat_map(|point| planners.iter().map(move |&planner| Task { point, planner }))
        .filter(|t| !done.contains(&(t.point, t.planner)))
        .collect();

    let bar = progress_bar(tasks.len() as u64, config.verbosity);
    // a sweep writes summaries only: the plans' rows are dropped as they are produced
    let console = Arc::new(Console::under(bar.clone(), config.verbosity));
    let options = PlanOptions::observed(console).with_sinks(Arc::new(Discard));
    let journal = Mutex::new((appender, Vec::with_capacity(tasks.len())));
    let result = sweep.run_tasks(&tasks, &options, &pool, &|outcome| {
        let row = Row::new(outcome)?;
        let mut journal = journal.lock().unwrap_or_else(PoisonError::into_inner);
        journal.0.append(&row.journal_record())?;
        journal.1.push(row);
        bar.inc(1);
        Ok(())
    });
    bar.finish_and_clear();
    result?;
    let (_, new_rows) = journal.into_inner().unwrap_or_else(PoisonError::into_inner);
    let ran = new_rows.len();
    let from_journal = resumed.len();
    let mut rows = resumed;
    rows.extend(new_rows);
    identity.sort(&mut rows);

    let path = dir.join("summary.csv");
    atomic::write(&path, summary_bytes(&identity, &rows)?)?;

    let failed = rows.iter().filter(|r| r.failure.is_some()).count();
    if config.verbosity != Verbosity::Quiet {
        let points = shard.len(sweep.len);
        let mut line = format!("sweep {} ({label})", sweep.name);
        if !shard.is_whole() {
            line.push_str(&format!(" shard {shard}: {points} of {} points", sweep.len));
        } else {
            line.push_str(&format!(": {points} point{}", if points == 1 { "" } else { "s" }));
        }
        if planners.len() > 1 {
            line.push_str(&format!(", {} plans", rows.len()));
        }
        line.push_str(&format!(", {failed} failed"));
        if config.resume {
            line.push_str(&format!(" ({ran} planned now, {from_journal} from the journal)"));
        }
        say!(
            "{line}, {} wall on {} thread{}; wrote {}",
            seconds(started.elapsed()),
            pool.current_num_threads(),
            if pool.current_num_threads() == 1 { "" } else { "s" },
            path.display()
        );
    }
    failures(&identity, &rows, &path)
}

/// The rows already in the journal and the journal open for the new ones: with `--resume` and a
/// journal of this sweep, its rows (a torn last line cut off); otherwise none, and a new journal
/// (replacing an earlier one).
fn open_journal(
    config: &SweepConfig,
    sweep: &Sweep,
    identity: &Identity,
    dir: &Path,
) -> Result<(Vec<Row>, Appender)> {
    let path = journal::path(dir);
    let quiet = config.verbosity == Verbosity::Quiet;
    if config.resume {
        let start_over = |e| match e {
            Error::Syntax { path, message } => Error::Syntax {
                path,
                message: format!("{message} (run without --resume to start over)"),
            },
            other => other,
        };
        let found = Journal::read(&path).map_err(start_over)?;
        if let Some(journal) = found {
            if let Some(why) = identity.resume_mismatch(&journal.identity) {
                return Err(Error::Argument(format!(
                    "--resume: {why} ({}; run without --resume to start over)",
                    path.display()
                )));
            }
            journal.check_horizons(&sweep.horizons).map_err(start_over)?;
            if let Some(line) = journal.torn
                && !quiet
            {
                note!(
                    "note: {} line {line} was cut short (the sweep stopped while writing it); \
                     its point runs again",
                    path.display()
                );
            }
            let appender = Appender::open(&path, journal.torn.map(|_| journal.keep))?;
            return Ok((journal.rows, appender));
        }
        if !quiet {
            note!("note: --resume: there is no journal {}; running every point", path.display());
        }
    } else if path.exists() && !quiet {
        note!(
            "note: replacing the journal of an earlier sweep, {} (--resume continues it instead)",
            path.display()
        );
    }
    let mut info = vec![vec!["file".to_string(), config.scenario.display().to_string()]];
    if !sweep.sets().is_empty() {
        let mut sets = vec!["set".to_string()];
        sets.extend(sweep.sets().iter().map(|o| format!("{}={}", o.key, o.value)));
        info.push(sets);
    }
    let appender = Appender::create(&path, &identity.header(&info))?;
    Ok((Vec::new(), appender))
}

/// `rpl sweep --merge DIR…`.
pub fn merge(config: &MergeConfig) -> Result<()> {
    let started = Instant::now();
    let mut journals = Vec::with_capacity(config.dirs.len());
    for dir in &config.dirs {
        let path = journal::path(dir);
        match Journal::read(&path)? {
            Some(journal) => journals.push(journal),
            None => {
                return Err(Error::Argument(format!(
                    "--merge: {} has no sweep journal ({} does not exist)",
                    dir.display(),
                    path.display()
                )));
            }
        }
    }
    let merged = sweep::merge::merge(&journals)?;
    let identity = &merged.identity;
    let dir = config.out.clone().unwrap_or_else(|| default_out(&identity.name, Shard::WHOLE));
    if let Some(input) = config.dirs.iter().find(|d| same_folder(d, &dir)) {
        return Err(Error::Argument(format!(
            "--merge: the output folder {} is one of the folders merged ({}); choose another --out",
            dir.display(),
            input.display()
        )));
    }
    super::check_outputs(&[dir.join("summary.csv"), journal::path(&dir)])?;
    if journal::path(&dir).exists() && config.verbosity != Verbosity::Quiet {
        note!(
            "note: replacing the journal of an earlier sweep, {}, and its summary.csv",
            journal::path(&dir).display()
        );
    }
    let mut info = vec!["merged".to_string()];
    info.extend(config.dirs.iter().map(|d| d.display().to_string()));
    let path = dir.join("summary.csv");
    let mut batch = atomic::Batch::new();
    batch.add(&path, summary_bytes(identity, &merged.rows)?);
    batch.add(
        journal::path(&dir),
        journal_file::bytes(&journal::records(identity, &[info], &merged.rows))?,
    );
    batch.commit()?;

    let failed = merged.rows.iter().filter(|r| r.failure.is_some()).count();
    if config.verbosity != Verbosity::Quiet {
        let mut line = format!(
            "merged {} {} of sweep {} ({}): {} points",
            journals.len(),
            if journals.len() == 1 { "shard" } else { "shards" },
            identity.name,
            identity.planner.as_str(),
            identity.grid_len()
        );
        if identity.planners.len() > 1 {
            line.push_str(&format!(", {} plans", merged.rows.len()));
        }
        say!("{line}, {failed} failed, {}; wrote {}", seconds(started.elapsed()), path.display());
    }
    failures(identity, &merged.rows, &path)
}

/// Whether `a` and `b` name the same existing folder.
fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Exit 1 (`sweep_failed`) naming the failed rows, if any.
fn failures(identity: &Identity, rows: &[Row], path: &Path) -> Result<()> {
    let failed: Vec<&Row> = rows.iter().filter(|r| r.failure.is_some()).collect();
    if failed.is_empty() {
        return Ok(());
    }
    let mut listed: Vec<String> = failed
        .iter()
        .take(LISTED_FAILURES)
        .map(|r| {
            format!(
                "point {} ({}): {}",
                r.point + 1,
                sweep::grid::describe(&identity.axes, r.point),
                r.failure.clone().unwrap_or_default()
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
            "{} of {} {} failed: {}",
            failed.len(),
            rows.len(),
            if identity.planners.len() > 1 { "plans" } else { "points" },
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

/// The bytes of a sweep's summary.csv: `identity`'s header, then the rows' fields.
fn summary_bytes(identity: &Identity, rows: &[Row]) -> Result<Vec<u8>> {
    let records: Vec<Vec<String>> = rows.iter().map(|r| r.fields.clone()).collect();
    csv_io::table_bytes(&identity.columns(), &records)
}
