//! The quantities derived from a scenario and its built model that an engineer reads before
//! running: `icedem check` prints them, the editor shows them beside its forms, and the
//! Python package can hand them on as they are.
//!
//! The model's figures (particles, bonds, time step, steps, particle-steps, first contact,
//! memory, checkpoint, estimated wall time) are one plain struct, [`ModelFigures`], with named
//! fields and their units; [`ModelFigures::lines`] words them as `icedem check` prints them.
//! The scenario's own figures (ice, bonds, fields, wave, the structure as built and its
//! motion) come as [`Line`]s:
//! the sentence and the numbers it states as data ([`Value`]: a key, the value in SI units,
//! the unit; [`values`] gathers them).
//!
//! This module lives in `run`, not beside `assemble` or in `model`, because its figures need
//! a CPU engine's timed steps (`engine::timing`), the checkpoint's size (`run::checkpoint`)
//! and the output's wording (`output::counted`): `run` is the lowest layer that sees all of
//! them (tests/layers.rs). What needs the calibration's virtual tests or the GPU backend is
//! left to the caller (those layers are above this one).

use crate::assemble::brash::BrashError;
use crate::assemble::first_contact::{first_contact as contact_time, FirstContact};
use crate::assemble::floes::FloeError;
use crate::assemble::ridge::RidgeError;
use crate::assemble::{brash, floes, ridge, Estimate};
pub use crate::engine::timing::human;
use crate::engine::timing::{time_steps, StepTiming};
use crate::model::backend::Backend;
use crate::model::memory::{format_bytes, format_count};
use crate::model::Model;
use crate::output::counted;
use crate::physics::structure_dynamics::Oscillator;
use crate::physics::wave::WaveKinematics;
use crate::scenario::{
    Dynamics, FailureModel, FloeShapes, Packing, Scenario, Shape, StrengthSource,
};

/// What a line is about: the heading `icedem check` prints it under, and the editor's tab.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    /// The ice: its properties, strengths and bodies.
    Ice,
    /// The bonds between the ice's particles: their strengths and failure.
    Bonds,
    /// The structure and its motion.
    Structure,
    /// The water and its waves.
    Water,
    /// The built model: counts, time step, memory, wall time.
    Model,
}

/// One number of a [`Line`].
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    /// Its name, a scenario-style key (`brine_volume`, `natural_frequency_x`).
    pub key: &'static str,
    /// The value in the unit below.
    pub value: f64,
    /// Its SI unit (`Pa`, `m`, `s`, `Hz`; `-` for a ratio or a count).
    pub unit: &'static str,
}

/// One derived line: the sentence and the numbers it states.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// What it is about.
    pub topic: Topic,
    /// Its depth under the heading: 1 for a line, 2 for a line under another.
    pub depth: usize,
    /// The sentence, as `icedem check` prints it without its indent.
    pub text: String,
    /// The numbers it states.
    pub values: Vec<Value>,
}

impl Line {
    /// A line of depth 1 without values.
    fn new(topic: Topic, text: String) -> Self {
        Line {
            topic,
            depth: 1,
            text,
            values: Vec::new(),
        }
    }

    /// The line with one more value.
    fn with(mut self, key: &'static str, value: f64, unit: &'static str) -> Self {
        self.values.push(Value { key, value, unit });
        self
    }
}

/// The line indented as `icedem check` prints it: two spaces per level of depth.
impl std::fmt::Display for Line {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:w$}{}", "", self.text, w = 2 * self.depth)
    }
}

/// Every value of `lines` as (key, value, unit), in order: the dict of the Python package.
pub fn values(lines: &[Line]) -> Vec<(&'static str, f64, &'static str)> {
    lines
        .iter()
        .flat_map(|l| l.values.iter().map(|v| (v.key, v.value, v.unit)))
        .collect()
}

/// What the scenario alone gives, cheap enough for every edit: the ice and bond lines
/// ([`ice`]), the wave ([`wave`]), the structure's motion ([`dynamics`]) and the geometric
/// estimate ([`estimate`], or why there is none).
pub fn scenario(s: &Scenario) -> Vec<Line> {
    let mut out = ice(s);
    out.extend(wave(s));
    out.extend(dynamics(s));
    out.push(match crate::assemble::estimate(s) {
        Ok(est) => estimate(&est),
        Err(e) => Line::new(Topic::Model, format!("estimate: {e}")),
    });
    out
}

