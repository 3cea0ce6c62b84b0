//! Three-point bending of a simply supported beam (the flexural-strength test of sea ice,
//! e.g. ITTC 7.5-02-04-02 / Timco & Weeks 2010 §4.2): σf = 3·F·L/(2·b·h²) at the peak load F.
//!
//! Set-up: a beam of thickness h (z), width b (y) and length L + 2·overhang (x), resting on two
//! frictionless rigid cylinders (axis along y, radius d) at x = ±L/2 from mid-span, loaded by a
//! third cylinder at mid-span moving down at a constant speed. No water, no gravity; Cundall
//! local damping for a quasi-static response. The speed is chosen so that the beam would
//! reach the extreme-fibre stress σb (the bond strength, the order of σf) after
//! `loading_periods` lowest natural periods of the beam (Euler–Bernoulli, simply supported,
//! with the lattice modulus): the loading is then slow against the beam's dynamics, and the
//! nominal extreme-fibre strain rate ε̇ = 6·h·v/L² is reported.

use std::time::Instant;

use glam::DVec3;

use super::rigid::{Cylinder, Penalty};
use super::specimen::{block_at, Specimen};
use super::{positive, run_test, CalibrateError, Micro};
use crate::engine::Simulation;
use crate::model::backend::Backend;
use crate::run::Rig;

/// Sizes and loading of a bending test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BendingSpec {
    /// Thickness over particle diameter h/d [-] (rounded to whole layers).
    pub thickness_ratio: f64,
    /// Span over thickness L/h [-].
    pub span_ratio: f64,
    /// Width over thickness b/h [-].
    pub width_ratio: f64,
    /// Beam length beyond each support, in particle diameters [-].
    pub overhang: f64,
    /// Lowest natural periods of the beam until the extreme fibre would reach σb [-].
    pub loading_periods: f64,
    /// Cundall local damping α [-].
    pub local_damping: f64,
    /// Angle of the beam's axis to the x-axis of the sheet it is cut from [rad]
    /// ([`super::specimen::block_at`]); 0 by default.
    pub orientation: f64,
}

impl Default for BendingSpec {
    fn default() -> Self {
        BendingSpec {
            thickness_ratio: 4.0,
            span_ratio: 6.0,
            width_ratio: 1.0,
            overhang: 1.5,
            loading_periods: 10.0,
            local_damping: 0.7,
            orientation: 0.0,
        }
    }
}

/// What a bending test measured.
#[derive(Debug, Clone, PartialEq)]
pub struct BendingResult {
    /// Flexural strength σf = 3·F·L/(2·b·h²) at the peak load [Pa].
    pub flexural_strength: f64,
    /// Peak indenter load F [N].
    pub peak_load: f64,
    /// Beam deflection at the peak load [m].
    pub deflection_at_peak: f64,
    /// Whether the beam failed (the load fell below half its peak after bonds broke) [-].
    pub failed: bool,
    /// Load–deflection curve: (beam deflection [m], indenter load [N]).
    pub curve: Vec<(f64, f64)>,
    /// Elastic slope dF/dδ between 30 % and 80 % of the peak load (past the start-up
    /// transient, before any break) [N/m].
    pub slope: f64,
    /// Euler–Bernoulli three-point stiffness 48·E·I/L³ with the lattice modulus [N/m].
    pub slope_reference: f64,
    /// Timoshenko three-point stiffness 1/(L³/(48·E·I) + L/(4·κ·G·A)), κ = 5/6, with the
    /// lattice moduli E and G ([`Micro::lattice_shear_modulus`]): at L/h = 6 shear adds about
    /// 13 % to the deflection [N/m].
    pub slope_timoshenko: f64,
    /// Emergent modulus from the slope, E = slope·L³/(48·I) (Euler–Bernoulli, so it includes
    /// the shear compliance) [Pa].
    pub modulus: f64,
    /// Span L [m].
    pub span: f64,
    /// Modelled width b [m].
    pub width: f64,
    /// Modelled thickness h [m].
    pub thickness: f64,
    /// Indenter speed v [m/s].
    pub speed: f64,
    /// Nominal extreme-fibre strain rate ε̇ = 6·h·v/L² [1/s].
    pub strain_rate: f64,
    /// Lowest natural period of the beam (estimate) [s].
    pub period: f64,
    /// Time to the peak load [s].
    pub time_to_peak: f64,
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

/// Least-squares slope of the curve's points (x, y) before index `peak` whose y is within
/// [lo, hi]·`y_peak`; NaN with fewer than 3 such points.
pub(crate) fn elastic_slope(
    curve: &[(f64, f64)],
    peak: usize,
    y_peak: f64,
    lo: f64,
    hi: f64,
) -> f64 {
    let end = peak.min(curve.len());
    let pts: Vec<(f64, f64)> = curve[..end]
        .iter()
        .copied()
        .filter(|p| p.1 >= lo * y_peak && p.1 <= hi * y_peak)
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 3 {
        return f64::NAN;
    }
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / n, sy / n);
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx) * (p.0 - mx))
    });
    sxy / sxx
}

