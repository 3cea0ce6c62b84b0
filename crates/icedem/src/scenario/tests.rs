// Rule pinned: a scenario file gives either a fully defaulted Scenario or EVERY problem at
// once, each located at file:line:column with key path, value as written, rule and unit;
// nothing a file contains panics.

use super::templates::{find, parse_template, TEMPLATES};
use super::test_support::{errors, line_of};
use super::*;

fn cone() -> &'static str {
    find("level-cone").unwrap().source
}

#[test]
fn templates_parse_with_expected_values() {
    assert_eq!(TEMPLATES.len(), 13);
    let names: Vec<&str> = TEMPLATES.iter().map(|t| t.name).collect();
    for n in [
        "level-cone",
        "level-cylinder",
        "floes-polygon",
        "floes-circle",
        "floes-rectangle",
        "ridge",
        "floes-waves",
        "jacket",
        "mesh",
        "monopile-vibration",
        "towed-cone",
        "brash-channel",
        "jack-up",
    ] {
        assert!(find(n).is_some() && names.contains(&n), "{n}");
    }
    for t in TEMPLATES {
        parse_template(t.source, t.name).unwrap_or_else(|e| panic!("{}: {e}", t.name));
    }
    let s = parse(cone(), "level-cone.toml").unwrap();
    // β for S = 5 ‰, T = −10 °C by hand: 0.4925263 (SPEC §2.2 says 0.493).
    assert!((s.ice.beta - 0.4925263).abs() < 1e-6);
    assert!((s.ice.brine_volume - 0.0272525).abs() < 1e-9);
    // σb = β·σb,max = 0.4925263·1.745e6 = 859458.4 Pa; τb,max defaults to 2·σb,max.
    assert!((s.element.bond_tensile_strength - 859_458.4).abs() < 1.0);
    assert_eq!(s.element.bond_shear_strength_max, 3.49e6);
    // The failure model defaults (SPEC §2.2b): Mohr–Coulomb with φb = 30° and
    // σcb,max = 10·σb,max, so σcb = 0.4925263·17.45e6 = 8594584 Pa.
    assert_eq!(
        s.element.failure,
        crate::scenario::FailureModel::MohrCoulomb
    );
    assert!((s.element.bond_friction_angle - 30f64.to_radians()).abs() < 1e-15);
    assert_eq!(s.element.bond_compressive_strength_max, 17.45e6);
    assert!((s.element.bond_compressive_strength - 8_594_584.0).abs() < 1.0);
    // Structure friction defaults to element.structure_friction = 0.15.
    assert_eq!(s.structure.friction, 0.15);
    // Bond damping defaults to ζn(0.3): ln 0.3 = −1.2039728; √(9.8696044 + 1.4495505) =
    // √11.3191549 = 3.3644026; ζn = 1.2039728/3.3644026 = 0.3578571.
    assert!((s.element.bond_damping_ratio - 0.3578571).abs() < 1e-6);
    match s.structure.shape {
        Shape::Cone {
            angle,
            direction,
            shaft_height,
            ..
        } => {
            assert!((angle - std::f64::consts::PI / 3.0).abs() < 1e-15);
            assert_eq!(direction, ConeDirection::Upward);
            assert_eq!(shaft_height, 1.0);
        }
        _ => panic!("not a cone"),
    }
    assert_eq!(s.ice.level.as_ref().unwrap().position, [-6.88, -2.0]);
    assert_eq!(s.ice.source, StrengthSource::PhysicalProperties);
    let c = parse(find("level-cylinder").unwrap().source, "c.toml").unwrap();
    assert_eq!(
        c.structure.shape,
        Shape::Cylinder {
            radius: 0.5,
            height: 3.0
        }
    );
    assert_eq!(c.run.duration, 2.0);
    assert!(find("nope").is_none());
}

