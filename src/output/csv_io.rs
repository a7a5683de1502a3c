//! `trajectory.csv` and `summary.csv` (docs/outputs.md): writing them, reading them back typed, and
//! reading any CSV as a plain [`Table`] of strings for `compare` and `plot`.
//!
//! This module and the simulation output are the only users of the `csv` crate.
//!
//! Numbers are written with [`format_f64`]: the shortest text that parses back to the same f64
//! bits (Rust's `Display`, switching to exponent notation outside 1e-5 ≤ |x| < 1e16 so that tiny
//! values such as a 1e-13 rad/s base rate stay short). NaN and infinities are never written: the
//! writers return an [`Error::Failed`] with status `numerical_error` that names the column (and,
//! for trajectories, the time) instead.
//!
//! Reading errors are bad input ([`Error::Read`] for I/O, [`Error::Syntax`] for the rest) and name
//! the file, the line (the header is line 1) and the column.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::output::atomic::{Staged, TempFile};
use crate::plan::PlannerKind;
use crate::trajectory::{
    RowPreparer, Sample, SampleSink, SinkFactory, Space, Status, Summary, Trajectory,
    trajectory_columns,
};

/// A CSV file as text: its header and its data rows, every row as long as the header.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Index of the column named `name`, if any.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name)
    }
}

/// The shortest decimal text that parses back to exactly `x` (including the sign of `-0`).
/// Plain decimal for 1e-5 ≤ |x| < 1e16 (and zero), exponent notation (`1.5e-13`) otherwise.
/// Non-finite values format as Rust does (`NaN`, `inf`); the writers below refuse them.
pub fn format_f64(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let mut out = Vec::with_capacity(24);
    push_f64(&mut out, &mut zmij::Buffer::new(), x);
    String::from_utf8(out).unwrap_or_default()
}

/// `x` with `decimals` decimals, as `{x:.N}` writes it, for a message; at |x| ≥ 1e16, where
/// [`format_f64`] switches to its exponent form and `{x:.N}` would spell out every integer digit
/// (309 of them for 1e308), and for a non-finite x, [`format_f64`]'s `1e308`, `inf`.
pub fn format_fixed(x: f64, decimals: usize) -> String {
    if x.abs() < 1e16 { format!("{x:.decimals$}") } else { format_f64(x) }
}

/// `x` with at most `decimals` decimals: `{x:.N}` without its trailing zeros (`0.01`, `2`), for
/// tick labels and messages.
pub fn format_trimmed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// Appends the text of [`format_f64`] of a finite `x` to `out`, through `digits` (reused from
/// call to call: no allocation). zmij's shortest round-trip digits are those of Rust's `Display`
/// and its notation switches at the same bounds (plain decimal for 1e-5 ≤ |x| < 1e16, `1.5e-13`
/// outside); an integral value differs, `1.0` where `Display` writes `1`, so a trailing `.0` is
/// dropped, and so does a positive exponent, `1e+16` where `Display` writes `1e16`, so its `+`
/// is dropped. The two differ also when x lies exactly halfway between the two closest
/// candidates (zmij rounds to even, `Display` up): such an x, which has a short exact decimal
/// expansion and never arises in a plan's figures but at |x| ≳ 1e15, is written by `Display`
/// itself.
pub fn push_f64(out: &mut Vec<u8>, digits: &mut zmij::Buffer, x: f64) {
    let text = digits.format_finite(x).as_bytes();
    if halfway(x, || significant_digits(text)) {
        use std::io::Write;
        let a = x.abs();
        // writing to a Vec cannot fail
        let _ = if (1e-5..1e16).contains(&a) { write!(out, "{x}") } else { write!(out, "{x:e}") };
        return;
    }
    if x.abs() >= 1e16
        && let Some(plus) = text.iter().position(|&b| b == b'+')
    {
        out.extend_from_slice(&text[..plus]);
        out.extend_from_slice(&text[plus + 1..]);
        return;
    }
    out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
}

/// The number of significant digits of a decimal text (`-0.00120`, `1.5e-13`, `1230.0`).
fn significant_digits(text: &[u8]) -> usize {
    let mantissa = text.split(|&b| b == b'e').next().unwrap_or_default();
    let mut digits = mantissa.iter().filter(|b| b.is_ascii_digit());
    let mut n = 0;
    let mut zeros = 0;
    for &b in digits.by_ref().skip_while(|&&b| b == b'0') {
        if b == b'0' {
            zeros += 1;
        } else {
            n += zeros + 1;
            zeros = 0;
        }
    }
    n
}

