//! Virtual strength tests on bonded specimens (SPEC §4 `calibrate`): a three-point bending
//! beam and a uniaxial compression prism, built with given micro-parameters.
//!
//! The micro-parameters ([`Micro`]) are those of a scenario's level ice (particle diameter,
//! packing, density) and its `[element]` section. The specimens are blocks of the same lattice
//! the level-ice builder lays out, in vacuum (no water, no gravity), loaded by rigid bodies
//! modelled as frictionless penalty contacts ([`rigid`]) with Cundall local damping for a
//! quasi-static response.
//!
//! - [`specimen`]: a block of bonded lattice with the micro-parameters, optionally with a
//!   seeded imperfection of the particle positions.
//! - [`rigid`]: cylinders (supports, indenter) and planes (platens) as penalty contacts.
//! - [`bending`]: the three-point bending beam, σf = 3FL/(2bh²).
//! - [`compression`]: the uniaxial compression prism, σc and the emergent modulus.
//! - [`sweep`]: sweeps over σb,max and h/d, and the bisection of `--target-flexural`.
//! - [`output`]: the table, `calibration.csv` and the PNG curves.
//!
//! # Specimens and rates
//!
//! | test | size | supports / loading | rate |
//! |---|---|---|---|
//! | bending | h = (h/d)·d thick, b = h wide, span L = 6h, 1.5·d overhang each end | rigid cylinders of radius d below the ends and at mid-span above | indenter speed such that the extreme fibre would reach σb after 10 lowest periods T1 of the beam; ε̇ = 6hv/L² ≈ 0.9–3.5·10⁻³ 1/s at the defaults (h/d = 8…2) |
//! | compression | h × h × 2h (long along x) | rigid planes normal to x, one moving | platen speed such that ε = 4·σb/E_lattice is reached after 20 axial periods 4L/c; ε̇ = v/L ≈ 1.8–7·10⁻² 1/s at the defaults (h/d = 8…2) |
//!
//! All rigid bodies are frictionless; no water, no gravity; Cundall local damping α = 0.7. The
//! rates are "slow" against the specimen's own dynamics, which is what a quasi-static DEM test
//! needs (the strain rate of a physical test does not enter a rate-independent bond model):
//! halving the rate changes σf by 0.02 % (h/d = 2 and 4) and σc by 0.03 % at h/d = 6 (2.4 % at
//! h/d = 4, where the peak follows a sudden collapse). Cost grows as (h/d)⁴ (particles ×
//! steps): at the defaults one thread runs a beam of h/d = 2, 4, 6, 8 in about 1, 9, 57,
//! 124 s, a prism in 1, 2, 13, 29 s.
//!
//! # What the lattice gives
//!
//! The measured figures for the cubic, hexagonal and irregular packings at the templates'
//! micro-parameters are in `docs/calibration.md` (one place, so that they are rerun in one
//! place). In short: cubic σf ≈ 0.78·σb, converged within 1 % from h/d = 2 and exactly
//! proportional to σb; cubic σc (imperfect prism) is set by its inclined bonds and does not
//! follow σcb; hexagonal σc follows σcb, its σf grows with h/d.

pub mod bending;
pub mod compression;
pub mod output;
pub mod rigid;
pub mod specimen;
pub mod sweep;

pub use bending::{bending, BendingResult, BendingSpec};
pub use compression::{
    compression, compression_series, CompressionResult, CompressionSeries, CompressionSpec,
};
pub use sweep::{
    sweep, target_compressive, target_flexural, CompressiveTargetResult, SweepPoint, SweepSpec,
    TargetResult,
};

use crate::scenario::{Element, Packing, Scenario};

/// Why a virtual test could not run.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// The scenario has no level ice to take the particle size and packing from.
    #[error("the scenario has no [ice.level]: calibrate takes the particle diameter and packing of the level ice")]
    NoLevelIce,
    /// A specimen or loading parameter is out of range.
    #[error("{name} = {value} {rule}")]
    BadParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks, with its unit.
        rule: &'static str,
    },
    /// The specimen model could not be built.
    // Part of the message and not also a `source()`, so a printed chain says it once.
    #[error("specimen: {0}")]
    Build(crate::assemble::BuildError),
    /// The simulation could not start.
    #[error("simulation: {0}")]
    Engine(crate::engine::EngineError),
    /// The virtual test's run stopped with an error.
    #[error("virtual test: {0}")]
    Run(String),
    /// The search for a target flexural strength did not converge.
    #[error("{0}")]
    Target(String),
    /// The shipped template with the default micro-parameters did not parse.
    #[error("the level-cone template: {0}")]
    Template(String),
    /// The specimen would have more particles than the engine can index, or need more memory
    /// than this process may use.
    #[error("the specimen of h/d = {} ({} × {} × {} m) gives {} particles and {} bonds, {}: use a smaller h/d (--thickness-ratio){}", crate::model::memory::format_value(*thickness_ratio), crate::model::memory::format_value(*length), crate::model::memory::format_value(*width), crate::model::memory::format_value(*thickness), crate::model::memory::format_count(estimate.particles), crate::model::memory::format_count(estimate.bonds), match limit { Some(l) => format!("which need {}, but {l}", crate::model::memory::format_bytes(estimate.bytes)), None => "more than the engine can index (u32 ids)".to_string() }, if limit.is_some() { ", or set --max-memory" } else { "" })]
    SpecimenTooLarge {
        /// Thickness over particle diameter h/d [-].
        thickness_ratio: f64,
        /// Block length [m].
        length: f64,
        /// Block width [m].
        width: f64,
        /// Block thickness [m].
        thickness: f64,
        /// The count and its memory (boxed: the error stays small).
        estimate: Box<crate::assemble::Estimate>,
        /// The memory limit it exceeds; `None` when the counts exceed the engine's indices.
        limit: Option<crate::model::memory::Limit>,
    },
}

