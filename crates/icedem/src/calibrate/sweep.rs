//! Sweeps over σb,max and h/d, and the search of `--target-flexural` for the σb,max that gives
//! a flexural strength.

use super::{bending, compression_series, BendingResult, BendingSpec, CalibrateError};
use super::{CompressionSeries, CompressionSpec, Micro};

/// What a sweep runs: every σb,max × every h/d, one beam and one prism each.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Bending test sizes and loading (its `thickness_ratio` is replaced by the sweep's).
    pub bending: BendingSpec,
    /// Compression test sizes and loading (its `thickness_ratio` is replaced by the sweep's).
    pub compression: CompressionSpec,
    /// Thickness over particle diameter h/d of each specimen pair [-].
    pub thickness_ratios: Vec<f64>,
    /// Maximum bond tensile strengths σb,max to run [Pa]; empty: the micro-parameters' own.
    pub bond_strengths: Vec<f64>,
    /// Skip the compression tests (bending only) [-].
    pub bending_only: bool,
    /// Compression tests per point, one per seed of the imperfection [-].
    pub realisations: u32,
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// σb,max of this point [Pa].
    pub bond_strength_max: f64,
    /// h/d of this point [-].
    pub thickness_ratio: f64,
    /// The beam.
    pub bending: BendingResult,
    /// The prisms, one per realisation (absent when the sweep ran bending only).
    pub compression: Option<CompressionSeries>,
}

impl SweepPoint {
    /// σc/σf [-], if the prism failed.
    pub fn strength_ratio(&self) -> Option<f64> {
        let c = self.compression.as_ref()?.strength()?;
        Some(c / self.bending.flexural_strength)
    }
}

/// Runs the sweep, calling `log` with one line per finished test.
pub fn sweep(
    m: &Micro,
    spec: &SweepSpec,
    threads: usize,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<SweepPoint>, CalibrateError> {
    let strengths = if spec.bond_strengths.is_empty() {
        vec![m.element.bond_tensile_strength_max]
    } else {
        spec.bond_strengths.clone()
    };
    for &s in &strengths {
        super::positive("bond strength σb,max", s)?;
    }
    for &r in &spec.thickness_ratios {
        super::positive("thickness ratio h/d", r)?;
    }
    let mut points = Vec::new();
    for &s in &strengths {
        let micro = m.with_bond_strength_max(s);
        for &ratio in &spec.thickness_ratios {
            let b = bending(
                &micro,
                &BendingSpec {
                    thickness_ratio: ratio,
                    ..spec.bending
                },
                threads,
            )?;
            log(&format!(
                "bending σb,max = {:.3} MPa, h/d = {ratio}: σf = {:.3} MPa ({} particles, {:.1} s)",
                s / 1e6,
                b.flexural_strength / 1e6,
                b.particles,
                b.wall_s
            ));
            let c = if spec.bending_only {
                None
            } else {
                let c = compression_series(
                    &micro,
                    &CompressionSpec {
                        thickness_ratio: ratio,
                        ..spec.compression
                    },
                    spec.realisations,
                    threads,
                )?;
                log(&format!(
                    "compression σb,max = {:.3} MPa, h/d = {ratio}: {} MPa, E = {:.3} GPa ({} × {} particles, {:.1} s)",
                    s / 1e6,
                    match (c.strength(), c.not_reached()) {
                        (Some(sc), _) => format!("σc = {:.3}", sc / 1e6),
                        (None, Some((bound, _))) => format!("not failed, σ > {:.3}", bound / 1e6),
                        (None, None) => "no result".to_string(),
                    },
                    c.modulus() / 1e9,
                    c.runs.len(),
                    c.runs.first().map_or(0, |r| r.particles),
                    c.wall_s()
                ));
                Some(c)
            };
            points.push(SweepPoint {
                bond_strength_max: s,
                thickness_ratio: ratio,
                bending: b,
                compression: c,
            });
        }
    }
    Ok(points)
}

/// The outcome of a search for the σb,max that gives a target flexural strength.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetResult {
    /// The σb,max found [Pa].
    pub bond_strength_max: f64,
    /// The flexural strength it gives [Pa].
    pub flexural_strength: f64,
    /// The target flexural strength [Pa].
    pub target: f64,
    /// |σf/target − 1| [-].
    pub error: f64,
    /// Every evaluation: (σb,max [Pa], σf [Pa]), in order.
    pub evaluations: Vec<(f64, f64)>,
    /// The beam test of the answer.
    pub bending: BendingResult,
}