/// The size counted from the geometry before building ([`crate::assemble::estimate`]).
pub fn estimate(est: &Estimate) -> Line {
    Line::new(
        Topic::Model,
        format!(
            "counted from the geometry before building: at most {} particles, {} bonds, {} structure triangles, {} of memory",
            format_count(est.particles),
            format_count(est.bonds),
            format_count(est.mesh.triangles),
            format_bytes(est.bytes),
        ),
    )
    .with("particles_at_most", est.particles, "-")
    .with("bonds_at_most", est.bonds, "-")
    .with("structure_triangles", est.mesh.triangles, "-")
    .with("memory_at_most", est.bytes, "bytes")
}

/// The ice's properties as given, its brine volume and strengths, and the bonds' strengths
/// and failure model.
pub fn ice(s: &Scenario) -> Vec<Line> {
    let ice = &s.ice;
    let given = match ice.source {
        StrengthSource::PhysicalProperties => format!(
            "given: T = {} °C, S = {} ‰, ρi = {} kg/m³",
            ice.temperature_c.unwrap_or(f64::NAN),
            ice.salinity_ppt.unwrap_or(f64::NAN),
            ice.density
        ),
        StrengthSource::Strengths => format!(
            "given: σf = {:.3} MPa, ρi = {} kg/m³",
            ice.flexural_strength / 1e6,
            ice.density
        ),
    };
    let mut out = vec![
        Line::new(Topic::Ice, given),
        Line::new(
            Topic::Ice,
            format!(
                "brine volume νb = {:.2} ‰, β = exp(-4.29·√νb) = {:.3}",
                ice.brine_volume * 1e3,
                ice.beta
            ),
        )
        .with("brine_volume", ice.brine_volume, "-")
        .with("beta", ice.beta, "-"),
        Line::new(
            Topic::Ice,
            format!(
                "flexural strength σf = {:.3} MPa (Timco & O'Brien 1994), compressive σc = {:.3} MPa (Timco & Frederking 1990, ε̇ = {:e} 1/s)",
                ice.flexural_strength / 1e6,
                ice.compressive_strength / 1e6,
                ice.strain_rate
            ),
        )
        .with("flexural_strength", ice.flexural_strength, "Pa")
        .with("compressive_strength", ice.compressive_strength, "Pa"),
    ];
    out.extend(bonds(s));
    out
}

/// The bonds' strengths (β times their maxima) and their failure model.
fn bonds(s: &Scenario) -> [Line; 2] {
    let e = &s.element;
    let strength = Line::new(
        Topic::Bonds,
        format!(
            "bond strength σb = β·σb,max = {:.3} MPa (tension), τb = {:.3} MPa (shear)",
            e.bond_tensile_strength / 1e6,
            e.bond_shear_strength / 1e6
        ),
    )
    .with("bond_tensile_strength", e.bond_tensile_strength, "Pa")
    .with("bond_shear_strength", e.bond_shear_strength, "Pa");
    let failure = match e.failure {
        FailureModel::Seed => Line::new(
            Topic::Bonds,
            "bond failure \"seed\": tension (SPEC 10) and shear (SPEC 11) only".into(),
        ),
        FailureModel::MohrCoulomb => Line::new(
            Topic::Bonds,
            format!(
                "bond failure \"mohr-coulomb\": tension σb, shear τb + tan({:.1}°)·σn (SPEC 11a), compression σcb = β·σcb,max = {:.3} MPa (SPEC 11b)",
                e.bond_friction_angle.to_degrees(),
                e.bond_compressive_strength / 1e6
            ),
        )
        .with("bond_compressive_strength", e.bond_compressive_strength, "Pa"),
    };
    [strength, failure]
}

/// Crushing at the structure (SPEC §2.4b) as the model has it, or that it is off.
pub fn crushing(s: &Scenario, model: &Model) -> Line {
    let (Some(k), Some(m)) = (&s.element.crushing, &model.crushing) else {
        return Line::new(
            Topic::Bonds,
            "crushing at the structure: off (elastic contact; [element] crushing = true turns it on, SPEC §2.4b)".into(),
        );
    };
    let area = if m.law.exponent != 0.0 {
        format!(
            " at 1 m², pc = p0·(A_nom/1 m²)^{} over A_nom = {:.3} m × the width in contact",
            m.law.exponent, m.thickness
        )
    } else {
        String::new()
    };
    Line::new(
        Topic::Bonds,
        format!(
            "crushing at the structure (SPEC §2.4b): pc = {:.3} MPa ({}){area}, particles removed below {:.0} % of their volume",
            m.law.pressure / 1e6,
            if k.pressure.is_some() { "given" } else { "the ice's σc" },
            100.0 * m.law.removal_fraction
        ),
    )
    .with("crushing_pressure", m.law.pressure, "Pa")
    .with("crushing_removal_fraction", m.law.removal_fraction, "-")
}

