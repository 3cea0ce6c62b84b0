//! Drag terminal velocity: a single ice particle released at rest deep under water rises
//! (ice is lighter than water) until drag balances the net buoyancy (SPEC §2.3, the water
//! law of [`crate::physics::water`]).
//!
//! Fully submerged, the engine's particle of represented volume V (its lattice cell, d³ for a
//! cubic lattice; the prism buoyancy then counts all of it) and sphere radius r feels
//! B = (ρw − ρi)·V·g upwards, the drag ½·ρw·Cd·A·v² with A = π·r², and moves with the added
//! mass Cm·ρw·V. With m* = ρi·V + Cm·ρw·V and c = ½·ρw·Cd·A, m*·v̇ = B − c·v² gives
//! v(t) = v_t·tanh(t/τ), v_t = √(B/c) = √(2·(ρw − ρi)·V·g/(ρw·Cd·A)), τ = m*/√(B·c), and
//! the rise z(t) − z₀ = v_t·τ·ln cosh(t/τ).

use std::f64::consts::PI;
use std::path::Path;

use glam::DVec3;

use super::{failed, save_chart};
use crate::assemble::build;
use crate::engine::Simulation;
use crate::output::plots::{Chart, Series};
use crate::scenario::presets::free_sheet;
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

const CASE: &str = "Drag terminal velocity";
/// Accepted relative error of the velocities [-].
const TOLERANCE: f64 = 0.01;
/// Simulated time in units of τ [-]: tanh(8) = 1 − 2·10⁻⁷.
const DURATION_TAUS: f64 = 8.0;
/// Lattice modulus E [Pa]: a lone particle has no contacts, so E only sets the automatic
/// step; 1 MPa gives Δt ≈ 1.6·10⁻⁴ s for d = 0.1 m instead of 5·10⁻⁶ s at 1 GPa.
const YOUNGS_MODULUS: f64 = 1e6;
/// Points of the recorded velocity history [-].
const SAMPLES: f64 = 400.0;

/// A rise to terminal velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct Rise {
    /// Particle diameter d [m].
    pub diameter: f64,
    /// Represented volume V [m³].
    pub volume: f64,
    /// Drag area A = π·r² [m²].
    pub area: f64,
    /// Added mass Cm·ρw·V [kg].
    pub added_mass: f64,
    /// Closed-form terminal velocity v_t [m/s].
    pub terminal: f64,
    /// Closed-form time constant τ [s].
    pub tau: f64,
    /// Measured velocity at the end, t = 8·τ [m/s].
    pub final_velocity: f64,
    /// Measured velocity at t = τ (interpolated) [m/s].
    pub velocity_at_tau: f64,
    /// Start elevation of the centre [m].
    pub start_z: f64,
    /// Highest centre elevation reached [m] (below −hp/2: always fully submerged).
    pub end_z: f64,
    /// Time step Δt [s].
    pub dt: f64,
    /// Vertical velocity against time, (t [s], v [m/s]).
    pub history: Vec<(f64, f64)>,
}

/// A particle of diameter `d` [m] released at rest deep enough to stay submerged for 8·τ.
pub fn rise(d: f64, threads: usize) -> Result<Rise, CaseError> {
    if !(d > 0.0 && d.is_finite()) {
        return Err(failed(CASE, format!("the diameter must be > 0: {d}")));
    }
    let mut s = free_sheet(d, d, d, d);
    s.element.youngs_modulus = YOUNGS_MODULUS;
    let mut model = build(&s).map_err(|err| failed(CASE, err))?;
    let p = match model.particles.as_slice() {
        [p] => *p,
        other => {
            return Err(failed(
                CASE,
                format!("expected 1 particle, got {}", other.len()),
            ))
        }
    };
    let w = model.water;
    let (rho_w, g) = (w.density, w.gravity);
    let area = PI * p.radius * p.radius;
    let buoyancy = (rho_w * p.volume - p.mass) * g;
    let c = 0.5 * rho_w * w.drag_coefficient * area;
    let added_mass = w.added_mass_coefficient * rho_w * p.volume;
    let terminal = (buoyancy / c).sqrt();
    let tau = (p.mass + added_mass) / (buoyancy * c).sqrt();
    let duration = DURATION_TAUS * tau;
    // Deep enough that after rising v_t·τ·ln cosh(T/τ) the prism top is still two diameters
    // under the surface.
    let travel = terminal * tau * (duration / tau).cosh().ln();
    let start_z = -(travel + 2.0 * d + 0.5 * p.height);
    model.particles[0].position = DVec3::new(p.position.x, p.position.y, start_z);
    model.particles[0].velocity = DVec3::ZERO;
    let mut sim = Simulation::new(&model, threads).map_err(|err| failed(CASE, err))?;
    let steps = (duration / sim.dt).ceil() as u64;
    let every = ((steps as f64 / SAMPLES) as u64).max(1);
    let mut history = vec![(0.0, 0.0)];
    let (mut end_z, mut velocity_at_tau) = (start_z, f64::NAN);
    let mut last = (0.0, 0.0);
    let mut k = 0u64;
    sim.run(steps, |sim, _| {
        k += 1;
        let now = (sim.time, sim.velocity[0].z);
        if last.0 < tau && now.0 >= tau {
            velocity_at_tau = last.1 + (tau - last.0) / (now.0 - last.0) * (now.1 - last.1);
        }
        end_z = end_z.max(sim.position[0].z);
        if k % every == 0 {
            history.push(now);
        }
        last = now;
    });
    if end_z > -0.5 * p.height {
        return Err(failed(
            CASE,
            format!("the particle reached the surface (z = {end_z:.3} m)"),
        ));
    }
    Ok(Rise {
        diameter: d,
        volume: p.volume,
        area,
        added_mass,
        terminal,
        tau,
        final_velocity: sim.velocity[0].z,
        velocity_at_tau,
        start_z,
        end_z,
        dt: sim.dt,
        history,
    })
}