/// The supports and the indenter of a bending test as a rig of the run driver: they load the
/// beam before each step; every `stride` steps the load–deflection curve gets a point, and
/// the test ends once bonds have broken and the load fell below half its peak.
struct ThreePoint {
    law: Penalty,
    supports: [Cylinder; 2],
    indenter: Cylinder,
    /// Particles resting on the supports and under the indenter.
    bottom: Vec<usize>,
    top: Vec<usize>,
    /// The mid-span column and the support columns (the deflection gauge), with their
    /// initial mean heights [m].
    mid_col: Vec<usize>,
    sup_cols: Vec<usize>,
    mid0: f64,
    sup0: f64,
    /// Time step [s].
    dt: f64,
    /// Steps between curve points [-].
    stride: u64,
    /// Indenter load of the step under way [N].
    load: f64,
    /// (deflection [m], load [N]).
    curve: Vec<(f64, f64)>,
    /// Peak load [N], its curve index and time [s].
    peak: f64,
    peak_k: usize,
    peak_t: f64,
    failed: bool,
}

fn mean_z(sim: &dyn Backend, ids: &[usize]) -> f64 {
    ids.iter().map(|&i| sim.positions()[i].z).sum::<f64>() / ids.len().max(1) as f64
}

impl Rig for ThreePoint {
    fn load(&mut self, sim: &mut dyn Backend) {
        let mut load = 0.0;
        for &i in &self.bottom {
            let f = self
                .supports
                .iter()
                .map(|s| {
                    s.force(
                        &self.law,
                        sim.positions()[i],
                        sim.radii()[i],
                        sim.velocities()[i],
                    )
                })
                .sum::<DVec3>();
            sim.set_external_force(i, f);
        }
        for &i in &self.top {
            let f = self.indenter.force(
                &self.law,
                sim.positions()[i],
                sim.radii()[i],
                sim.velocities()[i],
            );
            load -= f.z;
            sim.set_external_force(i, f);
        }
        self.load = load;
    }

    fn after_step(&mut self, sim: &dyn Backend) -> bool {
        self.indenter.advance(self.dt);
        let sample = sim.step() % self.stride == 0;
        if sample {
            let delta = (self.mid0 - mean_z(sim, &self.mid_col))
                - (self.sup0 - mean_z(sim, &self.sup_cols));
            self.curve.push((delta, self.load));
        }
        if self.load > self.peak {
            self.peak = self.load;
            self.peak_t = sim.time();
            self.peak_k = self.curve.len();
        }
        if sim.broken_total() > 0 && self.load < 0.5 * self.peak && sample {
            self.failed = true;
            return false;
        }
        true
    }
}

