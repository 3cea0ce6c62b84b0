//! The resolved scenario: every default filled in, written back as TOML. The tables declared
//! with `section!` write their plain keys through the generated `to_keys`; the rest is here.

use super::model::*;
use super::raw::*;
use super::section::degrees_exact;

/// The fully populated raw form of `s`: what the file would say with every default written.
pub fn to_raw(s: &Scenario) -> RawScenario {
    let i = &s.ice;
    let (temperature_c, salinity_ppt, flexural_strength, compressive_strength) = match i.source {
        StrengthSource::PhysicalProperties => (i.temperature_c, i.salinity_ppt, None, None),
        StrengthSource::Strengths => (
            None,
            None,
            Some(i.flexural_strength),
            Some(i.compressive_strength),
        ),
    };
    let st = &s.structure;
    let structure = raw_structure(st);
    RawScenario {
        version: 1,
        title: Some(s.title.clone()),
        ice: RawIce {
            density: Some(i.density),
            temperature_c,
            salinity_ppt,
            flexural_strength,
            compressive_strength,
            strain_rate: Some(i.strain_rate),
            level: i.level.as_ref().map(raw_level),
            floes: i.floes.as_ref().map(raw_floes),
            ridge: i.ridge.as_ref().map(raw_ridge),
            brash: i.brash.as_ref().map(raw_brash),
        },
        water: Some(RawWater {
            wave: s.water.wave.as_ref().map(raw_wave),
            ..s.water.to_keys()
        }),
        structure,
        element: Some(raw_element(&s.element)),
        run: raw_run(&s.run),
    }
}

/// The structure table, every default written.
fn raw_structure(st: &Structure) -> RawStructure {
    let position = st.position.to_array();
    let legs = Some(st.legs.iter().map(|l| [l.x, l.y]).collect());
    let dynamics = raw_dynamics(&st.dynamics);
    let panels = st.panels.as_ref().map(raw_panels);
    match &st.shape {
        Shape::Composite { parts } => RawStructure::Composite {
            position,
            parts: parts.iter().map(raw_part).collect(),
            friction: Some(st.friction),
            dynamics,
            panels,
        },
        Shape::Mesh {
            path,
            scale,
            rotation,
            translation,
        } => RawStructure::Mesh {
            position,
            // As the model holds it: written by `parse`, or from the scenario's folder by
            // `load` (the model keeps no other form).
            file: path.to_string_lossy().into_owned(),
            scale: Some(*scale),
            rotation_deg: Some(rotation.to_array().map(degrees_exact)),
            translation: Some(translation.to_array()),
            friction: Some(st.friction),
            legs,
            dynamics,
            panels,
        },
        Shape::Cylinder { radius, height } => RawStructure::Cylinder {
            position,
            radius: *radius,
            height: *height,
            segments: Some(st.segments),
            friction: Some(st.friction),
            legs,
            dynamics,
            panels,
        },
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            cone_height,
            shaft_diameter,
            shaft_height,
        } => RawStructure::Cone {
            position,
            direction: *direction,
            waterline_diameter: *waterline_diameter,
            angle_deg: degrees_exact(*angle),
            cone_height: *cone_height,
            shaft_diameter: *shaft_diameter,
            shaft_height: Some(*shaft_height),
            segments: Some(st.segments),
            friction: Some(st.friction),
            legs,
            dynamics,
            panels,
        },
    }
}

/// The element table, every default written (`structure_friction` as the element gives it,
/// the default of `structure.friction`).
fn raw_element(e: &Element) -> RawElement {
    RawElement {
        bond_shear_strength_max: Some(e.bond_shear_strength_max),
        bond_compressive_strength_max: Some(e.bond_compressive_strength_max),
        bond_damping_ratio: Some(e.bond_damping_ratio),
        crushing: Some(e.crushing.is_some()),
        crushing_pressure: e.crushing.and_then(|k| k.pressure),
        pressure_area_exponent: e.crushing.map(|k| k.pressure_area_exponent),
        crushing_removal_fraction: e.crushing.map(|k| k.removal_fraction),
        ..e.to_keys()
    }
}

/// The run table, every default written.
fn raw_run(r: &Run) -> RawRun {
    RawRun {
        duration: r.duration,
        time_step: r.time_step,
        seed: Some(r.seed),
        ..r.to_keys()
    }
}

/// The dynamics table; a fixed structure writes none.
fn raw_dynamics(d: &Dynamics) -> Option<RawDynamics> {
    match d {
        Dynamics::Fixed => None,
        Dynamics::Springs {
            mass,
            stiffness,
            damping,
        } => Some(RawDynamics {
            mass: Some(*mass),
            stiffness: Some(stiffness.to_array()),
            damping: Some(damping.to_array()),
            velocity: None,
        }),
        Dynamics::Towed { velocity } => Some(RawDynamics {
            mass: None,
            stiffness: None,
            damping: None,
            velocity: Some(velocity.to_array()),
        }),
    }
}

fn raw_panels(p: &Panels) -> RawPanels {
    RawPanels {
        row_height: p.row_height,
        rows: p.rows,
        bottom: p.bottom,
        angle_deg: degrees_exact(p.angle),
    }
}

fn raw_level(l: &LevelIce) -> RawLevelIce {
    RawLevelIce {
        length: l.length,
        width: l.width,
        thickness: l.thickness,
        particle_diameter: l.particle_diameter,
        position: l.position,
        ..l.to_keys()
    }
}

