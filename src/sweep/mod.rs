//! Parameter sweeps (`rpl sweep`, interface.md): `--vary` axes, the grid of their combinations,
//! validation of every point, and running one planner over the grid in parallel.
//!
//! This module writes no file and prints nothing; `commands::sweep` turns the outcomes into
//! `summary.csv` and the report.
//!
//! # `--vary` specs
//! * `KEY=START:STOP:STEP`: START + i·STEP for i = 0, 1, … while ≤ STOP + 1e-9·|STEP| (STOP is
//!   included despite rounding: `0:1:0.1` has 11 values). When START, STOP and STEP are all
//!   written as integers the values are integers (`20:40:5` → `20, 25, 30, 35, 40`), computed
//!   exactly; otherwise they are floats, written as the shortest text that reads back to the same
//!   f64 and always with a `.` or an exponent, so TOML reads them as floats (`0:1:0.5` →
//!   `0.0, 0.5, 1.0`; `0:0.3:0.1` → `…, 0.30000000000000004`, which is exactly START + 3·STEP).
//!   STEP ≤ 0, a non-finite number, or START > STOP (an empty range) are rejected.
//! * `KEY=V1,V2,…`: the values as written (trimmed), each read like a `--set` VALUE (a TOML value,
//!   otherwise a bare string). Commas inside brackets, braces or quotes do not split, so
//!   `arms.0.joint_angles_deg=[80,-30,-30],[70,-20,-20]` is a list of two arrays. A single value
//!   is a one-point axis. An empty list or an empty item is rejected.
//! * A value with a `:` outside quotes and brackets is read as a range; quote a string that
//!   contains one (`name="a:b"`). A list whose items contain such a `:` is rejected as ambiguous.
//! * The same KEY twice (after trimming its dotted segments) is rejected.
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
//! **Every point is validated before any planner runs.** A point that the scenario layer rejects
//! (e.g. a grapple point beyond the arm's reach) is bad input, exactly as the same
//! `rpl plan --set …` would be: the sweep exits 2 with the scenario layer's message followed by
//! the point (`… (sweep point 7 of 15: plan.horizon=30, target.tumble_rate=0.01)`), and
//! nothing is planned or written. Only failures while planning (exit 1 territory: a singularity,
//! no convergence, a limit) become failed rows.
//!
//! # Running
//! [`Sweep::run`] plans every point with one planner on a rayon pool of `jobs` threads and returns
//! the outcomes in grid order, whatever the scheduling: the output does not depend on `--jobs`
//! (except the `solve_seconds` timings).

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::plan::run::run_planner;
use crate::config::{PlannerChoice, VarySpec};
use crate::error::{Error, Result};
use crate::plan::{self, PlanOptions};
use crate::scenario::{self, Override, Scenario};
use crate::trajectory::Summary;

/// The largest grid a sweep accepts (the product of the axes' lengths).
pub const MAX_POINTS: usize = 100_000;

/// Relative tolerance on STOP, in units of |STEP| (interface.md).
const STOP_TOLERANCE: f64 = 1e-9;

/// One `--vary` axis: a scenario key and its values as TOML text, ready to be `--set`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// the dotted key as the user spelled it (trimmed): the column header in summary.csv
    pub key: String,
    /// the values in order, each a `--set` VALUE (`20`, `0.5`, `[1, 2]`, `"x"`)
    pub values: Vec<String>,
}

fn bad_spec(spec: &str, why: impl std::fmt::Display) -> Error {
    Error::Argument(format!(
        "--vary {spec:?}: {why} (expected KEY=START:STOP:STEP or KEY=V1,V2,…)"
    ))
}

