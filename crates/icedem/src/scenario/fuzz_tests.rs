// Rule pinned: nothing a scenario file can contain makes the parser, the validator, the
// estimate or the builder panic (SPEC §4): the shipped templates mutated key by key (numbers
// at extremes or nudged, NaN and infinities, wrong types, deleted and unknown keys, huge strings,
// truncated text) give either a scenario or located errors, an estimate or an error, and —
// when the estimate is small — a model within the estimate, or an error.
//
// Cases: PROPTEST_CASES (default [`DEFAULT_CASES`]); seed: FUZZ_SEED (default fixed, so a
// failure reproduces); FUZZ_VERBOSE prints each rejection's first diagnostic. A longer
// campaign (about 7 ms a case in release on one core; it prints its outcome counts, its
// findings with the lines they changed, and its slowest case):
//     PROPTEST_CASES=5000 FUZZ_SEED=7 cargo test --release -p icedem --lib fuzz -- --nocapture

use super::templates::{parse_template, TEMPLATES};
use super::ScenarioError;
use crate::assemble::{self, BuildError};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use toml::{Table, Value};

/// Cases of the default (test-suite) run: a few seconds in a debug build.
const DEFAULT_CASES: u32 = 256;
/// Largest estimate that is built [-]: larger models take long in a debug build and are only
/// counted (the estimate is what must never allocate).
const BUILD_LIMIT: f64 = 200_000.0;
/// Longest string a mutation writes [characters].
const HUGE_STRING: usize = 100_000;
/// A case taking longer than this is reported as a finding (a hang in disguise).
const SLOW_CASE: Duration = Duration::from_secs(10);

/// Numbers a mutation writes: zero, signs, the smallest and largest floats, non-finite values.
const EXTREMES: [f64; 20] = [
    0.0,
    -0.0,
    -1.0,
    1e-300,
    5e-324,
    1e-30,
    1e-6,
    1e-3,
    0.5,
    2.0,
    1e4,
    1e9,
    1e12,
    1e308,
    -1e308,
    f64::MAX,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
];
/// Factors applied to a number in place.
const SCALES: [f64; 8] = [1e-9, 1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, 1e9];
/// Moderate factors: most scaled values stay valid, so several of them together explore
/// combinations the validator lets through (ice against the structure, jammed floe fields,
/// time steps at the stability limit).
const NUDGES: [f64; 6] = [0.3, 0.5, 0.8, 1.25, 2.0, 3.0];
/// Integers a mutation writes.
const INTEGERS: [i64; 8] = [0, -1, 1, 3, 1 << 32, 1 << 53, i64::MAX, i64::MIN];

