//! The sweep journal, `DIR/summary.csv.journal`: what identifies a sweep, and every finished task
//! (one planner on one grid point), appended as it completes.
//!
//! # Format
//! A CSV file ([`crate::output::journal`] writes and reads it) whose records are, in order:
//!
//! ```text
//! rpl sweep journal,1                          format and version
//! scenario,paper,fnv1a64:3f0c…                 name of the first point, hash of the scenario
//! planner,all,nominal,local,optimal            the --planner value, then the planners it runs
//! shard,2/3                                    the shard (1/1: the whole grid)
//! axis,plan.horizon,20,25,30                   one per --vary, in order: key, then its values
//! axis,target.tumble_rate,0.01,0.02
//! file,scenarios/paper.toml                    for people: the scenario file, the --set
//! set,plan.samples=301                         overrides, the merged folders (not checked)
//! point,plan.horizon,target.tumble_rate,scenario,planner,…,iterations,failure
//! 2,20,0.02,paper,nominal,ok,…
//! ```
//!
//! then one record per finished task, in completion order: the 1-based grid point, the row that
//! summary.csv gets for it (the varied values and the summary columns, exactly as written there),
//! and why it failed (empty when it did not).
//!
//! The hash is FNV-1a (64 bits) over the FNV-1a hashes of every grid point's effective scenario
//! (the file after the `--set`s and the point's values, as its `scenario.toml` would hold it), in
//! grid order, for the whole grid whatever the shard. It changes when the file or a `--set`
//! changes anything a point sees, and not for comments, layout or a `--set` of a varied key.
//!
//! # Reading
//! [`Journal::read`] checks every record. Only the last record may be incomplete (the process was
//! killed while writing it: it does not end with a newline, or it ends inside a quoted field, cut
//! just after a newline within it); it is reported as torn, and its task is run again. A record
//! is written with one `write`, so a kill cannot leave a short line that ends with its newline.
//! Anything else that does not fit (too few or too many fields, a point outside the grid or the
//! shard, values that are not the grid's, a task twice, a planner this build does not have or
//! the journal does not run, a status that is not a [`Status`] word, a failed status without its
//! failure or a failure with a successful status, another scenario's name, a figure that is not
//! a finite number or empty, an iteration count that is not a whole number, a row its planner
//! does not write: another planner's status, SQP iterations for nominal or local, an empty
//! figure in a successful row or a figure in a failed one) is an [`Error::Syntax`] naming the
//! line; on `--resume`, so is a horizon that is not the point's ([`Journal::check_horizons`]).
//! A journal is never half trusted.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::grid::{Shard, grid_len, point_values};
use super::runner::{PointOutcome, Sweep};
use super::spec::Axis;
use crate::config::PlannerChoice;
use crate::error::{Error, Result};
use crate::output::{csv_io, journal as file};
use crate::plan::PlannerKind;
use crate::trajectory::{Status, Summary};

/// The journal's file name in the output folder.
pub const FILE_NAME: &str = "summary.csv.journal";

const MAGIC: &str = "rpl sweep journal";
const VERSION: &str = "1";

/// The journal of the sweep whose output folder is `dir`.
pub fn path(dir: &Path) -> PathBuf {
    dir.join(FILE_NAME)
}

/// FNV-1a, 64 bits: a stable hash (the same in every build, unlike std's `DefaultHasher`).
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Self {
        Fnv1a64::new()
    }
}

impl Fnv1a64 {
    pub fn new() -> Fnv1a64 {
        Fnv1a64(0xcbf2_9ce4_8422_2325)
    }

    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    pub fn finish(self) -> u64 {
        self.0
    }
}

/// `1 key`, `2 keys`.
fn count(n: usize, noun: &str) -> String {
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}

/// `nominal, local, optimal`.
fn names(planners: &[PlannerKind]) -> String {
    let names: Vec<&str> = planners.iter().map(|p| p.as_str()).collect();
    names.join(", ")
}

/// Why a journal's planner name is refused: this build has no such planner.
fn unknown(name: &str) -> String {
    format!("planner `{name}` is not one of this build's ({})", names(PlannerKind::ALL))
}

fn hash_text(hash: u64) -> String {
    format!("fnv1a64:{hash:016x}")
}

