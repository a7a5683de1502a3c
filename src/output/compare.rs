//! `rpl compare GOLDEN NEW`: value-by-value comparison of two CSV files, or of two folders file by
//! file, within tolerances (docs/outputs.md#rpl-compare).
//!
//! # Rules
//! * A value passes when |new − golden| ≤ atol + rtol·|golden|. Both fields are parsed as f64;
//!   two NaNs, or two equal infinities, are equal. Two empty fields (a failed run's numeric fields)
//!   are equal; an empty field against a non-empty one differs. A field that does not parse as a
//!   number on either side is text and must match exactly.
//! * Every column of GOLDEN is compared except timing columns ([`TIMING_COLUMNS`]); with
//!   `--columns` only the named columns are compared (timing columns too, when named). Extra
//!   columns in NEW are ignored.
//! * Bad input (exit 2): an unreadable or unparsable file, a column of GOLDEN (or a `--columns`
//!   name) missing in NEW, a different number of rows, rows that cannot be aligned (a repeated
//!   or an unmatched key), a file of a GOLDEN folder missing in NEW, a `--columns` name that no
//!   GOLDEN file has.
//!
//! # Row alignment
//! * **trajectory-like** files (first column `t`): row i of GOLDEN against row i of NEW. The `t`
//!   column is always compared (even when `--columns` leaves it out), so grids that differ show up
//!   as a difference in `t`. A row is reported as `t=<golden t>`.
//! * **summary-like** files (a `planner` column): rows are matched by their key: the leading
//!   columns before `scenario` (a sweep's varied keys, spelled as given) plus `planner`. Key fields
//!   that are numbers match by value (`25` = `25.0`), others textually. A key on two rows of
//!   either file, or a GOLDEN key with no match in NEW, is bad input (the rows cannot be
//!   aligned), named. A row is reported by its key, e.g. `plan.horizon=25,planner=local`.
//! * any other CSV: row i against row i, reported as `row <i>` (1-based data row).
//!
//! Folder mode compares every `summary.csv` and `trajectory.csv` found recursively under GOLDEN
//! with the file at the same relative path under NEW.
//!
//! Trajectory-like and index-aligned files are read in lockstep, record by record, keeping only
//! each column's running result; summary-like files are read whole (docs/outputs.md#rpl-compare).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::csv_io::{Records, Table, format_f64, read_table};

/// Columns ignored unless named in `--columns`.
pub const TIMING_COLUMNS: [&str; 1] = ["solve_seconds"];

/// The file names compared in folder mode.
pub const COMPARED_FILES: [&str; 2] = ["summary.csv", "trajectory.csv"];

/// Tolerances and column selection of a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOptions {
    /// relative tolerance (default 1e-9)
    pub rtol: f64,
    /// absolute tolerance (default 1e-12)
    pub atol: f64,
    /// compare only these columns (timing columns included when named)
    pub columns: Option<Vec<String>>,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions { rtol: 1e-9, atol: 1e-12, columns: None }
    }
}

/// How the rows of a file were aligned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Alignment {
    /// row index, `t` required to match (trajectory-like files)
    Time,
    /// key columns: leading sweep keys + `planner` (summary-like files)
    Key,
    /// plain row index
    Index,
}

/// One value that differs.
#[derive(Debug, Clone, PartialEq)]
pub struct Mismatch {
    /// the row as reported: `t=…`, the key, or `row i`
    pub row: String,
    /// the golden field as written
    pub golden: String,
    /// the new field as written
    pub new: String,
    /// |new − golden| (NaN when either side is not a number)
    pub abs_diff: f64,
    /// |new − golden| / |golden| (NaN when either side is not a number)
    pub rel_diff: f64,
}

