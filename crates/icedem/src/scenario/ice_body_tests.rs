// Rule pinned: floe fields, ridges and waves are read into their validated types with every
// default filled in, every broken rule of theirs is reported at once at its line with its key
// path, and their resolved TOML reads back to the same scenario.

use super::templates::TEMPLATES;
use super::test_support::{at, edit, errors, line_of, ok, template};
use super::*;

/// 1-based line of the first line starting with `prefix` after the line starting with `after`.
fn line_after(src: &str, after: &str, prefix: &str) -> usize {
    let start = line_of(src, after);
    src.lines()
        .enumerate()
        .skip(start)
        .find(|(_, l)| l.trim_start().starts_with(prefix))
        .map(|(i, _)| i + 1)
        .unwrap_or_else(|| panic!("no {prefix:?} after {after:?}"))
}

/// `src` without the table `[header]` (from its header to the next table or separator).
fn without_table(src: &str, header: &str) -> String {
    let start = src.find(&format!("\n{header}\n")).expect("table") + 1;
    let rest = &src[start + header.len()..];
    let end = rest
        .find("\n[")
        .into_iter()
        .chain(rest.find("\n# ---"))
        .min()
        .map_or(src.len(), |e| start + header.len() + e + 1);
    format!("{}{}", &src[..start], &src[end..])
}

/// Radius of the structure's widest point [m].
fn widest_radius(s: &Scenario) -> f64 {
    match s.structure.shape {
        Shape::Mesh { .. } | Shape::Composite { .. } => f64::NAN,
        Shape::Cylinder { radius, .. } => radius,
        Shape::Cone {
            waterline_diameter,
            angle,
            cone_height,
            shaft_diameter,
            direction,
            ..
        } => {
            // Upward cone: the wide end lies cone_height − reach below the waterline.
            let reach = 0.5 * (waterline_diameter - shaft_diameter) * angle.tan();
            assert_eq!(direction, ConeDirection::Upward);
            0.5 * waterline_diameter + (cone_height - reach) / angle.tan()
        }
    }
}