/// Whether the exact value of x has n + 1 significant digits, the last a 5: x then lies exactly
/// halfway between two decimals of n digits. `n` is counted only for the x whose exact decimal
/// significand is short enough to be such a tie (few are: a plan's values have long expansions).
fn halfway(x: f64, n: impl FnOnce() -> usize) -> bool {
    let bits = x.to_bits();
    let (biased, fraction) = ((bits >> 52) & 0x7ff, bits & ((1 << 52) - 1));
    if biased == 0 && fraction == 0 {
        return false;
    }
    // x = ±m·2^e with m odd
    let (m, e) = match biased {
        0 => (fraction, -1074),
        _ => (fraction | (1 << 52), biased as i64 - 1075),
    };
    let (m, e) = (m >> m.trailing_zeros(), e + i64::from(m.trailing_zeros()));
    // the exact decimal significand: m·2^e for e ≥ 0, m·5^-e (x·10^-e) otherwise; beyond 10^18
    // it has more digits than any n + 1 (n ≤ 17)
    let exact = if e >= 0 {
        let Some(s) = u32::try_from(e).ok().and_then(|e| u128::from(m).checked_shl(e)) else {
            return true; // |x| ≥ 2^75: leave the spelling to Display
        };
        if s >> e != u128::from(m) {
            return true;
        }
        let mut s = s;
        while s % 10 == 0 {
            s /= 10;
        }
        s
    } else {
        let Some(s) = u32::try_from(-e)
            .ok()
            .filter(|&j| j < 26)
            .and_then(|j| 5u128.checked_pow(j))
            .and_then(|p| p.checked_mul(u128::from(m)))
        else {
            return false;
        };
        s
    };
    if exact % 10 != 5 {
        return false;
    }
    let n = n() as u32;
    exact >= 10u128.pow(n) && exact < 10u128.pow(n + 1)
}

fn numerical(message: String) -> Error {
    Error::failed(Status::NumericalError, message)
}

fn in_memory(e: csv::Error) -> Error {
    Error::Write { path: PathBuf::from("<memory>"), source: std::io::Error::other(e.to_string()) }
}

fn finish(w: csv::Writer<Vec<u8>>) -> Result<Vec<u8>> {
    w.into_inner().map_err(|e| in_memory(e.into_error().into()))
}

/// The text of trajectory.csv, line by line, into one reused buffer: the header of
/// [`trajectory_columns`], then one line per sample (no allocation per field or row).
struct RowFormat {
    n: usize,
    a: usize,
    space: Space,
    columns: Vec<String>,
    line: Vec<u8>,
    digits: zmij::Buffer,
    /// data rows formatted so far
    rows: usize,
}

impl RowFormat {
    fn new(n: usize, a: usize, space: Space) -> RowFormat {
        let columns = trajectory_columns(n, a, space);
        let line = Vec::with_capacity(columns.len() * 24);
        RowFormat { n, a, space, columns, line, digits: zmij::Buffer::new(), rows: 0 }
    }

    /// The header line.
    fn header(&mut self) -> &[u8] {
        self.line.clear();
        self.line.extend_from_slice(self.columns.join(",").as_bytes());
        self.line.push(b'\n');
        &self.line
    }

    /// The line of the next sample. Fails with status `numerical_error` on a NaN or infinite
    /// value (naming the column and the time), and on a sample whose vectors do not have n
    /// joints and A arms.
    fn row(&mut self, s: &Sample) -> Result<&[u8]> {
        let (n, a, i, space) = (self.n, self.a, self.rows, self.space);
        if !fits(n, a, space, s) {
            let lens = [s.q().len(), s.dq().len(), s.ddq().len(), s.tau().len()];
            return Err(numerical(format!(
                "trajectory sample {i} (t = {}) has q/dq/ddq/tau lengths {lens:?}, {} zeta and {} end-effectors; \
                 expected {n} joints and {a} arms with frames of {} values",
                s.t,
                s.zeta().len(),
                s.n_arms(),
                space.frame_len()
            )));
        }
        self.line.clear();
        for (col, x) in self.columns.iter().zip(row_values(s).chain([s.energy])) {
            if !x.is_finite() {
                return Err(numerical(format!(
                    "trajectory column {col} is {x} at t = {} (row {})",
                    s.t,
                    i + 1
                )));
            }
            push_field(&mut self.line, &mut self.digits, x);
        }
        Ok(self.end_line())
    }

