//! Structure SDOF response: the structure on springs, displaced and released, rings at the
//! damped natural frequency fₙ·√(1 − ζ²) with fₙ = √(k/M)/(2π) and decays with the
//! logarithmic decrement of ζ = c/(2·√(k·M)) (SPEC §1.2: M·ẍ + C·ẋ + K·x = F_ice).
//!
//! It runs through the engine: a [`Simulation`] of a model with `Dynamics::Springs`, whose
//! ice (one floating particle) is far from the structure, so the ice force is zero and the
//! structure vibrates freely from the initial displacement set on its public
//! [`crate::physics::structure_dynamics::StructureState`].

use std::f64::consts::TAU;
use std::path::Path;

use glam::DVec3;

use super::{failed, save_chart, signal};
use crate::assemble::build;
use crate::engine::Simulation;
use crate::output::plots::{Chart, Series};
use crate::scenario::presets::free_sheet;
use crate::scenario::Dynamics;
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

const CASE: &str = "Structure SDOF response";
/// Accepted relative error of the natural frequency [-].
const FREQUENCY_TOLERANCE: f64 = 0.01;
/// Accepted relative error of the damping ratio [-].
const DAMPING_TOLERANCE: f64 = 0.05;
/// Structure mass M [kg].
const MASS: f64 = 1.0e6;
/// Natural frequencies (x, y) [Hz].
const FREQUENCIES: [f64; 2] = [1.0, 2.5];
/// Damping ratios (x, y) [-].
const ZETAS: [f64; 2] = [0.02, 0.05];
/// Initial displacement (x, y) [m].
const START: [f64; 2] = [0.05, 0.02];
/// Element modulus of the one ice particle [Pa]: it touches nothing, so E only sets the
/// automatic step (1.6·10⁻⁴ s at 1 MPa).
const YOUNGS_MODULUS: f64 = 1e6;
/// Points per plotted curve [-].
const PLOT_POINTS: usize = 2000;

/// The structure's free vibration in one direction.
#[derive(Debug, Clone, PartialEq)]
pub struct Vibration {
    /// Closed-form natural frequency √(k/M)/(2π) [Hz].
    pub natural_frequency: f64,
    /// Closed-form damping ratio c/(2√(k·M)) [-].
    pub damping_ratio: f64,
    /// Measured damped frequency from the downward zero crossings [Hz].
    pub damped_frequency: f64,
    /// Measured damping ratio from the logarithmic decrement of the peaks [-].
    pub measured_damping_ratio: f64,
    /// Measured natural frequency f_d/√(1 − ζ²) with the measured ζ [Hz].
    pub measured_natural_frequency: f64,
    /// Zero crossings and peaks used [-].
    pub crossings: usize,
    /// Peaks used [-].
    pub peaks: usize,
    /// Initial displacement [m].
    pub start: f64,
    /// Displacement against time, (t [s], x [m]).
    pub history: Vec<(f64, f64)>,
}

/// The structure's free vibration in x and y.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeVibration {
    /// x and y.
    pub directions: [Vibration; 2],
    /// Time step Δt [s].
    pub dt: f64,
    /// Simulated time [s].
    pub duration: f64,
}