#[test]
fn new_templates_give_the_bodies_they_describe() {
    // Polygon floes: 16 m × 8 m at C = 0.6, 2.5 m cells, 0.25 m thick, d = 0.125 m.
    let s = ok(template("floes-polygon"));
    assert!(s.ice.level.is_none() && s.ice.ridge.is_none());
    let f = s.ice.floes.as_ref().unwrap();
    assert_eq!((f.length, f.width, f.concentration), (16.0, 8.0, 0.6));
    assert_eq!(f.particle_diameter, 0.125);
    assert_eq!(f.packing, Packing::Cubic);
    assert_eq!(
        f.shapes,
        FloeShapes::Polygon {
            average_size: 2.5,
            thickness: 0.25
        }
    );
    // Leading edge about 0.3 m from the cone's widest radius, 1.1691 m (0.75 + 0.7206/tan 60°),
    // drifting towards +x.
    let gap = -(f.position[0] + f.length) - widest_radius(&s);
    assert!((0.25..0.45).contains(&gap), "gap {gap}");
    assert!(
        f.velocity.x >= 0.5 && f.velocity.x <= 1.0,
        "{:?}",
        f.velocity
    );

    let c = ok(template("floes-circle"));
    let f = c.ice.floes.as_ref().unwrap();
    assert_eq!(f.concentration, 0.45);
    assert_eq!(
        f.shapes,
        FloeShapes::Circle {
            diameter: Normal {
                mean: 2.0,
                variance: 0.25
            },
            thickness: Normal {
                mean: 0.25,
                variance: 0.0016
            }
        }
    );
    let gap = -(f.position[0] + f.length) - widest_radius(&c);
    assert!((0.25..0.45).contains(&gap), "gap {gap}");

    let r = ok(template("floes-rectangle"));
    match r.ice.floes.as_ref().unwrap().shapes {
        FloeShapes::Rectangle {
            length,
            aspect_ratio,
            thickness,
        } => {
            assert_eq!(length.mean, 2.5);
            assert_eq!(aspect_ratio, 0.6);
            assert_eq!(thickness.mean, 0.25);
        }
        other => panic!("{other:?}"),
    }

    // Ridge embedded in level ice: it takes the sheet's velocity, angles come in radians and
    // the consolidated layer defaults to the ice's compressive strength.
    let s = ok(template("ridge"));
    let l = s.ice.level.as_ref().unwrap();
    let g = s.ice.ridge.as_ref().unwrap();
    assert_eq!((l.length, l.width, l.kb_kn), (10.0, 6.0, 1.0));
    assert_eq!(g.position[0], -4.65);
    assert_eq!(g.length, l.width);
    assert_eq!(g.velocity, l.velocity);
    assert_eq!(l.velocity.x, 0.5);
    assert!((g.keel_angle - 30f64.to_radians()).abs() < 1e-15);
    assert!((g.sail_angle - 25f64.to_radians()).abs() < 1e-15);
    assert!((g.rubble_friction_angle - 35f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (g.rubble_cohesion, g.rubble_porosity, g.keel_depth),
        (5e3, 0.3, 2.2)
    );
    assert_eq!(
        g.consolidated_compressive_strength,
        s.ice.compressive_strength
    );
    assert_eq!(
        s.structure.shape,
        Shape::Cylinder {
            radius: 0.6,
            height: 5.0
        }
    );
    let gap = -(l.position[0] + l.length) - widest_radius(&s);
    assert!((0.25..0.45).contains(&gap), "gap {gap}");

    // Floes in waves: λ = 20 m, H = 0.4 m, d = 20 m; T by hand: k = 2π/20 = 0.3141593,
    // tanh(6.283185) = 0.9999930, 1 + (0.0628319)² = 1.0039478, ω² = 9.80665·0.3141593·
    // 0.9999930·1.0039478 = 3.0929497, ω = 1.7586784, T = 2π/ω = 3.5726505 s.
    let w = ok(template("floes-waves"));
    let wave = w.water.wave.unwrap();
    assert_eq!((wave.length, wave.height, wave.depth), (20.0, 0.4, 20.0));
    assert!(!wave.period_given);
    assert!((wave.period - 3.5726505).abs() < 1e-6, "{}", wave.period);
    assert_eq!(wave.direction, 0.0);
    let f = w.ice.floes.as_ref().unwrap();
    assert_eq!(f.concentration, 0.3);
    // No contact in the first second: the gap exceeds one second of drift plus the wave's
    // orbital excursion H/2 (deep water).
    let gap = -(f.position[0] + f.length) - widest_radius(&w);
    assert!(gap > f.velocity.x * 1.0 + 0.5 * wave.height, "gap {gap}");

    for t in TEMPLATES {
        let s = ok(t.source);
        assert!((2.0..=3.0).contains(&s.run.duration), "{}", t.name);
        assert_eq!(s.ice.density, 900.0, "{}", t.name);
        assert_eq!(
            (s.ice.temperature_c, s.ice.salinity_ppt),
            (Some(-10.0), Some(5.0)),
            "{}",
            t.name
        );
    }
}

#[test]
fn floe_rules_all_reported_with_lines() {
    let src = template("floes-polygon");
    let src = edit(src, "length = 16.0", "length = -16.0");
    let src = edit(&src, "concentration = 0.6", "concentration = 1.2");
    let src = edit(&src, "average_size = 2.5", "average_size = 0.1");
    let src = edit(&src, "thickness = 0.25\n", "thickness = 0.05\n");
    let src = edit(
        &src,
        "velocity = [1.0, 0.0, 0.0]",
        "velocity = [nan, 0.0, 0.0]",
    );
    let d = errors(&src);
    assert_eq!(d.len(), 5, "{d:#?}");
    let e = at(&d, "ice.floes.length");
    assert_eq!(e.line, line_after(&src, "[ice.floes]", "length ="));
    assert_eq!(e.column, 10);
    assert_eq!(e.rule, "must be > 0");
    assert_eq!(e.unit.as_deref(), Some("m"));
    let e = at(&d, "ice.floes.concentration");
    assert_eq!(e.line, line_of(&src, "concentration ="));
    assert!(e.rule.contains("0 < C ≤ 1"), "{}", e.rule);
    let e = at(&d, "ice.floes.average_size");
    assert_eq!(e.line, line_of(&src, "average_size ="));
    assert!(
        e.rule.contains("> ice.floes.particle_diameter = 0.125"),
        "{}",
        e.rule
    );
    let e = at(&d, "ice.floes.thickness");
    assert_eq!(e.line, line_after(&src, "[ice.floes]", "thickness ="));
    assert!(
        e.rule.contains("≥ ice.floes.particle_diameter"),
        "{}",
        e.rule
    );
    let e = at(&d, "ice.floes.velocity[0]");
    assert_eq!(e.line, line_after(&src, "[ice.floes]", "velocity ="));
    assert!(e.rule.contains("finite"));

    // Larger than the area, and cells smaller than a particle: each bound separately.
    let big = edit(
        template("floes-polygon"),
        "average_size = 2.5",
        "average_size = 8.0",
    );
    let e = &errors(&big)[0];
    assert_eq!(e.key_path, "ice.floes.average_size");
    assert!(
        e.rule
            .contains("min(ice.floes.length, ice.floes.width) = 8"),
        "{}",
        e.rule
    );
}

#[test]
fn floe_keys_are_checked_per_kind() {
    // A circle key in a polygon field, and a rectangle key in a circle field: each names the
    // kind it belongs to.
    let src = edit(
        template("floes-polygon"),
        "average_size = 2.5",
        "average_size = 2.5\nsize_mean = 2.0",
    );
    let d = errors(&src);
    assert_eq!(d.len(), 1, "{d:#?}");
    let e = at(&d, "ice.floes.size_mean");
    assert_eq!(e.line, line_of(&src, "size_mean ="));
    assert!(
        e.rule
            .contains("belongs to kind = \"circle\" and \"rectangle\", not to kind = \"polygon\""),
        "{}",
        e.rule
    );
    let src = edit(
        template("floes-circle"),
        "size_mean = 2.0",
        "size_mean = 2.0\naspect_ratio = 0.5\naverage_size = 2.0",
    );
    let d = errors(&src);
    assert_eq!(d.len(), 2, "{d:#?}");
    assert!(at(&d, "ice.floes.aspect_ratio")
        .rule
        .contains("kind = \"rectangle\", not to kind = \"circle\""));
    assert!(at(&d, "ice.floes.average_size")
        .rule
        .contains("kind = \"polygon\""));

    // Missing keys of the kind, a too dense random field (suggesting polygons), a bad aspect
    // ratio, a size below two particles and a negative variance, all at once.
    let src = template("floes-rectangle").replace("thickness_variance = 0.0016\n", "");
    let src = edit(&src, "concentration = 0.45", "concentration = 0.8");
    let src = edit(&src, "aspect_ratio = 0.6", "aspect_ratio = 1.5");
    let src = edit(&src, "size_mean = 2.5", "size_mean = 0.2");
    let src = edit(&src, "size_variance = 0.25", "size_variance = -0.25");
    let d = errors(&src);
    assert_eq!(d.len(), 5, "{d:#?}");
    let e = at(&d, "ice.floes.thickness_variance");
    assert_eq!(e.line, line_of(&src, "[ice.floes]"));
    assert_eq!(e.rule, "is missing (required for kind = \"rectangle\")");
    let e = at(&d, "ice.floes.concentration");
    assert_eq!(e.line, line_of(&src, "concentration ="));
    assert!(
        e.rule.contains("≤ 0.7") && e.rule.contains("kind = \"polygon\""),
        "{}",
        e.rule
    );
    assert!(at(&d, "ice.floes.aspect_ratio").rule.contains("0.1..=1"));
    assert!(at(&d, "ice.floes.size_mean")
        .rule
        .contains("2·ice.floes.particle_diameter = 0.25"));
    assert_eq!(at(&d, "ice.floes.size_variance").rule, "must be ≥ 0");
    // Polygon floes may pack densely.
    let dense = edit(
        template("floes-polygon"),
        "concentration = 0.6",
        "concentration = 1.0",
    );
    assert_eq!(ok(&dense).ice.floes.unwrap().concentration, 1.0);
    // The aspect ratio defaults to 0.5.
    let default = template("floes-rectangle").replace("aspect_ratio = 0.6\n", "");
    match ok(&default).ice.floes.unwrap().shapes {
        FloeShapes::Rectangle { aspect_ratio, .. } => assert_eq!(aspect_ratio, 0.5),
        other => panic!("{other:?}"),
    }
    // A wrongly typed kind-specific key is reported once, by the structural stage.
    let typed = edit(
        template("floes-circle"),
        "size_mean = 2.0",
        "size_mean = \"big\"",
    );
    let d = errors(&typed);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert!(d[0].rule.starts_with("must be a number"), "{d:#?}");
}

#[test]
fn ice_bodies_that_do_not_go_together() {
    // No body at all: one error on `ice` naming the three tables.
    let none = without_table(template("level-cone"), "[ice.level]");
    let d = errors(&none);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].key_path, "ice");
    assert_eq!(d[0].line, line_of(&none, "[ice]"));
    for t in ["[ice.level]", "[ice.floes]", "[ice.ridge]"] {
        assert!(d[0].rule.contains(t), "{}", d[0].rule);
    }
    // Floes with level ice.
    let level = &template("level-cone")[template("level-cone").find("[ice.level]").unwrap()..];
    let level = &level[..level.find("\n# ---").unwrap()];
    let both = edit(
        template("floes-circle"),
        "[ice.floes]",
        &format!("{level}\n[ice.floes]"),
    );
    let d = errors(&both);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].key_path, "ice.floes");
    assert_eq!(d[0].line, line_of(&both, "[ice.floes]"));
    assert!(d[0].rule.contains("[ice.level]"), "{}", d[0].rule);
    // Floes with a ridge.
    let ridge = &template("ridge")[template("ridge").find("[ice.ridge]").unwrap()..];
    let ridge = &ridge[..ridge.find("\n# ---").unwrap()];
    let both = edit(
        template("floes-circle"),
        "[ice.floes]",
        &format!("{ridge}\n[ice.floes]"),
    );
    let d = errors(&both);
    assert!(
        d.iter()
            .any(|x| x.key_path == "ice.floes" && x.rule.contains("[ice.ridge]")),
        "{d:#?}"
    );
    // A structurally broken level table is reported once: no second "no ice body" error.
    let broken = edit(template("level-cone"), "width = 4.0\n", "");
    let d = errors(&broken);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].key_path, "ice.level.width");
}

