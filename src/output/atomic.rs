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

/// Creates the folder of `path` and returns the temporary sibling `.NAME.tmpPID` + `suffix`.
fn temp_sibling(path: &Path, suffix: &str) -> Result<PathBuf> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir)
            .map_err(|source| Error::Write { path: path.to_path_buf(), source })?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    Ok(path.with_file_name(format!(".{name}.tmp{}{suffix}", std::process::id())))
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