/// Refuses sizes and loadings a bending test cannot be built from.
fn check_spec(spec: &BendingSpec) -> Result<(), CalibrateError> {
    positive("thickness ratio h/d", spec.thickness_ratio)?;
    positive("span ratio L/h", spec.span_ratio)?;
    positive("width ratio b/h", spec.width_ratio)?;
    positive("loading periods", spec.loading_periods)?;
    if !(0.0..=spec.span_ratio * spec.thickness_ratio).contains(&spec.overhang) {
        return Err(CalibrateError::BadParameter {
            name: "overhang",
            value: spec.overhang,
            rule: "must be within 0..=L/d [particle diameters]",
        });
    }
    Ok(())
}

/// The beam as built and the loading speed derived from it.
struct Beam {
    /// Particle diameter as built (adjusted so whole layers fill the thickness) [m].
    d: f64,
    /// Thickness h [m].
    h: f64,
    /// Width b [m].
    b: f64,
    /// Mid-span x [m].
    x_mid: f64,
    /// Span L [m].
    span: f64,
    /// Lattice Young's modulus E [Pa].
    e_lattice: f64,
    /// Second moment of area I = b·h³/12 [m⁴].
    inertia: f64,
    /// Lowest natural period T1 (Euler–Bernoulli, simply supported) [s].
    period: f64,
    /// Indenter speed v [m/s].
    speed: f64,
}

impl Beam {
    /// The beam cut as `specimen` for `spec`, loaded so that the extreme fibre would reach
    /// σb after `spec.loading_periods` periods T1.
    fn of(m: &Micro, spec: &BendingSpec, specimen: &Specimen) -> Beam {
        // From here on the diameter as built (adjusted so whole layers fill the thickness).
        let d = specimen.diameter;
        let h = specimen.thickness;
        let b = specimen.width;
        let x_mid = specimen.lo.x + 0.5 * (specimen.length - d);
        // The span from the modelled length, so the supports keep the overhang exactly.
        let span = specimen.length - 2.0 * spec.overhang * d;
        let e_lattice = m.lattice_modulus();
        let inertia = b * h * h * h / 12.0;
        // Simply supported beam: ω1 = (π/L)²·√(E·I/(ρ·A)), T1 = 2π/ω1.
        let period = 2.0 * span * span / std::f64::consts::PI
            * (m.density * b * h / (e_lattice * inertia)).sqrt();
        // Deflection at which the extreme fibre reaches σb: σ = 6·E·h·δ/L².
        let sigma_b = m.element.bond_tensile_strength;
        let delta_ref = sigma_b * span * span / (6.0 * e_lattice * h);
        let speed = delta_ref / (spec.loading_periods * period);
        Beam {
            d,
            h,
            b,
            x_mid,
            span,
            e_lattice,
            inertia,
            period,
            speed,
        }
    }
}

impl ThreePoint {
    /// The supports under and the indenter over `beam` (cylinders of radius d), the particles
    /// they load and the deflection gauge's columns, sampling every `stride` steps.
    fn around(
        m: &Micro,
        specimen: &Specimen,
        beam: &Beam,
        sim: &Simulation,
        stride: u64,
    ) -> ThreePoint {
        let (d, x_mid, span) = (beam.d, beam.x_mid, beam.span);
        let (lo, hi) = (specimen.lo, specimen.hi);
        let r = 0.5 * d;
        let mass = specimen.model.particles.first().map_or(0.0, |p| p.mass);
        let law = Penalty::new(
            m.element.youngs_modulus,
            r,
            mass,
            m.element.structure_restitution,
        );
        let radius = d;
        let supports = [-0.5, 0.5].map(|s| Cylinder {
            axis: DVec3::new(x_mid + s * span, 0.0, lo.z - r - radius),
            radius,
            velocity: DVec3::ZERO,
        });
        let indenter = Cylinder {
            axis: DVec3::new(x_mid, 0.0, hi.z + r + radius),
            radius,
            velocity: DVec3::new(0.0, 0.0, -beam.speed),
        };
        let n = sim.particle_count();
        let near = |i: usize, x: f64| (sim.position[i].x - x).abs() < 2.0 * d;
        let bottom: Vec<usize> = (0..n)
            .filter(|&i| sim.position[i].z < lo.z + 0.5 * d)
            .filter(|&i| supports.iter().any(|s| near(i, s.axis.x)))
            .collect();
        let top: Vec<usize> = (0..n)
            .filter(|&i| sim.position[i].z > hi.z - 0.5 * d && near(i, x_mid))
            .collect();
        // Deflection: mean z of the mid-span column minus the mean over the two support
        // columns, so that the contact compliance at the supports and under the indenter is
        // left out.
        let column = |x: f64| -> Vec<usize> {
            (0..n)
                .filter(|&i| (sim.position[i].x - x).abs() < 0.5 * d)
                .collect()
        };
        let mid_col = column(x_mid);
        let sup_cols: Vec<usize> = supports.iter().flat_map(|s| column(s.axis.x)).collect();
        let (mid0, sup0) = (mean_z(sim, &mid_col), mean_z(sim, &sup_cols));
        ThreePoint {
            law,
            supports,
            indenter,
            bottom,
            top,
            mid_col,
            sup_cols,
            mid0,
            sup0,
            dt: sim.dt,
            stride,
            load: 0.0,
            curve: Vec::new(),
            peak: 0.0,
            peak_k: 0,
            peak_t: 0.0,
            failed: false,
        }
    }
}

