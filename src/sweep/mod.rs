//! Parameter sweeps (`rpl sweep`, docs/scripting.md): `--vary` axes, the grid of their
//! combinations and its shards, validation of every point, running planners over the grid in
//! parallel, the journal of finished tasks, and the merge of shards.
//!
//! | module | role |
//! |---|---|
//! | [`spec`] | `--vary` specs → [`Axis`]: a key and its values as text |
//! | [`grid`] | the grid's order, a point's values, [`Shard`]s (`--shard I/N`) |
//! | [`runner`] | [`Sweep`]: scenario, `--set`s and grid, every point valid; running [`Task`]s |
//! | [`journal`] | `summary.csv.journal`: the sweep's [`Identity`], a [`Row`] per finished task |
//! | [`merge`] | joining the journals of a sweep's shards |
//!
//! This module writes no file and prints nothing: `commands::sweep` writes the journal (through
//! `output::journal`) and summary.csv, and prints the report.
//!
//! # `--vary` specs
//! * `KEY=START:STOP:STEP`: START + i·STEP for i = 0, 1, … while ≤ STOP + 1e-9·|STEP| (STOP is
//!   included despite rounding: `0:1:0.1` has 11 values). START, STOP and STEP are read like a
//!   `--set` VALUE (TOML numbers). When all three are integers the values are integers
//!   (`20:40:5` → `20, 25, 30, 35, 40`), computed exactly; otherwise they are floats, written as
//!   the shortest text that reads back to the same f64 and always with a `.` or an exponent, so
//!   TOML reads them as floats (`0:1:0.5` → `0.0, 0.5, 1.0`; `0:0.3:0.1` →
//!   `…, 0.30000000000000004`, which is exactly START + 3·STEP).
//!   STEP ≤ 0, a non-finite number, or START > STOP (an empty range) are rejected.
//! * `KEY=V1,V2,…`: the values as written (trimmed), each read like a `--set` VALUE (a TOML value,
//!   otherwise a bare string). Commas inside brackets, braces or quotes do not split, so
//!   `arms.0.joint_angles_deg=[80,-30,-30],[70,-20,-20]` is a list of two arrays. A single value
//!   is a one-point axis. An empty list or an empty item is rejected.
//! * A value with a `:` outside quotes and brackets is read as a range; quote a string that
//!   contains one (`name="a:b"`). A list whose items contain such a `:` is rejected as ambiguous.
//! * Two axes on one value are rejected: the same KEY twice, as `--set` reads it (its dotted
//!   segments trimmed, an index as its number: `arms.01` is `arms.1`), or a KEY inside another
//!   (`arms.0.links.0.mass` and `arms.0.links`), whose values would overwrite each other's.
//!
//! All of these are [`Error::Argument`]s naming the spec (exit 2). The grid is capped at
//! [`MAX_POINTS`] points so no input can ask for an absurd allocation.
//!
//! # Grid and scenarios
//! The grid is every combination of the axes' values; the first axis is the outermost loop, the
//! last varies fastest. A point's scenario is the scenario file's text with the user's `--set`
//! overrides applied first, then the point's values as overrides (so a varied key wins over a
//! `--set` of the same key), validated by the scenario layer.
//!
//! **Every point of the whole grid is validated before any planner runs**, also by a shard (so
//! every shard of a bad grid refuses it alike). A point that the scenario layer rejects (e.g. a
//! grapple point beyond the arm's reach) is bad input, exactly as the same `rpl plan --set …`
//! would be: the sweep exits 2 with the scenario layer's message followed by the point
//! (`… (sweep point 7 of 15: plan.horizon=30, target.tumble_rate=0.01)`), and nothing is planned
//! or written. Only failures while planning (exit 1 territory: a singularity, no convergence, a
//! limit) become failed rows.
//!
//! # Running
//! A task is one planner on one point; `--planner all` gives each point one task per planner
//! ([`planners`]). [`Sweep::run_tasks`] runs tasks on a rayon pool of `jobs` threads (at most the
//! number of tasks or of cores, whichever is larger: [`thread_pool`]) and hands
//! each outcome over as it completes; the rows are put in grid order (planners in
//! [`planners`]' order within a point) at the end, so the output does not depend on `--jobs` or
//! on the scheduling (except the `solve_seconds` timings).

pub mod grid;
pub mod journal;
pub mod merge;
pub mod runner;
pub mod spec;

pub use grid::{MAX_POINTS, Shard, grid, grid_len, point_values};
pub use journal::{Identity, Journal, Row};
pub use runner::{PointOutcome, Sweep, Task};
pub use spec::{Axis, parse_axes, parse_vary};

use crate::config::PlannerChoice;
use crate::error::{Error, Result};
use crate::plan::PlannerKind;

/// The planners a `--planner` choice runs, in the order of their rows within a point: one, or
/// for `all` every planner of the registry in [`PlannerKind::ALL`] order.
pub fn planners(choice: PlannerChoice) -> Vec<PlannerKind> {
    choice.kinds()
}

/// A rayon pool of `jobs` threads (None: `RAYON_NUM_THREADS`, else rayon's default, one per
/// core) for a sweep that can run `tasks` tasks at once. `Some(0)` is an [`Error::Argument`].
///
/// The pool is capped at `tasks` or the number of cores, whichever is larger (docs/outputs.md,
/// "rpl sweep"): a thread beyond both could never run, since a task's own parallel work (its
/// samples) needs no more threads than there are cores.
pub fn thread_pool(jobs: Option<usize>, tasks: usize) -> Result<rayon::ThreadPool> {
    if jobs == Some(0) {
        return Err(Error::Argument("--jobs must be at least 1".into()));
    }
    let from_env =
        || std::env::var("RAYON_NUM_THREADS").ok()?.trim().parse::<usize>().ok().filter(|&n| n > 0);
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    // 0: rayon's default, one thread per core, within the cap
    let threads = jobs.or_else(from_env).map_or(0, |n| n.min(tasks.max(cores)));
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::Failed {
        status: "failed".into(),
        message: format!("cannot start the sweep's threads: {e}"),
    })
}
