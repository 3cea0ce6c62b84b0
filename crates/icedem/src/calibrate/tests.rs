// Rule pinned: the virtual tests reproduce closed forms where they exist (beam stiffness
// against Euler–Bernoulli and Timoshenko with the lattice moduli, the prism's modulus π/4·E),
// σf scales linearly with σb and does not depend on the loading rate or thread count, the
// search hits its target, and the CSV has one row per point under a unit-bearing header.

use super::*;

fn micro() -> Micro {
    Micro::defaults().expect("the level-cone template parses")
}

fn beam(ratio: f64) -> BendingSpec {
    BendingSpec {
        thickness_ratio: ratio,
        ..BendingSpec::default()
    }
}

#[test]
fn beam_slope_matches_timoshenko_and_euler_bernoulli() {
    let m = micro();
    // L/h = 6 (the calibration beam): shear adds ~13 % to the deflection, so compare with
    // Timoshenko; L/h = 12: shear is ~3 %, so Euler–Bernoulli holds.
    let short = bending(&m, &beam(2.0), 1).unwrap();
    let r = short.slope / short.slope_timoshenko;
    eprintln!(
        "L/h = 6: slope {:.4e} N/m, Timoshenko {:.4e} ({r:.3}), Euler–Bernoulli {:.4e} ({:.3})",
        short.slope,
        short.slope_timoshenko,
        short.slope_reference,
        short.slope / short.slope_reference
    );
    assert!((r - 1.0).abs() < 0.08, "slope/Timoshenko = {r}");
    let long = bending(
        &m,
        &BendingSpec {
            span_ratio: 12.0,
            ..beam(2.0)
        },
        1,
    )
    .unwrap();
    let r = long.slope / long.slope_reference;
    eprintln!("L/h = 12: slope/Euler–Bernoulli = {r:.3}");
    assert!((r - 1.0).abs() < 0.15, "slope/Euler–Bernoulli = {r}");
    assert!(short.failed && long.failed);
}

#[test]
fn flexural_strength_is_linear_in_bond_strength_and_rate_independent() {
    let m = micro();
    let s = m.element.bond_tensile_strength_max;
    let one = bending(&m, &beam(2.0), 1).unwrap();
    let two = bending(&m.with_bond_strength_max(2.0 * s), &beam(2.0), 1).unwrap();
    let ratio = two.flexural_strength / one.flexural_strength;
    eprintln!(
        "σf = {:.4e} Pa at σb,max, {:.4e} Pa at 2σb,max (×{ratio:.4})",
        one.flexural_strength, two.flexural_strength
    );
    assert!((ratio - 2.0).abs() < 0.04, "ratio {ratio}");
    // Of the order of the bond strength σb (extreme-fibre stress in the outer bonds).
    let per_sigma_b = one.flexural_strength / m.element.bond_tensile_strength;
    assert!((0.5..1.5).contains(&per_sigma_b), "σf/σb = {per_sigma_b}");
    // Half the rate: σf within 2 %.
    let slow = bending(
        &m,
        &BendingSpec {
            loading_periods: 20.0,
            ..beam(2.0)
        },
        1,
    )
    .unwrap();
    let change = slow.flexural_strength / one.flexural_strength - 1.0;
    eprintln!("half the rate: σf changes by {:.3} %", change * 100.0);
    assert!(change.abs() < 0.02, "{change}");
    // Deterministic for any thread count.
    let threaded = bending(&m, &beam(2.0), 2).unwrap();
    assert_eq!(threaded.flexural_strength, one.flexural_strength);
}

#[test]
fn target_flexural_hits_the_target() {
    let m = micro();
    let target = 0.5e6;
    let t = target_flexural(&m, target, 0.02, &beam(2.0), 1, &mut |_| {}).unwrap();
    eprintln!(
        "σb,max = {:.4e} Pa gives σf = {:.4e} Pa after {} beams",
        t.bond_strength_max,
        t.flexural_strength,
        t.evaluations.len()
    );
    // An independent beam at the answer gives the same σf, within 2 % of the target.
    let check = bending(
        &m.with_bond_strength_max(t.bond_strength_max),
        &beam(2.0),
        1,
    )
    .unwrap();
    assert_eq!(check.flexural_strength, t.flexural_strength);
    assert!((check.flexural_strength / target - 1.0).abs() <= 0.02);
    assert!(t.evaluations.len() <= 4, "{:?}", t.evaluations);
}

#[test]
fn prism_modulus_is_the_lattice_modulus() {
    let m = micro();
    // The perfect cubic prism: no bond in tension or shear, so no failure; E = π/4·E.
    let spec = CompressionSpec {
        thickness_ratio: 3.0,
        imperfection: 0.0,
        strain_limit: 0.003,
        ..CompressionSpec::default()
    };
    let c = compression(&m, &spec, 1).unwrap();
    let r = c.modulus / m.lattice_modulus();
    eprintln!(
        "perfect prism: E = {:.4e} Pa ({r:.4} × π/4·E), failed {}",
        c.modulus, c.failed
    );
    assert!((r - 1.0).abs() < 0.10, "E ratio {r}");
    assert!(!c.failed && c.strength().is_none());
    // With the default imperfection it fails, and the modulus is unchanged within 10 %.
    let c = compression(
        &m,
        &CompressionSpec {
            thickness_ratio: 3.0,
            ..CompressionSpec::default()
        },
        1,
    )
    .unwrap();
    eprintln!(
        "imperfect prism: σc = {:.4e} Pa, first break at {:.4e} Pa, E = {:.4e} Pa",
        c.peak_stress, c.first_break_stress, c.modulus
    );
    assert!(c.failed);
    assert!((c.modulus / m.lattice_modulus() - 1.0).abs() < 0.10);
    assert!(c.first_break_stress <= c.peak_stress);
}