/// Finds σb,max such that the beam of `spec` gives σf = `target` [Pa] within `tolerance`
/// (a fraction, e.g. 0.02).
///
/// σf is proportional to σb when the failure pattern does not change (the response is linear
/// up to the first break and the strength criteria are homogeneous in the loads), so each
/// step rescales σb,max by target/σf. Once the target is bracketed, a step that would leave
/// the bracket bisects it instead, so the search converges even if σf is not proportional.
pub fn target_flexural(
    m: &Micro,
    target: f64,
    tolerance: f64,
    spec: &BendingSpec,
    threads: usize,
    log: &mut dyn FnMut(&str),
) -> Result<TargetResult, CalibrateError> {
    super::positive("target flexural strength", target)?;
    super::positive("tolerance", tolerance)?;
    const MAX_EVALUATIONS: usize = 12;
    let mut s = m.element.bond_tensile_strength_max;
    // The latest σb,max below and above the target.
    let (mut below, mut above): (Option<f64>, Option<f64>) = (None, None);
    let mut evaluations = Vec::new();
    for _ in 0..MAX_EVALUATIONS {
        let b = bending(&m.with_bond_strength_max(s), spec, threads)?;
        let f = b.flexural_strength;
        log(&format!(
            "σb,max = {s:.4e} Pa: σf = {:.4} MPa (target {:.4} MPa)",
            f / 1e6,
            target / 1e6
        ));
        evaluations.push((s, f));
        if !(f.is_finite() && f > 0.0 && b.failed) {
            return Err(CalibrateError::Target(format!(
                "the beam did not fail at σb,max = {s:.4e} Pa (peak σ = {:.4e} Pa): no flexural strength to scale",
                f
            )));
        }
        let error = (f / target - 1.0).abs();
        if error <= tolerance {
            return Ok(TargetResult {
                bond_strength_max: s,
                flexural_strength: f,
                target,
                error,
                evaluations,
                bending: b,
            });
        }
        if f < target {
            below = Some(s);
        } else {
            above = Some(s);
        }
        let mut next = s * target / f;
        if let (Some(lo), Some(hi)) = (below, above) {
            if !(next > lo.min(hi) && next < lo.max(hi)) {
                next = 0.5 * (lo + hi);
            }
        }
        s = next;
    }
    Err(CalibrateError::Target(format!(
        "no σb,max within {:.1} % of the target σf = {target:.4e} Pa after {MAX_EVALUATIONS} beam tests: {evaluations:?}",
        tolerance * 100.0
    )))
}

/// What the search of a target compressive strength found.
#[derive(Debug, Clone, PartialEq)]
pub struct CompressiveTargetResult {
    /// The σcb,max found [Pa].
    pub compressive_strength_max: f64,
    /// The compressive strength it gives: the mean over the realisations [Pa].
    pub compressive_strength: f64,
    /// The sample standard deviation of σc over the realisations [Pa].
    pub compressive_strength_sd: f64,
    /// The target compressive strength [Pa].
    pub target: f64,
    /// |σc/target − 1| [-].
    pub error: f64,
    /// Every evaluation: (σcb,max [Pa], mean σc [Pa]), in order.
    pub evaluations: Vec<(f64, f64)>,
}