/// A column with at least one value outside the tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnDiff {
    pub column: String,
    /// how many values of this column differ
    pub count: usize,
    /// the largest |new − golden| over the whole column (NaN if no value pair is numeric)
    pub max_abs: f64,
    /// the largest relative difference over the whole column (NaN if none is numeric)
    pub max_rel: f64,
    /// the first differing value, in GOLDEN's row order
    pub first: Mismatch,
    /// the differing value with the largest absolute difference (text mismatches rank first)
    pub worst: Mismatch,
}

/// The comparison of one GOLDEN file with one NEW file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileComparison {
    pub golden: PathBuf,
    pub new: PathBuf,
    pub alignment: Alignment,
    pub rows: usize,
    /// the columns that were compared, in GOLDEN's order
    pub compared: Vec<String>,
    /// the columns that differ, in GOLDEN's order
    pub diffs: Vec<ColumnDiff>,
}

impl FileComparison {
    /// Number of values compared.
    pub fn values(&self) -> usize {
        self.rows * self.compared.len()
    }
}

/// The report of a whole comparison (one pair of files, or two folders).
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub rtol: f64,
    pub atol: f64,
    pub files: Vec<FileComparison>,
}

impl Comparison {
    /// True when every compared value is within tolerance.
    pub fn passed(&self) -> bool {
        self.files.iter().all(|f| f.diffs.is_empty())
    }

    /// Number of differing values, over all files.
    pub fn differing_values(&self) -> usize {
        self.files.iter().flat_map(|f| &f.diffs).map(|d| d.count).sum()
    }

    /// Number of differing (file, column) pairs.
    pub fn differing_columns(&self) -> usize {
        self.files.iter().map(|f| f.diffs.len()).sum()
    }

    /// The diff of `column` in the file whose GOLDEN path ends with `file` (any file when `None`).
    pub fn diff(&self, file: Option<&str>, column: &str) -> Option<&ColumnDiff> {
        self.files
            .iter()
            .filter(|f| file.is_none_or(|name| f.golden.ends_with(name)))
            .flat_map(|f| &f.diffs)
            .find(|d| d.column == column)
    }

    /// The table printed on stdout: one line per differing column (file, column, count, max abs
    /// and rel diff, where the worst value is, golden and new there), or a one-line pass note.
    pub fn report(&self) -> String {
        let values: usize = self.files.iter().map(FileComparison::values).sum();
        if self.passed() {
            return format!(
                "{} file(s), {values} values compared: all within rtol={}, atol={}\n",
                self.files.len(),
                format_f64(self.rtol),
                format_f64(self.atol)
            );
        }
        let header =
            ["file", "column", "differ", "max_abs_diff", "max_rel_diff", "where", "golden", "new"];
        let mut rows: Vec<[String; 8]> = Vec::new();
        for f in &self.files {
            for d in &f.diffs {
                rows.push([
                    f.golden.display().to_string(),
                    d.column.clone(),
                    format!("{}/{}", d.count, f.rows),
                    fmt_diff(d.max_abs, &d.worst),
                    fmt_diff(d.max_rel, &d.worst),
                    d.worst.row.clone(),
                    show(&d.worst.golden),
                    show(&d.worst.new),
                ]);
            }
        }
        let mut width = header.map(str::len);
        for r in &rows {
            for (w, c) in width.iter_mut().zip(r) {
                *w = (*w).max(c.chars().count());
            }
        }
        let mut out = String::new();
        let mut line = |cells: &[String]| {
            let parts: Vec<String> =
                cells.iter().zip(width).map(|(c, w)| format!("{c:<w$}")).collect();
            let _ = writeln!(out, "{}", parts.join("  ").trim_end());
        };
        line(&header.map(String::from));
        for r in &rows {
            line(r);
        }
        out
    }

