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

/// Notes `rel` (a path relative to `dir`, with `/` separators) in `dir`'s manifest.
pub fn note(dir: &Path, rel: &str) -> io::Result<()> {
    debug_assert!(!rel.contains('\n'));
    let path = dir.join(FILE_NAME);
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
    f.write_all(format!("{rel}\n").as_bytes())
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))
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
    }
}
