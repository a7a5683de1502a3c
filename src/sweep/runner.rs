//! A validated sweep ([`Sweep`]: the scenario text, the `--set` overrides and the grid, every point
//! checked) and the running of its tasks (one planner on one point) on a rayon pool.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

use rayon::prelude::*;

use super::grid::{self, grid_len, point_values};
use super::journal::Fnv1a64;
use super::spec::{Axis, parse_axes};
use crate::config::VarySpec;
use crate::error::{Error, Result};
use crate::plan::run::run_planner;
use crate::plan::{PlanOptions, PlannerKind};
use crate::scenario::{self, Override, Scenario};
use crate::trajectory::Summary;

/// One unit of work: a planner on a grid point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Task {
    /// 0-based grid index
    pub point: usize,
    pub planner: PlannerKind,
}

/// The outcome of one task.
#[derive(Debug, Clone)]
pub struct PointOutcome {
    /// 0-based grid index
    pub point: usize,
    /// the point's values, one per axis, as fed to the scenario
    pub values: Vec<String>,
    /// its summary row, exactly as `rpl plan` would write it for this point
    pub summary: Summary,
    /// why it failed (exit 1), if it did
    pub failure: Option<String>,
}

/// A validated sweep: the scenario text, the overrides and the grid, every point checked.
#[derive(Debug, Clone)]
pub struct Sweep {
    text: String,
    default_name: String,
    origin: PathBuf,
    overrides: Vec<Override>,
    /// the axes in `--vary` order
    pub axes: Vec<Axis>,
    /// the grid size
    pub len: usize,
    /// the scenario name of the first point (the default output folder is `out/<name>/sweep`)
    pub name: String,
    /// FNV-1a (64 bits) of the effective scenarios of all points in grid order
    /// ([`super::journal`]): what identifies the scenario and `--set`s of a journal
    pub scenario_hash: u64,
    /// s, each point's `plan.horizon`, in grid order (a journal row must have its point's)
    pub horizons: Vec<f64>,
}

impl Sweep {
    /// Reads the scenario file and builds the sweep ([`Sweep::from_text`]).
    pub fn load(path: &Path, overrides: &[Override], specs: &[VarySpec]) -> Result<Sweep> {
        let (text, stem) = crate::scenario::read_text(path)?;
        Sweep::from_text(&text, &stem, path, overrides, specs)
    }

    /// Builds the sweep from scenario text (`default_name` and `origin` as for
    /// [`scenario::from_str`]) and validates every point, in parallel on the current rayon pool
    /// (call it inside `pool.install` to use a [`super::thread_pool`]).
    /// The first invalid point in grid order is reported, named.
    pub fn from_text(
        text: &str,
        default_name: &str,
        origin: &Path,
        overrides: &[Override],
        specs: &[VarySpec],
    ) -> Result<Sweep> {
        let axes = parse_axes(specs)?;
        let len = grid_len(&axes)?;
        let mut sweep = Sweep {
            text: text.to_string(),
            default_name: default_name.to_string(),
            origin: origin.to_path_buf(),
            overrides: overrides.to_vec(),
            axes,
            len,
            name: String::new(),
            scenario_hash: 0,
            horizons: Vec::with_capacity(len),
        };
        let checked: Vec<Result<(String, u64, f64)>> = (0..len)
            .into_par_iter()
            .map(|i| {
                sweep.scenario(i).map(|s| {
                    let mut h = Fnv1a64::new();
                    h.write(s.source.as_bytes());
                    // a URDF scenario's text names its robot file: the robot it describes
                    // (every body, joint and inertia, exactly) belongs to the identity too
                    if let crate::model::Robot::Spatial(model) = &s.robot {
                        h.write(format!("{model:?}").as_bytes());
                    }
                    (s.name, h.finish(), s.plan.horizon)
                })
            })
            .collect();
        let mut hash = Fnv1a64::new();
        for (i, result) in checked.into_iter().enumerate() {
            let (name, point_hash, horizon) = result?;
            if i == 0 {
                sweep.name = name;
            }
            hash.write(&point_hash.to_le_bytes());
            sweep.horizons.push(horizon);
        }
        sweep.scenario_hash = hash.finish();
        Ok(sweep)
    }