    /// The one-line failure reason, when some value differs: counts, tolerances, and the first
    /// differing value (file, column, row and both values).
    pub fn failure_message(&self) -> Option<String> {
        let (file, d) =
            self.files.iter().flat_map(|f| f.diffs.iter().map(move |d| (f, d))).next()?;
        Some(format!(
            "{} values in {} columns differ beyond rtol={}, atol={}: first {}: column {}, {}: golden {}, new {}",
            self.differing_values(),
            self.differing_columns(),
            format_f64(self.rtol),
            format_f64(self.atol),
            file.new.display(),
            d.column,
            d.first.row,
            show(&d.first.golden),
            show(&d.first.new)
        ))
    }
}

fn show(field: &str) -> String {
    if field.is_empty() { "(empty)".into() } else { field.to_string() }
}

/// A column's max difference for the table: `text` when its worst mismatch is one of text (no
/// number measures it), `-` when no pair of its values is numeric.
fn fmt_diff(x: f64, worst: &Mismatch) -> String {
    if worst.abs_diff.is_nan() {
        "text".into()
    } else if x.is_nan() {
        "-".into()
    } else {
        format!("{x:.3e}")
    }
}

/// Compares GOLDEN with NEW: two files, or two folders (every `summary.csv` / `trajectory.csv`
/// under GOLDEN, recursively, against the same relative path under NEW).
pub fn compare_paths(golden: &Path, new: &Path, opts: &CompareOptions) -> Result<Comparison> {
    for (name, x) in [("--rtol", opts.rtol), ("--atol", opts.atol)] {
        if !(x.is_finite() && x >= 0.0) {
            return Err(Error::Argument(format!("{name} must be a finite number ≥ 0, got {x}")));
        }
    }
    let pairs = match (golden.is_dir(), new.is_dir()) {
        (true, true) => folder_pairs(golden, new)?,
        (false, false) => vec![(golden.to_path_buf(), new.to_path_buf())],
        (true, false) => {
            return Err(Error::Argument(format!(
                "GOLDEN {} is a folder but NEW {} is not",
                golden.display(),
                new.display()
            )));
        }
        (false, true) => {
            return Err(Error::Argument(format!(
                "NEW {} is a folder but GOLDEN {} is not",
                new.display(),
                golden.display()
            )));
        }
    };
    let mut files = Vec::with_capacity(pairs.len());
    let mut found: Vec<String> = Vec::new();
    for (g, n) in &pairs {
        let (fc, present) = compare_files(g, n, opts)?;
        found.extend(present);
        files.push(fc);
    }
    if let Some(c) = opts.columns.iter().flatten().find(|c| !found.contains(c)) {
        let where_ = if pairs.len() == 1 {
            golden.display().to_string()
        } else {
            format!("any compared file under {}", golden.display())
        };
        return Err(Error::invalid(
            c.as_str(),
            format!("(named in --columns) is not a column of {where_}"),
        ));
    }
    Ok(Comparison { rtol: opts.rtol, atol: opts.atol, files })
}

/// Every compared file name under `golden`, recursively, paired with its path under `new`.
fn folder_pairs(golden: &Path, new: &Path) -> Result<Vec<(PathBuf, PathBuf)>> {
    let mut found = Vec::new();
    walk(golden, &mut found)?;
    found.sort();
    if found.is_empty() {
        return Err(Error::Argument(format!(
            "GOLDEN folder {} holds no summary.csv or trajectory.csv",
            golden.display()
        )));
    }
    let mut pairs = Vec::with_capacity(found.len());
    for g in found {
        let rel = g.strip_prefix(golden).unwrap_or(&g);
        let n = new.join(rel);
        if !n.is_file() {
            return Err(Error::Read {
                path: n,
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("missing in NEW (GOLDEN has {})", g.display()),
                ),
            });
        }
        pairs.push((g, n));
    }
    Ok(pairs)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let rd =
        std::fs::read_dir(dir).map_err(|source| Error::Read { path: dir.to_path_buf(), source })?;
    for entry in rd {
        let entry = entry.map_err(|source| Error::Read { path: dir.to_path_buf(), source })?;
        let p = entry.path();
        if p.is_dir() {
            walk(&p, out)?;
        } else if p
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| COMPARED_FILES.contains(&n))
        {
            out.push(p);
        }
    }
    Ok(())
}

