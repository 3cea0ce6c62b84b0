//! The study folder: `study.json` (the manifest: the study's points and how it runs),
//! `points/<id>.toml` (each point's scenario, resolved), `runs/<id>/` (each point's ordinary
//! results folder), `logs/<id>.log` (what its run printed), and what `collect` writes
//! (`study.csv`, `report.md`, `plots/`). A point's state is read from its folder, so a
//! folder tells where a study stands whoever ran it (this machine or a Slurm array).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The manifest's file name.
pub const MANIFEST: &str = "study.json";
/// The folder of the points' scenarios.
pub const POINTS: &str = "points";
/// The folder of the points' results folders.
pub const RUNS: &str = "runs";
/// The folder of the points' logs.
pub const LOGS: &str = "logs";
/// The Slurm job array's script.
pub const SBATCH: &str = "study.sbatch";
/// The table `collect` writes.
pub const TABLE: &str = "study.csv";
/// The report `collect` writes.
pub const REPORT: &str = "report.md";
/// The folder of the report's plots.
pub const PLOTS: &str = "plots";

/// The manifest, `study.json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    /// Manifest format [-] (1).
    pub version: u32,
    /// The study file it was made from (absolute).
    pub study_file: String,
    /// The study's title.
    pub title: String,
    /// `grid` or `monte_carlo`.
    pub design: String,
    /// The varied keys' dotted paths.
    pub keys: Vec<String>,
    /// Exceedance probability of the load the report states [-].
    pub exceedance_probability: f64,
    /// ISO 19906 C_R for the table [Pa].
    pub cr: f64,
    /// `local` or `slurm`.
    pub executor: String,
    /// The Slurm array's job id, once submitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm_job: Option<String>,
    /// The points, in order.
    pub points: Vec<PointEntry>,
}

/// One point of the manifest.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PointEntry {
    /// The point's id (its folder's name).
    pub id: String,
    /// Each varied key's value, as TOML text.
    pub values: Vec<String>,
    /// Particles of its model [-].
    pub particles: usize,
    /// Steps of its run [-].
    pub steps: u64,
}

impl Manifest {
    /// Reads `DIR/study.json`.
    pub fn read(dir: &Path) -> Result<Manifest, String> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "{} is not a study folder: cannot read {}: {e}",
                dir.display(),
                path.display()
            )
        })?;
        serde_json::from_str(&text)
            .map_err(|e| format!("{} is not a study manifest: {e}", path.display()))
    }

    /// Writes `DIR/study.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        let path = dir.join(MANIFEST);
        let text = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        crate::output::write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("writing {}: {e}", path.display()))
    }
}

/// Paths of one point in a study folder.
pub fn scenario_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(POINTS).join(format!("{id}.toml"))
}
/// The point's results folder.
pub fn run_dir(dir: &Path, id: &str) -> PathBuf {
    dir.join(RUNS).join(id)
}
/// The point's log.
pub fn log_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(LOGS).join(format!("{id}.log"))
}
/// The note an executor leaves when a point's run ended in an error before its summary.
pub fn error_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(LOGS).join(format!("{id}.error"))
}

/// Where a point stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PointStatus {
    /// Not started.
    Pending,
    /// Its folder has no summary yet: a run in progress, or one killed outright.
    Running,
    /// Its run finished.
    Finished,
    /// Its run was stopped (or killed) with a checkpoint: resumable.
    Stopped,
    /// Its run failed (`diagnosis` says why).
    Failed,
}

impl PointStatus {
    /// The word for tables and messages.
    pub fn word(self) -> &'static str {
        match self {
            PointStatus::Pending => "pending",
            PointStatus::Running => "running",
            PointStatus::Finished => "finished",
            PointStatus::Stopped => "stopped",
            PointStatus::Failed => "failed",
        }
    }
}

/// A point's state, read from the study folder.
#[derive(Debug, Clone)]
pub struct PointState {
    /// Where it stands.
    pub status: PointStatus,
    /// Why it failed.
    pub diagnosis: Option<String>,
    /// Its `summary.json`, when written.
    pub summary: Option<serde_json::Value>,
}

/// Reads the state of point `id` of the study in `dir`.
pub fn point_state(dir: &Path, id: &str) -> PointState {
    let run = run_dir(dir, id);
    let summary: Option<serde_json::Value> = std::fs::read_to_string(run.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let note = std::fs::read_to_string(error_path(dir, id))
        .ok()
        .map(|t| t.trim().to_string());
    // A run writes its summary when it ends, so a folder without one is a run in progress,
    // or one killed outright (a resume continues it). The folder's lock is not probed: a
    // probe at the wrong moment would refuse the run's own start.
    let running = run.is_dir() && summary.is_none() && note.is_none();
    let from_summary = summary
        .as_ref()
        .and_then(|s| s.get("status")?.as_str().map(str::to_string));
    let status = match from_summary.as_deref() {
        _ if running => PointStatus::Running,
        Some("finished") => PointStatus::Finished,
        Some("stopped") => PointStatus::Stopped,
        Some("failed") => PointStatus::Failed,
        _ if note.is_some() => PointStatus::Failed,
        _ => PointStatus::Pending,
    };
    let diagnosis = match status {
        PointStatus::Failed => summary
            .as_ref()
            .and_then(|s| s.get("diagnosis")?.as_str().map(str::to_string))
            .or(note),
        _ => None,
    };
    PointState {
        status,
        diagnosis,
        summary,
    }
}

/// The error lines of a run's log (`error: …` and what follows them), for a failure note;
/// the log's last lines if it has none.
pub fn diagnosis_from_log(log: &str) -> String {
    let lines: Vec<&str> = log.lines().collect();
    match lines.iter().position(|l| l.starts_with("error")) {
        Some(i) => lines[i..]
            .iter()
            .take(12)
            .copied()
            .collect::<Vec<_>>()
            .join("\n"),
        None => {
            let n = lines.len();
            lines[n.saturating_sub(5)..].join("\n")
        }
    }
}
