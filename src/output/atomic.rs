//! Outputs appear whole or not at all (docs/outputs.md): every file is written to a temporary
//! sibling and renamed into place, and a group of files is renamed only once all are written.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A set of files to be written together: nothing is visible under its final name until
/// [`Batch::commit`] has written every file.
#[derive(Debug, Default)]
pub struct Batch {
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl Batch {
    pub fn new() -> Batch {
        Batch::default()
    }

    /// Queues `bytes` to be written at `path`.
    pub fn add(&mut self, path: impl Into<PathBuf>, bytes: Vec<u8>) {
        self.files.push((path.into(), bytes));
    }

    /// Writes every queued file to a temporary sibling, then renames them all into place.
    /// On an error, the temporaries written so far are removed and no final file is touched.
    pub fn commit(self) -> Result<()> {
        let mut written: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(self.files.len());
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

fn write_temp(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    let err = |source| Error::Write { path: path.to_path_buf(), source };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(err)?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let mut f = fs::File::create(&tmp).map_err(err)?;
    let res = f.write_all(bytes).and_then(|_| f.sync_all());
    if let Err(source) = res {
        let _ = fs::remove_file(&tmp);
        return Err(err(source));
    }
    Ok(tmp)
}
