//! A results folder holds one run (issue "a folder holds one run"): a new run into a folder
//! that holds another run's files is refused unless the user asks to overwrite, and
//! overwriting removes every file a run writes first, so no stale frame, CSV or plot of the
//! old run survives next to the new one.

use super::checkpoint::FILE_NAME as CHECKPOINT;
use super::RunError;
use std::path::Path;

/// `scenario.resolved.toml`: the scenario with every default filled in.
pub const RESOLVED: &str = "scenario.resolved.toml";
/// `ice_force.csv`.
pub const ICE_FORCE: &str = "ice_force.csv";
/// `ice_force_parts.csv`: the ice force on each part of the structure.
pub const ICE_FORCE_PARTS: &str = "ice_force_parts.csv";
/// `bonds.csv`.
pub const BONDS: &str = "bonds.csv";
/// `bond_breaks.csv`.
pub const BREAKS: &str = "bond_breaks.csv";
/// `crushing.csv` (the crushing contact at the structure, SPEC §2.4b).
pub const CRUSHING: &str = "crushing.csv";
/// `structure.csv` (a moving structure).
pub const STRUCTURE_CSV: &str = "structure.csv";
/// `panels.csv` (a structure with panels).
pub const PANELS: &str = "panels.csv";
/// `ANIMATION_3D.DAT`.
pub const DAT: &str = "ANIMATION_3D.DAT";
/// `frames.bin`: the binary frames ([`crate::output::frame_store`]).
pub const FRAME_STORE: &str = crate::output::frame_store::FILE_NAME;
/// `frames.idx`: their index.
pub const FRAME_INDEX: &str = crate::output::frame_store::INDEX_FILE_NAME;
/// `particles.pvd`.
pub const PVD: &str = "particles.pvd";
/// `structure.vtp`.
pub const STRUCTURE_VTP: &str = "structure.vtp";
/// `summary.json`.
pub const SUMMARY: &str = "summary.json";
/// `frames/`: the ParaView frames.
pub const FRAMES: &str = "frames";
/// `plots/`.
pub const PLOTS: &str = "plots";

/// Every file a run writes at the top of its folder (plus `.partial` and `.tmp` forms).
pub const RUN_FILES: [&str; 15] = [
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
];
/// The subfolders a run writes (frames, plots); removed whole on overwrite.
pub const RUN_FOLDERS: [&str; 2] = [FRAMES, PLOTS];

/// The run files and folders present in `dir` (an absent folder holds none).
pub fn run_entries(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| is_run_entry(name))
        .collect();
    found.sort();
    found
}

fn is_run_entry(name: &str) -> bool {
    let stem = name
        .strip_suffix(".partial")
        .or_else(|| name.strip_suffix(".tmp"))
        .unwrap_or(name);
    RUN_FILES.contains(&stem) || RUN_FOLDERS.contains(&name)
}

/// Refuses a folder that holds a run's files, unless `overwrite`, which removes them.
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
    for name in found {
        let path = dir.join(&name);
        let result = if RUN_FOLDERS.contains(&name.as_str()) {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        result.map_err(super::sinks::io_err(&path))?;
    }
    Ok(())
}

/// Whether `dir/summary.json` says the run finished.
pub fn finished(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(SUMMARY))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("status").and_then(|s| s.as_str()) == Some("finished"))
}

#[cfg(test)]
mod tests {
    // Rule: a folder with another run's files is refused; overwrite removes exactly a run's files.
    use super::*;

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
        std::fs::write(d.join("frames/particles_000009.vtp"), "old").unwrap();
        let e = claim(d, false).unwrap_err().to_string();
        assert!(
            e.contains("frames, frames.idx.partial, ice_force.csv.partial, panels.csv"),
            "{e}"
        );
        assert!(e.contains("--overwrite"), "{e}");
        claim(d, true).unwrap();
        assert!(run_entries(d).is_empty());
        assert!(d.join("notes.txt").is_file());
    }
}