    /// The line of the next sample from `prepared`, the text [`PlanarRows`] made of every
    /// column but the energy; [`RowFormat::row`] (with its message) when the energy is not finite.
    fn row_prepared(&mut self, s: &Sample, prepared: &[u8]) -> Result<&[u8]> {
        if !s.energy.is_finite() {
            return self.row(s);
        }
        self.line.clear();
        self.line.extend_from_slice(prepared);
        push_field(&mut self.line, &mut self.digits, s.energy);
        Ok(self.end_line())
    }

    /// Ends the line (its last comma becomes the newline) and counts the row.
    fn end_line(&mut self) -> &[u8] {
        if let Some(last) = self.line.last_mut() {
            *last = b'\n';
        }
        self.rows += 1;
        &self.line
    }
}

/// Whether a sample has the vectors of n joints and A arms in `space`.
fn fits(n: usize, a: usize, space: Space, s: &Sample) -> bool {
    let lens = [s.q().len(), s.dq().len(), s.ddq().len(), s.tau().len()];
    lens.iter().all(|&l| l == n)
        && s.zeta().len() == a * space.zeta_per_arm()
        && s.n_arms() == a
        && s.base().len() == space.frame_len()
}

/// A row's values in the columns' order but for the last column, the running energy.
fn row_values(s: &Sample) -> impl Iterator<Item = f64> + '_ {
    std::iter::once(s.t).chain(s.values().iter().copied()).chain([s.ke, s.power])
}

/// `x` and a comma.
fn push_field(line: &mut Vec<u8>, digits: &mut zmij::Buffer, x: f64) {
    push_f64(line, digits, x);
    line.push(b',');
}

/// Formats planar rows on the threads that sample them ([`RowPreparer`]): every column but the
/// running energy, which is known only in time order. Spatial rows are left to
/// [`RowFormat::row`], in order: their quaternion signs follow the row before. A row that does
/// not fit or holds a value that is not finite is left to it too, for its message.
#[derive(Debug)]
struct PlanarRows {
    n: usize,
    a: usize,
    /// bytes a row's text takes, about (the buffer's first capacity)
    width: usize,
}

impl RowPreparer for PlanarRows {
    fn prepare(&self, s: &Sample) -> Option<Vec<u8>> {
        if !fits(self.n, self.a, Space::Planar, s) {
            return None;
        }
        let mut line = Vec::with_capacity(self.width);
        let mut digits = zmij::Buffer::new();
        for x in row_values(s) {
            if !x.is_finite() {
                return None;
            }
            push_field(&mut line, &mut digits, x);
        }
        Some(line)
    }
}

/// The bytes of `trajectory.csv` for `t`: the header of [`trajectory_columns`], then one row per
/// sample. Fails with status `numerical_error` on a NaN or infinite value (naming the column and
/// the time), and on a sample whose vectors do not have the trajectory's n joints and A arms.
pub fn trajectory_bytes(t: &Trajectory) -> Result<Vec<u8>> {
    let mut format = RowFormat::new(t.n_joints, t.n_arms, t.space);
    let mut out = format.header().to_vec();
    for s in &t.samples {
        out.extend_from_slice(format.row(s)?);
    }
    Ok(out)
}

/// `trajectory.csv` streamed while a plan is produced: the header at creation, each row as it
/// is pushed, to a temporary sibling of the final path ([`TempFile`]) that
/// [`TrajectoryFile::finish`] stages for a [`Batch`](crate::output::atomic::Batch). Memory stays
/// that of one row and the file buffer, whatever the number of samples.
///
/// A row that cannot be written as a number (NaN, infinity, wrong lengths) is not an error of
/// [`SampleSink::push`]: the planner's own checks report the plan as `numerical_error` and drop
/// it. The file stops there, and [`TrajectoryFile::finish`] refuses it with that row's message.
#[derive(Debug)]
pub struct TrajectoryFile {
    file: TempFile,
    format: RowFormat,
    /// the first row that could not be written
    failure: Option<Error>,
}

impl std::fmt::Debug for RowFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RowFormat").field("n", &self.n).field("a", &self.a).finish_non_exhaustive()
    }
}

