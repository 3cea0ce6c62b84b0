//! Semantic validation: [`RawScenario`] → [`Scenario`]. Fills every default stated in the doc
//! comments of [`super::raw`], checks every range and cross-field rule, derives the ice
//! properties, and collects every violation (not only the first) as a located diagnostic.

use std::collections::{HashMap, HashSet};

use glam::DVec3;

use super::diagnostics::{Diagnostic, Locator};
use super::model::*;
use super::raw::*;
use crate::physics::ice_properties as ice;

/// Default facets around a structure's circumference [-].
pub const DEFAULT_SEGMENTS: u32 = 48;

/// Damping ratio ζn [-] that gives restitution e in a head-on impact, SPEC (6).
pub fn damping_ratio_for_restitution(e: f64) -> f64 {
    // SPEC (6): ζn = −ln e / √(π² + ln² e)
    let l = e.ln();
    -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

struct Checker<'l, 'a> {
    loc: &'l Locator<'a>,
    diags: Vec<Diagnostic>,
    /// Paths whose value already broke a rule: cross-field rules skip them.
    bad: HashSet<String>,
    /// Paths that took their default, with the default as text.
    defaults: HashMap<String, String>,
}

impl Checker<'_, '_> {
    fn value_text(&self, path: &str) -> Option<String> {
        self.loc
            .written(path)
            .or_else(|| self.defaults.get(path).map(|d| format!("{d} (default)")))
    }

    fn err(&mut self, path: &str, rule: impl Into<String>) {
        self.bad.insert(path.to_string());
        let d = self.loc.at_value(path, self.value_text(path), rule.into());
        self.diags.push(d);
    }

    /// An error about a whole table or a missing key (no value to show).
    fn err_bare(&mut self, path: &str, rule: impl Into<String>) {
        self.bad.insert(path.to_string());
        let d = self.loc.at_value(path, None, rule.into());
        self.diags.push(d);
    }

    fn ok(&self, paths: &[&str]) -> bool {
        paths.iter().all(|p| !self.bad.contains(*p))
    }

    fn finite(&mut self, path: &str, v: f64) -> f64 {
        if !v.is_finite() {
            self.err(path, "must be a finite number");
        }
        v
    }

    fn or_default(&mut self, path: &str, v: Option<f64>, default: f64) -> f64 {
        match v {
            Some(x) => self.finite(path, x),
            None => {
                self.defaults.insert(path.to_string(), fmt_num(default));
                default
            }
        }
    }

    fn positive(&mut self, path: &str, v: f64) -> f64 {
        if self.ok(&[path]) && (v.is_nan() || v <= 0.0) {
            self.err(path, "must be > 0");
        }
        v
    }

    fn non_negative(&mut self, path: &str, v: f64) -> f64 {
        if self.ok(&[path]) && (v.is_nan() || v < 0.0) {
            self.err(path, "must be ≥ 0");
        }
        v
    }

    fn range(&mut self, path: &str, v: f64, lo: f64, hi: f64) -> f64 {
        if self.ok(&[path]) && !(lo..=hi).contains(&v) {
            self.err(
                path,
                format!("must lie in {}..={}", fmt_num(lo), fmt_num(hi)),
            );
        }
        v
    }

    fn vec3(&mut self, path: &str, v: [f64; 3]) -> DVec3 {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{path}[{i}]"), *x);
        }
        DVec3::from_array(v)
    }
}

