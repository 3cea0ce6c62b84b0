//! Rolling resistance against the structure: a sphere on a slope (SPEC §2.4b: rubble that
//! resists).
//!
//! A sphere of radius R on a plane inclined at θ, friction high enough that it cannot slide,
//! rolling resistance μr (torque up to μr·R·Fn against its rolling, Fn = m·g·cos θ):
//! - it stays at rest while tan θ ≤ μr (the friction torque m·g·sin θ·R the slope asks for
//!   is below the largest resistance μr·R·m·g·cos θ);
//! - above, it rolls down with a = g·(sin θ − μr·cos θ)/(1 + I/(m·R²)), I = 2/5·m·R² for a
//!   solid sphere.

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use super::failed;
use crate::assemble::build;
use crate::engine::Simulation;
use crate::model::mesh::TriMesh;
use crate::model::Model;
use crate::scenario::presets::free_sheet;
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

const CASE: &str = "Rolling resistance on a slope";
/// Sphere diameter [m].
const D: f64 = 0.1;
/// Gravity [m/s²].
const G: f64 = 9.81;
/// Time the sphere is followed [s].
const DURATION: f64 = 0.5;
/// Rolling resistance of the case [-].
pub const MU_R: f64 = 0.2;
/// Slopes of the case [deg]: tan θ = 0.105, 0.176 below μr; 0.268, 0.364 above.
pub const SLOPES_DEG: [f64; 4] = [6.0, 10.0, 15.0, 20.0];

/// What [`on_slope`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slope {
    /// Slope θ [deg].
    pub theta_deg: f64,
    /// Travel down the slope after [`DURATION`] [m].
    pub travel: f64,
    /// ½·a·t² with the rolling acceleration, 0 at rest [m].
    pub expected: f64,
    /// ½·a·t² of the same sphere without rolling resistance, a = g·sin θ/1.4 [m].
    pub free: f64,
    /// Slip at the contact: travel − R·(rotation) [m].
    pub slip: f64,
}

/// The model of [`on_slope`]: one sphere resting on the plane (the structure) of slope
/// `theta_deg`, and the plane's normal and downslope direction.
pub fn slope_model(theta_deg: f64, mu_r: f64) -> Result<(Model, DVec3, DVec3), CaseError> {
    let slope_ok = theta_deg > 0.0 && theta_deg < 45.0;
    if !slope_ok || !(0.0..=1.0).contains(&mu_r) {
        return Err(failed(
            CASE,
            format!("slope {theta_deg}° must lie in (0, 45), μr {mu_r} in [0, 1]"),
        ));
    }
    let mut s = free_sheet(D, D, D, D);
    s.element.rolling_friction = mu_r;
    s.structure.friction = 1.0;
    s.element.crushing = None;
    let mut model = build(&s).map_err(|e| failed(CASE, e))?;
    model.bonds.clear();
    model.bond_material.clear();
    model.water.gravity = G;
    model.water.density = 0.0;
    // The structure: a 4 m square plane through the origin, tilted by θ about y; its normal
    // n = (sin θ, 0, cos θ), downslope s = (cos θ, 0, −sin θ).
    let th = theta_deg.to_radians();
    let n = DVec3::new(th.sin(), 0.0, th.cos());
    let down = DVec3::new(th.cos(), 0.0, -th.sin());
    let across = DVec3::Y;
    let corner = |a: f64, b: f64| 2.0 * a * down + 2.0 * b * across;
    let vertices = vec![
        corner(-1.0, -1.0),
        corner(1.0, -1.0),
        corner(1.0, 1.0),
        corner(-1.0, 1.0),
    ];
    let mesh = TriMesh::new(vertices, vec![[0, 1, 2], [0, 2, 3]]).map_err(|e| failed(CASE, e))?;
    if mesh.normals.iter().any(|m| m.dot(n) < 0.999) {
        return Err(failed(CASE, "the slope's normal points down"));
    }
    model.mesh = mesh;
    model.leg_of_vertex = vec![0; 4];
    model.part_of_vertex = vec![0; 4];
    let p = &mut model.particles[0];
    let r = p.radius;
    let (m, i) = (p.mass, 0.4 * p.mass * r * r);
    p.inertia = i;
    // Resting on the plane at the static overlap m·g·cos θ / Kn.
    let kn = crate::physics::contact::particle_stiffness(s.element.youngs_modulus, r);
    p.position = (r - m * G * th.cos() / kn) * n;
    p.velocity = DVec3::ZERO;
    Ok((model, n, down))
}

