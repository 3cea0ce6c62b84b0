//! Writes that never leave a half-written file under its final name.
//!
//! Whole files go to `<name>.tmp` and are renamed over `<name>` once synced ([`write_atomic`]).
//! Rename within one folder is atomic on the file systems we run on, so a reader (ParaView
//! polling a `.pvd`, a plot command) sees the old file or the new one, never a mix.
//! Files that grow during a run live under `<name>.partial` until [`PartialFile::finish`].

use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// `path` with `suffix` appended to its file name (`a/b.csv` → `a/b.csv.partial`).
fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut name: OsString = path.file_name().map(OsString::from).unwrap_or_default();
    name.push(suffix);
    path.with_file_name(name)
}

/// Where [`write_atomic`] stages the file before renaming it: `<path>.tmp`.
pub fn tmp_path(path: &Path) -> PathBuf {
    with_suffix(path, ".tmp")
}

/// Where a [`PartialFile`] grows until it is finished: `<path>.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    with_suffix(path, ".partial")
}

/// Checks that `path` names a file (not `..` or a root), so the suffixed names stay beside it.
fn check_file_name(path: &Path) -> io::Result<()> {
    if path.file_name().is_none() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} does not name a file", path.display()),
        ));
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically: `<path>.tmp` is written, synced, and renamed over
/// `path`, so an interrupted run never leaves a half-written file under the final name.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], but `fill` streams the content into a buffered writer, so large
/// files (a 10⁶-particle frame) need not be assembled in memory first.
pub fn write_atomic_with<F>(path: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    check_file_name(path)?;
    let tmp = tmp_path(path);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        // Sync before the rename: otherwise a crash can leave the new name pointing at a file
        // whose data never reached the disk.
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        // Best effort: a failed write should not leave litter; the original error matters more.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Where a streamed file stood when it was last synced: its length and the CRC-32 of those
/// bytes. A checkpoint stores one per streamed file, and [`PartialFile::reopen`] checks it, so a
/// resumed run appends only to the very bytes its checkpoint saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct StreamMark {
    /// Bytes written [-].
    pub len: u64,
    /// CRC-32 (IEEE) of those bytes.
    pub crc: u32,
}

/// A buffered file that grows under `<name>.partial` and takes its final name only in
/// [`finish`](PartialFile::finish).
///
/// Dropped without `finish` (a crash, an interrupted run, an error), the `.partial` file stays
/// on disk: visibly incomplete, yet readable for a post-mortem. Writers flush it at every
/// output row ([`flush`](Write::flush)), so it is complete up to its last line.
#[derive(Debug)]
pub struct PartialFile {
    writer: BufWriter<File>,
    partial: PathBuf,
    final_path: PathBuf,
    /// Bytes accepted so far [-] and their running CRC.
    len: u64,
    crc: crc32fast::Hasher,
}

impl PartialFile {
    /// Creates (truncating) `<final_path>.partial`.
    ///
    /// A stale `final_path` from an earlier run is removed first, so that if this run is
    /// interrupted the folder shows only the `.partial` file, not an old result that looks
    /// current.
    pub fn create(final_path: &Path) -> io::Result<Self> {
        check_file_name(final_path)?;
        let partial = partial_path(final_path);
        let file = File::create(&partial)?;
        match fs::remove_file(final_path) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
        Ok(Self {
            writer: BufWriter::with_capacity(1 << 16, file),
            partial,
            final_path: final_path.to_path_buf(),
            len: 0,
            crc: crc32fast::Hasher::new(),
        })
    }

    /// Reopens `<final_path>.partial` to append after `mark`: the file must hold at least
    /// `mark.len` bytes whose CRC is `mark.crc` (else `InvalidData`, naming the file); anything
    /// past them (written after the checkpoint) is cut off.
    pub fn reopen(final_path: &Path, mark: StreamMark) -> io::Result<Self> {
        use std::io::{Read, Seek};
        check_file_name(final_path)?;
        let partial = partial_path(final_path);
        let mut file = fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&partial)?;
        let on_disk = file.metadata()?.len();
        let invalid = |why: String| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {why}", partial.display()),
            )
        };
        if on_disk < mark.len {
            return Err(invalid(format!(
                "holds {on_disk} bytes, the checkpoint saw {}: the file was cut after the checkpoint",
                mark.len
            )));
        }
        let mut crc = crc32fast::Hasher::new();
        let mut left = mark.len;
        let mut buf = vec![0u8; 1 << 16];
        while left > 0 {
            let k = (left as usize).min(buf.len());
            file.read_exact(&mut buf[..k])?;
            crc.update(&buf[..k]);
            left -= k as u64;
        }
        if crc.clone().finalize() != mark.crc {
            return Err(invalid(
                "its content differs from what the checkpoint saw: it is not this run's file"
                    .into(),
            ));
        }
        file.set_len(mark.len)?;
        file.seek(io::SeekFrom::Start(mark.len))?;
        Ok(Self {
            writer: BufWriter::with_capacity(1 << 16, file),
            partial,
            final_path: final_path.to_path_buf(),
            len: mark.len,
            crc,
        })
    }

    /// The final name the file takes in [`finish`](PartialFile::finish).
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// The name the file has until it is finished.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Flushes and syncs the data to the disk and returns where the file stands: what a
    /// checkpoint records.
    pub fn sync(&mut self) -> io::Result<StreamMark> {
        self.writer.flush()?;
        self.writer.get_ref().sync_data()?;
        Ok(self.mark())
    }

    /// Length and CRC of everything written so far (buffered bytes included).
    pub fn mark(&self) -> StreamMark {
        StreamMark {
            len: self.len,
            crc: self.crc.clone().finalize(),
        }
    }

    /// Flushes, syncs and renames `<name>.partial` to `<name>`.
    pub fn finish(self) -> io::Result<()> {
        let file = self.writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&self.partial, &self.final_path)
    }
}

