//! Crushing at the structure (SPEC §2.4b) through the whole engine: closed forms of the
//! crushing contact.
//!
//! - [`pressed`]: a particle pressed into a wall at constant speed feels Fn = pc·A(δ) at every
//!   step once capped, A = π(2Rδ − δ²) of its current radius and overlap; the wall's work
//!   equals pc × the crushed volume (the energy dissipated by crushing); the volume lost is
//!   the spherical cap πd²(3R − d)/3 of the indentation d, less the little its own shrinking
//!   takes off the overlap.
//! - [`column`]: an unbonded column driven into a wall at constant speed crushes particle
//!   after particle, each until the wall reaches its centre (then it is removed), so the mean
//!   force is the crushing energy per unit advance, pc·ΔV/(2R) per particle: with ΔV just under
//!   half a sphere, pc·πR²/3.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use super::failed;
use crate::assemble::build;
use crate::engine::Simulation;
use crate::model::Model;
use crate::physics::crushing::patch_area;
use crate::scenario::presets::free_sheet;
use crate::scenario::{Crushing, Scenario, Shape};
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

const CASE: &str = "Crushing at the structure";
/// Particle diameter [m].
const D: f64 = 0.1;
/// Crushing pressure of the cases [Pa].
pub const PC: f64 = 2e6;
/// Mass that keeps a particle at constant speed against the wall's force [kg].
const HEAVY: f64 = 1e12;

/// The free sheet of `length` along x turned into a column standing on the top face of a
/// cylinder, with the crushing contact at pc = [`PC`] and removal below `removal`.
fn scenario(length: f64, removal: f64) -> Scenario {
    let mut s = free_sheet(length, D, D, D);
    s.structure.shape = Shape::Cylinder {
        radius: 1.0,
        height: 0.5,
    };
    s.structure.position = DVec3::new(10.0, 0.0, -0.5);
    s.element.crushing = Some(Crushing {
        pressure: Some(PC),
        pressure_area_exponent: 0.0,
        removal_fraction: removal,
    });
    s
}

/// The built model without bonds (unless `keep_bonds`), water or gravity, its particles
/// stacked in a column on the centroid of the cylinder's largest top triangle (the first
/// `gap` [m] above it), moving down at `speed` [m/s]; and the centroid.
pub fn column_model(
    length: f64,
    removal: f64,
    gap: f64,
    speed: f64,
    keep_bonds: bool,
) -> Result<(Model, DVec3), CaseError> {
    let mut model = build(&scenario(length, removal)).map_err(|e| failed(CASE, e))?;
    if !keep_bonds {
        model.bonds.clear();
        model.bond_material.clear();
    }
    model.water.gravity = 0.0;
    model.water.density = 0.0;
    let mesh = &model.mesh;
    let top = (0..mesh.triangles.len())
        .filter(|&t| mesh.normals[t].z > 0.999)
        .max_by(|&a, &b| mesh.triangle_area(a).total_cmp(&mesh.triangle_area(b)))
        .ok_or_else(|| failed(CASE, "the cylinder has no top face"))?;
    let [a, b, c] = mesh.triangle_vertices(top);
    let centroid = (a + b + c) / 3.0;
    let mut z = centroid.z + gap;
    for p in model.particles.iter_mut() {
        z += p.radius;
        p.position = DVec3::new(centroid.x, centroid.y, z);
        p.velocity = DVec3::new(0.0, 0.0, -speed);
        z += p.radius;
    }
    Ok((model, centroid))
}

/// What [`pressed`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pressed {
    /// Steps held at the crushing limit [-].
    pub capped_steps: u64,
    /// Largest |Fn/(pc·A) − 1| over those steps [-].
    pub force_error: f64,
    /// Steps whose probe counted other than one held contact [-].
    pub miscounted: u64,
    /// Work of the wall on the particle, Σ Fn·v·Δt [J].
    pub work: f64,
    /// pc × the crushed volume [J].
    pub pc_volume: f64,
    /// Sphere volume lost, 4/3·π·(R0³ − R³) [m³].
    pub lost: f64,
    /// The engine's crushed-volume total [m³].
    pub crushed: f64,
    /// Spherical cap of the indentation d = R0 − (distance of the centre from the wall) [m³].
    pub cap: f64,
    /// Remaining volume fraction against (R/R0)³ [-] (difference).
    pub remaining_error: f64,
}

