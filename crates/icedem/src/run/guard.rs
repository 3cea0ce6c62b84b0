//! Blow-up diagnosis (SPEC §8): after every output row the driver asks the guard whether the
//! state is still physical — finite, no particle faster than any ice moves, inside the
//! domain, no jump of the kinetic energy by orders of magnitude — and, when it is not, which
//! particle went first, where, which force drove it and what to change.

use crate::engine::Simulation;
use crate::model::backend::Backend;
use crate::model::state::ForceBreakdown;
use crate::scenario::validate::DOMAIN_LIMIT;
use serde::{Deserialize, Serialize};

/// A speed no ice particle reaches in a physical run [m/s]: ice drifts and structures move at
/// a few m/s, and pieces thrown off a breaking sheet stay below about 10 m/s.
pub const MAX_PLAUSIBLE_SPEED: f64 = 100.0;
/// Growth of the kinetic energy within one output interval taken as a blow-up [-] (a speed
/// growing about 30-fold).
pub const ENERGY_JUMP: f64 = 1e3;

/// The guard's reference figures (saved in checkpoints, so a resumed run judges alike).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guard {
    /// Fastest speed taken as physical [m/s].
    speed_limit: f64,
    /// Kinetic energy below which no jump is reported: all ice at 1 m/s [J].
    energy_floor: f64,
    /// Kinetic energy at the previous row [J].
    energy_prev: f64,
}

impl Guard {
    /// A guard for a simulation at its start: the speed limit is [`MAX_PLAUSIBLE_SPEED`], or
    /// ten times the fastest initial speed where that is larger.
    pub fn new(sim: &dyn Backend) -> Self {
        let v0 = sim.fastest().map_or(0.0, |(_, v)| v);
        Guard {
            speed_limit: MAX_PLAUSIBLE_SPEED.max(10.0 * v0),
            energy_floor: 0.5 * sim.total_mass(),
            energy_prev: sim.kinetic_energy(),
        }
    }

    /// `None` while the state is physical; else the diagnosis.
    pub fn check(&mut self, sim: &dyn Backend) -> Option<String> {
        if let Some(i) = sim.first_non_finite() {
            return Some(diagnosis(sim, i, "its state is no longer finite"));
        }
        if let Some((i, v)) = sim.fastest() {
            if v > self.speed_limit {
                let what = format!(
                    "it moves at {v:.3e} m/s, faster than any ice ({:.0} m/s)",
                    self.speed_limit
                );
                return Some(diagnosis(sim, i, &what));
            }
        }
        if let Some(i) = sim
            .positions()
            .iter()
            .position(|x| x.abs().max_element() > DOMAIN_LIMIT)
        {
            let what = format!("it left the domain |x|, |y|, |z| ≤ {DOMAIN_LIMIT:.0e} m");
            return Some(diagnosis(sim, i, &what));
        }
        let energy = sim.kinetic_energy();
        let before = self.energy_prev.max(self.energy_floor);
        self.energy_prev = energy;
        if energy > ENERGY_JUMP * before {
            let i = sim.fastest().map_or(0, |(i, _)| i);
            let what = format!(
                "the kinetic energy grew from {before:.3e} J to {energy:.3e} J within one output interval; it is the fastest particle"
            );
            return Some(diagnosis(sim, i, &what));
        }
        None
    }
}

/// The forces on particle `i` by origin [N]: the backend's own, or, where it splits none
/// (the GPU backend), those of one step of the CPU engine from its state.
fn force_breakdown(sim: &dyn Backend, i: usize) -> ForceBreakdown {
    sim.force_breakdown(i)
        .or_else(|| {
            let (model, state) = sim.diagnosis_state()?;
            let mut cpu = Simulation::new(model, 1).ok()?;
            cpu.restore_state(state).ok()?;
            cpu.step_once();
            Some(cpu.force_breakdown(i))
        })
        .unwrap_or_default()
}