/// One step into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every value's path in `v` (tables and arrays too, then their members).
fn paths(v: &Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            for (k, child) in t {
                prefix.push(Seg::Key(k.clone()));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                prefix.push(Seg::Index(i));
                out.push(prefix.clone());
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    match path.split_first() {
        None => Some(v),
        Some((Seg::Key(k), rest)) => get_mut(v.as_table_mut()?.get_mut(k)?, rest),
        Some((Seg::Index(i), rest)) => get_mut(v.as_array_mut()?.get_mut(*i)?, rest),
    }
}

/// One mutation: what to do, at which path (an index into the document's paths), with which
/// choice among the kind's values.
#[derive(Debug, Clone)]
struct Mutation {
    path: usize,
    kind: u8,
    choice: usize,
}

/// Applies `m` to `doc` (a path index taken modulo the paths there are).
fn mutate(doc: &mut Value, m: &Mutation) {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    // Values are replaced at the leaves (a table replaced by a number only tests the schema
    // walk); keys are deleted or added anywhere.
    if m.kind != 5 && m.kind != 6 {
        all.retain(|p| !matches!(get_mut(doc, p), Some(Value::Table(_))));
    }
    if all.is_empty() {
        return;
    }
    let path = &all[m.path % all.len()];
    let extreme = Value::Float(EXTREMES[m.choice % EXTREMES.len()]);
    if m.kind == 5 || m.kind == 6 {
        // Delete the key (or array member), or add an unknown sibling.
        let (last, parent) = path.split_last().expect("paths are non-empty");
        let Some(parent) = get_mut(doc, parent) else {
            return;
        };
        match (parent, last) {
            (Value::Table(t), Seg::Key(k)) if m.kind == 5 => {
                t.remove(k);
            }
            (Value::Table(t), _) => {
                t.insert(format!("bogus_{}", m.choice % 3), Value::Integer(1));
            }
            (Value::Array(a), Seg::Index(i)) if m.kind == 5 => {
                a.remove(*i);
            }
            (Value::Array(a), _) => a.push(extreme),
            _ => {}
        }
        return;
    }
    let Some(v) = get_mut(doc, path) else { return };
    *v = match m.kind {
        0 => extreme,
        1 => match v {
            Value::Float(x) => Value::Float(*x * SCALES[m.choice % SCALES.len()]),
            Value::Integer(i) => Value::Float(*i as f64 * SCALES[m.choice % SCALES.len()]),
            _ => extreme,
        },
        2 => Value::Integer(INTEGERS[m.choice % INTEGERS.len()]),
        8 => match &*v {
            Value::Float(x) => Value::Float(*x * NUDGES[m.choice % NUDGES.len()]),
            Value::Integer(i) => {
                Value::Integer((*i as f64 * NUDGES[m.choice % NUDGES.len()]).round() as i64)
            }
            other => other.clone(),
        },
        3 => Value::String(match m.choice % 7 {
            0 => String::new(),
            1 => "nan".into(),
            2 => "NaN".into(),
            3 => "inf".into(),
            4 => "1e9".into(),
            5 => "x".repeat(HUGE_STRING),
            _ => "\u{0}\u{feff}é".into(),
        }),
        4 => match m.choice % 5 {
            0 => Value::Boolean(true),
            1 => Value::Array(Vec::new()),
            2 => Value::Array(vec![extreme.clone(); 5]),
            3 => Value::Table(Table::new()),
            _ => Value::Array(vec![Value::String("a".into())]),
        },
        // Arrays change length; anything else gets an extreme.
        _ => match v {
            Value::Array(a) if !a.is_empty() => {
                let mut a = a.clone();
                if m.choice % 2 == 0 {
                    a.truncate(m.choice % a.len());
                } else {
                    a.push(a[0].clone());
                }
                Value::Array(a)
            }
            _ => extreme,
        },
    };
}

/// A fuzz input: a template, mutations of its document, and perhaps a cut or stray
/// character in its text.
#[derive(Debug, Clone)]
struct Input {
    template: usize,
    mutations: Vec<Mutation>,
    text_edit: Option<(usize, u8)>,
}

fn input() -> impl Strategy<Value = Input> {
    // Scaling keeps most values valid but extreme, so it gets the most weight: those inputs
    // reach the estimate and the builder; the other kinds mostly test the validator.
    const KINDS: [u8; 22] = [
        1, 1, 1, 1, 1, 1, 0, 0, 0, 2, 3, 4, 5, 6, 7, 7, 8, 8, 8, 8, 8, 8,
    ];
    let mutation = (
        any::<usize>(),
        proptest::sample::select(&KINDS[..]),
        any::<usize>(),
    )
        .prop_map(|(path, kind, choice)| Mutation { path, kind, choice });
    (
        0..TEMPLATES.len(),
        proptest::collection::vec(mutation, 1..=4),
        proptest::option::weighted(0.05, (any::<usize>(), any::<u8>())),
    )
        .prop_map(|(template, mutations, text_edit)| Input {
            template,
            mutations,
            text_edit,
        })
}

/// The scenario text of an input.
fn source(input: &Input) -> String {
    let t = &TEMPLATES[input.template];
    let mut doc = Value::Table(toml::from_str::<Table>(t.source).expect("templates parse"));
    for m in &input.mutations {
        mutate(&mut doc, m);
    }
    let mut text = toml::to_string(&doc).unwrap_or_default();
    if let Some((at, byte)) = input.text_edit {
        let mut at = at % (text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        if byte % 2 == 0 {
            text.truncate(at);
        } else {
            text.insert(at, ['[', ']', '=', '"', '\n', '#'][byte as usize % 6]);
        }
    }
    text
}

/// The lines of an input's text that differ from its template's (as the mutator writes it),
/// for a finding's report: `-removed` and `+added`, each cut to 200 characters.
fn changes(input: &Input, text: &str) -> String {
    let unmutated = source(&Input {
        mutations: Vec::new(),
        text_edit: None,
        ..input.clone()
    });
    let cut = |l: &str| l.chars().take(200).collect::<String>();
    let before: Vec<&str> = unmutated.lines().collect();
    let after: Vec<&str> = text.lines().collect();
    let mut out: Vec<String> = before
        .iter()
        .filter(|l| !after.contains(l))
        .map(|l| format!("-{}", cut(l)))
        .collect();
    out.extend(
        after
            .iter()
            .filter(|l| !before.contains(l))
            .map(|l| format!("+{}", cut(l))),
    );
    out.join(" | ")
}

/// How one input ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    /// The parser or validator rejected it with located errors.
    Invalid,
    /// Valid, but the estimate refused it (no ice, geometry errors of floes or ridges).
    EstimateError,
    /// Valid, but past the engine's indices or the memory limit (not built).
    TooLarge,
    /// Valid and within the limits but larger than [`BUILD_LIMIT`] (not built).
    NotBuilt,
    /// Built into a model within its estimate.
    Built,
    /// Valid, but the builder refused it (overlap with the structure, time step, mesh file).
    BuildError,
}

/// Runs one scenario text through parse → validate → estimate → build; an `Err` is a broken
/// rule (an unlocated error, a model larger than its estimate).
fn pipeline(name: &str, text: &str) -> Result<Outcome, String> {
    let s = match parse_template(text, name) {
        Ok(s) => s,
        Err(ScenarioError::Invalid(diags)) => {
            if diags.is_empty() {
                return Err("rejected without a diagnostic".into());
            }
            for d in &diags {
                if d.file != name || d.line == 0 || d.column == 0 || d.rule.trim().is_empty() {
                    return Err(format!("an unlocated diagnostic: {d:?}"));
                }
            }
            if std::env::var_os("FUZZ_VERBOSE").is_some() {
                println!("invalid: {}", diags[0]);
            }
            return Ok(Outcome::Invalid);
        }
        Err(e) => return Err(format!("not a diagnostic: {e}")),
    };
    let est = match assemble::estimate(&s) {
        Ok(est) => est,
        Err(e) if e.to_string().trim().is_empty() => return Err("an empty error".into()),
        Err(_) => return Ok(Outcome::EstimateError),
    };
    let limit = crate::model::memory::limit();
    if est.check(limit).is_err() {
        return Ok(Outcome::TooLarge);
    }
    if !assemble::at_most(est.particles, BUILD_LIMIT) {
        return Ok(Outcome::NotBuilt);
    }
    match assemble::build(&s) {
        Ok(m) => {
            if m.particles.len() as f64 > est.particles || m.bonds.len() as f64 > est.bonds {
                return Err(format!(
                    "built {} particles, {} bonds beyond the estimate {est:?}",
                    m.particles.len(),
                    m.bonds.len()
                ));
            }
            Ok(Outcome::Built)
        }
        Err(BuildError::TooManyParticles { .. } | BuildError::TooMuchMemory { .. }) => {
            Err("build refused what the estimate let through".into())
        }
        Err(e) if e.to_string().trim().is_empty() => Err("an empty error".into()),
        Err(_) => Ok(Outcome::BuildError),
    }
}

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn mutated_templates_never_panic() {
    let cases: u32 = env_or("PROPTEST_CASES", DEFAULT_CASES);
    let seed: u64 = env_or("FUZZ_SEED", 20261215);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &bytes),
    );
    // Every outcome is counted, and every finding kept with its input, so a campaign reports
    // all it found rather than the first.
    let counts = Mutex::new(std::collections::BTreeMap::<String, usize>::new());
    let findings = Mutex::new(Vec::<String>::new());
    // The slowest case and what it changed: a hang in the making shows here first.
    let slowest = Mutex::new((Duration::ZERO, String::new()));
    let started = Instant::now();
    let result = runner.run(&input(), |input| {
        let name = format!("{}.toml", TEMPLATES[input.template].name);
        let text = source(&input);
        let t0 = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| pipeline(&name, &text)));
        let elapsed = t0.elapsed();
        {
            let mut slow = slowest.lock().unwrap();
            if elapsed > slow.0 {
                *slow = (elapsed, format!("{name}: {}", changes(&input, &text)));
            }
        }
        let label = match &outcome {
            Ok(Ok(o)) => format!("{o:?}"),
            Ok(Err(_)) => "rule broken".into(),
            Err(_) => "panic".into(),
        };
        *counts.lock().unwrap().entry(label).or_default() += 1;
        let problem = match outcome {
            Ok(Ok(_)) if elapsed > SLOW_CASE => Some(format!("slow: {elapsed:.1?}")),
            Ok(Ok(_)) => None,
            Ok(Err(rule)) => Some(rule),
            Err(panic) => Some(format!(
                "panic: {}",
                panic
                    .downcast_ref::<String>()
                    .map(String::as_str)
                    .or_else(|| panic.downcast_ref::<&str>().copied())
                    .unwrap_or("(no message)")
            )),
        };
        if let Some(p) = problem {
            findings
                .lock()
                .unwrap()
                .push(format!("{p}\n  {name}: {}", changes(&input, &text)));
        }
        Ok(())
    });
    let counts = counts.into_inner().unwrap();
    let findings = findings.into_inner().unwrap();
    let (slow, slow_input) = slowest.into_inner().unwrap();
    println!(
        "fuzz: {cases} cases (seed {seed}) in {:.1?}: {counts:?}; {} findings; slowest {slow:.1?}: {}",
        started.elapsed(),
        findings.len(),
        slow_input.chars().take(300).collect::<String>()
    );
    assert!(result.is_ok(), "{result:?}");
    for f in &findings {
        println!("finding: {f}");
    }
    assert!(
        findings.is_empty(),
        "{} findings, the first:\n{}",
        findings.len(),
        findings[0]
    );
}

