//! What kind of file a path names, checked before a reader opens it (issue 22, item 7).
//!
//! Opening a FIFO for reading blocks until a writer comes; `/dev/zero` reads forever; a
//! folder fails with an unhelpful "Is a directory" only on the first read. Every reader of a
//! user's file (meshes, frame stores, checkpoints, CSVs, `ANIMATION_3D.DAT`) asks
//! [`open_regular`] instead of [`File::open`], so such a path is refused at once with what it
//! is. Symbolic links are followed: a link to a regular file is a regular file, a link to
//! `/dev/zero` is a character device.
//!
//! This module sits below every stage (scenario, build, engine, run, output all read files),
//! so it depends on nothing of the crate.

use std::fs::{File, Metadata};
use std::io;
use std::path::Path;

/// What `meta` is, in words, when it is not a regular file (`None` for a regular file).
pub fn kind_of(meta: &Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

/// Checks that `path` names a regular file (after following links). The error is
/// `InvalidInput` with "`path` is a FIFO (named pipe), not a regular file", or the
/// system's error (not found, permission denied) with the path in front.
pub fn check_regular(path: &Path) -> io::Result<Metadata> {
    let meta = std::fs::metadata(path)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
    match kind_of(&meta) {
        None => Ok(meta),
        Some(kind) => Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} is {kind}, not a regular file", path.display()),
        )),
    }
}

/// [`check_regular`] with messages that leave the path out ("it is a FIFO (named pipe), not
/// a regular file"), for callers whose own error names the file already.
pub fn check_regular_unnamed(path: &Path) -> io::Result<Metadata> {
    let meta = std::fs::metadata(path)?;
    match kind_of(&meta) {
        None => Ok(meta),
        Some(kind) => Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("it is {kind}, not a regular file"),
        )),
    }
}

/// Opens `path` for reading once [`check_regular`] has passed.
pub fn open_regular(path: &Path) -> io::Result<File> {
    check_regular(path)?;
    File::open(path).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))
}

/// Reads the whole of the regular file `path` (as [`std::fs::read`] after [`check_regular`]).
pub fn read_regular(path: &Path) -> io::Result<Vec<u8>> {
    use std::io::Read;
    let mut f = open_regular(path)?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
    Ok(bytes)
}

/// Reads the regular file `path` as UTF-8 text (as [`std::fs::read_to_string`] after
/// [`check_regular`]).
pub fn read_regular_to_string(path: &Path) -> io::Result<String> {
    let bytes = read_regular(path)?;
    String::from_utf8(bytes).map_err(|_| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{} is not UTF-8 text", path.display()),
        )
    })
}

#[cfg(test)]
mod tests {
    // Rule pinned: only regular files are opened; anything else is named for what it is,
    // at once (a FIFO does not block).
    use super::*;

    #[test]
    fn a_regular_file_opens_and_others_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("a.txt"), "x").unwrap();
        assert!(open_regular(&d.join("a.txt")).is_ok());
        let e = open_regular(d).unwrap_err().to_string();
        assert!(e.ends_with("is a folder, not a regular file"), "{e}");
        let e = open_regular(&d.join("none")).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
        assert!(e.to_string().contains("none"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_and_a_link_to_a_device_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("f");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_regular(&fifo).unwrap_err().to_string();
            assert!(
                e.ends_with("is a FIFO (named pipe), not a regular file"),
                "{e}"
            );
        }
        let link = dir.path().join("zero");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let e = read_regular(&link).unwrap_err().to_string();
        assert!(
            e.ends_with("is a character device, not a regular file"),
            "{e}"
        );
    }
}
