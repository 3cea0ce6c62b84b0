//! DEM loads against the design standards, and breaking lengths on a cone.
//!
//! - `cylinder`: level ice crushing on a vertical cylinder over a sweep of h and D, against
//!   ISO 19906 A.8.2.4.3 and Korzhavin, with power-law exponents fitted to both (`fit`).
//! - `cone`: level ice on an upward 60° cone against Croasdale (ISO 19906 A.8.2.4.4) and
//!   Ralston (1977).
//! - `breaking`: the breaking length on that cone, from the load-peak period × ice speed
//!   and from the broken pieces, in units of h and of the characteristic length.
//!
//! Each DEM run (`dem`) leaves `dir/cases/<name>/` with its resolved scenario and force
//! history. These compare a model with design formulas: every check is a
//! [`Kind::Comparison`], reported, never an error.

mod breaking;
pub(crate) mod cone;
pub(crate) mod cylinder;
pub(crate) mod dem;
mod fit;
mod peaks;

use std::path::{Path, PathBuf};

use crate::output::plots::{Chart, Series};
use crate::scenario::Scenario;
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

/// The band a practitioner accepts for a DEM load against a design formula: within a factor
/// of two either way (the formulas themselves scatter about that much against field data).
pub(crate) const COMPARISON_BAND: Band = Band::Ratio { lo: 0.5, hi: 2.0 };

/// Runs the cylinder sweep, the cone case and the breaking-length analysis; writes the plots
/// under `dir/plots/` and each run's folder under `dir/cases/`. `opts.quick` runs one small
/// cylinder and one small cone (indicative figures only).
pub fn all(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<Section>, CaseError> {
    let cylinder = cylinder::section(opts, dir, log)?;
    let (cone, outcome) = cone::section(opts, dir, log)?;
    let breaking = breaking::section(opts, &outcome, dir)?;
    log(&format!(
        "against standards: {:.1} s",
        cylinder.wall_s + cone.wall_s + breaking.wall_s
    ));
    Ok(vec![cylinder, cone, breaking])
}

/// A shipped template as a validated scenario.
pub(crate) fn base_scenario(name: &str) -> Result<Scenario, CaseError> {
    let t = crate::scenario::templates::find(name)
        .ok_or_else(|| failed(name, "the template is missing from this build"))?;
    crate::scenario::parse(t.source, &format!("{name} template")).map_err(|e| failed(name, e))
}

pub(crate) use crate::validation::failed;

/// A force in kN with three significant digits.
pub(crate) fn fmt_kn(f: f64) -> String {
    let kn = f / 1e3;
    let digits = if kn.abs() >= 100.0 {
        0
    } else if kn.abs() >= 10.0 {
        1
    } else if kn.abs() >= 1.0 {
        2
    } else {
        3
    };
    format!("{kn:.digits$}")
}

/// "all inside", "none inside" or "some outside", for a summary line.
pub(crate) fn band_word(checks: &[Check]) -> &'static str {
    let inside = checks.iter().filter(|c| c.passed()).count();
    if checks.is_empty() {
        "nothing compared"
    } else if inside == checks.len() {
        "all inside"
    } else if inside == 0 {
        "none inside"
    } else {
        "some outside"
    }
}

/// A comparison check with the default band.
pub(crate) fn comparison(
    name: String,
    unit: &str,
    measured: f64,
    reference: f64,
    source: String,
) -> Check {
    Check {
        name,
        unit: unit.into(),
        measured,
        reference,
        source,
        band: COMPARISON_BAND,
        kind: Kind::Comparison,
    }
}

/// Writes a chart to `dir/plots/<file>` and returns its path relative to `dir`.
pub(crate) fn write_plot(
    dir: &Path,
    file: &str,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: Vec<Series>,
) -> Result<PathBuf, CaseError> {
    let chart = Chart {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
    };
    crate::validation::save_chart(dir, file, &chart)
}