// ---------------------------------------------------------------------------------------
// Regressions: inputs that once panicked or allocated until the process died, each refused
// now before anything is built.

/// The template `name` with each dotted key set to its TOML value, as text.
fn edited(name: &str, edits: &[(&str, &str)]) -> String {
    let t = super::templates::find(name).expect("template");
    let mut doc = toml::from_str::<Table>(t.source).expect("template parses");
    for (key, value) in edits {
        let mut table = &mut doc;
        let parts: Vec<&str> = key.split('.').collect();
        for p in &parts[..parts.len() - 1] {
            table = table[*p].as_table_mut().expect("a table");
        }
        let v: Table = toml::from_str(&format!("v = {value}")).expect("a TOML value");
        table.insert(parts[parts.len() - 1].to_string(), v["v"].clone());
    }
    toml::to_string(&doc).expect("serialises")
}

/// [`edited`], parsed; the edits must be valid.
fn with(name: &str, edits: &[(&str, &str)]) -> super::Scenario {
    parse_template(&edited(name, edits), name).expect("valid")
}

/// The validator's diagnostics for [`edited`], which must be invalid.
fn rejected(name: &str, edits: &[(&str, &str)]) -> Vec<super::Diagnostic> {
    match parse_template(&edited(name, edits), name) {
        Err(ScenarioError::Invalid(d)) => d,
        other => panic!("{name} {edits:?} not rejected: {other:?}"),
    }
}

