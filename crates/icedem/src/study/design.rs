//! What the study file's readers share ([`super::file`], [`super::grid`],
//! [`super::monte_carlo`]): the design they produce, the distributions of its keys, the
//! collector of located problems and the small helpers that read keys and numbers, in a file
//! of their own so that the readers import it and not each other.

use super::{locate, Key, StudyDiagnostic};
use crate::scenario::Diagnostic;
use toml_edit::{Item, Value};

/// Most points a study may have [-]: beyond this a grid is surely a mistake (a typo in a
/// list's length multiplies), and its manifest and table would be unwieldy.
pub const MAX_POINTS: usize = 100_000;

/// The shape of a key's distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Normal with mean μ and standard deviation σ [the key's unit].
    Normal {
        /// Mean μ.
        mean: f64,
        /// Standard deviation σ > 0.
        std: f64,
    },
    /// Lognormal with the given mean and standard deviation of the value itself (not of its
    /// logarithm) [the key's unit]: σ_ln² = ln(1 + std²/mean²), μ_ln = ln(mean) − σ_ln²/2.
    LogNormal {
        /// Mean of the value > 0.
        mean: f64,
        /// Standard deviation of the value > 0.
        std: f64,
    },
    /// Uniform over [min, max] (the bounds).
    Uniform,
    /// Weibull with scale λ and shape k, shifted by `location` [the key's unit].
    Weibull {
        /// Scale λ > 0.
        scale: f64,
        /// Shape k > 0 [-].
        shape: f64,
        /// Shift added to each draw.
        location: f64,
    },
}

/// A key's distribution with its bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distribution {
    /// The shape.
    pub shape: Shape,
    /// Smallest value kept [the key's unit] (−∞ if none).
    pub min: f64,
    /// Largest value kept [the key's unit] (+∞ if none).
    pub max: f64,
}

/// How a study's points vary.
#[derive(Debug, Clone)]
pub enum Design {
    /// Lists of values per key: their full factorial, or paired lists (`zip`).
    Grid {
        /// The varied keys, in file order.
        keys: Vec<Key>,
        /// Each key's values.
        values: Vec<Vec<Value>>,
        /// Paired lists (point i takes the i-th value of every list) instead of every
        /// combination.
        zip: bool,
    },
    /// A seeded random sample, one distribution per key.
    MonteCarlo {
        /// Points drawn [-].
        samples: usize,
        /// The generator's seed [-].
        seed: u64,
        /// The varied keys and their distributions, in file order.
        draws: Vec<(Key, Distribution)>,
    },
}

impl Design {
    /// The varied keys' dotted paths.
    pub fn keys(&self) -> Vec<&str> {
        match self {
            Design::Grid { keys, .. } => keys.iter().map(|k| k.path.as_str()).collect(),
            Design::MonteCarlo { draws, .. } => {
                draws.iter().map(|(k, _)| k.path.as_str()).collect()
            }
        }
    }

    /// `grid` or `monte_carlo`, as the file's table is called.
    pub fn kind(&self) -> &'static str {
        match self {
            Design::Grid { .. } => "grid",
            Design::MonteCarlo { .. } => "monte_carlo",
        }
    }
}

/// Collects located problems of one source text.
pub(crate) struct Errors<'a> {
    pub(crate) file: &'a str,
    pub(crate) source: &'a str,
    pub(crate) list: Vec<StudyDiagnostic>,
}

impl<'a> Errors<'a> {
    pub(crate) fn new(file: &'a str, source: &'a str) -> Self {
        Errors {
            file,
            source,
            list: Vec::new(),
        }
    }

    /// A problem at byte span `span` (its start), for key `key` of value `value`.
    pub(crate) fn at(
        &mut self,
        span: Option<std::ops::Range<usize>>,
        key: &str,
        value: Option<String>,
        rule: impl Into<String>,
    ) {
        let (line, column) = locate(self.source, span.map_or(0, |s| s.start));
        self.list.push(StudyDiagnostic {
            point: None,
            diagnostic: Diagnostic {
                file: self.file.to_string(),
                line,
                column,
                key_path: key.to_string(),
                value,
                rule: rule.into(),
                unit: None,
            },
        });
    }

    /// A problem with `item` at key `key`, quoting its value.
    pub(crate) fn item(&mut self, item: &Item, key: &str, rule: impl Into<String>) {
        let value = item.as_value().map(super::value_text);
        self.at(item.span(), key, value, rule);
    }
}

/// A varied or set key, located at its value.
pub(crate) fn key(source: &str, k: &str, item: &Item) -> Key {
    let (line, column) = locate(source, item.span().map_or(0, |s| s.start));
    Key {
        path: k.to_string(),
        line,
        column,
    }
}

/// A number (float or integer) held by `item`.
pub(crate) fn number(item: &Item) -> Option<f64> {
    match item.as_value()? {
        Value::Float(f) => Some(*f.value()),
        Value::Integer(i) => Some(*i.value() as f64),
        _ => None,
    }
}