/// A particle pressed at 1 m/s into the wall to an indentation of `depth` × R.
pub fn pressed(depth: f64, threads: usize) -> Result<Pressed, CaseError> {
    if !(depth > 0.0 && depth < 1.0) {
        return Err(failed(CASE, format!("depth {depth} must lie in (0, 1)")));
    }
    let speed = 1.0;
    let (mut model, wall) = column_model(D, 0.01, 0.0, speed, false)?;
    if model.particles.len() != 1 {
        return Err(failed(CASE, "expected one particle"));
    }
    model.particles[0].mass = HEAVY;
    model.particles[0].inertia = HEAVY;
    let r0 = model.particles[0].radius;
    let mut sim = Simulation::new(&model, threads).map_err(|e| failed(CASE, e))?;
    let dt = sim.dt;
    let steps = (depth * r0 / (speed * dt)) as u64;
    let mut out = Pressed {
        capped_steps: 0,
        force_error: 0.0,
        miscounted: 0,
        work: 0.0,
        pc_volume: 0.0,
        lost: 0.0,
        crushed: 0.0,
        cap: 0.0,
        remaining_error: 0.0,
    };
    for _ in 0..steps {
        // The overlap and patch the coming step sees.
        let r = sim.radius[0];
        let overlap = r - (sim.position[0].z - wall.z);
        let v = -sim.velocity[0].z;
        let p = sim.step_once();
        if overlap > 0.0 {
            // The ice pushes the structure down (−z).
            let a = patch_area(r, overlap);
            out.force_error = out.force_error.max((-p.force.z / (PC * a) - 1.0).abs());
            if p.crushing_contacts != 1 || (p.crushing_force - p.force).length() > 0.0 {
                out.miscounted += 1;
            }
            out.capped_steps += 1;
            out.work += -p.force.z * v * dt;
        }
    }
    let r = sim.radius[0];
    let d = r0 - (sim.position[0].z - wall.z);
    out.pc_volume = PC * sim.crushed_volume;
    out.lost = 4.0 / 3.0 * PI * (r0.powi(3) - r.powi(3));
    out.crushed = sim.crushed_volume;
    out.cap = PI * d * d * (3.0 * r0 - d) / 3.0;
    out.remaining_error = (sim.remaining_volume()[0] - (r / r0).powi(3)).abs();
    Ok(out)
}

/// What [`column`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Particles in the column, the last one the heavy driver [-].
    pub particles: usize,
    /// Particles removed [-].
    pub removed: u64,
    /// Mean force on the wall over the run [N].
    pub mean: f64,
    /// pc·πR²/3: half a sphere crushed per 2R of advance [N].
    pub expected: f64,
    /// Volume crushed by force per removed particle over the sphere volume [-].
    pub crushed_fraction: f64,
    /// Work of the wall, Σ Fn·v·Δt on the particle touching it [J].
    pub work: f64,
    /// pc × the crushed volume [J].
    pub pc_volume: f64,
    /// Whether every removed particle is at rest with radius 0.
    pub removed_at_rest: bool,
}

/// A column of six particles driven at 5 m/s into the wall for four diameters of advance.
pub fn column(threads: usize) -> Result<Column, CaseError> {
    let speed = 5.0;
    let (mut model, _) = column_model(6.0 * D, 0.1, 1e-4, speed, false)?;
    let n = model.particles.len();
    if n != 6 {
        return Err(failed(CASE, format!("expected 6 particles, got {n}")));
    }
    model.particles[n - 1].mass = HEAVY;
    model.particles[n - 1].inertia = HEAVY;
    let r = model.particles[0].radius;
    let mut sim = Simulation::new(&model, threads).map_err(|e| failed(CASE, e))?;
    let dt = sim.dt;
    let steps = (8.0 * r / (speed * dt)) as u64;
    let (mut impulse, mut work) = (0.0, 0.0);
    for _ in 0..steps {
        // The wall works on the lowest particle left, the one touching it.
        let front = (0..n).find(|&i| !sim.is_removed(i)).unwrap_or(n - 1);
        let v = -sim.velocity[front].z;
        let p = sim.step_once();
        impulse += -p.force.z * dt;
        work += -p.force.z * v * dt;
    }
    let v0 = 4.0 / 3.0 * PI * r.powi(3);
    Ok(Column {
        particles: n,
        removed: sim.removed_particles,
        mean: impulse / (steps as f64 * dt),
        expected: PC * PI * r * r / 3.0,
        crushed_fraction: sim.crushed_volume / (sim.removed_particles.max(1) as f64 * v0),
        work,
        pc_volume: PC * sim.crushed_volume,
        removed_at_rest: (0..n)
            .filter(|&i| sim.is_removed(i))
            .all(|i| sim.radius[i] == 0.0 && sim.velocity[i] == DVec3::ZERO),
    })
}