impl TrajectoryFile {
    /// Starts `path` (its temporary) for n joints and A arms, header written.
    pub fn create(
        path: &Path,
        n_joints: usize,
        n_arms: usize,
        space: Space,
    ) -> Result<TrajectoryFile> {
        let mut format = RowFormat::new(n_joints, n_arms, space);
        let mut file = TempFile::create(path)?;
        file.write(format.header())?;
        Ok(TrajectoryFile { file, format, failure: None })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        self.file.path()
    }

    /// Writes the line `row` formats, or keeps its error as the file's failure (the file stops
    /// there; [`TrajectoryFile::finish`] reports it).
    fn write_line(&mut self, row: impl FnOnce(&mut RowFormat) -> Result<&[u8]>) -> Result<()> {
        let TrajectoryFile { file, format, failure } = self;
        if failure.is_some() {
            return Ok(());
        }
        match row(format) {
            Ok(line) => file.write(line),
            Err(e) => {
                *failure = Some(e);
                Ok(())
            }
        }
    }

    /// The complete file, staged for renaming into place; the first unwritable row's error if
    /// there was one (the temporary is then removed).
    pub fn finish(self) -> Result<Staged> {
        match self.failure {
            Some(e) => Err(e),
            None => self.file.finish(),
        }
    }
}

impl SampleSink for TrajectoryFile {
    fn push(&mut self, sample: Sample) -> Result<()> {
        self.write_line(|format| format.row(&sample))
    }

    fn preparer(&self) -> Option<Arc<dyn RowPreparer>> {
        let RowFormat { n, a, space, .. } = self.format;
        let width = self.format.line.capacity();
        (space == Space::Planar)
            .then(|| Arc::new(PlanarRows { n, a, width }) as Arc<dyn RowPreparer>)
    }

    fn push_prepared(&mut self, sample: Sample, prepared: Vec<u8>) -> Result<()> {
        self.write_line(|format| format.row_prepared(&sample, &prepared))
    }

    fn into_any(self: Box<Self>) -> Box<dyn std::any::Any + Send> {
        self
    }
}

/// Opens a [`TrajectoryFile`] at `path` for each plan a planner produces (a planner that tries
/// several candidates keeps one; the others' temporaries are removed when dropped).
#[derive(Debug, Clone)]
pub struct TrajectoryFiles {
    pub path: PathBuf,
}

impl SinkFactory for TrajectoryFiles {
    fn open(&self, n_joints: usize, n_arms: usize, space: Space) -> Result<Box<dyn SampleSink>> {
        Ok(Box::new(TrajectoryFile::create(&self.path, n_joints, n_arms, space)?))
    }
}

/// The bytes of `summary.csv` for `rows`, columns [`Summary::COLUMNS`]. `None` is an empty field.
/// Fails with status `numerical_error` on a NaN or infinite value, naming the planner and column.
pub fn summary_bytes(rows: &[Summary]) -> Result<Vec<u8>> {
    let header: Vec<String> = Summary::COLUMNS.iter().map(|c| c.to_string()).collect();
    let records = rows.iter().map(summary_record).collect::<Result<Vec<_>>>()?;
    table_bytes(&header, &records)
}

/// The bytes of a CSV table of text fields (e.g. a sweep's summary: its varied keys, then
/// [`Summary::COLUMNS`]).
pub fn table_bytes(header: &[String], rows: &[Vec<String>]) -> Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    w.write_record(header).map_err(in_memory)?;
    for r in rows {
        w.write_record(r).map_err(in_memory)?;
    }
    finish(w)
}

/// One summary row as the text fields of [`Summary::COLUMNS`] (used by `summary_bytes`, and by a
/// sweep that prepends its varied keys).
pub fn summary_record(r: &Summary) -> Result<Vec<String>> {
    let num = |col: &str, x: f64| -> Result<String> {
        if x.is_finite() {
            Ok(format_f64(x))
        } else {
            Err(numerical(format!("summary column {col} of planner {} is {x}", r.planner)))
        }
    };
    let opt = |col: &str, x: Option<f64>| -> Result<String> {
        x.map_or(Ok(String::new()), |x| num(col, x))
    };
    Ok(vec![
        r.scenario.clone(),
        r.planner.as_str().to_string(),
        r.status.as_str().to_string(),
        num("horizon", r.horizon)?,
        opt("objective", r.objective)?,
        opt("ke_integral", r.ke_integral)?,
        opt("actuator_energy", r.actuator_energy)?,
        opt("peak_power", r.peak_power)?,
        opt("final_ke", r.final_ke)?,
        opt("max_base_rate", r.max_base_rate)?,
        opt("capture_pos_err", r.capture_pos_err)?,
        opt("capture_vel_err", r.capture_vel_err)?,
        opt("peak_joint_rate", r.peak_joint_rate)?,
        num("solve_seconds", r.solve_seconds)?,
        r.iterations.to_string(),
    ])
}

