//! The GPU engine behind the run driver's [`Backend`] interface, so that `run`, `check` and
//! `bench` drive it as they drive the CPU engine.
//!
//! Fields are read back from the device only when an output asks for them, and kept until
//! the next `advance`. Output rows are summed on the host from the per-step structure force
//! log ([`GpuEngine`]). A checkpoint holds the CPU engine's [`EngineState`] (f64 columns, into
//! which the GPU's cell + offset positions and f32 columns convert exactly), so a GPU run can
//! be resumed on either backend; a GPU resume rebuilds the pair list at its first step
//! (carrying the tangential springs over), so it repeats itself bit for bit but is not the
//! bits of the uninterrupted run.
//!
//! With the crushing contact (SPEC §2.4b) the radii and masses change during the run: they
//! are the model's, with those of the particles crushing changed read back (radius 0 for a
//! removed one, which the frames leave out).

use crate::device::Gpu;
use crate::engine::{GpuEngine, GpuEngineError};
use glam::DVec3;
use icedem::model::backend::{add_step, Backend, RowSums, RunSums};
use icedem::model::mesh::TriMesh;
use icedem::model::panels::PanelLayout;
use icedem::model::state::CrushedParticle;
use icedem::model::state::{BondBreak, EngineState, ForceBreakdown, SnapshotError};
use icedem::model::Model;
use std::sync::OnceLock;

/// The GPU backend.
pub struct GpuBackend {
    engine: GpuEngine,
    model: Model,
    radii: Vec<f64>,
    bodies: Vec<u32>,
    mass: Vec<f64>,
    positions: OnceLock<Vec<DVec3>>,
    velocities: OnceLock<Vec<DVec3>>,
    omegas: OnceLock<Vec<DVec3>>,
    /// Radii and masses after crushing (only with the crushing contact).
    crushed_radii: OnceLock<Vec<f64>>,
    crushed_mass: OnceLock<Vec<f64>>,
    failure: Option<String>,
    device: String,
}

impl GpuBackend {
    /// Opens a GPU and loads `model` onto it.
    pub fn new(model: &Model) -> Result<GpuBackend, String> {
        let gpu = Gpu::open().map_err(|e| e.to_string())?;
        let device = format!("GPU: {}", gpu.describe());
        let engine = GpuEngine::new(gpu, model).map_err(|e| {
            let e = e.to_string();
            if e.contains("--backend cpu") {
                e
            } else {
                format!("{e}; run it with --backend cpu")
            }
        })?;
        Ok(GpuBackend {
            engine,
            radii: model.particles.iter().map(|p| p.radius).collect(),
            bodies: model.particles.iter().map(|p| p.body).collect(),
            mass: model.particles.iter().map(|p| p.mass).collect(),
            model: model.clone(),
            positions: OnceLock::new(),
            velocities: OnceLock::new(),
            omegas: OnceLock::new(),
            crushed_radii: OnceLock::new(),
            crushed_mass: OnceLock::new(),
            failure: None,
            device,
        })
    }

    /// The engine (tests, bench).
    pub fn engine(&self) -> &GpuEngine {
        &self.engine
    }

    fn forget_fields(&mut self) {
        self.positions = OnceLock::new();
        self.velocities = OnceLock::new();
        self.omegas = OnceLock::new();
        self.crushed_radii = OnceLock::new();
        self.crushed_mass = OnceLock::new();
    }

    /// A per-particle quantity of the model (`initial`), with crushing's changes (`of` each
    /// crushed particle) read back; the model's without the crushing contact.
    fn after_crushing<'a>(
        &'a self,
        cache: &'a OnceLock<Vec<f64>>,
        initial: &'a [f64],
        of: fn(&CrushedParticle) -> f64,
    ) -> &'a [f64] {
        if self.model.crushing.is_none() {
            return initial;
        }
        cache.get_or_init(|| {
            let mut v = initial.to_vec();
            for c in self.engine.crushed_particles().unwrap_or_default() {
                v[c.particle as usize] = of(&c);
            }
            v
        })
    }

    /// Current masses [kg].
    fn masses(&self) -> &[f64] {
        self.after_crushing(&self.crushed_mass, &self.mass, |c| c.mass)
    }

    fn fail(&mut self, e: impl std::fmt::Display) {
        if self.failure.is_none() {
            self.failure = Some(format!("the GPU backend stopped: {e}"));
        }
    }

    /// The state as the CPU engine holds it.
    fn engine_state(&self) -> Result<EngineState, GpuEngineError> {
        self.engine.engine_state()
    }
}

/// The backend maker for `icedem::run::RunOptions::backend`.
pub fn make(model: &Model, _threads: usize) -> Result<Box<dyn Backend>, String> {
    Ok(Box::new(GpuBackend::new(model)?))
}