/// The level sheet as built: its packing, modelled thickness and draft.
pub fn level_ice(s: &Scenario, model: &Model) -> Option<Line> {
    let lvl = s.ice.level.as_ref()?;
    // A random packing has no layers: its spheres fill the box, their diameters in a band
    // around d (assemble::packing::random).
    let random = lvl.packing == Packing::Random;
    let modelled_as = if random {
        "a random packing of spheres of mean d = ".to_string()
    } else {
        format!("{} {} layers of d = ", model.layers, lvl.packing.name())
    };
    let given = if random {
        let (lo, hi) = crate::assemble::packing::random::RADIUS_BAND;
        format!(
            " (given {} m; radii in {lo}–{hi} × d/2, packed densely in the box)",
            lvl.particle_diameter
        )
    } else if (model.level_diameter - lvl.particle_diameter).abs() > 1e-12 * lvl.particle_diameter {
        format!(
            " (given {} m, adjusted so whole layers fill h)",
            lvl.particle_diameter
        )
    } else {
        String::new()
    };
    let draft = s.ice.density / s.water.density * model.modelled_thickness;
    Some(
        Line::new(
            Topic::Ice,
            format!(
                "level ice {} × {} m, h = {} m modelled as {modelled_as}{:.4} m{given} ({:.4} m), draft {draft:.4} m, V = [{}, {}, {}] m/s, Kb/Kn = {}",
                lvl.length,
                lvl.width,
                lvl.thickness,
                model.level_diameter,
                model.modelled_thickness,
                lvl.velocity.x,
                lvl.velocity.y,
                lvl.velocity.z,
                lvl.kb_kn
            ),
        )
        .with("level_particle_diameter", model.level_diameter, "m")
        .with("level_layers", model.layers as f64, "-")
        .with("level_modelled_thickness", model.modelled_thickness, "m")
        .with("level_draft", draft, "m"),
    )
}

/// Mean and standard deviation of `v`.
fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt(),
    )
}

/// The floe field as generated: its floes, concentration, sizes and thicknesses (empty
/// without one).
pub fn floes(s: &Scenario) -> Result<Vec<Line>, FloeError> {
    let Some(f) = &s.ice.floes else {
        return Ok(Vec::new());
    };
    let field = floes::generate(f, s.run.seed)?;
    let sizes: Vec<f64> = field
        .iter()
        .map(|fl| match &fl.outline {
            floes::FloeOutline::Circle { radius } => 2.0 * radius,
            floes::FloeOutline::Rectangle { length, .. } => *length,
            floes::FloeOutline::Polygon(_) => floes::floe_area(fl).sqrt(),
        })
        .collect();
    let thick: Vec<f64> = field.iter().map(|fl| fl.thickness).collect();
    let (sm, ss) = mean_std(&sizes);
    let (tm, ts) = mean_std(&thick);
    let what = match f.shapes {
        FloeShapes::Polygon { .. } => "polygon (size = √area)",
        FloeShapes::Circle { .. } => "circle (size = diameter)",
        FloeShapes::Rectangle { .. } => "rectangle (size = long side)",
    };
    let concentration = floes::concentration(&field, f);
    Ok(vec![
        Line::new(
            Topic::Ice,
            format!(
                "floe field {} × {} m: {} {what} floes, concentration {concentration:.3} (target {})",
                f.length,
                f.width,
                field.len(),
                f.concentration
            ),
        )
        .with("floes", field.len() as f64, "-")
        .with("floe_concentration", concentration, "-"),
        Line::new(
            Topic::Ice,
            format!(
                "floe size mean {sm:.3} m, std {ss:.3} m; thickness mean {tm:.3} m, std {ts:.3} m"
            ),
        )
        .with("floe_size_mean", sm, "m")
        .with("floe_size_std", ss, "m")
        .with("floe_thickness_mean", tm, "m")
        .with("floe_thickness_std", ts, "m"),
    ])
}

