//! The backend interface (DESIGN.md "Backends behind one trait"): load a model, advance n
//! steps while keeping the sums the outputs need, read the fields an output needs, save and
//! restore the state. The run driver, the virtual tests, `check`'s estimate and `bench` drive
//! a `dyn Backend`; the CPU engine (`engine::Simulation`) is the reference implementation.
//!
//! A backend on a device keeps the sums on the device and reads fields back only when an
//! output asks for them (at output rows and frames), so the interface hands sums, not a
//! callback per step.

use super::mesh::TriMesh;
use super::state::{BondBreak, EngineState, ForceBreakdown, SnapshotError, StepProbe};
use super::Model;
use crate::model::panels::PanelLayout;
use crate::physics::bond::MODES;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Sums over the steps of the current output interval, added in step order (the driver
/// resets them at every row).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RowSums {
    /// Σ ice force on the structure [N].
    pub force: DVec3,
    /// Σ its moment [N·m].
    pub moment: DVec3,
    /// Σ force on each panel [N] (one per panel).
    pub panels: Vec<DVec3>,
    /// Σ force on each part of the structure [N] (one per part).
    pub parts: Vec<DVec3>,
    /// Σ ice force carried by contacts held at the crushing limit [N] (SPEC §2.4b).
    pub crushing_force: DVec3,
    /// Σ contacts held at the crushing limit [-].
    pub crushing_contacts: u64,
    /// Steps summed [-].
    pub steps: u64,
}

/// Sums over every step of the run, for the summary.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunSums {
    /// Σ Fx [N].
    pub sum_fx: f64,
    /// Σ Fz [N].
    pub sum_fz: f64,
    /// Fx of the step of largest |Fx|, with its sign [N] ([`larger_magnitude`]).
    pub peak_fx: Option<f64>,
    /// Σ Fx carried by contacts held at the crushing limit [N].
    pub sum_crushing_fx: f64,
    /// Steps summed [-].
    pub steps: u64,
}

impl RowSums {
    /// Empty sums for `panels` panels and `parts` parts.
    pub fn new(panels: usize, parts: usize) -> Self {
        RowSums {
            panels: vec![DVec3::ZERO; panels],
            parts: vec![DVec3::ZERO; parts],
            ..RowSums::default()
        }
    }
}

/// Adds one step's probe, with its force on each panel and on each part [N], to both sums.
#[inline]
pub fn add_step(
    row: &mut RowSums,
    run: &mut RunSums,
    p: &StepProbe,
    panel_forces: &[DVec3],
    part_forces: &[DVec3],
) {
    row.force += p.force;
    row.moment += p.moment;
    row.crushing_force += p.crushing_force;
    row.crushing_contacts += p.crushing_contacts as u64;
    row.steps += 1;
    for (a, f) in row.panels.iter_mut().zip(panel_forces) {
        *a += *f;
    }
    for (a, f) in row.parts.iter_mut().zip(part_forces) {
        *a += *f;
    }
    run.sum_fx += p.force.x;
    run.sum_fz += p.force.z;
    run.sum_crushing_fx += p.crushing_force.x;
    run.steps += 1;
    run.peak_fx = Some(
        run.peak_fx
            .map_or(p.force.x, |m| larger_magnitude(m, p.force.x)),
    );
}

/// Of a peak so far and a new value, the one of larger magnitude, with its sign: a peak of a
/// load that points either way (Fz on a cone reaches −65 kN while its largest positive value
/// is 3 N) is its largest magnitude, not its largest value. A tie, or a NaN `v`, keeps `peak`.
#[inline]
pub fn larger_magnitude(peak: f64, v: f64) -> f64 {
    if v.abs() > peak.abs() || peak.is_nan() {
        v
    } else {
        peak
    }
}

/// What crushing at the structure removed so far (SPEC §2.4b).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CrushingTotals {
    /// Sphere volume the wall crushed away [m³] (the crushing work is pc times this).
    pub volume: f64,
    /// Sphere volume removed particles took with them [m³].
    pub removed_volume: f64,
    /// Particles removed [-].
    pub removed: u64,
}

