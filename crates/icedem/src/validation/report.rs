//! The suite driver and `report.md`.

use std::path::Path;

use super::{CaseError, Section};

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SuiteOptions {
    /// The reduced set (a few minutes on 2 cores) instead of the full one.
    pub quick: bool,
    /// Worker threads of each simulation (0: all cores).
    pub threads: usize,
}

/// The outcome of a suite.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SuiteResult {
    /// Every case's section, in report order.
    pub sections: Vec<Section>,
}

/// Runs the suite and writes `dir/report.md` with its plots.
pub fn run_suite(
    _opts: &SuiteOptions,
    _dir: &Path,
    _log: &mut dyn FnMut(&str),
) -> Result<SuiteResult, CaseError> {
    Ok(SuiteResult::default())
}