/// The brash field as generated: its pieces, concentration, sizes, thicknesses, layer and
/// porosity (empty without one).
pub fn brash(s: &Scenario) -> Result<Vec<Line>, BrashError> {
    let Some(b) = &s.ice.brash else {
        return Ok(Vec::new());
    };
    let pieces = brash::generate(b, s.ice.density / s.water.density, s.run.seed)?;
    let st = brash::stats(&pieces, b);
    Ok(vec![
        Line::new(
            Topic::Ice,
            format!(
                "brash field {} × {} m: {} pieces in {} columns ({} single particles, the others bonded clusters), concentration {:.3} (target {})",
                b.length, b.width, st.pieces, st.columns, st.single, st.concentration, b.concentration
            ),
        )
        .with("brash_pieces", st.pieces as f64, "-")
        .with("brash_columns", st.columns as f64, "-")
        .with("brash_single", st.single as f64, "-")
        .with("brash_concentration", st.concentration, "-"),
        Line::new(
            Topic::Ice,
            format!(
                "piece size mean {:.3} m, std {:.3} m (target {} m, {:.3} m, limits {:.3}…{:.3} m); thickness mean {:.3} m, std {:.3} m (target {} m, {:.3} m, limits {:.3}…{:.3} m)",
                st.size_mean,
                st.size_std,
                b.size_mean,
                b.size_variance.sqrt(),
                b.size_min,
                b.size_max,
                st.thickness_mean,
                st.thickness_std,
                b.thickness_mean,
                b.thickness_variance.sqrt(),
                b.thickness_min,
                b.thickness_max
            ),
        )
        .with("brash_size_mean", st.size_mean, "m")
        .with("brash_size_std", st.size_std, "m")
        .with("brash_thickness_mean", st.thickness_mean, "m")
        .with("brash_thickness_std", st.thickness_std, "m"),
        Line::new(
            Topic::Ice,
            format!(
                "brash layer thickness {:.3} m ({} pieces deep; target {} m), porosity {:.3} (water share of field area × layer thickness)",
                st.layer_thickness,
                crate::scenario::validate::brash::pieces_deep(b.layer_thickness, b.thickness_mean),
                b.layer_thickness,
                st.porosity
            ),
        )
        .with("brash_layer_thickness", st.layer_thickness, "m")
        .with("brash_porosity", st.porosity, "-"),
    ])
}

/// The ridge as laid out: its sail, consolidated layer and keel, and their rubble (empty
/// without one).
pub fn ridge(s: &Scenario) -> Result<Vec<Line>, RidgeError> {
    let Some(r) = &s.ice.ridge else {
        return Ok(Vec::new());
    };
    let draft_ratio = s.ice.density / s.water.density;
    let rp = ridge::layout(r, draft_ratio, s.run.seed)?;
    let sail = ridge::porosity(&rp, ridge::RidgePart::Sail, r, draft_ratio);
    let keel = ridge::porosity(&rp, ridge::RidgePart::Keel, r, draft_ratio);
    Ok(vec![
        Line::new(
            Topic::Ice,
            format!(
                "ridge {} m long at x = {} m: sail {} m ({:.0}°), consolidated layer {} m (z {:.3}…{:.3} m, {:.2} m wide), keel {} m deep ({:.0}°, bottom {} m wide)",
                r.length,
                r.position[0],
                r.sail_height,
                r.sail_angle.to_degrees(),
                r.consolidated_thickness,
                rp.z_consolidated.0,
                rp.z_consolidated.1,
                rp.consolidated_width,
                r.keel_depth,
                r.keel_angle.to_degrees(),
                r.keel_bottom_width
            ),
        )
        .with("ridge_consolidated_bottom", rp.z_consolidated.0, "m")
        .with("ridge_consolidated_top", rp.z_consolidated.1, "m")
        .with("ridge_consolidated_width", rp.consolidated_width, "m"),
        Line::new(
            Topic::Ice,
            format!(
                "rubble porosity: sail {sail:.3}, keel {keel:.3} (target {}); cohesion {} Pa, friction tan φ = {:.3}; consolidated σc = {:.3} MPa",
                r.rubble_porosity,
                r.rubble_cohesion,
                r.rubble_friction_angle.tan(),
                r.consolidated_compressive_strength / 1e6
            ),
        )
        .with("ridge_sail_porosity", sail, "-")
        .with("ridge_keel_porosity", keel, "-"),
    ])
}