#[test]
fn ridge_rules_all_reported_with_lines() {
    let src = template("ridge");
    let src = edit(src, "sail_angle_deg = 25.0", "sail_angle_deg = 70.0");
    let src = edit(src.as_str(), "keel_depth = 2.2", "keel_depth = 0.4");
    let src = edit(&src, "porosity = 0.3", "porosity = 0.8");
    let src = edit(&src, "cohesion = 5e3", "cohesion = -1.0");
    let src = edit(
        &src,
        "friction_angle_deg = 35.0",
        "friction_angle_deg = 75.0",
    );
    let src = edit(&src, "sail_height = 0.5", "sail_height = -0.5");
    let d = errors(&src);
    assert_eq!(d.len(), 6, "{d:#?}");
    let e = at(&d, "ice.ridge.sail_angle_deg");
    assert_eq!(e.line, line_of(&src, "sail_angle_deg ="));
    assert_eq!(e.column, 18);
    assert_eq!(e.unit.as_deref(), Some("deg"));
    assert!(e.rule.contains("10..=60"));
    let e = at(&d, "ice.ridge.keel_depth");
    assert_eq!(e.line, line_of(&src, "keel_depth ="));
    assert!(
        e.rule.contains("> ice.ridge.consolidated_thickness = 0.5"),
        "{}",
        e.rule
    );
    assert_eq!(
        at(&d, "ice.ridge.porosity").line,
        line_of(&src, "porosity =")
    );
    assert!(at(&d, "ice.ridge.porosity").rule.contains("0.1..=0.6"));
    let e = at(&d, "ice.ridge.cohesion");
    assert_eq!(e.line, line_of(&src, "cohesion ="));
    assert_eq!(e.unit.as_deref(), Some("Pa"));
    assert!(at(&d, "ice.ridge.friction_angle_deg")
        .rule
        .contains("0..=60"));
    assert_eq!(at(&d, "ice.ridge.sail_height").rule, "must be ≥ 0");
    let text = ScenarioError::Invalid(d.clone()).to_string();
    assert!(
        text.contains("error: ice.ridge.porosity = 0.8 must lie in 0.1..=0.6"),
        "{text}"
    );
    // A consolidated layer thinner than a particle.
    let thin = edit(
        template("ridge"),
        "consolidated_thickness = 0.5",
        "consolidated_thickness = 0.1",
    );
    assert!(at(&errors(&thin), "ice.ridge.consolidated_thickness")
        .rule
        .contains("≥ ice.ridge.particle_diameter"));
}

