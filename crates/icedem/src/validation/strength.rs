//! Strength validation cases: the virtual tests of [`crate::calibrate`] at the default
//! micro-parameters (the `level-cone` template: d = 0.125 m cubic, E = 1 GPa, σb,max = 1.2 MPa,
//! β = 0.493), reported as two sections, "Three-point bending" and "Uniaxial compression".
//!
//! Checks: the beam's elastic stiffness against Timoshenko with the lattice moduli and the
//! prism's modulus against π/4·E (analytic: they test the code), σf at half the loading rate
//! (analytic: the test must be quasi-static), and σf, σc and σc/σf against sea-ice values
//! (comparisons: they test the model). Quick mode runs h/d = 2 and 4 (about 15 s on 2 cores);
//! the full mode adds h/d = 3, 6 and 8 to show the convergence with the specimen size.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{failed, save_chart, Band, CaseError, Check, Kind, Section, SuiteOptions};
use crate::calibrate::{
    bending, compression, compression_series, BendingResult, BendingSpec, CompressionResult,
    CompressionSeries, CompressionSpec, Micro,
};
use crate::output::plots::{Chart, Series};

const BENDING: &str = "Three-point bending";
const COMPRESSION: &str = "Uniaxial compression";

/// Sea-ice strength ratio σc/σf accepted as realistic: first-year sea ice has σf ≈ 0.3–0.8 MPa
/// and σc ≈ 1–4 MPa at ε̇ ≈ 10⁻³ s⁻¹ (Timco & Weeks 2010, Cold Reg. Sci. Technol. 60,
/// 107–129), so σc/σf ≈ 2–5.
const RATIO_RANGE: (f64, f64) = (2.0, 5.0);

/// Prisms per size in the full mode, one per seed of the imperfection (σc scatters by about
/// ±15 % between realisations, so the check takes their mean); 2 in quick mode.
const REALISATIONS: u32 = 3;