/// The case's report section: d = 0.1 m (and 0.2 m in the full suite).
pub(super) fn section(opts: &SuiteOptions, dir: &Path) -> Result<Section, CaseError> {
    let diameters: &[f64] = if opts.quick { &[0.1] } else { &[0.1, 0.2] };
    let mut checks = Vec::new();
    let mut series = Vec::new();
    let mut rows = String::new();
    for &d in diameters {
        let r = rise(d, opts.threads)?;
        checks.push(Check {
            name: format!("terminal velocity, d = {d} m"),
            unit: "m/s".into(),
            measured: r.final_velocity,
            reference: r.terminal,
            source: "√(2·(ρw − ρi)·V·g/(ρw·Cd·A))".into(),
            band: Band::Relative(TOLERANCE),
            kind: Kind::Analytic,
        });
        checks.push(Check {
            name: format!("velocity at t = τ, d = {d} m"),
            unit: "m/s".into(),
            measured: r.velocity_at_tau,
            reference: r.terminal * 1f64.tanh(),
            source: "v_t·tanh(1), τ = (ρi + Cm·ρw)·V/√(B·c)".into(),
            band: Band::Relative(TOLERANCE),
            kind: Kind::Analytic,
        });
        rows.push_str(&format!(
            "| {d} | {:.4e} | {:.4e} | {:.4} | {:.3e} | {:.3} | {:.3} | {:.3} | {:.5} | {:.5} |\n",
            r.volume,
            r.area,
            r.added_mass,
            r.dt,
            r.tau,
            r.start_z,
            r.end_z,
            r.final_velocity,
            r.terminal
        ));
        let t_end = DURATION_TAUS * r.tau;
        let closed: Vec<(f64, f64)> = (0..=200)
            .map(|k| {
                let t = t_end * k as f64 / 200.0;
                (t, r.terminal * (t / r.tau).tanh())
            })
            .collect();
        // Markers, thinned to about 50: the closed-form line would hide an engine line.
        let thin = (r.history.len() / 50).max(1);
        series.push(Series::markers(
            format!("engine, d = {d} m"),
            r.history.iter().step_by(thin).copied().collect(),
        ));
        series.push(Series::line(
            format!("v_t·tanh(t/τ), v_t = {:.4} m/s", r.terminal),
            closed,
        ));
    }
    let chart = Chart {
        title: "Submerged particle rising to its terminal velocity".into(),
        x_label: "time [s]".into(),
        y_label: "vertical velocity [m/s]".into(),
        series,
    };
    let plots = vec![save_chart(dir, "terminal_velocity.png", &chart)?];
    let body = format!(
        "One ice particle (ρi = 900 kg/m³) of a cubic lattice, diameter d, released at rest \
         fully submerged in still water (ρw = 1025 kg/m³, g = 9.80665 m/s², Cd = 1, \
         Cm = 0.5), deep enough that it is still two diameters under the surface after \
         8·τ. E = {e:.0e} Pa only sets the step (no contacts). The engine's water law \
         (physics/water.rs) uses the represented volume V = d³ (prism buoyancy, fully \
         submerged: all of V), the drag area A = π·r² of the sphere and the added mass \
         Cm·ρw·V. With m* = (ρi + Cm·ρw)·V, B = (ρw − ρi)·V·g and c = ½·ρw·Cd·A, \
         m*·v̇ = B − c·v² has the solution v = v_t·tanh(t/τ) with \
         v_t = √(2·(ρw − ρi)·V·g/(ρw·Cd·A)) and τ = m*/√(B·c). Measured: the vertical \
         velocity at t = 8·τ (terminal) and at t = τ (the transient, which tests the added \
         mass). Band: ±{tol} %.\n\n\
         | d [m] | V [m³] | A [m²] | added mass [kg] | Δt [s] | τ [s] | start z [m] | \
         highest z [m] | v(8τ) [m/s] | v_t [m/s] |\n|---|---|---|---|---|---|---|---|---|---|\n{rows}",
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
