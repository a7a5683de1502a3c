//! Append-only CSV journals: a file of CSV records (of any lengths) that grows by one record at a
//! time, each written with a single `write` as soon as it is known, so that a process killed at
//! any moment leaves every record it finished. `rpl sweep` keeps one per output folder
//! ([`crate::sweep::journal`] says what its records mean).
//!
//! * [`Appender::create`] writes the first records (a header) atomically, replacing any earlier
//!   file, then keeps the file open for appending; [`Appender::open`] continues an existing file
//!   after cutting it to a given length (to drop a torn last record).
//! * [`Appender::append`] writes one record and its `\n` in one `write_all` on an unbuffered file:
//!   the bytes reach the operating system before it returns (they survive the process being
//!   killed; they are not fsynced, so a machine crash may lose the last records).
//! * [`read`] returns the records of the newline-terminated part of the file, each with its line
//!   and byte offset, the line of an unterminated tail (a record whose write was cut short), and
//!   whether that part ends inside a quoted field (a write cut just after a newline in a field).
//!
//! Fields are quoted as in every CSV rpl writes (the csv crate's defaults).

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::atomic;

/// One record of a journal.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// 1-based line where the record starts
    pub line: u64,
    /// byte offset of its first byte (cutting the file here drops it and everything after it)
    pub start: u64,
    pub fields: Vec<String>,
}

/// What [`read`] found in a journal file.
#[derive(Debug, Clone, PartialEq)]
pub struct Contents {
    /// the records that end with a newline, in file order
    pub records: Vec<Record>,
    /// bytes up to and including the last newline
    pub end: u64,
    /// the line of the bytes after the last newline, when there are any (a torn write)
    pub unterminated: Option<u64>,
    /// whether the newline-terminated part ends inside a quoted field: its last record was cut
    /// short just after a newline within a field (a torn write too)
    pub open_quote: bool,
}

fn write_error(path: &Path, source: std::io::Error) -> Error {
    Error::Write { path: path.to_path_buf(), source }
}

/// The bytes of `records`, one CSV line each.
pub fn bytes(records: &[Vec<String>]) -> Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new().flexible(true).from_writer(Vec::new());
    for r in records {
        w.write_record(r).map_err(|e| in_memory(e.to_string()))?;
    }
    w.into_inner().map_err(|e| in_memory(e.into_error().to_string()))
}

fn in_memory(message: String) -> Error {
    Error::Write { path: PathBuf::from("<memory>"), source: std::io::Error::other(message) }
}

/// Reads the journal at `path`; `None` when there is no file. Bad CSV in the terminated part
/// (invalid UTF-8) is an [`Error::Syntax`] naming the line.
pub fn read(path: &Path) -> Result<Option<Contents>> {
    let all = match std::fs::read(path) {
        Ok(all) => all,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(Error::Read { path: path.to_path_buf(), source });
        }
    };
    let end = all.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let complete = &all[..end];
    let mut reader =
        csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(complete);
    let mut records = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        let start = reader.position().clone();
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {
                let at = record.position().unwrap_or(&start);
                records.push(Record {
                    line: at.line(),
                    start: at.byte(),
                    fields: record.iter().map(String::from).collect(),
                });
            }
            Err(e) => {
                let line = e.position().map_or(start.line(), csv::Position::line);
                return Err(Error::Syntax {
                    path: path.to_path_buf(),
                    message: format!("line {line}: {e}"),
                });
            }
        }
    }
    let unterminated =
        (end < all.len()).then(|| 1 + complete.iter().filter(|&&b| b == b'\n').count() as u64);
    let open_quote = records.last().is_some_and(|r| ends_in_quotes(&complete[r.start as usize..]));
    Ok(Some(Contents { records, end: end as u64, unterminated, open_quote }))
}

/// Whether the bytes of one CSV record end inside a quoted field: a quote opens a field only at
/// its start, and within one `""` is a quote (the csv crate's rules, as it writes them).
fn ends_in_quotes(record: &[u8]) -> bool {
    let (mut quoted, mut at_start) = (false, true);
    let mut bytes = record.iter().peekable();
    while let Some(&b) = bytes.next() {
        if quoted {
            if b == b'"' && bytes.next_if_eq(&&b'"').is_none() {
                quoted = false;
            }
            continue;
        }
        match b {
            b',' | b'\n' | b'\r' => at_start = true,
            b'"' if at_start => (quoted, at_start) = (true, false),
            _ => at_start = false,
        }
    }
    quoted
}

