//! The scenario format's JSON Schema, generated from the declarations of [`super::raw`] (via
//! `schemars`), and what the rest of `scenario` reads from it: each key's doc, unit, default and
//! range ([`number_rule`]). One source of truth for the file format: validation, the key
//! reference ([`super::reference`]) and the editor's forms all read it from here.

use std::collections::HashMap;
use std::sync::OnceLock;

use serde_json::Value;

use super::raw::RawScenario;

/// The JSON Schema of [`RawScenario`] as a JSON value (built once).
pub(crate) fn schema_value() -> &'static Value {
    static SCHEMA: OnceLock<Value> = OnceLock::new();
    SCHEMA.get_or_init(|| schemars::schema_for!(RawScenario).to_value())
}

/// The JSON Schema (draft 2020-12) of the scenario file, pretty-printed, for editors.
pub fn json_schema() -> String {
    serde_json::to_string_pretty(schema_value()).unwrap_or_default()
}

/// Follows `$ref` and drops the `null` branch of optional values, in this program's schema.
pub(crate) fn resolve(schema: &Value) -> &Value {
    resolve_in(schema_value(), schema)
}

/// Follows `$ref` (into `root`'s `$defs`) and drops the `null` branch of optional values.
pub(crate) fn resolve_in<'s>(root: &'s Value, mut schema: &'s Value) -> &'s Value {
    for _ in 0..16 {
        if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
            match root
                .get("$defs")
                .and_then(|d| d.get(r.trim_start_matches("#/$defs/")))
            {
                Some(s) => {
                    schema = s;
                    continue;
                }
                None => return schema,
            }
        }
        if let Some(any) = schema.get("anyOf").and_then(Value::as_array) {
            let non_null: Vec<&Value> = any
                .iter()
                .filter(|b| b.get("type").and_then(Value::as_str) != Some("null"))
                .collect();
            if non_null.len() == 1 && non_null.len() < any.len() {
                schema = non_null[0];
                continue;
            }
        }
        break;
    }
    schema
}

/// The doc text of a schema node on one line.
pub(crate) fn description(schema: &Value) -> String {
    let doc = schema
        .get("description")
        .and_then(Value::as_str)
        .map(|d| d.split_whitespace().collect::<Vec<_>>().join(" "))
        .unwrap_or_default();
    match NumberRule::of(schema).sentence() {
        Some(rule) if doc.is_empty() => rule,
        Some(rule) => format!("{doc} {rule}"),
        None => doc,
    }
}

/// The default and the range a number key declares (its `#[schemars(extend("default" = …),
/// range(min = …, max = …))]` in [`super::raw`]): the one place they are written, from which
/// validation takes them ([`number_rule`]; a key without a default or a range keeps its rule in
/// prose and in validation's code: those that depend on other keys) and the docs state them ([`NumberRule::sentence`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct NumberRule {
    /// The value taken when the key is absent.
    pub default: Option<f64>,
    /// Smallest allowed value (inclusive).
    pub min: Option<f64>,
    /// Largest allowed value (inclusive).
    pub max: Option<f64>,
    /// A bound the value must exceed.
    pub exclusive_min: Option<f64>,
    /// A bound the value must stay below.
    pub exclusive_max: Option<f64>,
}

impl NumberRule {
    /// The rule of a key's schema (its own fields, or those of its non-null branch).
    pub(crate) fn of(schema: &Value) -> NumberRule {
        let get = |k: &str| {
            schema
                .get(k)
                .or_else(|| resolve(schema).get(k))
                .and_then(Value::as_f64)
        };
        // schemars gives every unsigned integer `minimum: 0`, which its type already says.
        let unsigned = [schema, resolve(schema)].iter().any(|s| {
            s.get("format")
                .and_then(Value::as_str)
                .is_some_and(|f| f.starts_with("uint"))
        });
        NumberRule {
            default: get("default"),
            min: get("minimum").filter(|&m| !(unsigned && m == 0.0)),
            max: get("maximum"),
            exclusive_min: get("exclusiveMinimum"),
            exclusive_max: get("exclusiveMaximum"),
        }
    }

    /// What a value breaking the range is told ("must lie in 0..=1", "must be > 0"), as
    /// validation reports it; `None` without a range.
    pub fn broken_by(&self, v: f64) -> Option<String> {
        let bad = v.is_nan()
            || self.min.is_some_and(|m| v < m)
            || self.max.is_some_and(|m| v > m)
            || self.exclusive_min.is_some_and(|m| v <= m)
            || self.exclusive_max.is_some_and(|m| v >= m);
        bad.then(|| self.range_text()).flatten()
    }

    pub fn range_text(&self) -> Option<String> {
        let n = fmt_num;
        if let Some(hi) = self.exclusive_max {
            return Some(match (self.min, self.exclusive_min) {
                (Some(lo), _) => format!("must be ≥ {} and < {}", n(lo), n(hi)),
                (None, Some(lo)) => format!("must be > {} and < {}", n(lo), n(hi)),
                (None, None) => format!("must be < {}", n(hi)),
            });
        }
        match (self.min, self.max, self.exclusive_min) {
            (Some(lo), Some(hi), _) => Some(format!("must lie in {}..={}", n(lo), n(hi))),
            (Some(lo), None, _) => Some(format!("must be ≥ {}", n(lo))),
            (None, Some(hi), _) => Some(format!("must be ≤ {}", n(hi))),
            (None, None, Some(lo)) => Some(format!("must be > {}", n(lo))),
            (None, None, None) => None,
        }
    }

