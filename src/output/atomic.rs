//! Outputs appear whole or not at all (docs/outputs.md): every file is written to a temporary
//! sibling and renamed into place, and a group of files is renamed only once all are written.
//! A large file ([`TempFile`]) streams to its temporary sibling while it is produced and joins
//! the group as [`Staged`] once complete.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::{Error, Result};

/// A set of files to be written together: nothing is visible under its final name until
/// [`Batch::commit`] has written every file.
#[derive(Debug, Default)]
pub struct Batch {
    files: Vec<(PathBuf, Vec<u8>)>,
    staged: Vec<Staged>,
}

impl Batch {
    pub fn new() -> Batch {
        Batch::default()
    }

    /// Queues `bytes` to be written at `path`.
    pub fn add(&mut self, path: impl Into<PathBuf>, bytes: Vec<u8>) {
        self.files.push((path.into(), bytes));
    }

    /// Adds a file already written to its temporary sibling; it is renamed with the others.
    pub fn add_staged(&mut self, file: Staged) {
        self.staged.push(file);
    }

    /// Writes every queued file to a temporary sibling, then renames them all into place.
    /// On an error, the temporaries written so far are removed and no final file is touched.
    pub fn commit(mut self) -> Result<()> {
        let mut written: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(self.files.len());
        for mut staged in self.staged.drain(..) {
            // from here on the temporary is removed below, on failure, like the others
            written.push((std::mem::take(&mut staged.tmp), staged.path.clone()));
        }
        for (path, bytes) in &self.files {
            match write_temp(path, bytes) {
                Ok(tmp) => written.push((tmp, path.clone())),
                Err(e) => {
                    for (tmp, _) in &written {
                        let _ = fs::remove_file(tmp);
                    }
                    return Err(e);
                }
            }
        }
        for (i, (tmp, path)) in written.iter().enumerate() {
            if let Err(source) = fs::rename(tmp, path) {
                for (t, _) in &written[i..] {
                    let _ = fs::remove_file(t);
                }
                return Err(Error::Write { path: path.clone(), source });
            }
        }
        Ok(())
    }
}

/// Writes one file atomically.
pub fn write(path: &Path, bytes: Vec<u8>) -> Result<()> {
    let mut b = Batch::new();
    b.add(path, bytes);
    b.commit()
}

/// Creates the folder of `path` and returns the temporary sibling `.NAME.tmpPID` + `suffix`,
/// after removing the temporaries of `path` that runs killed midway left behind.
fn temp_sibling(path: &Path, suffix: &str) -> Result<PathBuf> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir)
            .map_err(|source| Error::Write { path: path.to_path_buf(), source })?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    remove_stale_temporaries(path, &name);
    Ok(path.with_file_name(format!(".{name}.tmp{}{suffix}", std::process::id())))
}

/// Removes `.NAME.tmpPID` and `.NAME.tmpPID-K` beside `path` whose process no longer runs (a
/// run stopped by Ctrl-C, SIGKILL or the OOM killer does not reach the code that removes its
/// temporaries). Where processes cannot be looked up (no `/proc`), nothing is removed.
fn remove_stale_temporaries(path: &Path, name: &str) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let dir = match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(d) => d.to_path_buf(),
        None => PathBuf::from("."),
    };
    let Ok(entries) = fs::read_dir(&dir) else { return };
    let prefix = format!(".{name}.tmp");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else { continue };
        let pid = rest.split('-').next().unwrap_or_default();
        let is_pid = !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit());
        if is_pid && pid != std::process::id().to_string() && !proc.join(pid).exists() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

fn write_temp(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    let err = |source| Error::Write { path: path.to_path_buf(), source };
    let tmp = temp_sibling(path, "")?;
    let mut f = fs::File::create(&tmp).map_err(err)?;
    let res = f.write_all(bytes).and_then(|_| f.sync_all());
    if let Err(source) = res {
        let _ = fs::remove_file(&tmp);
        return Err(err(source));
    }
    Ok(tmp)
}

/// Tells apart the temporaries of one path streamed at the same time (a planner may write
/// several candidate plans and keep one).
static STREAMS: AtomicUsize = AtomicUsize::new(0);

/// A file written while it is produced, to a temporary sibling `.NAME.tmpPID-K` of its path:
/// [`TempFile::finish`] makes it [`Staged`] for a [`Batch`]; dropped unfinished (an error
/// midway, a candidate not kept), the temporary is removed and nothing appears.
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
    tmp: PathBuf,
    file: BufWriter<fs::File>,
}

impl TempFile {
    /// Creates the temporary of `path` (and `path`'s folder).
    pub fn create(path: &Path) -> Result<TempFile> {
        let k = STREAMS.fetch_add(1, Ordering::Relaxed);
        let tmp = temp_sibling(path, &format!("-{k}"))?;
        let file = fs::File::create(&tmp)
            .map_err(|source| Error::Write { path: path.to_path_buf(), source })?;
        let file = BufWriter::with_capacity(1 << 16, file);
        Ok(TempFile { path: path.to_path_buf(), tmp, file })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `bytes`.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        self.file
            .write_all(bytes)
            .map_err(|source| Error::Write { path: self.path.clone(), source })
    }

    /// Flushes and syncs the temporary: complete, it waits for [`Batch::commit`] to rename it.
    pub fn finish(mut self) -> Result<Staged> {
        let res = self.file.flush().and_then(|_| self.file.get_ref().sync_all());
        res.map_err(|source| Error::Write { path: self.path.clone(), source })?;
        let tmp = std::mem::take(&mut self.tmp);
        Ok(Staged { path: self.path.clone(), tmp })
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// A complete temporary file waiting to be renamed into place by [`Batch::commit`]; dropped
/// without a commit, it is removed.
#[derive(Debug)]
pub struct Staged {
    path: PathBuf,
    tmp: PathBuf,
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_killed_runs_temporaries_are_removed_and_a_live_ones_kept() {
        let dir = std::env::temp_dir().join(format!("rpl-stale-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trajectory.csv");
        // no process has a PID this large (Linux's pid_max is at most 2^22)
        let dead =
            [dir.join(".trajectory.csv.tmp999999999-3"), dir.join(".trajectory.csv.tmp999999999")];
        let live = dir.join(".trajectory.csv.tmp1-0"); // init runs while the test does
        let other = dir.join(".summary.csv.tmp999999999");
        for p in dead.iter().chain([&live, &other]) {
            fs::write(p, b"partial").unwrap();
        }
        let mut file = TempFile::create(&path).unwrap();
        file.write(b"t\n").unwrap();
        let mut batch = Batch::new();
        batch.add_staged(file.finish().unwrap());
        batch.commit().unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"t\n");
        if Path::new("/proc/self").exists() {
            assert!(dead.iter().all(|p| !p.exists()), "stale temporaries left");
        }
        assert!(
            live.exists() && other.exists(),
            "a live run's or another file's temporary removed"
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
