//! Semantic validation: [`RawScenario`] → [`Scenario`]. Fills every default stated in the doc
//! comments of [`super::raw`], checks every range and cross-field rule, derives the ice
//! properties, and collects every violation (not only the first) as a located diagnostic.
//!
//! The plain keys of the tables declared with `section!` are read by their generated
//! `from_keys` (through [`super::section::Checks`], implemented by the `Checker` here, so a
//! declared default and range give the same messages everywhere); the functions here check
//! what depends on other keys and fill the `code` keys in with struct update syntax.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use glam::DVec3;

use super::diagnostics::{Diagnostic, Locator};
use super::model::*;
use super::raw::*;
pub(crate) use super::schema::fmt_num;
use crate::physics::ice_properties as ice;

pub mod brash;
mod composite;

// Declared with the keys that take them (raw.rs), named here for the code that uses them.
pub use super::raw::{
    BOND_COMPRESSIVE_STRENGTH_MAX_RANGE, BOND_STRENGTH_MAX_RANGE, DEFAULT_BOND_FRICTION_ANGLE_DEG,
    DEFAULT_CHECKPOINT_INTERVAL, DEFAULT_CRUSHING_REMOVAL_FRACTION, DEFAULT_SEGMENTS,
};

/// Longest simulated time a run may ask for [s] (11.6 days; ice–structure runs last
/// seconds to hours).
pub const MAX_DURATION: f64 = 1e6;
/// Whether the crushing contact at the structure is on by default (SPEC §2.4b).
pub const DEFAULT_CRUSHING: bool = true;
/// Default σcb,max/σb,max [-] (SPEC 11b).
pub const DEFAULT_COMPRESSIVE_TO_TENSILE: f64 = 10.0;

/// Longest scenario title [characters]: it heads `check`'s summary, the preview and the
/// plots, where a longer one is unreadable (and a 50 MB one floods the terminal).
pub const MAX_TITLE_CHARS: usize = 200;

/// Half-width of the model's domain [m]: every coordinate of the ice, the structure and its
/// placed mesh must satisfy |x|, |y|, |z| ≤ this (checked here and when the mesh is placed),
/// and a particle that leaves it stops the run (the blow-up guard). At 1e5 m the spacing of f64 is about
/// 1.5e-11 m, so contact overlaps of 1e-5 m and bond stretches stay resolved to six digits;
/// far beyond it positions round to steps as large as the particles and a lattice collapses
/// (at 1e12 m bonds break with no contact at all, at 1e308 m x overflows to inf).
pub const DOMAIN_LIMIT: f64 = 1e5;