#[test]
fn embedded_ridge_rules() {
    // A different particle diameter from the sheet's.
    let src = edit(
        template("ridge"),
        "particle_diameter = 0.125\n# Rubble",
        "particle_diameter = 0.1\n# Rubble",
    );
    let d = errors(&src);
    assert_eq!(d.len(), 1, "{d:#?}");
    let e = at(&d, "ice.ridge.particle_diameter");
    assert_eq!(
        e.line,
        line_after(&src, "[ice.ridge]", "particle_diameter =")
    );
    assert!(
        e.rule.contains("ice.level.particle_diameter = 0.125"),
        "{}",
        e.rule
    );
    // A velocity other than the sheet's; the sheet's own is accepted.
    let other = edit(
        template("ridge"),
        "# velocity = [0.5, 0.0, 0.0]",
        "velocity = [1.0, 0.0, 0.0]",
    );
    let d = errors(&other);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert!(at(&d, "ice.ridge.velocity")
        .rule
        .contains("ice.level.velocity"));
    let same = edit(
        template("ridge"),
        "# velocity = [0.5, 0.0, 0.0]",
        "velocity = [0.5, 0.0, 0.0]",
    );
    ok(&same);
    // The keel's top, 1.0 + 2·(2.2 − 900/1025·0.5)/tan 30° = 1.0 + 2·1.760976/0.577350 =
    // 7.1002 m wide, must fit in the 10 m sheet (x = -10.9..-0.9): an axis at x = -3 leaves it
    // sticking out (it must lie in -7.3499..=-4.4501); an axis off the sheet is named as such.
    let off = edit(
        template("ridge"),
        "position = [-4.65, -3.0]",
        "position = [-3.0, -3.0]",
    );
    let d = errors(&off);
    assert_eq!(d.len(), 1, "{d:#?}");
    let e = at(&d, "ice.ridge.position[0]");
    assert_eq!(e.line, line_after(&off, "[ice.ridge]", "position ="));
    assert!(
        e.rule.contains("keel's top width 7.1002 m") && e.rule.contains("-7.3499..=-4.4501"),
        "{}",
        e.rule
    );
    // Heavier ice floats deeper and leaves a narrower keel top: 1.0 + 2·(2.2 − 0.5)/tan 30°
    // = 6.8890 m with ρi = ρw = 1000 (then -7.4555..=-4.3445 admits x = -4.4).
    let heavy = edit(
        template("ridge"),
        "position = [-4.65, -3.0]",
        "position = [-4.4, -3.0]",
    );
    let heavy = edit(&heavy, "density = 900.0", "density = 1000.0");
    let heavy = edit(&heavy, "density = 1025.0", "density = 1000.0");
    ok(&heavy);
    let light = edit(
        template("ridge"),
        "position = [-4.65, -3.0]",
        "position = [-4.4, -3.0]",
    );
    assert!(at(&errors(&light), "ice.ridge.position[0]")
        .rule
        .contains("7.1002"));
    let out = edit(
        template("ridge"),
        "position = [-4.65, -3.0]",
        "position = [3.0, -3.0]",
    );
    assert!(at(&errors(&out), "ice.ridge.position[0]")
        .rule
        .contains("inside the level ice, -10.9..-0.9"));
    // Longer than the sheet is wide.
    let long = edit(
        template("ridge"),
        "length = 6.0\n# [x",
        "length = 7.0\n# [x",
    );
    let d = errors(&long);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert!(at(&d, "ice.ridge.length").rule.contains("-3..4"), "{d:#?}");
}