/// The wave's period, speeds and steepness (none without a wave).
pub fn wave(s: &Scenario) -> Option<Line> {
    let w = s.water.wave.as_ref()?;
    let k = WaveKinematics::new(w.length, w.height, w.depth, w.direction, s.water.gravity);
    Some(
        Line::new(
            Topic::Water,
            format!(
                "wave λ = {:.3} m, H = {} m, depth {} m: period T = {:.3} s ({}), phase speed {:.3} m/s, group speed {:.3} m/s, steepness H/λ = {:.4}",
                w.length,
                w.height,
                w.depth,
                w.period,
                if w.period_given { "given; λ derived" } else { "derived" },
                k.phase_speed(),
                k.group_speed(),
                w.height / w.length
            ),
        )
        .with("wave_length", w.length, "m")
        .with("wave_period", w.period, "s")
        .with("wave_phase_speed", k.phase_speed(), "m/s")
        .with("wave_group_speed", k.group_speed(), "m/s")
        .with("wave_steepness", w.height / w.length, "-"),
    )
}

/// How the structure moves: fixed, towed, or on springs with each axis's natural frequency
/// and damping ratio (a line under the springs' line per axis).
pub fn dynamics(s: &Scenario) -> Vec<Line> {
    match &s.structure.dynamics {
        Dynamics::Fixed => vec![Line::new(Topic::Structure, "fixed in place".into())],
        Dynamics::Towed { velocity } => vec![Line::new(
            Topic::Structure,
            format!(
                "towed at [{}, {}, {}] m/s",
                velocity.x, velocity.y, velocity.z
            ),
        )],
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
            let mut out = vec![Line::new(
                Topic::Structure,
                format!("on springs, M = {mass} kg:"),
            )];
            for (k, (axis, keys)) in AXIS_KEYS.iter().enumerate() {
                out.push(spring_axis(
                    axis,
                    keys,
                    stiffness[k],
                    damping[k],
                    f[k],
                    z[k],
                ));
            }
            out
        }
    }
}

/// A shape in words, as `icedem check` names it: `cylinder R = 0.5 m, H = 4 m`.
pub fn shape_words(shape: &Shape) -> String {
    match shape {
        Shape::Cylinder { radius, height } => format!("cylinder R = {radius} m, H = {height} m"),
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            ..
        } => format!(
            "{} cone, waterline diameter {waterline_diameter} m, angle {:.1}°",
            direction.name(),
            angle.to_degrees()
        ),
        Shape::Mesh { path, scale, .. } => format!("mesh {} (scale {scale})", path.display()),
        Shape::Composite { .. } => "composite".into(),
    }
}

/// The structure as the engine `sim` holds it: its shape (a composite's first line only:
/// its parts, each needing its own mesh, are the caller's to list under it), its place,
/// triangles and whether its surface is closed, its legs, its motion ([`dynamics`]) and its
/// local-force panels.
pub fn structure(s: &Scenario, sim: &dyn Backend) -> Vec<Line> {
    let st = &s.structure;
    let mut out = vec![match &st.shape {
        Shape::Composite { parts } => Line::new(
            Topic::Structure,
            format!(
                "composite structure of {}, moving as one:",
                counted(parts.len() as u64, "part", "parts")
            ),
        )
        .with("parts", parts.len() as f64, "-"),
        // A lone cylinder stands upright (a part may be turned).
        shape @ Shape::Cylinder { .. } => {
            Line::new(Topic::Structure, format!("vertical {}", shape_words(shape)))
        }
        shape => Line::new(Topic::Structure, shape_words(shape)),
    }];
    let mesh = sim.mesh();
    out.push(
        Line::new(
            Topic::Structure,
            format!(
                "at [{}, {}, {}] m, {} triangles, {}",
                st.position.x,
                st.position.y,
                st.position.z,
                mesh.triangles.len(),
                if mesh.is_watertight() {
                    "watertight"
                } else {
                    "open (not watertight)"
                }
            ),
        )
        .with("triangles", mesh.triangles.len() as f64, "-")
        .with("watertight", f64::from(u8::from(mesh.is_watertight())), "-"),
    );
    if st.legs.len() > 1 {
        let legs: Vec<String> = st
            .legs
            .iter()
            .map(|o| format!("[{}, {}]", o.x, o.y))
            .collect();
        out.push(
            Line::new(
                Topic::Structure,
                format!("{} legs at offsets {}", legs.len(), legs.join(", ")),
            )
            .with("legs", legs.len() as f64, "-"),
        );
    }
    out.extend(dynamics(s));
    if let Some(layout) = sim.panels() {
        let p = st.panels.as_ref();
        out.push(
            Line::new(
                Topic::Structure,
                format!(
                    "{} local-force panels: {} rows of {} m from z = {} m, {:.1}° each",
                    layout.count(),
                    p.map_or(0, |p| p.rows),
                    p.map_or(0.0, |p| p.row_height),
                    p.map_or(0.0, |p| p.bottom),
                    p.map_or(0.0, |p| p.angle.to_degrees())
                ),
            )
            .with("panels", layout.count() as f64, "-"),
        );
    }
    out
}