/// What a journal belongs to: the scenario (with its `--set`s), the planners, the shard and the
/// grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Identity {
    /// the scenario name of the first point
    pub name: String,
    /// see the module docs
    pub scenario_hash: u64,
    /// the `--planner` value
    pub planner: PlannerChoice,
    /// the planners it runs, in the order of their rows within a point
    pub planners: Vec<PlannerKind>,
    pub shard: Shard,
    pub axes: Vec<Axis>,
}

impl Identity {
    /// The identity of `sweep` run with `planner` (the `--planner` value, running
    /// [`super::planners`]`(planner)`) on `shard`.
    pub fn new(sweep: &Sweep, planner: PlannerChoice, shard: Shard) -> Identity {
        Identity {
            name: sweep.name.clone(),
            scenario_hash: sweep.scenario_hash,
            planner,
            planners: super::planners(planner),
            shard,
            axes: sweep.axes.clone(),
        }
    }

    /// The number of grid points (the whole grid's, whatever the shard).
    pub fn grid_len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// How many rows the shard has: its points times the planners.
    pub fn rows(&self) -> usize {
        self.shard.len(self.grid_len()) * self.planners.len()
    }

    /// The header of summary.csv: the varied keys as spelled, then [`Summary::COLUMNS`].
    pub fn columns(&self) -> Vec<String> {
        let mut header: Vec<String> = self.axes.iter().map(|a| a.key.clone()).collect();
        header.extend(Summary::COLUMNS.iter().map(|c| c.to_string()));
        header
    }

    fn journal_columns(&self) -> Vec<String> {
        let mut header = vec!["point".to_string()];
        header.extend(self.columns());
        header.push("failure".to_string());
        header
    }

    /// The journal's records before its first row: the identity, then `info` records (for
    /// people, not checked), then the column header.
    pub fn header(&self, info: &[Vec<String>]) -> Vec<Vec<String>> {
        let mut records = vec![
            vec![MAGIC.to_string(), VERSION.to_string()],
            vec!["scenario".to_string(), self.name.clone(), hash_text(self.scenario_hash)],
        ];
        let mut planner = vec!["planner".to_string(), self.planner.as_str().to_string()];
        planner.extend(self.planners.iter().map(|p| p.as_str().to_string()));
        records.push(planner);
        records.push(vec!["shard".to_string(), self.shard.to_string()]);
        for axis in &self.axes {
            let mut record = vec!["axis".to_string(), axis.key.clone()];
            record.extend(axis.values.iter().cloned());
            records.push(record);
        }
        records.extend(info.iter().cloned());
        records.push(self.journal_columns());
        records
    }

    /// Why a journal with identity `journal` cannot be resumed by this sweep (the first
    /// difference of planner, shard, grid and scenario, in that order), or `None`.
    pub fn resume_mismatch(&self, journal: &Identity) -> Option<String> {
        self.planner_mismatch(journal)
            .or_else(|| {
                (journal.shard != self.shard).then(|| {
                    format!(
                        "journal was written for {}, not {}",
                        journal.shard.describe(),
                        if journal.shard.is_whole() || self.shard.is_whole() {
                            self.shard.describe()
                        } else {
                            self.shard.to_string()
                        }
                    )
                })
            })
            .or_else(|| self.grid_mismatch(journal))
            .or_else(|| self.scenario_mismatch(journal))
    }

    /// Why `other` is not a shard of the same sweep (planner, grid, scenario; the shards
    /// themselves are [`super::merge`]'s to check), or `None`.
    pub fn sweep_mismatch(&self, other: &Identity) -> Option<String> {
        self.planner_mismatch(other)
            .or_else(|| self.grid_mismatch(other))
            .or_else(|| self.scenario_mismatch(other))
    }

    fn planner_mismatch(&self, journal: &Identity) -> Option<String> {
        (journal.planners != self.planners).then(|| {
            if journal.planner == self.planner {
                // the same --planner value expanded to other planners (another build)
                format!(
                    "journal was written for --planner {} running {}, not {}",
                    journal.planner.as_str(),
                    names(&journal.planners),
                    names(&self.planners)
                )
            } else {
                format!(
                    "journal was written for --planner {}, not {}",
                    journal.planner.as_str(),
                    self.planner.as_str()
                )
            }
        })
    }

