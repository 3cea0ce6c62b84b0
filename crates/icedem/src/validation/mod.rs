//! The validation suite of `icedem validate`: cases with known answers, each returning
//! [`Check`]s (a measured value against a reference, with the band a practitioner would accept)
//! and a Markdown section for `report.md`.
//!
//! - [`analytic`]: closed-form mechanics (restitution, floating draft, drag terminal
//!   velocity, bonded cantilever, structure SDOF). A failed analytic check makes
//!   `icedem validate` exit non-zero: these test the code, not the model.
//! - [`strength`]: the virtual strength tests of [`crate::calibrate`] at the default
//!   micro-parameters.
//! - [`against_standards`]: DEM loads against ISO 19906, Korzhavin, Croasdale and Ralston,
//!   and breaking lengths on a cone. These compare a model with design formulas; being outside
//!   the band is reported, not an error.
//! - [`report`]: the suite driver and `report.md`.

pub mod against_standards;
pub mod analytic;
pub mod report;
pub mod strength;
pub mod time_step;

pub use report::{run_suite, SuiteResult};

use std::path::{Path, PathBuf};

use crate::output::plots::{write_chart, Chart};
use crate::output::OutputError;

// What to run lives here, beneath the driver (`report`) and the case groups it hands it to,
// so that neither imports the other's file.
/// What to run.
#[derive(Debug, Clone, Copy)]
pub struct SuiteOptions {
    /// The reduced set (a few minutes on 2 cores) instead of the full one.
    pub quick: bool,
    /// Worker threads of each simulation (0: all cores).
    pub threads: usize,
    /// The backend of the DEM cases against the standards and the time-step study (`None`:
    /// the CPU). The analytic cases and the virtual strength tests step the CPU engine.
    pub backend: Option<crate::model::backend::BackendMaker>,
}

/// The band inside which a measured value is accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    /// |measured / reference − 1| ≤ the given fraction.
    Relative(f64),
    /// |measured − reference| ≤ the given value (in the check's unit).
    Absolute(f64),
    /// lo ≤ measured ≤ hi, whatever the reference (a range of field or laboratory values; the
    /// reference is then a representative value inside it).
    Range {
        /// Lowest accepted value (in the check's unit).
        lo: f64,
        /// Highest accepted value (in the check's unit).
        hi: f64,
    },
    /// lo ≤ measured / reference ≤ hi.
    Ratio {
        /// Lowest accepted ratio [-].
        lo: f64,
        /// Highest accepted ratio [-].
        hi: f64,
    },
}

impl Band {
    /// Whether `measured` is inside the band around `reference` (false for non-finite values).
    pub fn contains(&self, measured: f64, reference: f64) -> bool {
        if !measured.is_finite() || !reference.is_finite() {
            return false;
        }
        match *self {
            Band::Relative(f) => (measured / reference - 1.0).abs() <= f,
            Band::Absolute(a) => (measured - reference).abs() <= a,
            Band::Range { lo, hi } => (lo..=hi).contains(&measured),
            Band::Ratio { lo, hi } => {
                let r = measured / reference;
                (lo..=hi).contains(&r)
            }
        }
    }

    /// The band in words for the report, e.g. `±1 %` or `0.5–2.0 × reference`.
    pub fn describe(&self) -> String {
        match *self {
            Band::Relative(f) => format!("±{} %", trim(f * 100.0)),
            Band::Absolute(a) => format!("±{}", trim(a)),
            Band::Range { lo, hi } => format!("{}–{}", trim(lo), trim(hi)),
            Band::Ratio { lo, hi } => format!("{}–{} × reference", trim(lo), trim(hi)),
        }
    }
}

/// A number without trailing zeros (up to 4 significant decimals).
fn trim(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Whether a failed check fails the suite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A closed-form answer the code must reproduce: failing it exits non-zero.
    Analytic,
    /// A comparison of the model with a design formula or test data: reported only.
    Comparison,
}

/// One measured value against its reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Case and quantity, e.g. `restitution e = 0.3`.
    pub name: String,
    /// Unit of `measured` and `reference`, e.g. `m`, `N`, `-`.
    pub unit: String,
    /// What IceDEM gave.
    pub measured: f64,
    /// The closed-form / standard value.
    pub reference: f64,
    /// Where the reference comes from, e.g. `ρi/ρw·h`, `ISO 19906 A.8.2.4.3`.
    pub source: String,
    /// The accepted band.
    pub band: Band,
    /// Analytic (must pass) or comparison (reported).
    pub kind: Kind,
}

impl Check {
    /// Whether the measured value is inside its band.
    pub fn passed(&self) -> bool {
        self.band.contains(self.measured, self.reference)
    }
}

/// What one case contributes to the report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Section {
    /// Heading, e.g. `Two-sphere restitution`.
    pub title: String,
    /// Markdown body: set-up (sizes, rates, parameters), tables, discussion. The checks'
    /// table is added by the report; the body need not repeat it.
    pub body: String,
    /// The checks of this case.
    pub checks: Vec<Check>,
    /// PNG files written for this case, relative to the report folder.
    pub plots: Vec<PathBuf>,
    /// Wall time of the case [s].
    pub wall_s: f64,
}

/// Folder of the report's PNGs, relative to the report folder.
const PLOTS: &str = "plots";

/// Writes `chart` as `dir/plots/<name>` (creating the folder) and returns its path relative
/// to `dir`, as a [`Section`] lists it.
pub(crate) fn save_chart(dir: &Path, name: &str, chart: &Chart) -> Result<PathBuf, CaseError> {
    let folder = dir.join(PLOTS);
    std::fs::create_dir_all(&folder).map_err(|e| OutputError::io(&folder, e))?;
    let relative = Path::new(PLOTS).join(name);
    write_chart(chart, &dir.join(&relative))?;
    Ok(relative)
}

/// A case that could not run, with the reason.
pub(crate) fn failed(case: &str, message: impl std::fmt::Display) -> CaseError {
    CaseError::Failed {
        case: case.to_string(),
        message: message.to_string(),
    }
}

/// Why a case could not run (not a failed check: the case did not produce a result).
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The scenario of a case did not build.
    #[error("{case}: {message}")]
    Failed {
        /// Case title.
        case: String,
        /// What went wrong.
        message: String,
    },
    /// A file of the report could not be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
}