/// Byte offsets of `sep` in `text` outside brackets, braces and quotes.
fn top_level(text: &str, sep: char) -> Vec<usize> {
    let mut depth = 0i64;
    let mut quote: Option<char> = None;
    let mut escaped = false;
    let mut found = Vec::new();
    for (i, c) in text.char_indices() {
        if let Some(q) = quote {
            if escaped {
                escaped = false;
            } else if c == '\\' && q == '"' {
                escaped = true;
            } else if c == q {
                quote = None;
            }
            continue;
        }
        match c {
            '"' | '\'' => quote = Some(c),
            '[' | '{' => depth += 1,
            ']' | '}' => depth -= 1,
            _ if c == sep && depth == 0 => found.push(i),
            _ => {}
        }
    }
    found
}

/// Splits `text` at the given byte offsets of one-byte separators.
fn split_at(text: &str, at: &[usize]) -> Vec<String> {
    let mut parts = Vec::with_capacity(at.len() + 1);
    let mut start = 0;
    for &i in at {
        parts.push(text[start..i].trim().to_string());
        start = i + 1;
    }
    parts.push(text[start..].trim().to_string());
    parts
}

/// A float as TOML float text: shortest round-trip digits, always with a `.` or an exponent.
fn float_text(x: f64) -> String {
    let s = crate::output::csv_io::format_f64(x);
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn range_values(spec: &str, parts: &[String]) -> Result<Vec<String>> {
    let [start, stop, step] = parts else {
        return Err(bad_spec(
            spec,
            format!("a range has 3 parts START:STOP:STEP, not {}", parts.len()),
        ));
    };
    let ints: Option<Vec<i64>> = [start, stop, step]
        .iter()
        .map(|p| p.parse::<i64>().ok())
        .collect();
    if let Some(v) = ints {
        let (a, b, s) = (i128::from(v[0]), i128::from(v[1]), i128::from(v[2]));
        if s <= 0 {
            return Err(bad_spec(spec, "STEP must be > 0"));
        }
        if a > b {
            return Err(bad_spec(
                spec,
                "START is greater than STOP (the range is empty)",
            ));
        }
        let count = (b - a) / s + 1;
        if count > MAX_POINTS as i128 {
            return Err(bad_spec(
                spec,
                format!("{count} values (more than {MAX_POINTS})"),
            ));
        }
        return Ok((0..count).map(|i| (a + i * s).to_string()).collect());
    }
    let mut nums = [0.0f64; 3];
    for (slot, (part, name)) in nums.iter_mut().zip(
        [start, stop, step]
            .into_iter()
            .zip(["START", "STOP", "STEP"]),
    ) {
        *slot = match part.parse::<f64>() {
            Ok(x) if x.is_finite() => x,
            Ok(_) => return Err(bad_spec(spec, format!("{name} {part:?} is not finite"))),
            Err(_) => return Err(bad_spec(spec, format!("{name} {part:?} is not a number"))),
        };
    }
    let [a, b, s] = nums;
    if s <= 0.0 {
        return Err(bad_spec(spec, "STEP must be > 0"));
    }
    let limit = b + STOP_TOLERANCE * s.abs();
    if a > limit {
        return Err(bad_spec(
            spec,
            "START is greater than STOP (the range is empty)",
        ));
    }
    let estimate = ((limit - a) / s).floor() + 1.0;
    if !estimate.is_finite() || estimate > MAX_POINTS as f64 {
        return Err(bad_spec(spec, format!("more than {MAX_POINTS} values")));
    }
    // the estimate can be off by one either way from rounding; the loop condition is the rule
    let mut values = Vec::new();
    let mut i = 0u32;
    loop {
        let x = a + f64::from(i) * s;
        if x > limit || values.len() > MAX_POINTS {
            break;
        }
        values.push(float_text(x));
        i += 1;
    }
    Ok(values)
}

/// Parses one `--vary` spec (see the module docs for the forms and what is rejected).
pub fn parse_vary(spec: &str) -> Result<Axis> {
    let Some((key, value)) = spec.split_once('=') else {
        return Err(bad_spec(spec, "no '='"));
    };
    let key = key.trim();
    if key.is_empty() {
        return Err(bad_spec(spec, "empty KEY"));
    }
    if key.split('.').any(|segment| segment.trim().is_empty()) {
        return Err(bad_spec(
            spec,
            format!("KEY {key:?} has an empty segment (use e.g. arms.0.links.2.mass)"),
        ));
    }
    let value = value.trim();
    let colons = top_level(value, ':');
    let commas = top_level(value, ',');
    let values = if !colons.is_empty() {
        if !commas.is_empty() {
            return Err(bad_spec(
                spec,
                "both ':' and ',' (quote a string value that contains ':')",
            ));
        }
        range_values(spec, &split_at(value, &colons))?
    } else {
        let items = split_at(value, &commas);
        if items.len() == 1 && items[0].is_empty() {
            return Err(bad_spec(spec, "empty list of values"));
        }
        if let Some(k) = items.iter().position(String::is_empty) {
            return Err(bad_spec(
                spec,
                format!("value {} of the list is empty", k + 1),
            ));
        }
        items
    };
    Ok(Axis {
        key: key.to_string(),
        values,
    })
}

/// The key with its dotted segments trimmed, for detecting the same key spelled twice.
fn normalized(key: &str) -> String {
    key.split('.').map(str::trim).collect::<Vec<_>>().join(".")
}

/// Parses every `--vary` spec, in order, and checks the grid: at least one axis, no key twice, at
/// most [`MAX_POINTS`] points.
pub fn parse_axes(specs: &[VarySpec]) -> Result<Vec<Axis>> {
    if specs.is_empty() {
        return Err(Error::Argument(
            "rpl sweep needs at least one --vary KEY=START:STOP:STEP|V1,V2,…".into(),
        ));
    }
    let mut axes: Vec<Axis> = Vec::with_capacity(specs.len());
    for spec in specs {
        let axis = parse_vary(&spec.text)?;
        if let Some(first) = axes
            .iter()
            .position(|a| normalized(&a.key) == normalized(&axis.key))
        {
            return Err(Error::Argument(format!(
                "--vary {:?}: key {} is already varied by --vary {:?}",
                spec.text, axis.key, specs[first].text
            )));
        }
        axes.push(axis);
    }
    grid_len(&axes)?;
    Ok(axes)
}

/// The number of grid points (the product of the axes' lengths), capped at [`MAX_POINTS`].
pub fn grid_len(axes: &[Axis]) -> Result<usize> {
    axes.iter()
        .try_fold(1usize, |n, a| {
            n.checked_mul(a.values.len()).filter(|&n| n <= MAX_POINTS)
        })
        .ok_or_else(|| Error::Argument(format!("the sweep grid has more than {MAX_POINTS} points")))
}

/// The values of grid point `index` (0-based, grid order: the first axis outermost), one per axis.
/// `index` must be below [`grid_len`].
pub fn point_values(axes: &[Axis], index: usize) -> Vec<String> {
    let mut rest = index;
    let mut values = vec![String::new(); axes.len()];
    for (slot, axis) in values.iter_mut().zip(axes).rev() {
        let len = axis.values.len().max(1);
        *slot = axis.values.get(rest % len).cloned().unwrap_or_default();
        rest /= len;
    }
    values
}

/// Every point of the grid in grid order, each as its values (one per axis).
pub fn grid(axes: &[Axis]) -> Result<Vec<Vec<String>>> {
    let n = grid_len(axes)?;
    Ok((0..n).map(|i| point_values(axes, i)).collect())
}

/// The planner a sweep runs. `all` is rejected (a sweep has one row per point, so one planner),
/// and so is a planner this build does not have.
pub fn planner_name(choice: PlannerChoice) -> Result<&'static str> {
    let name = match choice {
        PlannerChoice::All => {
            return Err(Error::Argument(
                "rpl sweep runs one planner (one row per point): choose --planner nominal, local or optimal, \
                 or run one sweep per planner"
                    .into(),
            ));
        }
        PlannerChoice::Nominal => "nominal",
        PlannerChoice::Local => "local",
        PlannerChoice::Optimal => "optimal",
    };
    if plan::by_name(name).is_none() {
        return Err(Error::Argument(format!(
            "planner {name} is not available in this build"
        )));
    }
    Ok(name)
}