/// Compares one GOLDEN file with one NEW file. Also returns which `--columns` names GOLDEN has.
///
/// Trajectory-like and index-aligned files are read in lockstep, record by record
/// ([`compare_streams`]); summary-like files, which are aligned by key, are read whole.
pub fn compare_files(
    golden: &Path,
    new: &Path,
    opts: &CompareOptions,
) -> Result<(FileComparison, Vec<String>)> {
    let g = Records::open(golden)?;
    if alignment_of(g.headers()) == Alignment::Key {
        // GOLDEN is opened once (it may be a pipe): the table goes on from its header
        let g = g.into_table()?;
        let n = read_table(new)?;
        return compare_tables(golden, &g, new, &n, opts);
    }
    compare_streams(g, new, opts)
}

/// The alignment a GOLDEN header calls for (module docs).
pub fn alignment_of(headers: &[String]) -> Alignment {
    if headers.first().is_some_and(|h| h == "t") {
        Alignment::Time
    } else if headers.iter().any(|h| h == "planner") {
        Alignment::Key
    } else {
        Alignment::Index
    }
}

/// A field as a number, when it is one (Rust's f64 syntax, which includes `inf` and `NaN`).
fn number(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok()
}

/// Compares two fields, `x` and `y` their values when they are numbers; `None` when they pass,
/// else (abs diff, rel diff) (NaN for text).
fn field_diff(
    g: &str,
    n: &str,
    x: Option<f64>,
    y: Option<f64>,
    opts: &CompareOptions,
) -> Option<(f64, f64)> {
    if g == n {
        return None;
    }
    match (x, y) {
        (Some(x), Some(y)) => {
            if (x.is_nan() && y.is_nan()) || x == y {
                return None;
            }
            if !(x.is_finite() && y.is_finite()) {
                // one side NaN or infinite and the two not equal
                return Some((f64::INFINITY, f64::INFINITY));
            }
            let abs = (y - x).abs();
            if abs <= opts.atol + opts.rtol * x.abs() {
                return None;
            }
            let rel = if x == 0.0 { f64::INFINITY } else { abs / x.abs() };
            Some((abs, rel))
        }
        _ => Some((f64::NAN, f64::NAN)),
    }
}

/// The running result of one compared column, value pair by value pair in GOLDEN's row order:
/// what [`ColumnDiff`] reports, and nothing more (a [`Mismatch`] is built only when it becomes
/// the first or the worst).
#[derive(Debug, Clone)]
struct ColumnAcc {
    count: usize,
    max_abs: f64,
    max_rel: f64,
    first: Option<Mismatch>,
    worst: Option<Mismatch>,
}

impl ColumnAcc {
    fn new() -> ColumnAcc {
        ColumnAcc { count: 0, max_abs: f64::NAN, max_rel: f64::NAN, first: None, worst: None }
    }

