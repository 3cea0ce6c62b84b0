//! Uniaxial compression of a prism between two rigid platens: compressive strength σc = peak
//! F/(b·h) and the emergent Young's modulus from the initial slope of stress against strain.
//!
//! Set-up: a prism h (z) × h (y) × `length_ratio`·h (x), loaded along x (in the plane of the
//! sheet, as a structure loads a sheet) between two frictionless rigid planes, one fixed and
//! one moving at a constant speed. No water, no gravity; Cundall local damping. The speed is
//! chosen so that the strain 4·σb/E_lattice (about the compressive strength of sea ice over
//! its modulus, σc ≈ 3–4·σf) is reached after `loading_periods` lowest axial periods of the
//! prism (4·L/c of a bar pushed at one end, c = √(E_lattice/ρ)). Strain is measured between
//! the particle columns at the two ends, so the platen contact compliance is left out.
//!
//! A perfect cubic lattice compressed along a lattice row has no Poisson effect: every bond
//! along x is compressed and no bond is in tension or shear; "mohr-coulomb" bonds crush at
//! π/4·σcb, but the columns of spheres then carry the load on by contact, so the prism never
//! fails. The cubic specimen therefore carries a small seeded imperfection of the particle
//! positions ([`super::specimen::block`]); the result depends on it, and it is reported. The
//! hexagonal and irregular specimens are the sheet's own material.

use std::time::Instant;

use glam::DVec3;

use super::bending::elastic_slope;
use super::rigid::{Penalty, PlaneX};
use super::specimen::{block, Specimen};
use super::{positive, run_test, CalibrateError, Micro};
use crate::engine::Simulation;
use crate::model::backend::Backend;
use crate::run::Rig;

/// Sizes and loading of a compression test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompressionSpec {
    /// Cross-section side over particle diameter h/d [-] (rounded to whole layers).
    pub thickness_ratio: f64,
    /// Prism length (along the load) over its side [-].
    pub length_ratio: f64,
    /// Lowest axial periods of the prism until the strain 4·σb/E_lattice [-].
    pub loading_periods: f64,
    /// Cundall local damping α [-].
    pub local_damping: f64,
    /// Random offset of every particle centre, as a fraction of d [-] (0..=0.1).
    pub imperfection: f64,
    /// Seed of the imperfection [-].
    pub seed: u64,
    /// Strain at which the test stops if the prism has not failed [-].
    pub strain_limit: f64,
}

impl Default for CompressionSpec {
    fn default() -> Self {
        CompressionSpec {
            thickness_ratio: 4.0,
            length_ratio: 2.0,
            // 10 periods: σc within ~2–4 % of 20 or 40; 20: within 0.1 % of 40 at h/d = 6.
            loading_periods: 20.0,
            local_damping: 0.7,
            // Applied to the cubic lattice only (see `specimen::block`).
            imperfection: 0.05,
            seed: 1,
            strain_limit: 0.02,
        }
    }
}

/// What a compression test measured.
#[derive(Debug, Clone, PartialEq)]
pub struct CompressionResult {
    /// Peak stress F/(b·h) [Pa]: the compressive strength when `failed`, otherwise only a
    /// lower bound (the stress at the strain limit).
    pub peak_stress: f64,
    /// Strain at the peak stress [-].
    pub strain_at_peak: f64,
    /// Stress at the first bond break [Pa] (NaN if none broke): where the linear response
    /// ends; the load may still rise a little while the broken columns jam.
    pub first_break_stress: f64,
    /// Whether the prism failed (stress fell below 70 % of its peak after bonds broke) [-].
    pub failed: bool,
    /// Emergent Young's modulus: slope of stress against strain between 20 % and 60 % of the
    /// peak stress [Pa].
    pub modulus: f64,
    /// Stress–strain curve: (strain [-], stress [Pa]).
    pub curve: Vec<(f64, f64)>,
    /// Modelled length L [m].
    pub length: f64,
    /// Modelled width b [m].
    pub width: f64,
    /// Modelled thickness h [m].
    pub thickness: f64,
    /// Platen speed v [m/s].
    pub speed: f64,
    /// Nominal strain rate v/L [1/s].
    pub strain_rate: f64,
    /// Lowest axial period of the prism (estimate) [s].
    pub period: f64,
    /// Particles [-].
    pub particles: usize,
    /// Bonds [-].
    pub bonds: usize,
    /// Steps run [-].
    pub steps: u64,
    /// Bonds broken by mode: tension, shear, compression [-].
    pub broken: [u64; crate::physics::bond::MODES],
    /// Wall time [s].
    pub wall_s: f64,
}