/// Runs a three-point bending test of the micro-parameters `m` on `threads` threads.
pub fn bending(
    m: &Micro,
    spec: &BendingSpec,
    threads: usize,
) -> Result<BendingResult, CalibrateError> {
    check_spec(spec)?;
    let start = Instant::now();
    let d = m.particle_diameter;
    let h = spec.thickness_ratio * d;
    let span_nominal = spec.span_ratio * h;
    let specimen = block_at(
        m,
        span_nominal + 2.0 * spec.overhang * d,
        spec.width_ratio * h,
        h,
        0.0,
        0,
        spec.orientation,
    )?;
    let beam = Beam::of(m, spec, &specimen);
    let Beam {
        h,
        b,
        span,
        e_lattice,
        inertia,
        period,
        speed,
        ..
    } = beam;
    let mut sim = Simulation::new(&specimen.model, threads)?;
    sim.set_local_damping(spec.local_damping);
    let n = sim.particle_count();
    let dt = sim.dt;
    let steps_ref = (spec.loading_periods * period / dt).ceil() as u64;
    let stride = (steps_ref / 400).max(1);
    // Give up past 20 × the reference deflection (σ ≈ 20·σb) without failure.
    let max_steps = 20 * steps_ref;
    let mut rig = ThreePoint::around(m, &specimen, &beam, &sim, stride);
    // The run driver steps it; the rig loads the beam and ends the test.
    let sim = run_test(sim, max_steps, &mut rig)?;
    let steps = sim.step();
    let ThreePoint {
        curve,
        peak,
        peak_k,
        peak_t,
        failed,
        ..
    } = rig;
    let peak_k = peak_k.min(curve.len().saturating_sub(1));
    let deflection_at_peak = curve.get(peak_k).map_or(0.0, |p| p.0);
    let slope = elastic_slope(&curve, peak_k, peak, 0.3, 0.8);
    let l3 = span * span * span;
    Ok(BendingResult {
        // σf = 3·F·L/(2·b·h²)
        flexural_strength: 3.0 * peak * span / (2.0 * b * h * h),
        peak_load: peak,
        deflection_at_peak,
        failed,
        curve,
        slope,
        slope_reference: 48.0 * e_lattice * inertia / l3,
        slope_timoshenko: 1.0
            / (l3 / (48.0 * e_lattice * inertia)
                + span / (4.0 * 5.0 / 6.0 * m.lattice_shear_modulus() * b * h)),
        modulus: slope * l3 / (48.0 * inertia),
        span,
        width: b,
        thickness: h,
        speed,
        strain_rate: 6.0 * h * speed / (span * span),
        period,
        time_to_peak: peak_t,
        particles: n,
        bonds: sim.bond_count(),
        steps,
        broken: sim.broken_by_mode(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}
