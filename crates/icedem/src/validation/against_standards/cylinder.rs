//! Level ice crushing on a vertical cylinder over a sweep of thickness h and diameter D:
//! DEM mean and peak loads against ISO 19906 A.8.2.4.3 and Korzhavin, and the exponents of
//! power laws F ∝ h^a·(D/h)^b fitted to the DEM loads and to the standards alike.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::dem::{load_stats, run_case, LoadStats};
use super::fit::{power_law_fit, PowerLaw};
use super::{band_word, base_scenario, failed, fmt_kn, write_plot, COMPARISON_BAND};
use crate::output::plots::{Series, PALETTE_RGB};
use crate::scenario::{Scenario, Shape};
use crate::standards::{iso_crushing, korzhavin, IsoCrushingInput, KorzhavinInput};
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

/// Particle layers through the thickness (h/d), as in the templates.
const LAYERS: f64 = 2.0;
/// ISO 19906:2010 A.8.2.4.3 ice strength coefficient for temperate regions (Baltic, Bohai)
/// [Pa]: the model ice is Bohai-like (−10 °C, 5 ‰), so this is the value the checks use.
pub(crate) const CR_TEMPERATE: f64 = 1.8e6;
/// ISO 19906 C_R for Arctic regions [Pa], shown alongside for reference.
pub(crate) const CR_ARCTIC: f64 = 2.8e6;
/// Korzhavin shape factor m for a circular face [-].
const KORZHAVIN_M: f64 = 0.9;
/// Korzhavin contact factor k [-] (upper end of 0.3–0.5: full contact in continuous crushing).
const KORZHAVIN_K: f64 = 0.5;
/// Accepted difference of a fitted exponent from the standard's [-]: ISO's own thickness
/// exponent n moves by 0.14 over h = 0.15–0.35 m and field-data regressions scatter by
/// ±0.1–0.2, so closer agreement would not be meaningful.
const EXPONENT_BAND: f64 = 0.3;

/// The runs of the sweep.
struct Plan {
    /// Ice thicknesses h [m].
    thickness: Vec<f64>,
    /// Cylinder diameters D [m].
    diameter: Vec<f64>,
    /// Drift averaged after the contact spans the full diameter, in diameters [-] (the time
    /// is this × D / V, at least `min_window`).
    window_diameters: f64,
    /// Extra diameters of drift for the narrowest cylinder [-] (its load cycles are short
    /// against the window, ISO's width effect strongest).
    narrow_extra: f64,
    /// Shortest averaging window [s].
    min_window: f64,
}

impl Plan {
    /// The averaging window after full-width contact for diameter `d` at drift `v` [s].
    fn window(&self, d: f64, v: f64) -> f64 {
        let narrowest = self.diameter.iter().cloned().fold(f64::INFINITY, f64::min);
        let n = self.window_diameters
            + if d <= narrowest {
                self.narrow_extra
            } else {
                0.0
            };
        (n * d / v).max(self.min_window)
    }
}

fn plan(quick: bool) -> Plan {
    if quick {
        Plan {
            thickness: vec![0.3],
            diameter: vec![0.6],
            window_diameters: 0.5,
            narrow_extra: 0.0,
            min_window: 0.3,
        }
    } else {
        // A window of one diameter of drift after full-width contact (two on D = 0.5 m),
        // issue 21 (cost ∝ particles × steps ∝ L·W·T/h³): thinner ice than 0.2 m at two
        // layers would dominate the suite.
        Plan {
            thickness: vec![0.2, 0.3, 0.4],
            diameter: vec![0.5, 1.0, 1.5],
            window_diameters: 1.0,
            narrow_extra: 1.0,
            min_window: 0.5,
        }
    }
}