/// A simulation engine behind the run driver.
pub trait Backend: Send {
    /// The backend's name (`cpu`).
    fn name(&self) -> &'static str;
    /// Worker threads [-].
    fn threads(&self) -> usize;
    /// What the backend runs on, for the terminal and the summary: `CPU, 2 threads`,
    /// `GPU: NVIDIA H100 (Vulkan)`.
    fn device(&self) -> String {
        let n = self.threads();
        format!("CPU, {n} thread{}", if n == 1 { "" } else { "s" })
    }
    /// Why the backend can step no further (a device error), once [`Backend::advance`]
    /// returned fewer steps than asked for that reason; `None` while it can go on.
    fn failure(&self) -> Option<String> {
        None
    }
    /// Advances up to `n` steps, adding each step to `row` and `run`; stops early when
    /// `stop()` turns true after a step. Returns the steps taken [-].
    fn advance(
        &mut self,
        n: u64,
        row: &mut RowSums,
        run: &mut RunSums,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> u64;

    /// Advances `n` steps, keeping no sums (`check`'s sample, `bench`).
    fn advance_plain(&mut self, n: u64) {
        let panels = self.panels().map_or(0, |p| p.count());
        let parts = self.part_names().len();
        self.advance(
            n,
            &mut RowSums::new(panels, parts),
            &mut RunSums::default(),
            &|| false,
        );
    }
    /// Times each stage on its own from now on where the backend cannot otherwise
    /// (a device that runs a whole batch as one submission); slower. `bench` uses it.
    fn set_profiling(&mut self, _on: bool) {}
    /// Wall time spent per stage so far, by stage name (the `bench` columns).
    fn stage_times(&self) -> Vec<(&'static str, std::time::Duration)>;

    /// Particles [-].
    fn particle_count(&self) -> usize;
    /// Bonds at the start [-].
    fn bond_count(&self) -> usize;
    /// Intact bonds [-].
    fn intact_bonds(&self) -> usize;
    /// The particle pairs of the intact bonds.
    fn intact_bond_pairs(&self) -> Vec<[u32; 2]>;
    /// Breaks so far by mode (tension, shear, compression, crushing) [-].
    fn broken_by_mode(&self) -> [u64; MODES];
    /// What crushing at the structure removed so far (SPEC §2.4b).
    fn crushing(&self) -> CrushingTotals;
    /// Breaks so far [-].
    fn broken_total(&self) -> u64 {
        self.broken_by_mode().iter().sum()
    }
    /// Bond failures since the last call.
    fn take_breaks(&mut self) -> Vec<BondBreak>;
    /// Simulated time [s].
    fn time(&self) -> f64;
    /// Steps taken [-].
    fn step(&self) -> u64;
    /// Time step [s].
    fn dt(&self) -> f64;

    /// Particle centres [m].
    fn positions(&self) -> &[DVec3];
    /// Velocities [m/s].
    fn velocities(&self) -> &[DVec3];
    /// Angular velocities [rad/s].
    fn angular_velocities(&self) -> &[DVec3];
    /// Radii [m].
    fn radii(&self) -> &[f64];
    /// Broken bonds per particle [-].
    fn broken_bonds(&self) -> &[u32];
    /// Ice body per particle [-].
    fn bodies(&self) -> &[u32];

    /// The structure mesh.
    fn mesh(&self) -> &TriMesh;
    /// The panel layout, if any.
    fn panels(&self) -> Option<&PanelLayout>;
    /// Names of the structure's parts, whose loads the row sums keep one by one.
    fn part_names(&self) -> &[String];
    /// Structure displacement [m].
    fn structure_displacement(&self) -> DVec3;
    /// Structure velocity [m/s].
    fn structure_velocity(&self) -> DVec3;
    /// Structure acceleration [m/s²].
    fn structure_acceleration(&self) -> DVec3;

    /// State memory [bytes].
    fn memory_bytes(&self) -> usize;
    /// The bytes a step must move at least, where the backend can say (a device: see
    /// `icedem_gpu::GpuEngine::traffic_per_step`) [bytes].
    fn traffic_per_step(&self) -> Option<u64> {
        None
    }
    /// Where the state memory goes, by part [bytes] (a device's buffers; empty where the
    /// backend gives no split).
    fn memory_parts(&self) -> Vec<(&'static str, usize)> {
        Vec::new()
    }
    /// Kinetic energy [J].
    fn kinetic_energy(&self) -> f64;
    /// Total particle mass [kg].
    fn total_mass(&self) -> f64;
    /// The fastest particle and its speed [m/s].
    fn fastest(&self) -> Option<(usize, f64)>;
    /// The first particle with a non-finite state.
    fn first_non_finite(&self) -> Option<usize>;
    /// The forces on particle `i` by origin in the last step [N]; `None` where the backend
    /// does not split them (the GPU backend): the run then steps a CPU copy of
    /// [`Backend::diagnosis_state`].
    fn force_breakdown(&self, i: usize) -> Option<ForceBreakdown>;
    /// The model and the current state, for a blow-up's diagnosis on the CPU engine where
    /// [`Backend::force_breakdown`] gives none.
    fn diagnosis_state(&self) -> Option<(&Model, EngineState)> {
        None
    }

    /// Applies a constant external force [N] to particle `i` (virtual tests).
    fn set_external_force(&mut self, i: usize, force: DVec3);
    /// Cundall local damping α [-] (virtual tests).
    fn set_local_damping(&mut self, alpha: f64);

    /// Writes the state in the checkpoint encoding of [`EngineState`].
    fn write_state(&mut self, w: &mut dyn std::io::Write) -> std::io::Result<()>;
    /// Puts a saved state back.
    fn restore_state(&mut self, s: EngineState) -> Result<(), SnapshotError>;
}

/// Makes the backend of a model on a number of threads (0: all cores); the CLI passes the
/// GPU backend's maker this way (the GPU crate builds on this one, not the reverse).
pub type BackendMaker = fn(&Model, usize) -> Result<Box<dyn Backend>, String>;

#[cfg(test)]
mod tests {
    // Rule: the run's instantaneous Fx peak is the largest magnitude with its sign.
    use super::*;

    #[test]
    fn the_instant_peak_keeps_the_sign_of_the_largest_magnitude() {
        assert_eq!(larger_magnitude(3.0, -65.0), -65.0);
        assert_eq!(larger_magnitude(-65.0, 3.0), -65.0);
        assert_eq!(larger_magnitude(5.0, -5.0), 5.0, "a tie keeps the peak");
        assert_eq!(larger_magnitude(5.0, f64::NAN), 5.0);
        let (mut row, mut run) = (RowSums::new(0, 0), RunSums::default());
        for fx in [2.0, -90e3, 40e3] {
            let p = StepProbe {
                force: DVec3::new(fx, 0.0, 0.0),
                ..StepProbe::default()
            };
            add_step(&mut row, &mut run, &p, &[], &[]);
        }
        assert_eq!(run.peak_fx, Some(-90e3));
    }
}
