//! What the editor shows beside the forms: the quantities `icedem check` derives from a
//! valid scenario, at once from the scenario and its geometric estimate, and from the built
//! model (Δt, steps, memory, a timed sample of steps for the wall time) in a background
//! thread, which also gives the 3D preview.

use std::sync::mpsc;
use std::time::Instant;

use icedem::assemble;
use icedem::model::memory::{format_bytes, format_count};
use icedem::model::Model;
use icedem::output::counted;
use icedem::physics::structure_dynamics::Oscillator;
use icedem::scenario::{Dynamics, Scenario, StrengthSource};

use crate::source::Results;

/// Lines derived from the scenario alone (cheap: on every edit).
pub fn scenario_lines(s: &Scenario) -> Vec<String> {
    let ice = &s.ice;
    let e = &s.element;
    let mut out = Vec::new();
    if ice.source == StrengthSource::PhysicalProperties {
        out.push(format!(
            "brine volume νb = {:.2} ‰, β = exp(-4.29·√νb) = {:.3}",
            ice.brine_volume * 1e3,
            ice.beta
        ));
    } else {
        out.push(format!("strengths given: β = {:.3}", ice.beta));
    }
    out.push(format!(
        "flexural strength σf = {:.3} MPa, compressive σc = {:.3} MPa",
        ice.flexural_strength / 1e6,
        ice.compressive_strength / 1e6
    ));
    out.push(format!(
        "bond strength σb = {:.3} MPa (tension), τb = {:.3} MPa (shear)",
        e.bond_tensile_strength / 1e6,
        e.bond_shear_strength / 1e6
    ));
    if let Some((w, _)) = assemble::wave(s) {
        out.push(format!(
            "wave: period T = {:.3} s, phase speed {:.3} m/s",
            w.period(),
            w.phase_speed()
        ));
    }
    match &s.structure.dynamics {
        Dynamics::Fixed => out.push("structure fixed in place".into()),
        Dynamics::Towed { velocity } => out.push(format!(
            "structure towed at [{}, {}, {}] m/s",
            velocity.x, velocity.y, velocity.z
        )),
        Dynamics::Springs {
            mass,
            stiffness,
            damping,
        } => {
            let osc = Oscillator {
                mass: *mass,
                stiffness: *stiffness,
                damping: *damping,
            };
            let (f, z) = (osc.natural_frequency(), osc.damping_ratio());
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                if stiffness[k] > 0.0 {
                    out.push(format!(
                        "structure {axis}: natural frequency {:.4} Hz (period {:.4} s), damping ratio {:.4}",
                        f[k],
                        1.0 / f[k],
                        z[k]
                    ));
                }
            }
        }
    }
    match assemble::estimate(s) {
        Ok(est) => out.push(format!(
            "counted from the geometry: at most {} particles, {} bonds, {} of memory",
            format_count(est.particles),
            format_count(est.bonds),
            format_bytes(est.bytes)
        )),
        Err(e) => out.push(format!("estimate: {e}")),
    }
    out
}

/// What the background build gives.
pub struct Built {
    /// The lines of the built model: particles, bonds, Δt, steps, memory, wall time.
    pub lines: Vec<String>,
    /// The model as a one-frame result for the preview.
    pub preview: Results,
}

/// Builds `s` in a background thread, times a few steps on `threads` threads and makes the
/// preview; the answer comes on the returned channel.
pub fn build_in_background(
    s: Scenario,
    path: std::path::PathBuf,
    threads: usize,
) -> mpsc::Receiver<Result<Built, String>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(built(&s, &path, threads));
    });
    rx
}

fn built(s: &Scenario, path: &std::path::Path, threads: usize) -> Result<Built, String> {
    let est = assemble::estimate(s).map_err(|e| e.to_string())?;
    est.check(icedem::model::memory::limit())
        .map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let model: Model = assemble::build(s).map_err(|e| e.to_string())?;
    let build_s = t0.elapsed().as_secs_f64();
    let mut lines = vec![
        format!(
            "{} particles, {} bonds ({}), built in {:.2} s",
            format_count(model.particles.len() as f64),
            format_count(model.bonds.len() as f64),
            counted(model.bodies.len() as u64, "ice body", "ice bodies"),
            build_s
        ),
        format!(
            "Δt = {:.4e} s ({}; Tbc/{} = {:.4e} s), {} steps for {} s",
            model.dt,
            if s.run.time_step.is_some() {
                "given"
            } else {
                "automatic"
            },
            s.run.time_step_divisor,
            model.auto_dt,
            model.steps,
            s.run.duration
        ),
    ];
    match icedem::engine::backend::cpu(&model, threads) {
        Ok(mut sim) => {
            // The timing of `icedem check`, so that the two print one figure.
            let timing = icedem::engine::timing::time_steps(sim.as_mut());
            let mem = sim.memory_bytes();
            lines.push(format!(
                "memory {:.1} MiB ({:.0} bytes per particle)",
                mem as f64 / 1048576.0,
                mem as f64 / sim.particle_count().max(1) as f64
            ));
            lines.push(format!(
                "estimated wall time {} on the CPU ({:.2e} particle-steps/s; {})",
                timing.estimate(model.steps),
                timing.rate(),
                timing.method()
            ));
        }
        Err(e) => lines.push(format!("the CPU engine refuses the model: {e}")),
    }
    let preview = Results::of_model(&model, assemble::wave(s), path);
    Ok(Built { lines, preview })
}

/// A duration in words: `42 s`, `7.5 min`, `3.2 h`.
pub fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}
