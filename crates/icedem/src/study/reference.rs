//! The Markdown key reference of the study file (docs/study-reference.md), written from the
//! study file's schema ([`super::schema`]) as the scenario's reference is from its own, so
//! that the study file's keys have one source: the declaration the readers take their keys,
//! distributions, defaults and ranges from.

use std::fmt::Write as _;

use serde_json::Value;

use super::design::MAX_POINTS;
use super::monte_carlo::MAX_TRIES;
use super::schema::{distributions, resolve, table, unit_of};
use crate::scenario::schema::NumberRule;

/// The doc text of a schema node on one line.
fn doc(schema: &Value) -> String {
    schema
        .get("description")
        .and_then(Value::as_str)
        .map(|d| d.split_whitespace().collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

/// A key's doc (its own, else its type's) followed by its default and range.
fn meaning(field: &Value) -> String {
    let r = resolve(field);
    let mut d = doc(field);
    if d.is_empty() {
        d = doc(r);
    }
    match NumberRule::of(r).sentence() {
        Some(rule) if d.is_empty() => rule,
        Some(rule) => format!("{d} {rule}"),
        None => d,
    }
}

/// The kind of value a key takes, in words.
fn type_text(field: &Value) -> String {
    let r = resolve(field);
    if let Some(branches) = r.get("anyOf").and_then(Value::as_array) {
        return branches
            .iter()
            .map(type_text)
            .collect::<Vec<_>>()
            .join(" or ");
    }
    if r.get("oneOf").is_some() {
        return "table".into();
    }
    let ty = match r.get("type") {
        Some(Value::String(t)) => t.as_str(),
        Some(Value::Array(ts)) => ts
            .iter()
            .filter_map(Value::as_str)
            .find(|t| *t != "null")
            .unwrap_or(""),
        _ => "",
    };
    match ty {
        "object" => "table".into(),
        "array" => "array".into(),
        "" => "any value".into(),
        t => t.into(),
    }
}

/// The table of the keys of `schema` (a table's): each key's type, whether it is required,
/// its unit and meaning; its varied keys (`additionalProperties`) last, as `"dotted.key"`.
fn key_table(out: &mut String, schema: &Value, extra: Option<(&str, &str, &str)>) {
    let s = resolve(schema);
    let required: Vec<&str> = s
        .get("required")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "| key | type | required | unit | meaning, default and rule |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|");
    let mut row = |k: &str, ty: &str, req: bool, m: &str| {
        let unit = unit_of(m).unwrap_or_default();
        let req = if req { "yes" } else { "no" };
        let m = m.replace('|', "\\|");
        let _ = writeln!(out, "| {k} | {ty} | {req} | {unit} | {m} |");
    };
    if let Some(props) = s.get("properties").and_then(Value::as_object) {
        // Required keys first, then the others (both in the schema's order).
        let mut keys: Vec<&String> = props
            .keys()
            .filter(|k| required.contains(&k.as_str()))
            .collect();
        keys.extend(props.keys().filter(|k| !required.contains(&k.as_str())));
        for k in keys {
            if k == "distribution" {
                continue;
            }
            let v = &props[k];
            row(
                &format!("`{k}`"),
                &type_text(v),
                required.contains(&k.as_str()),
                &meaning(v),
            );
        }
    }
    if let Some(v) = s.get("additionalProperties").filter(|v| v.is_object()) {
        row("`\"dotted.key\"`", &type_text(v), false, &meaning(v));
    }
    if let Some((k, ty, m)) = extra {
        row(k, ty, false, m);
    }
    let _ = writeln!(out);
}

/// The section of the top-level table `name`: its doc and its keys.
fn section(out: &mut String, name: &str, extra: Option<(&str, &str, &str)>) {
    let field = &table("")["properties"][name];
    let _ = writeln!(out, "## `[{name}]`\n\n{}\n", meaning(field));
    let s = resolve(field);
    let own = doc(s);
    if !own.is_empty() && own != doc(field) {
        let _ = writeln!(out, "{own}\n");
    }
    key_table(out, field, extra);
}

/// The Markdown key reference of the study file: the top level, then a table per section
/// (`[set]`, `[grid]`, `[monte_carlo]` and each distribution, `[report]`, `[standards]`),
/// with each key's type, whether it is required, its unit and its doc text (meaning,
/// default, rule).
///
/// `docs/study-reference.md` is this text; a test keeps the two equal.
pub fn key_reference() -> String {
    let mut out = String::new();
    out.push_str("# IceDEM study file reference\n\n");
    out.push_str(
        "<!-- Generated from the declarations of crates/icedem/src/study/schema.rs by \
         `icedem::study::key_reference()`; do not edit by hand. Regenerate with \
         `ICEDEM_BLESS=1 cargo test --workspace --test study_reference`. -->\n\n",
    );
    let _ = write!(
        out,
        "A study file is TOML (docs/study.md: what a study is and the commands). A varied or \
         set key is a scenario key's dotted path, quoted (`\"ice.level.thickness\"`; one \
         element of a list: `\"ice.level.velocity[0]\"`), its values in that key's unit \
         (docs/scenario-reference.md). A study has at most {MAX_POINTS} points. \
         `icedem new study-cylinder-grid` writes a commented template (`study-cone-mc`: a \
         Monte Carlo one), `icedem schema --study` prints the JSON Schema, and `icedem study \
         check` validates every point and reports every problem with its line, the point and \
         the key.\n\n"
    );
    out.push_str("## top level\n\n");
    key_table(&mut out, table(""), None);
    let set_row = "A scenario key, with the value every point takes.";
    section(
        &mut out,
        "set",
        Some(("`\"dotted.key\"`", "any value", set_row)),
    );
    section(&mut out, "grid", None);
    section(&mut out, "monte_carlo", None);
    for d in distributions() {
        let _ = writeln!(
            out,
            "## `[monte_carlo] \"dotted.key\" = {{ distribution = \"{}\", … }}`\n\n{}\n",
            d.name,
            doc(d.schema)
        );
        key_table(&mut out, d.schema, None);
    }
    let _ = writeln!(
        out,
        "A bounded draw is tried at most {MAX_TRIES} times before its bounds are called too \
         narrow.\n"
    );
    section(&mut out, "report", None);
    section(&mut out, "standards", None);
    out
}
