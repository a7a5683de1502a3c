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
//!   name) missing in NEW, a different number of rows, rows that cannot be aligned, a file of a
//!   GOLDEN folder missing in NEW, a `--columns` name that no GOLDEN file has.
//!
//! # Row alignment
//! * **trajectory-like** files (first column `t`): row i of GOLDEN against row i of NEW. The `t`
//!   column is always compared (even when `--columns` leaves it out), so grids that differ show up
//!   as a difference in `t`. A row is reported as `t=<golden t>`.
//! * **summary-like** files (a `planner` column): rows are matched by their key: the leading
//!   columns before `scenario` (a sweep's varied keys, spelled as given) plus `planner`. Key fields
//!   that are numbers match by value (`25` = `25.0`), others textually. A key that repeats is
//!   matched by order of occurrence. A GOLDEN key with no match in NEW is bad input (the rows
//!   cannot be aligned). A row is reported by its key, e.g. `plan.horizon=25,planner=local`.
//! * any other CSV: row i against row i, reported as `row <i>` (1-based data row).
//!
//! Folder mode compares every `summary.csv` and `trajectory.csv` found recursively under GOLDEN
//! with the file at the same relative path under NEW.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::csv_io::{Table, format_f64, read_table};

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
pub fn compare_files(
    golden: &Path,
    new: &Path,
    opts: &CompareOptions,
) -> Result<(FileComparison, Vec<String>)> {
    let g = read_table(golden)?;
    let n = read_table(new)?;
    compare_tables(golden, &g, new, &n, opts)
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

/// Compares two fields; `None` when they pass, else (abs diff, rel diff) (NaN for text).
fn field_diff(g: &str, n: &str, opts: &CompareOptions) -> Option<(f64, f64)> {
    if g == n {
        return None;
    }
    match (number(g), number(n)) {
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

fn compare_tables(
    gpath: &Path,
    g: &Table,
    npath: &Path,
    n: &Table,
    opts: &CompareOptions,
) -> Result<(FileComparison, Vec<String>)> {
    let alignment = alignment_of(&g.headers);
    // The columns to compare, in GOLDEN's order.
    let present: Vec<String> = match &opts.columns {
        Some(cols) => cols.iter().filter(|c| g.column(c).is_some()).cloned().collect(),
        None => Vec::new(),
    };
    let compared: Vec<String> = g
        .headers
        .iter()
        .filter(|h| match &opts.columns {
            Some(cols) => cols.contains(h) || (alignment == Alignment::Time && *h == "t"),
            None => !TIMING_COLUMNS.contains(&h.as_str()),
        })
        .cloned()
        .collect();
    let keys = if alignment == Alignment::Key { key_columns(&g.headers) } else { Vec::new() };
    // a column is found by its name: two of one name would compare the first twice
    for (path, t, which) in [(gpath, g, "GOLDEN"), (npath, n, "NEW")] {
        let twice = t.headers.iter().enumerate().find(|(i, h)| {
            t.headers[..*i].contains(h) && (compared.contains(h) || keys.contains(h))
        });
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
    let mut index = Vec::with_capacity(compared.len());
    for c in compared.iter().chain(&keys) {
        let gi = g.column(c).unwrap_or(0);
        let ni = n.column(c).ok_or_else(|| {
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
    let (cmp_index, key_index) = index.split_at(compared.len());
    if g.rows.len() != n.rows.len() {
        return Err(Error::Syntax {
            path: npath.to_path_buf(),
            message: format!(
                "has {} data rows, GOLDEN {} has {}",
                n.rows.len(),
                gpath.display(),
                g.rows.len()
            ),
        });
    }
    // Row alignment: for each GOLDEN row, its NEW row and its label.
    let mut matched: Vec<(usize, String)> = Vec::with_capacity(g.rows.len());
    match alignment {
        Alignment::Time => {
            let ti = g.column("t").unwrap_or(0);
            for (i, r) in g.rows.iter().enumerate() {
                matched.push((i, format!("t={}", r[ti])));
            }
        }
        Alignment::Index => {
            for i in 0..g.rows.len() {
                matched.push((i, format!("row {}", i + 1)));
            }
        }
        Alignment::Key => {
            let key_of = |row: &[String], side: usize| -> Vec<String> {
                key_index
                    .iter()
                    .map(|&(gi, ni)| key_part(&row[if side == 0 { gi } else { ni }]))
                    .collect()
            };
            let mut new_rows: HashMap<Vec<String>, Vec<usize>> = HashMap::new();
            for (j, r) in n.rows.iter().enumerate().rev() {
                new_rows.entry(key_of(r, 1)).or_default().push(j);
            }
            let mut by_key = Vec::with_capacity(g.rows.len());
            for (i, r) in g.rows.iter().enumerate() {
                let label = keys
                    .iter()
                    .zip(key_index)
                    .map(|(k, &(gi, _))| format!("{k}={}", r[gi]))
                    .collect::<Vec<_>>()
                    .join(",");
                let label = if label.is_empty() { format!("row {}", i + 1) } else { label };
                match new_rows.get_mut(&key_of(r, 0)).and_then(Vec::pop) {
                    Some(j) => by_key.push((j, label)),
                    None => break,
                }
            }
            if by_key.len() == g.rows.len() {
                matched = by_key;
            } else {
                // a key (planner, a sweep value) has no partner: the row counts agree (checked
                // above), so align by position and let the key columns differ as text (exit 1)
                matched = (0..g.rows.len()).map(|i| (i, format!("row {}", i + 1))).collect();
            }
        }
    }
    // Value comparison, column by column.
    let mut diffs = Vec::new();
    for (c, &(gi, ni)) in compared.iter().zip(cmp_index) {
        let mut count = 0;
        let (mut max_abs, mut max_rel) = (f64::NAN, f64::NAN);
        let mut first: Option<Mismatch> = None;
        let mut worst: Option<Mismatch> = None;
        for (grow, (j, label)) in g.rows.iter().zip(&matched) {
            let (gv, nv) = (&grow[gi], &n.rows[*j][ni]);
            // Column-wide maxima over every numeric pair.
            if let (Some(x), Some(y)) = (number(gv), number(nv))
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
                max_abs = if max_abs.is_nan() { a } else { max_abs.max(a) };
                max_rel = if max_rel.is_nan() { r } else { max_rel.max(r) };
            }
            let Some((abs_diff, rel_diff)) = field_diff(gv, nv, opts) else {
                continue;
            };
            if !abs_diff.is_nan() {
                max_abs = if max_abs.is_nan() { abs_diff } else { max_abs.max(abs_diff) };
                max_rel = if max_rel.is_nan() { rel_diff } else { max_rel.max(rel_diff) };
            }
            count += 1;
            let m = Mismatch {
                row: label.clone(),
                golden: gv.clone(),
                new: nv.clone(),
                abs_diff,
                rel_diff,
            };
            let rank = |x: f64| if x.is_nan() { f64::INFINITY } else { x };
            if worst.as_ref().is_none_or(|w| rank(abs_diff) > rank(w.abs_diff)) {
                worst = Some(m.clone());
            }
            if first.is_none() {
                first = Some(m);
            }
        }
        if let (Some(first), Some(worst)) = (first, worst) {
            diffs.push(ColumnDiff { column: c.clone(), count, max_abs, max_rel, first, worst });
        }
    }
    Ok((
        FileComparison {
            golden: gpath.to_path_buf(),
            new: npath.to_path_buf(),
            alignment,
            rows: g.rows.len(),
            compared,
            diffs,
        },
        present,
    ))
}