#[test]
fn free_ridge_and_strength_default() {
    // Without level ice the ridge stands alone with its own velocity (default 0).
    let free = without_table(template("ridge"), "[ice.level]");
    let s = ok(&free);
    let r = s.ice.ridge.as_ref().unwrap();
    assert!(s.ice.level.is_none());
    assert_eq!(r.velocity, glam::DVec3::ZERO);
    let moving = edit(
        &free,
        "# velocity = [0.5, 0.0, 0.0]",
        "velocity = [0.2, 0.1, 0.0]",
    );
    assert_eq!(
        ok(&moving).ice.ridge.unwrap().velocity,
        glam::DVec3::new(0.2, 0.1, 0.0)
    );
    // A given consolidated strength is kept; a bad one is an error.
    let given = edit(
        &free,
        "# consolidated_compressive_strength = 2e6",
        "consolidated_compressive_strength = 2e6",
    );
    assert_eq!(
        ok(&given)
            .ice
            .ridge
            .unwrap()
            .consolidated_compressive_strength,
        2e6
    );
    let bad = edit(
        &free,
        "# consolidated_compressive_strength = 2e6",
        "consolidated_compressive_strength = 0.0",
    );
    assert_eq!(
        at(&errors(&bad), "ice.ridge.consolidated_compressive_strength").rule,
        "must be > 0"
    );
}

