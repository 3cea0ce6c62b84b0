//! `icedem check`: the model summary an engineer reads before running.

use anyhow::Result;
use icedem::build::build;
use icedem::engine::Simulation;
use icedem::scenario::{Scenario, Shape, StrengthSource};
use std::path::Path;
use std::time::Instant;

/// Steps timed for the run-time estimate.
const SAMPLE_STEPS: u64 = 20;

pub fn print(file: &Path, s: &Scenario, threads: usize) -> Result<()> {
    let model = build(s)?;
    let mut sim = Simulation::new(&model, threads)?;
    let ice = &s.ice;
    println!("{}: ok", file.display());
    if !s.title.is_empty() {
        println!("  {}", s.title);
    }
    println!("ice");
    match ice.source {
        StrengthSource::PhysicalProperties => println!(
            "  given: T = {} °C, S = {} ‰, ρi = {} kg/m³",
            ice.temperature_c.unwrap_or(f64::NAN),
            ice.salinity_ppt.unwrap_or(f64::NAN),
            ice.density
        ),
        StrengthSource::Strengths => println!(
            "  given: σf = {:.3} MPa, ρi = {} kg/m³",
            ice.flexural_strength / 1e6,
            ice.density
        ),
    }
    println!(
        "  brine volume νb = {:.2} ‰, β = exp(-4.29·√νb) = {:.3}",
        ice.brine_volume * 1e3,
        ice.beta
    );
    println!(
        "  flexural strength σf = {:.3} MPa (Timco & O'Brien 1994), compressive σc = {:.3} MPa (Timco & Frederking 1990, ε̇ = {:e} 1/s)",
        ice.flexural_strength / 1e6,
        ice.compressive_strength / 1e6,
        ice.strain_rate
    );
    let e = &s.element;
    println!(
        "  bond strength σb = β·σb,max = {:.3} MPa (tension), τb = {:.3} MPa (shear)",
        e.bond_tensile_strength / 1e6,
        e.bond_shear_strength / 1e6
    );
    if let Some(lvl) = &ice.level {
        println!(
        "  level ice {} × {} m, h = {} m modelled as {} {} layers of d = {} m ({:.4} m), draft {:.4} m, V = [{}, {}, {}] m/s, Kb/Kn = {}",
        lvl.length,
        lvl.width,
        lvl.thickness,
        model.layers,
        match lvl.packing {
            icedem::scenario::Packing::Cubic => "cubic",
            icedem::scenario::Packing::Hexagonal => "hexagonal",
        },
        lvl.particle_diameter,
        model.modelled_thickness,
        ice.density / s.water.density * model.modelled_thickness,
        lvl.velocity.x,
        lvl.velocity.y,
        lvl.velocity.z,
        lvl.kb_kn
    );
    }
    println!("structure");
    match &s.structure.shape {
        Shape::Cylinder { radius, height } => {
            println!("  vertical cylinder R = {radius} m, H = {height} m")
        }
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            ..
        } => {
            println!(
                "  {direction:?} cone, waterline diameter {waterline_diameter} m, angle {:.1}°",
                angle.to_degrees()
            )
        }
    }
    let mesh = sim.mesh();
    println!(
        "  at [{}, {}, {}] m, {} triangles, {}",
        s.structure.position.x,
        s.structure.position.y,
        s.structure.position.z,
        mesh.triangles.len(),
        if mesh.is_watertight() {
            "watertight"
        } else {
            "open (not watertight)"
        }
    );
    println!("model");
    println!("  particles {}", sim.particle_count());
    println!("  bonds {}", sim.bond_count());
    println!("  boundary springs {}", model.anchors.len());
    let dt_kind = if s.run.time_step.is_some() {
        "fixed"
    } else {
        "automatic"
    };
    println!(
        "  Δt = {:.4e} s ({dt_kind}; Tbc/{} = {:.4e} s)",
        model.dt, s.run.time_step_divisor, model.auto_dt
    );
    println!("  steps {} for {} s", model.steps, s.run.duration);

    // Time a few steps of the real model for the estimate, and measure its memory after them
    // (the contact lists exist from the first step).
    let t0 = Instant::now();
    sim.run(SAMPLE_STEPS, |_, _| {});
    let per_step = t0.elapsed().as_secs_f64() / SAMPLE_STEPS as f64;
    let mem = sim.memory_bytes();
    println!(
        "  memory {:.1} MiB ({:.0} bytes per particle, bonds included)",
        mem as f64 / 1048576.0,
        mem as f64 / sim.particle_count().max(1) as f64
    );
    let est = per_step * model.steps as f64;
    println!(
        "  estimated wall time {} on {} threads ({:.2e} particle-steps/s measured over {SAMPLE_STEPS} steps)",
        human(est),
        sim.threads(),
        sim.particle_count() as f64 / per_step.max(1e-12)
    );
    Ok(())
}

fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}
