//! Rule pinned: docs/study-reference.md equals `icedem::study::key_reference()`, and the study
//! file's schema and reference carry every key of the study file with its type, unit,
//! default and range. (An integration test, so that correcting it rebuilds no library.)

use serde_json::Value;

#[test]
fn schema_and_reference_hold_every_key() {
    let v: Value = serde_json::from_str(&icedem::study::json_schema()).unwrap();
    assert_eq!(v["title"], "IceDEM study file");
    let keys: Vec<&String> = v["properties"].as_object().unwrap().keys().collect();
    assert_eq!(
        keys,
        [
            "base",
            "grid",
            "monte_carlo",
            "report",
            "set",
            "standards",
            "title",
            "version"
        ]
    );
    assert_eq!(v["required"], serde_json::json!(["base"]));
    assert_eq!(
        icedem::study::schema::distribution_names(),
        [
            "normal",
            "lognormal",
            "uniform",
            "truncated-normal",
            "weibull"
        ]
    );
    let r = icedem::study::key_reference();
    for row in [
        "| `base` | string or table | yes |  |",
        "| `set` | table | no |  |",
        "| `samples` | integer | yes | - | Points drawn [-]. Must lie in 1..=1e5. |",
        "| `exceedance_probability` | number | no | - |",
        "Default 0.01; must be > 0 and < 1.",
        "| `cr` | number | no | Pa |",
        "Default 1.8e6; must be > 0.",
        "| `zip` | boolean | no | - |",
        "| `std` | number | yes | the key's unit |",
        "| `\"dotted.key\"` | array | no |",
        "## `[monte_carlo] \"dotted.key\" = { distribution = \"weibull\", … }`",
    ] {
        assert!(r.contains(row), "{row} missing from:\n{r}");
    }
}

#[test]
fn committed_reference_is_up_to_date() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/study-reference.md");
    let fresh = icedem::study::key_reference();
    if std::env::var_os("ICEDEM_BLESS").is_some() {
        std::fs::write(path, &fresh).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == fresh,
        "docs/study-reference.md is out of date with the declarations of study/schema.rs; \
         regenerate it with: ICEDEM_BLESS=1 cargo test --workspace --test study_reference"
    );
}