/// Each axis with the keys of its natural frequency, natural period and damping ratio.
const AXIS_KEYS: [(&str, [&str; 3]); 3] = [
    (
        "x",
        ["natural_frequency_x", "natural_period_x", "damping_ratio_x"],
    ),
    (
        "y",
        ["natural_frequency_y", "natural_period_y", "damping_ratio_y"],
    ),
    (
        "z",
        ["natural_frequency_z", "natural_period_z", "damping_ratio_z"],
    ),
];

/// One axis of a structure on springs: stiffness `k` [N/m], damping `c` [N·s/m], natural
/// frequency `f` [Hz] and damping ratio `z` [-], the values under `keys` ([`AXIS_KEYS`]).
fn spring_axis(axis: &str, keys: &[&'static str; 3], k: f64, c: f64, f: f64, z: f64) -> Line {
    let mut line = if k > 0.0 {
        Line::new(
            Topic::Structure,
            format!("{axis}: k = {k:e} N/m, c = {c:e} N·s/m: natural frequency {f:.4} Hz (period {:.4} s), damping ratio {z:.4}", 1.0 / f),
        )
        .with(keys[0], f, "Hz")
        .with(keys[1], 1.0 / f, "s")
        .with(keys[2], z, "-")
    } else {
        Line::new(Topic::Structure, format!("{axis}: fixed (no stiffness)"))
    };
    line.depth = 2;
    line
}

/// The figures of the built model that `icedem check` prints under `model` and the editor
/// shows beside its forms, as plain data (the Python package hands them on as they are):
/// counts, time step, steps, the run's work, first contact and, where a CPU engine holds the
/// model, what a timed sample of its steps measured ([`Measured`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelFigures {
    /// Particles as the engine holds them [-].
    pub particles: usize,
    /// Bonds as the engine holds them [-].
    pub bonds: usize,
    /// Boundary springs holding the ice's far edges [-].
    pub boundary_springs: usize,
    /// The time step the run takes [s].
    pub time_step: f64,
    /// Whether `run.time_step` fixes it; else it is [`Self::automatic_time_step`].
    pub time_step_fixed: bool,
    /// The automatic time step, the bonds' critical period over [`Self::time_step_divisor`]
    /// [s].
    pub automatic_time_step: f64,
    /// `run.time_step_divisor` [-].
    pub time_step_divisor: f64,
    /// Steps of the run [-].
    pub steps: u64,
    /// Simulated time of the run [s].
    pub duration: f64,
    /// The run's work, particles × steps [-].
    pub particle_steps: f64,
    /// When the drifting ice first touches the structure
    /// ([`crate::assemble::first_contact::first_contact`]).
    pub first_contact: FirstContact,
    /// What the timed sample measured; `None` where no engine was timed.
    pub measured: Option<Measured>,
}

/// What a timed sample of the CPU engine's steps measured ([`ModelFigures::measure`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The engine's memory after the sample, bonds and contact lists included [bytes].
    pub memory: usize,
    /// The checkpoint the engine writes [bytes].
    pub checkpoint: u64,
    /// `run.checkpoint_interval`, wall time between checkpoints (0: only when stopped) [s].
    pub checkpoint_interval: f64,
    /// The engine's worker threads [-].
    pub threads: usize,
    /// The timed sample: time per step and its spread.
    pub timing: StepTiming,
    /// The run's wall time at the sample's pace, steps × time per step [s].
    pub wall_time: f64,
    /// The sample's pace [particle-steps/s].
    pub particle_steps_per_s: f64,
}