#[test]
fn three_mistakes_all_reported_with_lines() {
    let src = cone()
        .replace("thickness = 0.25", "thickness = -0.3")
        .replace(
            "restitution = 0.3\n# Particle–structure friction",
            "restitution = 1.5\n# Particle–structure friction",
        )
        .replace("packing = \"cubic\"", "packing = \"cubik\"");
    let d = errors(&src);
    assert_eq!(d.len(), 3, "{d:#?}");
    let find_d = |k: &str| {
        d.iter()
            .find(|x| x.key_path == k)
            .unwrap_or_else(|| panic!("{k}: {d:#?}"))
    };
    let t = find_d("ice.level.thickness");
    assert_eq!(t.line, line_of(&src, "thickness ="));
    assert_eq!(t.column, 13); // "thickness = " is 12 characters
    assert_eq!(t.value.as_deref(), Some("-0.3"));
    assert_eq!(t.unit.as_deref(), Some("m"));
    let text = ScenarioError::Invalid(d.clone()).to_string();
    assert!(
        text.contains("error: ice.level.thickness = -0.3 must be > 0 [m]"),
        "{text}"
    );
    let r = find_d("element.restitution");
    assert_eq!(r.line, line_of(&src, "restitution = 1.5"));
    assert!(r.rule.contains("0.01..=1"), "{}", r.rule);
    let p = find_d("ice.level.packing");
    assert_eq!(p.line, line_of(&src, "packing ="));
    assert!(p.rule.contains("\"cubic\", \"hexagonal\""), "{}", p.rule);
    assert!(
        text.contains(&format!("--> t.toml:{}:13", t.line)),
        "{text}"
    );
}

#[test]
fn unknown_key_named_with_line_and_suggestion() {
    let src = cone().replace(
        "waterline_diameter = 1.5",
        "waterline_diameter = 1.5\nradiuss = 0.5",
    );
    let d = errors(&src);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].key_path, "structure.radiuss");
    assert_eq!(d[0].line, line_of(&src, "radiuss"));
    assert_eq!(d[0].column, 1);
    assert!(d[0]
        .to_string()
        .contains("structure.radiuss is not a known key"));
    let src = cone().replace("angle_deg = 60.0", "angle_dg = 60.0");
    let d = errors(&src);
    assert!(d.iter().any(|x| x.key_path == "structure.angle_dg" && x.rule.contains("`structure.angle_deg`")), "{d:#?}");
    assert!(
        d.iter()
            .any(|x| x.key_path == "structure.angle_deg" && x.rule.contains("missing")),
        "{d:#?}"
    );
}

#[test]
fn unknown_key_does_not_hide_rule_errors() {
    let src = cone()
        .replace("[water]", "[water]\ncolour = \"blue\"")
        .replace("duration = 3.0", "duration = -1.0");
    let d = errors(&src);
    let keys: Vec<&str> = d.iter().map(|x| x.key_path.as_str()).collect();
    assert!(
        keys.contains(&"water.colour") && keys.contains(&"run.duration"),
        "{keys:?}"
    );
}

#[test]
fn syntax_error_is_located() {
    let src = cone().replace("length = 6.0", "length = ");
    let d = errors(&src);
    assert!(!d.is_empty());
    assert_eq!(d[0].line, line_of(&src, "length ="), "{d:#?}");
    assert!(d[0].rule.starts_with("TOML syntax"));
    let d = errors("version = 1\n[ice\n");
    assert_eq!(d[0].line, 2, "{d:#?}");
}

#[test]
fn wrong_types_and_missing_keys() {
    let src = cone()
        .replace("width = 4.0", "width = \"wide\"")
        .replace("seed = 1", "seed = -3")
        .replace("velocity = [1.0, 0.0, 0.0]", "velocity = [1.0, 0.0]")
        .replace("duration = 3.0\n", "");
    let d = errors(&src);
    let rules: Vec<String> = d
        .iter()
        .map(|x| format!("{} {}", x.key_path, x.rule))
        .collect();
    assert!(
        rules
            .iter()
            .any(|r| r.starts_with("ice.level.width must be a number")),
        "{rules:?}"
    );
    assert!(
        rules.iter().any(|r| r.starts_with("run.seed must be ≥ 0")),
        "{rules:?}"
    );
    assert!(
        rules
            .iter()
            .any(|r| r.starts_with("ice.level.velocity must have 3 items")),
        "{rules:?}"
    );
    let missing = d.iter().find(|x| x.key_path == "run.duration").unwrap();
    assert_eq!(missing.line, line_of(&src, "[run]"));
    let d = errors(&cone().replace("kind = \"cone\"", "kind = \"pyramid\""));
    assert!(d[0].rule.contains("\"cylinder\", \"cone\""), "{d:#?}");
}

