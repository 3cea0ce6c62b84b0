//! One process at a time in a results folder (issue 22, item 1).
//!
//! A run, fresh or resumed, holds an exclusive advisory lock on `DIR/run.lock` for as long
//! as it writes the folder; a second `run -o DIR`, `run --resume DIR` or `--overwrite` of it
//! exits with "DIR is in use by process N (since …)" before it touches a file. The lock is
//! the operating system's (`flock` on Unix, `LockFileEx` on Windows, through the fs4 crate): it goes
//! away with the process, so a run killed by SIGKILL or a power cut leaves a `run.lock`
//! that no longer locks anything, and the next run or resume takes it over.
//!
//! The file holds the holder's process id and start time, so the refusal can name them.
//! It is removed when the run ends; a process that opened it just before, and locks it after
//! the holder removed it, sees that the path no longer names the file it locked and tries
//! again, so two processes never both believe they hold the folder.

use super::RunError;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

/// The lock file's name in a results folder.
pub const FILE_NAME: &str = "run.lock";

/// An exclusive hold on a results folder; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct FolderLock {
    dir: PathBuf,
    path: PathBuf,
    file: Option<File>,
}

impl FolderLock {
    /// Locks `dir` (which must exist) for this process, or says who holds it.
    pub fn acquire(dir: &Path) -> Result<FolderLock, RunError> {
        let path = dir.join(FILE_NAME);
        let io = super::io_err;
        // A few tries: each failure of the identity check means another process removed the
        // file between our open and our lock, and the next open gets the current one.
        for _ in 0..8 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io(&path))?;
            // fs4's, not std's `File::try_lock`: the same call, within our MSRV (1.85).
            match fs4::FileExt::try_lock(&file) {
                Ok(()) => {}
                Err(fs4::TryLockError::WouldBlock) => {
                    let mut text = String::new();
                    let _ = file.read_to_string(&mut text);
                    return Err(RunError::FolderLocked {
                        dir: dir.to_path_buf(),
                        holder: describe_holder(&text),
                    });
                }
                Err(fs4::TryLockError::Error(e)) => return Err(io(&path)(e)),
            }
            if !same_file(&file, &path) {
                continue;
            }
            let since = SystemTime::now()
                .duration_since(SystemTime::UNIX_EPOCH)
                .unwrap_or_default()
                .as_secs();
            let stamp = format!("pid {}\nsince {since}\n", std::process::id());
            (|| {
                file.set_len(0)?;
                file.rewind()?;
                file.write_all(stamp.as_bytes())?;
                file.flush()
            })()
            .map_err(io(&path))?;
            return Ok(FolderLock {
                dir: dir.to_path_buf(),
                path,
                file: Some(file),
            });
        }
        Err(RunError::FolderLocked {
            dir: dir.to_path_buf(),
            holder: "another process that keeps replacing its lock file".into(),
        })
    }

    /// The folder held.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Remove the file while still holding the lock, then release it by closing.
        let _ = std::fs::remove_file(&self.path);
        drop(self.file.take());
    }
}

/// Whether `path` still names the open `file` (its device and inode on Unix).
fn same_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

/// "process 1234 (since 2026-12-22T06:31:05Z, 42 s ago)" from the holder's stamp; the
/// stamp may be empty or half-written when the holder is just starting.
fn describe_holder(stamp: &str) -> String {
    let field = |key: &str| {
        stamp
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .map(|v| v.trim().to_string())
    };
    let pid = field("pid ").filter(|p| p.chars().all(|c| c.is_ascii_digit()) && !p.is_empty());
    let since = field("since ").and_then(|s| s.parse::<u64>().ok());
    let who = pid.map_or_else(|| "another process".to_string(), |p| format!("process {p}"));
    match since {
        Some(s) => {
            let at = SystemTime::UNIX_EPOCH + Duration::from_secs(s);
            let ago = SystemTime::now()
                .duration_since(at)
                .map_or(0, |d| d.as_secs());
            format!(
                "{who} (since {}, {ago} s ago)",
                humantime::format_rfc3339_seconds(at)
            )
        }
        None => who,
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: a folder is held by one lock at a time; the refusal names the holder; a
    // released (or killed) holder's lock is taken over; the file goes with the lock.
    use super::*;

    #[test]
    fn a_second_lock_is_refused_with_the_holder_and_released_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let a = FolderLock::acquire(dir.path()).unwrap();
        let e = FolderLock::acquire(dir.path()).unwrap_err().to_string();
        let me = format!("is in use by process {} (since ", std::process::id());
        assert!(e.contains(&me), "{e}");
        assert!(e.contains(" s ago)"), "{e}");
        drop(a);
        assert!(!dir.path().join(FILE_NAME).exists());
        let b = FolderLock::acquire(dir.path()).unwrap();
        drop(b);
    }

    #[test]
    fn a_stale_lock_file_does_not_block() {
        // What a killed process leaves: the file with its stamp, but no lock on it.
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(FILE_NAME), "pid 999999\nsince 1\n").unwrap();
        let l = FolderLock::acquire(dir.path()).unwrap();
        let stamp = std::fs::read_to_string(dir.path().join(FILE_NAME)).unwrap();
        assert!(
            stamp.starts_with(&format!("pid {}\n", std::process::id())),
            "{stamp}"
        );
        drop(l);
    }

    #[test]
    fn a_half_written_stamp_still_gives_a_message() {
        assert_eq!(describe_holder(""), "another process");
        assert_eq!(describe_holder("pid 12"), "process 12");
        assert_eq!(
            describe_holder("pid 12\nsince 0\n").split(" s ago").count(),
            2
        );
        assert!(describe_holder("pid 12\nsince 0\n")
            .starts_with("process 12 (since 1970-01-01T00:00:00Z, "));
    }
}