impl ModelFigures {
    /// The figures of `model` built from `s`, with `particles` and `bonds` as an engine holds
    /// them (the model's own counts where none does), nothing measured.
    pub fn counted(s: &Scenario, model: &Model, particles: usize, bonds: usize) -> Self {
        ModelFigures {
            particles,
            bonds,
            boundary_springs: model.anchors.len(),
            time_step: model.dt,
            time_step_fixed: s.run.time_step.is_some(),
            automatic_time_step: model.auto_dt,
            time_step_divisor: s.run.time_step_divisor,
            steps: model.steps,
            duration: s.run.duration,
            particle_steps: particles as f64 * model.steps as f64,
            first_contact: contact_time(s, model),
            measured: None,
        }
    }

    /// The figures of `model` on the engine `sim` that holds it: its counts, then a timed
    /// sample of its steps ([`crate::engine::timing::time_steps`]: the model advances), its
    /// memory after them (the contact lists exist from the first step) and its checkpoint.
    pub fn measure(s: &Scenario, model: &Model, sim: &mut dyn Backend) -> Self {
        let mut figures = Self::counted(s, model, sim.particle_count(), sim.bond_count());
        let timing = time_steps(sim);
        figures.measured = Some(Measured {
            memory: sim.memory_bytes(),
            checkpoint: crate::run::checkpoint::engine_bytes(sim),
            checkpoint_interval: s.run.checkpoint_interval,
            threads: sim.threads(),
            timing,
            wall_time: timing.per_step_s * model.steps as f64,
            particle_steps_per_s: timing.rate(),
        });
        figures
    }

    /// The lines `icedem check` prints under `model`, in its order.
    pub fn lines(&self) -> Vec<Line> {
        let mut out = self.count_lines();
        out.push(self.first_contact_line());
        if let Some(m) = &self.measured {
            out.extend([
                memory_line(m),
                checkpoint_line(m),
                wall_time_line(m, self.steps),
            ]);
        }
        out
    }

    /// Particles, bonds, boundary springs, the time step and the steps.
    fn count_lines(&self) -> Vec<Line> {
        let dt_kind = if self.time_step_fixed {
            "fixed"
        } else {
            "automatic"
        };
        vec![
            Line::new(Topic::Model, format!("particles {}", self.particles)).with(
                "particles",
                self.particles as f64,
                "-",
            ),
            Line::new(Topic::Model, format!("bonds {}", self.bonds)).with(
                "bonds",
                self.bonds as f64,
                "-",
            ),
            Line::new(
                Topic::Model,
                format!("boundary springs {}", self.boundary_springs),
            )
            .with("boundary_springs", self.boundary_springs as f64, "-"),
            Line::new(
                Topic::Model,
                format!(
                    "Δt = {:.4e} s ({dt_kind}; Tbc/{} = {:.4e} s)",
                    self.time_step, self.time_step_divisor, self.automatic_time_step
                ),
            )
            .with("time_step", self.time_step, "s")
            .with("automatic_time_step", self.automatic_time_step, "s"),
            Line::new(
                Topic::Model,
                format!("steps {} for {} s", self.steps, self.duration),
            )
            .with("steps", self.steps as f64, "-")
            .with("particle_steps", self.particle_steps, "-"),
        ]
    }

    /// When the drifting ice first touches the structure, and whether that is within the run.
    fn first_contact_line(&self) -> Line {
        match self.first_contact {
            FirstContact::AtStart => {
                Line::new(Topic::Model, "ice and structure touch at t = 0".into())
                    .with("first_contact_time", 0.0, "s")
            }
            FirstContact::At { time, gap } => Line::new(
                Topic::Model,
                format!(
                    "first contact of ice and structure at t = {time:.3} s (the leading ice {gap:.3} m from the structure){}",
                    if time > self.duration {
                        format!(", after the run's {} s", self.duration)
                    } else {
                        String::new()
                    }
                ),
            )
            .with("first_contact_time", time, "s"),
            FirstContact::Never => Line::new(
                Topic::Model,
                "first contact: none (the ice does not drift onto the structure)".into(),
            ),
        }
    }
}

