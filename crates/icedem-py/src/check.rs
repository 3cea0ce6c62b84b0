//! `Scenario.check()`: the derived quantities `icedem check` prints (crates/icedem-cli/src/
//! check.rs), as numbers in SI units named by their suffix, for a program to read. Left out:
//! the lattice strengths of the quick virtual tests (seconds to minutes; `icedem calibrate`)
//! and the GPU estimate (the package steps on the CPU).

use icedem::assemble::first_contact::{first_contact, FirstContact};
use icedem::scenario::{Dynamics, FailureModel, Packing, Scenario, Shape, StrengthSource};
use serde_json::{json, Map, Value};

/// The figures of `icedem check` for `s`; `file` names it in errors. `timing` times a few
/// steps (about a second) for the wall-time estimate.
pub fn derived(file: &str, s: &Scenario, threads: usize, timing: bool) -> Result<Value, String> {
    let at = |e: &dyn std::fmt::Display| format!("{file}: {e}");
    let estimate = icedem::assemble::estimate(s).map_err(|e| at(&e))?;
    let limit = icedem::model::memory::limit();
    estimate.check(limit).map_err(|e| at(&e))?;
    let model = icedem::assemble::build(s).map_err(|e| at(&e))?;
    let mut sim = icedem::engine::backend::cpu(&model, threads).map_err(|e| at(&e))?;
    let mut out = Map::new();
    out.insert("file".into(), json!(file));
    out.insert("title".into(), json!(s.title));
    out.insert(
        "estimate".into(),
        json!({
            "particles": estimate.particles,
            "bonds": estimate.bonds,
            "triangles": estimate.mesh.triangles,
            "memory_bytes": estimate.bytes,
            "memory_limit_bytes": limit.bytes,
        }),
    );
    out.insert("ice".into(), ice(s, &model));
    if let Some(level) = &s.ice.level {
        let random = level.packing == Packing::Random;
        out.insert(
            "level".into(),
            json!({
                "length_m": level.length,
                "width_m": level.width,
                "thickness_m": level.thickness,
                "packing": level.packing.name(),
                "layers": if random { Value::Null } else { json!(model.layers) },
                "particle_diameter_given_m": level.particle_diameter,
                "particle_diameter_m": model.level_diameter,
                "modelled_thickness_m": model.modelled_thickness,
                "draft_m": s.ice.density / s.water.density * model.modelled_thickness,
                "velocity_m_s": level.velocity.to_array(),
                "kb_kn": level.kb_kn,
            }),
        );
    }
    out.insert("structure".into(), structure(s, sim.as_ref()));
    let contact = match first_contact(s, &model) {
        FirstContact::AtStart => json!(0.0),
        FirstContact::At { time, .. } => json!(time),
        FirstContact::Never => Value::Null,
    };
    let mut m = json!({
        "particles": sim.particle_count(),
        "bonds": sim.bond_count(),
        "boundary_springs": model.anchors.len(),
        "dt_s": model.dt,
        "auto_dt_s": model.auto_dt,
        "time_step": if s.run.time_step.is_some() { "fixed" } else { "automatic" },
        "time_step_divisor": s.run.time_step_divisor,
        "steps": model.steps,
        "duration_s": s.run.duration,
        "first_contact_s": contact,
    });
    if timing {
        let t = icedem::engine::timing::time_steps(sim.as_mut());
        m["per_step_s"] = json!(t.per_step_s);
        m["particle_steps_per_s"] = json!(t.rate());
        m["estimated_wall_time_s"] = json!(t.per_step_s * model.steps as f64);
        m["threads"] = json!(sim.threads());
    } else {
        // The contact lists exist from the first step: memory is measured after one.
        sim.advance_plain(1);
    }
    let mem = sim.memory_bytes();
    m["memory_bytes"] = json!(mem);
    m["bytes_per_particle"] = json!(mem as f64 / sim.particle_count().max(1) as f64);
    m["checkpoint_bytes"] = json!(icedem::run::checkpoint::engine_bytes(sim.as_mut()));
    m["checkpoint_interval_s"] = json!(s.run.checkpoint_interval);
    out.insert("model".into(), m);
    Ok(Value::Object(out))
}

/// The ice's given and derived strengths and the bond strengths.
fn ice(s: &Scenario, model: &icedem::model::Model) -> Value {
    let ice = &s.ice;
    let e = &s.element;
    let mut v = json!({
        "source": match ice.source {
            StrengthSource::PhysicalProperties => "temperature and salinity",
            StrengthSource::Strengths => "strengths",
        },
        "density_kg_m3": ice.density,
        "temperature_c": ice.temperature_c,
        "salinity_ppt": ice.salinity_ppt,
        "brine_volume": ice.brine_volume,
        "beta": ice.beta,
        "flexural_strength_Pa": ice.flexural_strength,
        "compressive_strength_Pa": ice.compressive_strength,
        "strain_rate_per_s": ice.strain_rate,
        "bond_tensile_strength_Pa": e.bond_tensile_strength,
        "bond_shear_strength_Pa": e.bond_shear_strength,
        "bond_failure": match e.failure {
            FailureModel::Seed => "seed",
            FailureModel::MohrCoulomb => "mohr-coulomb",
        },
    });
    if e.failure == FailureModel::MohrCoulomb {
        v["bond_friction_angle_deg"] = json!(e.bond_friction_angle.to_degrees());
        v["bond_compressive_strength_Pa"] = json!(e.bond_compressive_strength);
    }
    v["crushing_pressure_Pa"] = match &model.crushing {
        Some(c) => json!(c.law.pressure),
        None => Value::Null,
    };
    v
}

/// The structure's shape, mesh, legs, motion and panels.
fn structure(s: &Scenario, sim: &dyn icedem::model::backend::Backend) -> Value {
    let st = &s.structure;
    let shape = match &st.shape {
        Shape::Mesh { path, scale, .. } => {
            json!({"kind": "mesh", "file": path.display().to_string(), "scale": scale})
        }
        Shape::Cylinder { radius, height } => {
            json!({"kind": "cylinder", "radius_m": radius, "height_m": height})
        }
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            ..
        } => json!({
            "kind": "cone",
            "direction": direction.name(),
            "waterline_diameter_m": waterline_diameter,
            "angle_deg": angle.to_degrees(),
        }),
        Shape::Composite { parts } => json!({
            "kind": "composite",
            "parts": parts.iter().map(|p| p.name.clone()).collect::<Vec<_>>(),
        }),
    };
    let mesh = sim.mesh();
    let mut v = json!({
        "shape": shape,
        "position_m": st.position.to_array(),
        "triangles": mesh.triangles.len(),
        "watertight": mesh.is_watertight(),
        "legs": st.legs.len(),
        "panels": sim.panels().map_or(0, |p| p.count()),
    });
    match &st.dynamics {
        Dynamics::Fixed => v["dynamics"] = json!("fixed"),
        Dynamics::Towed { velocity } => {
            v["dynamics"] = json!("towed");
            v["tow_velocity_m_s"] = json!(velocity.to_array());
        }
        Dynamics::Springs {
            mass,
            stiffness,
            damping,
        } => {
            let osc = icedem::physics::structure_dynamics::Oscillator {
                mass: *mass,
                stiffness: *stiffness,
                damping: *damping,
            };
            v["dynamics"] = json!("springs");
            v["mass_kg"] = json!(mass);
            v["natural_frequency_Hz"] = json!(osc.natural_frequency());
            v["damping_ratio"] = json!(osc.damping_ratio());
        }
    }
    v
}