/// A journal open for appending.
#[derive(Debug)]
pub struct Appender {
    path: PathBuf,
    file: File,
}

impl Appender {
    /// Writes `header` as the whole file at `path` (atomically: an earlier file is replaced
    /// whole or not at all) and opens it for appending.
    pub fn create(path: &Path, header: &[Vec<String>]) -> Result<Appender> {
        atomic::write(path, bytes(header)?)?;
        Appender::open(path, None)
    }

    /// Opens the existing journal at `path` for appending, first cutting it to `keep` bytes when
    /// given (dropping a torn last record).
    pub fn open(path: &Path, keep: Option<u64>) -> Result<Appender> {
        let file = OpenOptions::new().append(true).open(path).map_err(|e| write_error(path, e))?;
        if let Some(len) = keep {
            file.set_len(len).map_err(|e| write_error(path, e))?;
        }
        Ok(Appender { path: path.to_path_buf(), file })
    }

    /// Appends one record (its fields and a `\n`) with one write.
    pub fn append(&mut self, fields: &[String]) -> Result<()> {
        let line = bytes(&[fields.to_vec()])?;
        self.file
            .write_all(&line)
            .and_then(|()| self.file.flush())
            .map_err(|e| write_error(&self.path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(fields: &[&str]) -> Vec<String> {
        fields.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn round_trip_and_torn_tail() {
        let tmp = tempfile::tempdir().expect("temp dir");
        let path = tmp.path().join("j.csv");
        assert_eq!(read(&path).expect("reads"), None);
        let mut a = Appender::create(&path, &[strings(&["head", "1"])]).expect("creates");
        a.append(&strings(&["1", "[2.0,1.5]", "x\"y"])).expect("appends");
        a.append(&strings(&["2", "b"])).expect("appends");
        drop(a);
        let c = read(&path).expect("reads").expect("exists");
        assert_eq!(c.unterminated, None);
        let fields: Vec<_> = c.records.iter().map(|r| r.fields.clone()).collect();
        assert_eq!(
            fields,
            [strings(&["head", "1"]), strings(&["1", "[2.0,1.5]", "x\"y"]), strings(&["2", "b"])]
        );
        assert_eq!(c.records.iter().map(|r| r.line).collect::<Vec<_>>(), [1, 2, 3]);
        assert_eq!(c.records[1].start, "head,1\n".len() as u64);

        // a write cut short: the tail is reported, the records before it are whole
        let mut f = OpenOptions::new().append(true).open(&path).expect("opens");
        f.write_all(b"3,\"unfinished").expect("writes");
        let c = read(&path).expect("reads").expect("exists");
        assert_eq!(c.records.len(), 3);
        assert_eq!(c.unterminated, Some(4));
        let mut a = Appender::open(&path, Some(c.end)).expect("reopens");
        a.append(&strings(&["3", "c"])).expect("appends");
        let c = read(&path).expect("reads").expect("exists");
        assert_eq!(c.unterminated, None);
        assert_eq!(c.records[3].fields, strings(&["3", "c"]));
        assert!(!c.open_quote);
        // a stray quote in an earlier record (an edited line) does not make the last one torn
        let text = std::fs::read_to_string(&path).expect("reads");
        std::fs::write(&path, text.replacen("head,1", "head,edited by \"me", 1)).expect("writes");
        let c = read(&path).expect("reads").expect("exists");
        assert_eq!((c.records.len(), c.open_quote), (4, false));
    }

    #[test]
    fn a_record_ends_in_quotes_only_inside_a_quoted_field() {
        for (record, open) in [
            ("1,b\n", false),
            ("1,\"b\n", true),
            ("1,\"b\nc\"\n", false),
            ("1,\"say \"\"hi\"\"\n", true),
            ("1,\"say \"\"hi\"\"\"\n", false),
            ("1,x\"y\n", false),
            ("1,\"\"\n", false),
            ("\"", true),
        ] {
            assert_eq!(ends_in_quotes(record.as_bytes()), open, "{record:?}");
        }
    }
}