#[test]
fn wave_rules_all_reported_with_lines() {
    let src = template("floes-waves");
    let src = edit(src, "height = 0.4", "height = -0.4");
    let src = edit(&src, "depth = 20.0", "depth = 0.0");
    let src = edit(&src, "direction_deg = 0.0", "direction_deg = 200.0");
    let d = errors(&src);
    assert_eq!(d.len(), 3, "{d:#?}");
    let e = at(&d, "water.wave.height");
    assert_eq!(e.line, line_of(&src, "height ="));
    assert_eq!(e.column, 10);
    assert_eq!(e.rule, "must be > 0");
    assert_eq!(
        at(&d, "water.wave.depth").line,
        line_of(&src, "depth = 0.0")
    );
    let e = at(&d, "water.wave.direction_deg");
    assert_eq!(e.line, line_of(&src, "direction_deg ="));
    assert!(e.rule.contains("-180..=180"));

    // Both the length and the period; neither.
    let both = edit(template("floes-waves"), "# period = 3.57", "period = 3.57");
    let d = errors(&both);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].key_path, "water.wave.period");
    assert_eq!(d[0].line, line_of(&both, "period ="));
    let neither = edit(template("floes-waves"), "length = 20.0\n", "");
    let d = errors(&neither);
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].key_path, "water.wave");
    assert_eq!(d[0].line, line_of(&neither, "[water.wave]"));
    assert!(d[0].rule.contains("`length` or `period`"));
    // Depth-limited breaking: H = 0.4 m needs more than 0.4/0.78 = 0.513 m of water.
    let shallow = edit(template("floes-waves"), "depth = 20.0", "depth = 0.5");
    let e = at(&errors(&shallow), "water.wave.height").clone();
    assert!(
        e.rule.contains("0.78·water.wave.depth = 0.39"),
        "{}",
        e.rule
    );
    // The default depth is 20 m.
    let default = edit(template("floes-waves"), "depth = 20.0\n", "");
    assert_eq!(ok(&default).water.wave.unwrap().depth, 20.0);
}