/// The outcome of one grid point.
#[derive(Debug, Clone)]
pub struct PointOutcome {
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
}

impl Sweep {
    /// Reads the scenario file and builds the sweep ([`Sweep::from_text`]).
    pub fn load(path: &Path, overrides: &[Override], specs: &[VarySpec]) -> Result<Sweep> {
        let (text, stem) = crate::scenario::read_text(path)?;
        Sweep::from_text(&text, &stem, path, overrides, specs)
    }

    /// Builds the sweep from scenario text (`default_name` and `origin` as for
    /// [`scenario::from_str`]) and validates every point, in parallel on the current rayon pool (call it inside
    /// `pool.install` to use a [`thread_pool`]).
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
        };
        let checked: Vec<Result<String>> = (0..len)
            .into_par_iter()
            .map(|i| sweep.scenario(i).map(|s| s.name))
            .collect();
        for (i, result) in checked.into_iter().enumerate() {
            let name = result?;
            if i == 0 {
                sweep.name = name;
            }
        }
        Ok(sweep)
    }

    /// `plan.horizon=20, target.tumble_rate=0.01` for point `index`.
    pub fn describe(&self, index: usize) -> String {
        self.axes
            .iter()
            .zip(point_values(&self.axes, index))
            .map(|(a, v)| format!("{}={v}", a.key))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The overrides of point `index`: the user's `--set`s, then the point's values.
    pub fn overrides(&self, index: usize) -> Vec<Override> {
        let mut all = self.overrides.clone();
        all.extend(
            self.axes
                .iter()
                .zip(point_values(&self.axes, index))
                .map(|(a, value)| Override {
                    key: a.key.clone(),
                    value,
                }),
        );
        all
    }

    /// The validated scenario of point `index`. Errors name the point after the scenario layer's
    /// message; read and syntax errors of the file itself are returned as they are.
    pub fn scenario(&self, index: usize) -> Result<Scenario> {
        let overrides = self.overrides(index);
        scenario::from_str(&self.text, &self.default_name, &self.origin, &overrides).map_err(|e| {
            let at = format!(
                "(sweep point {} of {}: {})",
                index + 1,
                self.len,
                self.describe(index)
            );
            match e {
                Error::Invalid { key, message } => Error::Invalid {
                    key,
                    message: format!("{message} {at}"),
                },
                Error::Argument(message) => Error::Argument(format!("{message} {at}")),
                other => other,
            }
        })
    }

    /// Runs `planner` (a name from [`planner_name`]) on every point on `pool` (see
    /// [`thread_pool`]), calling `progress` after each point. Returns
    /// the outcomes in grid order. A point whose plan fails is an outcome with its failure; an
    /// error that is not a planning failure (none is expected) aborts the sweep, the first in grid
    /// order being returned.
    pub fn run(
        &self,
        planner: &str,
        options: &PlanOptions,
        pool: &rayon::ThreadPool,
        progress: &(dyn Fn() + Sync),
    ) -> Result<Vec<PointOutcome>> {
        let results: Vec<Result<PointOutcome>> = pool.install(|| {
            (0..self.len)
                .into_par_iter()
                .map(|i| {
                    let outcome = self.run_point(i, planner, options);
                    progress();
                    outcome
                })
                .collect()
        });
        results.into_iter().collect()
    }

    fn run_point(
        &self,
        index: usize,
        planner: &str,
        options: &PlanOptions,
    ) -> Result<PointOutcome> {
        let scenario = self.scenario(index)?;
        let run = run_planner(&scenario, planner, options, false).map_err(|e| match e {
            Error::Failed { status, message } => Error::Failed {
                status,
                message: format!(
                    "{message} (sweep point {}: {})",
                    index + 1,
                    self.describe(index)
                ),
            },
            other => other,
        })?;
        Ok(PointOutcome {
            values: point_values(&self.axes, index),
            summary: run.summary,
            failure: run.failure,
        })
    }
}