fn raw_part(p: &Part) -> RawPart {
    let name = p.name.clone();
    let position = p.position.to_array();
    let rotation_deg = Some(p.rotation.to_array().map(degrees_exact));
    match &p.shape {
        Shape::Cylinder { radius, height } => RawPart::Cylinder {
            name,
            position,
            rotation_deg,
            radius: *radius,
            height: *height,
            segments: Some(p.segments),
        },
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            cone_height,
            shaft_diameter,
            shaft_height,
        } => RawPart::Cone {
            name,
            position,
            rotation_deg,
            direction: *direction,
            waterline_diameter: *waterline_diameter,
            angle_deg: degrees_exact(*angle),
            cone_height: *cone_height,
            shaft_diameter: *shaft_diameter,
            shaft_height: Some(*shaft_height),
            segments: Some(p.segments),
        },
        Shape::Mesh {
            path,
            scale,
            rotation,
            translation,
        } => RawPart::Mesh {
            name,
            position,
            file: path.to_string_lossy().into_owned(),
            scale: Some(*scale),
            rotation_deg: Some(rotation.to_array().map(degrees_exact)),
            translation: Some(translation.to_array()),
        },
        // Validation never nests composites; written as an empty mesh name it would be
        // refused on reading, never silently accepted.
        Shape::Composite { .. } => RawPart::Mesh {
            name,
            position,
            file: String::new(),
            scale: None,
            rotation_deg: None,
            translation: None,
        },
    }
}

fn raw_brash(b: &BrashField) -> RawBrash {
    RawBrash {
        length: b.length,
        width: b.width,
        position: b.position,
        velocity: Some(b.velocity.to_array()),
        concentration: b.concentration,
        size_mean: b.size.mean,
        size_variance: b.size.variance,
        size_min: Some(b.size.min),
        size_max: Some(b.size.max),
        thickness_mean: b.thickness.mean,
        thickness_variance: b.thickness.variance,
        thickness_min: Some(b.thickness.min),
        thickness_max: Some(b.thickness.max),
        layer_thickness: Some(b.layer_thickness),
        max_particles_across: Some(b.max_particles_across),
    }
}

fn raw_floes(f: &FloeField) -> RawFloes {
    let mut r = RawFloes {
        kind: FloeKind::Polygon,
        length: f.length,
        width: f.width,
        position: f.position,
        concentration: f.concentration,
        particle_diameter: f.particle_diameter,
        packing: Some(f.packing),
        velocity: Some(f.velocity.to_array()),
        average_size: None,
        thickness: None,
        size_mean: None,
        size_variance: None,
        thickness_mean: None,
        thickness_variance: None,
        aspect_ratio: None,
    };
    let mut normals = |size: &Normal, thickness: &Normal| {
        r.size_mean = Some(size.mean);
        r.size_variance = Some(size.variance);
        r.thickness_mean = Some(thickness.mean);
        r.thickness_variance = Some(thickness.variance);
    };
    match &f.shapes {
        FloeShapes::Polygon {
            average_size,
            thickness,
        } => {
            r.average_size = Some(*average_size);
            r.thickness = Some(*thickness);
        }
        FloeShapes::Circle {
            diameter,
            thickness,
        } => {
            normals(diameter, thickness);
            r.kind = FloeKind::Circle;
        }
        FloeShapes::Rectangle {
            length,
            aspect_ratio,
            thickness,
        } => {
            normals(length, thickness);
            r.kind = FloeKind::Rectangle;
            r.aspect_ratio = Some(*aspect_ratio);
        }
    }
    r
}

fn raw_ridge(r: &Ridge) -> RawRidge {
    RawRidge {
        length: r.length,
        position: r.position,
        sail_height: r.sail_height,
        consolidated_thickness: r.consolidated_thickness,
        keel_depth: r.keel_depth,
        keel_bottom_width: r.keel_bottom_width,
        particle_diameter: r.particle_diameter,
        consolidated_compressive_strength: Some(r.consolidated_compressive_strength),
        // Embedded, this is the level ice's velocity, which the rules accept.
        velocity: Some(r.velocity.to_array()),
        ..r.to_keys()
    }
}

/// The wave as given: the length or the period, whichever the user gave (the other is
/// derived again on reading, to the same bits).
fn raw_wave(w: &Wave) -> RawWave {
    RawWave {
        height: w.height,
        length: (!w.period_given).then_some(w.length),
        period: w.period_given.then_some(w.period),
        ..w.to_keys()
    }
}

/// The scenario as TOML with every default filled in (the automatic time step stays
/// automatic: `run.time_step` is written only when fixed). `parse` of the result gives back
/// an equal [`Scenario`].
///
/// A scenario TOML cannot hold (a seed above `i64::MAX`, built in code) gives a one-line
/// `# ...` comment saying why instead.
pub fn resolved_toml(s: &Scenario) -> String {
    let wave = match &s.water.wave {
        Some(w) if w.period_given => format!(
            "# Derived wave length {:.4} m (from the period {} s).\n",
            w.length, w.period
        ),
        Some(w) => format!(
            "# Derived wave period {:.4} s (from the length {} m).\n",
            w.period, w.length
        ),
        None => String::new(),
    };
    match toml::to_string(&to_raw(s)) {
        Ok(t) => format!(
            "# Resolved scenario: every default filled in (icedem).\n# Derived ice properties: brine volume {:.4} (fraction), beta {:.4}, flexural strength {:.4e} Pa, compressive strength {:.4e} Pa.\n{wave}{t}",
            s.ice.brine_volume, s.ice.beta, s.ice.flexural_strength, s.ice.compressive_strength
        ),
        Err(e) => format!("# this scenario cannot be written as TOML: {e}\n"),
    }
}
