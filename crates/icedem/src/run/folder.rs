//! A results folder holds one run (issue "a folder holds one run"): a new run into a folder
//! that holds another run's files is refused unless the user asks to overwrite, and
//! overwriting removes every file a run writes first, so no stale frame, CSV or plot of the
//! old run survives next to the new one. It removes nothing else (issue 22, item 2): in the
//! subfolders only what the run's [manifest](crate::output::manifest) lists, and a folder
//! holding a run and files of the user's there is refused. A non-empty folder that holds no
//! run (`-o /`) is refused unless the user passes `--overwrite`, which writes beside them.

use super::checkpoint::FILE_NAME as CHECKPOINT;
use super::RunError;
use std::path::Path;

// The names of a results folder's files are the outputs' (they write them).
pub use crate::output::names::*;

/// `manifest.txt`: what the run wrote into its subfolders ([`crate::output::manifest`]).
pub const MANIFEST: &str = crate::output::manifest::FILE_NAME;
/// `run.lock`: held while a process writes the folder ([`super::lock`]).
pub const LOCK: &str = super::lock::FILE_NAME;

/// Every file a run writes at the top of its folder (plus `.partial` and `.tmp` forms).
pub const RUN_FILES: [&str; 17] = [
    RESOLVED,
    ICE_FORCE,
    ICE_FORCE_PARTS,
    BONDS,
    BREAKS,
    CRUSHING,
    STRUCTURE_CSV,
    PANELS,
    DAT,
    FRAME_STORE,
    FRAME_INDEX,
    PVD,
    STRUCTURE_VTP,
    SUMMARY,
    CHECKPOINT,
    MANIFEST,
    LOCK,
];
/// The subfolders a run writes (frames, plots); on overwrite only the files the manifest
/// lists are removed from them.
pub const RUN_FOLDERS: [&str; 2] = [FRAMES, PLOTS];

/// The run files and folders present in `dir` (an absent folder holds none). The lock
/// file alone is no run: a run being started holds it before it writes anything.
pub fn run_entries(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| is_run_entry(name) && name != LOCK)
        .collect();
    found.sort();
    found
}

/// `name` without a `.partial` or `.tmp` ending.
fn stem(name: &str) -> &str {
    name.strip_suffix(".partial")
        .or_else(|| name.strip_suffix(".tmp"))
        .unwrap_or(name)
}

fn is_run_entry(name: &str) -> bool {
    RUN_FILES.contains(&stem(name)) || RUN_FOLDERS.contains(&name)
}

/// Most names an error lists before "and N more".
const NAMES_SHOWN: usize = 5;

/// `names` joined by ", ", the first [`NAMES_SHOWN`] and a count of the rest.
fn some_of(names: &[String]) -> String {
    let mut s = names
        .iter()
        .take(NAMES_SHOWN)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > NAMES_SHOWN {
        s.push_str(&format!(" and {} more", names.len() - NAMES_SHOWN));
    }
    s
}

/// Checks, before anything is written, that a new run may go into `dir`: a missing or empty
/// folder, or one holding a run of ours; a folder holding only other things (`-o /`, `-o ~`)
/// only with `overwrite`, and then the run writes beside them and removes none of them.
pub fn check_new(dir: &Path, overwrite: bool) -> Result<(), RunError> {
    let meta = match std::fs::metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(super::io_err(dir)(e)),
    };
    if !meta.is_dir() {
        return Err(RunError::NotAFolder {
            dir: dir.to_path_buf(),
            kind: crate::files::kind_of(&meta).unwrap_or("a file"),
        });
    }
    if overwrite || !run_entries(dir).is_empty() {
        return Ok(());
    }
    let mut others: Vec<String> = std::fs::read_dir(dir)
        .map_err(super::io_err(dir))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != LOCK)
        .collect();
    if others.is_empty() {
        return Ok(());
    }
    others.sort();
    Err(RunError::FolderNotEmpty {
        dir: dir.to_path_buf(),
        count: others.len(),
        names: some_of(&others),
    })
}

