//! Analytic validation cases: closed-form mechanics the code must reproduce, each run through
//! the full engine ([`crate::engine::Simulation`] on a model from [`crate::assemble::build`]).
//!
//! - [`restitution`]: two spheres meeting head-on, and a sphere against the rigid structure,
//!   rebound with the restitution e they were given.
//! - [`draft`]: a level-ice floe settles to its hydrostatic draft ρi/ρw·h.
//! - [`terminal`]: a submerged particle rises to the drag terminal velocity.
//! - [`cantilever`]: a bonded beam deflects as Euler–Bernoulli predicts with its emergent
//!   modulus.
//! - [`sdof`]: the structure on springs rings at √(k/M)/(2π) with ζ = c/(2√(k·M)).
//! - [`rolling`]: a sphere rests on a slope while tan θ ≤ μr and rolls down above it at
//!   g·(sin θ − μr·cos θ)/1.4.
//! - [`crushing`]: the crushing contact at the structure holds Fn = pc·A, does the work
//!   pc·ΔV, and crushes a driven column at pc·πR²/3 (SPEC §2.4b).
//!
//! [`signal`] holds the small series tools (zero crossings, peaks, logarithmic decrement).

pub mod cantilever;
pub mod crushing;
pub mod draft;
pub mod restitution;
pub mod rolling;
pub mod sdof;
pub mod signal;
pub mod terminal;

use std::path::Path;
use std::time::Instant;

use super::{CaseError, Section, SuiteOptions};

/// Runs every analytic case and returns one section per case, in report order; PNGs go to
/// `dir/plots/`.
pub fn all(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<Section>, CaseError> {
    type Case = fn(&SuiteOptions, &Path) -> Result<Section, CaseError>;
    let cases: [(&str, Case); 7] = [
        ("restitution", restitution::section),
        ("draft", draft::section),
        ("terminal velocity", terminal::section),
        ("cantilever", cantilever::section),
        ("structure SDOF", sdof::section),
        ("crushing", crushing::section),
        ("rolling on a slope", rolling::section),
    ];
    let mut sections = Vec::with_capacity(cases.len());
    for (name, case) in cases {
        let start = Instant::now();
        let mut section = case(opts, dir)?;
        section.wall_s = start.elapsed().as_secs_f64();
        log(&format!("{name}: {:.1} s", section.wall_s));
        sections.push(section);
    }
    Ok(sections)
}

pub(crate) use super::{failed, save_chart};

#[cfg(test)]
mod tests {
    // Rule pinned: the case functions answer bad inputs with an error, not a panic or NaN.
    use super::*;

    #[test]
    fn bad_inputs_are_errors() {
        assert!(restitution::two_spheres(0.0, 0.0, 1).is_err());
        assert!(restitution::sphere_on_wall(1.5, 0.0, 1).is_err());
        assert!(terminal::rise(0.0, 1).is_err());
        assert!(terminal::rise(f64::NAN, 1).is_err());
        let beam = cantilever::Beam {
            columns: 1,
            cross: 2,
            diameter: 0.1,
            youngs_modulus: 1e8,
        };
        assert!(cantilever::loaded_beam(&beam, glam::DVec3::X, 1).is_err());
        assert!(sdof::free_vibration(0.0, 1).is_err());
        assert!(crushing::pressed(0.0, 1).is_err());
        assert!(crushing::pressed(f64::NAN, 1).is_err());
        assert!(rolling::on_slope(50.0, 0.1, 1).is_err());
        assert!(rolling::on_slope(10.0, -0.1, 1).is_err());
    }
}
