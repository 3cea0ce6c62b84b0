//! The study file's keys, declared once: the types below carry each key's doc, type, unit
//! (the doc's `[…]`), default and range, `schemars` turns them into the study file's JSON
//! Schema (`icedem schema --study`), [`super::reference`] into docs/study-reference.md, and
//! the readers ([`super::file`], [`super::grid`], [`super::monte_carlo`]) take from it the
//! keys a table may hold, the distributions and their parameters, and the numbers' defaults
//! and ranges.
//!
//! Why types that nothing deserializes into: the readers walk the TOML with `toml_edit`
//! rather than serde, so that every problem is reported at once at its line, a point's
//! problem naming the point (serde stops at the first error and knows no points). The types
//! are the declaration the readers and the docs share, not a second parser.

// The fields are read by `schemars` only (see above).
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::sync::OnceLock;

use schemars::JsonSchema;
use serde_json::Value;

use super::design::MAX_POINTS;
use crate::scenario::raw::RawScenario;
use crate::scenario::schema::{resolve_in, NumberRule};

/// The study file format this program reads.
pub const VERSION: i64 = 1;

/// Default exceedance probability at which the report states the Monte Carlo load [-].
pub const DEFAULT_EXCEEDANCE: f64 = 0.01;

/// Default ISO 19906 ice strength coefficient C_R for the table [Pa]: the temperate value
/// (Baltic, Bohai) that `icedem validate` uses for the Bohai-like template ice.
pub const DEFAULT_CR: f64 = 1.8e6;

/// A design-load study: the scenario every point starts from, the keys fixed on every point,
/// the keys varied over it as a grid or a Monte Carlo sample (exactly one of `[grid]` and
/// `[monte_carlo]`), and the settings of the table and the report.
#[derive(JsonSchema)]
#[schemars(title = "IceDEM study file", deny_unknown_fields)]
#[schemars(extend("oneOf" = [{"required": ["grid"]}, {"required": ["monte_carlo"]}]))]
struct RawStudy {
    /// Study file format version [-]. This program reads version 1.
    #[schemars(extend("const" = VERSION))]
    version: Option<i64>,
    /// Free text: the report's title and the Slurm job's name [-]. Default empty.
    title: Option<String>,
    /// The scenario every point starts from: a scenario file's path, relative to the study
    /// file (its own relative mesh paths are taken from its folder), or a `[base]` table
    /// holding a whole scenario (`[base.ice]`, `[base.ice.level]`, …; its problems are
    /// located in the study file under `base.`).
    base: RawBase,
    /// Keys set on every point: each a dotted scenario key, quoted, with its value
    /// (`"run.duration" = 0.5`, `"ice.level.velocity[0]" = 0.8` for one element of a list).
    /// A key the base does not hold is added (and checked like any key: a misspelt one is an
    /// unknown key); a missing table on the way is made.
    set: Option<BTreeMap<String, Value>>,
    /// A grid design: each varied key with the list of values it takes.
    grid: Option<RawGrid>,
    /// A Monte Carlo design: the points drawn from a distribution per varied key.
    monte_carlo: Option<RawMonteCarlo>,
    /// The report's settings.
    report: Option<RawReport>,
    /// The inputs of the design standards' closed-form loads in the table.
    standards: Option<RawStandards>,
}

/// A scenario file's path or the scenario itself.
#[derive(JsonSchema)]
#[serde(untagged)]
enum RawBase {
    /// The scenario file, relative to the study file.
    File(String),
    /// The scenario as a table.
    Inline(Box<RawScenario>),
}

/// A grid design: every `"dotted.key" = [values]`; the points are the full factorial of the
/// lists (the first key varying slowest, the last fastest) or, with `zip = true`, the paired
/// lists. Points are numbered from `0000` in that order (the id is the point's folder name).
#[derive(JsonSchema)]
struct RawGrid {
    /// Paired lists: point i takes the i-th value of every list, all lists as long [-].
    /// Default false: every combination.
    #[schemars(extend("default" = false))]
    zip: Option<bool>,
    #[serde(flatten)]
    keys: BTreeMap<String, GridValues>,
}

/// A varied key of a grid: a dotted scenario key, quoted (`"ice.level.thickness" = [0.2,
/// 0.3]`), with the list of the values it takes, at least one: any TOML values, a
/// list-valued key taking a list of lists (`"ice.level.velocity" = [[0.5, 0, 0], [1, 0,
/// 0]]`).
#[derive(JsonSchema)]
#[schemars(extend("minItems" = 1))]
struct GridValues(Vec<Value>);