impl CompressionResult {
    /// The compressive strength σc [Pa], if the prism failed.
    pub fn strength(&self) -> Option<f64> {
        self.failed.then_some(self.peak_stress)
    }
}

impl Platens {
    /// A fixed platen at the low-x end of `specimen` and one moving at `speed` [m/s] towards
    /// it from the high-x end, the end particles they load and the strain gauge's end
    /// columns, sampling every `stride` steps.
    fn around(
        m: &Micro,
        specimen: &Specimen,
        speed: f64,
        sim: &Simulation,
        stride: u64,
    ) -> Platens {
        // The diameter as built (adjusted so whole layers fill the thickness).
        let d = specimen.diameter;
        let (lo, hi) = (specimen.lo, specimen.hi);
        let r = 0.5 * d;
        let mass = specimen.model.particles.first().map_or(0.0, |p| p.mass);
        let law = Penalty::new(
            m.element.youngs_modulus,
            r,
            mass,
            m.element.structure_restitution,
        );
        let fixed = PlaneX {
            x: lo.x - r,
            side: 1.0,
            velocity: 0.0,
        };
        let moving = PlaneX {
            x: hi.x + r,
            side: -1.0,
            velocity: -speed,
        };
        let n = sim.particle_count();
        let ends: Vec<usize> = (0..n)
            .filter(|&i| sim.position[i].x < lo.x + 1.5 * d || sim.position[i].x > hi.x - 1.5 * d)
            .collect();
        // The platens conform to the specimen's ends (as capped ends): a particle within
        // 0.75·d' of an end face meets the platen as if it lay on the face. Rows of a hexagonal
        // or irregular packing start d'/2 apart along x, and a plane platen would otherwise
        // load only every other row at first.
        let face_offset: Vec<DVec3> = ends
            .iter()
            .map(|&i| {
                let x = sim.position[i].x;
                let dx = if x < lo.x + 0.75 * d {
                    x - lo.x
                } else if x > hi.x - 0.75 * d {
                    x - hi.x
                } else {
                    0.0
                };
                DVec3::new(dx, 0.0, 0.0)
            })
            .collect();
        let first: Vec<usize> = (0..n)
            .filter(|&i| sim.position[i].x < lo.x + 0.75 * d)
            .collect();
        let last: Vec<usize> = (0..n)
            .filter(|&i| sim.position[i].x > hi.x - 0.75 * d)
            .collect();
        let gauge0 = mean_x(sim, &last) - mean_x(sim, &first);
        Platens {
            law,
            fixed,
            moving,
            ends,
            face_offset,
            first,
            last,
            gauge0,
            area: specimen.width * specimen.thickness,
            dt: sim.dt,
            stride,
            f_fixed: 0.0,
            f_moving: 0.0,
            curve: Vec::new(),
            peak: 0.0,
            peak_k: 0,
            failed: false,
            first_break_stress: f64::NAN,
        }
    }
}