    fn grid_mismatch(&self, journal: &Identity) -> Option<String> {
        let keys =
            |axes: &[Axis]| axes.iter().map(|a| a.key.as_str()).collect::<Vec<_>>().join(", ");
        if journal.axes.len() != self.axes.len() {
            return Some(format!(
                "journal grid differs: it varies {} ({}), not {} ({})",
                count(journal.axes.len(), "key"),
                keys(&journal.axes),
                self.axes.len(),
                keys(&self.axes)
            ));
        }
        for (k, (theirs, ours)) in journal.axes.iter().zip(&self.axes).enumerate() {
            if theirs.key != ours.key {
                return Some(format!(
                    "journal grid differs at axis {}: {}, not {}",
                    k + 1,
                    theirs.key,
                    ours.key
                ));
            }
            let span = |a: &Axis| {
                let first = a.values.first().map_or("", String::as_str);
                let last = a.values.last().map_or("", String::as_str);
                match a.values.len() {
                    1 => format!("1 value {first}"),
                    n => format!("{n} values {first} … {last}"),
                }
            };
            let common = theirs.values.len().min(ours.values.len());
            let first = (0..common).find(|&i| theirs.values[i] != ours.values[i]);
            let value = |i: usize| {
                format!("value {} is {}, not {}", i + 1, theirs.values[i], ours.values[i])
            };
            if theirs.values.len() != ours.values.len() {
                return Some(format!(
                    "journal grid differs at axis {}: {}, not {}{}",
                    ours.key,
                    span(theirs),
                    span(ours),
                    first.map_or(String::new(), |i| format!(" ({})", value(i)))
                ));
            }
            if let Some(i) = first {
                return Some(format!("journal grid differs at axis {}: {}", ours.key, value(i)));
            }
        }
        None
    }

    fn scenario_mismatch(&self, journal: &Identity) -> Option<String> {
        (journal.scenario_hash != self.scenario_hash).then(|| {
            format!(
                "journal was written for another scenario: {} {}, not {} {} \
                 (the file or a --set differs)",
                journal.name,
                hash_text(journal.scenario_hash),
                self.name,
                hash_text(self.scenario_hash)
            )
        })
    }

    /// The rank of `planner` among the planners (its row's place within a point).
    fn rank(&self, planner: PlannerKind) -> Option<usize> {
        self.planners.iter().position(|&p| p == planner)
    }

    /// Sorts `rows` into summary.csv order: grid order, then planner order within a point.
    pub fn sort(&self, rows: &mut [Row]) {
        rows.sort_by_key(|r| (r.point, self.rank(r.planner)));
    }
}

/// One finished task, as summary.csv and the journal hold it.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// 0-based grid index
    pub point: usize,
    pub planner: PlannerKind,
    /// the row's `status`, also in `fields`
    pub status: Status,
    /// the summary.csv record: the point's values, then the [`Summary::COLUMNS`] fields
    pub fields: Vec<String>,
    /// why the task failed (exit 1), if it did
    pub failure: Option<String>,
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

impl Row {
    /// The row of an outcome. A failed task keeps its status with empty numeric fields, also
    /// when it produced a plan (limit_violated, an unconverged optimal plan); a row with a
    /// non-finite figure is written the same way with status `numerical_error`, and fails.
    pub fn new(outcome: PointOutcome) -> Result<Row> {
        let PointOutcome { point, values, mut summary, mut failure } = outcome;
        if failure.is_some() {
            summary = blank(&summary, summary.status);
        }
        let fields = match csv_io::summary_record(&summary) {
            Ok(fields) => fields,
            Err(e) => {
                let status = e.plan_status().unwrap_or(Status::NumericalError);
                summary = blank(&summary, status);
                failure.get_or_insert_with(|| e.to_string());
                csv_io::summary_record(&summary)?
            }
        };
        if failure.as_deref() == Some("") {
            failure = Some(summary.status.as_str().to_string());
        }
        let mut record = values;
        record.extend(fields);
        Ok(Row { point, planner: summary.planner, status: summary.status, fields: record, failure })
    }

    /// The journal record: the 1-based point, the fields, the failure (empty for none).
    pub fn journal_record(&self) -> Vec<String> {
        let mut record = Vec::with_capacity(self.fields.len() + 2);
        record.push((self.point + 1).to_string());
        record.extend(self.fields.iter().cloned());
        record.push(self.failure.clone().unwrap_or_default());
        record
    }
}

