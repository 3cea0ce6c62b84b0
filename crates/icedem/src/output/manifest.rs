//! `manifest.txt`: every file a run (and `icedem plot`) wrote into the subfolders of its
//! results folder, one path relative to the folder per line (issue 22, item 2).
//!
//! `--overwrite` removes only what a manifest lists: a user's `plots/my.png` or
//! `frames/notes.txt` is not listed, and a folder holding such a file is refused rather than
//! emptied. A path is noted *before* its file is created, so a run killed between the two
//! leaves a listed file that does not exist (harmless) and never an unlisted file of ours.
//! The file only grows (appends of whole lines); an unterminated last line — a kill during
//! an append — is not read. The top of the folder needs no manifest: a run writes a fixed
//! set of names there ([`crate::run::folder::RUN_FILES`]).

use std::collections::BTreeSet;
use std::io::{self, Write};
use std::path::Path;

/// The manifest's name in a results folder.
pub const FILE_NAME: &str = "manifest.txt";

/// A folder's manifest, open for noting: each path is listed once, so a resumed run that
/// writes a frame again (after its checkpoint) leaves the manifest of an uninterrupted run,
/// byte for byte.
#[derive(Debug)]
pub struct Manifest {
    path: std::path::PathBuf,
    listed: BTreeSet<String>,
}

impl Manifest {
    /// Opens `dir`'s manifest (none yet: an empty one). A torn last line — a kill during an
    /// append, before its file was created — is cut off, so the next path starts a line.
    pub fn open(dir: &Path) -> io::Result<Manifest> {
        let path = dir.join(FILE_NAME);
        let listed = read(dir)?;
        if let Ok(meta) = std::fs::metadata(&path) {
            let complete: u64 = listed.iter().map(|l| l.len() as u64 + 1).sum();
            if meta.len() != complete {
                let text = crate::files::read_regular(&path)?;
                let keep = text.iter().rposition(|&b| b == b'\n').map_or(0, |k| k + 1);
                if keep as u64 != meta.len() {
                    let f = std::fs::OpenOptions::new().write(true).open(&path)?;
                    f.set_len(keep as u64)?;
                }
            }
        }
        Ok(Manifest { path, listed })
    }

    /// Notes `rel` (a path relative to the folder, with `/` separators) unless it is listed.
    pub fn note(&mut self, rel: &str) -> io::Result<()> {
        debug_assert!(!rel.contains('\n'));
        if self.listed.contains(rel) {
            return Ok(());
        }
        let at = |e: io::Error| io::Error::new(e.kind(), format!("{}: {e}", self.path.display()));
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .map_err(at)?;
        f.write_all(format!("{rel}\n").as_bytes()).map_err(at)?;
        self.listed.insert(rel.to_string());
        Ok(())
    }
}

/// Notes `rel` (a path relative to `dir`, with `/` separators) in `dir`'s manifest, once.
pub fn note(dir: &Path, rel: &str) -> io::Result<()> {
    Manifest::open(dir)?.note(rel)
}

/// Notes `path` (a file inside `dir`) in `dir`'s manifest; a path outside `dir` is not ours
/// to list and is left out.
pub fn note_path(dir: &Path, path: &Path) -> io::Result<()> {
    match path.strip_prefix(dir) {
        Ok(rel) => {
            let rel: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            note(dir, &rel.join("/"))
        }
        Err(_) => Ok(()),
    }
}

/// The paths `dir`'s manifest lists (none when it has no manifest).
pub fn read(dir: &Path) -> io::Result<BTreeSet<String>> {
    let path = dir.join(FILE_NAME);
    let text = match crate::files::read_regular(&path) {
        Ok(b) => String::from_utf8_lossy(&b).into_owned(),
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(BTreeSet::new()),
        Err(e) => return Err(e),
    };
    let complete = match text.rfind('\n') {
        Some(k) => &text[..k],
        None => "",
    };
    Ok(complete
        .lines()
        .filter(|l| !l.is_empty())
        .map(str::to_string)
        .collect())
}

#[cfg(test)]
mod tests {
    // Rule pinned: what is noted is read back once; a torn last line is not read; paths
    // outside the folder are not listed.
    use super::*;

    #[test]
    fn noted_paths_are_read_back_and_a_torn_line_is_not() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        assert!(read(d).unwrap().is_empty());
        note(d, "frames/particles_000000.vtp").unwrap();
        note_path(d, &d.join("plots").join("ice_force.png")).unwrap();
        note_path(d, Path::new("/elsewhere/x.png")).unwrap();
        note(d, "plots/ice_force.png").unwrap();
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(d.join(FILE_NAME))
            .unwrap();
        f.write_all(b"plots/tor").unwrap();
        let listed: Vec<String> = read(d).unwrap().into_iter().collect();
        assert_eq!(
            listed,
            ["frames/particles_000000.vtp", "plots/ice_force.png"]
        );
        // Noting again after the torn line: the tear is cut, nothing is listed twice.
        let mut m = Manifest::open(d).unwrap();
        m.note("plots/ice_force.png").unwrap();
        m.note("frames/particles_000001.vtp").unwrap();
        assert_eq!(
            std::fs::read_to_string(d.join(FILE_NAME)).unwrap(),
            "frames/particles_000000.vtp\nplots/ice_force.png\nframes/particles_000001.vtp\n"
        );
    }
}
