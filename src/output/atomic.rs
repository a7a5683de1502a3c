//! Outputs appear whole or not at all (docs/outputs.md): every file is written to a temporary
//! sibling and renamed into place, and a group of files is renamed only once all are written.
//! A large file ([`TempFile`]) streams to its temporary sibling while it is produced and joins
//! the group as [`Staged`] once complete.
//!
//! Every file is synced to disk before it is renamed, so that a machine crash cannot leave a
//! final name on an empty or partial file. The syncs are kept off the critical path: a streamed
//! file's data is flushed on a thread of its own as it grows ([`Writeback`]), and the last syncs
//! of a batch run side by side.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::thread;

use crate::error::{Error, Result};

/// A set of files to be written together: nothing is visible under its final name until
/// [`Batch::commit`] has written every file.
#[derive(Debug, Default)]
pub struct Batch {
    files: Vec<(PathBuf, Vec<u8>)>,
    staged: Vec<Staged>,
    /// files to remove with the renames (a failed planner's earlier plan)
    removals: Vec<PathBuf>,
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

    /// Removes the file at `path`, if there is one, with the renames (and puts it back if they
    /// fail).
    pub fn remove(&mut self, path: impl Into<PathBuf>) {
        self.removals.push(path.into());
    }

    /// Writes every queued file to a temporary sibling, syncs them and the staged files (side by
    /// side), then renames them all into place and removes the files to remove. On an error, the
    /// temporaries are removed and the final files are as they were: a file replaced or removed
    /// before a rename failed is put back from the hard link it was kept under (where the file
    /// system has none, it cannot be).
    pub fn commit(mut self) -> Result<()> {
        let staged: Vec<Staged> = self.staged.drain(..).collect();
        // every file's final path, in the order of the jobs below
        let paths: Vec<&PathBuf> =
            staged.iter().map(|f| &f.path).chain(self.files.iter().map(|(p, _)| p)).collect();
        // two files of one path would write the same temporary side by side
        debug_assert!(
            {
                let mut sorted = paths.clone();
                sorted.sort();
                sorted.windows(2).all(|w| w[0] != w[1])
            },
            "a batch holds two files of the same path"
        );
        let mut jobs: Vec<Job<'_>> = Vec::with_capacity(staged.len() + self.files.len());
        for file in &staged {
            jobs.push(Box::new(move || file.sync().map(|()| None)));
        }
        for (path, bytes) in &self.files {
            jobs.push(Box::new(move || write_temp(path, bytes).map(Some)));
        }
        let done = side_by_side(jobs);
        let mut temporaries: Vec<PathBuf> = Vec::with_capacity(self.files.len());
        let mut first_error = None;
        for (result, path) in done.into_iter().zip(paths) {
            let lost = || Error::Write {
                path: path.clone(),
                source: std::io::Error::other("writing it stopped with a panic"),
            };
            match result.unwrap_or_else(|| Err(lost())) {
                Ok(Some(tmp)) => temporaries.push(tmp),
                Ok(None) => {}
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        if let Some(e) = first_error {
            // the staged temporaries are removed when `staged` is dropped
            for tmp in &temporaries {
                let _ = fs::remove_file(tmp);
            }
            return Err(e);
        }
        let mut written: Vec<(PathBuf, PathBuf)> =
            Vec::with_capacity(staged.len() + self.files.len());
        for mut file in staged {
            // from here on the temporary is removed below, on failure, like the others
            written.push((std::mem::take(&mut file.tmp), file.path.clone()));
        }
        written.extend(temporaries.into_iter().zip(self.files.iter().map(|(p, _)| p.clone())));
        rename_all(&written, &self.removals)
    }
}

/// Renames each temporary onto its path, then removes `removals`, keeping every file (or
/// symlink) they replace or remove under a hard link `.NAME.tmpPID-old` until all have
/// succeeded: on a failure the earlier ones are undone (the old files linked back, the new ones
/// of paths that had none removed) and the temporaries left are removed. Where no link can be
/// made (a file system without hard links), a replaced file cannot be put back and the new one
/// stays. The links of a run killed midway are removed by the next run that writes the same
/// path ([`remove_stale_temporaries`]).
fn rename_all(written: &[(PathBuf, PathBuf)], removals: &[PathBuf]) -> Result<()> {
    let mut done: Vec<(&Path, Before)> = Vec::with_capacity(written.len() + removals.len());
    let undo = |done: &[(&Path, Before)]| {
        for (path, before) in done.iter().rev() {
            match before {
                Before::Kept(link) => {
                    let _ = fs::rename(link, path);
                }
                Before::Absent => {
                    let _ = fs::remove_file(path);
                }
                Before::Lost => {}
            }
        }
    };
    for (i, (tmp, path)) in written.iter().enumerate() {
        let before = Before::keep(path);
        if let Err(source) = fs::rename(tmp, path) {
            before.forget();
            undo(&done);
            for (t, _) in &written[i..] {
                let _ = fs::remove_file(t);
            }
            return Err(Error::Write { path: path.clone(), source });
        }
        done.push((path, before));
    }
    for path in removals {
        let before = Before::keep(path);
        if matches!(before, Before::Absent) {
            continue;
        }
        if let Err(source) = fs::remove_file(path) {
            before.forget();
            undo(&done);
            return Err(Error::Write { path: path.clone(), source });
        }
        done.push((path, before));
    }
    for (_, before) in done {
        before.forget();
    }
    Ok(())
}

/// What was at a path before [`rename_all`] replaced or removed it.
enum Before {
    /// nothing
    Absent,
    /// a file or symlink, now also at this hard link
    Kept(PathBuf),
    /// a file that could not be linked (it cannot be put back)
    Lost,
}

impl Before {
    fn keep(path: &Path) -> Before {
        let Ok(meta) = fs::symlink_metadata(path) else { return Before::Absent };
        let link = temp_name(path, "-old");
        let _ = fs::remove_file(&link);
        // a hard link to a symlink links the symlink itself
        if !meta.is_dir() && fs::hard_link(path, &link).is_ok() {
            Before::Kept(link)
        } else {
            Before::Lost
        }
    }

    /// Removes the link: the old file is not needed any more.
    fn forget(self) {
        if let Before::Kept(link) = self {
            let _ = fs::remove_file(link);
        }
    }
}

/// One file's part of [`Batch::commit`] before the renames: the temporary it wrote, if any.
type Job<'a> = Box<dyn FnOnce() -> Result<Option<PathBuf>> + Send + 'a>;

/// Threads [`side_by_side`] runs its jobs on, at most (the caller's among them).
const SIDE_BY_SIDE: usize = 8;

/// Runs `jobs` on up to [`SIDE_BY_SIDE`] threads (the caller's and helpers; where a helper
/// cannot be started, the others do its share) and returns their results in order: None for a
/// job that panicked. The jobs wait on the disk, not the CPU.
fn side_by_side<T: Send>(jobs: Vec<Box<dyn FnOnce() -> T + Send + '_>>) -> Vec<Option<T>> {
    fn lock<U>(m: &Mutex<U>) -> std::sync::MutexGuard<'_, U> {
        m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
    let slots: Vec<Mutex<Option<_>>> = jobs.into_iter().map(|job| Mutex::new(Some(job))).collect();
    let results: Vec<Mutex<Option<T>>> = slots.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    // each index is claimed once; the slot's lock only moves the job out of a shared vector
    let work = || {
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            let (Some(slot), Some(result)) = (slots.get(k), results.get(k)) else { return };
            let Some(job) = lock(slot).take() else { continue };
            if let Ok(value) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(job)) {
                *lock(result) = Some(value);
            }
        }
    };
    let helpers = slots.len().min(SIDE_BY_SIDE).saturating_sub(1);
    thread::scope(|scope| {
        for _ in 0..helpers {
            // a helper that cannot be started leaves its share to the others
            let _ = thread::Builder::new().spawn_scoped(scope, work);
        }
        work();
    });
    results
        .into_iter()
        .map(|r| r.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner))
        .collect()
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
    remove_stale_temporaries(path, &file_name(path));
    Ok(temp_name(path, suffix))
}

