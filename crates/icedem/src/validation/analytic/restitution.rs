//! Two-sphere restitution: two free spheres meeting head-on, and a sphere dropped onto the
//! flat top of a rigid cylinder, rebound with the restitution e of the contact law
//! (SPEC 5–6: the dashpot Cn = ζn·√(2·M·Kn) with ζn = −ln e/√(π² + ln² e) makes the linear
//! spring–dashpot return exactly e). The unit tests of [`crate::physics::contact`] check the
//! law alone; this case runs the engine: neighbour search, the pair and mesh contacts, the
//! time step and the integrator.
//!
//! A single impact's restitution depends on where in a time step the contact ends: the
//! linear dashpot still pulls with Cn·v at zero overlap, and the step on which the overlap
//! turns negative either applies that pull for a whole step or not at all, an error of up to
//! about Cn·Δt/M* of the rebound speed (M* the reduced mass), i.e. a few per cent at e ≤ 0.3
//! with Δt = Tbc/50. The case therefore sends each pair in at [`PHASES`] offsets spread
//! evenly over one step and checks the mean, the restitution a simulation's impacts see on
//! average; the table reports the spread of the single impacts.

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use super::{failed, save_chart};
use crate::assemble::build;
use crate::engine::Simulation;
use crate::model::Model;
use crate::output::plots::{Chart, Series};
use crate::scenario::presets::free_sheet;
use crate::scenario::{Scenario, Shape};
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

const CASE: &str = "Two-sphere restitution";
/// Particle diameter d [m].
const D: f64 = 0.1;
/// Approach speed of each body [m/s].
const SPEED: f64 = 0.5;
/// Steps of approach before contact [-] (plus a fraction of a step, the phase).
const APPROACH_STEPS: f64 = 20.0;
/// Impacts per restitution, at entry phases j/PHASES of a step, j = 0…PHASES−1 [-].
pub const PHASES: usize = 32;
/// Accepted relative error of e [-].
const TOLERANCE: f64 = 0.01;
/// Most steps of one impact [-] (approach 21, contact ~70).
const LIMIT: u64 = 10_000;
/// The restitutions tried [-].
const RESTITUTIONS: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// The outcome of one impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// Measured restitution −(relative normal velocity after)/(before) [-].
    pub restitution: f64,
    /// Steps the bodies were in contact [-].
    pub contact_steps: u64,
    /// Time step Δt [s].
    pub dt: f64,
}

/// The one- or two-particle model of a bond-free sheet of `n` particles in vacuum (no
/// gravity, no water) with restitution `e` against each other and the structure.
fn model(s: &mut Scenario, e: f64) -> Result<Model, CaseError> {
    if !(e > 0.0 && e <= 1.0) {
        return Err(failed(CASE, format!("e = {e} must be in (0, 1]")));
    }
    s.element.restitution = e;
    s.element.structure_restitution = e;
    // The elastic contact law is the subject: no crushing at the wall (SPEC §2.4b has its
    // own case).
    s.element.crushing = None;
    let mut model = build(s).map_err(|err| failed(CASE, err))?;
    model.bonds.clear();
    model.bond_material.clear();
    model.water.gravity = 0.0;
    model.water.density = 0.0;
    Ok(model)
}

/// Steps `sim` until `touching` has been true and is false again, then one step more;
/// returns the steps in contact. Fails after `limit` steps.
///
/// The extra step matters: the step that separates the bodies still applied the last contact
/// force (computed from the overlap at its start), and the full-step velocity estimate
/// v = v(t − Δt/2) + a·Δt/2 carries half of it; one force-free step later the estimate is
/// the exact free-flight velocity.
fn run_impact(
    sim: &mut Simulation,
    limit: u64,
    touching: impl Fn(&Simulation) -> bool,
) -> Result<u64, CaseError> {
    let mut contact = 0u64;
    for _ in 0..limit {
        sim.step_once();
        if touching(sim) {
            contact += 1;
        } else if contact > 0 {
            sim.step_once();
            return Ok(contact);
        }
    }
    Err(failed(CASE, format!("no rebound within {limit} steps")))
}