fn syntax(path: &Path, message: String) -> Error {
    Error::Syntax { path: path.to_path_buf(), message }
}

/// Maps a csv error while reading `path` to a bad-input error that names the line.
fn read_error(path: &Path, e: csv::Error) -> Error {
    let line = e.position().map(|p| p.line());
    match e.into_kind() {
        csv::ErrorKind::Io(source) => Error::Read { path: path.to_path_buf(), source },
        csv::ErrorKind::Utf8 { pos, err } => syntax(
            path,
            format!(
                "line {}: field {} is not valid UTF-8",
                pos.map_or(0, |p| p.line()),
                err.field() + 1
            ),
        ),
        csv::ErrorKind::UnequalLengths { pos, expected_len, len } => syntax(
            path,
            format!(
                "line {}: {len} fields, but the header has {expected_len}",
                pos.map_or(0, |p| p.line())
            ),
        ),
        other => syntax(
            path,
            match line {
                Some(l) => format!("line {l}: {other:?}"),
                None => format!("{other:?}"),
            },
        ),
    }
}

/// A CSV file with a header row, read record by record into one reused record: memory stays that
/// of one row, whatever the file's length. The rules and messages are those of [`read_table`],
/// which reads through it.
#[derive(Debug)]
pub struct Records {
    path: PathBuf,
    reader: csv::Reader<std::fs::File>,
    headers: Vec<String>,
    record: csv::StringRecord,
}

impl Records {
    /// Opens `path` and reads its header, which must not be empty.
    pub fn open(path: &Path) -> Result<Records> {
        let file = std::fs::File::open(path)
            .map_err(|source| Error::Read { path: path.to_path_buf(), source })?;
        let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(file);
        let headers: Vec<String> =
            reader.headers().map_err(|e| read_error(path, e))?.iter().map(String::from).collect();
        if headers.is_empty() || headers.iter().all(|h| h.is_empty()) {
            return Err(syntax(path, "has no header row".into()));
        }
        Ok(Records { path: path.to_path_buf(), reader, headers, record: csv::StringRecord::new() })
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The header's fields.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// Reads the next data row into the current record; false at the end of the file. A row
    /// with another number of fields than the header is an error naming its line.
    pub fn advance(&mut self) -> Result<bool> {
        self.reader.read_record(&mut self.record).map_err(|e| read_error(&self.path, e))
    }

    /// Field `i` of the current record (empty beyond its end).
    pub fn field(&self, i: usize) -> &str {
        self.record.get(i).unwrap_or_default()
    }

    /// The fields of the current record.
    pub fn fields(&self) -> impl Iterator<Item = &str> {
        self.record.iter()
    }

    /// The rest of the file as a [`Table`] (the header already read, so a pipe is read once).
    pub fn into_table(mut self) -> Result<Table> {
        let mut rows = Vec::new();
        while self.advance()? {
            rows.push(self.fields().map(String::from).collect());
        }
        Ok(Table { headers: self.headers, rows })
    }

    /// Reads the rest of the file, returning how many data rows it had, or its first error.
    pub fn drain(&mut self) -> Result<usize> {
        let mut rows = 0;
        while self.advance()? {
            rows += 1;
        }
        Ok(rows)
    }
}

/// Reads any CSV file with a header row as text. Every row must have as many fields as the header;
/// the header must not be empty. Surrounding whitespace is kept (compare sees fields as written).
pub fn read_table(path: &Path) -> Result<Table> {
    Records::open(path)?.into_table()
}

/// Counts the columns `prefix1`, `prefix2`, … (consecutive from 1) in `headers`.
fn count_numbered(headers: &[String], prefix: &str) -> usize {
    let mut k = 0;
    while headers.iter().any(|h| *h == format!("{prefix}{}", k + 1)) {
        k += 1;
    }
    k
}

/// Parses one numeric field of `path` (line `line`, column `col`); it must be a finite number.
fn parse_field(path: &Path, line: usize, col: &str, text: &str) -> Result<f64> {
    finite_number(col, text).map_err(|m| syntax(path, format!("line {line}, {m}")))
}

/// The finite number `text` of column `col`, or why it is not one.
fn finite_number(col: &str, text: &str) -> std::result::Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!("column {col}: `{text}` is not a finite number")),
        Err(_) => Err(format!("column {col}: `{text}` is not a number")),
    }
}