/// The records of a whole journal: `identity`'s header with `info`, then `rows`.
pub fn records(identity: &Identity, info: &[Vec<String>], rows: &[Row]) -> Vec<Vec<String>> {
    let mut records = identity.header(info);
    records.extend(rows.iter().map(Row::journal_record));
    records
}

/// A journal read back.
#[derive(Debug, Clone)]
pub struct Journal {
    pub path: PathBuf,
    pub identity: Identity,
    /// the finished tasks, in file order
    pub rows: Vec<Row>,
    /// the line of each of `rows`
    pub lines: Vec<u64>,
    /// the line of a torn last record (dropped; its task has to run again)
    pub torn: Option<u64>,
    /// the length of the file without the torn record (where appending continues)
    pub keep: u64,
}

fn syntax(path: &Path, message: String) -> Error {
    Error::Syntax { path: path.to_path_buf(), message }
}

impl Journal {
    /// Reads and checks the journal at `path` (see the module docs); `None` when there is none.
    pub fn read(path: &Path) -> Result<Option<Journal>> {
        let Some(contents) = file::read(path)? else {
            return Ok(None);
        };
        let open_quote = contents.open_quote;
        let mut records = contents.records.into_iter().peekable();
        let magic = records.next();
        match magic.as_ref().map(|r| r.fields.as_slice()) {
            Some([m, v]) if m == MAGIC && v == VERSION => {}
            Some([m, v]) if m == MAGIC => {
                return Err(syntax(
                    path,
                    format!("journal format {v}; this rpl reads format {VERSION}"),
                ));
            }
            _ => {
                return Err(syntax(
                    path,
                    format!("not an rpl sweep journal (line 1 is not `{MAGIC},{VERSION}`)"),
                ));
            }
        }
        let (mut name_hash, mut planner, mut shard) = (None, None, None);
        let mut axes = Vec::new();
        let mut columns = None;
        for record in records.by_ref() {
            let at = |m: String| syntax(path, format!("line {}: {m}", record.line));
            let f = &record.fields;
            match f.first().map(String::as_str) {
                Some("scenario") => {
                    let [_, name, hash] = f.as_slice() else {
                        return Err(at("expected scenario,NAME,HASH".into()));
                    };
                    let hash = hash
                        .strip_prefix("fnv1a64:")
                        .and_then(|h| u64::from_str_radix(h, 16).ok())
                        .ok_or_else(|| at(format!("`{hash}` is not an fnv1a64:HEX hash")))?;
                    name_hash = Some((name.clone(), hash));
                }
                Some("planner") if f.len() >= 3 => {
                    let choice = PlannerChoice::parse(&f[1])
                        .ok_or_else(|| at(format!("`{}` is not a --planner value", f[1])))?;
                    let kinds = f[2..]
                        .iter()
                        .map(|name| PlannerKind::parse(name).ok_or_else(|| unknown(name)))
                        .collect::<std::result::Result<Vec<_>, String>>()
                        .map_err(at)?;
                    planner = Some((choice, kinds));
                }
                Some("shard") => {
                    let [_, spec] = f.as_slice() else {
                        return Err(at("expected shard,I/N".into()));
                    };
                    shard = Some(Shard::parse(spec).map_err(|e| at(e.to_string()))?);
                }
                Some("axis") if f.len() >= 3 => {
                    axes.push(Axis { key: f[1].clone(), values: f[2..].to_vec() })
                }
                Some("point") => {
                    columns = Some(record);
                    break;
                }
                Some("planner" | "axis") => {
                    return Err(at(format!("`{}` has no values", f[0])));
                }
                _ => {} // information for people
            }
        }
        let lacks = |what: &str| syntax(path, format!("the journal has no `{what}` line"));
        let (name, scenario_hash) = name_hash.ok_or_else(|| lacks("scenario"))?;
        let (planner, planners) = planner.ok_or_else(|| lacks("planner"))?;
        let shard = shard.ok_or_else(|| lacks("shard"))?;
        if axes.is_empty() {
            return Err(lacks("axis"));
        }
        let columns = columns.ok_or_else(|| lacks("point"))?;
        grid_len(&axes).map_err(|e| syntax(path, e.to_string()))?;
        let identity = Identity { name, scenario_hash, planner, planners, shard, axes };
        if columns.fields != identity.journal_columns() {
            return Err(syntax(
                path,
                format!(
                    "line {}: the column header is not `{}`",
                    columns.line,
                    identity.journal_columns().join(",")
                ),
            ));
        }

        let mut journal = Journal {
            path: path.to_path_buf(),
            identity,
            rows: Vec::new(),
            lines: Vec::new(),
            torn: contents.unterminated,
            keep: contents.end,
        };
        let width = journal.identity.journal_columns().len();
        let mut seen: HashMap<(usize, PlannerKind), u64> = HashMap::new();
        while let Some(record) = records.next() {
            // a write cut just after a newline within a quoted field (a failure's text)
            if open_quote && records.peek().is_none() {
                journal.torn = Some(record.line);
                journal.keep = record.start;
                break;
            }
            if record.fields.len() != width {
                return Err(syntax(
                    path,
                    format!("line {}: {} fields, not {width}", record.line, record.fields.len()),
                ));
            }
            let row = journal
                .check(&record.fields)
                .map_err(|m| syntax(path, format!("line {}: {m}", record.line)))?;
            if let Some(first) = seen.insert((row.point, row.planner), record.line) {
                return Err(syntax(
                    path,
                    format!(
                        "line {}: point {} ({}) is already on line {first}",
                        record.line,
                        row.point + 1,
                        row.planner
                    ),
                ));
            }
            journal.rows.push(row);
            journal.lines.push(record.line);
        }
        Ok(Some(journal))
    }