/// One run's inputs and results.
struct Point {
    h: f64,
    d: f64,
    particles: usize,
    steps: u64,
    dt: f64,
    duration: f64,
    wall_s: f64,
    stats: LoadStats,
    /// Mean from the first time the load reaches 10 % of its peak, full-width or not [N].
    contact_mean: f64,
    /// Indentation when the peak came [m].
    peak_indentation: f64,
    /// Bonds broken at the end / bonds at the start [-].
    broken_fraction: f64,
    /// Crushing pressure pc [Pa], if the crushing contact is on.
    pc: Option<f64>,
    /// Mean Fx carried by contacts held at the crushing limit over the window [N].
    crushing_mean: f64,
    /// Ice volume crushed at the cylinder [m³] and particles removed [-].
    crushed_volume: f64,
    removed: u64,
    iso: f64,
    iso_arctic: f64,
    korzhavin: f64,
}

/// The quick suite's one cylinder (the first thickness and diameter of the quick plan, its
/// window) and the time its full-width contact starts [s]: the time-step study runs the same
/// case, so that at Tbc/50 it is the same run.
pub(crate) fn quick_case(base: &Scenario) -> Result<(Scenario, f64), String> {
    let plan = plan(true);
    let v = base.ice.level.as_ref().map_or(1.0, |l| l.velocity.x);
    let (h, d) = (plan.thickness[0], plan.diameter[0]);
    scenario(base, h, d, plan.window(d, v))
}

/// The level-cylinder template with thickness `h`, particle diameter h/2, a cylinder of
/// diameter `d`, a sheet 4·D wide whose leading edge starts one particle diameter from the
/// cylinder, and a duration that covers the growth of the contact to the full diameter plus
/// `window`. Returns the scenario and the time the contact spans the diameter [s].
pub(crate) fn scenario(
    base: &Scenario,
    h: f64,
    d: f64,
    window: f64,
) -> Result<(Scenario, f64), String> {
    let mut s = base.clone();
    let level = s
        .ice
        .level
        .as_mut()
        .ok_or("the level-cylinder template has no level ice")?;
    let v = level.velocity.x;
    if v.is_nan() || v <= 0.0 {
        return Err("the level-cylinder template's ice does not drift towards +x".into());
    }
    let dp = h / LAYERS;
    let r = 0.5 * d;
    let gap = dp;
    // A flat edge meeting a circle: the contact chord reaches the full diameter once the
    // indentation equals the radius; the template's start-up ramp delays the sheet.
    let full_contact = crate::model::travel_time(gap + r, v, level.ramp_time);
    let duration = full_contact + window;
    // The ice still in front of the anchored back edge at the end: D plus a few h, so the
    // crushing zone stays clear of the boundary springs.
    let length = v * duration + d + 4.0 * h;
    let width = 4.0 * d;
    level.thickness = h;
    level.particle_diameter = dp;
    level.length = length;
    level.width = width;
    level.position = [-(r + gap) - length, -0.5 * width];
    level.kb_kn = 1.0;
    match &mut s.structure.shape {
        Shape::Cylinder { radius, .. } => *radius = r,
        _ => return Err("the level-cylinder template's structure is not a cylinder".into()),
    }
    s.run.duration = duration;
    s.run.output_interval = 0.005;
    s.run.frame_interval = duration;
    s.title = format!("Validation: level ice h = {h} m on a cylinder D = {d} m");
    Ok((s, full_contact))
}

fn iso(h: f64, w: f64, cr: f64) -> Result<f64, String> {
    iso_crushing(&IsoCrushingInput { h, w, cr })
        .map(|b| b.total)
        .map_err(|e| e.to_string())
}

fn korz(h: f64, d: f64, sigma_c: f64) -> Result<f64, String> {
    korzhavin(&KorzhavinInput {
        h,
        d,
        sigma_c,
        m: KORZHAVIN_M,
        k: KORZHAVIN_K,
    })
    .map(|b| b.total)
    .map_err(|e| e.to_string())
}

const TITLE: &str = "Level ice on a vertical cylinder against ISO 19906 and Korzhavin";

