//! Bonded cantilever against Euler–Bernoulli: a beam of bonded particles clamped at one end
//! deflects under a small tip load by δ = F·L³/(3·E·I), with E the lattice's emergent modulus
//! measured on the same beam in axial tension (E = F·L/(A·δ)).
//!
//! For bonds of radius λ·r = r the lattice estimate of the emergent modulus is E·π·r²/(2r)
//! per bond over a (2r)² cell, i.e. π/4·E; the case checks that too.

use std::f64::consts::FRAC_PI_4;
use std::path::Path;

use glam::DVec3;

use super::{failed, save_chart};
use crate::assemble::build;
use crate::engine::Simulation;
use crate::output::plots::{Chart, Series};
use crate::scenario::presets::free_sheet;
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

const CASE: &str = "Bonded cantilever";
/// Accepted relative error of the tip deflection [-].
const TOLERANCE: f64 = 0.10;
/// Accepted relative error of the emergent modulus against π/4·E [-].
const MODULUS_TOLERANCE: f64 = 0.05;
/// Cundall local damping α [-] for the static solution.
const LOCAL_DAMPING: f64 = 0.7;
/// Steps between convergence checks [-].
const CHUNK: u64 = 2000;
/// Most convergence checks before giving up [-].
const MAX_CHUNKS: usize = 200;
/// The tip is static when its displacement changes by less than this fraction over a chunk.
const STATIC: f64 = 1e-5;

/// A cantilever of `columns` × `cross` × `cross` particles along x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// Particles along the beam [-].
    pub columns: usize,
    /// Particles across the width and through the depth [-].
    pub cross: usize,
    /// Particle diameter d [m].
    pub diameter: f64,
    /// Element modulus E [Pa].
    pub youngs_modulus: f64,
}

impl Beam {
    /// Span L from the clamped column's centres to the loaded column's [m].
    pub fn span(&self) -> f64 {
        self.columns.saturating_sub(1) as f64 * self.diameter
    }

    /// Width b = depth h of the square section [m].
    pub fn depth(&self) -> f64 {
        self.cross as f64 * self.diameter
    }
}

/// The static response of a loaded beam.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamResponse {
    /// Mean displacement of the loaded column [m].
    pub tip: DVec3,
    /// Mean displacement of every column, by its initial x measured from the clamped
    /// column, (x [m], displacement [m]).
    pub columns: Vec<(f64, DVec3)>,
    /// Steps to the static state [-].
    pub steps: u64,
    /// Particles [-].
    pub particles: usize,
    /// Time step Δt [s].
    pub dt: f64,
}

/// Clamps the beam at its first column, loads its last column by `load` [N] (shared by its
/// particles) and runs with local damping until the tip is static (in vacuum: no gravity, no
/// water).
pub fn loaded_beam(beam: &Beam, load: DVec3, threads: usize) -> Result<BeamResponse, CaseError> {
    let d = beam.diameter;
    if beam.columns < 2 || beam.cross < 1 || !(d > 0.0 && d.is_finite()) {
        return Err(failed(
            CASE,
            format!("a beam needs ≥ 2 columns, ≥ 1 particle across and d > 0: {beam:?}"),
        ));
    }
    let mut s = free_sheet(
        beam.columns as f64 * d,
        beam.cross as f64 * d,
        beam.cross as f64 * d,
        d,
    );
    s.element.youngs_modulus = beam.youngs_modulus;
    let mut model = build(&s).map_err(|err| failed(CASE, err))?;
    model.water.gravity = 0.0;
    model.water.density = 0.0;
    let mut sim = Simulation::new(&model, threads).map_err(|err| failed(CASE, err))?;
    sim.set_local_damping(LOCAL_DAMPING);
    let n = sim.particle_count();
    let x0 = sim
        .position
        .iter()
        .map(|p| p.x)
        .fold(f64::INFINITY, f64::min);
    let column: Vec<usize> = sim
        .position
        .iter()
        .map(|p| ((p.x - x0) / d).round() as usize)
        .collect();
    let last = beam.columns - 1;
    let tip: Vec<usize> = (0..n).filter(|&i| column[i] == last).collect();
    if tip.is_empty() || column.iter().any(|&c| c > last) {
        return Err(failed(CASE, "the beam's lattice has unexpected columns"));
    }
    for (i, &c) in column.iter().enumerate() {
        if c == 0 {
            sim.set_fixed(i, true);
        }
    }
    for &i in &tip {
        sim.set_external_force(i, load / tip.len() as f64);
    }
    let start = sim.position.clone();
    let mean_of = |sim: &Simulation, members: &[usize]| {
        members
            .iter()
            .map(|&i| sim.position[i] - start[i])
            .sum::<DVec3>()
            / members.len() as f64
    };
    let mut previous = DVec3::ZERO;
    let mut converged = false;
    for _ in 0..MAX_CHUNKS {
        sim.run(CHUNK, |_, _| {});
        let now = mean_of(&sim, &tip);
        if (now - previous).length() < STATIC * now.length() {
            converged = true;
            break;
        }
        previous = now;
    }
    if !converged {
        return Err(failed(
            CASE,
            format!("the beam was not static after {} steps", sim.step),
        ));
    }
    let columns = (0..beam.columns)
        .map(|c| {
            let members: Vec<usize> = (0..n).filter(|&i| column[i] == c).collect();
            (c as f64 * d, mean_of(&sim, &members))
        })
        .collect();
    Ok(BeamResponse {
        tip: mean_of(&sim, &tip),
        columns,
        steps: sim.step,
        particles: n,
        dt: sim.dt,
    })
}

/// One beam's comparison.
struct Outcome {
    /// Emergent modulus from axial tension [Pa].
    modulus: f64,
    bending: BeamResponse,
    axial_steps: u64,
    /// Euler–Bernoulli tip deflection with the emergent modulus [m].
    expected: f64,
    load: f64,
}

