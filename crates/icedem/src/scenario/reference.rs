//! The Markdown key reference (docs/scenario-reference.md) and the key docs of the editor's
//! forms, both written from the schema ([`super::schema`]), so the file format has one source of
//! truth.

use std::fmt::Write as _;

use serde_json::Value;

use super::schema::{
    description, is_table, node, resolve, schema_value, table_items, tag_branches, unit_of,
};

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
    use crate::scenario::schema::{json_schema, table_keys, units};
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