    /// Adds the pair (`gv`, `nv`) of the row labelled `label()`.
    fn add(&mut self, gv: &str, nv: &str, label: impl FnOnce() -> String, opts: &CompareOptions) {
        let (x, y) = (number(gv), number(nv));
        // Column-wide maxima over every numeric pair.
        if let (Some(x), Some(y)) = (x, y)
            && x.is_finite()
            && y.is_finite()
        {
            let a = (y - x).abs();
            let r = if a == 0.0 {
                0.0
            } else if x == 0.0 {
                f64::INFINITY
            } else {
                a / x.abs()
            };
            self.max_abs = if self.max_abs.is_nan() { a } else { self.max_abs.max(a) };
            self.max_rel = if self.max_rel.is_nan() { r } else { self.max_rel.max(r) };
        }
        let Some((abs_diff, rel_diff)) = field_diff(gv, nv, x, y, opts) else {
            return;
        };
        if !abs_diff.is_nan() {
            self.max_abs =
                if self.max_abs.is_nan() { abs_diff } else { self.max_abs.max(abs_diff) };
            self.max_rel =
                if self.max_rel.is_nan() { rel_diff } else { self.max_rel.max(rel_diff) };
        }
        self.count += 1;
        let rank = |x: f64| if x.is_nan() { f64::INFINITY } else { x };
        let is_worst = self.worst.as_ref().is_none_or(|w| rank(abs_diff) > rank(w.abs_diff));
        let is_first = self.first.is_none();
        if !(is_worst || is_first) {
            return;
        }
        let m = Mismatch {
            row: label(),
            golden: gv.to_string(),
            new: nv.to_string(),
            abs_diff,
            rel_diff,
        };
        match (is_first, is_worst) {
            (true, true) => {
                self.worst = Some(m.clone());
                self.first = Some(m);
            }
            (true, false) => self.first = Some(m),
            _ => self.worst = Some(m),
        }
    }

    /// The column's diff, when a value differs.
    fn finish(self, column: &str) -> Option<ColumnDiff> {
        let ColumnAcc { count, max_abs, max_rel, first, worst } = self;
        Some(ColumnDiff {
            column: column.to_string(),
            count,
            max_abs,
            max_rel,
            first: first?,
            worst: worst?,
        })
    }
}

/// The column indices of the alignment key of a summary-like header: the columns before
/// `scenario`, plus `planner`.
fn key_columns(headers: &[String]) -> Vec<String> {
    let lead = headers.iter().position(|h| h == "scenario").unwrap_or(0);
    let mut k: Vec<String> = headers[..lead].to_vec();
    if headers.iter().any(|h| h == "planner") && !k.iter().any(|h| h == "planner") {
        k.push("planner".into());
    }
    k
}

/// A key field normalised so that numbers match by value.
fn key_part(s: &str) -> String {
    match number(s) {
        Some(x) => format!("{x:?}"),
        None => s.to_string(),
    }
}

/// The columns a comparison reads, from the two headers: which are compared and which form the
/// key, with their indices in GOLDEN and NEW.
struct Columns {
    alignment: Alignment,
    /// the `--columns` names GOLDEN has
    present: Vec<String>,
    /// the compared columns, in GOLDEN's order
    compared: Vec<String>,
    /// (GOLDEN, NEW) index of each compared column
    cmp_index: Vec<(usize, usize)>,
    /// the key columns (summary-like files)
    keys: Vec<String>,
    /// (GOLDEN, NEW) index of each key column
    key_index: Vec<(usize, usize)>,
}

/// The [`Columns`] of GOLDEN `g` (the header of `gpath`) against NEW `n`; bad input when a
/// compared or key column is named twice in either file, or missing in NEW.
fn columns(
    gpath: &Path,
    g: &[String],
    npath: &Path,
    n: &[String],
    opts: &CompareOptions,
) -> Result<Columns> {
    let alignment = alignment_of(g);
    // The columns to compare, in GOLDEN's order.
    let present: Vec<String> = match &opts.columns {
        Some(cols) => cols.iter().filter(|c| position(g, c).is_some()).cloned().collect(),
        None => Vec::new(),
    };
    let compared: Vec<String> = g
        .iter()
        .filter(|h| match &opts.columns {
            Some(cols) => cols.contains(h) || (alignment == Alignment::Time && *h == "t"),
            None => !TIMING_COLUMNS.contains(&h.as_str()),
        })
        .cloned()
        .collect();
    let keys = if alignment == Alignment::Key { key_columns(g) } else { Vec::new() };
    // a column is found by its name: two of one name would compare the first twice
    for (path, headers, which) in [(gpath, g, "GOLDEN"), (npath, n, "NEW")] {
        let twice = headers
            .iter()
            .enumerate()
            .find(|(i, h)| headers[..*i].contains(h) && (compared.contains(h) || keys.contains(h)));
        if let Some((i, h)) = twice {
            return Err(Error::invalid(
                h.as_str(),
                format!(
                    "is the name of two columns of {which} {} (column {} again): columns are \
                     compared by name",
                    path.display(),
                    i + 1
                ),
            ));
        }
    }
    // Every compared or key column must exist in NEW.
    let mut index = Vec::with_capacity(compared.len() + keys.len());
    for c in compared.iter().chain(&keys) {
        let gi = position(g, c).unwrap_or(0);
        let ni = position(n, c).ok_or_else(|| {
            Error::invalid(
                c.as_str(),
                format!(
                    "is a column of GOLDEN {} but missing in NEW {}",
                    gpath.display(),
                    npath.display()
                ),
            )
        })?;
        index.push((gi, ni));
    }
    let key_index = index.split_off(compared.len());
    Ok(Columns { alignment, present, compared, cmp_index: index, keys, key_index })
}

