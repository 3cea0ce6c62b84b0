//! Gathering a study folder into its table (`study.csv`) and report (`report.md` with its
//! plots), from the points' folders whatever their state: what `icedem study collect` and
//! the end of `icedem study run` do, and the Python package's `study_collect`, in one place
//! so that they write the same files.

use super::folder::{self, Manifest, PointStatus};
use super::{report, table};
use std::path::{Path, PathBuf};

/// What [`collect`] wrote.
#[derive(Debug, Clone)]
pub struct Collected {
    /// The table's path, `DIR/study.csv`.
    pub table: PathBuf,
    /// The table's text (CSV, a header and a row per point).
    pub csv: String,
    /// Rows of the table: the study's points [-].
    pub rows: usize,
    /// Points finished [-].
    pub finished: usize,
    /// Points failed [-].
    pub failed: usize,
    /// The report and its plots, the report first.
    pub written: Vec<PathBuf>,
}

/// Writes the table and the report of the study folder `dir`; the error says which file
/// could not be read or written.
pub fn collect(dir: &Path) -> Result<Collected, String> {
    let manifest = Manifest::read(dir)?;
    let rows = table::rows(dir, &manifest);
    let csv = table::csv(&manifest.keys, &rows);
    let path = dir.join(folder::TABLE);
    crate::output::write_atomic(&path, csv.as_bytes())
        .map_err(|e| format!("writing {}: {e}", path.display()))?;
    let count = |s: PointStatus| rows.iter().filter(|r| r.state.status == s).count();
    let (finished, failed) = (count(PointStatus::Finished), count(PointStatus::Failed));
    let written = report::write(dir, &manifest, &rows)?;
    Ok(Collected {
        table: path,
        csv,
        rows: rows.len(),
        finished,
        failed,
        written,
    })
}