impl Backend for GpuBackend {
    fn name(&self) -> &'static str {
        "gpu"
    }
    fn threads(&self) -> usize {
        1
    }
    fn device(&self) -> String {
        self.device.clone()
    }
    fn failure(&self) -> Option<String> {
        self.failure.clone()
    }
    fn advance(
        &mut self,
        n: u64,
        row: &mut RowSums,
        run: &mut RunSums,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> u64 {
        self.forget_fields();
        if self.failure.is_some() {
            return 0;
        }
        let result = self.engine.advance(n, |e, _| {
            let panels = e.take_panel_forces();
            for (k, p) in e.take_probes().iter().enumerate() {
                // One part (a composite of several is refused at load): its load is the
                // total.
                let panel = panels.get(k).map_or(&[][..], |v| v.as_slice());
                add_step(row, run, p, panel, &[p.force]);
            }
            !stop()
        });
        match result {
            Ok(done) => done,
            Err(e) => {
                self.fail(e);
                0
            }
        }
    }
    fn stage_times(&self) -> Vec<(&'static str, std::time::Duration)> {
        self.engine.stage_times()
    }
    fn set_profiling(&mut self, on: bool) {
        self.engine.profile = on;
    }
    fn particle_count(&self) -> usize {
        self.radii.len()
    }
    fn bond_count(&self) -> usize {
        self.engine.bond_intact.len()
    }
    fn intact_bonds(&self) -> usize {
        self.engine.bond_intact.iter().filter(|&&b| b).count()
    }
    fn intact_bond_pairs(&self) -> Vec<[u32; 2]> {
        self.model
            .bonds
            .iter()
            .zip(&self.engine.bond_intact)
            .filter(|(_, &i)| i)
            .map(|(p, _)| *p)
            .collect()
    }
    fn broken_by_mode(&self) -> [u64; icedem::physics::bond::MODES] {
        self.engine.broken_by_mode
    }
    fn crushing(&self) -> icedem::model::backend::CrushingTotals {
        self.engine.crushing()
    }
    fn take_breaks(&mut self) -> Vec<BondBreak> {
        std::mem::take(&mut self.engine.breaks)
    }
    fn time(&self) -> f64 {
        self.engine.step as f64 * self.engine.dt
    }
    fn step(&self) -> u64 {
        self.engine.step
    }
    fn dt(&self) -> f64 {
        self.engine.dt
    }
    fn positions(&self) -> &[DVec3] {
        self.positions
            .get_or_init(|| self.engine.positions().unwrap_or_default())
    }
    fn velocities(&self) -> &[DVec3] {
        self.velocities.get_or_init(|| {
            self.engine
                .read_vectors(&self.engine.state.velocity)
                .unwrap_or_default()
        })
    }
    fn angular_velocities(&self) -> &[DVec3] {
        self.omegas.get_or_init(|| {
            self.engine
                .read_vectors(&self.engine.state.omega)
                .unwrap_or_default()
        })
    }
    fn radii(&self) -> &[f64] {
        self.after_crushing(&self.crushed_radii, &self.radii, |c| c.radius)
    }
    fn broken_bonds(&self) -> &[u32] {
        &self.engine.broken_bonds
    }
    fn bodies(&self) -> &[u32] {
        &self.bodies
    }
    fn mesh(&self) -> &TriMesh {
        &self.model.mesh
    }
    fn panels(&self) -> Option<&PanelLayout> {
        self.model.panels.as_ref()
    }
    fn part_names(&self) -> &[String] {
        &self.model.part_names
    }
    fn structure_displacement(&self) -> DVec3 {
        self.engine.structure_state.displacement
    }
    fn structure_velocity(&self) -> DVec3 {
        self.engine.structure_state.velocity
    }
    fn structure_acceleration(&self) -> DVec3 {
        self.engine.structure_state.acceleration
    }
    fn memory_bytes(&self) -> usize {
        self.engine.device_bytes() as usize
    }
    fn traffic_per_step(&self) -> Option<u64> {
        self.engine.traffic_per_step().ok()
    }
    fn memory_parts(&self) -> Vec<(&'static str, usize)> {
        self.engine
            .memory_parts()
            .into_iter()
            .map(|(what, b)| (what, b as usize))
            .collect()
    }
    fn kinetic_energy(&self) -> f64 {
        self.masses()
            .iter()
            .zip(self.velocities())
            .map(|(m, v)| 0.5 * m * v.length_squared())
            .sum()
    }
    fn total_mass(&self) -> f64 {
        self.masses().iter().sum()
    }
    fn fastest(&self) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (i, v) in self.velocities().iter().enumerate() {
            let s = v.length();
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((i, s));
            }
        }
        best
    }
    fn first_non_finite(&self) -> Option<usize> {
        let (x, v, w) = (
            self.positions(),
            self.velocities(),
            self.angular_velocities(),
        );
        (0..x.len()).find(|&i| !(x[i].is_finite() && v[i].is_finite() && w[i].is_finite()))
    }
    fn force_breakdown(&self, _i: usize) -> Option<ForceBreakdown> {
        // The kernels keep no per-origin sums: the run steps a CPU copy of the state instead.
        None
    }
    fn diagnosis_state(&self) -> Option<(&Model, EngineState)> {
        Some((&self.model, self.engine_state().ok()?))
    }
    fn set_external_force(&mut self, _i: usize, _force: DVec3) {
        // Virtual tests (calibrate) run on the CPU backend only; see `make`.
        self.fail("external loads (virtual tests) run on the CPU backend");
    }
    fn set_local_damping(&mut self, alpha: f64) {
        self.engine.set_local_damping(alpha);
    }
    fn write_state(&mut self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let s = self
            .engine_state()
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        postcard::to_io(&s, w)
            .map(|_| ())
            .map_err(|e| std::io::Error::other(format!("encoding the engine state: {e}")))
    }
    fn restore_state(&mut self, s: EngineState) -> Result<(), SnapshotError> {
        self.forget_fields();
        self.engine.restore_state(&s)
    }
}
