//! What a larger time step costs in accuracy: σf and σc of the virtual strength tests, the
//! mean and peak load on a vertical cylinder and the peak and mean load on the 60° cone, each
//! at Δt = Tbc/50 (the default, SPEC 7), Tbc/25 and Tbc/15.
//!
//! The runs are the small cases of the quick suite (the strength specimens at h/d = 2, the
//! quick cylinder and cone), whatever the mode: the point is the change with Δt, not the
//! comparison with the standards, and each is run three times. Checks (comparisons, ±5 %):
//! σf and σc at Tbc/25 and Tbc/15 against Tbc/50. The loads are reported, not checked: one
//! failure event more or less changes a short run's mean by more than the step does.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::against_standards::dem::{load_stats, run_case};
use super::against_standards::{base_scenario, cone, cylinder};
use super::{failed, Band, CaseError, Check, Kind, Section, SuiteOptions};
use crate::calibrate::{bending, compression_series, BendingSpec, CompressionSpec, Micro};
use crate::scenario::Scenario;

const TITLE: &str = "Time step: Tbc/50, Tbc/25 and Tbc/15";
/// The divisors of Tbc compared [-]; the first is the reference.
const DIVISORS: [f64; 3] = [50.0, 25.0, 15.0];
/// Accepted change of σf and σc from Tbc/50 [-].
const STRENGTH_BAND: f64 = 0.05;

/// One divisor's results.
struct Row {
    divisor: f64,
    dt_cylinder: f64,
    sigma_f: f64,
    sigma_c: f64,
    cylinder_mean: f64,
    cylinder_peak: f64,
    cone_peak: f64,
    cone_mean: f64,
}