/// Runs the strength cases and writes their plots under `dir/plots/`.
pub fn all(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<Section>, CaseError> {
    let m = Micro::defaults().map_err(|e| failed(BENDING, e))?;
    // The template's strengths: σf from the brine volume (Timco & O'Brien 1994), σc from
    // Timco & Frederking (1990) at the template's strain rate.
    let t = crate::scenario::templates::find("level-cone")
        .ok_or_else(|| failed(BENDING, "no level-cone template"))?;
    let s = crate::scenario::parse(t.source, "level-cone.toml").map_err(|e| failed(BENDING, e))?;
    let (sigma_f_ice, sigma_c_ice) = (s.ice.flexural_strength, s.ice.compressive_strength);
    let ratios: Vec<f64> = if opts.quick {
        vec![2.0, 4.0]
    } else {
        vec![2.0, 3.0, 4.0, 6.0, 8.0]
    };
    let bending_section = bending_case(opts, dir, log, &m, &ratios, sigma_f_ice)?;
    let sigma_f = bending_section.1;
    let compression_section = compression_case(
        opts,
        dir,
        log,
        &m,
        &ratios,
        sigma_f,
        (sigma_f_ice, sigma_c_ice),
    )?;
    Ok(vec![bending_section.0, compression_section])
}

/// The beams of the bending section: each size with its result, and the smallest again at
/// half the loading rate (a quasi-static test does not depend on it).
struct Beams {
    results: Vec<(f64, BendingResult)>,
    slow: BendingResult,
}

/// The bending section and σf of the largest beam.
fn bending_case(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
    m: &Micro,
    ratios: &[f64],
    sigma_f_ice: f64,
) -> Result<(Section, f64), CaseError> {
    let start = Instant::now();
    let beams = run_beams(opts, log, m, ratios)?;
    let (r_big, big) = beams
        .results
        .last()
        .ok_or_else(|| failed(BENDING, "no beam ran"))?;
    let body = bending_text(m, ratios, &beams);
    let plots = bending_plots(dir, m, ratios, &beams, *r_big, sigma_f_ice)?;
    let checks = bending_checks(ratios, &beams, (*r_big, big), sigma_f_ice);
    Ok((
        Section {
            title: BENDING.into(),
            body,
            checks,
            plots,
            wall_s: start.elapsed().as_secs_f64(),
        },
        big.flexural_strength,
    ))
}

/// Runs a beam of each size of `ratios`, then the smallest at half the rate, logging each.
fn run_beams(
    opts: &SuiteOptions,
    log: &mut dyn FnMut(&str),
    m: &Micro,
    ratios: &[f64],
) -> Result<Beams, CaseError> {
    let mut results: Vec<(f64, BendingResult)> = Vec::new();
    for &r in ratios {
        let spec = BendingSpec {
            thickness_ratio: r,
            ..BendingSpec::default()
        };
        let b = bending(m, &spec, opts.threads).map_err(|e| failed(BENDING, e))?;
        log(&format!(
            "bending h/d = {r}: σf = {:.3} MPa ({:.1} s)",
            b.flexural_strength / 1e6,
            b.wall_s
        ));
        results.push((r, b));
    }
    // Rate independence on the smallest beam: half the indenter speed.
    let base = BendingSpec {
        thickness_ratio: ratios[0],
        ..BendingSpec::default()
    };
    let slow = bending(
        m,
        &BendingSpec {
            loading_periods: 2.0 * base.loading_periods,
            ..base
        },
        opts.threads,
    )
    .map_err(|e| failed(BENDING, e))?;
    log(&format!(
        "bending h/d = {} at half the rate: σf = {:.3} MPa ({:.1} s)",
        ratios[0],
        slow.flexural_strength / 1e6,
        slow.wall_s
    ));
    Ok(Beams { results, slow })
}

/// The bending section's Markdown: the set-up, the table of beams and the discussion.
fn bending_text(m: &Micro, ratios: &[f64], beams: &Beams) -> String {
    let Beams { results, slow } = beams;
    let spec = BendingSpec::default();
    let mut body = String::new();
    let e = &m.element;
    let _ = writeln!(
        body,
        "Simply supported beam of the default micro-parameters (level-cone template: d = {} m, {:?} packing, \
         ρ = {} kg/m³, E = {:.3e} Pa, Ks/Kn = {}, λ = {}, σb = β·σb,max = {:.3} × {:.3e} = {:.3e} Pa, \
         τb = {:.3e} Pa), span L = {}·h, width b = {}·h, overhang {}·d beyond each support; \
         frictionless rigid cylinders of radius d as supports and indenter (penalty stiffness E·π·r/2); \
         no water, no gravity, Cundall local damping α = {}. The indenter moves down at a constant \
         speed such that the extreme fibre would reach σb after {} lowest natural periods of the beam. \
         σf = 3·F·L/(2·b·h²) at the peak indenter load F; the deflection is the mid-span column's \
         minus the support columns' (contact compliance left out).\n",
        m.particle_diameter,
        m.packing,
        m.density,
        e.youngs_modulus,
        e.stiffness_ratio,
        e.bond_radius_multiplier,
        m.beta,
        e.bond_tensile_strength_max,
        e.bond_tensile_strength,
        e.bond_shear_strength,
        spec.span_ratio,
        spec.width_ratio,
        spec.overhang,
        spec.local_damping,
        spec.loading_periods
    );
    let _ = writeln!(
        body,
        "| h/d | h [m] | L [m] | particles | steps | ε̇ [1/s] | T1 [s] | σf [MPa] | σf/σb | slope/Timoshenko | slope/Euler–Bernoulli | bonds broken (tension, shear, compression) | wall [s] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (r, b) in results.iter() {
        let _ = writeln!(
            body,
            "| {r} | {:.3} | {:.3} | {} | {} | {:.2e} | {:.3e} | {:.4} | {:.3} | {:.3} | {:.3} | {}, {}, {} | {:.1} |",
            b.thickness,
            b.span,
            b.particles,
            b.steps,
            b.strain_rate,
            b.period,
            b.flexural_strength / 1e6,
            b.flexural_strength / e.bond_tensile_strength,
            b.slope / b.slope_timoshenko,
            b.slope / b.slope_reference,
            b.broken[0],
            b.broken[1],
            b.broken[2],
            b.wall_s
        );
    }
    let _ = writeln!(
        body,
        "\nAt half the loading rate (h/d = {}) σf = {:.4} MPa against {:.4} MPa. The beams fail in \
         tension of the outermost bonds at mid-span, so σf is of order σb: a cubic lattice carries the \
         bending moment by its layers of bonds, and σf/σb tends to a constant as h/d grows. The elastic \
         slope is below Euler–Bernoulli (48·E·I/L³) because at L/h = {} shear adds to the deflection; \
         Timoshenko with the lattice shear modulus G = (Ks/Kn)·E_lattice/2 accounts for it.",
        ratios[0],
        slow.flexural_strength / 1e6,
        results[0].1.flexural_strength / 1e6,
        spec.span_ratio
    );

    body
}

/// Writes the bending section's plots: the stress–deflection curves and σf against the size.
fn bending_plots(
    dir: &Path,
    m: &Micro,
    ratios: &[f64],
    beams: &Beams,
    r_big: f64,
    sigma_f_ice: f64,
) -> Result<Vec<PathBuf>, CaseError> {
    let results = &beams.results;
    let e = &m.element;
    let mut series: Vec<Series> = results
        .iter()
        .map(|(r, b)| {
            Series::line(
                format!("h/d = {r}"),
                b.curve
                    .iter()
                    .map(|&(d, f)| {
                        (
                            d * 1e3,
                            3.0 * f * b.span / (2.0 * b.width * b.thickness * b.thickness) / 1e6,
                        )
                    })
                    .collect(),
            )
        })
        .collect();
    series.truncate(6);
    let curves = save_chart(
        dir,
        "strength_bending.png",
        &Chart {
            title:
                "Three-point bending: nominal extreme-fibre stress 3FL/(2bh²) against deflection"
                    .into(),
            x_label: "mid-span deflection [mm]".into(),
            y_label: "3FL/(2bh²) [MPa]".into(),
            series,
        },
    )?;
    let convergence = save_chart(
        dir,
        "strength_bending_convergence.png",
        &Chart {
            title: "Flexural strength against specimen size".into(),
            x_label: "thickness / particle diameter h/d [-]".into(),
            y_label: "strength [MPa]".into(),
            series: vec![
                Series::markers(
                    "DEM σf",
                    results
                        .iter()
                        .map(|(r, b)| (*r, b.flexural_strength / 1e6))
                        .collect(),
                ),
                Series::line(
                    "bond strength σb",
                    vec![
                        (ratios[0], e.bond_tensile_strength / 1e6),
                        (r_big, e.bond_tensile_strength / 1e6),
                    ],
                ),
                Series::line(
                    "scenario σf (Timco & O'Brien 1994)",
                    vec![(ratios[0], sigma_f_ice / 1e6), (r_big, sigma_f_ice / 1e6)],
                ),
            ],
        },
    )?;
    Ok(vec![curves, convergence])
}

/// The bending section's checks: the largest beam's stiffness and σf, σf's convergence and
/// its independence of the rate.
fn bending_checks(
    ratios: &[f64],
    beams: &Beams,
    (r_big, big): (f64, &BendingResult),
    sigma_f_ice: f64,
) -> Vec<Check> {
    let Beams { results, slow } = beams;
    let (r_prev, prev) = &results[results.len().saturating_sub(2)];
    let spec = BendingSpec::default();
    let checks = vec![
        Check {
            name: format!("beam stiffness, h/d = {r_big}, L/h = {}", spec.span_ratio),
            unit: "N/m".into(),
            measured: big.slope,
            reference: big.slope_timoshenko,
            source: "Timoshenko 3-point stiffness, E = π/4·E, G = (Ks/Kn)·E_lattice/2, κ = 5/6"
                .into(),
            band: Band::Relative(0.10),
            kind: Kind::Analytic,
        },
        Check {
            name: format!("σf at half the loading rate, h/d = {}", ratios[0]),
            unit: "Pa".into(),
            measured: slow.flexural_strength,
            reference: results[0].1.flexural_strength,
            source: "quasi-static: σf independent of the rate".into(),
            band: Band::Relative(0.02),
            kind: Kind::Analytic,
        },
        Check {
            name: format!("σf convergence, h/d = {r_prev} → {r_big}"),
            unit: "Pa".into(),
            measured: big.flexural_strength,
            reference: prev.flexural_strength,
            source: format!("σf at h/d = {r_prev}"),
            band: Band::Relative(0.03),
            kind: Kind::Comparison,
        },
        Check {
            name: format!("flexural strength σf, h/d = {r_big}"),
            unit: "Pa".into(),
            measured: big.flexural_strength,
            reference: sigma_f_ice,
            source: "scenario σf from brine volume (Timco & O'Brien 1994)".into(),
            band: Band::Relative(0.30),
            kind: Kind::Comparison,
        },
    ];
    checks
}

/// The prisms of the compression section: `realisations` seeds at each size, the probe size
/// at several imperfection amplitudes, and (full mode) the probe at the normal and half the
/// loading rate.
struct Prisms {
    realisations: u32,
    results: Vec<(f64, CompressionSeries)>,
    probe_ratio: f64,
    imperfect: Vec<(f64, CompressionResult)>,
    rate: Option<(CompressionResult, CompressionResult)>,
}

/// The compression section, with σc/σf against `sigma_f` (the largest beam's σf) and the
/// scenario's own strengths.
fn compression_case(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
    m: &Micro,
    ratios: &[f64],
    sigma_f: f64,
    ice: (f64, f64),
) -> Result<Section, CaseError> {
    let start = Instant::now();
    let prisms = run_prisms(opts, log, m, ratios)?;
    let (r_big, big) = prisms
        .results
        .last()
        .ok_or_else(|| failed(COMPRESSION, "no prism ran"))?;
    let body = compression_text(m, &prisms, sigma_f, ice);
    let plots = compression_plots(dir, m, ratios, &prisms, *r_big, ice.1)?;
    let checks = compression_checks(m, &prisms, (*r_big, big), sigma_f, ice);
    Ok(Section {
        title: COMPRESSION.into(),
        body,
        checks,
        plots,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Runs the prisms of [`Prisms`], logging each.
fn run_prisms(
    opts: &SuiteOptions,
    log: &mut dyn FnMut(&str),
    m: &Micro,
    ratios: &[f64],
) -> Result<Prisms, CaseError> {
    let spec = CompressionSpec::default();
    let realisations = if opts.quick { 2 } else { REALISATIONS };
    let mut results: Vec<(f64, CompressionSeries)> = Vec::new();
    for &r in ratios {
        let c = compression_series(
            m,
            &CompressionSpec {
                thickness_ratio: r,
                ..spec
            },
            realisations,
            opts.threads,
        )
        .map_err(|e| failed(COMPRESSION, e))?;
        log(&format!(
            "compression h/d = {r}: σc = {:.3} ± {:.3} MPa over {} seeds ({:.1} s)",
            c.strength().unwrap_or(f64::NAN) / 1e6,
            c.strength_sd() / 1e6,
            c.runs.len(),
            c.wall_s()
        ));
        results.push((r, c));
    }
    // The imperfection the failure depends on: the same prism with other amplitudes (and the
    // perfect lattice, which cannot fail in this test).
    let probe_ratio = if opts.quick { 3.0 } else { 4.0 };
    let amplitudes: &[f64] = if opts.quick {
        &[0.0]
    } else {
        &[0.0, 0.02, 0.05, 0.1]
    };
    let mut imperfect = Vec::new();
    for &a in amplitudes {
        let c = compression(
            m,
            &CompressionSpec {
                thickness_ratio: probe_ratio,
                imperfection: a,
                // Quick mode: the perfect prism only to ε = 1 % (it does not fail anyway).
                strain_limit: if opts.quick { 0.01 } else { spec.strain_limit },
                ..spec
            },
            opts.threads,
        )
        .map_err(|e| failed(COMPRESSION, e))?;
        log(&format!(
            "compression h/d = {probe_ratio}, imperfection {a}·d: peak {:.3} MPa, failed {} ({:.1} s)",
            c.peak_stress / 1e6,
            c.failed,
            c.wall_s
        ));
        imperfect.push((a, c));
    }
    // Rate (full mode): the probe prism at half the platen speed.
    let rate = if opts.quick {
        None
    } else {
        let probe = CompressionSpec {
            thickness_ratio: probe_ratio,
            ..spec
        };
        let normal = compression(m, &probe, opts.threads).map_err(|e| failed(COMPRESSION, e))?;
        let slow = compression(
            m,
            &CompressionSpec {
                loading_periods: 2.0 * spec.loading_periods,
                ..probe
            },
            opts.threads,
        )
        .map_err(|e| failed(COMPRESSION, e))?;
        log(&format!(
            "compression h/d = {probe_ratio} at half the rate: peak {:.3} MPa against {:.3} MPa ({:.1} s)",
            slow.peak_stress / 1e6,
            normal.peak_stress / 1e6,
            slow.wall_s
        ));
        Some((normal, slow))
    };
    Ok(Prisms {
        realisations,
        results,
        probe_ratio,
        imperfect,
        rate,
    })
}

/// The compression section's Markdown: the set-up, the table of sizes, the imperfection
/// amplitudes and the discussion.
fn compression_text(
    m: &Micro,
    prisms: &Prisms,
    sigma_f: f64,
    (sigma_f_ice, sigma_c_ice): (f64, f64),
) -> String {
    let Prisms {
        realisations,
        results,
        probe_ratio,
        imperfect,
        ..
    } = prisms;
    let spec = CompressionSpec::default();
    let e_lattice = m.lattice_modulus();
    let ratio_ref = sigma_c_ice / sigma_f_ice;
    let text = |c: &CompressionResult| match c.strength() {
        Some(s) => format!("{:.3}", s / 1e6),
        None => format!(
            "not reached (> {:.2} at ε = {:.2} %)",
            c.peak_stress / 1e6,
            c.strain_at_peak * 100.0
        ),
    };
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Prism h × h × {}·h of the default micro-parameters, loaded along x (in the plane of the sheet) \
         between two frictionless rigid plane platens (penalty stiffness E·π·r/2), one fixed and one moving; \
         no water, no gravity, local damping α = {}. The platen speed reaches the strain 4·σb/E_lattice after \
         {} lowest axial periods 4L/c. Strain is measured between the end columns of particles. \
         Every particle centre carries a seeded random offset of up to ±{}·d (seeds from {}), except along x \
         on the two end faces, which stay plane; the test stops at ε = {} % if the prism has not failed.\n",
        spec.length_ratio,
        spec.local_damping,
        spec.loading_periods,
        spec.imperfection,
        spec.seed,
        spec.strain_limit * 100.0
    );
    let _ = writeln!(
        body,
        "Each size runs {realisations} prisms with the seeds {}…{}; σc is their mean ± the sample standard \
         deviation, E and the first-break stress are means, particles, steps and the rate are per prism.\n",
        spec.seed,
        spec.seed + *realisations as u64 - 1
    );
    let _ = writeln!(
        body,
        "| h/d | L [m] | particles | steps | ε̇ [1/s] | σc [MPa] | σc of each seed [MPa] | first break [MPa] | E [GPa] | E/(π/4·E) | σc/σf | wall [s] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (r, c) in results.iter() {
        let Some(first) = c.runs.first() else {
            continue;
        };
        let each: Vec<String> = c.runs.iter().map(&text).collect();
        let _ = writeln!(
            body,
            "| {r} | {:.3} | {} | {} | {:.2e} | {} | {} | {:.3} | {:.4} | {:.4} | {} | {:.1} |",
            first.length,
            first.particles,
            first.steps,
            first.strain_rate,
            c.strength().map_or("not reached".into(), |s| format!(
                "{:.3} ± {:.2}",
                s / 1e6,
                c.strength_sd() / 1e6
            )),
            each.join(", "),
            c.first_break_stress() / 1e6,
            c.modulus() / 1e9,
            c.modulus() / e_lattice,
            c.strength()
                .map_or("-".into(), |s| format!("{:.2}", s / sigma_f)),
            c.wall_s()
        );
    }
    let _ = writeln!(
        body,
        "\nσc/σf uses σf of the largest beam of the bending section ({:.4} MPa). The scenario's own \
         strengths are σf = {:.3} MPa (brine volume, Timco & O'Brien 1994) and σc = {:.3} MPa (Timco & \
         Frederking 1990 at ε̇ = 10⁻³ 1/s), a ratio of {:.2}. Imperfection amplitude against the result \
         (h/d = {probe_ratio}):\n\n| imperfection [d] | σc [MPa] | E [GPa] |\n|---|---|---|",
        sigma_f / 1e6,
        sigma_f_ice / 1e6,
        sigma_c_ice / 1e6,
        ratio_ref
    );
    for (a, c) in imperfect.iter() {
        let _ = writeln!(body, "| {a} | {} | {:.4} |", text(c), c.modulus / 1e9);
    }
    let _ = writeln!(
        body,
        "\nA perfect cubic lattice compressed along a lattice row has no Poisson effect: the bonds along the \
         load are compressed and no bond is in tension or shear. With \"mohr-coulomb\" bonds they crush at \
         π/4·σcb, but the columns of spheres then carry the load on by contact, so the perfect prism does not \
         fail either. Small imperfections (with the radii shrunk to the nearest-neighbour half distance, so \
         that no pair overlaps) incline the bonds; the prism then fails by shear and tension of the inclined \
         bonds once the columns deflect sideways, at a stress that depends on the imperfection and not on \
         σcb. Rough platen faces (offsets along x at the ends) would instead crush the most protruding \
         particle first, which is why the end faces are kept plane. σc scatters between realisations of the \
         imperfection, so the mean over seeds, not a single prism, is what converges with h/d. The \
         hexagonal lattice, whose σc does follow σcb, is documented in docs/calibration.md."
    );
    body
}

/// Writes the compression section's plots: the stress–strain curves and σc and E against the
/// size.
fn compression_plots(
    dir: &Path,
    m: &Micro,
    ratios: &[f64],
    prisms: &Prisms,
    r_big: f64,
    sigma_c_ice: f64,
) -> Result<Vec<PathBuf>, CaseError> {
    let results = &prisms.results;
    let spec = CompressionSpec::default();
    let e_lattice = m.lattice_modulus();
    let curves = save_chart(
        dir,
        "strength_compression.png",
        &Chart {
            title: "Uniaxial compression: stress against strain".into(),
            x_label: "strain [%]".into(),
            y_label: "stress [MPa]".into(),
            series: results
                .iter()
                .take(6)
                .filter_map(|(r, c)| {
                    let run = c.runs.first()?;
                    Some(Series::line(
                        format!("h/d = {r}, seed {}", spec.seed),
                        run.curve
                            .iter()
                            .map(|&(e, s)| (e * 100.0, s / 1e6))
                            .collect(),
                    ))
                })
                .collect(),
        },
    )?;
    let convergence = save_chart(
        dir,
        "strength_compression_convergence.png",
        &Chart {
            title: "Compressive strength and modulus against specimen size".into(),
            x_label: "thickness / particle diameter h/d [-]".into(),
            y_label: "σc [MPa], E [100 MPa]".into(),
            series: vec![
                Series::markers(
                    "DEM σc (mean over seeds)",
                    results
                        .iter()
                        .filter_map(|(r, c)| Some((*r, c.strength()? / 1e6)))
                        .collect(),
                ),
                Series::markers(
                    "DEM E / 100 MPa",
                    results
                        .iter()
                        .map(|(r, c)| (*r, c.modulus() / 1e8))
                        .collect(),
                ),
                Series::line(
                    "π/4·E / 100 MPa",
                    vec![(ratios[0], e_lattice / 1e8), (r_big, e_lattice / 1e8)],
                ),
                Series::line(
                    "scenario σc (Timco & Frederking 1990)",
                    vec![(ratios[0], sigma_c_ice / 1e6), (r_big, sigma_c_ice / 1e6)],
                ),
            ],
        },
    )?;
    Ok(vec![curves, convergence])
}

/// The compression section's checks: the perfect prism's modulus, σc's independence of the
/// rate, and σc and σc/σf of the largest size against sea ice.
fn compression_checks(
    m: &Micro,
    prisms: &Prisms,
    (r_big, big): (f64, &CompressionSeries),
    sigma_f: f64,
    (sigma_f_ice, sigma_c_ice): (f64, f64),
) -> Vec<Check> {
    let Prisms {
        realisations,
        probe_ratio,
        imperfect,
        rate,
        ..
    } = prisms;
    let e_lattice = m.lattice_modulus();
    let ratio_ref = sigma_c_ice / sigma_f_ice;
    let (lo, hi) = RATIO_RANGE;
    // The lattice modulus is a property of the perfect lattice (the imperfect prism's shrunk
    // radii leave gaps and soften it), so the analytic check takes the perfect probe prism.
    let perfect_modulus = imperfect
        .iter()
        .find(|(a, _)| *a == 0.0)
        .map_or(f64::NAN, |(_, c)| c.modulus);
    let mut checks = vec![Check {
        name: format!("perfect prism modulus, h/d = {probe_ratio}"),
        unit: "Pa".into(),
        measured: perfect_modulus,
        reference: e_lattice,
        source: "cubic lattice π/4·λ²·E".into(),
        band: Band::Relative(0.10),
        kind: Kind::Analytic,
    }];
    if let Some((normal, slow)) = &rate {
        checks.push(Check {
            name: format!("σc at half the loading rate, h/d = {probe_ratio}"),
            unit: "Pa".into(),
            measured: slow.strength().unwrap_or(f64::NAN),
            reference: normal.strength().unwrap_or(f64::NAN),
            source: "quasi-static: σc independent of the rate (the peak follows a sudden collapse, so a few % of scatter)".into(),
            band: Band::Relative(0.05),
            kind: Kind::Comparison,
        });
    }
    // A prism that did not fail has no strength: its checks carry NaN, which fails the band
    // (reported, these are comparisons) instead of a made-up number.
    let sigma_c = big.strength().unwrap_or(f64::NAN);
    checks.push(Check {
        name: format!("compressive strength σc (mean of {realisations} seeds), h/d = {r_big}"),
        unit: "Pa".into(),
        measured: sigma_c,
        reference: sigma_c_ice,
        source: "scenario σc (Timco & Frederking 1990, ε̇ = 1e-3 1/s)".into(),
        band: Band::Relative(0.3),
        kind: Kind::Comparison,
    });
    checks.push(Check {
        name: format!("σc/σf against the scenario's, h/d = {r_big}"),
        unit: "-".into(),
        measured: sigma_c / sigma_f,
        reference: ratio_ref,
        source: "scenario σc/σf (Timco & Frederking 1990 over Timco & O'Brien 1994)".into(),
        band: Band::Relative(0.3),
        kind: Kind::Comparison,
    });
    // The middle of the sea-ice range, with the band spanning the range.
    let mid = 0.5 * (lo + hi);
    checks.push(Check {
        name: format!("σc/σf in the sea-ice range, h/d = {r_big}"),
        unit: "-".into(),
        measured: sigma_c / sigma_f,
        reference: mid,
        source: format!(
            "first-year sea ice σc/σf ≈ {lo}–{hi} (Timco & Weeks 2010); reference: mid-range"
        ),
        band: Band::Range { lo, hi },
        kind: Kind::Comparison,
    });
    checks
}

#[cfg(test)]
mod tests {
    // Rule pinned: the quick strength cases produce the two sections with their analytic
    // checks passing and their plots written.
    use super::*;

    #[test]
    fn quick_strength_sections() {
        let dir = tempfile::tempdir().unwrap();
        let opts = SuiteOptions {
            quick: true,
            threads: 1,
            backend: None,
        };
        let t = Instant::now();
        let sections = all(&opts, dir.path(), &mut |l| eprintln!("{l}")).unwrap();
        eprintln!("quick strength cases: {:.1} s", t.elapsed().as_secs_f64());
        assert_eq!(sections.len(), 2);
        assert_eq!(sections[0].title, BENDING);
        assert_eq!(sections[1].title, COMPRESSION);
        for s in &sections {
            for c in &s.checks {
                eprintln!(
                    "{}: {:.4e} vs {:.4e} {} ({:?}, passed {})",
                    c.name,
                    c.measured,
                    c.reference,
                    c.unit,
                    c.kind,
                    c.passed()
                );
                if c.kind == Kind::Analytic {
                    assert!(c.passed(), "{c:?}");
                }
            }
            for p in &s.plots {
                assert!(dir.path().join(p).is_file(), "{}", p.display());
            }
        }
    }
}