#[test]
fn csv_has_a_unit_header_and_a_row_per_point() {
    let m = micro();
    let spec = SweepSpec {
        bending: beam(2.0),
        compression: CompressionSpec {
            thickness_ratio: 2.0,
            ..CompressionSpec::default()
        },
        thickness_ratios: vec![2.0],
        bond_strengths: vec![0.6e6, 1.2e6],
        bending_only: false,
        realisations: 2,
    };
    let points = sweep(&m, &spec, 1, &mut |_| {}).unwrap();
    assert_eq!(points.len(), 2);
    // Two seeds of the imperfection: two different prisms, σc their mean.
    let c = points[1].compression.as_ref().unwrap();
    assert_eq!(c.runs.len(), 2);
    assert_ne!(c.runs[0].peak_stress, c.runs[1].peak_stress);
    if let Some(mean) = c.strength() {
        assert!((mean - 0.5 * (c.runs[0].peak_stress + c.runs[1].peak_stress)).abs() < 1e-6 * mean);
    }
    let text = output::csv(&points);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header, output::CSV_HEADER);
    for h in &header {
        assert!(
            ["_Pa", "_m", "_s", "_N", "_per_s", "_-"]
                .iter()
                .any(|u| h.ends_with(u)),
            "{h} has no unit"
        );
    }
    for (line, p) in lines[1..].iter().zip(&points) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len());
        let col = |name: &str| cells[header.iter().position(|h| *h == name).unwrap()];
        assert_eq!(
            col("flexural_strength_Pa").parse::<f64>().unwrap(),
            p.bending.flexural_strength
        );
        assert_eq!(
            col("bond_tensile_strength_max_Pa").parse::<f64>().unwrap(),
            p.bond_strength_max
        );
    }
    let table = output::table(&points);
    assert!(
        table.contains("σc/σf") && table.lines().count() == 4,
        "{table}"
    );
    let dir = tempfile::tempdir().unwrap();
    let plots = output::write_plots(&points, dir.path()).unwrap();
    assert_eq!(plots.len(), 4);
    for p in plots {
        assert!(dir.path().join(p).is_file());
    }
}

#[test]
fn bad_parameters_are_errors() {
    let m = micro();
    assert!(matches!(
        bending(&m, &beam(-2.0), 1),
        Err(CalibrateError::BadParameter { .. })
    ));
    let spec = CompressionSpec {
        imperfection: 0.5,
        ..CompressionSpec::default()
    };
    assert!(matches!(
        compression(&m, &spec, 1),
        Err(CalibrateError::BadParameter { .. })
    ));
}

#[test]
fn target_compressive_needs_the_compressive_limit() {
    let mut m = micro();
    m.element.failure = crate::scenario::FailureModel::Seed;
    let spec = CompressionSpec {
        thickness_ratio: 2.0,
        ..CompressionSpec::default()
    };
    let r = target_compressive(&m, 5e6, 0.1, &spec, 1, 1, &mut |_| {});
    assert!(matches!(r, Err(CalibrateError::Target(ref s)) if s.contains("mohr-coulomb")));
}

#[test]
fn hexagonal_prism_crushes_and_its_strength_follows_the_compressive_limit() {
    // The hexagonal prism fails through its inclined bonds, and (unlike the cubic one, whose
    // columns fail in tension first) a lower σcb gives a lower σc.
    let mut m = micro();
    m.packing = crate::scenario::Packing::Hexagonal;
    let spec = CompressionSpec {
        thickness_ratio: 2.0,
        ..CompressionSpec::default()
    };
    let strong = compression(&m, &spec, 1).unwrap();
    let weak = compression(
        &m.with_compressive_strength_max(0.5 * m.element.bond_compressive_strength_max),
        &spec,
        1,
    )
    .unwrap();
    eprintln!(
        "hexagonal prism: σc = {:.3e} Pa (E = {:.3e} Pa, broken {:?}); half σcb: {:.3e} Pa",
        strong.peak_stress, strong.modulus, strong.broken, weak.peak_stress
    );
    assert!(strong.failed && weak.failed);
    assert!(weak.peak_stress < 0.9 * strong.peak_stress);
    // Stiffer than the cubic lattice (its inclined bonds add), finite.
    assert!(strong.modulus.is_finite() && strong.modulus > m.lattice_modulus());
    // Three rows at least across the width (a thin specimen is not one row wide).
    assert!(
        strong.particles >= 3 * 2 * 2,
        "{} particles",
        strong.particles
    );
}