/// The scenario is refused as too large for the engine's indices, by the estimate and by the
/// builder, before anything is built.
fn refused(s: &super::Scenario) -> String {
    let est = assemble::estimate(s).expect("an estimate");
    let ample = crate::model::memory::Limit {
        bytes: f64::MAX,
        source: crate::model::memory::LimitSource::Flag,
    };
    let e = est.check(ample).expect_err("too many particles");
    assert!(matches!(e, BuildError::TooManyParticles { .. }), "{e}");
    assert!(matches!(
        assemble::build(s),
        Err(BuildError::TooManyParticles { .. })
    ));
    e.to_string()
}

#[test]
fn level_ice_a_billion_metres_long_wide_or_thick_is_refused() {
    for key in ["length", "width", "thickness"] {
        // The validator refuses it beyond the domain, with the key and its line ...
        let path = format!("ice.level.{key}");
        let diags = rejected("level-cylinder", &[(&path, "1e9")]);
        assert!(
            diags.iter().any(|d| d.key_path == path && d.line > 0),
            "{diags:?}"
        );
        // ... and a scenario made in code, past the validator, is refused by its count.
        let mut s = with("level-cylinder", &[]);
        let level = s.ice.level.as_mut().unwrap();
        match key {
            "length" => level.length = 1e9,
            "width" => level.width = 1e9,
            _ => level.thickness = 1e9,
        }
        let e = refused(&s);
        assert!(
            e.starts_with("ice.level.particle_diameter = 0.125 [m] gives "),
            "{e}"
        );
    }
}

#[test]
fn level_ice_of_1e_300_m_particles_is_refused() {
    let e = refused(&with(
        "level-cylinder",
        &[("ice.level.particle_diameter", "1e-300")],
    ));
    assert!(
        e.starts_with("ice.level.particle_diameter = 1e-300 [m] gives 2.4e60 particles"),
        "{e}"
    );
}