impl Write for PartialFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.writer.write(buf)?;
        self.crc.update(&buf[..n]);
        self.len += n as u64;
        Ok(n)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer.write_all(buf)?;
        self.crc.update(buf);
        self.len += buf.len() as u64;
        Ok(())
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

#[cfg(test)]
mod tests {
    // Rule: a file appears under its final name only complete; unfinished streams stay `.partial`.
    use super::*;

    #[test]
    fn write_atomic_replaces_and_leaves_no_tmp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("frame.vtp");
        fs::write(&path, b"old content that is longer").unwrap();
        write_atomic(&path, b"new").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert!(!tmp_path(&path).exists());
        assert_eq!(tmp_path(&path), dir.path().join("frame.vtp.tmp"));
    }

    #[test]
    fn failed_fill_keeps_old_file_and_cleans_tmp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.pvd");
        fs::write(&path, b"old").unwrap();
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("interrupted"))
        })
        .unwrap_err();
        assert_eq!(err.to_string(), "interrupted");
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert!(!tmp_path(&path).exists());
    }

    #[test]
    fn write_atomic_into_missing_folder_fails() {
        let dir = tempfile::tempdir().unwrap();
        assert!(write_atomic(&dir.path().join("no/such/file"), b"x").is_err());
    }

    #[test]
    fn partial_file_renames_on_finish_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ice_force.csv");
        let mut f = PartialFile::create(&path).unwrap();
        assert_eq!(f.partial_path(), dir.path().join("ice_force.csv.partial"));
        f.write_all(b"a,b\n1,2\n").unwrap();
        assert!(!path.exists());
        f.finish().unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"a,b\n1,2\n");
        assert!(!partial_path(&path).exists());
    }

    #[test]
    fn reopen_appends_after_the_mark_and_cuts_what_came_later() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ice_force.csv");
        let mut f = PartialFile::create(&path).unwrap();
        f.write_all(b"time_s\n0.1\n").unwrap();
        let mark = f.sync().unwrap();
        assert_eq!(mark.len, 11);
        f.write_all(b"0.2\n").unwrap();
        drop(f);
        let mut g = PartialFile::reopen(&path, mark).unwrap();
        g.write_all(b"0.2b\n").unwrap();
        // A file written in one go gives the same mark as one reopened part way.
        let mut whole = PartialFile::create(&dir.path().join("whole.csv")).unwrap();
        whole.write_all(b"time_s\n0.1\n0.2b\n").unwrap();
        assert_eq!(g.mark(), whole.mark());
        g.finish().unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"time_s\n0.1\n0.2b\n");
    }

    #[test]
    fn reopen_refuses_a_short_or_foreign_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bonds.csv");
        let mut f = PartialFile::create(&path).unwrap();
        f.write_all(b"time_s\n0.1\n").unwrap();
        let mark = f.sync().unwrap();
        drop(f);
        fs::write(partial_path(&path), b"time_s\n").unwrap();
        let e = PartialFile::reopen(&path, mark).unwrap_err();
        assert!(e.to_string().contains("cut after the checkpoint"), "{e}");
        fs::write(partial_path(&path), b"time_s\n0.9\n").unwrap();
        let e = PartialFile::reopen(&path, mark).unwrap_err();
        assert!(e.to_string().contains("not this run's file"), "{e}");
    }

    #[test]
    fn dropped_partial_file_stays_partial_and_removes_stale_result() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bonds.csv");
        fs::write(&path, b"stale result of an earlier run\n").unwrap();
        {
            let mut f = PartialFile::create(&path).unwrap();
            f.write_all(b"time_s\n0.1\n").unwrap();
        }
        assert!(
            !path.exists(),
            "the stale final file must not survive a new, interrupted run"
        );
        assert_eq!(fs::read(partial_path(&path)).unwrap(), b"time_s\n0.1\n");
    }
}