#[test]
fn wave_period_from_length_matches_hand_value() {
    // λ = 50 m, H = 1 m, d = 20 m, g = 9.80665 m/s², by hand:
    //   k = 2π/50 = 0.1256637 1/m, k·d = 2.5132741, e^(−2kd) = 0.0065614,
    //   tanh(kd) = (1 − 0.0065614)/(1 + 0.0065614) = 0.9869627,
    //   1 + (k·H/2)² = 1 + 0.0628319² = 1.0039478,
    //   ω² = g·k·tanh(kd)·(1 + (kH/2)²) = 1.2323400·0.9869627·1.0039478 = 1.2210753 1/s²,
    //   ω = 1.1050227 rad/s, T = 2π/ω = 5.6860235 s
    //   (deep water without the Stokes term would give 2π/√(g·k) = 5.6599761 s).
    let src = edit(template("floes-waves"), "height = 0.4", "height = 1.0");
    let src = edit(&src, "length = 20.0", "length = 50.0");
    let w = ok(&src).water.wave.unwrap();
    assert!((w.period - 5.6860235).abs() < 1e-6, "{}", w.period);
    assert_eq!(w.length, 50.0);
    assert!(!w.period_given);

    // Given that period, the length comes back.
    let by_period = edit(&src, "length = 50.0", "period = 5.6860235318951915");
    let w = ok(&by_period).water.wave.unwrap();
    assert!(w.period_given);
    assert_eq!(w.period, 5.6860235318951915);
    assert!((w.length - 50.0).abs() < 1e-9, "{}", w.length);
    // A direction in degrees comes back in radians.
    let turned = edit(&src, "direction_deg = 0.0", "direction_deg = 90.0");
    let w = ok(&turned).water.wave.unwrap();
    assert!((w.direction - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
}

#[test]
fn too_steep_waves_are_errors_with_the_numbers() {
    // H/λ = 3/20 = 0.15 > 1/7: the limit is 20/7 = 2.857 m.
    let steep = edit(template("floes-waves"), "height = 0.4", "height = 3.0");
    let d = errors(&steep);
    assert_eq!(d.len(), 1, "{d:#?}");
    let e = at(&d, "water.wave.height");
    assert_eq!(e.line, line_of(&steep, "height ="));
    assert!(
        e.rule.contains("λ/7 = 2.857") && e.rule.contains("0.150") && e.rule.contains("λ = 20 m"),
        "{}",
        e.rule
    );
    // With the period given, the derived length is checked: T = 2 s in 20 m of water gives
    // λ = g·T²/2π = 6.24 m without the Stokes term; with it and H = 1.2 m, λ = 7.73 m, and
    // H/λ = 0.155 breaks.
    let src = edit(template("floes-waves"), "height = 0.4", "height = 1.2");
    let src = edit(&src, "length = 20.0\n# period = 3.57", "period = 2.0");
    let e = at(&errors(&src), "water.wave.height").clone();
    assert!(
        e.rule.contains("derived from water.wave.period = 2 s")
            && e.rule.contains("0.155")
            && e.rule.contains("λ = 7.7286 m"),
        "{}",
        e.rule
    );
    // Just below the limit is fine.
    let fine = edit(template("floes-waves"), "height = 0.4", "height = 2.8");
    ok(&fine);
}

#[test]
fn resolved_toml_round_trips_new_sections() {
    let by_period = edit(
        template("floes-waves"),
        "length = 20.0\n# period = 3.57",
        "period = 3.57",
    );
    let free_ridge = without_table(template("ridge"), "[ice.level]");
    let strengths = template("ridge")
        .replace("temperature_c = -10.0\n", "")
        .replace(
            "salinity_ppt = 5.0\n",
            "flexural_strength = 0.7e6\ncompressive_strength = 3e6\n",
        );
    let turned = edit(
        template("floes-waves"),
        "direction_deg = 0.0",
        "direction_deg = -37.3",
    );
    let mut cases: Vec<String> = TEMPLATES.iter().map(|t| t.source.to_string()).collect();
    cases.extend([by_period, free_ridge, strengths, turned]);
    for src in &cases {
        let s = ok(src);
        let text = resolved_toml(&s);
        let back = parse(&text, "resolved.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(s, back, "{text}");
        if let Some(w) = &s.water.wave {
            // Only the quantity given is written; the other is derived again, and shown.
            assert_eq!(text.contains("period ="), w.period_given, "{text}");
            let shown = if w.period_given {
                format!("wave length {:.4} m", w.length)
            } else {
                format!("wave period {:.4} s", w.period)
            };
            assert!(text.contains(&shown), "{shown} not in\n{text}");
        }
        if s.ice.ridge.is_some() {
            for k in [
                "porosity",
                "cohesion",
                "keel_angle_deg",
                "consolidated_compressive_strength",
            ] {
                assert!(text.contains(k), "{k} missing from\n{text}");
            }
        }
    }
    let s = ok(&cases[cases.len() - 2]);
    assert_eq!(s.ice.ridge.unwrap().consolidated_compressive_strength, 3e6);
}

proptest::proptest! {
    #[test]
    fn arbitrary_numbers_in_new_sections_never_panic(
        x in proptest::num::f64::ANY,
        case in 0usize..12,
    ) {
        let cases = [
            ("floes-polygon", "average_size = 2.5"),
            ("floes-polygon", "concentration = 0.6"),
            ("floes-circle", "size_mean = 2.0"),
            ("floes-circle", "thickness_variance = 0.0016"),
            ("floes-rectangle", "aspect_ratio = 0.6"),
            ("ridge", "keel_depth = 2.2"),
            ("ridge", "keel_angle_deg = 30.0"),
            ("ridge", "position = [-4.65, -3.0]"),
            ("ridge", "particle_diameter = 0.125\n# Rubble"),
            ("floes-waves", "height = 0.4"),
            ("floes-waves", "length = 20.0"),
            ("floes-waves", "depth = 20.0"),
        ];
        let (name, k) = cases[case];
        let (key, _) = k.split_once(" = ").unwrap_or((k, ""));
        let rest = k.split_once('\n').map(|(_, r)| format!("\n{r}")).unwrap_or_default();
        let text = format!("{x:?}").replace("NaN", "nan");
        let value = if k.contains('[') { format!("[{text}, -3.0]") } else { text };
        let src = template(name).replacen(k, &format!("{key} = {value}{rest}"), 1);
        if let Ok(s) = parse(&src, "p.toml") {
            let back = parse(&resolved_toml(&s), "r.toml");
            proptest::prop_assert!(back.is_ok());
            proptest::prop_assert_eq!(back.ok(), Some(s));
        }
    }

    #[test]
    fn any_wave_period_gives_a_length_or_an_error(t in -1e3f64..1e3, h in 0.01f64..5.0) {
        let src = template("floes-waves")
            .replace("length = 20.0\n# period = 3.57", &format!("period = {t:?}"))
            .replace("height = 0.4", &format!("height = {h:?}"));
        if let Ok(s) = parse(&src, "p.toml") {
            let w = s.water.wave.unwrap();
            proptest::prop_assert!(w.length.is_finite() && w.length > 0.0);
            proptest::prop_assert!(w.height / w.length <= 1.0 / 7.0);
        }
    }
}