/// Runs the sweep and returns its section.
pub(crate) fn section(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<Section, CaseError> {
    let started = Instant::now();
    let plan = plan(opts.quick);
    let base = base_scenario("level-cylinder")?;
    let sigma_c = base.ice.compressive_strength;
    let mut points = Vec::new();
    for &h in &plan.thickness {
        for &d in &plan.diameter {
            points.push(run_point(opts, dir, log, &base, &plan, (h, d))?);
        }
    }
    let mut checks = load_checks(&points, sigma_c);
    let fits = fit_exponents(&points);
    checks.extend(exponent_checks(&points, &fits));
    let plots = plots(&points, sigma_c, dir)?;
    let body = body(
        opts,
        &plan,
        &points,
        &fits,
        &checks,
        sigma_c,
        started.elapsed().as_secs_f64(),
    );
    Ok(Section {
        title: TITLE.into(),
        body,
        checks,
        plots,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// Runs the sweep's case of ice thickness h and cylinder diameter D [m] and measures it.
fn run_point(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
    base: &Scenario,
    plan: &Plan,
    (h, d): (f64, f64),
) -> Result<Point, CaseError> {
    let sigma_c = base.ice.compressive_strength;
    let v = base.ice.level.as_ref().map_or(1.0, |l| l.velocity.x);
    let (s, full_contact) =
        scenario(base, h, d, plan.window(d, v)).map_err(|m| failed(TITLE, m))?;
    let name = format!("cylinder_h{h}_D{d}");
    let run = run_case(&s, &name, dir, opts)?;
    let stats = load_stats(&run.time, &run.fx, full_contact)
        .ok_or_else(|| failed(TITLE, format!("{name}: the ice never loaded the cylinder")))?;
    let contact_mean = load_stats(&run.time, &run.fx, 0.0).map_or(f64::NAN, |c| c.mean);
    let in_window: Vec<f64> = run
        .time
        .iter()
        .zip(&run.crushing_fx)
        .filter(|(&t, _)| t >= stats.from)
        .map(|(_, &f)| f)
        .collect();
    let crushing_mean = in_window.iter().sum::<f64>() / in_window.len().max(1) as f64;
    // Indentation when the peak came: drift since first contact (at gap / V, the gap
    // being one particle diameter).
    let v = s.ice.level.as_ref().map_or(0.0, |l| l.velocity.x);
    let t_peak = run
        .time
        .iter()
        .zip(&run.fx)
        .find(|(_, &f)| f >= stats.peak)
        .map_or(f64::NAN, |(&t, _)| t);
    let peak_indentation = v * t_peak - h / LAYERS;
    let broken_fraction = run.broken as f64 / run.bonds.max(1) as f64;
    log(&format!(
        "{name}: {} particles, {} steps, mean {:.1} kN, peak {:.1} kN, {:.1} s",
        run.particles,
        run.steps,
        stats.mean / 1e3,
        stats.peak / 1e3,
        run.wall_s
    ));
    Ok(Point {
        h,
        d,
        particles: run.particles,
        steps: run.steps,
        dt: run.dt,
        duration: s.run.duration,
        wall_s: run.wall_s,
        stats,
        contact_mean,
        peak_indentation,
        broken_fraction,
        pc: run.crushing_pressure,
        crushing_mean,
        crushed_volume: run.crushed_volume,
        removed: run.removed,
        iso: iso(h, d, CR_TEMPERATE).map_err(|m| failed(TITLE, m))?,
        iso_arctic: iso(h, d, CR_ARCTIC).map_err(|m| failed(TITLE, m))?,
        korzhavin: korz(h, d, sigma_c).map_err(|m| failed(TITLE, m))?,
    })
}

/// The mean and peak load of each run against ISO 19906 and Korzhavin.
fn load_checks(points: &[Point], sigma_c: f64) -> Vec<Check> {
    let mut checks = Vec::new();
    for p in points {
        let case = format!("cylinder h = {} m, D = {} m", p.h, p.d);
        let iso_src = format!("ISO 19906:2010 A.8.2.4.3, C_R = {} MPa", CR_TEMPERATE / 1e6);
        let korz_src = format!(
            "Korzhavin, m = {KORZHAVIN_M}, k = {KORZHAVIN_K}, σc = {:.2} MPa",
            sigma_c / 1e6
        );
        for (what, measured) in [("mean", p.stats.mean), ("peak", p.stats.peak)] {
            for (std_name, reference, source) in [
                ("ISO 19906", p.iso, &iso_src),
                ("Korzhavin", p.korzhavin, &korz_src),
            ] {
                checks.push(Check {
                    name: format!("{case}: {what} Fx vs {std_name}"),
                    unit: "N".into(),
                    measured,
                    reference,
                    source: source.clone(),
                    band: COMPARISON_BAND,
                    kind: Kind::Comparison,
                });
            }
        }
    }

    checks
}

/// Power laws fitted the same way to the DEM's loads and to the standards' at the same
/// (h, D): DEM mean, DEM peak, ISO 19906, Korzhavin.
fn fit_exponents(points: &[Point]) -> Vec<(&'static str, Option<PowerLaw>)> {
    // Exponents, fitted the same way to the DEM and to the standards at the same (h, D).
    let fit_of = |f: &dyn Fn(&Point) -> f64| {
        power_law_fit(&points.iter().map(|p| (p.h, p.d, f(p))).collect::<Vec<_>>())
    };
    vec![
        ("DEM mean", fit_of(&|p| p.stats.mean)),
        ("DEM peak", fit_of(&|p| p.stats.peak)),
        ("ISO 19906", fit_of(&|p| p.iso)),
        ("Korzhavin", fit_of(&|p| p.korzhavin)),
    ]
}

/// The DEM's fitted exponents against the standards'.
fn exponent_checks(points: &[Point], fits: &[(&str, Option<PowerLaw>)]) -> Vec<Check> {
    let mut checks = Vec::new();
    // The exponents of the mean (the steady crushing load the standards describe) and of
    // the peak, each against both standards.
    for (load, dem) in [("mean", fits[0].1), ("peak", fits[1].1)] {
        let (Some(dem), Some(iso_fit), Some(korz_fit)) = (dem, fits[2].1, fits[3].1) else {
            continue;
        };
        for (std_name, s) in [("ISO 19906", iso_fit), ("Korzhavin", korz_fit)] {
            for (sym, m, r) in [("a (of h)", dem.a, s.a), ("b (of D/h)", dem.b, s.b)] {
                checks.push(Check {
                    name: format!("cylinder sweep: exponent {sym}, DEM {load} vs {std_name}"),
                    unit: "-".into(),
                    measured: m,
                    reference: r,
                    source: format!(
                        "least-squares fit of {std_name} over the same {} (h, D)",
                        points.len()
                    ),
                    band: Band::Absolute(EXPONENT_BAND),
                    kind: Kind::Comparison,
                });
            }
        }
    }

    checks
}

fn plots(points: &[Point], sigma_c: f64, dir: &Path) -> Result<Vec<PathBuf>, CaseError> {
    let mut hs: Vec<f64> = points.iter().map(|p| p.h).collect();
    let mut ds: Vec<f64> = points.iter().map(|p| p.d).collect();
    for v in [&mut hs, &mut ds] {
        v.sort_by(|a, b| a.total_cmp(b));
        v.dedup();
    }
    let span = |v: &[f64]| -> Vec<f64> {
        let (lo, hi) = (v[0] * 0.8, v[v.len() - 1] * 1.2);
        (0..=24).map(|k| lo + (hi - lo) * k as f64 / 24.0).collect()
    };
    let kn = 1e-3;
    // Against h, per D: the DEM peaks and steady means (markers) and ISO (line), in one
    // colour per D; against D, per h: the same with Korzhavin.
    let colour = |k: usize| PALETTE_RGB[k % PALETTE_RGB.len()];
    let mut vs_h = Vec::new();
    for (k, &d) in ds.iter().enumerate() {
        let of_d = || points.iter().filter(move |p| p.d == d);
        vs_h.push(
            Series::markers(
                format!("DEM peak, D = {d} m"),
                of_d().map(|p| (p.h, p.stats.peak * kn)).collect(),
            )
            .colored(colour(k)),
        );
        vs_h.push(
            Series::markers(
                format!("DEM steady mean, D = {d} m"),
                of_d().map(|p| (p.h, p.stats.mean * kn)).collect(),
            )
            .colored(colour(k)),
        );
        let line = span(&hs)
            .into_iter()
            .filter_map(|h| iso(h, d, CR_TEMPERATE).ok().map(|f| (h, f * kn)))
            .collect();
        vs_h.push(
            Series::line(format!("ISO 19906 (C_R 1.8 MPa), D = {d} m"), line).colored(colour(k)),
        );
    }
    let mut vs_d = Vec::new();
    for (k, &h) in hs.iter().enumerate() {
        let of_h = || points.iter().filter(move |p| p.h == h);
        vs_d.push(
            Series::markers(
                format!("DEM peak, h = {h} m"),
                of_h().map(|p| (p.d, p.stats.peak * kn)).collect(),
            )
            .colored(colour(k)),
        );
        vs_d.push(
            Series::markers(
                format!("DEM steady mean, h = {h} m"),
                of_h().map(|p| (p.d, p.stats.mean * kn)).collect(),
            )
            .colored(colour(k)),
        );
        let line = span(&ds)
            .into_iter()
            .filter_map(|d| korz(h, d, sigma_c).ok().map(|f| (d, f * kn)))
            .collect();
        vs_d.push(Series::line(format!("Korzhavin, h = {h} m"), line).colored(colour(k)));
    }
    // Ratios against D/h with the accepted band.
    let ratio = |f: &dyn Fn(&Point) -> (f64, f64)| -> Vec<(f64, f64)> {
        points
            .iter()
            .map(|p| {
                let (m, r) = f(p);
                (p.d / p.h, m / r)
            })
            .collect()
    };
    let (lo, hi) = match COMPARISON_BAND {
        Band::Ratio { lo, hi } => (lo, hi),
        _ => (0.5, 2.0),
    };
    let x_max = points.iter().map(|p| p.d / p.h).fold(0.0, f64::max) * 1.1;
    let ratios = vec![
        Series::markers("mean / ISO 19906", ratio(&|p| (p.stats.mean, p.iso))),
        Series::markers("mean / Korzhavin", ratio(&|p| (p.stats.mean, p.korzhavin))),
        Series::markers("peak / ISO 19906", ratio(&|p| (p.stats.peak, p.iso))),
        Series::markers("peak / Korzhavin", ratio(&|p| (p.stats.peak, p.korzhavin))),
        Series::line("accepted band", vec![(0.0, lo), (x_max, lo)]),
        Series::line("accepted band (upper)", vec![(0.0, hi), (x_max, hi)]),
    ];
    Ok(vec![
        write_plot(
            dir,
            "standards_cylinder_vs_h.png",
            "Cylinder: DEM peak and steady mean against ISO 19906, by thickness",
            "ice thickness h [m]",
            "Fx [kN]",
            vs_h,
        )?,
        write_plot(
            dir,
            "standards_cylinder_vs_d.png",
            "Cylinder: DEM peak and steady mean against Korzhavin, by diameter",
            "cylinder diameter D [m]",
            "Fx [kN]",
            vs_d,
        )?,
        write_plot(
            dir,
            "standards_cylinder_ratio.png",
            "Cylinder: DEM / standard against aspect ratio",
            "D/h [-]",
            "DEM / standard [-]",
            ratios,
        )?,
    ])
}

fn body(
    opts: &SuiteOptions,
    plan: &Plan,
    points: &[Point],
    fits: &[(&str, Option<PowerLaw>)],
    checks: &[Check],
    sigma_c: f64,
    wall_s: f64,
) -> String {
    let mut b = setup_text(opts, plan, sigma_c);
    runs_table(&mut b, points);
    crushing_table(&mut b, points);
    fits_text(&mut b, points, fits);
    let early = points
        .iter()
        .filter(|p| p.peak_indentation < 0.5 * p.d)
        .count();
    if early > 0 {
        let _ = writeln!(
            b,
            "In {early} of {} runs the peak came before the contact spanned the diameter \
             (indentation < D/2): the sheet carried the load until it failed over a large area \
             at once (see the broken-bond fraction); the steady mean measures the load after \
             that, once the contact spans D.\n",
            points.len()
        );
    } else {
        b.push_str("In every run the peak came after the contact spanned the diameter.\n\n");
    }
    let inside = checks.iter().filter(|c| c.passed()).count();
    let _ = writeln!(
        b,
        "Outcome: {inside} of {} comparisons inside their band ({}). Total wall time of the \
         sweep: {wall_s:.1} s.",
        checks.len(),
        band_word(checks)
    );
    b
}

/// The section's set-up paragraphs: the runs, the averaging and the standards' inputs.
fn setup_text(opts: &SuiteOptions, plan: &Plan, sigma_c: f64) -> String {
    let mut b = String::new();
    if opts.quick {
        b.push_str(
            "**Quick mode: one small run; the figures are indicative only.** The full suite \
             runs the 3 × 3 sweep and the exponent fits.\n\n",
        );
    }
    let _ = writeln!(
        b,
        "Set-up: the `level-cylinder` template (ice −10 °C, 5 ‰, drift V = 1 m/s, far edges \
         anchored, Kb/Kn = 1: an infinite sheet pushed at V) with h ∈ {{{}}} m and D ∈ {{{}}} m; \
         particle diameter d = h/{LAYERS} (two layers, as in the templates); sheet width 4·D; \
         leading edge one particle diameter from the cylinder. The mean is taken over the \
         output intervals (5 ms) from the later of full-width contact (indentation = D/2) and \
         the first time the load reaches 10 % of its peak, for {} diameters of drift ({} on the \
         narrowest cylinder, at least {} s: the steady crushing load ISO and Korzhavin \
         describe; the checks use it); the contact mean, from the first 10 % of the peak on, \
         includes the loading before full contact; the peak is the largest 5 ms mean.\n",
        join(&plan.thickness),
        join(&plan.diameter),
        plan.window_diameters,
        plan.window_diameters + plan.narrow_extra,
        plan.min_window
    );
    let _ = writeln!(
        b,
        "Standards: ISO 19906 with C_R = {} MPa (the ISO value for temperate regions such as \
         the Baltic and Bohai, matching the model's Bohai-like ice; the Arctic value \
         {} MPa is listed too); Korzhavin F = I·m·k·σc·D·h with m = {KORZHAVIN_M} \
         (circular), k = {KORZHAVIN_K}, σc = {:.2} MPa (the scenario's compressive strength, \
         Timco & Frederking 1990 at 10⁻³ s⁻¹). Accepted band for a DEM load against a \
         crushing formula: {} (crushing formulas themselves scatter by about a factor of two \
         against field data).\n",
        CR_TEMPERATE / 1e6,
        CR_ARCTIC / 1e6,
        sigma_c / 1e6,
        COMPARISON_BAND.describe()
    );
    b
}

/// Appends the table of runs, their loads and the standards' to `b`.
fn runs_table(b: &mut String, points: &[Point]) {
    b.push_str(
        "| h [m] | D [m] | D/h | particles | Δt [s] | steps | duration [s] | mean from [s] | \
         DEM contact mean [kN] | DEM mean [kN] | DEM peak [kN] | ISO C_R 1.8 [kN] | ISO C_R 2.8 [kN] | Korzhavin [kN] | \
         mean/ISO | peak/ISO | mean/Korzh. | peak/Korzh. | indentation at peak [m] | bonds broken [%] | wall [s] |\n",
    );
    b.push_str(
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for p in points {
        let _ = writeln!(
            b,
            "| {} | {} | {:.2} | {} | {:.3e} | {} | {:.3} | {:.3} | {} | {} | {} | {} | {} | {} | \
             {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.0} | {:.1} |",
            p.h,
            p.d,
            p.d / p.h,
            p.particles,
            p.dt,
            p.steps,
            p.duration,
            p.stats.from,
            fmt_kn(p.contact_mean),
            fmt_kn(p.stats.mean),
            fmt_kn(p.stats.peak),
            fmt_kn(p.iso),
            fmt_kn(p.iso_arctic),
            fmt_kn(p.korzhavin),
            p.stats.mean / p.iso,
            p.stats.peak / p.iso,
            p.stats.mean / p.korzhavin,
            p.stats.peak / p.korzhavin,
            p.peak_indentation,
            100.0 * p.broken_fraction,
            p.wall_s
        );
    }
    b.push('\n');
}

/// Appends the crushing contact's figures of each run to `b` (where it is on).
fn crushing_table(b: &mut String, points: &[Point]) {
    if points.iter().any(|p| p.pc.is_some()) {
        b.push_str(
            "The crushing contact at the cylinder (SPEC §2.4b): pc, the contact fraction \
             mean / (pc·h·D) (1 for a uniform pressure pc over the nominal area; a row of \
             spheres crushed from first touch until the wall reaches each centre gives \
             pc·πR²/3 per (2R)² of a cubic face, π/12 ≈ 0.26: tests/crushing.rs), the share of the mean carried by contacts held at the limit, the \
             ice volume crushed and the particles removed:\n\n\
             | h [m] | D [m] | pc [MPa] | mean/(pc·h·D) | held share of the mean | crushed [m³] | removed |\n\
             |---|---|---|---|---|---|---|\n",
        );
        for p in points {
            let Some(pc) = p.pc else { continue };
            let _ = writeln!(
                b,
                "| {} | {} | {:.2} | {:.3} | {:.2} | {:.4} | {} |",
                p.h,
                p.d,
                pc / 1e6,
                p.stats.mean / (pc * p.h * p.d),
                p.crushing_mean / p.stats.mean,
                p.crushed_volume,
                p.removed
            );
        }
        b.push('\n');
    }
}

/// Appends the fitted power laws to `b` (with at least three runs).
fn fits_text(b: &mut String, points: &[Point], fits: &[(&str, Option<PowerLaw>)]) {
    if points.len() >= 3 {
        b.push_str(
            "Power laws F = C·h^a·(D/h)^b fitted by least squares on ln F over the runs (the \
             standards fitted the same way at the same (h, D), so the exponents compare like \
             for like; ISO's n varies with h, hence its fitted a is an average):\n\n\
             | load | C [MN] | a (of h) | b (of D/h) |\n|---|---|---|---|\n",
        );
        for (name, f) in fits {
            match f {
                Some(f) => {
                    let _ = writeln!(b, "| {name} | {:.3} | {:.3} | {:.3} |", f.c / 1e6, f.a, f.b);
                }
                None => {
                    let _ = writeln!(b, "| {name} | not fitted (a load ≤ 0) | | |");
                }
            }
        }
        let _ = writeln!(
            b,
            "\nAccepted band for an exponent: ±{EXPONENT_BAND} of the standard's fitted value. The \
             checks compare the exponents of the DEM peaks: the steady means are a few kN of \
             scattered contacts after the sheet's first large failure, and their fit is listed \
             for completeness only.\n"
        );
    } else {
        b.push_str(
            "No exponent fit: it needs at least three runs varying h and D/h (full suite).\n\n",
        );
    }
}

fn join(v: &[f64]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_geometry() {
        let base = base_scenario("level-cylinder").unwrap();
        let (s, full) = scenario(&base, 0.25, 1.0, 0.6).unwrap();
        let level = s.ice.level.as_ref().unwrap();
        assert_eq!(level.particle_diameter, 0.125);
        assert_eq!(level.width, 4.0);
        // Leading edge one particle diameter from the cylinder face (R = 0.5).
        assert!((level.position[0] + level.length + 0.625).abs() < 1e-12);
        // 0.625 m at 1 m/s after a start-up ramp of T: 0.625 s + T/2.
        let ramp = level.ramp_time;
        assert!(ramp > 0.0);
        assert!((full - 0.625 - 0.5 * ramp).abs() < 1e-12);
        assert!((s.run.duration - 1.225 - 0.5 * ramp).abs() < 1e-12);
        assert!(matches!(s.structure.shape, Shape::Cylinder { radius, .. } if radius == 0.5));
        // The edited scenario builds.
        assert!(crate::assemble::build(&s).is_ok());
    }
}