/// A number as a short text: integers without a fraction, others in Rust's shortest form.
fn fmt_num(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Validates `raw`, locating problems with `loc`.
pub(crate) fn validate(raw: &RawScenario, loc: &Locator<'_>) -> Result<Scenario, Vec<Diagnostic>> {
    let mut c = Checker {
        loc,
        diags: Vec::new(),
        bad: HashSet::new(),
        defaults: HashMap::new(),
    };

    if raw.version != 1 {
        c.err(
            "version",
            "must be 1: this program reads scenario format version 1",
        );
    }

    let element = element(&mut c, raw.element.clone().unwrap_or_default());
    let water = water(&mut c, raw.water.clone().unwrap_or_default());
    let ice = ice_section(&mut c, &raw.ice);
    let structure = structure(&mut c, &raw.structure, element.as_ref().map(|e| e.1));
    let run = run(&mut c, &raw.run);

    // Bond strengths are reduced by β of the ice (SPEC 13).
    let element = match (element, &ice) {
        (Some((mut e, _)), Some(ice)) => {
            // SPEC (13): σb = β·σb,max (and τb = β·τb,max)
            e.bond_tensile_strength = ice.beta * e.bond_tensile_strength_max;
            e.bond_shear_strength = ice.beta * e.bond_shear_strength_max;
            Some(e)
        }
        _ => None,
    };

    match (ice, water, structure, element, run) {
        (Some(ice), Some(water), Some(structure), Some(element), Some(run))
            if c.diags.is_empty() =>
        {
            Ok(Scenario {
                title: raw.title.clone().unwrap_or_default(),
                ice,
                water,
                structure,
                element,
                run,
            })
        }
        _ => {
            if c.diags.is_empty() {
                // Unreachable in practice: every `None` above comes with a diagnostic.
                c.err_bare("", "is not a valid scenario");
            }
            Err(c.diags)
        }
    }
}

/// Returns the element and the default structure friction.
fn element(c: &mut Checker<'_, '_>, e: RawElement) -> Option<(Element, f64)> {
    let p = |k: &str| format!("element.{k}");
    let youngs_modulus = c.or_default(&p("youngs_modulus"), e.youngs_modulus, 1e9);
    c.range(&p("youngs_modulus"), youngs_modulus, 1e6, 1e11);
    let stiffness_ratio = c.or_default(&p("stiffness_ratio"), e.stiffness_ratio, 0.5);
    c.range(&p("stiffness_ratio"), stiffness_ratio, 0.1, 1.0);
    let friction = c.or_default(&p("friction"), e.friction, 0.3);
    c.range(&p("friction"), friction, 0.0, 2.0);
    let restitution = c.or_default(&p("restitution"), e.restitution, 0.3);
    c.range(&p("restitution"), restitution, 0.01, 1.0);
    let structure_friction = c.or_default(&p("structure_friction"), e.structure_friction, 0.15);
    c.range(&p("structure_friction"), structure_friction, 0.0, 2.0);
    let structure_restitution =
        c.or_default(&p("structure_restitution"), e.structure_restitution, 0.3);
    c.range(
        &p("structure_restitution"),
        structure_restitution,
        0.01,
        1.0,
    );
    let drag_coefficient = c.or_default(&p("drag_coefficient"), e.drag_coefficient, 1.0);
    c.range(&p("drag_coefficient"), drag_coefficient, 0.0, 5.0);
    let added_mass_coefficient =
        c.or_default(&p("added_mass_coefficient"), e.added_mass_coefficient, 0.5);
    c.range(
        &p("added_mass_coefficient"),
        added_mass_coefficient,
        0.0,
        2.0,
    );
    let rotational_drag_coefficient = c.or_default(
        &p("rotational_drag_coefficient"),
        e.rotational_drag_coefficient,
        0.5,
    );
    c.range(
        &p("rotational_drag_coefficient"),
        rotational_drag_coefficient,
        0.0,
        10.0,
    );
    let sb = c.or_default(
        &p("bond_tensile_strength_max"),
        e.bond_tensile_strength_max,
        1.2e6,
    );
    c.range(&p("bond_tensile_strength_max"), sb, 1e3, 1e8);
    let tb = c.or_default(
        &p("bond_shear_strength_max"),
        e.bond_shear_strength_max,
        2.0 * sb,
    );
    c.range(&p("bond_shear_strength_max"), tb, 1e3, 1e8);
    let lambda = c.or_default(&p("bond_radius_multiplier"), e.bond_radius_multiplier, 1.0);
    c.range(&p("bond_radius_multiplier"), lambda, 0.1, 1.0);
    // A bad restitution is reported once, not again through the damping derived from it.
    let restitution_ok = c.ok(&[&p("restitution")]);
    let zeta_default = if restitution_ok {
        damping_ratio_for_restitution(restitution)
    } else {
        0.0
    };
    let zeta = c.or_default(&p("bond_damping_ratio"), e.bond_damping_ratio, zeta_default);
    if restitution_ok || e.bond_damping_ratio.is_some() {
        c.range(&p("bond_damping_ratio"), zeta, 0.0, 1.0);
    }
    Some((
        Element {
            youngs_modulus,
            stiffness_ratio,
            friction,
            restitution,
            structure_restitution,
            drag_coefficient,
            added_mass_coefficient,
            rotational_drag_coefficient,
            bond_tensile_strength_max: sb,
            bond_shear_strength_max: tb,
            bond_tensile_strength: f64::NAN,
            bond_shear_strength: f64::NAN,
            bond_radius_multiplier: lambda,
            bond_damping_ratio: zeta,
        },
        structure_friction,
    ))
}

fn water(c: &mut Checker<'_, '_>, w: RawWater) -> Option<Water> {
    let density = c.or_default("water.density", w.density, 1025.0);
    c.range("water.density", density, 990.0, 1100.0);
    let gravity = c.or_default("water.gravity", w.gravity, 9.80665);
    c.range("water.gravity", gravity, 0.0, 20.0);
    let current = c.vec3("water.current", w.current.unwrap_or([0.0; 3]));
    Some(Water {
        density,
        gravity,
        current,
        wave: None,
    })
}

fn ice_section(c: &mut Checker<'_, '_>, i: &RawIce) -> Option<Ice> {
    let density = c.or_default("ice.density", i.density, 900.0);
    c.range("ice.density", density, 800.0, 1000.0);
    let strain_rate = c.or_default("ice.strain_rate", i.strain_rate, 1e-3);
    c.range("ice.strain_rate", strain_rate, 1e-8, 1e-1);
    let level = level(c, &i.level);

    let physical = i.temperature_c.is_some() || i.salinity_ppt.is_some();
    let strengths = i.flexural_strength.is_some() || i.compressive_strength.is_some();
    let derived = match (physical, strengths) {
        (true, true) => {
            let key = if i.flexural_strength.is_some() {
                "flexural_strength"
            } else {
                "compressive_strength"
            };
            c.err(
                &format!("ice.{key}"),
                "cannot be given with temperature_c/salinity_ppt: give either the physical \
                 properties (temperature_c and salinity_ppt) or the strengths (flexural_strength, \
                 optionally compressive_strength), not both",
            );
            None
        }
        (false, false) => {
            c.err_bare(
                "ice",
                "needs either temperature_c and salinity_ppt, or flexural_strength (optionally \
                 with compressive_strength)",
            );
            None
        }
        (true, false) => physical_properties(c, i, strain_rate),
        (false, true) => given_strengths(c, i, strain_rate),
    };
    let (brine_volume, flexural_strength, compressive_strength, source) = derived?;
    let level = level?;
    Some(Ice {
        density,
        temperature_c: i
            .temperature_c
            .filter(|_| source == StrengthSource::PhysicalProperties),
        salinity_ppt: i
            .salinity_ppt
            .filter(|_| source == StrengthSource::PhysicalProperties),
        brine_volume,
        beta: ice::beta(brine_volume),
        flexural_strength,
        compressive_strength,
        strain_rate,
        source,
        level: Some(level),
        floes: None,
        ridge: None,
    })
}

type Derived = (f64, f64, f64, StrengthSource);

fn physical_properties(c: &mut Checker<'_, '_>, i: &RawIce, strain_rate: f64) -> Option<Derived> {
    let (Some(t), Some(s)) = (i.temperature_c, i.salinity_ppt) else {
        let (missing, given) = if i.temperature_c.is_none() {
            ("ice.temperature_c", "salinity_ppt")
        } else {
            ("ice.salinity_ppt", "temperature_c")
        };
        c.err_bare(
            missing,
            format!("is missing: {given} needs temperature_c and salinity_ppt together"),
        );
        return None;
    };
    c.finite("ice.temperature_c", t);
    c.finite("ice.salinity_ppt", s);
    c.range(
        "ice.temperature_c",
        t,
        ice::BRINE_T_MIN_C,
        ice::BRINE_T_MAX_C,
    );
    c.range("ice.salinity_ppt", s, 0.0, 40.0);
    if !c.ok(&["ice.temperature_c", "ice.salinity_ppt", "ice.strain_rate"]) {
        return None;
    }
    let nb_ppt = match ice::brine_volume_ppt(t, s) {
        Ok(v) => v,
        Err(e) => {
            c.err("ice.temperature_c", e.to_string());
            return None;
        }
    };
    let nb = nb_ppt / 1000.0;
    if nb >= ice::COMPRESSIVE_POROSITY_LIMIT {
        c.err(
            "ice.salinity_ppt",
            format!(
                "gives a brine volume of {nb_ppt:.0} ‰ with temperature_c = {t}: at 270 ‰ or more \
                 the compressive strength (Timco & Frederking 1990) is zero"
            ),
        );
        return None;
    }
    Some((
        nb,
        ice::flexural_strength(nb),
        ice::compressive_strength(nb, strain_rate),
        StrengthSource::PhysicalProperties,
    ))
}

fn given_strengths(c: &mut Checker<'_, '_>, i: &RawIce, strain_rate: f64) -> Option<Derived> {
    let Some(sf) = i.flexural_strength else {
        c.err(
            "ice.compressive_strength",
            "is given only with flexural_strength (or give temperature_c and salinity_ppt)",
        );
        return None;
    };
    c.finite("ice.flexural_strength", sf);
    c.range(
        "ice.flexural_strength",
        sf,
        0.05e6,
        ice::FLEXURAL_STRENGTH_MAX,
    );
    if let Some(sc) = i.compressive_strength {
        c.finite("ice.compressive_strength", sc);
        c.positive("ice.compressive_strength", sc);
    }
    if !c.ok(&[
        "ice.flexural_strength",
        "ice.compressive_strength",
        "ice.strain_rate",
    ]) {
        return None;
    }
    let nb = match ice::brine_volume_from_flexural(sf) {
        Ok(v) => v,
        Err(e) => {
            c.err("ice.flexural_strength", e.to_string());
            return None;
        }
    };
    let sc = match i.compressive_strength {
        Some(sc) => sc,
        None if nb < ice::COMPRESSIVE_POROSITY_LIMIT => ice::compressive_strength(nb, strain_rate),
        None => {
            c.err(
                "ice.flexural_strength",
                format!(
                    "implies a brine volume of {:.0} ‰, where the derived compressive strength \
                     (Timco & Frederking 1990) is zero: give compressive_strength too",
                    nb * 1000.0
                ),
            );
            return None;
        }
    };
    Some((nb, sf, sc, StrengthSource::Strengths))
}

fn level(c: &mut Checker<'_, '_>, l: &RawLevelIce) -> Option<LevelIce> {
    let p = |k: &str| format!("ice.level.{k}");
    let length = c.finite(&p("length"), l.length);
    c.positive(&p("length"), length);
    let width = c.finite(&p("width"), l.width);
    c.positive(&p("width"), width);
    let thickness = c.finite(&p("thickness"), l.thickness);
    c.positive(&p("thickness"), thickness);
    let d = c.finite(&p("particle_diameter"), l.particle_diameter);
    c.positive(&p("particle_diameter"), d);
    if c.ok(&[&p("thickness"), &p("particle_diameter")]) && thickness < d {
        c.err(
            &p("thickness"),
            format!(
                "must be ≥ ice.level.particle_diameter = {} (at least one particle)",
                fmt_num(d)
            ),
        );
    }
    if c.ok(&[&p("length"), &p("particle_diameter")]) && length < d {
        c.err(
            &p("length"),
            format!("must be ≥ ice.level.particle_diameter = {}", fmt_num(d)),
        );
    }
    if c.ok(&[&p("width"), &p("particle_diameter")]) && width < d {
        c.err(
            &p("width"),
            format!("must be ≥ ice.level.particle_diameter = {}", fmt_num(d)),
        );
    }
    for (i, x) in l.position.iter().enumerate() {
        c.finite(&format!("ice.level.position[{i}]"), *x);
    }
    let velocity = c.vec3(&p("velocity"), l.velocity.unwrap_or([0.0; 3]));
    let kb_kn = c.or_default(&p("kb_kn"), l.kb_kn, 0.0);
    c.range(&p("kb_kn"), kb_kn, 0.0, 1.0);
    Some(LevelIce {
        length,
        width,
        thickness,
        particle_diameter: d,
        packing: l.packing.unwrap_or(Packing::Cubic),
        position: l.position,
        velocity,
        kb_kn,
    })
}

fn segments(c: &mut Checker<'_, '_>, s: Option<u32>) -> u32 {
    let n = s.unwrap_or(DEFAULT_SEGMENTS);
    if s.is_none() {
        c.defaults
            .insert("structure.segments".into(), n.to_string());
    }
    if !(8..=1024).contains(&n) {
        c.err("structure.segments", "must lie in 8..=1024");
    }
    n
}

fn structure(
    c: &mut Checker<'_, '_>,
    s: &RawStructure,
    default_friction: Option<f64>,
) -> Option<Structure> {
    let (position, segs, friction) = match s {
        RawStructure::Cylinder {
            position,
            segments: n,
            friction,
            ..
        }
        | RawStructure::Cone {
            position,
            segments: n,
            friction,
            ..
        } => (position, n, friction),
    };
    let position = c.vec3("structure.position", *position);
    let segments = segments(c, *segs);
    let friction = match friction {
        Some(f) => c.finite("structure.friction", *f),
        None => {
            let f = default_friction.unwrap_or(0.15);
            c.defaults.insert(
                "structure.friction".into(),
                format!("{} (element.structure_friction)", fmt_num(f)),
            );
            f
        }
    };
    c.range("structure.friction", friction, 0.0, 2.0);
    let shape = match s {
        RawStructure::Cylinder { radius, height, .. } => {
            let radius = c.finite("structure.radius", *radius);
            c.positive("structure.radius", radius);
            let height = c.finite("structure.height", *height);
            c.positive("structure.height", height);
            Shape::Cylinder { radius, height }
        }
        RawStructure::Cone {
            direction,
            waterline_diameter,
            angle_deg,
            cone_height,
            shaft_diameter,
            shaft_height,
            ..
        } => {
            let dw = c.finite("structure.waterline_diameter", *waterline_diameter);
            c.positive("structure.waterline_diameter", dw);
            let a = c.finite("structure.angle_deg", *angle_deg);
            c.range("structure.angle_deg", a, 10.0, 85.0);
            let hc = c.finite("structure.cone_height", *cone_height);
            c.positive("structure.cone_height", hc);
            let ds = c.finite("structure.shaft_diameter", *shaft_diameter);
            c.positive("structure.shaft_diameter", ds);
            let hs = c.or_default("structure.shaft_height", *shaft_height, 2.0);
            c.non_negative("structure.shaft_height", hs);
            let all = [
                "structure.waterline_diameter",
                "structure.angle_deg",
                "structure.cone_height",
                "structure.shaft_diameter",
                "structure.position[2]",
            ];
            if c.ok(&all[..2]) && c.ok(&["structure.shaft_diameter"]) && ds >= dw {
                c.err(
                    "structure.shaft_diameter",
                    format!(
                        "must be smaller than structure.waterline_diameter = {}",
                        fmt_num(dw)
                    ),
                );
            }
            if c.ok(&all) {
                cone_geometry(c, *direction, dw, a.to_radians(), hc, ds, position.z);
            }
            Shape::Cone {
                direction: *direction,
                waterline_diameter: dw,
                angle: a.to_radians(),
                cone_height: hc,
                shaft_diameter: ds,
                shaft_height: hs,
            }
        }
    };
    Some(Structure {
        position,
        shape,
        segments,
        friction,
    })
}

/// Cone consistency (see the doc comments of `RawStructure::Cone`): a single cone narrows to
/// the shaft diameter, so the waterline must lie on it; an upward-downward cone's narrow ends
/// must be no narrower than the shaft; the shaft reaches down to the cone's lowest point.
fn cone_geometry(
    c: &mut Checker<'_, '_>,
    direction: ConeDirection,
    dw: f64,
    angle: f64,
    hc: f64,
    ds: f64,
    z_ref: f64,
) {
    // Height over which the cone narrows from dw to ds: (dw − ds)/2 · tan α.
    let reach = 0.5 * (dw - ds) * angle.tan();
    let lowest = match direction {
        ConeDirection::Upward | ConeDirection::Downward => {
            if hc < reach {
                c.err(
                    "structure.cone_height",
                    format!(
                        "must be ≥ (waterline_diameter − shaft_diameter)/2·tan(angle) = {} so \
                         that the cone reaches the waterline",
                        fmt_num(reach)
                    ),
                );
                return;
            }
            if direction == ConeDirection::Upward {
                reach - hc
            } else {
                -reach
            }
        }
        ConeDirection::UpwardDownward => {
            if hc > reach {
                c.err(
                    "structure.cone_height",
                    format!(
                        "must be ≤ (waterline_diameter − shaft_diameter)/2·tan(angle) = {}: each \
                         cone must not narrow below the shaft diameter",
                        fmt_num(reach)
                    ),
                );
                return;
            }
            -hc
        }
    };
    if z_ref > lowest + 1e-12 {
        c.err(
            "structure.position[2]",
            format!(
                "must be ≤ {} (the cone's lowest point): the shaft starts at the reference point",
                fmt_num(lowest)
            ),
        );
    }
}

fn run(c: &mut Checker<'_, '_>, r: &RawRun) -> Option<Run> {
    let duration = c.finite("run.duration", r.duration);
    c.positive("run.duration", duration);
    let time_step = r.time_step.map(|dt| {
        c.finite("run.time_step", dt);
        c.positive("run.time_step", dt)
    });
    let divisor = c.or_default("run.time_step_divisor", r.time_step_divisor, 50.0);
    c.range("run.time_step_divisor", divisor, 10.0, 1000.0);
    let output_interval = c.or_default("run.output_interval", r.output_interval, 0.01);
    c.positive("run.output_interval", output_interval);
    if c.ok(&["run.output_interval", "run.duration"]) && output_interval > duration {
        c.err(
            "run.output_interval",
            format!("must be ≤ run.duration = {}", fmt_num(duration)),
        );
    }
    if let Some(dt) = time_step {
        if c.ok(&["run.output_interval", "run.time_step"]) && output_interval < dt {
            c.err(
                "run.output_interval",
                format!("must be ≥ run.time_step = {}", fmt_num(dt)),
            );
        }
    }
    let frame_interval = c.or_default("run.frame_interval", r.frame_interval, 0.1);
    c.positive("run.frame_interval", frame_interval);
    let skin = c.or_default("run.skin", r.skin, 0.2);
    c.range("run.skin", skin, 0.01, 1.0);
    let seed = r.seed.unwrap_or(1);
    if seed > i64::MAX as u64 {
        c.err(
            "run.seed",
            "must be ≤ 9223372036854775807 (the largest TOML integer)",
        );
    }
    Some(Run {
        duration,
        time_step,
        time_step_divisor: divisor,
        output_interval,
        frame_interval,
        skin,
        seed,
    })
}