/// The layout of a `trajectory.csv` header: the robot kind, n and A inferred from it (a
/// `base_qw` column is spatial; the `q1…` and `zeta1…` columns count), and its columns, which
/// must then be exactly [`trajectory_columns`]`(n, A, kind)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryLayout {
    pub n_joints: usize,
    pub n_arms: usize,
    pub space: Space,
    columns: Vec<String>,
}

impl TrajectoryLayout {
    /// The layout of `headers`, the header of `path`, or why it is not a trajectory.csv header.
    pub fn of(path: &Path, headers: &[String]) -> Result<TrajectoryLayout> {
        let has = |name: &str| headers.iter().any(|h| h == name);
        let space = if has("base_qw") { Space::Spatial } else { Space::Planar };
        let n = count_numbered(headers, "q");
        let a = count_numbered(headers, "zeta") / space.zeta_per_arm();
        let expected = trajectory_columns(n, a, space);
        if headers != expected {
            let at = headers
                .iter()
                .zip(&expected)
                .position(|(h, e)| h != e)
                .unwrap_or(headers.len().min(expected.len()));
            let found = headers.get(at).map_or("(end of header)".to_string(), |h| format!("`{h}`"));
            let wanted =
                expected.get(at).map_or("(end of header)".to_string(), |h| format!("`{h}`"));
            return Err(syntax(
                path,
                format!(
                    "not a trajectory.csv header for {n} joints and {a} arms: column {} is {found}, expected {wanted}",
                    at + 1
                ),
            ));
        }
        Ok(TrajectoryLayout { n_joints: n, n_arms: a, space, columns: expected })
    }

    /// The sample of one data row of `path` (line `line`, the header being line 1): every value
    /// a finite number.
    fn sample<'a>(
        &self,
        path: &Path,
        line: usize,
        fields: impl Iterator<Item = &'a str>,
    ) -> Result<Sample> {
        let mut v = Vec::with_capacity(self.columns.len());
        for (col, text) in self.columns.iter().zip(fields) {
            v.push(parse_field(path, line, col, text)?);
        }
        // t, the vectors in the columns' order, then KE, power and energy (the CSV reader
        // refuses a row whose length differs from the header's)
        let missing = || syntax(path, format!("line {line} does not have the header's columns"));
        if v.len() < 4 {
            return Err(missing());
        }
        let tail = v.split_off(v.len() - 3);
        let t = v.remove(0);
        let shape =
            [self.n_joints, self.n_arms * self.space.zeta_per_arm(), self.space.frame_len()];
        Sample::from_columns(t, v, shape, [tail[0], tail[1], tail[2]]).ok_or_else(missing)
    }
}

/// Reads a `trajectory.csv` back into a [`Trajectory`]. The robot kind, n and A are inferred
/// from the header ([`TrajectoryLayout`]). Every value must be a finite number, and there must
/// be at least one data row.
pub fn read_trajectory(path: &Path) -> Result<Trajectory> {
    let mut rows = TrajectoryRows::open(path)?;
    let mut samples = Vec::new();
    while let Some(sample) = rows.next_sample()? {
        samples.push(sample);
    }
    let TrajectoryLayout { n_joints, n_arms, space, .. } = rows.layout;
    Ok(Trajectory { n_joints, n_arms, space, samples })
}

/// A `trajectory.csv` read sample by sample ([`Records`]): memory stays that of one row
/// ([`read_trajectory`] collects its samples). The precedence of its errors is that of reading
/// the file whole first: a row that the CSV reader refuses (a field count that is not the
/// header's, text that is not UTF-8) is reported before a header that is not a trajectory's, and
/// before a field that is not a finite number, wherever in the file it is (the rest of the file
/// is read for it before such an error is returned).
#[derive(Debug)]
pub struct TrajectoryRows {
    records: Records,
    layout: TrajectoryLayout,
    /// data rows read so far
    rows: usize,
}