/// A Monte Carlo design: `samples` points drawn from one generator (PCG64) seeded with
/// `seed`, each varied key `"dotted.key" = { distribution = "…", … }` drawn in file order,
/// point by point. Draws are written to six significant digits.
#[derive(JsonSchema)]
struct RawMonteCarlo {
    /// Points drawn [-].
    #[schemars(range(min = 1, max = MAX_POINTS))]
    samples: u64,
    /// The generator's seed [-]: the same file gives the same points.
    #[schemars(extend("default" = 0))]
    seed: Option<u64>,
    #[serde(flatten)]
    draws: BTreeMap<String, RawDistribution>,
}

/// A varied key of a Monte Carlo sample: a dotted scenario key, quoted, with its
/// distribution in the key's own unit (`{ distribution = "normal", mean = 0.3, std = 0.05
/// }`). Every distribution takes the optional bounds `min` and `max`: a draw outside them is
/// drawn again, so that the distribution is the truncated one; bounds that hold almost none
/// of it (10000 draws in a row outside) are an error.
#[derive(JsonSchema)]
#[serde(tag = "distribution", rename_all = "kebab-case", deny_unknown_fields)]
enum RawDistribution {
    /// The normal distribution N(mean, std²).
    Normal {
        /// Mean μ [the key's unit].
        mean: f64,
        /// Standard deviation σ [the key's unit].
        #[schemars(extend("exclusiveMinimum" = 0))]
        std: f64,
        /// Smallest value kept [the key's unit]. Default none.
        min: Option<f64>,
        /// Largest value kept [the key's unit], > min. Default none.
        max: Option<f64>,
    },
    /// The lognormal distribution, of the given mean and standard deviation of the value
    /// itself: ln X ~ N(μ, σ²) with σ² = ln(1 + std²/mean²), μ = ln mean − σ²/2.
    Lognormal {
        /// Mean of the value [the key's unit].
        #[schemars(extend("exclusiveMinimum" = 0))]
        mean: f64,
        /// Standard deviation of the value [the key's unit].
        #[schemars(extend("exclusiveMinimum" = 0))]
        std: f64,
        /// Smallest value kept [the key's unit]. Default none.
        min: Option<f64>,
        /// Largest value kept [the key's unit], > min. Default none.
        max: Option<f64>,
    },
    /// The uniform distribution on [min, max].
    Uniform {
        /// Smallest value [the key's unit].
        min: f64,
        /// Largest value [the key's unit], > min.
        max: f64,
    },
    /// The normal distribution within its bounds: give min, max or both.
    TruncatedNormal {
        /// Mean μ of the normal [the key's unit].
        mean: f64,
        /// Standard deviation σ of the normal [the key's unit].
        #[schemars(extend("exclusiveMinimum" = 0))]
        std: f64,
        /// Smallest value kept [the key's unit].
        min: Option<f64>,
        /// Largest value kept [the key's unit], > min.
        max: Option<f64>,
    },
    /// The Weibull distribution of scale λ and shape k, shifted: location + Weibull(λ, k).
    Weibull {
        /// Scale λ [the key's unit].
        #[schemars(extend("exclusiveMinimum" = 0))]
        scale: f64,
        /// Shape k [-].
        #[schemars(extend("exclusiveMinimum" = 0))]
        shape: f64,
        /// Shift added to each draw [the key's unit].
        #[schemars(extend("default" = 0))]
        location: Option<f64>,
        /// Smallest value kept [the key's unit]. Default none.
        min: Option<f64>,
        /// Largest value kept [the key's unit], > min. Default none.
        max: Option<f64>,
    },
}

/// The report's settings.
#[derive(JsonSchema)]
#[schemars(deny_unknown_fields)]
struct RawReport {
    /// Exceedance probability at which the report states the Monte Carlo peak load, from
    /// the Gumbel distribution fitted to the points' peaks [-].
    #[schemars(
        extend("default" = DEFAULT_EXCEEDANCE),
        extend("exclusiveMinimum" = 0),
        extend("exclusiveMaximum" = 1)
    )]
    exceedance_probability: Option<f64>,
}

/// C_R is the one input of the standards' loads a study sets; the others (Korzhavin's m and
/// k, Croasdale's rubble) are fixed, as docs/study.md "The table" states.
#[derive(JsonSchema)]
#[schemars(deny_unknown_fields)]
struct RawStandards {
    /// ISO 19906 A.8.2.4.3 ice strength coefficient C_R for the table's crushing load [Pa]:
    /// 1.8 MPa temperate (Baltic, Bohai), 2.8 MPa Arctic.
    #[schemars(extend("default" = DEFAULT_CR), extend("exclusiveMinimum" = 0))]
    cr: Option<f64>,
}