/// Why coordinates are limited to [`DOMAIN_LIMIT`], for the messages that enforce it.
pub fn domain_reason() -> String {
    format!(
        "f64 resolves {:.1e} m at {} m, fine for contact overlaps of 1e-5 m; far beyond, \
         positions round to steps as large as the particles and the ice lattice collapses",
        // The next f64 above the (positive) limit: its spacing there.
        f64::from_bits(DOMAIN_LIMIT.to_bits() + 1) - DOMAIN_LIMIT,
        fmt_num(DOMAIN_LIMIT)
    )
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

    /// A number key with the default and range its declaration gives
    /// ([`super::schema::number_rule`]): the value (finite), or the default where the
    /// file leaves it out (noted for the resolved file); an error where it breaks the range.
    fn number(&mut self, path: &str, v: Option<f64>) -> f64 {
        let rule = super::schema::number_rule(path);
        let x = match (v, rule.default) {
            (Some(x), _) => self.finite(path, x),
            (None, Some(d)) => {
                self.defaults.insert(path.to_string(), fmt_num(d));
                d
            }
            (None, None) => {
                self.err(path, "is required");
                f64::NAN
            }
        };
        if self.ok(&[path]) {
            if let Some(why) = rule.broken_by(x) {
                self.err(path, why);
            }
        }
        x
    }

    /// A number `v` of the key `path` held to the range its declaration gives
    /// ([`super::schema::number_rule`]).
    fn declared(&mut self, path: &str, v: f64) -> f64 {
        let rule = super::schema::number_rule(path);
        debug_assert!(
            rule.range_text().is_some(),
            "{path} declares no range in scenario/raw.rs"
        );
        if self.ok(&[path]) {
            if let Some(why) = rule.broken_by(v) {
                self.err(path, why);
            }
        }
        v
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

    /// Whether the file holds `path` (a key or a table), even if a structural error dropped it.
    fn in_file(&self, path: &str) -> bool {
        self.loc.values.contains_key(path) || self.loc.keys.contains_key(path)
    }

    /// A finite value at least `min`; `what` names the bound in the message.
    fn at_least(&mut self, path: &str, v: f64, min: f64, what: &str) -> f64 {
        if self.ok(&[path]) && (v.is_nan() || v < min) {
            self.err(path, format!("must be ≥ {what}"));
        }
        v
    }

    /// A coordinate [m] inside the domain, |v| ≤ [`DOMAIN_LIMIT`].
    fn in_domain(&mut self, path: &str, v: f64) {
        if self.ok(&[path]) && v.abs() > DOMAIN_LIMIT {
            self.err(
                path,
                format!(
                    "is outside the model's domain ({}): it must lie within ±{}",
                    domain_reason(),
                    fmt_num(DOMAIN_LIMIT)
                ),
            );
        }
    }

    /// The far end `start + extent` [m] of a body along `axis` inside the domain; the error
    /// goes on the extent's key `path`, naming the start's key `start_path`.
    fn reach_in_domain(
        &mut self,
        path: &str,
        start_path: &str,
        start: f64,
        extent: f64,
        axis: &str,
    ) {
        let end = start + extent;
        if self.ok(&[path, start_path]) && end.abs() > DOMAIN_LIMIT {
            self.err(
                path,
                format!(
                    "with {start_path} = {} reaches {axis} = {}, outside the model's domain \
                     ({}): it must end within ±{}",
                    fmt_num(start),
                    fmt_num(end),
                    domain_reason(),
                    fmt_num(DOMAIN_LIMIT)
                ),
            );
        }
    }

    fn vec3(&mut self, path: &str, v: [f64; 3]) -> DVec3 {
        for (i, x) in v.iter().enumerate() {
            self.finite(&format!("{path}[{i}]"), *x);
        }
        DVec3::from_array(v)
    }
}

/// What the sections declared once ([`super::section`]) ask of validation.
impl super::section::Checks for Checker<'_, '_> {
    fn number(&mut self, path: &str, v: Option<f64>) -> f64 {
        Checker::number(self, path, v)
    }

    fn vector(&mut self, path: &str, v: [f64; 3]) -> DVec3 {
        self.vec3(path, v)
    }

    fn took_default(&mut self, path: &str, text: String) {
        self.defaults.insert(path.to_string(), text);
    }
}

/// A derived number as a short text: five significant digits.
fn fmt_derived(x: f64) -> String {
    format!("{x:.4e}")
        .parse::<f64>()
        .map_or_else(|_| fmt_num(x), fmt_num)
}

/// Validates `raw`, locating problems with `loc`. The errors may be empty when the only
/// problems are values the structural stage already reported and dropped.
///
/// A relative mesh `file` is taken from `base` (the scenario file's folder, or empty for the
/// current folder).
pub(crate) fn validate(
    raw: &RawScenario,
    loc: &Locator<'_>,
    base: &Path,
) -> Result<Scenario, Vec<Diagnostic>> {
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

    if let Some(title) = &raw.title {
        let n = title.chars().count();
        if n > MAX_TITLE_CHARS {
            // Not echoed: the value is the problem.
            c.err_bare(
                "title",
                format!("has {n} characters; it must have at most {MAX_TITLE_CHARS}"),
            );
        }
    }
    let element = element(&mut c, raw.element.clone().unwrap_or_default());
    let water = water(&mut c, &raw.water.clone().unwrap_or_default());
    let ice = ice_section(&mut c, &raw.ice, water.as_ref().map(|w| w.density));
    let structure = structure(
        &mut c,
        &raw.structure,
        element.as_ref().map(|e| e.structure_friction),
        base,
    );
    let run = run(&mut c, &raw.run);

    // Bond strengths are reduced by β of the ice (SPEC 13).
    let element = match (element, &ice) {
        (Some(mut e), Some(ice)) => {
            // SPEC (13): σb = β·σb,max (and τb = β·τb,max)
            e.bond_tensile_strength = ice.beta * e.bond_tensile_strength_max;
            e.bond_shear_strength = ice.beta * e.bond_shear_strength_max;
            e.bond_compressive_strength = ice.beta * e.bond_compressive_strength_max;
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
        // Every `None` above comes with a diagnostic, here or (for a value the structural
        // stage dropped) in the caller's list; `parse` covers an empty list all the same.
        _ => Err(c.diags),
    }
}

/// The element table: its declared keys, then the bond strengths and damping whose defaults
/// derive from other keys, and the crushing contact.
fn element(c: &mut Checker<'_, '_>, e: RawElement) -> Option<Element> {
    let p = |k: &str| format!("element.{k}");
    let keys = Element::from_keys(c, &e);
    let sb = keys.bond_tensile_strength_max;
    let tb = c.or_default(
        &p("bond_shear_strength_max"),
        e.bond_shear_strength_max,
        2.0 * sb,
    );
    c.declared(&p("bond_shear_strength_max"), tb);
    let scb = c.or_default(
        &p("bond_compressive_strength_max"),
        e.bond_compressive_strength_max,
        DEFAULT_COMPRESSIVE_TO_TENSILE * sb,
    );
    c.declared(&p("bond_compressive_strength_max"), scb);
    // A bad restitution is reported once, not again through the damping derived from it.
    let restitution_ok = c.ok(&[&p("restitution")]);
    let zeta_default = if restitution_ok {
        crate::physics::contact::damping_ratio(keys.restitution)
    } else {
        0.0
    };
    let zeta = c.or_default(&p("bond_damping_ratio"), e.bond_damping_ratio, zeta_default);
    if restitution_ok || e.bond_damping_ratio.is_some() {
        c.declared(&p("bond_damping_ratio"), zeta);
    }
    let crushing_on = e.crushing.unwrap_or(DEFAULT_CRUSHING);
    if e.crushing.is_none() {
        c.defaults
            .insert(p("crushing"), DEFAULT_CRUSHING.to_string());
    }
    if let Some(pc) = e.crushing_pressure {
        c.declared(&p("crushing_pressure"), pc);
    }
    let exponent = c.number(&p("pressure_area_exponent"), e.pressure_area_exponent);
    let removal = c.number(&p("crushing_removal_fraction"), e.crushing_removal_fraction);
    let crushing = crushing_on.then_some(Crushing {
        pressure: e.crushing_pressure,
        pressure_area_exponent: exponent,
        removal_fraction: removal,
    });
    Some(Element {
        bond_shear_strength_max: tb,
        bond_compressive_strength_max: scb,
        bond_damping_ratio: zeta,
        crushing,
        // Reduced by β of the ice in `validate` (SPEC 13).
        bond_tensile_strength: f64::NAN,
        bond_shear_strength: f64::NAN,
        bond_compressive_strength: f64::NAN,
        ..keys
    })
}

fn water(c: &mut Checker<'_, '_>, w: &RawWater) -> Option<Water> {
    let keys = Water::from_keys(c, w);
    let wave = match &w.wave {
        Some(raw) => Some(wave(c, raw, keys.gravity)?),
        None => None,
    };
    Some(Water { wave, ..keys })
}

/// Depth-limited breaking: a wave higher than this fraction of the depth breaks [-].
const DEPTH_BREAKING_RATIO: f64 = 0.78;
/// Steepness limit H/λ of a regular wave before it breaks (Michell 1893, ≈ 0.142) [-].
const MAX_STEEPNESS: f64 = 1.0 / 7.0;

fn wave(c: &mut Checker<'_, '_>, w: &RawWave, gravity: f64) -> Option<Wave> {
    let p = |k: &str| format!("water.wave.{k}");
    let keys = Wave::from_keys(c, w);
    let depth = keys.depth;
    let height = c.finite(&p("height"), w.height);
    c.positive(&p("height"), height);
    if let Some(l) = w.length {
        c.finite(&p("length"), l);
        c.declared(&p("length"), l);
    }
    if let Some(t) = w.period {
        c.finite(&p("period"), t);
        c.declared(&p("period"), t);
    }
    let (length, period) = match (w.length, w.period) {
        (Some(_), Some(_)) => {
            c.err(
                &p("period"),
                "cannot be given with water.wave.length: give the length or the period, and the \
                 other is derived",
            );
            return None;
        }
        (None, None) => {
            // A length or period dropped by the structural stage is reported there already.
            if !c.in_file(&p("length")) && !c.in_file(&p("period")) {
                c.err_bare(
                    "water.wave",
                    "needs `length` or `period` (exactly one; the other is derived)",
                );
            }
            return None;
        }
        given => given,
    };
    if c.ok(&[&p("height"), &p("depth")]) && height >= DEPTH_BREAKING_RATIO * depth {
        c.err(
            &p("height"),
            format!(
                "must be < {DEPTH_BREAKING_RATIO}·water.wave.depth = {}: a wave this high breaks \
                 in {} m of water (depth-limited breaking)",
                fmt_derived(DEPTH_BREAKING_RATIO * depth),
                fmt_num(depth)
            ),
        );
    }
    let inputs = [
        &p("height"),
        &p("depth"),
        &p("length"),
        &p("period"),
        "water.gravity",
    ];
    if !c.ok(&inputs) {
        return None;
    }
    if gravity <= 0.0 {
        c.err(
            "water.gravity",
            "must be > 0 with a wave: the dispersion relation needs gravity",
        );
        return None;
    }
    let (t, l) = match wave_period_and_length(length, period, height, depth, gravity) {
        Ok(tl) => tl,
        Err(e) => {
            let key = if period.is_some() { "period" } else { "length" };
            c.err(&p(key), e);
            return None;
        }
    };
    let steepness = height / l;
    if steepness > MAX_STEEPNESS {
        let from = if period.is_some() {
            format!(", derived from water.wave.period = {} s", fmt_derived(t))
        } else {
            String::new()
        };
        c.err(
            &p("height"),
            format!(
                "must be ≤ λ/7 = {}: the steepness H/λ = {:.3} is above the breaking limit 1/7 \
                 = 0.143 (λ = {} m{from})",
                fmt_derived(l / 7.0),
                steepness,
                fmt_derived(l)
            ),
        );
        return None;
    }
    Some(Wave {
        height,
        length: l,
        period: t,
        period_given: period.is_some(),
        ..keys
    })
}

/// The period and length [s, m] of a regular wave from one of them, by the finite-depth
/// dispersion relation with the Stokes amplitude correction (SPEC §1.1):
/// ω² = g·k·tanh(k·d)·(1 + (k·H/2)²), k = 2π/λ, ω = 2π/T.
/// A given period is solved for k by bisection (the right side grows monotonically in k).
fn wave_period_and_length(
    length: Option<f64>,
    period: Option<f64>,
    height: f64,
    depth: f64,
    g: f64,
) -> Result<(f64, f64), String> {
    use std::f64::consts::TAU;
    let omega2 = |k: f64| g * k * (k * depth).tanh() * (1.0 + (0.5 * k * height).powi(2));
    let usable = |x: f64| x.is_finite() && x > 0.0;
    if !(usable(height) && usable(depth) && usable(g)) {
        return Err("needs a finite, positive height, depth and gravity".into());
    }
    match (length, period) {
        (Some(l), None) if usable(l) => {
            // SPEC §1.1: ω² = g·k·tanh(k·d)·(1 + (k·H/2)²)
            let w = omega2(TAU / l).sqrt();
            let t = TAU / w;
            if usable(t) {
                Ok((t, l))
            } else {
                Err(format!("gives no finite wave period (ω = {w} rad/s)"))
            }
        }
        (None, Some(t)) if usable(t) => {
            let target = (TAU / t).powi(2);
            // f(0) = 0 < ω²; grow the upper bound until it brackets the root.
            let mut hi = (target / g).max((target / (g * depth)).sqrt());
            let mut tries = 0;
            while omega2(hi) < target {
                hi *= 2.0;
                tries += 1;
                if tries > 200 || !hi.is_finite() {
                    return Err(format!("gives no wave length for a period of {t} s"));
                }
            }
            let mut lo = 0.0;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if omega2(mid) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let l = TAU / (0.5 * (lo + hi));
            if usable(l) {
                Ok((t, l))
            } else {
                Err(format!("gives no finite wave length for a period of {t} s"))
            }
        }
        _ => Err("needs exactly one of a finite, positive length or period".into()),
    }
}

/// `water_density` is ρw when the water section could be read.
fn ice_section(c: &mut Checker<'_, '_>, i: &RawIce, water_density: Option<f64>) -> Option<Ice> {
    let keys = Ice::from_keys(c, i);
    let (density, strain_rate) = (keys.density, keys.strain_rate);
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
    let compressive = derived.map(|d| d.2);
    // ρi/ρw: the floating draft as a fraction of the thickness, when both densities are good.
    let draft_ratio = water_density
        .filter(|_| c.ok(&["ice.density", "water.density"]))
        .map(|rw| density / rw);
    let body = ice_body(c, i, compressive, draft_ratio);
    let (brine_volume, flexural_strength, compressive_strength, source) = derived?;
    let (level, floes, ridge, brash) = body?;
    Some(Ice {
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
        source,
        level,
        floes,
        ridge,
        brash,
        ..keys
    })
}

/// A section that failed its own rules is `Some(None)` (and clears `ok`); one not given or
/// dropped by the structural stage is `None`.
fn section_result<T>(x: Option<Option<T>>, ok: &mut bool) -> Option<T> {
    match x {
        Some(Some(v)) => Some(v),
        Some(None) => {
            *ok = false;
            None
        }
        None => None,
    }
}

type Body = (
    Option<LevelIce>,
    Option<FloeField>,
    Option<Ridge>,
    Option<BrashField>,
);

/// The ice body: level ice, a floe field, a ridge (alone or embedded in the level ice).
/// `compressive` is the ice's compressive strength when it could be derived.
/// `draft_ratio` is ρi/ρw when both densities are good.
fn ice_body(
    c: &mut Checker<'_, '_>,
    i: &RawIce,
    compressive: Option<f64>,
    draft_ratio: Option<f64>,
) -> Option<Body> {
    // A section dropped by the structural stage is already reported: it still counts as
    // present for the rules on which sections go together.
    let present = |c: &Checker<'_, '_>, key: &str, given: bool| given || c.in_file(key);
    let has_level = present(c, "ice.level", i.level.is_some());
    let has_floes = present(c, "ice.floes", i.floes.is_some());
    let has_ridge = present(c, "ice.ridge", i.ridge.is_some());
    let has_brash = present(c, "ice.brash", i.brash.is_some());
    if !(has_level || has_floes || has_ridge || has_brash) {
        c.err_bare(
            "ice",
            "needs an ice body: at least one of [ice.level], [ice.floes], [ice.ridge] and \
             [ice.brash]",
        );
        return None;
    }
    let mut ok = true;
    if has_brash && (has_level || has_floes || has_ridge) {
        let other = if has_level {
            "[ice.level]"
        } else if has_floes {
            "[ice.floes]"
        } else {
            "[ice.ridge]"
        };
        c.err_bare(
            "ice.brash",
            format!("cannot be combined with {other}: a brash field is its own scenario"),
        );
        ok = false;
    }
    if has_floes && (has_level || has_ridge) {
        let other = if has_level {
            "[ice.level]"
        } else {
            "[ice.ridge]"
        };
        c.err_bare(
            "ice.floes",
            format!(
                "cannot be combined with {other}: a field of floes is its own scenario (a ridge \
                 can be embedded in [ice.level] instead)"
            ),
        );
        ok = false;
    }
    let level = i.level.as_ref().map(|l| level(c, l));
    let floes = i.floes.as_ref().map(|f| floes(c, f));
    let ridge = i.ridge.as_ref().map(|r| {
        let level = level.as_ref().and_then(|l| l.as_ref());
        ridge(c, r, level, compressive, draft_ratio)
    });
    let level = section_result(level, &mut ok);
    let floes = section_result(floes, &mut ok);
    let ridge = section_result(ridge, &mut ok);
    let brash = i.brash.as_ref().map(|b| brash::brash(c, b));
    let brash = section_result(brash, &mut ok);
    ok.then_some((level, floes, ridge, brash))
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
    c.declared("ice.salinity_ppt", s);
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
    c.declared("ice.flexural_strength", sf);
    if let Some(sc) = i.compressive_strength {
        c.finite("ice.compressive_strength", sc);
        c.declared("ice.compressive_strength", sc);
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
    c.declared(&p("length"), length);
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
        c.in_domain(&format!("ice.level.position[{i}]"), *x);
    }
    let [x0, y0] = l.position;
    c.reach_in_domain(&p("length"), "ice.level.position[0]", x0, length, "x");
    c.reach_in_domain(&p("width"), "ice.level.position[1]", y0, width, "y");
    c.in_domain(&p("thickness"), thickness);
    Some(LevelIce {
        length,
        width,
        thickness,
        particle_diameter: d,
        position: l.position,
        ..LevelIce::from_keys(c, l)
    })
}

/// Concentration above which random placement without overlap rarely succeeds: random
/// sequential packing of discs jams near 0.55, of rectangles near 0.55–0.6 [-].
const MAX_RANDOM_CONCENTRATION: f64 = 0.7;

impl FloeKind {
    fn name(self) -> &'static str {
        match self {
            FloeKind::Polygon => "polygon",
            FloeKind::Circle => "circle",
            FloeKind::Rectangle => "rectangle",
        }
    }
}

/// The floe kinds a kind-specific key of `[ice.floes]` belongs to.
const FLOE_KIND_KEYS: &[(&str, &[FloeKind])] = &[
    ("average_size", &[FloeKind::Polygon]),
    ("thickness", &[FloeKind::Polygon]),
    ("size_mean", &[FloeKind::Circle, FloeKind::Rectangle]),
    ("size_variance", &[FloeKind::Circle, FloeKind::Rectangle]),
    ("thickness_mean", &[FloeKind::Circle, FloeKind::Rectangle]),
    (
        "thickness_variance",
        &[FloeKind::Circle, FloeKind::Rectangle],
    ),
    ("aspect_ratio", &[FloeKind::Rectangle]),
];

/// `ice.floes.<key>`.
fn floe_key(key: &str) -> String {
    format!("ice.floes.{key}")
}

/// The common keys of `[ice.floes]` as checked, and what the kind-specific checks need of them.
struct FloeArea {
    /// Field length along x [m].
    length: f64,
    /// Field width along y [m].
    width: f64,
    /// Particle diameter [m].
    d: f64,
    /// Area concentration [-].
    conc: f64,
    /// The particle diameter passed its checks.
    d_ok: bool,
    /// Length and width passed their checks.
    area_ok: bool,
}

impl FloeArea {
    /// The smaller side of the field [m].
    fn smaller_side(&self) -> f64 {
        self.length.min(self.width)
    }
}

fn floes(c: &mut Checker<'_, '_>, f: &RawFloes) -> Option<FloeField> {
    let keys = FloeField::from_keys(c, f);
    let mut ok = floe_keys_match_kind(c, f);
    let area = floe_area(c, f);
    let shapes = match f.kind {
        FloeKind::Polygon => polygon_floes(c, f, &area, &mut ok),
        FloeKind::Circle | FloeKind::Rectangle => random_floes(c, f, &area, &mut ok),
    };
    let shapes = shapes?;
    ok.then_some(FloeField {
        length: area.length,
        width: area.width,
        position: f.position,
        concentration: area.conc,
        shapes,
        particle_diameter: area.d,
        ..keys
    })
}

/// Reports each kind-specific key given for a kind it does not belong to; `false` if any.
fn floe_keys_match_kind(c: &mut Checker<'_, '_>, f: &RawFloes) -> bool {
    let p = floe_key;
    let kind = f.kind;
    let given = |k: &str| match k {
        "average_size" => f.average_size.is_some(),
        "thickness" => f.thickness.is_some(),
        "size_mean" => f.size_mean.is_some(),
        "size_variance" => f.size_variance.is_some(),
        "thickness_mean" => f.thickness_mean.is_some(),
        "thickness_variance" => f.thickness_variance.is_some(),
        "aspect_ratio" => f.aspect_ratio.is_some(),
        _ => false,
    };
    let mut ok = true;
    for (key, kinds) in FLOE_KIND_KEYS {
        if !kinds.contains(&kind) && (given(key) || c.in_file(&p(key))) {
            let owners: Vec<String> = kinds.iter().map(|k| format!("\"{}\"", k.name())).collect();
            c.err(
                &p(key),
                format!(
                    "belongs to kind = {}, not to kind = \"{}\"",
                    owners.join(" and "),
                    kind.name()
                ),
            );
            ok = false;
        }
    }
    ok
}

/// A kind-specific key required by `kind`; `None` (an error, and `ok` cleared) when it is
/// missing.
fn need_floe_key(
    c: &mut Checker<'_, '_>,
    kind: FloeKind,
    key: &str,
    v: Option<f64>,
    ok: &mut bool,
) -> Option<f64> {
    let p = floe_key;
    match v {
        Some(x) => Some(c.finite(&p(key), x)),
        None => {
            // Dropped by the structural stage (wrong type): reported there.
            if !c.in_file(&p(key)) {
                c.err_bare(
                    &p(key),
                    format!("is missing (required for kind = \"{}\")", kind.name()),
                );
            }
            *ok = false;
            None
        }
    }
}

/// Checks the keys of `[ice.floes]` every kind has: the field's extent and position, the
/// particle diameter and the concentration.
fn floe_area(c: &mut Checker<'_, '_>, f: &RawFloes) -> FloeArea {
    let p = floe_key;
    let length = c.finite(&p("length"), f.length);
    c.declared(&p("length"), length);
    let width = c.finite(&p("width"), f.width);
    c.positive(&p("width"), width);
    for (i, x) in f.position.iter().enumerate() {
        c.finite(&format!("ice.floes.position[{i}]"), *x);
        c.in_domain(&format!("ice.floes.position[{i}]"), *x);
    }
    let [x0, y0] = f.position;
    c.reach_in_domain(&p("length"), "ice.floes.position[0]", x0, length, "x");
    c.reach_in_domain(&p("width"), "ice.floes.position[1]", y0, width, "y");
    let d = c.finite(&p("particle_diameter"), f.particle_diameter);
    c.positive(&p("particle_diameter"), d);
    let conc = c.finite(&p("concentration"), f.concentration);
    if c.ok(&[&p("concentration")]) && !(conc > 0.0 && conc <= 1.0) {
        c.err(&p("concentration"), "must lie in 0 < C ≤ 1");
    }
    let d_ok = c.ok(&[&p("particle_diameter")]);
    let area_ok = c.ok(&[&p("length"), &p("width")]);
    FloeArea {
        length,
        width,
        d,
        conc,
        d_ok,
        area_ok,
    }
}

/// Checks a floe thickness key (`thickness` or `thickness_mean`, value `h` [m]): positive
/// and at least one particle diameter.
fn check_floe_thickness(c: &mut Checker<'_, '_>, key: &str, h: f64, area: &FloeArea) {
    let p = floe_key;
    c.positive(&p(key), h);
    if area.d_ok {
        c.at_least(
            &p(key),
            h,
            area.d,
            &format!(
                "ice.floes.particle_diameter = {} (at least one particle)",
                fmt_num(area.d)
            ),
        );
    }
}

/// `kind = "polygon"`: a Voronoi close pack of floes of `average_size` and `thickness` [m].
fn polygon_floes(
    c: &mut Checker<'_, '_>,
    f: &RawFloes,
    area: &FloeArea,
    ok: &mut bool,
) -> Option<FloeShapes> {
    let p = floe_key;
    let (d, smaller_side) = (area.d, area.smaller_side());
    let size = need_floe_key(c, f.kind, "average_size", f.average_size, ok);
    let thickness = need_floe_key(c, f.kind, "thickness", f.thickness, ok);
    if let Some(a) = size {
        c.positive(&p("average_size"), a);
        if area.d_ok && c.ok(&[&p("average_size")]) && a <= d {
            c.err(
                &p("average_size"),
                format!(
                    "must be > ice.floes.particle_diameter = {} (a floe of at least one \
                     particle)",
                    fmt_num(d)
                ),
            );
        }
        if area.area_ok && c.ok(&[&p("average_size")]) && a >= smaller_side {
            c.err(
                &p("average_size"),
                format!(
                    "must be < min(ice.floes.length, ice.floes.width) = {}: the area must \
                     hold more than one floe",
                    fmt_num(smaller_side)
                ),
            );
        }
    }
    if let Some(h) = thickness {
        check_floe_thickness(c, "thickness", h, area);
    }
    match (size, thickness) {
        (Some(average_size), Some(thickness)) => Some(FloeShapes::Polygon {
            average_size,
            thickness,
        }),
        _ => None,
    }
}

/// `kind = "circle"` or `"rectangle"`: floes placed at random without overlap, their size
/// and thickness [m] drawn from normal distributions.
fn random_floes(
    c: &mut Checker<'_, '_>,
    f: &RawFloes,
    area: &FloeArea,
    ok: &mut bool,
) -> Option<FloeShapes> {
    let p = floe_key;
    let kind = f.kind;
    if c.ok(&[&p("concentration")]) && area.conc > MAX_RANDOM_CONCENTRATION {
        c.err(
            &p("concentration"),
            format!(
                "must be ≤ {MAX_RANDOM_CONCENTRATION} for {} floes: random placement \
                 without overlap cannot pack them denser; use kind = \"polygon\" for a \
                 close pack",
                kind.name()
            ),
        );
    }
    let size_mean = need_floe_key(c, kind, "size_mean", f.size_mean, ok);
    let size_variance = need_floe_key(c, kind, "size_variance", f.size_variance, ok);
    let thickness_mean = need_floe_key(c, kind, "thickness_mean", f.thickness_mean, ok);
    let thickness_variance = need_floe_key(c, kind, "thickness_variance", f.thickness_variance, ok);
    if let Some(m) = size_mean {
        check_floe_size_mean(c, m, area);
    }
    if let Some(v) = size_variance {
        c.non_negative(&p("size_variance"), v);
    }
    if let Some(h) = thickness_mean {
        check_floe_thickness(c, "thickness_mean", h, area);
    }
    if let Some(v) = thickness_variance {
        c.non_negative(&p("thickness_variance"), v);
    }
    let aspect_ratio = if kind == FloeKind::Rectangle {
        c.number(&p("aspect_ratio"), f.aspect_ratio)
    } else {
        0.5
    };
    let (Some(sm), Some(sv), Some(tm), Some(tv)) =
        (size_mean, size_variance, thickness_mean, thickness_variance)
    else {
        return None;
    };
    let size = Normal {
        mean: sm,
        variance: sv,
    };
    let thickness = Normal {
        mean: tm,
        variance: tv,
    };
    Some(if kind == FloeKind::Circle {
        FloeShapes::Circle {
            diameter: size,
            thickness,
        }
    } else {
        FloeShapes::Rectangle {
            length: size,
            aspect_ratio,
            thickness,
        }
    })
}

/// Checks `size_mean` (`m` [m]) of random floes: positive, at least two particles across and
/// smaller than the field.
fn check_floe_size_mean(c: &mut Checker<'_, '_>, m: f64, area: &FloeArea) {
    let p = floe_key;
    let (d, smaller_side) = (area.d, area.smaller_side());
    c.positive(&p("size_mean"), m);
    if area.d_ok {
        c.at_least(
            &p("size_mean"),
            m,
            2.0 * d,
            &format!(
                "2·ice.floes.particle_diameter = {} (a floe at least two particles \
                 across)",
                fmt_num(2.0 * d)
            ),
        );
    }
    if area.area_ok && c.ok(&[&p("size_mean")]) && m >= smaller_side {
        c.err(
            &p("size_mean"),
            format!(
                "must be < min(ice.floes.length, ice.floes.width) = {}: the floes must \
                 fit in the area",
                fmt_num(smaller_side)
            ),
        );
    }
}

fn ridge(
    c: &mut Checker<'_, '_>,
    r: &RawRidge,
    level: Option<&LevelIce>,
    compressive: Option<f64>,
    draft_ratio: Option<f64>,
) -> Option<Ridge> {
    let p = |k: &str| format!("ice.ridge.{k}");
    let keys = Ridge::from_keys(c, r);
    let length = c.finite(&p("length"), r.length);
    c.declared(&p("length"), length);
    for (i, x) in r.position.iter().enumerate() {
        c.finite(&format!("ice.ridge.position[{i}]"), *x);
        c.in_domain(&format!("ice.ridge.position[{i}]"), *x);
    }
    c.reach_in_domain(
        &p("length"),
        "ice.ridge.position[1]",
        r.position[1],
        length,
        "y",
    );
    let d = c.finite(&p("particle_diameter"), r.particle_diameter);
    c.positive(&p("particle_diameter"), d);
    let sail_height = c.finite(&p("sail_height"), r.sail_height);
    c.non_negative(&p("sail_height"), sail_height);
    let hc = c.finite(&p("consolidated_thickness"), r.consolidated_thickness);
    c.positive(&p("consolidated_thickness"), hc);
    if c.ok(&[&p("particle_diameter")]) {
        c.at_least(
            &p("consolidated_thickness"),
            hc,
            d,
            &format!(
                "ice.ridge.particle_diameter = {} (at least one particle)",
                fmt_num(d)
            ),
        );
    }
    let keel_depth = c.finite(&p("keel_depth"), r.keel_depth);
    c.positive(&p("keel_depth"), keel_depth);
    c.in_domain(&p("keel_depth"), keel_depth);
    c.in_domain(&p("sail_height"), sail_height);
    if c.ok(&[&p("keel_depth"), &p("consolidated_thickness")]) && keel_depth <= hc {
        c.err(
            &p("keel_depth"),
            format!(
                "must be > ice.ridge.consolidated_thickness = {} (the keel reaches below the \
                 consolidated layer)",
                fmt_num(hc)
            ),
        );
    }
    let keel_bottom_width = c.finite(&p("keel_bottom_width"), r.keel_bottom_width);
    c.non_negative(&p("keel_bottom_width"), keel_bottom_width);
    let consolidated_strength = match (r.consolidated_compressive_strength, compressive) {
        (Some(x), _) => {
            c.finite(&p("consolidated_compressive_strength"), x);
            Some(c.positive(&p("consolidated_compressive_strength"), x))
        }
        (None, Some(sc)) => {
            c.defaults.insert(
                p("consolidated_compressive_strength"),
                format!("{} (the ice's compressive strength)", fmt_num(sc)),
            );
            Some(sc)
        }
        // The ice strengths are wrong, and reported.
        (None, None) => None,
    };
    let velocity = r.velocity.map(|v| c.vec3(&p("velocity"), v));

    let velocity = match level {
        None => velocity.unwrap_or(DVec3::ZERO),
        Some(l) => {
            embedded(c, r, l, keys.keel_angle, draft_ratio);
            if let Some(v) = velocity {
                if c.ok(&[&p("velocity")]) && v != l.velocity {
                    c.err(
                        &p("velocity"),
                        format!(
                            "must equal ice.level.velocity = {:?} or be left out: an embedded \
                             ridge moves with the sheet",
                            l.velocity.to_array()
                        ),
                    );
                }
            }
            l.velocity
        }
    };
    Some(Ridge {
        length,
        position: r.position,
        sail_height,
        consolidated_thickness: hc,
        keel_depth,
        keel_bottom_width,
        particle_diameter: d,
        consolidated_compressive_strength: consolidated_strength?,
        velocity,
        ..keys
    })
}

/// The rules of a ridge embedded in level ice `l`: the same particles, and the ridge's
/// footprint (axis, keel top width, y-range) inside the sheet. `draft_ratio` is ρi/ρw;
/// `keel_angle` is the keel's slope [rad].
fn embedded(
    c: &mut Checker<'_, '_>,
    r: &RawRidge,
    l: &LevelIce,
    keel_angle: f64,
    draft_ratio: Option<f64>,
) {
    let p = |k: &str| format!("ice.ridge.{k}");
    let level_ok = |c: &Checker<'_, '_>, keys: &[&str]| {
        keys.iter().all(|k| c.ok(&[&format!("ice.level.{k}")]))
    };
    if c.ok(&[&p("particle_diameter")])
        && level_ok(c, &["particle_diameter"])
        && r.particle_diameter != l.particle_diameter
    {
        c.err(
            &p("particle_diameter"),
            format!(
                "must equal ice.level.particle_diameter = {}: an embedded ridge is built on the \
                 sheet's lattice",
                fmt_num(l.particle_diameter)
            ),
        );
    }
    let [x_axis, y0] = r.position;
    let [lx, ly] = l.position;
    if c.ok(&["ice.ridge.position[0]"]) && level_ok(c, &["length", "position[0]"]) {
        let (x_min, x_max) = (lx, lx + l.length);
        let width_keys = [
            "ice.ridge.keel_depth",
            "ice.ridge.keel_bottom_width",
            "ice.ridge.keel_angle_deg",
            "ice.ridge.consolidated_thickness",
        ];
        // Keel top width W = b + 2·(K − ρi/ρw·hc)/tan β, at the consolidated layer's bottom
        // (see the key docs); the consolidated layer is as wide, the sail no wider.
        let keel = draft_ratio.filter(|_| c.ok(&width_keys)).map(|ratio| {
            r.keel_bottom_width
                + 2.0 * (r.keel_depth - ratio * r.consolidated_thickness) / keel_angle.tan()
        });
        if !(x_axis > x_min && x_axis < x_max) {
            c.err(
                "ice.ridge.position[0]",
                format!(
                    "must lie inside the level ice, {}..{} in x: the ridge is embedded in \
                     [ice.level]",
                    fmt_num(x_min),
                    fmt_num(x_max)
                ),
            );
        } else if let Some(w) =
            keel.filter(|w| x_axis - 0.5 * w < x_min || x_axis + 0.5 * w > x_max)
        {
            c.err(
                "ice.ridge.position[0]",
                format!(
                    "must lie in {}..={} so that the keel's top width {} m fits inside the level \
                     ice ({}..{} in x)",
                    fmt_derived(x_min + 0.5 * w),
                    fmt_derived(x_max - 0.5 * w),
                    fmt_derived(w),
                    fmt_num(x_min),
                    fmt_num(x_max)
                ),
            );
        }
    }
    if c.ok(&["ice.ridge.position[1]", "ice.ridge.length"])
        && level_ok(c, &["width", "position[1]"])
    {
        let (y_min, y_max) = (ly, ly + l.width);
        // A rounding slack of a nanometre, so a ridge across the whole sheet passes.
        let eps = 1e-9 * (1.0 + y_min.abs().max(y_max.abs()));
        if y0 < y_min - eps || y0 + r.length > y_max + eps {
            c.err(
                "ice.ridge.length",
                format!(
                    "with ice.ridge.position[1] = {} spans y = {}..{}, outside the level ice's \
                     {}..{}: an embedded ridge must lie inside the sheet",
                    fmt_num(y0),
                    fmt_num(y0),
                    fmt_num(y0 + r.length),
                    fmt_num(y_min),
                    fmt_num(y_max)
                ),
            );
        }
    }
}

/// Facets around a revolved shape: a number key ([`Checker::number`]), whole by its type.
fn segments(c: &mut Checker<'_, '_>, key: &str, s: Option<u32>) -> u32 {
    c.number(key, s.map(f64::from)) as u32
}

/// Most legs a structure may have [-].
pub const MAX_LEGS: usize = 64;

/// Extensions a mesh file may have (compared without regard to case).
pub const MESH_EXTENSIONS: [&str; 5] = ["stl", "obj", "txt", "mesh", "dat"];

/// Largest distance of 360/angle_deg from an integer that panels accept [-].
const PANEL_COLUMN_TOLERANCE: f64 = 0.01;

fn structure(
    c: &mut Checker<'_, '_>,
    s: &RawStructure,
    default_friction: Option<f64>,
    base: &Path,
) -> Option<Structure> {
    let (position, segs, friction, legs, dyn_raw, panels_raw) = match s {
        RawStructure::Cylinder {
            position,
            segments,
            friction,
            legs,
            dynamics,
            panels,
            ..
        }
        | RawStructure::Cone {
            position,
            segments,
            friction,
            legs,
            dynamics,
            panels,
            ..
        } => (position, Some(segments), friction, legs, dynamics, panels),
        RawStructure::Mesh {
            position,
            friction,
            legs,
            dynamics,
            panels,
            ..
        } => (position, None, friction, legs, dynamics, panels),
        RawStructure::Composite {
            position,
            friction,
            dynamics,
            panels,
            ..
        } => (position, None, friction, &None, dynamics, panels),
    };
    let position = c.vec3("structure.position", *position);
    for i in 0..3 {
        c.in_domain(&format!("structure.position[{i}]"), position[i]);
    }
    // A mesh has no facets of ours to count; the field keeps its default.
    let segments = match segs {
        Some(n) => segments(c, "structure.segments", *n),
        None => DEFAULT_SEGMENTS,
    };
    let friction = match friction {
        Some(f) => c.finite("structure.friction", *f),
        None => {
            // Element's own default where the element table broke its rules (the scenario
            // is refused then; the value only keeps the rules below quiet).
            let f = default_friction
                .or(super::schema::number_rule("element.structure_friction").default)
                .unwrap_or(f64::NAN);
            c.defaults.insert(
                "structure.friction".into(),
                format!("{} (element.structure_friction)", fmt_num(f)),
            );
            f
        }
    };
    c.declared("structure.friction", friction);
    let shape = match s {
        RawStructure::Composite { parts, .. } => composite::parts(c, parts, base),
        _ => shape(c, "structure", s, position, base),
    };
    let widest = widest_diameter(c, &shape);
    let legs = legs_of(c, legs.as_deref(), widest);
    for (i, leg) in legs.iter().enumerate() {
        for (k, axis) in ["x", "y"].iter().enumerate() {
            c.reach_in_domain(
                &format!("structure.legs[{i}][{k}]"),
                &format!("structure.position[{k}]"),
                position[k],
                leg[k],
                axis,
            );
        }
    }
    let dynamics = dynamics(c, dyn_raw.as_ref());
    let panels = panels_raw.as_ref().map(|p| panels(c, p));
    Some(Structure {
        position,
        shape,
        segments,
        friction,
        legs,
        dynamics: dynamics?,
        panels,
    })
}

/// The shape of a plain structure (`pre` = "structure") or of a composite's part
/// (`pre` = "structure.parts[i]"), placed at `position` [m]; its keys are named under `pre`.
fn shape(
    c: &mut Checker<'_, '_>,
    pre: &str,
    s: &RawStructure,
    position: DVec3,
    base: &Path,
) -> Shape {
    let k = |x: &str| format!("{pre}.{x}");
    match s {
        RawStructure::Composite { parts, .. } => composite::parts(c, parts, base),
        RawStructure::Cylinder { radius, height, .. } => {
            let radius = c.finite(&k("radius"), *radius);
            c.positive(&k("radius"), radius);
            let height = c.finite(&k("height"), *height);
            c.positive(&k("height"), height);
            c.reach_in_domain(&k("height"), &k("position[2]"), position.z, height, "z");
            c.in_domain(&k("radius"), radius);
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
            let dw = c.finite(&k("waterline_diameter"), *waterline_diameter);
            c.positive(&k("waterline_diameter"), dw);
            c.in_domain(&k("waterline_diameter"), dw);
            let a = c.finite(&k("angle_deg"), *angle_deg);
            c.declared(&k("angle_deg"), a);
            let hc = c.finite(&k("cone_height"), *cone_height);
            c.positive(&k("cone_height"), hc);
            let ds = c.finite(&k("shaft_diameter"), *shaft_diameter);
            c.positive(&k("shaft_diameter"), ds);
            let hs = c.number(&k("shaft_height"), *shaft_height);
            let all: Vec<String> = [
                "waterline_diameter",
                "angle_deg",
                "cone_height",
                "shaft_diameter",
                "position[2]",
            ]
            .map(k)
            .to_vec();
            let all: Vec<&str> = all.iter().map(String::as_str).collect();
            if c.ok(&all[..2]) && c.ok(&[&k("shaft_diameter")]) && ds >= dw {
                c.err(
                    &k("shaft_diameter"),
                    format!(
                        "must be smaller than {pre}.waterline_diameter = {}",
                        fmt_num(dw)
                    ),
                );
            }
            if c.ok(&all) {
                cone_geometry(c, pre, *direction, dw, a.to_radians(), hc, ds, position.z);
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
        RawStructure::Mesh {
            file,
            scale,
            rotation_deg,
            translation,
            ..
        } => {
            let path = mesh_file(c, &k("file"), file, base);
            let scale = c.number(&k("scale"), *scale);
            if rotation_deg.is_none() {
                c.defaults.insert(k("rotation_deg"), "[0, 0, 0]".into());
            }
            let rotation = c.vec3(&k("rotation_deg"), rotation_deg.unwrap_or([0.0; 3]));
            if translation.is_none() {
                c.defaults.insert(k("translation"), "[0, 0, 0]".into());
            }
            let translation = c.vec3(&k("translation"), translation.unwrap_or([0.0; 3]));
            // The placed mesh's own extent is checked when the file is read (build).
            for i in 0..3 {
                c.reach_in_domain(
                    &format!("{pre}.translation[{i}]"),
                    &format!("{pre}.position[{i}]"),
                    position[i],
                    translation[i],
                    ["x", "y", "z"][i],
                );
            }
            Shape::Mesh {
                path,
                scale,
                rotation: DVec3::new(
                    rotation.x.to_radians(),
                    rotation.y.to_radians(),
                    rotation.z.to_radians(),
                ),
                translation,
            }
        }
    }
}

/// The mesh file `file` (as written) taken from `base`; an error unless its extension is
/// one we read and the file exists. The file itself is read when the model is built.
fn mesh_file(c: &mut Checker<'_, '_>, key: &str, file: &str, base: &Path) -> PathBuf {
    let path = base.join(file);
    let ext = Path::new(file)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let known = ext.as_deref().is_some_and(|e| MESH_EXTENSIONS.contains(&e));
    if !known {
        let found = match &ext {
            Some(e) => format!("found .{e}"),
            None => "found none".to_string(),
        };
        c.err(
            key,
            format!(
                "must end in .stl, .obj, .txt, .mesh or .dat ({found}): the extension selects the \
                 mesh format (STL; Wavefront OBJ; the plain-text node/triangle format)"
            ),
        );
        return path;
    }
    let from = if base.as_os_str().is_empty() {
        "the current folder".to_string()
    } else {
        format!("the scenario file's folder {}", base.display())
    };
    // A FIFO, a device or a folder is named for what it is ("… is a FIFO (named pipe), not
    // a regular file"): reading one would block, never end, or fail.
    match crate::files::check_regular(&path) {
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => {
            c.err(key, format!("must name a regular file: {e}"))
        }
        Err(e) => c.err(
            key,
            format!("names no readable file: {e} (a relative path is taken from {from})"),
        ),
    }
    path
}

/// Widest diameter of one leg [m], when its dimensions passed their rules and it is built by
/// us (not a mesh).
fn widest_diameter(c: &Checker<'_, '_>, shape: &Shape) -> Option<f64> {
    match *shape {
        Shape::Cylinder { radius, .. } => c.ok(&["structure.radius"]).then_some(2.0 * radius),
        Shape::Cone {
            direction,
            waterline_diameter: dw,
            angle,
            cone_height: hc,
            shaft_diameter: ds,
            ..
        } => {
            let keys = [
                "structure.waterline_diameter",
                "structure.angle_deg",
                "structure.cone_height",
                "structure.shaft_diameter",
            ];
            if !c.ok(&keys) {
                return None;
            }
            match direction {
                ConeDirection::UpwardDownward => Some(dw),
                // A single cone passes the waterline at dw, narrows to ds over the reach
                // (dw − ds)/2·tan α, and widens the other way for the rest of its height.
                ConeDirection::Upward | ConeDirection::Downward => {
                    let reach = 0.5 * (dw - ds) * angle.tan();
                    Some(dw + 2.0 * (hc - reach).max(0.0) / angle.tan())
                }
            }
        }
        Shape::Mesh { .. } | Shape::Composite { .. } => None,
    }
}

/// The legs' offsets [dx, dy, 0] [m]: one at the origin by default, at most [`MAX_LEGS`],
/// finite, and (when `widest` is known) no two centres closer than the widest diameter.
fn legs_of(c: &mut Checker<'_, '_>, legs: Option<&[[f64; 2]]>, widest: Option<f64>) -> Vec<DVec3> {
    let key = "structure.legs";
    let Some(legs) = legs else {
        c.defaults.insert(key.into(), "[[0, 0]]".into());
        return vec![DVec3::ZERO];
    };
    if legs.is_empty() {
        c.err(key, "must hold at least one leg, [[dx, dy], …]");
    } else if legs.len() > MAX_LEGS {
        c.err(
            key,
            format!("must hold at most {MAX_LEGS} legs (found {})", legs.len()),
        );
    }
    let mut finite = Vec::with_capacity(legs.len());
    for (i, [dx, dy]) in legs.iter().enumerate() {
        let x = c.finite(&format!("{key}[{i}][0]"), *dx);
        let y = c.finite(&format!("{key}[{i}][1]"), *dy);
        finite.push(x.is_finite() && y.is_finite());
    }
    if let (Some(w), true) = (widest, legs.len() <= MAX_LEGS) {
        for j in 1..legs.len() {
            let too_close = (0..j).find(|&i| {
                finite[i] && finite[j] && {
                    let [xi, yi] = legs[i];
                    let [xj, yj] = legs[j];
                    (xj - xi).hypot(yj - yi) < w * (1.0 - 1e-12)
                }
            });
            if let Some(i) = too_close {
                let [xi, yi] = legs[i];
                let [xj, yj] = legs[j];
                c.err(
                    &format!("{key}[{j}]"),
                    format!(
                        "is {} m from structure.legs[{i}] = [{}, {}]: legs {i} and {j} must stand \
                         at least the structure's widest diameter, {} m, apart (centre to centre)",
                        fmt_derived((xj - xi).hypot(yj - yi)),
                        fmt_num(xi),
                        fmt_num(yi),
                        fmt_derived(w)
                    ),
                );
            }
        }
    }
    legs.iter()
        .map(|[dx, dy]| DVec3::new(*dx, *dy, 0.0))
        .collect()
}

/// `[structure.dynamics]`: fixed when absent, springs (`mass`, `stiffness`, `damping`) or
/// towed (`velocity`), not both.
fn dynamics(c: &mut Checker<'_, '_>, d: Option<&RawDynamics>) -> Option<Dynamics> {
    let Some(d) = d else {
        return Some(Dynamics::Fixed);
    };
    let p = |k: &str| format!("structure.dynamics.{k}");
    let springs: Vec<&str> = [
        ("mass", d.mass.is_some()),
        ("stiffness", d.stiffness.is_some()),
        ("damping", d.damping.is_some()),
    ]
    .iter()
    .filter(|(_, given)| *given)
    .map(|(k, _)| *k)
    .collect();
    if let Some(v) = d.velocity {
        let velocity = c.vec3(&p("velocity"), v);
        if !springs.is_empty() {
            let with: Vec<String> = springs.iter().map(|k| p(k)).collect();
            c.err(
                &p("velocity"),
                format!(
                    "cannot be given with {}: give `mass` and `stiffness` (a structure on \
                     springs) or `velocity` (a towed structure), not both",
                    with.join(" and ")
                ),
            );
            return None;
        }
        return Some(Dynamics::Towed { velocity });
    }
    if springs.is_empty() {
        // A key the structural stage dropped is reported there already.
        if !["mass", "stiffness", "damping", "velocity"]
            .iter()
            .any(|k| c.in_file(&p(k)))
        {
            c.err_bare(
                "structure.dynamics",
                "needs `mass` and `stiffness` (a structure on springs) or `velocity` (a towed \
                 structure); leave the table out for a fixed structure",
            );
        }
        return None;
    }
    let mass = match d.mass {
        Some(m) => {
            c.finite(&p("mass"), m);
            Some(c.positive(&p("mass"), m))
        }
        None => {
            if !c.in_file(&p("mass")) {
                c.err_bare(
                    &p("mass"),
                    "is missing: a structure on springs needs `mass` with `stiffness`",
                );
            }
            None
        }
    };
    let stiffness = match d.stiffness {
        Some(k) => {
            let k3 = c.vec3(&p("stiffness"), k);
            let keys: Vec<String> = (0..3).map(|i| format!("{}[{i}]", p("stiffness"))).collect();
            for (i, key) in keys.iter().enumerate() {
                c.non_negative(key, k[i]);
            }
            let refs: Vec<&str> = keys.iter().map(String::as_str).collect();
            if c.ok(&refs) && k3.max_element() <= 0.0 {
                c.err(
                    &p("stiffness"),
                    "must have at least one component > 0 (a direction of zero stiffness is held \
                     fixed); leave out [structure.dynamics] for a fixed structure",
                );
            }
            Some(k3)
        }
        None => {
            if !c.in_file(&p("stiffness")) {
                c.err_bare(
                    &p("stiffness"),
                    "is missing: a structure on springs needs `stiffness` with `mass` (a \
                     direction of zero stiffness is held fixed)",
                );
            }
            None
        }
    };
    if d.damping.is_none() {
        c.defaults.insert(p("damping"), "[0, 0, 0]".into());
    }
    let raw_damping = d.damping.unwrap_or([0.0; 3]);
    let damping = c.vec3(&p("damping"), raw_damping);
    for (i, x) in raw_damping.iter().enumerate() {
        c.non_negative(&format!("{}[{i}]", p("damping")), *x);
    }
    Some(Dynamics::Springs {
        mass: mass?,
        stiffness: stiffness?,
        damping,
    })
}

/// `[structure.panels]`: rows of panels, each of a central angle that divides 360°.
fn panels(c: &mut Checker<'_, '_>, r: &RawPanels) -> Panels {
    let p = |k: &str| format!("structure.panels.{k}");
    let row_height = c.finite(&p("row_height"), r.row_height);
    c.positive(&p("row_height"), row_height);
    c.declared(&p("rows"), f64::from(r.rows));
    let bottom = c.finite(&p("bottom"), r.bottom);
    c.in_domain(&p("bottom"), bottom);
    let angle = c.finite(&p("angle_deg"), r.angle_deg);
    c.declared(&p("angle_deg"), angle);
    if c.ok(&[&p("angle_deg")]) {
        let n = 360.0 / angle;
        if (n - n.round()).abs() > PANEL_COLUMN_TOLERANCE {
            let (lo, hi) = (n.floor().max(1.0), n.ceil());
            c.err(
                &p("angle_deg"),
                format!(
                    "must divide 360 into a whole number of columns: 360/angle_deg = {} is not \
                     within {PANEL_COLUMN_TOLERANCE} of an integer (the columns are \
                     round(360/angle_deg)); {} gives {} columns, {} gives {}",
                    fmt_derived(n),
                    fmt_derived(360.0 / hi),
                    fmt_num(hi),
                    fmt_derived(360.0 / lo),
                    fmt_num(lo)
                ),
            );
        }
    }
    Panels {
        row_height,
        rows: r.rows,
        bottom,
        angle: angle.to_radians(),
    }
}

/// Cone consistency (see the doc comments of `RawStructure::Cone`): a single cone narrows to
/// the shaft diameter, so the waterline must lie on it; an upward-downward cone's narrow ends
/// must be no narrower than the shaft; the shaft reaches down to the cone's lowest point.
#[allow(clippy::too_many_arguments)]
fn cone_geometry(
    c: &mut Checker<'_, '_>,
    pre: &str,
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
                    &format!("{pre}.cone_height"),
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
                    &format!("{pre}.cone_height"),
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
            &format!("{pre}.position[2]"),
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
    if c.ok(&["run.duration"]) && duration > MAX_DURATION {
        c.err(
            "run.duration",
            format!(
                "must be ≤ {}: at any time step that stays stable that is more than 10¹¹ steps, years of computing",
                fmt_num(MAX_DURATION)
            ),
        );
    }
    let time_step = r.time_step.map(|dt| {
        c.finite("run.time_step", dt);
        c.positive("run.time_step", dt)
    });
    let keys = Run::from_keys(c, r);
    let output_interval = keys.output_interval;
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
    let seed = r.seed.unwrap_or(DEFAULT_SEED);
    if seed > i64::MAX as u64 {
        c.err(
            "run.seed",
            "must be ≤ 9223372036854775807 (the largest TOML integer)",
        );
    }
    Some(Run {
        duration,
        time_step,
        seed,
        ..keys
    })
}

#[cfg(test)]
mod tests {
    // Rule pinned: the wave solver meets the deep- and shallow-water limits of the dispersion
    // relation, inverts itself, and answers every input with a value or an error.
    use super::wave_period_and_length as solve;
    use std::f64::consts::TAU;

    const G: f64 = 9.80665;

    #[test]
    fn deep_and_shallow_limits() {
        // Deep water (k·d = 2π·50), a tiny wave: T = √(2π·λ/g) = √(2π·10/9.80665) = 2.531 s.
        let (t, _) = solve(Some(10.0), None, 1e-6, 500.0, G).unwrap();
        assert!((t - (TAU * 10.0 / G).sqrt()).abs() < 1e-9, "{t}");
        // Shallow water (k·d = 2π/1000): celerity λ/T → √(g·d) = √(9.80665) = 3.1316 m/s.
        let (t, l) = solve(Some(1000.0), None, 1e-6, 1.0, G).unwrap();
        assert!((l / t - G.sqrt()).abs() < 1e-4, "{}", l / t);
        // The Stokes term shortens the period of a finite wave.
        let (t_big, _) = solve(Some(10.0), None, 1.0, 500.0, G).unwrap();
        assert!(t_big < t.min(2.531), "{t_big}");
    }

    #[test]
    fn period_inverts_length() {
        for (l, h, d) in [(50.0, 1.0, 20.0), (5.0, 0.1, 0.5), (300.0, 10.0, 3000.0)] {
            let (t, _) = solve(Some(l), None, h, d, G).unwrap();
            let (t2, l2) = solve(None, Some(t), h, d, G).unwrap();
            assert_eq!(t2, t);
            assert!((l2 - l).abs() < 1e-9 * l, "{l} → {t} → {l2}");
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        let n = f64::NAN;
        for (l, t, h, d, g) in [
            (Some(10.0), Some(2.0), 1.0, 20.0, G),
            (None, None, 1.0, 20.0, G),
            (Some(-1.0), None, 1.0, 20.0, G),
            (None, Some(0.0), 1.0, 20.0, G),
            (Some(n), None, 1.0, 20.0, G),
            (None, Some(f64::INFINITY), 1.0, 20.0, G),
            (Some(10.0), None, 1.0, 20.0, 0.0),
            (Some(10.0), None, n, 20.0, G),
            (None, Some(2.0), 1.0, -3.0, G),
        ] {
            assert!(solve(l, t, h, d, g).is_err(), "{l:?} {t:?} {h} {d} {g}");
        }
        // Extreme but valid inputs give finite answers.
        for t in [1e-300, 1e-9, 1e9, 1e300] {
            if let Ok((_, l)) = solve(None, Some(t), 0.1, 20.0, G) {
                assert!(l.is_finite() && l > 0.0, "{t} → {l}");
            }
        }
        // λ = 1000 km in 20 m of water: shallow, T = λ/√(g·d) = 1e6/14.005 = 71 404 s.
        let (t, _) = solve(Some(1e6), None, 0.1, 20.0, G).unwrap();
        assert!((t - 1e6 / (G * 20.0).sqrt()).abs() < 1.0, "{t}");
        // Where ω² underflows there is no period: an error, not a panic.
        assert!(solve(Some(f64::MAX), None, 0.1, 20.0, G).is_err());
    }
}