    /// `plan.horizon=20, target.tumble_rate=0.01` for point `index`.
    pub fn describe(&self, index: usize) -> String {
        grid::describe(&self.axes, index)
    }

    /// The overrides of point `index`: the user's `--set`s, then the point's values.
    pub fn overrides(&self, index: usize) -> Vec<Override> {
        let mut all = self.overrides.clone();
        all.extend(
            self.axes
                .iter()
                .zip(point_values(&self.axes, index))
                .map(|(a, value)| Override { key: a.key.clone(), value }),
        );
        all
    }

    /// The user's `--set` overrides (without the points' values).
    pub fn sets(&self) -> &[Override] {
        &self.overrides
    }

    /// The validated scenario of point `index`. Errors name the point after the scenario layer's
    /// message; read and syntax errors of the file itself are returned as they are.
    pub fn scenario(&self, index: usize) -> Result<Scenario> {
        let overrides = self.overrides(index);
        scenario::from_str(&self.text, &self.default_name, &self.origin, &overrides).map_err(|e| {
            let at =
                format!("(sweep point {} of {}: {})", index + 1, self.len, self.describe(index));
            match e {
                Error::Invalid { key, message } => {
                    Error::Invalid { key, message: format!("{message} {at}") }
                }
                Error::Argument(message) => Error::Argument(format!("{message} {at}")),
                other => other,
            }
        })
    }

    /// Runs `tasks` on `pool` (see [`super::thread_pool`]), in parallel, calling `done` with each
    /// outcome as soon as it is known (from the worker thread that ran it, in completion order).
    /// A task whose plan fails is an outcome with its failure. An error that is not a planning
    /// failure (none is expected), or an error from `done`, stops the run: no further task is
    /// started, and one such error is returned.
    pub fn run_tasks(
        &self,
        tasks: &[Task],
        options: &PlanOptions,
        pool: &rayon::ThreadPool,
        done: &(dyn Fn(PointOutcome) -> Result<()> + Sync),
    ) -> Result<()> {
        pool.install(|| {
            tasks.par_iter().try_for_each(|task| {
                let outcome = self.run_point(task.point, task.planner, options)?;
                done(outcome)
            })
        })
    }

    /// Runs `planner` on every point on `pool`, calling `progress` after each point, and returns
    /// the outcomes in grid order, whatever the scheduling. Errors as for [`Sweep::run_tasks`].
    pub fn run(
        &self,
        planner: PlannerKind,
        options: &PlanOptions,
        pool: &rayon::ThreadPool,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<PointOutcome>> {
        let tasks: Vec<Task> = (0..self.len).map(|point| Task { point, planner }).collect();
        let slots: Mutex<Vec<Option<PointOutcome>>> = Mutex::new(vec![None; self.len]);
        self.run_tasks(&tasks, options, pool, &|outcome| {
            let point = outcome.point;
            slots.lock().unwrap_or_else(PoisonError::into_inner)[point] = Some(outcome);
            progress();
            Ok(())
        })?;
        let slots = slots.into_inner().unwrap_or_else(PoisonError::into_inner);
        Ok(slots.into_iter().flatten().collect())
    }

    fn run_point(
        &self,
        index: usize,
        planner: PlannerKind,
        options: &PlanOptions,
    ) -> Result<PointOutcome> {
        let scenario = self.scenario(index)?;
        let run = run_planner(&scenario, planner, options, false).map_err(|e| match e {
            Error::Failed { status, message } => Error::Failed {
                status,
                message: format!("{message} (sweep point {}: {})", index + 1, self.describe(index)),
            },
            other => other,
        })?;
        Ok(PointOutcome {
            point: index,
            values: point_values(&self.axes, index),
            summary: run.summary,
            failure: run.failure,
        })
    }
}