/// The files under `dir/sub` (recursively), as paths relative to `dir` with `/`.
fn files_under(dir: &Path, sub: &str) -> Result<Vec<String>, RunError> {
    let mut out = Vec::new();
    let mut stack = vec![sub.to_string()];
    while let Some(rel) = stack.pop() {
        let path = dir.join(&rel);
        let entries = match std::fs::read_dir(&path) {
            Ok(e) => e,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(super::io_err(&path)(e)),
        };
        for e in entries.filter_map(|e| e.ok()) {
            let name = format!("{rel}/{}", e.file_name().to_string_lossy());
            // Not followed: a link to a folder is a file of the user's, never walked into.
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            if is_dir {
                stack.push(name);
            } else {
                out.push(name);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Refuses a folder that holds a run's files, unless `overwrite`, which removes them: the
/// run files at the top, and in `frames/` and `plots/` exactly the files the manifest lists.
/// A subfolder holding a file the manifest does not list is refused, with nothing removed.
pub fn claim(dir: &Path, overwrite: bool) -> Result<(), RunError> {
    let found = run_entries(dir);
    if found.is_empty() {
        return Ok(());
    }
    if !overwrite {
        let resumable = found.iter().any(|f| f == CHECKPOINT)
            && !found.iter().any(|f| f == "summary.json" && finished(dir));
        return Err(RunError::FolderInUse {
            dir: dir.to_path_buf(),
            found: found.join(", "),
            resumable,
        });
    }
    let listed = crate::output::manifest::read(dir).map_err(super::io_err(dir))?;
    let mut ours = Vec::new();
    let mut theirs = Vec::new();
    for sub in RUN_FOLDERS {
        for rel in files_under(dir, sub)? {
            if listed.contains(stem(&rel)) {
                ours.push(rel);
            } else {
                theirs.push(rel);
            }
        }
    }
    if !theirs.is_empty() {
        return Err(RunError::FolderHoldsOthers {
            dir: dir.to_path_buf(),
            count: theirs.len(),
            names: some_of(&theirs),
        });
    }
    let remove = |path: &Path| match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(super::io_err(path)(e)),
        _ => Ok(()),
    };
    for rel in &ours {
        remove(&dir.join(rel))?;
    }
    for name in &found {
        if RUN_FOLDERS.contains(&name.as_str()) {
            remove_empty_folders(&dir.join(name));
        } else if name != MANIFEST {
            remove(&dir.join(name))?;
        }
    }
    // Last: a kill before this point leaves the manifest that lists what is left.
    remove(&dir.join(MANIFEST))
}

/// Removes `path` and the folders under it that are empty (a folder still holding something
/// stays: it was checked to hold nothing but our files, all removed, so that is a race).
fn remove_empty_folders(path: &Path) {
    if let Ok(entries) = std::fs::read_dir(path) {
        for e in entries.filter_map(|e| e.ok()) {
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                remove_empty_folders(&e.path());
            }
        }
    }
    let _ = std::fs::remove_dir(path);
}

/// Whether `dir/summary.json` says the run finished.
pub fn finished(dir: &Path) -> bool {
    crate::files::read_regular_to_string(&dir.join(SUMMARY))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("status").and_then(|s| s.as_str()) == Some("finished"))
}

#[cfg(test)]
mod tests {
    // Rule: a folder with another run's files is refused; overwrite removes exactly a run's
    // files (the manifest's in the subfolders) and refuses when the user's files sit there;
    // a non-empty folder holding no run is refused without --overwrite.
    use super::*;
    use crate::output::manifest;

    #[test]
    fn claim_refuses_then_overwrite_removes_only_run_files() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        assert!(claim(d, false).is_ok(), "an empty folder is free");
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        assert!(claim(d, false).is_ok(), "a user's own file is not a run");
        std::fs::write(d.join("panels.csv"), "old").unwrap();
        std::fs::write(d.join("ice_force.csv.partial"), "old").unwrap();
        std::fs::write(d.join("frames.idx.partial"), "old").unwrap();
        std::fs::create_dir_all(d.join("frames")).unwrap();
        manifest::note(d, "frames/particles_000009.vtp").unwrap();
        std::fs::write(d.join("frames/particles_000009.vtp"), "old").unwrap();
        std::fs::write(d.join("frames/particles_000010.vtp.tmp"), "old").unwrap();
        manifest::note(d, "frames/particles_000010.vtp").unwrap();
        let e = claim(d, false).unwrap_err().to_string();
        assert!(
            e.contains(
                "frames, frames.idx.partial, ice_force.csv.partial, manifest.txt, panels.csv"
            ),
            "{e}"
        );
        assert!(e.contains("--overwrite"), "{e}");
        claim(d, true).unwrap();
        assert!(run_entries(d).is_empty());
        assert!(d.join("notes.txt").is_file());
        assert!(!d.join("frames").exists());
    }

    #[test]
    fn overwrite_refuses_a_subfolder_holding_unlisted_files_and_removes_nothing() {
        // The reproducer: notes.txt, plots/my.png, frames/mine.txt, a one-line
        // ice_force.csv and summary.json; no manifest.
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir_all(d.join("plots")).unwrap();
        std::fs::create_dir_all(d.join("frames/sub")).unwrap();
        for f in [
            "notes.txt",
            "plots/my.png",
            "frames/sub/mine.txt",
            "ice_force.csv",
            "summary.json",
        ] {
            std::fs::write(d.join(f), "x").unwrap();
        }
        let e = claim(d, true).unwrap_err().to_string();
        assert!(
            e.contains("frames/sub/mine.txt, plots/my.png") && e.contains("2 files"),
            "{e}"
        );
        for f in [
            "notes.txt",
            "plots/my.png",
            "frames/sub/mine.txt",
            "ice_force.csv",
            "summary.json",
        ] {
            assert!(d.join(f).is_file(), "{f} was removed");
        }
        // Listed, our plot goes; the user's stays and still blocks.
        std::fs::write(d.join("plots/ice_force.png"), "x").unwrap();
        manifest::note(d, "plots/ice_force.png").unwrap();
        let e = claim(d, true).unwrap_err().to_string();
        assert!(e.contains("2 files"), "{e}");
        assert!(d.join("plots/ice_force.png").is_file());
    }

    #[test]
    fn a_non_empty_folder_without_a_run_is_refused_unless_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        assert!(check_new(&d.join("new"), false).is_ok());
        assert!(check_new(d, false).is_ok(), "empty");
        std::fs::write(d.join(LOCK), "").unwrap();
        assert!(check_new(d, false).is_ok(), "a lock alone is no content");
        for k in 0..7 {
            std::fs::write(d.join(format!("etc{k}")), "x").unwrap();
        }
        let e = check_new(d, false).unwrap_err().to_string();
        assert!(
            e.contains(
                "holds 7 entries and no IceDEM run (etc0, etc1, etc2, etc3, etc4 and 2 more)"
            ),
            "{e}"
        );
        assert!(e.contains("--overwrite"), "{e}");
        assert!(check_new(d, true).is_ok());
        std::fs::write(d.join(SUMMARY), "{}").unwrap();
        assert!(check_new(d, false).is_ok(), "a run of ours: claim decides");
        let e = check_new(&d.join("etc0"), false).unwrap_err().to_string();
        assert!(e.contains("is a file, not a folder"), "{e}");
    }
}