/// Runs the structure on springs (M = 10⁶ kg; x: 1 Hz, ζ = 0.02; y: 2.5 Hz, ζ = 0.05; z
/// fixed) released from (0.05, 0.02, 0) m for `duration` [s].
pub fn free_vibration(duration: f64, threads: usize) -> Result<FreeVibration, CaseError> {
    let mut s = free_sheet(0.1, 0.1, 0.1, 0.1);
    s.element.youngs_modulus = YOUNGS_MODULUS;
    let k = |f: f64| MASS * (TAU * f).powi(2);
    let c = |f: f64, zeta: f64| 2.0 * zeta * MASS * TAU * f;
    s.structure.dynamics = Dynamics::Springs {
        mass: MASS,
        stiffness: DVec3::new(k(FREQUENCIES[0]), k(FREQUENCIES[1]), 0.0),
        damping: DVec3::new(
            c(FREQUENCIES[0], ZETAS[0]),
            c(FREQUENCIES[1], ZETAS[1]),
            0.0,
        ),
    };
    let (stiffness, damping) = match s.structure.dynamics {
        Dynamics::Springs {
            stiffness, damping, ..
        } => (stiffness, damping),
        _ => (DVec3::ZERO, DVec3::ZERO),
    };
    let model = build(&s).map_err(|err| failed(CASE, err))?;
    let mut sim = Simulation::new(&model, threads).map_err(|err| failed(CASE, err))?;
    let start = DVec3::new(START[0], START[1], 0.0);
    sim.structure_state.displacement = start;
    sim.structure_displacement = start;
    let steps = (duration / sim.dt).ceil() as u64;
    let mut t = Vec::with_capacity(steps as usize + 1);
    let mut xy = [
        Vec::with_capacity(steps as usize + 1),
        Vec::with_capacity(steps as usize + 1),
    ];
    t.push(0.0);
    xy[0].push(start.x);
    xy[1].push(start.y);
    let mut force = 0.0f64;
    sim.run(steps, |sim, probe| {
        force = force.max(probe.force.length());
        t.push(sim.time);
        xy[0].push(sim.structure_state.displacement.x);
        xy[1].push(sim.structure_state.displacement.y);
    });
    if force > 0.0 {
        return Err(failed(
            CASE,
            format!("the ice touched the structure ({force} N)"),
        ));
    }
    let every = (t.len() / PLOT_POINTS).max(1);
    let mut directions = Vec::with_capacity(2);
    for axis in 0..2 {
        let x = &xy[axis];
        let (kx, cx) = (stiffness[axis], damping[axis]);
        let natural_frequency = (kx / MASS).sqrt() / TAU;
        let damping_ratio = cx / (2.0 * (kx * MASS).sqrt());
        let crossings = signal::downward_crossings(&t, x);
        let peaks = signal::positive_peaks(&t, x);
        let (Some(damped_frequency), Some(measured_damping_ratio)) =
            (signal::frequency(&crossings), signal::damping_ratio(&peaks))
        else {
            return Err(failed(CASE, "too few oscillations to measure"));
        };
        directions.push(Vibration {
            natural_frequency,
            damping_ratio,
            damped_frequency,
            measured_damping_ratio,
            measured_natural_frequency: damped_frequency
                / (1.0 - measured_damping_ratio * measured_damping_ratio).sqrt(),
            crossings: crossings.len(),
            peaks: peaks.len(),
            start: START[axis],
            history: t
                .iter()
                .zip(x)
                .step_by(every)
                .map(|(&t, &x)| (t, x))
                .collect(),
        });
    }
    let [x, y] = <[Vibration; 2]>::try_from(directions)
        .map_err(|_| failed(CASE, "expected two directions"))?;
    Ok(FreeVibration {
        directions: [x, y],
        dt: sim.dt,
        duration,
    })
}