/// A rayon pool of `jobs` threads (None: rayon's default, one per core). `Some(0)` is an
/// [`Error::Argument`].
pub fn thread_pool(jobs: Option<usize>) -> Result<rayon::ThreadPool> {
    if jobs == Some(0) {
        return Err(Error::Argument("--jobs must be at least 1".into()));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| Error::Failed {
            status: "failed".into(),
            message: format!("cannot start the sweep's threads: {e}"),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(spec: &str) -> Vec<String> {
        match parse_vary(spec) {
            Ok(axis) => axis.values,
            Err(e) => panic!("{spec}: {e}"),
        }
    }

    #[test]
    fn ranges() {
        assert_eq!(
            values("plan.horizon=20:40:5"),
            ["20", "25", "30", "35", "40"]
        );
        assert_eq!(values("k=20:41:5"), ["20", "25", "30", "35", "40"]);
        assert_eq!(values("k=0:1:0.1").len(), 11);
        assert_eq!(values("k=0:0.3:0.1").len(), 4);
        assert_eq!(values("k=0:1:0.5"), ["0.0", "0.5", "1.0"]);
        assert_eq!(values("k=20.0:30:5"), ["20.0", "25.0", "30.0"]);
        assert_eq!(values("k=-1:1:1"), ["-1", "0", "1"]);
        assert_eq!(values("k=5:5:1"), ["5"]);
        assert_eq!(values("k=1e-6:3e-6:1e-6"), ["1e-6", "2e-6", "3e-6"]);
    }

    #[test]
    fn lists() {
        assert_eq!(values("k=0.01, 0.02,0.03"), ["0.01", "0.02", "0.03"]);
        assert_eq!(
            values("k=[80,-30,-30],[70,-20,-20]"),
            ["[80,-30,-30]", "[70,-20,-20]"]
        );
        assert_eq!(values("name=\"a:b\",\"c,d\""), ["\"a:b\"", "\"c,d\""]);
        assert_eq!(values("k=x"), ["x"]);
    }

    #[test]
    fn rejected() {
        for spec in [
            "k",
            "=1,2",
            "a..b=1",
            "k=",
            "k=1,,2",
            "k=0:1:0",
            "k=0:1:-1",
            "k=0:1:0.0",
            "k=2:1:1",
            "k=1:2",
            "k=1:2:3:4",
            "k=a:b:c",
            "k=0:inf:1",
            "k=0:1e9:1e-9",
            "k=1:2,3",
        ] {
            assert!(
                matches!(parse_vary(spec), Err(Error::Argument(_))),
                "{spec}"
            );
        }
        let specs = |s: &[&str]| {
            s.iter()
                .map(|t| VarySpec {
                    text: t.to_string(),
                })
                .collect::<Vec<_>>()
        };
        assert!(parse_axes(&specs(&["a.b=1,2", "a. b=3"])).is_err());
        assert!(parse_axes(&specs(&[])).is_err());
        assert!(parse_axes(&specs(&["a=0:999:1", "b=0:999:1"])).is_err());
    }

    #[test]
    fn grid_order() {
        let axes = vec![
            Axis {
                key: "a".into(),
                values: vec!["1".into(), "2".into()],
            },
            Axis {
                key: "b".into(),
                values: vec!["x".into(), "y".into(), "z".into()],
            },
        ];
        let g = grid(&axes).unwrap_or_default();
        let flat: Vec<String> = g.iter().map(|p| p.join("")).collect();
        assert_eq!(flat, ["1x", "1y", "1z", "2x", "2y", "2z"]);
    }
}
