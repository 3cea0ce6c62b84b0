//! The resolved scenario: every default filled in, written back as TOML. The tables declared
//! with `section!` write themselves through the generated `to_keys`, completed for the keys
//! whose written form is more than their value by the `finish_keys` here; the structure's
//! tables are written here.

use super::model::*;
use super::raw::*;
use super::section::degrees_exact;
use glam::DVec3;

/// The fully populated raw form of `s`: what the file would say with every default written.
pub fn to_raw(s: &Scenario) -> RawScenario {
    RawScenario {
        version: 1,
        title: Some(s.title.clone()),
        ice: s.ice.to_keys(),
        water: Some(s.water.to_keys()),
        structure: raw_structure(&s.structure),
        element: Some(s.element.to_keys()),
        run: s.run.to_keys(),
    }
}

// The keys of the tables declared with `section!` whose written form is more than their
// resolved value (`code(to_raw)`, and the `code` keys validation reads into other fields).

impl Ice {
    /// The strengths are written when the user gave them; given the physical properties,
    /// the strengths are derived again on reading.
    pub(super) fn finish_keys(&self, raw: &mut RawIce) {
        if self.source == StrengthSource::Strengths {
            raw.flexural_strength = Some(self.flexural_strength);
            raw.compressive_strength = Some(self.compressive_strength);
        }
    }
}

impl Wave {
    /// The length or the period, whichever the user gave (the other is derived again on
    /// reading, to the same bits).
    pub(super) fn finish_keys(&self, raw: &mut RawWave) {
        raw.length = (!self.period_given).then_some(self.length);
        raw.period = self.period_given.then_some(self.period);
    }
}

impl Element {
    /// The crushing switch and, with crushing on, its parameters.
    pub(super) fn finish_keys(&self, raw: &mut RawElement) {
        raw.crushing = Some(self.crushing.is_some());
        raw.crushing_pressure = self.crushing.and_then(|k| k.pressure);
        raw.pressure_area_exponent = self.crushing.map(|k| k.pressure_area_exponent);
        raw.crushing_removal_fraction = self.crushing.map(|k| k.removal_fraction);
    }
}

impl FloeField {
    /// The kind and its keys, from the floes' shapes.
    pub(super) fn finish_keys(&self, raw: &mut RawFloes) {
        let mut normals = |size: &Normal, thickness: &Normal| {
            raw.size_mean = Some(size.mean);
            raw.size_variance = Some(size.variance);
            raw.thickness_mean = Some(thickness.mean);
            raw.thickness_variance = Some(thickness.variance);
        };
        match &self.shapes {
            FloeShapes::Polygon {
                average_size,
                thickness,
            } => {
                raw.kind = FloeKind::Polygon;
                raw.average_size = Some(*average_size);
                raw.thickness = Some(*thickness);
            }
            FloeShapes::Circle {
                diameter,
                thickness,
            } => {
                normals(diameter, thickness);
                raw.kind = FloeKind::Circle;
            }
            FloeShapes::Rectangle {
                length,
                aspect_ratio,
                thickness,
            } => {
                normals(length, thickness);
                raw.kind = FloeKind::Rectangle;
                raw.aspect_ratio = Some(*aspect_ratio);
            }
        }
    }
}

/// The structure table, every default written.
fn raw_structure(st: &Structure) -> RawStructure {
    let friction = Some(st.friction);
    let dynamics = raw_dynamics(&st.dynamics);
    let panels = st.panels.as_ref().map(raw_panels);
    if let Shape::Composite { parts } = &st.shape {
        return RawStructure::Composite {
            position: st.position.to_array(),
            parts: parts.iter().map(raw_part).collect(),
            friction,
            dynamics,
            panels,
        };
    }
    let legs = Some(st.legs.iter().map(|l| [l.x, l.y]).collect());
    raw_shape(
        &st.shape,
        st.position,
        st.segments,
        (friction, legs, dynamics, panels),
    )
}

/// The keys of a single structure besides its shape's: friction, legs, dynamics, panels
/// (all `None` for a part).
type StructureKeys = (
    Option<f64>,
    Option<Vec<[f64; 2]>>,
    Option<RawDynamics>,
    Option<RawPanels>,
);

/// The table of the single structure of `shape` at `position` (a composite's part: its
/// table as a structure, [`RawStructure::into_part`] makes it the part's).
fn raw_shape(shape: &Shape, position: DVec3, segments: u32, own: StructureKeys) -> RawStructure {
    let position = position.to_array();
    let (friction, legs, dynamics, panels) = own;
    match shape {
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
            friction,
            legs,
            dynamics,
            panels,
        },
        Shape::Cylinder { radius, height } => RawStructure::Cylinder {
            position,
            radius: *radius,
            height: *height,
            segments: Some(segments),
            friction,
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
            segments: Some(segments),
            friction,
            legs,
            dynamics,
            panels,
        },
        // Validation never nests composites; written as a mesh of no file it would be
        // refused on reading, never silently accepted.
        Shape::Composite { .. } => RawStructure::Mesh {
            position,
            file: String::new(),
            scale: None,
            rotation_deg: None,
            translation: None,
            friction,
            legs,
            dynamics,
            panels,
        },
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

/// A composite's part: its shape written as a structure, then made the part's table.
fn raw_part(p: &Part) -> RawPart {
    let rotation_deg = Some(p.rotation.to_array().map(degrees_exact));
    raw_shape(&p.shape, p.position, p.segments, (None, None, None, None))
        .into_part(p.name.clone(), rotation_deg)
        // Only a composite has no part's table, and `raw_shape` writes none (see there).
        .unwrap_or_else(|| RawPart::Mesh {
            name: p.name.clone(),
            position: p.position.to_array(),
            file: String::new(),
            scale: None,
            rotation_deg: None,
            translation: None,
        })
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