/// The case's report section: 10 s of free vibration (20 s in the full suite).
pub(super) fn section(opts: &SuiteOptions, dir: &Path) -> Result<Section, CaseError> {
    let duration = if opts.quick { 10.0 } else { 20.0 };
    let run = free_vibration(duration, opts.threads)?;
    let mut checks = Vec::new();
    let mut plots = Vec::new();
    let mut rows = String::new();
    for (axis, v) in ["x", "y"].iter().zip(&run.directions) {
        checks.push(Check {
            name: format!("natural frequency, {axis}"),
            unit: "Hz".into(),
            measured: v.measured_natural_frequency,
            reference: v.natural_frequency,
            source: "√(k/M)/(2π)".into(),
            band: Band::Relative(FREQUENCY_TOLERANCE),
            kind: Kind::Analytic,
        });
        checks.push(Check {
            name: format!("damping ratio, {axis}"),
            unit: "-".into(),
            measured: v.measured_damping_ratio,
            reference: v.damping_ratio,
            source: "c/(2√(k·M))".into(),
            band: Band::Relative(DAMPING_TOLERANCE),
            kind: Kind::Analytic,
        });
        rows.push_str(&format!(
            "| {axis} | {} | {:.4} | {:.4} | {} | {} | {:.5} | {:.5} | {:.5} | {:.5} |\n",
            v.start,
            v.natural_frequency,
            v.damping_ratio,
            v.crossings,
            v.peaks,
            v.damped_frequency,
            v.natural_frequency * (1.0 - v.damping_ratio * v.damping_ratio).sqrt(),
            v.measured_natural_frequency,
            v.measured_damping_ratio
        ));
        let (wn, zeta) = (TAU * v.natural_frequency, v.damping_ratio);
        let amplitude = v.start / (1.0 - zeta * zeta).sqrt();
        let envelope = |sign: f64| -> Vec<(f64, f64)> {
            (0..=200)
                .map(|k| {
                    let t = run.duration * k as f64 / 200.0;
                    (t, sign * amplitude * (-zeta * wn * t).exp())
                })
                .collect()
        };
        let chart = Chart {
            title: format!(
                "Structure free vibration in {axis}: fn = {} Hz, ζ = {}",
                v.natural_frequency, zeta
            ),
            x_label: "time [s]".into(),
            y_label: format!("displacement {axis} [m]"),
            series: vec![
                Series::line("engine", v.history.clone()),
                Series::line("+x₀/√(1−ζ²)·exp(−ζ·ωn·t)", envelope(1.0)),
                Series::line("−x₀/√(1−ζ²)·exp(−ζ·ωn·t)", envelope(-1.0)),
            ],
        };
        plots.push(save_chart(dir, &format!("sdof_{axis}.png"), &chart)?);
    }
    let body = format!(
        "The structure (the template's cone, far from the ice) on springs: M = {MASS:e} kg, \
         x: fₙ = {fx} Hz, ζ = {zx}; y: fₙ = {fy} Hz, ζ = {zy} (k = M·(2π·fₙ)², \
         c = 2·ζ·M·2π·fₙ); z fixed. The ice is one floating particle (E = {e:.0e} Pa, which \
         only sets the automatic step Δt = {dt:.3e} s) that never touches the structure, so \
         the engine integrates M·ẍ + c·ẋ + k·x = 0 (SPEC §1.2) from the initial displacement \
         ({x0}, {y0}, 0) m, set on the simulation's structure state, for {dur} s. Measured: \
         the damped frequency f_d from the downward zero crossings (linear interpolation), \
         the damping ratio from the logarithmic decrement of the positive peaks (parabolic \
         refinement), δ = ln(x₀/xₙ)/n and ζ = δ/√(4π² + δ²), and the natural frequency \
         f_d/√(1 − ζ²). Closed forms: fₙ = √(k/M)/(2π) (±{ft} %), ζ = c/(2√(k·M)) \
         (±{zt} %).\n\n\
         | axis | x₀ [m] | fₙ [Hz] | ζ | crossings | peaks | f_d measured [Hz] | \
         fₙ·√(1−ζ²) [Hz] | fₙ measured [Hz] | ζ measured |\n\
         |---|---|---|---|---|---|---|---|---|---|\n{rows}",
        fx = FREQUENCIES[0],
        fy = FREQUENCIES[1],
        zx = ZETAS[0],
        zy = ZETAS[1],
        e = YOUNGS_MODULUS,
        dt = run.dt,
        x0 = START[0],
        y0 = START[1],
        dur = run.duration,
        ft = FREQUENCY_TOLERANCE * 100.0,
        zt = DAMPING_TOLERANCE * 100.0,
    );
    Ok(Section {
        title: CASE.into(),
        body,
        checks,
        plots,
        wall_s: 0.0,
    })
}