/// A sphere released on a plane of slope `theta_deg` with rolling resistance `mu_r` and
/// structure friction 1 (no sliding below 45°).
pub fn on_slope(theta_deg: f64, mu_r: f64, threads: usize) -> Result<Slope, CaseError> {
    let (model, n, down) = slope_model(theta_deg, mu_r)?;
    let th = theta_deg.to_radians();
    let p = &model.particles[0];
    let (r, m, i) = (p.radius, p.mass, p.inertia);
    let start = p.position;
    let mut sim = Simulation::new(&model, threads).map_err(|e| failed(CASE, e))?;
    let steps = (DURATION / sim.dt).round() as u64;
    let mut turned = 0.0;
    for _ in 0..steps {
        sim.step_once();
        // Rotation about the axis across the slope that rolls the sphere down: ω·(n × s).
        turned += sim.omega[0].dot(n.cross(down)) * sim.dt;
    }
    let t = steps as f64 * sim.dt;
    let travel = (sim.position[0] - start).dot(down);
    let a = G * (th.sin() - mu_r * th.cos()) / (1.0 + i / (m * r * r));
    Ok(Slope {
        theta_deg,
        travel,
        expected: if a > 0.0 { 0.5 * a * t * t } else { 0.0 },
        free: 0.5 * G * th.sin() / (1.0 + i / (m * r * r)) * t * t,
        slip: travel - r * turned,
    })
}

/// The case's section of the report.
pub fn section(opts: &SuiteOptions, _dir: &Path) -> Result<Section, CaseError> {
    let mut checks = Vec::new();
    let mut rows = String::new();
    for theta in SLOPES_DEG {
        let sl = on_slope(theta, MU_R, opts.threads)?;
        let rolls = theta.to_radians().tan() > MU_R;
        let _ = writeln!(
            rows,
            "| {theta} | {:.3} | {} | {:.3e} | {:.3e} | {:.1e} |",
            theta.to_radians().tan(),
            if rolls { "rolls" } else { "rests" },
            sl.travel,
            sl.expected,
            sl.slip
        );
        checks.push(if rolls {
            Check {
                name: format!("rolling resistance μr = {MU_R}: travel on a {theta}° slope"),
                unit: "m".into(),
                measured: sl.travel,
                reference: sl.expected,
                source: "½·g·(sin θ − μr·cos θ)/(1 + I/(mR²))·t²".into(),
                band: Band::Relative(0.02),
                kind: Kind::Analytic,
            }
        } else {
            Check {
                name: format!(
                    "rolling resistance μr = {MU_R}: rest on a {theta}° slope, travel over \
                     the travel without resistance"
                ),
                unit: "-".into(),
                measured: sl.travel / sl.free,
                reference: 0.0,
                source: "at rest while tan θ ≤ μr (a creep below 10⁻³ of free rolling)".into(),
                band: Band::Absolute(1e-3),
                kind: Kind::Analytic,
            }
        });
    }
    let body = format!(
        "A sphere of d = {D} m released on a plane tilted by θ (the structure), friction 1 (no \
         sliding), rolling resistance μr = {MU_R} (torque up to μr·R·Fn against its rolling), \
         gravity {G} m/s², no water, followed for {DURATION} s. It must rest while \
         tan θ ≤ μr and roll above with a = g·(sin θ − μr·cos θ)/1.4.\n\n\
         | θ [deg] | tan θ | | travel [m] | closed form [m] | slip [m] |\n\
         |---|---|---|---|---|---|\n{rows}\n\
         The resistance is a constant torque capped each step at I·|ω|/Δt (the model A of \
         Ai et al. 2011 with a step limit, no rolling spring): below the angle it stops the \
         rolling every step but lets the sphere creep by what one step of friction torque \
         turns it, far below 10⁻³ of free rolling."
    );
    Ok(Section {
        title: CASE.into(),
        body,
        checks,
        plots: Vec::new(),
        wall_s: 0.0,
    })
}