#[test]
fn cross_field_rules() {
    let both = cone().replace(
        "salinity_ppt = 5.0",
        "salinity_ppt = 5.0\nflexural_strength = 0.6e6",
    );
    assert!(errors(&both)
        .iter()
        .any(|x| x.key_path == "ice.flexural_strength"));
    let neither = cone()
        .replace("temperature_c = -10.0\n", "")
        .replace("salinity_ppt = 5.0\n", "");
    assert!(errors(&neither)
        .iter()
        .any(|x| x.key_path == "ice" && x.rule.contains("either")));
    let thin = cone().replace("thickness = 0.25", "thickness = 0.1");
    let d = errors(&thin);
    assert!(d[0].rule.contains("particle_diameter"), "{d:#?}");
    let shaft = cone().replace("shaft_diameter = 0.6", "shaft_diameter = 1.6");
    assert!(errors(&shaft)
        .iter()
        .any(|x| x.key_path == "structure.shaft_diameter"));
    // (1.5 − 0.6)/2·tan 60° = 0.779 m: a 0.5 m cone does not reach the waterline.
    let short = cone().replace("cone_height = 1.5", "cone_height = 0.5");
    assert!(errors(&short)
        .iter()
        .any(|x| x.key_path == "structure.cone_height"));
    // Lowest point of the cone: 0.779 − 1.5 = −0.721 m; a reference point above it is wrong.
    let high = cone().replace("position = [0.0, 0.0, -1.6]", "position = [0.0, 0.0, -0.5]");
    assert!(errors(&high)
        .iter()
        .any(|x| x.key_path == "structure.position[2]"));
    let out = cone().replace("output_interval = 0.005", "output_interval = 5.0");
    assert!(errors(&out)
        .iter()
        .any(|x| x.key_path == "run.output_interval"));
    let nan = cone()
        .replace("length = 6.0", "length = nan")
        .replace("kb_kn = 1.0", "kb_kn = inf");
    let d = errors(&nan);
    assert_eq!(
        d.iter().filter(|x| x.rule.contains("finite")).count(),
        2,
        "{d:#?}"
    );
    let cold = cone().replace("temperature_c = -10.0", "temperature_c = -25.0");
    let d = errors(&cold);
    assert!(
        d[0].key_path == "ice.temperature_c" && d[0].rule.contains("-22.9"),
        "{d:#?}"
    );
    let version = cone().replace("version = 1", "version = 2");
    assert_eq!(errors(&version)[0].key_path, "version");
}

#[test]
fn strengths_given_instead_of_physical_properties() {
    let src = cone()
        .replace("temperature_c = -10.0\n", "")
        .replace("salinity_ppt = 5.0\n", "flexural_strength = 0.666726e6\n");
    let s = parse(&src, "s.toml").unwrap();
    assert_eq!(s.ice.source, StrengthSource::Strengths);
    // The flexural strength of S = 5 ‰, T = −10 °C, so the brine volume comes back 0.0272525.
    assert!(
        (s.ice.brine_volume - 0.0272525).abs() < 1e-7,
        "{}",
        s.ice.brine_volume
    );
    assert!(s.ice.temperature_c.is_none());
}