/// The name of `path`'s last component ("" for none).
fn file_name(path: &Path) -> String {
    path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// `.NAME.tmpPID` + `suffix` beside `path`: the one spelling of this process's temporaries,
/// which [`remove_stale_temporaries`] recognizes once the process is gone.
fn temp_name(path: &Path, suffix: &str) -> PathBuf {
    path.with_file_name(format!(".{}.tmp{}{suffix}", file_name(path), std::process::id()))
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

/// Bytes a streamed file grows by between two requests to flush its data to disk in the
/// background ([`Writeback`]).
const WRITEBACK_EVERY: usize = 1 << 19;

/// A file written while it is produced, to a temporary sibling `.NAME.tmpPID-K` of its path:
/// [`TempFile::finish`] makes it [`Staged`] for a [`Batch`]; dropped unfinished (an error
/// midway, a candidate not kept), the temporary is removed and nothing appears.
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
    tmp: PathBuf,
    /// the one open file description the writer, the flusher and the final sync share (so no
    /// close can consume a write-back error before the sync before the rename sees it)
    file: BufWriter<Arc<fs::File>>,
    /// bytes appended since the last writeback request
    unsynced: usize,
    writeback: Writeback,
}

impl TempFile {
    /// Creates the temporary of `path` (and `path`'s folder).
    pub fn create(path: &Path) -> Result<TempFile> {
        let k = STREAMS.fetch_add(1, Ordering::Relaxed);
        let tmp = temp_sibling(path, &format!("-{k}"))?;
        let file = fs::File::create(&tmp)
            .map_err(|source| Error::Write { path: path.to_path_buf(), source })?;
        let file = Arc::new(file);
        let writeback = Writeback::start(&file);
        let file = BufWriter::with_capacity(1 << 16, file);
        Ok(TempFile { path: path.to_path_buf(), tmp, file, unsynced: 0, writeback })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `bytes`.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        self.file
            .write_all(bytes)
            .map_err(|source| Error::Write { path: self.path.clone(), source })?;
        self.unsynced += bytes.len();
        if self.unsynced >= WRITEBACK_EVERY {
            self.unsynced = 0;
            self.writeback.request();
        }
        Ok(())
    }

    /// Flushes the temporary and stops its writeback: complete, it waits for [`Batch::commit`]
    /// to sync and rename it. An error of the background flushes is reported here (the kernel
    /// reports a write-back error once, to whichever sync sees it first).
    pub fn finish(mut self) -> Result<Staged> {
        let err = |source| Error::Write { path: self.path.clone(), source };
        self.file.flush().map_err(err)?;
        self.writeback.stop().map_err(err)?;
        let file = Arc::clone(self.file.get_ref());
        let tmp = std::mem::take(&mut self.tmp);
        Ok(Staged { path: self.path.clone(), tmp, file })
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Flushes a streamed file's data to disk on a thread of its own while the file is still being
/// written, so that the sync before its rename has only the last part left: the flushes wait on
/// the disk beside the computation instead of after it. Without a thread (one could not be
/// started) the final sync does it all, as it would anyway.
#[derive(Debug)]
struct Writeback {
    wake: Option<mpsc::SyncSender<()>>,
    /// the flusher, which returns how many flushes it did or its first error
    thread: Option<thread::JoinHandle<std::io::Result<usize>>>,
}

impl Writeback {
    fn start(file: &Arc<fs::File>) -> Writeback {
        let idle = || Writeback { wake: None, thread: None };
        let file = Arc::clone(file);
        // one pending request at most: a request while a flush runs is merged into the next
        let (wake, requests) = mpsc::sync_channel::<()>(1);
        let flusher = move || {
            let mut flushes = 0;
            while requests.recv().is_ok() {
                file.sync_data()?;
                flushes += 1;
            }
            Ok(flushes)
        };
        match thread::Builder::new().name("rpl-writeback".into()).spawn(flusher) {
            Ok(handle) => Writeback { wake: Some(wake), thread: Some(handle) },
            Err(_) => idle(),
        }
    }

    /// Asks for a flush of what was written so far, unless one is already pending.
    fn request(&self) {
        if let Some(wake) = &self.wake {
            let _ = wake.try_send(());
        }
    }

    /// Waits for the flushes asked for, and ends the thread: how many it did, or the first error
    /// of its flushes.
    fn stop(&mut self) -> std::io::Result<usize> {
        self.wake = None;
        match self.thread.take() {
            Some(handle) => handle
                .join()
                .unwrap_or_else(|_| Err(std::io::Error::other("the write-back thread stopped"))),
            None => Ok(0),
        }
    }
}

impl Drop for Writeback {
    /// Unfinished (an error midway, a candidate plan not kept): the thread is told to stop and
    /// left to end on its own, so nobody waits for a flush of a file that is being removed.
    fn drop(&mut self) {
        self.wake = None;
    }
}

/// A complete temporary file waiting to be synced and renamed into place by [`Batch::commit`];
/// dropped without a commit, it is removed.
#[derive(Debug)]
pub struct Staged {
    path: PathBuf,
    tmp: PathBuf,
    file: Arc<fs::File>,
}

impl Staged {
    /// Syncs the temporary's data and metadata to disk.
    fn sync(&self) -> Result<()> {
        self.file.sync_all().map_err(|source| Error::Write { path: self.path.clone(), source })
    }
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
    fn a_growing_file_is_flushed_beside_its_writing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.csv");
        let file = Arc::new(fs::File::create(&path).unwrap());
        let mut writeback = Writeback::start(&file);
        assert_eq!(writeback.stop().unwrap(), 0, "no flush without a request");
        let mut writeback = Writeback::start(&file);
        (&*file).write_all(&[b'x'; 1000]).unwrap();
        writeback.request();
        // a request asked for is done before the thread ends
        assert!(writeback.stop().unwrap() >= 1);

        // a streamed file larger than the write-back step is whole when committed
        let bytes: Vec<u8> = (0..3 * WRITEBACK_EVERY + 17).map(|i| (i % 251) as u8).collect();
        let mut streamed = TempFile::create(&path).unwrap();
        for chunk in bytes.chunks(4096) {
            streamed.write(chunk).unwrap();
        }
        let mut batch = Batch::new();
        batch.add_staged(streamed.finish().unwrap());
        batch.commit().unwrap();
        assert_eq!(fs::read(&path).unwrap(), bytes);
    }

    #[test]
    fn jobs_side_by_side_return_in_order_and_a_panic_loses_only_its_own() {
        let jobs: Vec<Box<dyn FnOnce() -> usize + Send>> = (0..50usize)
            .map(|k| {
                Box::new(move || {
                    if k == 17 {
                        panic!("job 17");
                    }
                    k * k
                }) as Box<dyn FnOnce() -> usize + Send>
            })
            .collect();
        let done = side_by_side(jobs);
        let want: Vec<Option<usize>> = (0..50usize).map(|k| (k != 17).then_some(k * k)).collect();
        assert_eq!(done, want);
        assert!(side_by_side::<usize>(Vec::new()).is_empty());
    }

    #[test]
    fn a_batch_with_a_file_it_cannot_write_writes_none() {
        let dir = tempfile::tempdir().unwrap();
        let blocker = dir.path().join("blocker");
        fs::write(&blocker, b"a file where a folder should be").unwrap();
        let streamed_path = dir.path().join("out").join("trajectory.csv");
        let mut streamed = TempFile::create(&streamed_path).unwrap();
        streamed.write(b"t\n0\n").unwrap();
        let mut batch = Batch::new();
        batch.add_staged(streamed.finish().unwrap());
        batch.add(dir.path().join("out").join("summary.csv"), b"s\n".to_vec());
        batch.add(blocker.join("scenario.toml"), b"x = 1\n".to_vec());
        batch.add(dir.path().join("out").join("notes.txt"), b"n\n".to_vec());
        let e = batch.commit().unwrap_err();
        assert!(
            matches!(&e, Error::Write { path, .. } if *path == blocker.join("scenario.toml")),
            "{e}"
        );
        // nothing under a final name, and no temporaries left
        let mut left: Vec<PathBuf> =
            fs::read_dir(dir.path().join("out")).unwrap().map(|e| e.unwrap().path()).collect();
        left.sort();
        assert!(left.is_empty(), "{left:?}");
        assert_eq!(fs::read(&blocker).unwrap(), b"a file where a folder should be");
    }

    /// The names in folder `d`, sorted.
    fn names(d: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_failed_rename_puts_back_the_files_renamed_and_removed_before_it() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        fs::write(d.join("summary.csv"), b"old summary\n").unwrap();
        fs::write(d.join("stale.csv"), b"old plan\n").unwrap();
        // a folder where the batch's last file goes: its rename fails after the others
        fs::create_dir(d.join("scenario.toml")).unwrap();
        let streamed_path = d.join("trajectory.csv");
        let mut streamed = TempFile::create(&streamed_path).unwrap();
        streamed.write(b"t\n0\n").unwrap();
        let mut batch = Batch::new();
        batch.add_staged(streamed.finish().unwrap());
        batch.add(d.join("summary.csv"), b"new summary\n".to_vec());
        batch.add(d.join("scenario.toml"), b"x = 1\n".to_vec());
        batch.remove(d.join("stale.csv"));
        let e = batch.commit().unwrap_err();
        assert!(matches!(&e, Error::Write { path, .. } if *path == d.join("scenario.toml")), "{e}");
        // as before the batch: the old files, no new one, no temporary or link left
        let left = names(d);
        assert_eq!(left, ["scenario.toml", "stale.csv", "summary.csv"]);
        assert_eq!(fs::read(d.join("summary.csv")).unwrap(), b"old summary\n");
        assert_eq!(fs::read(d.join("stale.csv")).unwrap(), b"old plan\n");

        // a removal that fails (a folder where the stale file was) undoes the renames before it
        fs::remove_dir(d.join("scenario.toml")).unwrap();
        fs::remove_file(d.join("stale.csv")).unwrap();
        fs::create_dir(d.join("stale.csv")).unwrap();
        std::os::unix::fs::symlink("summary.csv", d.join("latest.csv")).unwrap();
        let mut batch = Batch::new();
        batch.add(d.join("summary.csv"), b"new summary\n".to_vec());
        batch.add(d.join("latest.csv"), b"a file now\n".to_vec());
        batch.add(d.join("scenario.toml"), b"x = 1\n".to_vec());
        batch.remove(d.join("stale.csv"));
        let e = batch.commit().unwrap_err();
        assert!(matches!(&e, Error::Write { path, .. } if *path == d.join("stale.csv")), "{e}");
        let left = names(d);
        assert_eq!(left, ["latest.csv", "stale.csv", "summary.csv"]);
        assert_eq!(fs::read(d.join("summary.csv")).unwrap(), b"old summary\n");
        // the symlink is put back as a symlink
        assert_eq!(fs::read_link(d.join("latest.csv")).unwrap(), Path::new("summary.csv"));
        fs::remove_dir(d.join("stale.csv")).unwrap();
        fs::remove_file(d.join("latest.csv")).unwrap();
        fs::write(d.join("stale.csv"), b"old plan\n").unwrap();
        fs::create_dir(d.join("scenario.toml")).unwrap();

        // and once the folder is gone, the batch goes through: the stale file removed
        fs::remove_dir(d.join("scenario.toml")).unwrap();
        let mut batch = Batch::new();
        batch.add(d.join("summary.csv"), b"new summary\n".to_vec());
        batch.remove(d.join("stale.csv"));
        batch.remove(d.join("never-there.csv"));
        batch.commit().unwrap();
        let left = names(d);
        assert_eq!(left, ["summary.csv"]);
        assert_eq!(fs::read(d.join("summary.csv")).unwrap(), b"new summary\n");
    }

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