impl TrajectoryRows {
    /// Opens `path` and checks its header.
    pub fn open(path: &Path) -> Result<TrajectoryRows> {
        let mut records = Records::open(path)?;
        match TrajectoryLayout::of(path, records.headers()) {
            Ok(layout) => Ok(TrajectoryRows { records, layout, rows: 0 }),
            Err(e) => {
                records.drain()?;
                Err(e)
            }
        }
    }

    /// The header's layout: robot kind, joints and arms.
    pub fn layout(&self) -> &TrajectoryLayout {
        &self.layout
    }

    /// The next sample, `None` at the end of the file. A file without data rows is an error.
    pub fn next_sample(&mut self) -> Result<Option<Sample>> {
        if !self.records.advance()? {
            if self.rows == 0 {
                return Err(syntax(self.records.path(), "has no data rows".into()));
            }
            return Ok(None);
        }
        self.rows += 1;
        let Self { records, layout, rows } = self;
        match layout.sample(records.path(), *rows + 1, records.fields()) {
            Ok(s) => Ok(Some(s)),
            Err(e) => {
                records.drain()?;
                Err(e)
            }
        }
    }
}

/// Reads a `summary.csv` (or a sweep's, whose leading varied-key columns are skipped) into
/// [`Summary`] rows. Every column of [`Summary::COLUMNS`] must be present; other columns are
/// ignored. Each row is read by [`summary_from_fields`].
pub fn read_summary(path: &Path) -> Result<Vec<Summary>> {
    let table = read_table(path)?;
    let mut idx = [0usize; Summary::COLUMNS.len()];
    for (slot, name) in idx.iter_mut().zip(Summary::COLUMNS) {
        *slot =
            table.column(name).ok_or_else(|| syntax(path, format!("column {name} is missing")))?;
    }
    let mut out = Vec::with_capacity(table.rows.len());
    for (i, row) in table.rows.iter().enumerate() {
        let fields = idx.map(|k| row[k].as_str());
        let summary = summary_from_fields(&fields)
            .map_err(|m| syntax(path, format!("line {}, {m}", i + 2)))?;
        out.push(summary);
    }
    Ok(out)
}

/// One summary row from its text fields in [`Summary::COLUMNS`] order, as [`summary_record`]
/// writes them: `planner` a planner of this build, `status` a status word, `horizon` and
/// `solve_seconds` finite numbers, the figures between them finite numbers or empty (`None`),
/// `iterations` a non-negative integer. A refusal names the column and its text.
pub fn summary_from_fields(fields: &[&str]) -> std::result::Result<Summary, String> {
    if fields.len() != Summary::COLUMNS.len() {
        let n = Summary::COLUMNS.len();
        return Err(format!("{} summary fields, not {n}", fields.len()));
    }
    let field = |k: usize| fields[k];
    let num = |k: usize| finite_number(Summary::COLUMNS[k], field(k));
    let opt = |k: usize| -> std::result::Result<Option<f64>, String> {
        if field(k).trim().is_empty() { Ok(None) } else { num(k).map(Some) }
    };
    let iterations = field(14)
        .trim()
        .parse::<usize>()
        .map_err(|_| format!("column iterations: `{}` is not a non-negative integer", field(14)))?;
    let unknown = |k: usize, list: &[&str]| {
        let (col, list) = (Summary::COLUMNS[k], list.join(", "));
        format!("column {col}: `{}` is not one of {list}", field(k))
    };
    let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.as_str()).collect();
    let words = Status::ALL.map(Status::as_str);
    let planner = PlannerKind::parse(field(1)).ok_or_else(|| unknown(1, &names))?;
    let status = Status::parse(field(2)).ok_or_else(|| unknown(2, &words))?;
    Ok(Summary {
        scenario: field(0).to_string(),
        planner,
        status,
        horizon: num(3)?,
        objective: opt(4)?,
        ke_integral: opt(5)?,
        actuator_energy: opt(6)?,
        peak_power: opt(7)?,
        final_ke: opt(8)?,
        max_base_rate: opt(9)?,
        capture_pos_err: opt(10)?,
        capture_vel_err: opt(11)?,
        peak_joint_rate: opt(12)?,
        solve_seconds: num(13)?,
        iterations,
    })
}