#[test]
fn resolved_toml_round_trips() {
    let strengths = cone().replace("temperature_c = -10.0\n", "").replace(
        "salinity_ppt = 5.0\n",
        "flexural_strength = 0.7e6\ncompressive_strength = 3e6\n",
    );
    let minimal = "version = 1\n[ice]\ntemperature_c = -5\nsalinity_ppt = 4\n[ice.level]\nlength = 2\nwidth = 1\nthickness = 0.2\nparticle_diameter = 0.1\nposition = [-3, -0.5]\n[structure]\nkind = \"cone\"\ndirection = \"upward-downward\"\nposition = [0, 0, -3]\nwaterline_diameter = 3\nangle_deg = 47.3\ncone_height = 1\nshaft_diameter = 1\n[run]\nduration = 0.1\ntime_step = 1e-5\n";
    for t in TEMPLATES
        .iter()
        .map(|t| t.source)
        .chain([strengths.as_str(), minimal])
    {
        let s = parse_template(t, "a.toml").unwrap_or_else(|e| panic!("{e}"));
        let text = resolved_toml(&s);
        let back = parse(&text, "resolved.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(s, back, "{text}");
        // Every default is written out (a mesh has no facet count of ours).
        let mesh = matches!(s.structure.shape, Shape::Mesh { .. });
        for k in [
            "bond_damping_ratio",
            "structure_friction",
            "skin",
            "gravity",
            "segments",
            "legs",
        ] {
            assert!(
                text.contains(k) || (mesh && k == "segments"),
                "{k} missing from\n{text}"
            );
        }
        if s.ice.level.is_some() {
            assert!(text.contains("kb_kn"), "kb_kn missing from\n{text}");
        }
    }
}

#[test]
fn load_names_missing_file() {
    let e = load(std::path::Path::new("/nonexistent/dir/x.toml")).unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/dir/x.toml"));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("level_ice.toml");
    std::fs::write(&p, cone().replace("thickness = 0.25", "thickness = -0.3")).unwrap();
    let e = load(&p).unwrap_err();
    assert!(e.to_string().contains("level_ice.toml:"), "{e}");
}

/// Cheap deterministic generator (xorshift) so the garbage cases are reproducible.
fn xorshift(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

#[test]
fn garbage_and_truncations_never_panic() {
    for t in TEMPLATES {
        let src = t.source;
        // Every truncation at a char boundary.
        for cut in (0..src.len())
            .filter(|i| src.is_char_boundary(*i))
            .step_by(7)
        {
            let _ = parse(&src[..cut], "cut.toml");
        }
        // Random byte-level mutations (kept valid UTF-8 by using ASCII replacements).
        let alphabet = b"=[]{}\",.-+0123456789eE_ \n#abcxyz'\\:tfinan";
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..400 {
            let mut bytes = src.as_bytes().to_vec();
            for _ in 0..(1 + xorshift(&mut state) % 6) {
                let i = (xorshift(&mut state) as usize) % bytes.len();
                if bytes[i].is_ascii() {
                    bytes[i] = alphabet[(xorshift(&mut state) as usize) % alphabet.len()];
                }
            }
            if let Ok(s) = String::from_utf8(bytes) {
                if let Ok(sc) = parse_template(&s, "m.toml") {
                    let _ = resolved_toml(&sc);
                }
            }
        }
    }
    for g in [
        "",
        "\u{0}",
        "[[ice]]\n",
        "ice = 3",
        "version = 99999999999999999999",
        "x = 1e400",
        "version = 1\n[structure]\nkind = 3",
        "version = 1.5\n[ice.level]\nposition = [[1]]",
        "[run]\nduration = 1979-05-27T07:32:00Z",
        "a.b.c.d = [1, [2, {x = 3}]]",
    ] {
        assert!(parse(g, "g.toml").is_err(), "{g:?}");
    }
}

proptest::proptest! {
    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,200}") {
        let _ = parse(&s, "p.toml");
    }

    #[test]
    fn arbitrary_numbers_in_template_never_panic(x in proptest::num::f64::ANY, key in 0usize..6) {
        let keys = ["thickness = 0.25", "angle_deg = 60.0", "restitution = 0.3\n# Particle–structure friction",
                    "duration = 3.0", "temperature_c = -10.0", "cone_height = 1.5"];
        let k = keys[key];
        let name = k.split(" = ").next().unwrap_or("");
        let rest = k.split_once('\n').map(|(_, r)| format!("\n{r}")).unwrap_or_default();
        let text = format!("{x:?}").replace("NaN", "nan");
        let src = cone().replace(k, &format!("{name} = {text}{rest}"));
        if let Ok(s) = parse(&src, "p.toml") {
            let back = parse(&resolved_toml(&s), "r.toml");
            proptest::prop_assert!(back.is_ok());
        }
    }
}

#[test]
fn failure_model_keys_are_checked_with_their_lines() {
    use super::test_support::{at, edit, ok, template};
    let src = template("level-cone");
    // "seed" is accepted and keeps its name.
    let s = ok(&edit(
        src,
        "failure = \"mohr-coulomb\"",
        "failure = \"seed\"",
    ));
    assert_eq!(s.element.failure, FailureModel::Seed);
    // An unknown model is a structural error naming the key.
    let bad = edit(src, "failure = \"mohr-coulomb\"", "failure = \"crushing\"");
    let d = errors(&bad);
    assert!(d.iter().any(|x| x.key_path == "element.failure"), "{d:#?}");
    // Out-of-range friction angle and compressive strength, both reported with their lines.
    let bad = edit(
        src,
        "failure = \"mohr-coulomb\"",
        "failure = \"mohr-coulomb\"\nbond_friction_angle_deg = 75.0\nbond_compressive_strength_max = -1.0",
    );
    let d = errors(&bad);
    let phi = at(&d, "element.bond_friction_angle_deg");
    assert!(phi.rule.contains("0..=60"), "{}", phi.rule);
    assert_eq!(phi.line, line_of(&bad, "bond_friction_angle_deg"));
    let scb = at(&d, "element.bond_compressive_strength_max");
    assert_eq!(scb.line, line_of(&bad, "bond_compressive_strength_max"));
    // A negative start-up time.
    let bad = edit(
        template("level-cylinder"),
        "ramp_time = 0.2",
        "ramp_time = -0.1",
    );
    let d = errors(&bad);
    assert_eq!(
        at(&d, "ice.level.ramp_time").line,
        line_of(&bad, "ramp_time")
    );
    // The irregular packing parses.
    let s = ok(&edit(src, "packing = \"cubic\"", "packing = \"irregular\""));
    assert_eq!(s.ice.level.as_ref().unwrap().packing, Packing::Irregular);
}