impl From<crate::assemble::BuildError> for CalibrateError {
    fn from(e: crate::assemble::BuildError) -> Self {
        CalibrateError::Build(e)
    }
}

impl From<crate::engine::EngineError> for CalibrateError {
    fn from(e: crate::engine::EngineError) -> Self {
        CalibrateError::Engine(e)
    }
}

/// Steps a specimen through the run driver under `rig` until the rig ends the test or
/// `max_steps` [-] have passed (no output files); returns the backend as the test left it.
pub(crate) fn run_test(
    sim: crate::engine::Simulation,
    max_steps: u64,
    rig: &mut dyn crate::run::Rig,
) -> Result<Box<dyn crate::model::backend::Backend>, CalibrateError> {
    use crate::run::{Control, Driver, Schedule};
    let schedule = Schedule {
        steps: max_steps,
        steps_per_row: max_steps.max(1),
        steps_per_frame: u64::MAX,
    };
    let mut driver = Driver::new(Box::new(sim), schedule, Vec::new());
    driver
        .advance(&mut Control::rig(rig), |_| {})
        .map_err(|e| CalibrateError::Run(e.to_string()))?;
    driver
        .finish()
        .map_err(|e| CalibrateError::Run(e.to_string()))
}

/// Checks `value` > 0 and finite.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), CalibrateError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(CalibrateError::BadParameter {
            name,
            value,
            rule: "must be a finite number > 0",
        })
    }
}

/// The `level-cone` template: the scenario whose micro-parameters are the defaults.
pub fn default_scenario() -> Result<Scenario, CalibrateError> {
    let t = crate::scenario::templates::find("level-cone")
        .ok_or_else(|| CalibrateError::Template("not shipped".into()))?;
    crate::scenario::parse(t.source, "level-cone.toml")
        .map_err(|e| CalibrateError::Template(e.to_string()))
}

/// The micro-parameters of a bonded ice lattice: what a virtual test needs from a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Micro {
    /// Particle diameter d [m].
    pub particle_diameter: f64,
    /// Lattice packing.
    pub packing: Packing,
    /// Ice density ρi [kg/m³] (sets the masses, hence the time step and natural periods).
    pub density: f64,
    /// Strength reduction factor β [-] (SPEC 14): bonds get σb = β·σb,max (SPEC 13).
    pub beta: f64,
    /// The element (micro) parameters: E, Ks/Kn, μ, e, σb,max, τb,max, λ, bond damping.
    pub element: Element,
    /// Time-step divisor of Tbc [-] (SPEC 7), the scenario's.
    pub time_step_divisor: f64,
}

impl Micro {
    /// The micro-parameters of a scenario's level ice and `[element]` section.
    pub fn from_scenario(s: &Scenario) -> Result<Self, CalibrateError> {
        let level = s.ice.level.as_ref().ok_or(CalibrateError::NoLevelIce)?;
        Ok(Micro {
            particle_diameter: level.particle_diameter,
            packing: level.packing,
            density: s.ice.density,
            beta: s.ice.beta,
            element: s.element.clone(),
            time_step_divisor: s.run.time_step_divisor,
        })
    }

    /// The defaults: the micro-parameters of the `level-cone` template.
    pub fn defaults() -> Result<Self, CalibrateError> {
        Self::from_scenario(&default_scenario()?)
    }

    /// The same micro-parameters with σb,max = `sigma_max` [Pa]: τb,max keeps the scenario's
    /// ratio τb,max/σb,max, and the bond strengths are σb = β·σb,max, τb = β·τb,max (SPEC 13).
    pub fn with_bond_strength_max(&self, sigma_max: f64) -> Self {
        let mut m = self.clone();
        let e = &mut m.element;
        let ratio = e.bond_shear_strength_max / e.bond_tensile_strength_max;
        e.bond_tensile_strength_max = sigma_max;
        e.bond_shear_strength_max = ratio * sigma_max;
        e.bond_tensile_strength = self.beta * sigma_max;
        e.bond_shear_strength = self.beta * ratio * sigma_max;
        m
    }

    /// The same micro-parameters with σcb,max = `sigma_max` [Pa] and σcb = β·σcb,max (SPEC 11b).
    pub fn with_compressive_strength_max(&self, sigma_max: f64) -> Self {
        let mut m = self.clone();
        m.element.bond_compressive_strength_max = sigma_max;
        m.element.bond_compressive_strength = self.beta * sigma_max;
        m
    }

    /// Emergent Young's modulus of a cubic lattice [Pa] by the bond-stiffness estimate: the
    /// axial stiffness E·πR̄²/(2r) of one bond per d² of face, E_lattice = (π/4)·λ²·E
    /// (`tests/cantilever.rs` measures it). The reference for both packings (the hexagonal
    /// lattice is stiffer: its inclined bonds add to the axial ones).
    pub fn lattice_modulus(&self) -> f64 {
        let l = self.element.bond_radius_multiplier;
        std::f64::consts::FRAC_PI_4 * l * l * self.element.youngs_modulus
    }

    /// Shear modulus of a cubic lattice [Pa]: in pure shear γ each bond's ends move apart
    /// sideways by γ·d/2 with no particle rotation, so τ = k̄s·A·(γ·d/2)/d² and
    /// G = (Ks/Kn)·E_lattice/2.
    pub fn lattice_shear_modulus(&self) -> f64 {
        0.5 * self.element.stiffness_ratio * self.lattice_modulus()
    }
}

#[cfg(test)]
mod tests;