/// The JSON Schema of the study file as a JSON value (built once).
pub(crate) fn schema_value() -> &'static Value {
    static SCHEMA: OnceLock<Value> = OnceLock::new();
    SCHEMA.get_or_init(|| schemars::schema_for!(RawStudy).to_value())
}

/// The JSON Schema (draft 2020-12) of the study file, pretty-printed, for editors.
pub fn json_schema() -> String {
    serde_json::to_string_pretty(schema_value()).unwrap_or_default()
}

/// Follows `$ref` in the study's schema and drops the `null` branch of optional values.
pub(crate) fn resolve(schema: &Value) -> &Value {
    resolve_in(schema_value(), schema)
}

/// The schema of the table `table` (`""`: the top level, `report`, `monte_carlo`).
pub(crate) fn table(table: &str) -> &'static Value {
    static NULL: Value = Value::Null;
    let root = schema_value();
    if table.is_empty() {
        return root;
    }
    root.get("properties")
        .and_then(|p| p.get(table))
        .map_or(&NULL, resolve)
}

/// The keys the table `table` declares, in the schema's (alphabetical) order; a table's
/// varied keys (`"dotted.key"`) are not among them.
pub(crate) fn keys(table_name: &str) -> Vec<&'static str> {
    table(table_name)
        .get("properties")
        .and_then(Value::as_object)
        .map(|p| p.keys().map(String::as_str).collect())
        .unwrap_or_default()
}

/// The default and range of the number `key` of the table `table_name`.
pub(crate) fn number_rule(table_name: &str, key: &str) -> NumberRule {
    table(table_name)
        .get("properties")
        .and_then(|p| p.get(key))
        .map_or_else(NumberRule::default, |s| NumberRule::of(resolve(s)))
}

/// The unit a key's doc names (`Pa`, `-`), as the docs give it.
pub(crate) fn unit(table_name: &str, key: &str) -> Option<String> {
    let doc = table(table_name)
        .get("properties")
        .and_then(|p| p.get(key))
        .and_then(|s| s.get("description"))
        .and_then(Value::as_str)?;
    unit_of(doc)
}

/// The unit a doc text names: its first `[…]` holding no comma outside code spans, so that
/// neither a `[base]` table nor `"ice.level.velocity[0]"` is taken for one.
pub(crate) fn unit_of(doc: &str) -> Option<String> {
    let prose: Vec<&str> = doc.split('`').step_by(2).collect();
    crate::scenario::schema::unit_of(&prose.join(" "))
}

/// One distribution of a Monte Carlo key: its name and the parameters it needs and takes.
#[derive(Debug, Clone)]
pub(crate) struct DistributionKeys {
    /// Its name, as the file spells it (`truncated-normal`).
    pub name: &'static str,
    /// The parameters it needs, in the schema's order.
    pub needed: Vec<&'static str>,
    /// The parameters it may take.
    pub optional: Vec<&'static str>,
    /// Its schema (the parameters' docs, defaults and ranges).
    pub schema: &'static Value,
}

impl DistributionKeys {
    /// The default and range of the parameter `key`.
    pub(crate) fn rule(&self, key: &str) -> NumberRule {
        self.schema
            .get("properties")
            .and_then(|p| p.get(key))
            .map_or_else(NumberRule::default, |s| NumberRule::of(resolve(s)))
    }
}

/// The distributions of a Monte Carlo key, in the order the schema declares them.
pub(crate) fn distributions() -> &'static [DistributionKeys] {
    static LIST: OnceLock<Vec<DistributionKeys>> = OnceLock::new();
    LIST.get_or_init(|| {
        let mc = table("monte_carlo");
        let branches = mc
            .get("additionalProperties")
            .map(resolve)
            .and_then(|d| d.get("oneOf"))
            .and_then(Value::as_array);
        branches
            .into_iter()
            .flatten()
            .filter_map(|b| {
                let props = b.get("properties")?.as_object()?;
                let name = props.get("distribution")?.get("const")?.as_str()?;
                let required: Vec<&str> = b
                    .get("required")
                    .and_then(Value::as_array)
                    .map(|r| r.iter().filter_map(Value::as_str).collect())
                    .unwrap_or_default();
                let params = props
                    .keys()
                    .map(String::as_str)
                    .filter(|k| *k != "distribution");
                let (needed, optional): (Vec<_>, Vec<_>) =
                    params.partition(|k| required.contains(k));
                Some(DistributionKeys {
                    name,
                    needed,
                    optional,
                    schema: b,
                })
            })
            .collect()
    })
}

/// The distributions' names, as the file spells them.
pub fn distribution_names() -> Vec<&'static str> {
    distributions().iter().map(|d| d.name).collect()
}