fn compare(beam: Beam, threads: usize) -> Result<Outcome, CaseError> {
    let (b, h, l) = (beam.depth(), beam.depth(), beam.span());
    let f = 10.0;
    // Emergent modulus from axial tension of the same beam: E = F·L/(A·δ).
    let axial = loaded_beam(&beam, DVec3::new(f, 0.0, 0.0), threads)?;
    let modulus = f * l / (b * h * axial.tip.x);
    let bending = loaded_beam(&beam, DVec3::new(0.0, 0.0, -f), threads)?;
    let i = b * h * h * h / 12.0;
    Ok(Outcome {
        modulus,
        axial_steps: axial.steps,
        expected: -f * l * l * l / (3.0 * modulus * i),
        bending,
        load: f,
    })
}

/// The case's report section: 41 × 2 × 2 particles of 0.1 m (and, in the full suite, the
/// finer 61 × 3 × 3 beam of the same span and depth).
pub(super) fn section(opts: &SuiteOptions, dir: &Path) -> Result<Section, CaseError> {
    let mut beams = vec![Beam {
        columns: 41,
        cross: 2,
        diameter: 0.1,
        youngs_modulus: 1e8,
    }];
    if !opts.quick {
        // A finer section of the same span and depth: the lattice comes closer to a
        // continuum. (81 × 4 × 4 is not static within 400 000 steps: minutes, not seconds.)
        beams.push(Beam {
            columns: 61,
            cross: 3,
            diameter: 0.2 / 3.0,
            youngs_modulus: 1e8,
        });
    }
    let mut checks = Vec::new();
    let mut series = Vec::new();
    let mut rows = String::new();
    for beam in beams {
        let o = compare(beam, opts.threads)?;
        let label = format!("{} × {} × {}", beam.columns, beam.cross, beam.cross);
        checks.push(Check {
            name: format!("emergent modulus, {label} beam"),
            unit: "Pa".into(),
            measured: o.modulus,
            reference: FRAC_PI_4 * beam.youngs_modulus,
            source: "π/4·E (bond λ = 1 on a cubic cell)".into(),
            band: Band::Relative(MODULUS_TOLERANCE),
            kind: Kind::Analytic,
        });
        checks.push(Check {
            name: format!("tip deflection, {label} beam"),
            unit: "m".into(),
            measured: o.bending.tip.z,
            reference: o.expected,
            source: "F·L³/(3·E·I), E emergent".into(),
            band: Band::Relative(TOLERANCE),
            kind: Kind::Analytic,
        });
        rows.push_str(&format!(
            "| {label} | {:.4} | {:.3} | {:.2} | {} | {:.3e} | {} + {} | {:.4e} | {:.5e} | {:.5e} |\n",
            beam.diameter,
            beam.span(),
            beam.span() / beam.depth(),
            o.bending.particles,
            o.bending.dt,
            o.axial_steps,
            o.bending.steps,
            o.modulus,
            o.bending.tip.z,
            o.expected
        ));
        let (l, ei) = (beam.span(), o.modulus * beam.depth().powi(4) / 12.0);
        let curve: Vec<(f64, f64)> = (0..=100)
            .map(|k| {
                let x = l * k as f64 / 100.0;
                // Euler–Bernoulli deflection line of a tip-loaded cantilever.
                (x, -o.load * x * x * (3.0 * l - x) / (6.0 * ei))
            })
            .collect();
        series.push(Series::markers(
            format!("engine, {label}"),
            o.bending.columns.iter().map(|(x, u)| (*x, u.z)).collect(),
        ));
        series.push(Series::line(format!("Euler–Bernoulli, {label}"), curve));
    }
    let chart = Chart {
        title: "Bonded cantilever under a 10 N tip load".into(),
        x_label: "distance from the clamped column x [m]".into(),
        y_label: "deflection [m]".into(),
        series,
    };
    let plots = vec![save_chart(dir, "cantilever.png", &chart)?];
    let body = format!(
        "A square beam of bonded particles (cubic lattice, bonds of radius λ·r = r, element \
         modulus E = 1·10⁸ Pa, Ks/Kn = 0.5) in vacuum, clamped at \
         its first column (particles held fixed) and loaded at its last column by 10 N \
         shared by that column's particles. The static state is found with Cundall local \
         damping α = {LOCAL_DAMPING} until the tip moves less than {STATIC:e} of its \
         displacement over {CHUNK} steps. The emergent modulus comes from the same beam in \
         axial tension, E* = F·L/(A·δx), and is checked against the lattice estimate π/4·E \
         (±{mt} %). The bending tip deflection is compared with Euler–Bernoulli \
         δ = F·L³/(3·E*·I), I = b·h³/12, L from the clamped to the loaded column's centres \
         (±{tol} %). Shear deformation would add only ≈ 0.2 % at L/h = 20 in a \
         continuum; the difference is the lattice's: a section only a few particles deep \
         carries bending by discrete bond rows and by the bonds' own bending stiffness, so \
         its flexural stiffness is not exactly E*·I (the full suite's finer 61 × 3 × 3 section of \
         the same span and depth shows the trend).\n\n\
         | beam | d [m] | L [m] | L/h | particles | Δt [s] | steps (axial + bending) | \
         E* [Pa] | tip [m] | F·L³/(3·E*·I) [m] |\n|---|---|---|---|---|---|---|---|---|---|\n{rows}",
        mt = MODULUS_TOLERANCE * 100.0,
        tol = TOLERANCE * 100.0,
    );
    Ok(Section {
        title: CASE.into(),
        body,
        checks,
        plots,
        wall_s: 0.0,
    })
}