/// Runs a uniaxial compression test of the micro-parameters `m` on `threads` threads.
pub fn compression(
    m: &Micro,
    spec: &CompressionSpec,
    threads: usize,
) -> Result<CompressionResult, CalibrateError> {
    positive("thickness ratio h/d", spec.thickness_ratio)?;
    positive("length ratio", spec.length_ratio)?;
    positive("loading periods", spec.loading_periods)?;
    positive("strain limit", spec.strain_limit)?;
    let start = Instant::now();
    let h = spec.thickness_ratio * m.particle_diameter;
    let specimen = block(m, spec.length_ratio * h, h, h, spec.imperfection, spec.seed)?;
    let (length, width, thickness) = (specimen.length, specimen.width, specimen.thickness);
    let e_lattice = m.lattice_modulus();
    let c = (e_lattice / m.density).sqrt();
    let period = 4.0 * length / c;
    let strain_ref = 4.0 * m.element.bond_tensile_strength / e_lattice;
    let speed = strain_ref * length / (spec.loading_periods * period);

    let mut sim = Simulation::new(&specimen.model, threads)?;
    sim.set_local_damping(spec.local_damping);
    let n = sim.particle_count();
    let dt = sim.dt;
    let steps_ref = (spec.loading_periods * period / dt).ceil() as u64;
    let max_steps = (spec.strain_limit / strain_ref * steps_ref as f64).ceil() as u64;
    let mut rig = Platens::around(m, &specimen, speed, &sim, (steps_ref / 400).max(1));
    // The run driver steps it; the rig loads the ends and ends the test.
    let sim = run_test(sim, max_steps, &mut rig)?;
    let steps = sim.step();
    let Platens {
        curve,
        peak,
        peak_k,
        failed,
        first_break_stress,
        ..
    } = rig;
    let strain_at_peak = curve.get(peak_k).map_or(0.0, |p| p.0);
    Ok(CompressionResult {
        peak_stress: peak,
        strain_at_peak,
        first_break_stress,
        failed,
        modulus: elastic_slope(&curve, peak_k, peak, 0.2, 0.6),
        curve,
        length,
        width,
        thickness,
        speed,
        strain_rate: speed / length,
        period,
        particles: n,
        bonds: sim.bond_count(),
        steps,
        broken: sim.broken_by_mode(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The two platens of a compression test as a rig of the run driver: they load the end
/// particles before each step, and every `stride` steps the stress–strain curve gets a point
/// and the test ends once bonds have broken and the stress fell below 0.7 × its peak.
struct Platens {
    law: Penalty,
    fixed: PlaneX,
    moving: PlaneX,
    /// Particles near either end, with their offsets to the end faces [m].
    ends: Vec<usize>,
    face_offset: Vec<DVec3>,
    /// Particles of the first and last column (the strain gauge).
    first: Vec<usize>,
    last: Vec<usize>,
    /// Initial gauge length [m].
    gauge0: f64,
    /// Cross-section [m²].
    area: f64,
    /// Time step [s].
    dt: f64,
    /// Steps between curve points [-].
    stride: u64,
    /// Loads of the two platens in the step under way [N].
    f_fixed: f64,
    f_moving: f64,
    /// (strain [-], stress [Pa]).
    curve: Vec<(f64, f64)>,
    /// Peak stress [Pa] and its curve index.
    peak: f64,
    peak_k: usize,
    failed: bool,
    /// Stress at the first bond break [Pa].
    first_break_stress: f64,
}

fn mean_x(sim: &dyn Backend, ids: &[usize]) -> f64 {
    ids.iter().map(|&i| sim.positions()[i].x).sum::<f64>() / ids.len().max(1) as f64
}

impl Rig for Platens {
    fn load(&mut self, sim: &mut dyn Backend) {
        let (mut f_fixed, mut f_moving) = (0.0, 0.0);
        for (&i, &offset) in self.ends.iter().zip(&self.face_offset) {
            let (x, rr, v) = (
                sim.positions()[i] - offset,
                sim.radii()[i],
                sim.velocities()[i],
            );
            let a = self.fixed.force(&self.law, x, rr, v);
            let b = self.moving.force(&self.law, x, rr, v);
            f_fixed += a.x;
            f_moving -= b.x;
            sim.set_external_force(i, a + b);
        }
        self.f_fixed = f_fixed;
        self.f_moving = f_moving;
    }

    fn after_step(&mut self, sim: &dyn Backend) -> bool {
        self.moving.advance(self.dt);
        if sim.step() % self.stride != 0 {
            return true;
        }
        // The mean of both platens' loads: equal when quasi-static.
        let stress = 0.5 * (self.f_fixed + self.f_moving) / self.area;
        let strain = 1.0 - (mean_x(sim, &self.last) - mean_x(sim, &self.first)) / self.gauge0;
        self.curve.push((strain, stress));
        if stress > self.peak {
            self.peak = stress;
            self.peak_k = self.curve.len() - 1;
        }
        let broken = sim.broken_total();
        if broken > 0 && self.first_break_stress.is_nan() {
            self.first_break_stress = stress;
        }
        if broken > 0 && stress < 0.7 * self.peak {
            self.failed = true;
            return false;
        }
        true
    }
}

/// Compression tests of one prism size repeated over several seeds of the imperfection: σc
/// depends on the realisation (about ±15 % at h/d = 4–6), so its mean is the estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct CompressionSeries {
    /// One test per seed, in seed order.
    pub runs: Vec<CompressionResult>,
}

impl CompressionSeries {
    /// Mean compressive strength σc [Pa], if every realisation failed.
    pub fn strength(&self) -> Option<f64> {
        let s: Option<Vec<f64>> = self.runs.iter().map(|r| r.strength()).collect();
        let s = s?;
        (!s.is_empty()).then(|| s.iter().sum::<f64>() / s.len() as f64)
    }

    /// Sample standard deviation of σc over the realisations [Pa] (NaN with fewer than two or
    /// when one did not fail).
    pub fn strength_sd(&self) -> f64 {
        let (Some(mean), n) = (self.strength(), self.runs.len()) else {
            return f64::NAN;
        };
        if n < 2 {
            return f64::NAN;
        }
        let ss: f64 = self
            .runs
            .iter()
            .map(|r| (r.peak_stress - mean).powi(2))
            .sum();
        (ss / (n - 1) as f64).sqrt()
    }

    /// Mean of a quantity over the realisations.
    fn mean(&self, f: impl Fn(&CompressionResult) -> f64) -> f64 {
        self.runs.iter().map(f).sum::<f64>() / self.runs.len().max(1) as f64
    }

    /// Mean emergent Young's modulus [Pa].
    pub fn modulus(&self) -> f64 {
        self.mean(|r| r.modulus)
    }

    /// Mean stress at the first bond break [Pa].
    pub fn first_break_stress(&self) -> f64 {
        self.mean(|r| r.first_break_stress)
    }

    /// The largest peak stress of a realisation that did not fail [Pa] (a lower bound of σc),
    /// with its strain [-]; `None` if all failed.
    pub fn not_reached(&self) -> Option<(f64, f64)> {
        self.runs
            .iter()
            .filter(|r| !r.failed)
            .map(|r| (r.peak_stress, r.strain_at_peak))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Total wall time [s].
    pub fn wall_s(&self) -> f64 {
        self.runs.iter().map(|r| r.wall_s).sum()
    }
}

/// Runs `realisations` compression tests with the seeds `spec.seed`, `spec.seed + 1`, …
/// (one test when a lattice prism has no imperfection: the seeds would not change it; the
/// irregular and random packings are a new realisation for every seed).
pub fn compression_series(
    m: &Micro,
    spec: &CompressionSpec,
    realisations: u32,
    threads: usize,
) -> Result<CompressionSeries, CalibrateError> {
    let n = if (spec.imperfection > 0.0 && m.packing == crate::scenario::Packing::Cubic)
        || matches!(
            m.packing,
            crate::scenario::Packing::Irregular | crate::scenario::Packing::Random
        ) {
        realisations.max(1)
    } else {
        1
    };
    let runs = (0..n as u64)
        .map(|k| {
            compression(
                m,
                &CompressionSpec {
                    seed: spec.seed.wrapping_add(k),
                    ..*spec
                },
                threads,
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(CompressionSeries { runs })
}
