//! DEM loads against the design standards (ISO 19906, Korzhavin, Croasdale, Ralston).

use std::path::Path;

use super::{CaseError, Section, SuiteOptions};

/// Runs this group's cases (stub until the group lands).
pub fn all(
    _opts: &SuiteOptions,
    _dir: &Path,
    _log: &mut dyn FnMut(&str),
) -> Result<Vec<Section>, CaseError> {
    Ok(Vec::new())
}