/// The error of two files of different lengths.
fn row_counts_differ(gpath: &Path, g_rows: usize, npath: &Path, n_rows: usize) -> Error {
    Error::Syntax {
        path: npath.to_path_buf(),
        message: format!("has {n_rows} data rows, GOLDEN {} has {g_rows}", gpath.display()),
    }
}

/// The comparison of `gpath` with `npath` once every row went through `accs`.
fn file_comparison(
    gpath: &Path,
    npath: &Path,
    rows: usize,
    cols: Columns,
    accs: Vec<ColumnAcc>,
) -> (FileComparison, Vec<String>) {
    let diffs = cols.compared.iter().zip(accs).filter_map(|(c, acc)| acc.finish(c)).collect();
    let comparison = FileComparison {
        golden: gpath.to_path_buf(),
        new: npath.to_path_buf(),
        alignment: cols.alignment,
        rows,
        compared: cols.compared,
        diffs,
    };
    (comparison, cols.present)
}

/// Compares a trajectory-like or index-aligned GOLDEN (`g`, its header read) with the file
/// `npath`, reading both in lockstep: memory holds one record of each and the running
/// [`ColumnAcc`] of each column, whatever the number of rows.
///
/// The errors, and their precedence, are those of reading both files whole and then comparing:
/// an error of GOLDEN (anywhere in it) first, then one of NEW, then a column named twice or
/// missing in NEW, then different row counts (the longer file is read to its end for its
/// count). When an error is met, the files are read on as far as needed to find one that ranks
/// before it.
fn compare_streams(
    mut g: Records,
    npath: &Path,
    opts: &CompareOptions,
) -> Result<(FileComparison, Vec<String>)> {
    let gpath = g.path().to_path_buf();
    let mut n = match Records::open(npath) {
        Ok(n) => n,
        Err(e) => {
            g.drain()?;
            return Err(e);
        }
    };
    let cols = match columns(&gpath, g.headers(), npath, n.headers(), opts) {
        Ok(cols) => cols,
        Err(e) => {
            g.drain()?;
            n.drain()?;
            return Err(e);
        }
    };
    let ti = position(g.headers(), "t").unwrap_or(0);
    let mut accs = vec![ColumnAcc::new(); cols.compared.len()];
    let mut rows = 0;
    loop {
        let more_g = g.advance()?;
        let more_n = match n.advance() {
            Ok(more) => more,
            Err(e) => {
                g.drain()?;
                return Err(e);
            }
        };
        match (more_g, more_n) {
            (true, true) => {}
            (false, false) => break,
            (true, false) => {
                let g_rows = rows + 1 + g.drain()?;
                return Err(row_counts_differ(&gpath, g_rows, npath, rows));
            }
            (false, true) => {
                let n_rows = rows + 1 + n.drain()?;
                return Err(row_counts_differ(&gpath, rows, npath, n_rows));
            }
        }
        rows += 1;
        let label = || match cols.alignment {
            Alignment::Time => format!("t={}", g.field(ti)),
            _ => format!("row {rows}"),
        };
        for (acc, &(gi, ni)) in accs.iter_mut().zip(&cols.cmp_index) {
            acc.add(g.field(gi), n.field(ni), label, opts);
        }
    }
    Ok(file_comparison(&gpath, npath, rows, cols, accs))
}