/// Two spheres of diameter 0.1 m approaching head-on at 0.5 m/s each, with restitution `e`,
/// meeting `phase` (0…1) of a step after the 20th step.
pub fn two_spheres(e: f64, phase: f64, threads: usize) -> Result<Impact, CaseError> {
    let mut model = model(&mut free_sheet(2.0 * D, D, D, D), e)?;
    if model.particles.len() != 2 {
        return Err(failed(
            CASE,
            format!("expected 2 particles, got {}", model.particles.len()),
        ));
    }
    // The lattice puts them touching along x; open a gap and send them at each other.
    let gap = (APPROACH_STEPS + phase) * 2.0 * SPEED * model.dt;
    model.particles[0].position.x -= 0.5 * gap;
    model.particles[1].position.x += 0.5 * gap;
    model.particles[0].velocity = DVec3::new(SPEED, 0.0, 0.0);
    model.particles[1].velocity = DVec3::new(-SPEED, 0.0, 0.0);
    let mut sim = Simulation::new(&model, threads).map_err(|err| failed(CASE, err))?;
    let before = sim.velocity[1].x - sim.velocity[0].x;
    let reach = sim.radius[0] + sim.radius[1];
    let contact_steps = run_impact(&mut sim, LIMIT, |sim| {
        (sim.position[1] - sim.position[0]).length() < reach
    })?;
    let after = sim.velocity[1].x - sim.velocity[0].x;
    Ok(Impact {
        restitution: -after / before,
        contact_steps,
        dt: sim.dt,
    })
}

/// A sphere of diameter 0.1 m falling (without gravity) at 0.5 m/s onto the flat top of a
/// fixed cylinder, with structure restitution `e`, touching it `phase` (0…1) of a step after
/// the 20th step.
pub fn sphere_on_wall(e: f64, phase: f64, threads: usize) -> Result<Impact, CaseError> {
    let mut s = free_sheet(D, D, D, D);
    // A cylinder of radius 1 m with its top at z = −1.5 m, well below the particle.
    s.structure.shape = Shape::Cylinder {
        radius: 1.0,
        height: 0.5,
    };
    s.structure.position = DVec3::new(10.0, 0.0, -2.0);
    let mut model = model(&mut s, e)?;
    if model.particles.len() != 1 {
        return Err(failed(
            CASE,
            format!("expected 1 particle, got {}", model.particles.len()),
        ));
    }
    // Above the centroid of a top-cap triangle, so the contact is with the face, not an edge.
    let mesh = &model.mesh;
    let top = (0..mesh.triangles.len())
        .filter(|&t| mesh.normals[t].z > 0.999)
        .max_by(|&a, &b| mesh.triangle_area(a).total_cmp(&mesh.triangle_area(b)))
        .ok_or_else(|| failed(CASE, "the cylinder has no top face"))?;
    let [a, b, c] = mesh.triangle_vertices(top);
    let centroid = (a + b + c) / 3.0;
    let r = model.particles[0].radius;
    let gap = (APPROACH_STEPS + phase) * SPEED * model.dt;
    model.particles[0].position = centroid + DVec3::new(0.0, 0.0, r + gap);
    model.particles[0].velocity = DVec3::new(0.0, 0.0, -SPEED);
    let mut sim = Simulation::new(&model, threads).map_err(|err| failed(CASE, err))?;
    let before = sim.velocity[0].z;
    let contact_steps = run_impact(&mut sim, LIMIT, |sim| {
        sim.position[0].z - centroid.z < sim.radius[0]
    })?;
    Ok(Impact {
        restitution: -sim.velocity[0].z / before,
        contact_steps,
        dt: sim.dt,
    })
}

/// Mean, lowest and highest restitution of the impacts at the [`PHASES`] entry phases, and
/// the steps in contact of the first.
fn over_phases(
    impact: impl Fn(f64) -> Result<Impact, CaseError>,
) -> Result<(f64, f64, f64, Impact), CaseError> {
    let impacts = (0..PHASES)
        .map(|j| impact(j as f64 / PHASES as f64))
        .collect::<Result<Vec<_>, _>>()?;
    let e: Vec<f64> = impacts.iter().map(|i| i.restitution).collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    let lo = e.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = e.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Ok((mean, lo, hi, impacts[0]))
}

