//! Level ice on an upward 60° cone: DEM mean and peak loads against Croasdale's 2D method
//! (ISO 19906:2010 A.8.2.4.4) and Ralston (1977).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::dem::{load_stats, run_case, CaseRun, LoadStats};
use super::peaks::{failure_peaks, MIN_GAP_H, PEAK_DROP, PEAK_THRESHOLD};
use super::{band_word, base_scenario, comparison, failed, fmt_kn, write_plot, COMPARISON_BAND};
use crate::output::plots::Series;
use crate::scenario::{ConeDirection, Scenario, Shape};
use crate::standards::{croasdale, ralston, Breakdown, CroasdaleInput, RalstonInput};
use crate::validation::{CaseError, Check, Section, SuiteOptions};

/// Particle layers through the thickness (h/d), as in the templates.
const LAYERS: f64 = 2.0;
/// Cone angle from the horizontal [°].
const ANGLE_DEG: f64 = 60.0;
/// Poisson's ratio of the ice for the characteristic length [-] (a usual value for sea ice).
pub(crate) const POISSON: f64 = 0.3;
/// Rubble porosity e for Croasdale [-] (ISO 19906 A.8.2.4.4 suggests about 0.3).
const RUBBLE_POROSITY: f64 = 0.3;
/// Rubble slope angle θ for Croasdale [°] (must stay below the cone angle).
const RUBBLE_ANGLE_DEG: f64 = 45.0;
/// Rubble friction angle φ for Croasdale [°].
const RUBBLE_FRICTION_DEG: f64 = 45.0;

/// Sizes of the cone run.
pub(crate) struct Plan {
    /// Ice thickness h [m].
    thickness: f64,
    /// Sheet width [m].
    width: f64,
    /// Simulated time [s].
    duration: f64,
    /// Sheet still in front of the anchored back edge at the end [m].
    back: f64,
}

pub(crate) fn plan(quick: bool) -> Plan {
    if quick {
        Plan {
            thickness: 0.4,
            width: 3.0,
            duration: 2.2,
            back: 1.0,
        }
    } else {
        // The template's ice (h = 0.25 m, d = 0.125 m), 3·D wide; about 6 min on 2 idle cores.
        Plan {
            thickness: 0.25,
            width: 4.5,
            duration: 3.5,
            back: 2.0,
        }
    }
}

/// What the breaking-length analysis takes from the cone run.
pub(crate) struct ConeOutcome {
    /// The run.
    pub run: CaseRun,
    /// Ice thickness h [m].
    pub h: f64,
    /// Particle diameter d [m].
    pub d: f64,
    /// Ice drift speed V [m/s].
    pub speed: f64,
    /// Characteristic length l_c [m] (Croasdale's Lc).
    pub lc: f64,
    /// Young's modulus used for l_c [Pa].
    pub youngs_modulus: f64,
    /// Failure peaks (indices into the run's history).
    pub peaks: Vec<usize>,
}

pub(crate) struct ConeGeometry {
    waterline: f64,
    shaft: f64,
    top_above_water: f64,
}

pub(crate) fn scenario(base: &Scenario, p: &Plan) -> Result<(Scenario, ConeGeometry), String> {
    let mut s = base.clone();
    let draft = s.ice.density / s.water.density * p.thickness;
    let geometry = match &mut s.structure.shape {
        Shape::Cone {
            direction,
            angle,
            waterline_diameter,
            shaft_diameter,
            ..
        } => {
            *direction = ConeDirection::Upward;
            *angle = ANGLE_DEG.to_radians();
            ConeGeometry {
                waterline: *waterline_diameter,
                shaft: *shaft_diameter,
                top_above_water: 0.5 * (*waterline_diameter - *shaft_diameter) * angle.tan(),
            }
        }
        _ => return Err("the level-cone template's structure is not a cone".into()),
    };
    let level = s
        .ice
        .level
        .as_mut()
        .ok_or("the level-cone template has no level ice")?;
    let v = level.velocity.x;
    if v.is_nan() || v <= 0.0 {
        return Err("the level-cone template's ice does not drift towards +x".into());
    }
    let d = p.thickness / LAYERS;
    // The upward cone widens downward: the sheet's bottom edge meets it at this radius.
    let r_contact = 0.5 * geometry.waterline + draft / ANGLE_DEG.to_radians().tan();
    let length = v * p.duration + p.back;
    level.thickness = p.thickness;
    level.particle_diameter = d;
    level.length = length;
    level.width = p.width;
    level.position = [-(r_contact + d) - length, -0.5 * p.width];
    level.kb_kn = 1.0;
    s.run.duration = p.duration;
    s.run.output_interval = 0.005;
    s.run.frame_interval = p.duration;
    s.title = format!("Validation: level ice h = {} m on a 60° cone", p.thickness);
    Ok((s, geometry))
}