/// Index of the column `name` of `headers`, if any.
fn position(headers: &[String], name: &str) -> Option<usize> {
    headers.iter().position(|h| h == name)
}

/// Compares two tables read whole: summary-like files, aligned by key (other files are compared
/// by [`compare_streams`]; here they would be aligned by row index).
fn compare_tables(
    gpath: &Path,
    g: &Table,
    npath: &Path,
    n: &Table,
    opts: &CompareOptions,
) -> Result<(FileComparison, Vec<String>)> {
    let cols = columns(gpath, &g.headers, npath, &n.headers, opts)?;
    if g.rows.len() != n.rows.len() {
        return Err(row_counts_differ(gpath, g.rows.len(), npath, n.rows.len()));
    }
    // Row alignment: for each GOLDEN row, its NEW row and its label. The rows are as many
    // (checked above) and their keys unique, so every key matched is a one-to-one alignment.
    let matched: Vec<(usize, String)> = match cols.alignment {
        Alignment::Time | Alignment::Index => {
            (0..g.rows.len()).map(|i| (i, format!("row {}", i + 1))).collect()
        }
        Alignment::Key => {
            let key_of = |row: &[String], side: usize| -> Vec<String> {
                cols.key_index
                    .iter()
                    .map(|&(gi, ni)| key_part(&row[if side == 0 { gi } else { ni }]))
                    .collect()
            };
            let label = |row: &[String], side: usize| -> String {
                cols.keys
                    .iter()
                    .zip(&cols.key_index)
                    .map(|(k, &(gi, ni))| format!("{k}={}", row[if side == 0 { gi } else { ni }]))
                    .collect::<Vec<_>>()
                    .join(",")
            };
            // each file's rows by key: a key names one row, or the rows cannot be aligned
            let mut by_key: Vec<HashMap<Vec<String>, usize>> = Vec::with_capacity(2);
            for (side, (path, table)) in [(gpath, g), (npath, n)].into_iter().enumerate() {
                let mut rows = HashMap::with_capacity(table.rows.len());
                for (j, r) in table.rows.iter().enumerate() {
                    if let Some(first) = rows.insert(key_of(r, side), j) {
                        return Err(Error::Syntax {
                            path: path.to_path_buf(),
                            message: format!(
                                "rows {} and {} have the same key {}: summary rows are matched by \
                                 their key",
                                first + 1,
                                j + 1,
                                label(&table.rows[first], side)
                            ),
                        });
                    }
                }
                by_key.push(rows);
            }
            let mut matched = Vec::with_capacity(g.rows.len());
            for (i, r) in g.rows.iter().enumerate() {
                let Some(&j) = by_key[1].get(&key_of(r, 0)) else {
                    return Err(Error::Syntax {
                        path: npath.to_path_buf(),
                        message: format!(
                            "has no row with the key {} (row {} of GOLDEN {}): summary rows are \
                             matched by their key",
                            label(r, 0),
                            i + 1,
                            gpath.display()
                        ),
                    });
                };
                matched.push((j, label(r, 0)));
            }
            matched
        }
    };
    // Value comparison, column by column.
    let mut accs = vec![ColumnAcc::new(); cols.compared.len()];
    for (acc, &(gi, ni)) in accs.iter_mut().zip(&cols.cmp_index) {
        for (grow, (j, label)) in g.rows.iter().zip(&matched) {
            acc.add(&grow[gi], &n.rows[*j][ni], || label.clone(), opts);
        }
    }
    Ok(file_comparison(gpath, npath, g.rows.len(), cols, accs))
}