/// The case's section of the report.
pub fn section(opts: &SuiteOptions, _dir: &Path) -> Result<Section, CaseError> {
    let p = pressed(0.1, opts.threads)?;
    let c = column(opts.threads)?;
    let analytic =
        |name: &str, unit: &str, measured: f64, reference: f64, source: &str, band| Check {
            name: format!("crushing, {name}"),
            unit: unit.into(),
            measured,
            reference,
            source: source.into(),
            band,
            kind: Kind::Analytic,
        };
    let checks = vec![
        analytic(
            "pressed particle: Fn/(pc·A) at every held step",
            "-",
            1.0 + p.force_error,
            1.0,
            "Fn = pc·A(δ), A = π(2Rδ − δ²) (SPEC §2.4b)",
            Band::Relative(1e-9),
        ),
        analytic(
            "pressed particle: work of the wall",
            "J",
            p.work,
            p.pc_volume,
            "pc × crushed volume",
            Band::Relative(1e-9),
        ),
        analytic(
            "pressed particle: volume lost at d = 0.1 R",
            "m³",
            p.lost,
            p.cap,
            "spherical cap πd²(3R − d)/3, less its own shrinking (≤ 4 %)",
            Band::Relative(0.04),
        ),
        analytic(
            "column: work of the wall",
            "J",
            c.work,
            c.pc_volume,
            "pc × crushed volume",
            Band::Relative(0.02),
        ),
        analytic(
            "column: mean force over 4 diameters of advance",
            "N",
            c.mean,
            c.expected,
            "pc·πR²/3 (half a sphere crushed per 2R of advance); the window cuts the last cycle",
            Band::Relative(0.15),
        ),
    ];
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Spheres of d = {D} m against the flat top of a fixed cylinder, no water, gravity or \
         bonds, crushing at pc = {} MPa. **Pressed particle**: a particle of {HEAVY:e} kg (so \
         its speed stays 1 m/s) pressed to an indentation of 0.1 R: {} steps held at the \
         limit, largest |Fn/(pc·A) − 1| = {:.1e}, {} steps miscounted; the wall's work \
         {:.4e} J against pc·ΔV = {:.4e} J; volume lost {:.4e} m³ (the engine's total \
         {:.4e} m³) against the cap {:.4e} m³ ({:+.2} %: the shrinking radius takes a little \
         off the overlap). **Column**: {} particles driven at 5 m/s by a heavy last one for \
         four diameters: {} removed, each crushed by {:.3} of its volume before the wall \
         reached its centre; mean force {:.4e} N against pc·πR²/3 = {:.4e} N ({:+.1} %); \
         work {:.4e} J against pc·ΔV = {:.4e} J; removed particles at rest with radius 0: \
         {}.",
        PC / 1e6,
        p.capped_steps,
        p.force_error,
        p.miscounted,
        p.work,
        p.pc_volume,
        p.lost,
        p.crushed,
        p.cap,
        100.0 * (p.lost / p.cap - 1.0),
        c.particles,
        c.removed,
        c.crushed_fraction,
        c.mean,
        c.expected,
        100.0 * (c.mean / c.expected - 1.0),
        c.work,
        c.pc_volume,
        c.removed_at_rest
    );
    Ok(Section {
        title: CASE.into(),
        body,
        checks,
        plots: Vec::new(),
        wall_s: 0.0,
    })
}