/// The engine's memory, in MiB and per particle it holds after the sample (crushing may have
/// removed some).
fn memory_line(m: &Measured) -> Line {
    let particles = m.timing.particles;
    Line::new(
        Topic::Model,
        format!(
            "memory {:.1} MiB ({:.0} bytes per particle, bonds included)",
            m.memory as f64 / 1048576.0,
            m.memory as f64 / particles.max(1) as f64
        ),
    )
    .with("memory", m.memory as f64, "bytes")
}

/// The checkpoint's size, per particle the engine holds after the sample, and when it is
/// written.
fn checkpoint_line(m: &Measured) -> Line {
    let particles = m.timing.particles;
    let every = if m.checkpoint_interval > 0.0 {
        format!(
            "every {} of wall time (run.checkpoint_interval) and",
            human(m.checkpoint_interval)
        )
    } else {
        "only".to_string()
    };
    Line::new(
        Topic::Model,
        format!(
            "checkpoint {} ({:.0} bytes per particle at the start) {every} when the run is stopped; `icedem run --resume DIR` continues from it",
            format_bytes(m.checkpoint as f64),
            m.checkpoint as f64 / particles.max(1) as f64
        ),
    )
    .with("checkpoint", m.checkpoint as f64, "bytes")
}

/// The wall time of `steps` steps at the sample's pace, with its spread and how it was timed.
fn wall_time_line(m: &Measured, steps: u64) -> Line {
    Line::new(
        Topic::Model,
        format!(
            "estimated wall time {} on {} ({:.2e} particle-steps/s; {}, ± their standard deviation)",
            m.timing.estimate(steps),
            counted(m.threads as u64, "thread", "threads"),
            m.particle_steps_per_s,
            m.timing.method()
        ),
    )
    .with("wall_time", m.wall_time, "s")
    .with("particle_steps_per_s", m.particle_steps_per_s, "1/s")
}

#[cfg(test)]
mod tests {
    // Rule: the model's figures are worded as `icedem check` prints them, and their values
    // are the struct's fields in the units the keys name.
    use super::*;

    fn figures() -> ModelFigures {
        ModelFigures {
            particles: 1200,
            bonds: 5000,
            boundary_springs: 40,
            time_step: 2.5e-5,
            time_step_fixed: false,
            automatic_time_step: 2.5e-5,
            time_step_divisor: 10.0,
            steps: 400_000,
            duration: 10.0,
            particle_steps: 1200.0 * 400_000.0,
            first_contact: FirstContact::At {
                time: 12.0,
                gap: 1.2,
            },
            measured: Some(Measured {
                memory: 2 * 1048576,
                checkpoint: 96_000,
                checkpoint_interval: 0.0,
                threads: 1,
                timing: StepTiming {
                    per_step_s: 1e-3,
                    spread: 0.1,
                    steps_per_sample: 40,
                    samples: 5,
                    particles: 1000,
                },
                wall_time: 400.0,
                particle_steps_per_s: 1e6,
            }),
        }
    }

    #[test]
    fn lines_read_as_check_prints_them() {
        let text: Vec<String> = figures().lines().iter().map(|l| l.to_string()).collect();
        assert_eq!(text[0], "  particles 1200");
        assert_eq!(
            text[3],
            "  Δt = 2.5000e-5 s (automatic; Tbc/10 = 2.5000e-5 s)"
        );
        assert_eq!(text[4], "  steps 400000 for 10 s");
        assert!(text[5].ends_with(", after the run's 10 s"), "{}", text[5]);
        // Per particle the engine holds after the sample (1000, not 1200).
        assert_eq!(
            text[6],
            "  memory 2.0 MiB (2097 bytes per particle, bonds included)"
        );
        assert!(text[7].contains("(96 bytes per particle at the start) only when"));
        assert!(text[8].starts_with("  estimated wall time 6.7 min ± 10 % on 1 thread"));
    }

    #[test]
    fn values_carry_the_fields() {
        let v = values(&figures().lines());
        let get = |k: &str| v.iter().find(|(key, ..)| *key == k).unwrap();
        assert_eq!(get("particle_steps").1, 4.8e8);
        assert_eq!(get("time_step"), &("time_step", 2.5e-5, "s"));
        assert_eq!(get("wall_time").1, 400.0);
        assert_eq!(get("first_contact_time").1, 12.0);
    }
}
