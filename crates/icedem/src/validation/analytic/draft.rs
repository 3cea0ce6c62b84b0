//! Floating draft: a level-ice floe released with its bottom at the waterline settles to its
//! hydrostatic draft ρi/ρw·h (SPEC §2.3), through the engine (prism buoyancy, drag, bonds).

use std::path::Path;

use super::{failed, save_chart};
use crate::assemble::build;
use crate::engine::Simulation;
use crate::output::plots::{Chart, Series};
use crate::scenario::presets::free_sheet;
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

const CASE: &str = "Floating draft";
/// Accepted relative error of the draft [-].
const TOLERANCE: f64 = 0.02;
/// Simulated time [s]: heave has a period of about 2π√(ρi·h/(ρw·g)) ≈ 1 s and only drag
/// damps it (no wave radiation), so the floe rings for several seconds.
const DURATION: f64 = 12.0;
/// Final stretch averaged for the draft [s] (about four heave periods).
const TAIL: f64 = 4.0;
/// Lattice modulus E [Pa]: the draft does not depend on E (self-weight compresses a soft
/// 2 MPa lattice by ~1e-4 m), and the step is 20× longer than at 1 GPa.
const YOUNGS_MODULUS: f64 = 2e6;
/// Interval of the recorded bottom elevation [s].
const SAMPLE: f64 = 0.02;

/// A floe's settling run.
#[derive(Debug, Clone, PartialEq)]
pub struct DraftRun {
    /// Mean draft over the last `TAIL` seconds (−bottom elevation) [m].
    pub draft: f64,
    /// Hydrostatic draft ρi/ρw·h of the modelled thickness h [m].
    pub expected: f64,
    /// Height the floe was lifted by to put its bottom at the waterline [m].
    pub lift: f64,
    /// Modelled thickness h (layers × d) [m].
    pub thickness: f64,
    /// Particles in the floe [-].
    pub particles: usize,
    /// Time step Δt [s].
    pub dt: f64,
    /// Bottom elevation (lowest particle centre − radius) against time, (t [s], z [m]).
    pub history: Vec<(f64, f64)>,
}

/// A level sheet `length` × `width` × `thickness` [m] of particles of diameter `d` [m]
/// (E = 2 MPa lattice), released at rest with its bottom at the waterline and run for 12 s on
/// `threads` threads; the draft is the mean over the last 4 s.
pub fn floating_draft(
    length: f64,
    width: f64,
    thickness: f64,
    d: f64,
    threads: usize,
) -> Result<DraftRun, CaseError> {
    let mut s = free_sheet(length, width, thickness, d);
    s.element.youngs_modulus = YOUNGS_MODULUS;
    let model = build(&s).map_err(|err| failed(CASE, err))?;
    let mut sim = Simulation::new(&model, threads).map_err(|err| failed(CASE, err))?;
    let bottom = |sim: &Simulation| {
        sim.position
            .iter()
            .zip(&sim.radius)
            .map(|(p, r)| p.z - r)
            .fold(f64::INFINITY, f64::min)
    };
    // Release it with its bottom at the waterline (the builder puts it at its draft).
    let lift = -bottom(&sim);
    for p in sim.position.iter_mut() {
        p.z += lift;
    }
    let steps = (DURATION / model.dt) as u64;
    let tail = (TAIL / model.dt) as u64;
    let every = ((SAMPLE / model.dt) as u64).max(1);
    let (mut sum, mut count) = (0.0, 0u64);
    let mut history = vec![(0.0, bottom(&sim))];
    let mut k = 0u64;
    sim.run(steps, |sim, _| {
        k += 1;
        let z = bottom(sim);
        if k > steps - tail {
            sum += z;
            count += 1;
        }
        if k % every == 0 {
            history.push((sim.time, z));
        }
    });
    if count == 0 {
        return Err(failed(CASE, "the run is shorter than its averaging window"));
    }
    Ok(DraftRun {
        draft: -sum / count as f64,
        expected: s.ice.density / s.water.density * model.modelled_thickness,
        lift,
        thickness: model.modelled_thickness,
        particles: model.particles.len(),
        dt: model.dt,
        history,
    })
}

/// The case's report section: a 1 × 1 m floe 0.3 m thick (and, in the full suite, 0.5 m).
pub(super) fn section(opts: &SuiteOptions, dir: &Path) -> Result<Section, CaseError> {
    let d = 0.1;
    let thicknesses: &[f64] = if opts.quick { &[0.3] } else { &[0.3, 0.5] };
    let mut checks = Vec::new();
    let mut series = Vec::new();
    let mut rows = String::new();
    for &h in thicknesses {
        let run = floating_draft(1.0, 1.0, h, d, opts.threads)?;
        checks.push(Check {
            name: format!("draft, h = {:.2} m", run.thickness),
            unit: "m".into(),
            measured: run.draft,
            reference: run.expected,
            source: "ρi/ρw·h (Archimedes)".into(),
            band: Band::Relative(TOLERANCE),
            kind: Kind::Analytic,
        });
        rows.push_str(&format!(
            "| {:.2} | {} | {:.3e} | {:.4} | {:.5} | {:.5} |\n",
            run.thickness, run.particles, run.dt, run.lift, run.draft, run.expected
        ));
        series.push(Series::line(
            format!("bottom, h = {:.2} m", run.thickness),
            run.history,
        ));
        series.push(Series::line(
            format!("−ρi/ρw·h = {:.4} m", -run.expected),
            vec![(0.0, -run.expected), (DURATION, -run.expected)],
        ));
    }
    let chart = Chart {
        title: "Floating draft: bottom elevation of a released floe".into(),
        x_label: "time [s]".into(),
        y_label: "bottom elevation [m]".into(),
        series,
    };
    let plots = vec![save_chart(dir, "draft.png", &chart)?];
    let body = format!(
        "A level floe 1 m × 1 m, cubic lattice of d = {d} m particles (ρi = 900 kg/m³, \
         bonded, E = {e:.0e} Pa: the draft does not depend on E, and a soft lattice allows a \
         longer step), in still water (ρw = 1025 kg/m³, g = 9.80665 m/s², drag Cd = 1, added \
         mass Cm = 0.5). It is released at rest with its bottom at the waterline and heaves \
         for {DURATION} s (period ≈ 2π√(ρi·h/(ρw·g)) ≈ 1 s, damped by drag only). Measured: \
         the draft, −(lowest centre − r), averaged over the last {TAIL} s. Closed form: \
         Archimedes, draft = ρi/ρw·h with h the modelled thickness (layers × d). Band: \
         ±{tol} %.\n\n\
         | h [m] | particles | Δt [s] | lift at release [m] | draft [m] | ρi/ρw·h [m] |\n\
         |---|---|---|---|---|---|\n{rows}",
        e = YOUNGS_MODULUS,
        tol = TOLERANCE * 100.0,
    );
    Ok(Section {
        title: CASE.into(),
        body,
        checks,
        plots,
        wall_s: 0.0,
    })
}