    /// Refuses a row whose horizon is not its point's `plan.horizon`, `horizons` being every
    /// point's in grid order: the row was not planned on that point's scenario.
    pub fn check_horizons(&self, horizons: &[f64]) -> Result<()> {
        // a row's fields: the varied values, then scenario, planner, status, horizon, …
        let at = self.identity.axes.len() + 3;
        for (row, line) in self.rows.iter().zip(&self.lines) {
            let text = &row.fields[at];
            let expected = horizons[row.point];
            if text.trim().parse::<f64>().ok() != Some(expected) {
                return Err(syntax(
                    &self.path,
                    format!(
                        "line {line}: column horizon: `{text}` is not point {}'s plan.horizon, {}",
                        row.point + 1,
                        csv_io::format_f64(expected)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The row of one journal record of the right width, checked against the identity.
    fn check(&self, fields: &[String]) -> std::result::Result<Row, String> {
        let id = &self.identity;
        let len = id.grid_len();
        let n = id.axes.len();
        let point =
            fields[0].parse::<usize>().ok().filter(|p| (1..=len).contains(p)).ok_or_else(|| {
                format!("point `{}` is not a point of the grid (1 … {len})", fields[0])
            })? - 1;
        if !id.shard.contains(point) {
            return Err(format!("point {} is not in shard {}", point + 1, id.shard));
        }
        let values = &fields[1..=n];
        let expected = point_values(&id.axes, point);
        if let Some(k) = (0..n).find(|&k| values[k] != expected[k]) {
            return Err(format!(
                "point {} has {}={}, but the grid's point {} has {}={}",
                point + 1,
                id.axes[k].key,
                values[k],
                point + 1,
                id.axes[k].key,
                expected[k]
            ));
        }
        // the summary columns follow the values: scenario, planner, status, …
        let name = &fields[n + 2];
        let Some(planner) = PlannerKind::parse(name).filter(|&p| id.rank(p).is_some()) else {
            return Err(format!("planner `{name}` is not one of {}", names(&id.planners)));
        };
        let word = &fields[n + 3];
        let status = Status::parse(word).ok_or_else(|| {
            let all: Vec<&str> = Status::ALL.iter().map(|s| s.as_str()).collect();
            format!("status `{word}` is not one of {}", all.join(", "))
        })?;
        let failure = fields[fields.len() - 1].clone();
        let failure = (!failure.is_empty()).then_some(failure);
        match (status.is_success(), &failure) {
            (false, None) => return Err(format!("status {word} has no failure")),
            (true, Some(_)) => return Err(format!("status {word} has a failure")),
            _ => {}
        }
        // the rest as summary.csv holds it: the scenario's name (each point's own when `name`
        // is varied), finite figures or empty ones, a whole iteration count
        let summary: Vec<&str> =
            fields[n + 1..fields.len() - 1].iter().map(String::as_str).collect();
        let summary = csv_io::summary_from_fields(&summary)?;
        written_by(&summary, word)?;
        let scenario = &fields[n + 1];
        let name = match id.axes.iter().position(|a| a.key == "name") {
            Some(k) => crate::scenario::string_value(&values[k]),
            None => id.name.clone(),
        };
        if *scenario != name {
            return Err(format!("scenario `{scenario}` is not the point's, `{name}`"));
        }
        Ok(Row { point, planner, status, fields: fields[1..fields.len() - 1].to_vec(), failure })
    }
}

/// Refuses a summary row its planner does not write (docs/outputs.md, "Status words and exit
/// codes" and the `iterations` column): `ok` is nominal's and local's success, `converged`,
/// `max_iterations` and `infeasible` are optimal's statuses; nominal and local count no SQP
/// iterations; a successful row has every figure, a failed one none (its row is blanked).
fn written_by(summary: &Summary, word: &str) -> std::result::Result<(), String> {
    let optimal = summary.planner == PlannerKind::Optimal;
    let its_own = match summary.status {
        Status::Ok => !optimal,
        Status::Converged | Status::MaxIterations | Status::Infeasible => optimal,
        _ => true,
    };
    if !its_own {
        return Err(format!(
            "column status: the {} planner does not write `{word}`",
            summary.planner
        ));
    }
    if !optimal && summary.iterations != 0 {
        return Err(format!(
            "column iterations: `{}` for the {} planner, which counts no SQP iterations (0)",
            summary.iterations, summary.planner
        ));
    }
    let figures = [
        summary.objective,
        summary.ke_integral,
        summary.actuator_energy,
        summary.peak_power,
        summary.final_ke,
        summary.max_base_rate,
        summary.capture_pos_err,
        summary.capture_vel_err,
        summary.peak_joint_rate,
    ];
    // the figures are the summary columns 4 … 12, objective … peak_joint_rate
    let success = summary.status.is_success();
    if let Some(k) = figures.iter().position(|x| x.is_some() != success) {
        let column = Summary::COLUMNS[4 + k];
        return Err(if success {
            format!("column {column}: empty, but a row of status {word} has every figure")
        } else {
            format!("column {column}: a figure, but a row of status {word} has none")
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity() -> Identity {
        Identity {
            name: "paper".into(),
            scenario_hash: 0x0123_4567_89ab_cdef,
            planner: PlannerChoice::All,
            planners: vec![PlannerKind::Nominal, PlannerKind::Local],
            shard: Shard::new(2, 2).expect("shard"),
            axes: vec![Axis {
                key: "plan.horizon".into(),
                values: vec!["20".into(), "25".into(), "30".into(), "35".into()],
            }],
        }
    }

    /// A journal record of `point` (1-based) and `planner` (nominal or local) with made-up
    /// summary fields: status `ok` without a failure and every figure 1, `singular_jacobian`
    /// with one and no figures; horizon and solve_seconds 1, no iterations.
    fn record(point: usize, value: &str, planner: &str, failure: &str) -> Vec<String> {
        let (status, figure) =
            if failure.is_empty() { ("ok", "1") } else { ("singular_jacobian", "") };
        let mut r = vec![
            point.to_string(),
            value.to_string(),
            "paper".into(),
            planner.into(),
            status.into(),
            "1".into(),
        ];
        r.extend(std::iter::repeat_n(figure.to_string(), Summary::COLUMNS.len() - 6));
        r.extend(["1".to_string(), "0".to_string()]);
        r.push(failure.to_string());
        r
    }

    /// `record` with its status field replaced.
    fn with_status(r: Vec<String>, status: &str) -> Vec<String> {
        with_field(r, 4, status)
    }

    /// `record` with field `k` replaced.
    fn with_field(mut r: Vec<String>, k: usize, text: &str) -> Vec<String> {
        r[k] = text.into();
        r
    }

    fn write(path: &Path, rows: &[Vec<String>], tail: &str) {
        let mut records = identity().header(&[vec!["file".into(), "x.toml".into()]]);
        records.extend(rows.iter().cloned());
        let mut bytes = file::bytes(&records).expect("bytes");
        bytes.extend_from_slice(tail.as_bytes());
        std::fs::write(path, bytes).expect("writes");
    }

    fn message(path: &Path) -> String {
        match Journal::read(path) {
            Err(Error::Syntax { message, .. }) => message,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn reads_back_rows_and_drops_a_torn_last_line() {
        let tmp = tempfile::tempdir().expect("temp dir");
        let path = tmp.path().join(FILE_NAME);
        let rows = [record(2, "25", "local", ""), record(4, "35", "nominal", "why")];
        write(&path, &rows, "");
        let j = Journal::read(&path).expect("valid").expect("exists");
        assert_eq!(j.identity, identity());
        assert_eq!((j.torn, j.rows.len()), (None, 2));
        assert_eq!((j.rows[0].point, j.rows[0].planner), (1, PlannerKind::Local));
        assert_eq!(j.rows[0].status, Status::Ok);
        assert_eq!(j.rows[1].status, Status::SingularJacobian);
        assert_eq!(j.rows[1].failure.as_deref(), Some("why"));
        assert_eq!(j.rows[1].journal_record(), rows[1]);
        let mut sorted = j.rows.clone();
        sorted.reverse();
        j.identity.sort(&mut sorted);
        assert_eq!(sorted, j.rows);
        let whole = std::fs::metadata(&path).expect("exists").len();

        // cut short without a newline, or just after a newline inside a quoted field (a
        // failure's text): dropped, and the file is to be cut where that record starts
        let quoted = file::bytes(&[record(4, "35", "local", "why\nand more")]).expect("bytes");
        let quoted = String::from_utf8(quoted).expect("text");
        let cut = &quoted[..quoted.find("why\n").expect("the failure") + 4];
        for tail in ["4,35,paper,lo", cut, &quoted[..quoted.len() - 4]] {
            write(&path, &rows, tail);
            let j = Journal::read(&path).expect("valid").expect("exists");
            assert_eq!((j.torn, j.rows.len(), j.keep), (Some(10), 2, whole), "{tail:?}");
        }
        // a whole record with a newline in its failure is a record like any other
        write(&path, &rows, &quoted);
        let j = Journal::read(&path).expect("valid").expect("exists");
        assert_eq!((j.torn, j.rows.len()), (None, 3));
        assert_eq!(j.rows[2].failure.as_deref(), Some("why\nand more"));
        // a line that ends with its newline was written whole: too few fields is damage
        for (tail, expected) in [
            ("4,35,paper,local\n", "line 10: 4 fields, not 18"),
            ("garbage\n", "line 10: 1 fields, not 18"),
        ] {
            write(&path, &rows, tail);
            assert_eq!(message(&path), expected);
        }
    }

    #[test]
    fn refuses_rows_that_are_not_the_grids() {
        let tmp = tempfile::tempdir().expect("temp dir");
        let path = tmp.path().join(FILE_NAME);
        let cases = [
            (record(3, "30", "local", ""), "line 8: point 3 is not in shard 2/2"),
            (record(5, "30", "local", ""), "line 8: point `5` is not a point of the grid (1 … 4)"),
            (
                record(2, "30", "local", ""),
                "line 8: point 2 has plan.horizon=30, but the grid's point 2 has plan.horizon=25",
            ),
            (
                record(2, "25", "optimal", ""),
                "line 8: planner `optimal` is not one of nominal, local",
            ),
            (
                record(2, "25", "newton", ""),
                "line 8: planner `newton` is not one of nominal, local",
            ),
            (
                with_status(record(2, "25", "local", ""), "fine"),
                "line 8: status `fine` is not one of ok, converged, max_iterations, infeasible, \
                 numerical_error, singular_jacobian, singular_dependent, degenerate_zeta_law, \
                 limit_violated",
            ),
            (
                with_status(record(2, "25", "local", ""), "max_iterations"),
                "line 8: status max_iterations has no failure",
            ),
            (
                with_status(record(2, "25", "local", "why"), "converged"),
                "line 8: status converged has a failure",
            ),
            (record(2, "25", "local", ""), "line 9: point 2 (local) is already on line 8"),
            (
                with_field(record(2, "25", "local", ""), 2, "other"),
                "line 8: scenario `other` is not the point's, `paper`",
            ),
            (
                with_field(record(2, "25", "local", ""), 5, "bogus"),
                "line 8: column horizon: `bogus` is not a number",
            ),
            (
                with_field(record(2, "25", "local", ""), 6, "NaN"),
                "line 8: column objective: `NaN` is not a finite number",
            ),
            (
                with_field(record(2, "25", "local", ""), 15, "inf"),
                "line 8: column solve_seconds: `inf` is not a finite number",
            ),
            (
                with_field(record(2, "25", "local", ""), 16, "-5"),
                "line 8: column iterations: `-5` is not a non-negative integer",
            ),
            // rows the planner does not write (docs/outputs.md, "Status words and exit codes")
            (
                with_status(record(2, "25", "nominal", ""), "converged"),
                "line 8: column status: the nominal planner does not write `converged`",
            ),
            (
                with_status(record(2, "25", "local", "why"), "infeasible"),
                "line 8: column status: the local planner does not write `infeasible`",
            ),
            (
                with_field(record(2, "25", "nominal", ""), 16, "7"),
                "line 8: column iterations: `7` for the nominal planner, which counts no SQP \
                 iterations (0)",
            ),
            (
                with_field(record(2, "25", "local", ""), 6, ""),
                "line 8: column objective: empty, but a row of status ok has every figure",
            ),
            (
                with_field(record(2, "25", "local", "why"), 14, "0.1"),
                "line 8: column peak_joint_rate: a figure, but a row of status singular_jacobian \
                 has none",
            ),
        ];
        for (row, expected) in cases {
            let mut rows = vec![row, record(2, "25", "local", "")];
            rows.push(record(4, "35", "local", ""));
            write(&path, &rows, "");
            assert_eq!(message(&path), expected);
        }
        // a short line that is not the last is damage, not a torn write
        write(&path, &[record(2, "25", "local", "")], "4,35\n4,35,paper,local\n");
        assert_eq!(message(&path), "line 9: 2 fields, not 18");
        std::fs::write(&path, "rpl sweep journal,2\n").expect("writes");
        assert_eq!(message(&path), "journal format 2; this rpl reads format 1");
    }

    #[test]
    fn refuses_planners_this_build_does_not_have() {
        let tmp = tempfile::tempdir().expect("temp dir");
        let path = tmp.path().join(FILE_NAME);
        for (line, expected) in [
            (
                "planner,all,nominal,newton",
                "line 3: planner `newton` is not one of this build's (nominal, local, optimal)",
            ),
            ("planner,every,nominal", "line 3: `every` is not a --planner value"),
        ] {
            write(&path, &[], "");
            let text = std::fs::read_to_string(&path).expect("reads");
            let text = text.replace("planner,all,nominal,local", line);
            std::fs::write(&path, text).expect("writes");
            assert_eq!(message(&path), expected);
        }
    }

    #[test]
    fn a_row_with_a_non_finite_figure_is_a_numerical_error() {
        let mut summary = Summary::failed("paper", PlannerKind::Local, Status::Ok, 30.0, 0, 0.1);
        summary.ke_integral = Some(f64::NAN);
        summary.objective = Some(2.5);
        let outcome = PointOutcome { point: 1, values: vec!["25".into()], summary, failure: None };
        let row = Row::new(outcome).expect("a row");
        assert_eq!((row.planner, row.status), (PlannerKind::Local, Status::NumericalError));
        let failure = row.failure.clone().unwrap_or_default();
        assert!(failure.contains("ke_integral"), "{failure}");
        assert_eq!(&row.fields[..5], ["25", "paper", "local", "numerical_error", "30"]);
        assert!(row.fields[5..row.fields.len() - 2].iter().all(String::is_empty), "{row:?}");

        // a failed task keeps its status, with empty figures
        let mut summary =
            Summary::failed("paper", PlannerKind::Nominal, Status::LimitViolated, 30.0, 0, 0.1);
        summary.objective = Some(2.5);
        let outcome = PointOutcome {
            point: 1,
            values: vec!["25".into()],
            summary,
            failure: Some("nominal: limit_violated: …".into()),
        };
        let row = Row::new(outcome).expect("a row");
        assert_eq!(row.status, Status::LimitViolated);
        assert_eq!(row.fields[3], "limit_violated");
        assert_eq!(row.fields[5], "", "the objective is emptied");
    }
}