/// Finds σcb,max (SPEC 11b) such that the prisms of `spec` give a mean σc = `target` [Pa]
/// within `tolerance` (a fraction, e.g. 0.1), over `realisations` seeds.
///
/// Only the "mohr-coulomb" failure model has a compressive limit to scale. σc is not
/// proportional to σcb (part of the prism fails by tension and shear of inclined bonds,
/// whose strengths stay), so each step is a secant step on σc(σcb,max) once two points are
/// known (a proportional step before), kept inside the bracket by bisection. A step that would
/// leave σc unchanged (the prism fails in tension or shear before any bond crushes) ends the
/// search with an error that says so.
pub fn target_compressive(
    m: &Micro,
    target: f64,
    tolerance: f64,
    spec: &CompressionSpec,
    realisations: u32,
    threads: usize,
    log: &mut dyn FnMut(&str),
) -> Result<CompressiveTargetResult, CalibrateError> {
    super::positive("target compressive strength", target)?;
    super::positive("tolerance", tolerance)?;
    if m.element.failure != crate::scenario::FailureModel::MohrCoulomb {
        return Err(CalibrateError::Target(
            "a target compressive strength needs element.failure = \"mohr-coulomb\": the \"seed\" bonds have no compressive limit to calibrate".into(),
        ));
    }
    const MAX_EVALUATIONS: usize = 10;
    let mut s = m.element.bond_compressive_strength_max;
    // The latest (σcb,max, σc) below and above the target.
    let mut below: Option<(f64, f64)> = None;
    let mut above: Option<(f64, f64)> = None;
    let mut evaluations: Vec<(f64, f64)> = Vec::new();
    for _ in 0..MAX_EVALUATIONS {
        let series = compression_series(
            &m.with_compressive_strength_max(s),
            spec,
            realisations,
            threads,
        )?;
        let Some(c) = series.strength() else {
            return Err(CalibrateError::Target(format!(
                "the prism did not fail at σcb,max = {s:.4e} Pa: no compressive strength to scale"
            )));
        };
        log(&format!(
            "σcb,max = {s:.4e} Pa: σc = {:.3} ± {:.3} MPa (target {:.3} MPa)",
            c / 1e6,
            series.strength_sd() / 1e6,
            target / 1e6
        ));
        let error = (c / target - 1.0).abs();
        if error <= tolerance {
            evaluations.push((s, c));
            return Ok(CompressiveTargetResult {
                compressive_strength_max: s,
                compressive_strength: c,
                compressive_strength_sd: series.strength_sd(),
                target,
                error,
                evaluations,
            });
        }
        if let Some(&(s0, c0)) = evaluations.last() {
            // σcb,max moved by more than 10 % and σc by less than 1 %: the prism fails in
            // tension or shear, and the compressive limit does not set its strength.
            if (s / s0 - 1.0).abs() > 0.1 && (c / c0 - 1.0).abs() < 0.01 {
                return Err(CalibrateError::Target(format!(
                    "σc stays at {:.3} MPa (target {:.3} MPa) whether σcb,max is {s0:.4e} or {s:.4e} Pa: the prism fails in tension or shear of its inclined bonds before any bond crushes, so the compressive limit cannot set σc; change bond_tensile_strength_max, bond_shear_strength_max or the packing",
                    c / 1e6,
                    target / 1e6
                )));
            }
        }
        if c < target {
            below = Some((s, c));
        } else {
            above = Some((s, c));
        }
        let mut next = match evaluations.last() {
            Some(&(s0, c0)) if (c - c0).abs() > 1e-9 * c => s + (target - c) * (s - s0) / (c - c0),
            _ => s * target / c,
        };
        evaluations.push((s, c));
        if let (Some((lo, _)), Some((hi, _))) = (below, above) {
            if !(next > lo.min(hi) && next < lo.max(hi)) {
                next = 0.5 * (lo + hi);
            }
        }
        if !(next.is_finite() && next > 0.0) {
            next = 0.5 * s;
        }
        s = next;
    }
    Err(CalibrateError::Target(format!(
        "no σcb,max within {:.0} % of the target σc = {target:.4e} Pa after {MAX_EVALUATIONS} prism series: {evaluations:?}",
        tolerance * 100.0
    )))
}