#[test]
fn a_kilometre_sheet_of_micrometre_particles_is_refused() {
    refused(&with(
        "level-cone",
        &[
            ("ice.level.length", "1000.0"),
            ("ice.level.width", "1000.0"),
            ("ice.level.particle_diameter", "1e-6"),
        ],
    ));
}

#[test]
fn floes_a_billion_metres_thick_are_refused() {
    refused(&with(
        "floes-circle",
        &[("ice.floes.thickness_mean", "1e9")],
    ));
}

#[test]
fn circle_floes_of_millimetre_or_1e_30_m_particles_are_refused() {
    // 1e-30 m once panicked with "capacity overflow" in the single-column fill.
    for d in ["1e-3", "1e-30"] {
        refused(&with("floes-circle", &[("ice.floes.particle_diameter", d)]));
    }
}

#[test]
fn a_300_m_sheet_is_estimated_without_building_it() {
    let s = with(
        "level-cylinder",
        &[("ice.level.length", "300.0"), ("ice.level.width", "300.0")],
    );
    let t0 = Instant::now();
    let est = assemble::estimate(&s).unwrap();
    // Counting 11.5 M particles takes no time: nothing is laid out.
    assert!(t0.elapsed() < Duration::from_millis(100));
    assert_eq!(est.particles, 11_520_000.0);
    let small = crate::model::memory::Limit {
        bytes: 1e9,
        source: crate::model::memory::LimitSource::Available,
    };
    let e = est.check(small).unwrap_err().to_string();
    assert!(e.contains("but this machine has 1.0 GB free"), "{e}");
}

#[test]
fn unmutated_templates_survive_the_round_trip_and_build() {
    // The harness is honest only if its starting points are valid models.
    for (k, t) in TEMPLATES.iter().enumerate() {
        let input = Input {
            template: k,
            mutations: Vec::new(),
            text_edit: None,
        };
        let name = format!("{}.toml", t.name);
        let outcome = pipeline(&name, &source(&input));
        assert_eq!(outcome, Ok(Outcome::Built), "{}", t.name);
    }
}

#[test]
fn ice_far_from_the_origin_is_refused_not_bonded_all_to_all() {
    // Found by the fuzz campaign: at y = 9.2e18 m the lattice rounds to a few points and
    // every particle bonded to every other (193,024 bonds for 3,072 particles). The
    // validator's domain limit refuses such a file now; a scenario made in code (or fine
    // particles within the domain) meets the builder's own limit in particle diameters.
    for (name, key) in [
        ("level-cone", "ice.level.position"),
        ("floes-waves", "ice.floes.position"),
    ] {
        let diags = rejected(name, &[(key, "[-6.85, 9223372036854775807.0]")]);
        assert!(
            diags.iter().any(|d| d.key_path.starts_with(key)),
            "{diags:?}"
        );
        let mut s = with(name, &[]);
        let far = [-6.85, 9.223372036854776e18];
        if let Some(l) = s.ice.level.as_mut() {
            l.position = far;
        }
        if let Some(f) = s.ice.floes.as_mut() {
            f.position = far;
        }
        let e = assemble::estimate(&s).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("{key} = [-6.85, 9.223372036854776e18] [m] lies too far from the origin for particles of ")),
            "{e}"
        );
        assert!(
            e.contains("the ice must lie within 10000000 particle diameters"),
            "{e}"
        );
        assert!(matches!(
            assemble::build(&s),
            Err(BuildError::TooFarOut { .. })
        ));
    }
}

#[test]
fn a_calibration_specimen_of_h_over_d_1e9_is_refused() {
    // `icedem calibrate --thickness-ratio 1e9` once built a 6e27-particle beam; the flag has
    // a range now, and the specimen builder refuses by its count for every other caller.
    use crate::calibrate::{default_scenario, specimen::block, CalibrateError, Micro};
    let m = Micro::from_scenario(&default_scenario().unwrap()).unwrap();
    let h = 1e9 * m.particle_diameter;
    let e = block(&m, 6.0 * h, h, h, 0.0, 1).unwrap_err();
    assert!(
        matches!(e, CalibrateError::SpecimenTooLarge { limit: None, .. }),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with("the specimen of h/d = 1000000000 ("),
        "{e}"
    );
}