    /// The sentence the docs give the rule: "Default 0.3; must lie in 0..=2." (the same
    /// words as validation's errors).
    pub fn sentence(&self) -> Option<String> {
        let n = fmt_num;
        match (self.default, self.range_text()) {
            (Some(d), Some(r)) => Some(format!("Default {}; {r}.", n(d))),
            (Some(d), None) => Some(format!("Default {}.", n(d))),
            (None, Some(r)) => Some(format!("{}{}.", r[..1].to_uppercase(), &r[1..])),
            (None, None) => None,
        }
    }
}

/// The [`NumberRule`] of the dotted key `path` (for keys of a variant table, the first
/// variant that holds it: the structures' shared keys declare one rule).
pub(crate) fn number_rule(path: &str) -> NumberRule {
    // `structure.parts[2].segments` is the key `segments` of the parts' table.
    let key: Vec<&str> = path
        .split('.')
        .map(|s| s.split('[').next().unwrap_or(s))
        .collect();
    node(&key.join("."), &[]).map_or_else(NumberRule::default, |(s, _)| NumberRule::of(s))
}

/// The unit of a doc text: the first `[...]` holding no comma (so `[x, y] [m]` gives `m`).
pub(crate) fn unit_of(doc: &str) -> Option<String> {
    let mut rest = doc;
    while let Some(open) = rest.find('[') {
        let after = &rest[open + 1..];
        let close = after.find(']')?;
        let inside = &after[..close];
        if !inside.is_empty() && !inside.contains(',') {
            return Some(inside.to_string());
        }
        rest = &after[close + 1..];
    }
    None
}

pub(crate) fn is_table(schema: &Value) -> bool {
    let s = resolve(schema);
    s.get("type").and_then(Value::as_str) == Some("object") || tag_branches(s).is_some()
}

/// The branches of an internally tagged enum, with their `kind` tags.
pub(crate) fn tag_branches(schema: &Value) -> Option<Vec<(String, &Value)>> {
    let branches = schema.get("oneOf")?.as_array()?;
    branches
        .iter()
        .map(|b| {
            let tag = b.get("properties")?.get("kind")?.get("const")?.as_str()?;
            Some((tag.to_string(), b))
        })
        .collect()
}

/// Key path → unit, for every key of every table (all structure kinds).
pub(crate) fn units() -> HashMap<String, String> {
    fn walk(schema: &Value, path: &str, out: &mut HashMap<String, String>) {
        let s = resolve(schema);
        if let Some(branches) = tag_branches(s) {
            for (_, b) in branches {
                walk(b, path, out);
            }
            return;
        }
        let Some(props) = s.get("properties").and_then(Value::as_object) else {
            return;
        };
        for (k, v) in props {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            if let Some(u) = unit_of(&description(v)) {
                out.insert(p.clone(), u);
            }
            walk(v, &p, out);
            // The keys of an array of tables (`structure.parts.radius`).
            if let Some(items) = resolve(v).get("items") {
                walk(items, &p, out);
            }
        }
    }
    let mut out = HashMap::new();
    walk(schema_value(), "", &mut out);
    out
}

/// The properties of a table's schema, the variant `kinds` selects (or, with `seg`, the
/// first variant holding `seg`) where the table has variants; arrays of tables give their
/// items' table.
fn table_schema<'s>(
    schema: &'s Value,
    table: &str,
    seg: Option<&str>,
    kinds: &[(&str, &str)],
) -> Option<&'s Value> {
    let mut s = resolve(schema);
    if let Some(items) = table_items(s) {
        s = resolve(items);
    }
    if let Some(branches) = tag_branches(s) {
        let tag = kinds.iter().find(|(t, _)| *t == table).map(|(_, k)| *k);
        s = branches
            .iter()
            .find(|(t, b)| match (tag, seg) {
                (Some(k), _) => t == k,
                (None, Some(seg)) => b.get("properties").and_then(|p| p.get(seg)).is_some(),
                (None, None) => true,
            })
            .map(|(_, b)| *b)?;
    }
    Some(s)
}

/// The schema of the key `path` and whether its table requires it.
pub(crate) fn node<'s>(path: &str, kinds: &[(&str, &str)]) -> Option<(&'s Value, bool)> {
    let mut schema = schema_value();
    let mut table = String::new();
    let mut required = false;
    for seg in path.split('.') {
        let s = table_schema(schema, &table, Some(seg), kinds)?;
        required = s
            .get("required")
            .and_then(Value::as_array)
            .is_some_and(|r| r.iter().any(|k| k == seg));
        schema = s.get("properties")?.get(seg)?;
        if !table.is_empty() {
            table.push('.');
        }
        table.push_str(seg);
    }
    Some((schema, required))
}

/// The keys of the table `path` (`ice.ridge`; `""` for the top level), in the schema's
/// order, for the variant `kinds` selects ([`key_doc`]). Empty for a path that is no table.
pub fn table_keys(path: &str, kinds: &[(&str, &str)]) -> Vec<String> {
    let schema = if path.is_empty() {
        Some(schema_value())
    } else {
        node(path, kinds).map(|(s, _)| s)
    };
    schema
        .and_then(|s| table_schema(s, path, None, kinds))
        .and_then(|s| s.get("properties"))
        .and_then(Value::as_object)
        .map(|p| p.keys().cloned().collect())
        .unwrap_or_default()
}

/// A number as a short text: integers without a fraction, others in Rust's shortest form.
pub(crate) fn fmt_num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The item schema of an array of tables (`[[structure.parts]]`), if `schema` is one.
pub(crate) fn table_items(schema: &Value) -> Option<&Value> {
    let s = resolve(schema);
    if s.get("type").and_then(Value::as_str) != Some("array") {
        return None;
    }
    let items = s.get("items")?;
    is_table(items).then_some(items)
}