const TITLE: &str = "Level ice on a 60° cone against Croasdale and Ralston";

/// Runs the cone case; returns its section and what the breaking-length analysis needs.
pub(crate) fn section(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<(Section, ConeOutcome), CaseError> {
    let started = Instant::now();
    let plan = plan(opts.quick);
    let base = base_scenario("level-cone")?;
    let (s, geo) = scenario(&base, &plan).map_err(|m| failed(TITLE, m))?;
    let h = plan.thickness;
    let speed = s.ice.level.as_ref().map_or(0.0, |l| l.velocity.x);
    let name = format!("cone_h{h}");
    let run = run_case(&s, &name, dir, opts)?;
    let stats = load_stats(&run.time, &run.fx, 0.0)
        .ok_or_else(|| failed(TITLE, "the ice never loaded the cone"))?;
    log(&format!(
        "{name}: {} particles, {} steps, mean {:.2} kN, peak {:.2} kN, {:.1} s",
        run.particles,
        run.steps,
        stats.mean / 1e3,
        stats.peak / 1e3,
        run.wall_s
    ));
    let loads = standard_loads(&s, h, &geo)?;
    let checks = load_checks(h, &stats, &loads, &geo);
    let peaks = failure_peaks(
        &run.time,
        &run.fx,
        PEAK_THRESHOLD * stats.peak,
        PEAK_DROP,
        MIN_GAP_H * h / speed,
    );
    let plot = plot_history(dir, &run, &peaks, &loads.cro, &loads.ral)?;
    let lc = loads.cro.term("Lc").unwrap_or(f64::NAN);
    let mut b = setup_text(opts, &s, &plan, &geo, &run, &stats);
    loads_text(&mut b, &stats, &loads, &geo, &checks);
    let section = Section {
        title: TITLE.into(),
        body: b,
        checks,
        plots: vec![plot],
        wall_s: started.elapsed().as_secs_f64(),
    };
    let outcome = ConeOutcome {
        run,
        h,
        d: h / LAYERS,
        speed,
        lc,
        youngs_modulus: s.element.youngs_modulus,
        peaks,
    };
    Ok((section, outcome))
}

/// The loads of the standards on the cone: Croasdale with the ice riding up to the cone's
/// top and with breaking only (hr = 0), and Ralston.
struct StandardLoads {
    cro: Breakdown,
    cro_breaking: Breakdown,
    ral: Breakdown,
}

/// The standards' loads for the run's scenario `s` with ice of thickness `h` [m] on the cone
/// `geo`.
fn standard_loads(s: &Scenario, h: f64, geo: &ConeGeometry) -> Result<StandardLoads, CaseError> {
    let cro_in = CroasdaleInput {
        h,
        d: geo.waterline,
        sigma_f: s.ice.flexural_strength,
        e: s.element.youngs_modulus,
        nu: POISSON,
        rho_w: s.water.density,
        rho_i: s.ice.density,
        alpha_deg: ANGLE_DEG,
        mu: s.structure.friction,
        mu_i: s.element.friction,
        h_r: geo.top_above_water,
        porosity: RUBBLE_POROSITY,
        theta_deg: RUBBLE_ANGLE_DEG,
        phi_deg: RUBBLE_FRICTION_DEG,
        cohesion: 0.0,
        g: s.water.gravity,
    };
    let cro = croasdale(&cro_in).map_err(|e| failed(TITLE, e))?;
    let cro_breaking =
        croasdale(&CroasdaleInput { h_r: 0.0, ..cro_in }).map_err(|e| failed(TITLE, e))?;
    let ral_in = RalstonInput {
        h,
        d: geo.waterline,
        d_top: geo.shaft,
        sigma_f: s.ice.flexural_strength,
        rho_i: s.ice.density,
        alpha_deg: ANGLE_DEG,
        mu: s.structure.friction,
        h_ride: h,
        g: s.water.gravity,
    };
    let ral = ralston(&ral_in).map_err(|e| failed(TITLE, e))?;

    Ok(StandardLoads {
        cro,
        cro_breaking,
        ral,
    })
}

/// The DEM's mean and peak load against Croasdale and Ralston.
fn load_checks(h: f64, stats: &LoadStats, loads: &StandardLoads, geo: &ConeGeometry) -> Vec<Check> {
    let StandardLoads { cro, ral, .. } = loads;
    let mut checks = Vec::new();
    let cro_src = format!(
        "Croasdale 2D, ISO 19906:2010 A.8.2.4.4 (hr = {:.2} m)",
        geo.top_above_water
    );
    let ral_src = "Ralston (1977), IEC 61400-3".to_string();
    for (what, measured) in [("mean", stats.mean), ("peak", stats.peak)] {
        checks.push(comparison(
            format!("cone h = {h} m: {what} Fx vs Croasdale"),
            "N",
            measured,
            cro.total,
            cro_src.clone(),
        ));
        checks.push(comparison(
            format!("cone h = {h} m: {what} Fx vs Ralston"),
            "N",
            measured,
            ral.total,
            ral_src.clone(),
        ));
    }
    checks
}

/// The section's set-up paragraphs: the scenario, the run and the standards' inputs.
fn setup_text(
    opts: &SuiteOptions,
    s: &Scenario,
    plan: &Plan,
    geo: &ConeGeometry,
    run: &CaseRun,
    stats: &LoadStats,
) -> String {
    let h = plan.thickness;
    let speed = s.ice.level.as_ref().map_or(0.0, |l| l.velocity.x);
    let mut b = String::new();
    if opts.quick {
        b.push_str("**Quick mode: a small, short run; the figures are indicative only.**\n\n");
    }
    let _ = writeln!(
        b,
        "Set-up: the `level-cone` template (ice −10 °C, 5 ‰, σf = {:.3} MPa; drift V = {speed} m/s; \
         far edges anchored, Kb/Kn = 1) with h = {h} m, d = h/{LAYERS}, a sheet {:.2} m long \
         and {} m wide ({:.1}·D), for {} s; upward cone α = {ANGLE_DEG}°, waterline diameter \
         D = {} m, top (shaft) diameter {} m at {:.2} m above the water, ice–cone friction \
         μ = {}, ice–ice friction μi = {}. {} particles, Δt = {:.3e} s, {} steps, {} of {} bonds \
         broken; wall time {:.1} s. Mean over the 5 ms output intervals from the first time the \
         load reaches 10 % of its peak ({:.3} s on); peak = the largest 5 ms mean.\n",
        s.ice.flexural_strength / 1e6,
        s.ice.level.as_ref().map_or(0.0, |l| l.length),
        plan.width,
        plan.width / geo.waterline,
        plan.duration,
        geo.waterline,
        geo.shaft,
        geo.top_above_water,
        s.structure.friction,
        s.element.friction,
        run.particles,
        run.dt,
        run.steps,
        run.broken,
        run.bonds,
        run.wall_s,
        stats.from
    );
    let _ = writeln!(
        b,
        "Croasdale inputs: E = {:.2} GPa (the element modulus), ν = {POISSON}, hr = {:.2} m (ice \
         rides up to the top of the cone), rubble porosity {RUBBLE_POROSITY}, θ = \
         {RUBBLE_ANGLE_DEG}°, φ = {RUBBLE_FRICTION_DEG}°, no cohesion — a narrow cone in a \
         short run builds no rubble pile of its own, so the rubble terms are small. Ralston: \
         D_T = {} m (shaft), ride-up thickness hR = h. Accepted band: {} (the two methods \
         are design estimates that differ from each other and from field data by up to about that much).\n",
        s.element.youngs_modulus / 1e9,
        geo.top_above_water,
        geo.shaft,
        COMPARISON_BAND.describe()
    );
    b
}

/// Appends the table of loads, the standards' terms and the outcome of `checks` to `b`.
fn loads_text(
    b: &mut String,
    stats: &LoadStats,
    loads: &StandardLoads,
    geo: &ConeGeometry,
    checks: &[Check],
) {
    let StandardLoads {
        cro,
        cro_breaking,
        ral,
    } = loads;
    b.push_str("| load | [kN] | DEM mean / it | DEM peak / it |\n|---|---|---|---|\n");
    let _ = writeln!(b, "| DEM mean | {} | | |", fmt_kn(stats.mean));
    let _ = writeln!(b, "| DEM peak | {} | | |", fmt_kn(stats.peak));
    for (label, total) in [
        ("Croasdale (hr to the cone top)", cro.total),
        ("Croasdale, breaking only (hr = 0)", cro_breaking.total),
        ("Ralston", ral.total),
    ] {
        let _ = writeln!(
            b,
            "| {label} | {} | {:.2} | {:.2} |",
            fmt_kn(total),
            stats.mean / total,
            stats.peak / total
        );
    }
    let _ = writeln!(
        b,
        "\nCroasdale terms: H_B = {} kN (breaking, over the crack-length modified width lc = \
         {:.2} m), H_R = {} kN, H_P = {} kN, H_L = {} kN, H_T = {} kN. Ralston terms: H_B = {} \
         kN, H_R = {} kN. Croasdale's lc = D + π²·Lc/4 is {:.1}·D here: on a narrow cone the \
         2D method's breaking width is mostly the characteristic length. {} gives {:.2} times \
         {}.\n",
        fmt_kn(cro.term("H_B").unwrap_or(f64::NAN)),
        cro.term("lc").unwrap_or(f64::NAN),
        fmt_kn(cro.term("H_R").unwrap_or(f64::NAN)),
        fmt_kn(cro.term("H_P").unwrap_or(f64::NAN)),
        fmt_kn(cro.term("H_L").unwrap_or(f64::NAN)),
        fmt_kn(cro.term("H_T").unwrap_or(f64::NAN)),
        fmt_kn(ral.term("H_B").unwrap_or(f64::NAN)),
        fmt_kn(ral.term("H_R").unwrap_or(f64::NAN)),
        cro.term("lc").unwrap_or(f64::NAN) / geo.waterline,
        if cro.total >= ral.total {
            "Croasdale"
        } else {
            "Ralston"
        },
        cro.total.max(ral.total) / cro.total.min(ral.total),
        if cro.total >= ral.total {
            "Ralston"
        } else {
            "Croasdale"
        },
    );
    let inside = checks.iter().filter(|c| c.passed()).count();
    let _ = writeln!(
        b,
        "Outcome: {inside} of {} comparisons inside their band ({}).",
        checks.len(),
        band_word(checks)
    );
}

fn plot_history(
    dir: &Path,
    run: &CaseRun,
    peaks: &[usize],
    cro: &Breakdown,
    ral: &Breakdown,
) -> Result<PathBuf, CaseError> {
    let kn = 1e-3;
    let t_end = run.time.last().copied().unwrap_or(0.0);
    let series = vec![
        Series::line(
            "DEM Fx (5 ms means)",
            run.time
                .iter()
                .zip(&run.fx)
                .map(|(&t, &f)| (t, f * kn))
                .collect(),
        ),
        Series::markers(
            "failure peaks",
            peaks
                .iter()
                .map(|&i| (run.time[i], run.fx[i] * kn))
                .collect(),
        ),
        Series::line(
            "Croasdale",
            vec![(0.0, cro.total * kn), (t_end, cro.total * kn)],
        ),
        Series::line(
            "Ralston",
            vec![(0.0, ral.total * kn), (t_end, ral.total * kn)],
        ),
    ];
    write_plot(
        dir,
        "standards_cone_fx.png",
        "Cone: ice load history, detected failure peaks and the standards",
        "time [s]",
        "Fx [kN]",
        series,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_geometry() {
        let base = base_scenario("level-cone").unwrap();
        let p = plan(false);
        let (s, geo) = scenario(&base, &p).unwrap();
        let level = s.ice.level.as_ref().unwrap();
        assert_eq!(level.particle_diameter, 0.125);
        // Template cone: 1.5 m at the waterline, 0.6 m shaft: top (0.45 m)·tan 60° above water.
        assert!((geo.top_above_water - 0.45 * 3f64.sqrt()).abs() < 1e-12);
        // The leading edge starts clear of the cone at the sheet's bottom.
        let draft = 900.0 / 1025.0 * 0.25;
        let r = 0.75 + draft / 3f64.sqrt();
        assert!(level.position[0] + level.length < -r);
        assert!(crate::assemble::build(&s).is_ok());
    }
}
