//! The JSON Schema and the Markdown key reference, both generated from the doc comments of
//! [`super::raw`] (via `schemars`), so the file format has one source of truth.

use std::collections::HashMap;
use std::fmt::Write as _;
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
fn description(schema: &Value) -> String {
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
}

impl NumberRule {
    /// The rule of a key's schema (its own fields, or those of its non-null branch).
    fn of(schema: &Value) -> NumberRule {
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
        }
    }

    /// What a value breaking the range is told ("must lie in 0..=1", "must be > 0"), as
    /// validation reports it; `None` without a range.
    pub fn broken_by(&self, v: f64) -> Option<String> {
        let bad = v.is_nan()
            || self.min.is_some_and(|m| v < m)
            || self.max.is_some_and(|m| v > m)
            || self.exclusive_min.is_some_and(|m| v <= m);
        bad.then(|| self.range_text()).flatten()
    }

    pub fn range_text(&self) -> Option<String> {
        let n = super::validate::fmt_num;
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
        let n = super::validate::fmt_num;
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

fn is_table(schema: &Value) -> bool {
    let s = resolve(schema);
    s.get("type").and_then(Value::as_str) == Some("object") || tag_branches(s).is_some()
}

/// The branches of an internally tagged enum, with their `kind` tags.
fn tag_branches(schema: &Value) -> Option<Vec<(String, &Value)>> {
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
fn node<'s>(path: &str, kinds: &[(&str, &str)]) -> Option<(&'s Value, bool)> {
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

/// What the file format says about one key, for forms that edit scenario files (the
/// `icedem gui` window): the same doc comments as the schema and the key reference.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyDoc {
    /// The key's doc text on one line.
    pub description: String,
    /// Its unit (`m`, `Pa`, `-`), if the doc names one.
    pub unit: Option<String>,
    /// The kind of value it takes.
    pub kind: KeyKind,
    /// Whether the table it belongs to requires it.
    pub required: bool,
}

/// The kind of value of a key ([`KeyDoc::kind`]).
#[derive(Debug, Clone, PartialEq)]
pub enum KeyKind {
    /// A real number.
    Number,
    /// A whole number.
    Integer,
    /// Free text.
    Text,
    /// `true` or `false`.
    Bool,
    /// One of the listed strings, with each one's doc text.
    Choice(Vec<(String, String)>),
    /// A fixed-length array of numbers (`[x, y]`, `[vx, vy, vz]`).
    Vector(usize),
    /// A table, an array of tables or a list of vectors.
    Other,
}

/// The [`KeyDoc`] of the dotted key `path` (`ice.level.thickness`). Where a table has
/// variants selected by its `kind` (the structure), `kinds` gives the selected tag for the
/// table's path (`("structure", "cone")`); without it the first variant holding the key is
/// taken. `None` for a key the format does not have.
pub fn key_doc(path: &str, kinds: &[(&str, &str)]) -> Option<KeyDoc> {
    let (schema, required) = node(path, kinds)?;
    let doc = description(schema);
    let s = resolve(schema);
    let types: Vec<&str> = match s.get("type") {
        Some(Value::String(t)) => vec![t.as_str()],
        Some(Value::Array(a)) => a.iter().filter_map(Value::as_str).collect(),
        _ => Vec::new(),
    };
    let kind = if let Some(c) = s
        .get("oneOf")
        .and_then(Value::as_array)
        .filter(|c| c.iter().all(|b| b.get("const").is_some()))
    {
        KeyKind::Choice(
            c.iter()
                .filter_map(|b| Some((b.get("const")?.as_str()?.to_string(), description(b))))
                .collect(),
        )
    } else if let Some(k) = s.get("const").and_then(Value::as_str) {
        KeyKind::Choice(vec![(k.to_string(), String::new())])
    } else if types.contains(&"number") {
        KeyKind::Number
    } else if types.contains(&"integer") {
        KeyKind::Integer
    } else if types.contains(&"boolean") {
        KeyKind::Bool
    } else if types.contains(&"string") {
        KeyKind::Text
    } else if types.contains(&"array")
        && resolve(s.get("items").unwrap_or(&Value::Null))
            .get("type")
            .and_then(Value::as_str)
            == Some("number")
    {
        match (s.get("minItems"), s.get("maxItems")) {
            (Some(a), Some(b)) if a == b => KeyKind::Vector(a.as_u64().unwrap_or(0) as usize),
            _ => KeyKind::Other,
        }
    } else {
        KeyKind::Other
    };
    Some(KeyDoc {
        unit: unit_of(&doc),
        description: doc,
        kind,
        required,
    })
}

fn type_text(schema: &Value) -> String {
    let s = resolve(schema);
    if let Some(b) = s.get("oneOf").and_then(Value::as_array) {
        let consts: Vec<String> = b
            .iter()
            .filter_map(|v| v.get("const").and_then(Value::as_str))
            .map(|c| format!("`\"{c}\"`"))
            .collect();
        if consts.len() == b.len() {
            return consts.join(" or ");
        }
    }
    let ty = match s.get("type") {
        Some(Value::String(t)) => t.clone(),
        Some(Value::Array(ts)) => ts
            .iter()
            .filter_map(Value::as_str)
            .find(|t| *t != "null")
            .unwrap_or("")
            .to_string(),
        _ => String::new(),
    };
    match ty.as_str() {
        "array" => {
            let min = s.get("minItems").and_then(Value::as_u64);
            let max = s.get("maxItems").and_then(Value::as_u64);
            let item = s.get("items").map(type_text).unwrap_or_default();
            // "number" → "numbers", "array of 2 numbers" → "arrays of 2 numbers".
            let items = match item.strip_prefix("array of ") {
                Some(rest) => format!("arrays of {rest}"),
                None => format!("{item}s"),
            };
            match (min, max) {
                (Some(n), Some(m)) if n == m => format!("array of {n} {items}"),
                _ => format!("array of {items}"),
            }
        }
        "object" => "table".to_string(),
        other => other.to_string(),
    }
}

/// The item schema of an array of tables (`[[structure.parts]]`), if `schema` is one.
fn table_items(schema: &Value) -> Option<&Value> {
    let s = resolve(schema);
    if s.get("type").and_then(Value::as_str) != Some("array") {
        return None;
    }
    let items = s.get("items")?;
    is_table(items).then_some(items)
}

/// Writes the section `header` and its subtables, once each: a subtable every structure kind
/// shares (`[structure.dynamics]`) is listed under the first kind only.
fn section(
    out: &mut String,
    header: &str,
    schema: &Value,
    path: &str,
    seen: &mut std::collections::HashSet<String>,
) {
    if !seen.insert(header.to_string()) {
        return;
    }
    let s = resolve(schema);
    let _ = writeln!(out, "## `{header}`\n");
    let doc = description(s);
    if !doc.is_empty() {
        let _ = writeln!(out, "{doc}\n");
    }
    let Some(props) = s.get("properties").and_then(Value::as_object) else {
        return;
    };
    let required: Vec<&str> = s
        .get("required")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    // Required keys first, in declaration order, then the optional ones alphabetically.
    let mut keys: Vec<&String> = required
        .iter()
        .filter_map(|r| props.get_key_value(*r).map(|(k, _)| k))
        .collect();
    keys.extend(props.keys().filter(|k| !required.contains(&k.as_str())));

    let _ = writeln!(
        out,
        "| key | type | required | unit | meaning, default and rule |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|");
    let mut subtables = Vec::new();
    for k in keys {
        let v = &props[k];
        let d = description(v);
        let req = if required.contains(&k.as_str()) {
            "yes"
        } else {
            "no"
        };
        let unit = unit_of(&d).unwrap_or_default();
        let d = if d.is_empty() && k == "kind" {
            "Selects the structure kind.".to_string()
        } else {
            d
        };
        let items = table_items(v);
        let ty = if is_table(v) {
            "table".to_string()
        } else if items.is_some() {
            "array of tables".to_string()
        } else {
            type_text(v)
        };
        let _ = writeln!(
            out,
            "| `{k}` | {ty} | {req} | {unit} | {} |",
            d.replace('|', "\\|")
        );
        if is_table(v) {
            subtables.push((k.clone(), v, false));
        } else if let Some(items) = items {
            subtables.push((k.clone(), items, true));
        }
    }
    let _ = writeln!(out);
    for (k, v, array) in subtables {
        let p = if path.is_empty() {
            k
        } else {
            format!("{path}.{k}")
        };
        let sub = resolve(v);
        // An array of tables is written `[[p]]`, once per item.
        let header = if array {
            format!("[[{p}]]")
        } else {
            format!("[{p}]")
        };
        if let Some(branches) = tag_branches(sub) {
            let doc = description(sub);
            let _ = writeln!(out, "## `{header}`\n\n{doc}\n");
            for (tag, b) in branches {
                section(out, &format!("{header} kind = \"{tag}\""), b, &p, seen);
            }
        } else {
            section(out, &header, v, &p, seen);
        }
    }
}

/// The Markdown key reference of the scenario file: one table per section with each key's
/// type, whether it is required, its unit, and its doc text (meaning, default, rule).
///
/// `docs/scenario-reference.md` is this text; a test keeps the two equal.
pub fn key_reference() -> String {
    let mut out = String::new();
    out.push_str("# IceDEM scenario file reference\n\n");
    out.push_str(
        "<!-- Generated from the doc comments of crates/icedem/src/scenario/raw.rs by \
         `icedem::scenario::key_reference()`; do not edit by hand. Regenerate with \
         `ICEDEM_BLESS=1 cargo test -p icedem --lib scenario::reference`. -->\n\n",
    );
    out.push_str(
        "A scenario is a TOML file. Units are SI (m, s, kg, N, Pa) except angles (`*_deg`), \
         temperature in °C (`*_c`) and salinity in ‰ (`*_ppt`). z points up; the still water \
         surface is z = 0. `icedem new` writes a commented template; `icedem check` validates \
         a file and reports every error with its line, column, key, value, rule and unit.\n\n",
    );
    out.push_str(&format!(
        "The model's domain: every coordinate of the ice bodies (their positions and far \
         corners), of the structure (its position, legs and height) and of the structure's \
         surface as placed (a mesh after scaling, rotation and translation) must satisfy \
         |x|, |y|, |z| ≤ {} m: {}.\n\n",
        super::validate::DOMAIN_LIMIT,
        super::validate::domain_reason()
    ));
    section(
        &mut out,
        "top level",
        schema_value(),
        "",
        &mut std::collections::HashSet::new(),
    );
    out
}

#[cfg(test)]
mod tests {
    // Rule pinned: docs/scenario-reference.md equals key_reference(), and the schema and
    // reference carry the doc comments' units and every key.
    use super::*;

    #[test]
    fn key_docs_give_unit_kind_and_choices() {
        let d = key_doc("ice.level.thickness", &[]).unwrap();
        assert_eq!(d.unit.as_deref(), Some("m"));
        assert_eq!(d.kind, KeyKind::Number);
        assert!(d.required);
        let d = key_doc("ice.level.velocity", &[]).unwrap();
        assert_eq!((d.kind, d.required), (KeyKind::Vector(3), false));
        let KeyKind::Choice(c) = key_doc("ice.level.packing", &[]).unwrap().kind else {
            panic!("packing is a choice");
        };
        assert!(c.iter().any(|(n, _)| n == "hexagonal"));
        assert_eq!(key_doc("run.seed", &[]).unwrap().kind, KeyKind::Integer);
        // The structure's keys follow its kind.
        let cone = [("structure", "cone")];
        assert_eq!(
            key_doc("structure.angle_deg", &cone)
                .unwrap()
                .unit
                .as_deref(),
            Some("deg")
        );
        assert!(key_doc("structure.angle_deg", &[("structure", "cylinder")]).is_none());
        assert!(key_doc("structure.dynamics.mass", &cone).is_some());
        assert!(key_doc("structure.parts.name", &[("structure", "composite")]).is_some());
        assert!(key_doc("ice.level.nonsense", &[]).is_none());
        let keys = table_keys("structure", &[("structure", "cone")]);
        assert!(keys.iter().any(|k| k == "waterline_diameter"), "{keys:?}");
        assert!(!keys.iter().any(|k| k == "radius"), "{keys:?}");
        let keys = table_keys("ice.level", &[]);
        assert!(
            keys.iter().any(|k| k == "kb_kn") && keys.len() >= 8,
            "{keys:?}"
        );
        assert!(table_keys("ice.level.thickness", &[]).is_empty());
    }

    #[test]
    fn unit_extraction() {
        assert_eq!(
            unit_of("Corner, [x, y] [m]. More [s]").as_deref(),
            Some("m")
        );
        assert_eq!(unit_of("Ratio Kb/Kn [-]: 0 is").as_deref(), Some("-"));
        assert_eq!(unit_of("No unit here"), None);
        let u = units();
        assert_eq!(u.get("ice.level.thickness").map(String::as_str), Some("m"));
        assert_eq!(
            u.get("structure.angle_deg").map(String::as_str),
            Some("deg")
        );
        assert_eq!(u.get("ice.salinity_ppt").map(String::as_str), Some("‰"));
        assert_eq!(u.get("ice.level.velocity").map(String::as_str), Some("m/s"));
        for (k, unit) in [
            ("ice.floes.size_variance", "m²"),
            ("ice.floes.concentration", "-"),
            ("ice.floes.position", "m"),
            ("ice.ridge.position", "m"),
            ("ice.ridge.keel_angle_deg", "deg"),
            ("ice.ridge.cohesion", "Pa"),
            ("water.wave.period", "s"),
            ("water.wave.direction_deg", "deg"),
        ] {
            assert_eq!(u.get(k).map(String::as_str), Some(unit), "{k}");
        }
    }

    #[test]
    fn schema_is_json_with_all_sections() {
        let v: Value = serde_json::from_str(&json_schema()).unwrap();
        let defs = v.get("$defs").unwrap();
        for d in [
            "RawIce",
            "RawLevelIce",
            "RawWater",
            "RawStructure",
            "RawElement",
            "RawRun",
            "RawFloes",
            "RawRidge",
            "RawWave",
        ] {
            assert!(defs.get(d).is_some(), "{d}");
        }
    }

    #[test]
    fn reference_lists_every_key() {
        let r = key_reference();
        for k in [
            "`thickness`",
            "`bond_damping_ratio`",
            "`angle_deg`",
            "`radius`",
            "`seed`",
        ] {
            assert!(r.contains(k), "{k} missing");
        }
        assert!(r.contains("## `[structure] kind = \"cone\"`"));
        assert!(r.contains("| `thickness` | number | yes | m |"));
        for header in ["## `[ice.floes]`", "## `[ice.ridge]`", "## `[water.wave]`"] {
            assert!(r.contains(header), "{header} missing");
        }
        assert!(r.contains("| `kind` | `\"polygon\"` or `\"circle\"` or `\"rectangle\"` | yes |"));
        assert!(r.contains("| `keel_depth` | number | yes | m |"));
        assert!(r.contains("| `level` | table | no |"));
    }

    #[test]
    fn committed_reference_is_up_to_date() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/scenario-reference.md"
        );
        let fresh = key_reference();
        if std::env::var_os("ICEDEM_BLESS").is_some() {
            std::fs::write(path, &fresh).unwrap();
            return;
        }
        let committed = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            committed == fresh,
            "docs/scenario-reference.md is out of date with the doc comments of scenario/raw.rs; \
             regenerate it with: ICEDEM_BLESS=1 cargo test -p icedem --lib scenario::reference"
        );
    }
}