/// The diagnosis of particle `i`: where it is, the forces on it and what to change.
fn diagnosis(sim: &dyn Backend, i: usize, what: &str) -> String {
    let x = sim.positions()[i];
    let v = sim.velocities()[i];
    let forces = force_breakdown(sim, i).named();
    // The largest force; a non-finite one counts as the largest.
    let size = |f: glam::DVec3| {
        let l = f.length();
        if l.is_finite() {
            l
        } else {
            f64::INFINITY
        }
    };
    let (kind, _) = forces
        .iter()
        .copied()
        .fold(("contact", -1.0), |best, (name, f)| {
            if size(f) > best.1 {
                (name, size(f))
            } else {
                best
            }
        });
    let list: Vec<String> = forces
        .iter()
        .map(|(name, f)| format!("{name} {:.3e} N", f.length()))
        .collect();
    let advice = match kind {
        "bond" | "contact" => format!(
            "reduce run.time_step (now {:.3e} s) or raise run.time_step_divisor, or lower the element stiffness (element.youngs_modulus); check that no particles overlap at the start",
            sim.dt()
        ),
        "structure" => format!(
            "reduce run.time_step (now {:.3e} s), or check that the ice does not start inside or against the structure",
            sim.dt()
        ),
        "water" => format!(
            "check the water and wave parameters (drag, added mass, wave height) and run.time_step (now {:.3e} s)",
            sim.dt()
        ),
        _ => "check the far-edge boundary of the ice (its springs and ramp_time)".to_string(),
    };
    format!(
        "the simulation became unstable at t = {:.6} s (step {}): particle {i} (ice body {}) — {what}. It is at ({:.4e}, {:.4e}, {:.4e}) m with velocity ({:.3e}, {:.3e}, {:.3e}) m/s; the largest force on it is the {kind} force ({}). What to change: {advice}",
        sim.time(),
        sim.step(),
        sim.bodies()[i],
        x.x,
        x.y,
        x.z,
        v.x,
        v.y,
        v.z,
        list.join(", ")
    )
}

#[cfg(test)]
mod tests {
    // Rule: the guard passes a physical state and names the particle, place and force of a blow-up.
    use super::*;
    use crate::engine::Simulation;
    use glam::DVec3;

    fn sim() -> Simulation {
        let s = crate::calibrate::default_scenario().unwrap();
        let model = crate::assemble::build(&s).unwrap();
        let mut sim = Simulation::new(&model, 1).unwrap();
        sim.run(10, |_, _| {});
        sim
    }

    #[test]
    fn a_physical_state_passes() {
        let mut sim = sim();
        let mut g = Guard::new(&sim);
        sim.run(10, |_, _| {});
        assert_eq!(g.check(&sim), None);
    }

    #[test]
    fn a_fast_particle_is_named_with_its_forces_and_advice() {
        let mut sim = sim();
        let mut g = Guard::new(&sim);
        sim.velocity[57] = DVec3::new(3.0e4, 0.0, 0.0);
        let d = g.check(&sim).unwrap();
        assert!(
            d.contains("particle 57") && d.contains("moves at 3.000e4 m/s"),
            "{d}"
        );
        // Set by hand, the speed has no force behind it but the drag it now meets.
        assert!(
            d.contains("the largest force on it is the water force"),
            "{d}"
        );
        assert!(
            d.contains("bond 6.") && d.contains("What to change: check the water"),
            "{d}"
        );
    }

    #[test]
    fn a_non_finite_state_is_found_first() {
        let mut sim = sim();
        let mut g = Guard::new(&sim);
        sim.velocity[900] = DVec3::new(5.0e3, 0.0, 0.0);
        sim.position[12].z = f64::NAN;
        let d = g.check(&sim).unwrap();
        assert!(
            d.contains("particle 12") && d.contains("no longer finite"),
            "{d}"
        );
    }

    #[test]
    fn an_energy_jump_is_reported() {
        let mut sim = sim();
        let mut g = Guard::new(&sim);
        // Every particle at 60 m/s: under the speed limit, but 3,600 times the energy floor.
        for v in sim.velocity.iter_mut() {
            *v = DVec3::new(0.0, 60.0, 0.0);
        }
        let d = g.check(&sim).unwrap();
        assert!(d.contains("kinetic energy grew"), "{d}");
    }

    #[test]
    fn leaving_the_domain_is_reported() {
        let mut sim = sim();
        let mut g = Guard::new(&sim);
        sim.position[3].x = 2.0 * DOMAIN_LIMIT;
        let d = g.check(&sim).unwrap();
        assert!(
            d.contains("particle 3") && d.contains("left the domain"),
            "{d}"
        );
    }
}