/// Runs the time-step section.
pub fn all(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<Section>, CaseError> {
    let started = Instant::now();
    let micro = Micro::defaults().map_err(|e| failed(TITLE, e))?;
    let cyl_base = base_scenario("level-cylinder")?;
    let cone_base = base_scenario("level-cone")?;
    // The quick cylinder of the standards cases (h = 0.3 m, D = 0.6 m, 0.3 s after full
    // contact) and the quick cone: at Tbc/50 the same runs (stepped once per suite).
    let (cylinder, full_contact) = cylinder::quick_case(&cyl_base).map_err(|m| failed(TITLE, m))?;
    let (cone, _) = cone::scenario(&cone_base, &cone::plan(true)).map_err(|m| failed(TITLE, m))?;
    let cases = Cases {
        micro,
        cylinder,
        full_contact,
        cone,
    };
    let rows = DIVISORS
        .into_iter()
        .map(|divisor| row_at(&cases, divisor, opts, dir, log))
        .collect::<Result<Vec<Row>, CaseError>>()?;
    Ok(vec![Section {
        title: TITLE.into(),
        body: body_of(&rows),
        checks: checks_of(&rows),
        plots: Vec::new(),
        wall_s: started.elapsed().as_secs_f64(),
    }])
}

/// What each step of the study runs: the strength tests' micro-parameters and the quick
/// cylinder and cone scenarios of the standards cases.
struct Cases {
    micro: Micro,
    cylinder: Scenario,
    /// When the cylinder is in full-width contact, where its mean load starts [s].
    full_contact: f64,
    cone: Scenario,
}

/// The study's row at Tbc/`divisor`: the bending and compression strengths (h/d = 2, σc the
/// mean of 3 prisms) and the cylinder's and cone's loads, logged as one line.
fn row_at(
    cases: &Cases,
    divisor: f64,
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<Row, CaseError> {
    let m = Micro {
        time_step_divisor: divisor,
        ..cases.micro.clone()
    };
    let b = bending(
        &m,
        &BendingSpec {
            thickness_ratio: 2.0,
            ..BendingSpec::default()
        },
        opts.threads,
    )
    .map_err(|e| failed(TITLE, e))?;
    let c = compression_series(
        &m,
        &CompressionSpec {
            thickness_ratio: 2.0,
            ..CompressionSpec::default()
        },
        3,
        opts.threads,
    )
    .map_err(|e| failed(TITLE, e))?;
    let mut s = cases.cylinder.clone();
    s.run.time_step_divisor = divisor;
    let run = run_case(&s, &format!("time_step_cylinder_{divisor}"), dir, opts)?;
    let cyl_stats = load_stats(&run.time, &run.fx, cases.full_contact)
        .ok_or_else(|| failed(TITLE, "the ice never loaded the cylinder"))?;
    let mut s = cases.cone.clone();
    s.run.time_step_divisor = divisor;
    let cone_run = run_case(&s, &format!("time_step_cone_{divisor}"), dir, opts)?;
    let cone_stats = load_stats(&cone_run.time, &cone_run.fx, 0.0)
        .ok_or_else(|| failed(TITLE, "the ice never loaded the cone"))?;
    log(&format!(
        "Tbc/{divisor}: σf {:.3} MPa, σc {:.3} MPa, cylinder mean {:.1} kN, cone peak {:.1} kN",
        b.flexural_strength / 1e6,
        c.strength().unwrap_or(f64::NAN) / 1e6,
        cyl_stats.mean / 1e3,
        cone_stats.peak / 1e3
    ));
    Ok(Row {
        divisor,
        dt_cylinder: run.dt,
        sigma_f: b.flexural_strength,
        sigma_c: c.strength().unwrap_or(f64::NAN),
        cylinder_mean: cyl_stats.mean,
        cylinder_peak: cyl_stats.peak,
        cone_peak: cone_stats.peak,
        cone_mean: cone_stats.mean,
    })
}

/// The strengths at each larger step against those at the default Tbc/50 (the first row),
/// within [`STRENGTH_BAND`]; the loads are reported, not checked (a different step sends a
/// run down a different sequence of breaks).
fn checks_of(rows: &[Row]) -> Vec<Check> {
    let reference = &rows[0];
    let mut checks = Vec::new();
    for r in &rows[1..] {
        for (what, measured, base) in [
            ("σf", r.sigma_f, reference.sigma_f),
            ("σc", r.sigma_c, reference.sigma_c),
        ] {
            checks.push(Check {
                name: format!("{what} at Tbc/{} against Tbc/50 (h/d = 2)", r.divisor),
                unit: "Pa".into(),
                measured,
                reference: base,
                source: "the same test at the default step".into(),
                band: Band::Relative(STRENGTH_BAND),
                kind: Kind::Comparison,
            });
        }
    }
    checks
}

/// The section's text: the table of every quantity at each step with its ratio to Tbc/50.
fn body_of(rows: &[Row]) -> String {
    let reference = &rows[0];
    let mut body = String::from(
        "Each quantity at three time steps; the ratio is to the default Tbc/50. Strength tests \
         at h/d = 2 (σc: mean of 3 prisms); cylinder h = 0.3 m, D = 0.6 m (mean after \
         full-width contact); cone h = 0.4 m, D = 1.5 m (quick plan; mean over the contact).\n\n\
         | Δt | Δt cylinder [s] | σf [MPa] | σc [MPa] | cylinder mean [kN] | cylinder peak [kN] | cone peak [kN] | cone mean [kN] |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    let ratio = |x: f64, r: f64| format!("{:.3} ({:.2})", x, x / r);
    for r in rows {
        let _ = writeln!(
            body,
            "| Tbc/{} | {:.3e} | {} | {} | {} | {} | {} | {} |",
            r.divisor,
            r.dt_cylinder,
            ratio(r.sigma_f / 1e6, reference.sigma_f / 1e6),
            ratio(r.sigma_c / 1e6, reference.sigma_c / 1e6),
            ratio(r.cylinder_mean / 1e3, reference.cylinder_mean / 1e3),
            ratio(r.cylinder_peak / 1e3, reference.cylinder_peak / 1e3),
            ratio(r.cone_peak / 1e3, reference.cone_peak / 1e3),
            ratio(r.cone_mean / 1e3, reference.cone_mean / 1e3),
        );
    }
    body.push_str(
        "\nA larger step is cheaper in proportion (Tbc/15 takes 30 % of the steps of Tbc/50). \
         The strength tests are quasi-static and change little; the loads of a few failure \
         events change by more, partly from the step and partly because a different step \
         sends the run down a different sequence of breaks.\n",
    );
    body
}

#[cfg(test)]
mod tests {
    // Rule pinned: the study's Tbc/50 runs are the quick suite's cylinder and cone, to the
    // byte of their resolved scenarios, so a quick suite steps each once.
    use super::*;
    use crate::scenario::resolved_toml;

    #[test]
    fn the_default_step_runs_are_the_quick_cases() {
        let base = base_scenario("level-cylinder").unwrap();
        let (quick, _) = cylinder::quick_case(&base).unwrap();
        let mut at_50 = quick.clone();
        at_50.run.time_step_divisor = DIVISORS[0];
        assert_eq!(resolved_toml(&at_50), resolved_toml(&quick));
        let base = base_scenario("level-cone").unwrap();
        let (quick, _) = cone::scenario(&base, &cone::plan(true)).unwrap();
        let mut at_50 = quick.clone();
        at_50.run.time_step_divisor = DIVISORS[0];
        assert_eq!(resolved_toml(&at_50), resolved_toml(&quick));
    }
}