/// The case's report section.
pub(super) fn section(opts: &SuiteOptions, dir: &Path) -> Result<Section, CaseError> {
    let mut checks = Vec::new();
    let mut rows = String::new();
    let (mut pair_points, mut wall_points, mut singles) = (Vec::new(), Vec::new(), Vec::new());
    for e in RESTITUTIONS {
        let pair = over_phases(|phase| two_spheres(e, phase, opts.threads))?;
        let wall = over_phases(|phase| sphere_on_wall(e, phase, opts.threads))?;
        let _ = writeln!(
            rows,
            "| {e} | {:.3e} | {} | {:.5} | {:.5}–{:.5} | {} | {:.5} | {:.5}–{:.5} |",
            pair.3.dt,
            pair.3.contact_steps,
            pair.0,
            pair.1,
            pair.2,
            wall.3.contact_steps,
            wall.0,
            wall.1,
            wall.2
        );
        pair_points.push((e, pair.0));
        wall_points.push((e, wall.0));
        singles.extend([(e, pair.1), (e, pair.2), (e, wall.1), (e, wall.2)]);
        for (what, mean) in [("two spheres", pair.0), ("sphere on the structure", wall.0)] {
            checks.push(Check {
                name: format!("restitution, {what}, e = {e}"),
                unit: "-".into(),
                measured: mean,
                reference: e,
                source: "e of the contact law (SPEC 6)".into(),
                band: Band::Relative(TOLERANCE),
                kind: Kind::Analytic,
            });
        }
    }
    let percent = |points: &[(f64, f64)]| -> Vec<(f64, f64)> {
        points
            .iter()
            .map(|&(e, m)| (e, (m / e - 1.0) * 100.0))
            .collect()
    };
    let band = |sign: f64| {
        vec![
            (0.0, sign * TOLERANCE * 100.0),
            (1.0, sign * TOLERANCE * 100.0),
        ]
    };
    let chart = Chart {
        title: "Restitution through the engine: error against the given e".into(),
        x_label: "given restitution e [-]".into(),
        y_label: "measured / given − 1 [%]".into(),
        series: vec![
            Series::line("band +1 %", band(1.0)),
            Series::line("band −1 %", band(-1.0)),
            Series::markers("single impacts, lowest and highest", percent(&singles)),
            Series::markers("two spheres, mean of the phases", percent(&pair_points)),
            Series::markers("sphere on the structure, mean", percent(&wall_points)),
        ],
    };
    let plots = vec![save_chart(dir, "restitution.png", &chart)?];
    let body = format!(
        "Two free spheres of diameter d = {D} m (mass ρi·d³ = {m:.3} kg, E = 1 GPa, so \
         Kn = E·π·r/2 = {kn:.3e} N/m) approach head-on at {SPEED} m/s each, in vacuum (no \
         gravity, no water, no bonds). A second sphere falls at {SPEED} m/s onto the flat \
         top of a fixed cylinder (the structure: stiffness Kn = k, effective mass 2·m). The \
         time step is the automatic Δt = Tbc/50 (Tbc of two spheres; it depends on e through ζn). The measured \
         restitution is −(relative normal velocity after)/(before), read one step after the \
         contact has ended; the reference is the e the contact law was given (its dashpot \
         ζn = −ln e/√(π² + ln² e), SPEC 6, makes a continuous linear spring–dashpot return \
         e exactly; the integrator's error is the difference).\n\n\
         A single impact depends on where in a step the contact ends: the dashpot still \
         pulls with Cn·v at zero overlap, and the last step applies that pull for a whole \
         step or not at all. Each e is therefore run with {PHASES} entry phases spread evenly \
         over one step ({APPROACH_STEPS} + j/{PHASES} steps of approach); the check is on \
         their mean, band ±{tol} % of e; the range of the single impacts is in the table \
         (at e ≤ 0.3 single impacts are off by up to several per cent).\n\n\
         | e | Δt [s] | steps in contact (pair) | e mean (pair) | e range (pair) \
         | steps in contact (wall) | e mean (wall) | e range (wall) |\n\
         |---|---|---|---|---|---|---|---|\n{rows}",
        m = 900.0 * D * D * D,
        kn = crate::physics::contact::particle_stiffness(1e9, 0.5 * D),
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
