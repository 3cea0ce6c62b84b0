//! Design-load studies (SPEC §4, DESIGN.md "A study is many ordinary runs"): a study file
//! names a base scenario and the keys to vary over it, as a grid (full factorial, or paired
//! lists with `zip = true`) or a Monte Carlo sample; every point becomes an ordinary scenario,
//! validated by the same parser as `icedem check` before anything runs, and an ordinary
//! results folder when run. The table ([`table`]) gathers the points' summaries beside the
//! closed-form loads of the design standards, and the report ([`report`]) plots them.
//!
//! The executors live in the command-line program (a local pool of `icedem run` processes,
//! or a Slurm job array whose script [`slurm`] writes): this module knows files, not
//! processes.
//!
//! - [`schema`]: the study file's keys, declared once (doc, type, unit, default, range): its
//!   JSON Schema, and what the readers take their keys and rules from; [`reference`]: the
//!   Markdown reference written from it (docs/study-reference.md).
//! - [`file`]: the study file (TOML), read into a [`Study`] with located errors.
//! - [`grid`] and [`monte_carlo`]: the points of each design.
//! - [`edit`]: a point's values written into the base scenario by their dotted keys, and the
//!   scenario parsed back, its errors moved onto the study file's lines.
//! - [`folder`]: the study folder's layout and its manifest (`study.json`).
//! - [`table`], [`report`], [`slurm`]; [`collect`]: the table and the report written from a
//!   study folder.

pub mod collect;
pub mod design;
pub mod edit;
pub mod file;
pub mod folder;
pub mod grid;
pub mod monte_carlo;
pub mod reference;
pub mod report;
pub mod schema;
pub mod slurm;
pub mod table;

pub use edit::{points, PointScenario};
pub use file::{load, parse, Base, Design, Study};
pub use folder::{Manifest, PointEntry, PointState, PointStatus};
pub use reference::key_reference;
pub use schema::json_schema;

use crate::scenario::Diagnostic;
use std::fmt;
use std::path::PathBuf;

/// One varied key of a study: its dotted path in the scenario and where the study file
/// names it.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// Dotted path in the scenario, e.g. `ice.level.thickness`.
    pub path: String,
    /// Line and column (1-based) of the key's value in the study file.
    pub line: usize,
    /// Column of the value, 1-based.
    pub column: usize,
}

/// One point of a study: its id and the value of each varied key.
#[derive(Debug, Clone)]
pub struct Point {
    /// The point's id: its index, zero-padded (`0000`), also its folder's name.
    pub id: String,
    /// The varied keys' values, in the order of the study's keys.
    pub values: Vec<(String, toml_edit::Value)>,
}

impl Point {
    /// `ice.level.thickness = 0.3, structure.radius = 0.5`.
    pub fn describe(&self) -> String {
        self.values
            .iter()
            .map(|(k, v)| format!("{k} = {}", value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A TOML value as one would type it, without the surrounding whitespace of the file.
pub fn value_text(v: &toml_edit::Value) -> String {
    let mut v = v.clone();
    v.decor_mut().clear();
    match &mut v {
        toml_edit::Value::Array(a) => {
            a.fmt();
        }
        toml_edit::Value::InlineTable(t) => t.fmt(),
        _ => {}
    }
    v.to_string()
}

/// The number a value stands for on a plot's axis: a number itself, or the length of an
/// array of numbers (a velocity's speed); `None` otherwise.
pub fn value_number(v: &toml_edit::Value) -> Option<f64> {
    match v {
        toml_edit::Value::Float(f) => Some(*f.value()),
        toml_edit::Value::Integer(i) => Some(*i.value() as f64),
        toml_edit::Value::Array(a) => {
            let mut sum = 0.0;
            for x in a.iter() {
                let x = value_number(x)?;
                sum += x * x;
            }
            Some(sum.sqrt())
        }
        _ => None,
    }
}

/// A problem with a study, located in the study file or, for a point, in the scenario the
/// point made; `point` names the point when there is one.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyDiagnostic {
    /// The point (`0003 (ice.level.thickness = -0.1)`), if the problem is one point's.
    pub point: Option<String>,
    /// What, where, which key, value, rule and unit.
    pub diagnostic: Diagnostic,
}

impl fmt::Display for StudyDiagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = self.diagnostic.to_string();
        match &self.point {
            Some(p) => {
                let rest = text.strip_prefix("error: ").unwrap_or(&text);
                write!(f, "error: point {p}: {rest}")
            }
            None => f.write_str(&text),
        }
    }
}

/// Why a study could not be read or expanded.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file asked for.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The study file, or a point's scenario, is invalid: every problem found.
    #[error("{}", display_all(.0))]
    Invalid(Vec<StudyDiagnostic>),
}

fn display_all(d: &[StudyDiagnostic]) -> String {
    let mut s: Vec<String> = d.iter().map(|d| d.to_string()).collect();
    if d.len() > 1 {
        s.push(format!("{} errors", d.len()));
    }
    s.join("\n")
}

/// Byte offset → 1-based line and character column of `source`.
pub(crate) fn locate(source: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(source.len());
    while !source.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}
