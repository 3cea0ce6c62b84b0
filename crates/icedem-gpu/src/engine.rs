//! The GPU engine: a model on the device and the stages of a step recorded in order
//! (`neighbors` → `contacts` → `bonds` → `structure` → `integrate`), many steps per
//! submission, with nothing read back between steps. The host reads the step's structure
//! force log, the break log and the status at the end of each batch, and the particle
//! fields only when an output asks for them.
//!
//! Sums of the output rows are made on the host in f64 from the per-step force log, in step
//! order, by the same `add_step` the CPU uses; so are the crushing totals (SPEC §2.4b: the
//! volume crushed away, the volume and number of particles removed), from the same log.

pub(crate) mod layouts;
mod restore;
mod setup;

use crate::device::{Gpu, GpuError};
use crate::kernel::{self, Kernel};
use crate::physics::bond::failure_mode;
use crate::physics::crushing::GpuCrushingParams;
use crate::physics::water::GpuWaterLaw;
use crate::position;
use crate::stages::neighbors::{initial_capacity, Neighbors};
use crate::stages::panels::PanelStage;
use crate::stages::structure::{GpuStructurePart, StructureStage, NO_FEATURE, WALL_SLOTS};
use crate::state::{status, DeviceState, BREAK_MODE_BITS};
use glam::DVec3;
use icedem::model::backend::CrushingTotals;
use icedem::model::state::CrushedParticle;
use icedem::model::state::{bond_classes, BondBreak};
use icedem::model::state::{EngineState, StepProbe};
use icedem::model::{Model, StructureMotion};
use icedem::physics::bond::BondState;
use icedem::physics::bond::MODES;
use layouts::{BreakEntry, IntegrateParams, MotionState};
use setup::{
    refuse_unsupported, structure_stage, BondsSetup, ContactsSetup, IntegrateSetup, MotionSetup,
};
use std::time::{Duration, Instant};

/// The stages of a step, in order (the `bench` columns; DESIGN.md's vocabulary).
pub const STAGES: [&str; 5] = ["neighbors", "contacts", "bonds", "structure", "integrate"];

/// Break log entries per batch at most [-]; a batch with more breaks is read from the
/// bonds' break codes instead.
const LOG_CAPACITY: u32 = 1 << 16;

/// Steps recorded per submission at most [-]. The host reads the logs after each batch, so
/// this bounds the logs and how late a stop request is seen.
pub const BATCH: u32 = 64;

const CONTACTS_WGSL: &str = include_str!("stages/contacts.wgsl");
pub(crate) const BONDS_WGSL: &str = include_str!("stages/bonds.wgsl");
pub(crate) const INTEGRATE_WGSL: &str = include_str!("stages/integrate.wgsl");
const MOTION_WGSL: &str = include_str!("stages/motion.wgsl");

/// Every kernel source of the backend, by label: what [`crate::shader`]'s tests compose
/// and validate without a device.
#[cfg(test)]
pub(crate) fn kernel_sources() -> [(&'static str, &'static str); 8] {
    use crate::stages::{neighbors, panels, scan, structure};
    [
        ("contacts", CONTACTS_WGSL),
        ("bonds", BONDS_WGSL),
        ("integrate", INTEGRATE_WGSL),
        ("motion", MOTION_WGSL),
        ("neighbors", neighbors::WGSL),
        ("panels", panels::WGSL),
        ("scan", scan::WGSL),
        ("structure", structure::WGSL),
    ]
}

/// A model on the GPU.
pub struct GpuEngine {
    /// The device.
    pub gpu: Gpu,
    /// The state columns.
    pub state: DeviceState,
    neighbors: Neighbors,
    contacts: (Kernel, wgpu::BindGroup),
    bonds: (Kernel, wgpu::BindGroup),
    integrate: (Kernel, wgpu::BindGroup),
    end_step: (Kernel, wgpu::BindGroup),
    log_step: (Kernel, wgpu::BindGroup),
    /// The structure stage (its entry list).
    pub structure: StructureStage,
    panels: Option<PanelStage>,
    /// Force on each panel in each step of the last submission [N] (taken with the probes).
    panel_log: Vec<Vec<DVec3>>,
    motion: (Kernel, wgpu::BindGroup),
    motion_state: wgpu::Buffer,
    moving: bool,
    /// The structure's state after the last submission (displacement, velocity, half-step
    /// velocity, acceleration) [m], [m/s], [m/s²].
    pub structure_state: icedem::physics::structure_dynamics::StructureState,
    force_log: wgpu::Buffer,
    probes: Vec<StepProbe>,
    wall: Duration,
    /// Profile the stages: each in its own submission, waited for (slow; `bench`).
    pub profile: bool,
    stage_wall: [Duration; 5],
    integrate_params: wgpu::Buffer,
    water_law: wgpu::Buffer,
    break_log: wgpu::Buffer,
    log_capacity: u32,
    water: icedem::physics::water::WaterLaw,
    local_damping: f64,
    /// Time step Δt [s].
    pub dt: f64,
    /// Steps taken [-].
    pub step: u64,
    bond_pair: Vec<[u32; 2]>,
    /// Intact flags of the bonds, as the host last read them.
    pub bond_intact: Vec<bool>,
    /// Broken bonds per particle [-].
    pub broken_bonds: Vec<u32>,
    /// Breaks by mode (tension, shear, compression, crushing) [-].
    pub broken_by_mode: [u64; MODES],
    /// Breaks not yet taken.
    pub breaks: Vec<BondBreak>,
    held: Vec<wgpu::Buffer>,
    contact_law: wgpu::Buffer,
    anchors: wgpu::Buffer,
    r_max: f64,
    structure_reference: DVec3,
    /// Pair-list enlargements so far [-].
    pub enlargements: u32,
    /// Enlargements of the structure's entry list so far [-].
    pub entry_enlargements: u32,
    /// The crushing law on the device (`on` = 0 without).
    crushing: GpuCrushingParams,
    /// Crushing pressure pc [Pa] as the CPU holds it (infinite without crushing).
    crushing_pressure: f64,
    /// What crushing removed so far, summed in f64 from the force log.
    totals: CrushingTotals,
}

/// Why the GPU engine stopped.
#[derive(Debug, thiserror::Error)]
pub enum GpuEngineError {
    /// The device failed.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The model does not fit the GPU engine.
    #[error("{0}")]
    Model(String),
    /// The model needs more steps than the break codes can count.
    #[error("{0} steps exceed the GPU backend's 2^29")]
    TooManySteps(u64),
    /// A composite structure of several parts: the GPU sums the structure load over all
    /// triangles at once and has no per-part loads.
    #[error("the structure is a composite of {} parts ({}): the GPU backend computes the total ice load only, not the loads per part that ice_force_parts.csv reports; run it with --backend cpu", .0.len(), .0.join(", "))]
    SeveralParts(Vec<String>),
    /// The crushing contact at the structure (SPEC §2.4b) with a pressure–area law (the
    /// exponent): its pressure follows the width in contact of each step's held contacts,
    /// which the GPU does not track; a constant crushing pressure runs on the GPU.
    #[error("the scenario's crushing contact at the structure follows a pressure–area law ([element] pressure_area_exponent = {0}): the GPU backend computes a constant crushing pressure only; run it with --backend cpu, or set pressure_area_exponent = 0")]
    Crushing(f64),
}

impl GpuEngine {
    /// Loads `model` onto `gpu`.
    pub fn new(gpu: Gpu, model: &Model) -> Result<GpuEngine, GpuEngineError> {
        let capacity = initial_capacity(model.particles.len() as u32);
        Self::with_pair_capacity(gpu, model, capacity)
    }

    /// Loads `model` onto `gpu` with room for `capacity` contact pairs to start with (it
    /// grows as needed; tests start it small to exercise that).
    pub fn with_pair_capacity(
        gpu: Gpu,
        model: &Model,
        capacity: u32,
    ) -> Result<GpuEngine, GpuEngineError> {
        Self::with_capacities(gpu, model, capacity, None)
    }

    /// Loads `model` onto `gpu` with room for `capacity` contact pairs and `entries`
    /// structure-contact entries to start with (both grow as needed; `None`: twice the
    /// particles near the structure at the start, at least 1,024).
    ///
    /// Each stage's buffers and kernels are built by its own function (`engine/setup.rs`),
    /// called in the order a step runs the stages, so what a stage binds is read in one
    /// place and this function only wires the stages into the engine.
    pub fn with_capacities(
        gpu: Gpu,
        model: &Model,
        capacity: u32,
        entries: Option<u32>,
    ) -> Result<GpuEngine, GpuEngineError> {
        let crushing = refuse_unsupported(model)?;
        let (class_of, classes) = bond_classes(model);
        let state = DeviceState::new(&gpu, model, &class_of)?;
        let p = &model.particles;
        let r_max = p.iter().map(|q| q.radius).fold(0.0, f64::max);
        let neighbors = Neighbors::new(&gpu, &state, r_max, capacity.max(1))?;
        let contacts = ContactsSetup::new(&gpu, model, &state, &neighbors);
        let bonds = BondsSetup::new(&gpu, model, &state, &classes)?;
        let structure = structure_stage(&gpu, model, &state, r_max, entries, crushing)?;
        let panels = PanelStage::new(&gpu, &structure, &state.status, BATCH)?;
        let motion = MotionSetup::new(&gpu, model, &state, &structure)?;
        let integrate = IntegrateSetup::new(&gpu, model, &state, &neighbors, &structure, crushing)?;
        Ok(GpuEngine {
            state,
            neighbors,
            contacts: contacts.kernel,
            bonds: bonds.kernel,
            integrate: integrate.integrate,
            end_step: integrate.end_step,
            log_step: integrate.log_step,
            structure,
            panels,
            panel_log: Vec::new(),
            motion: motion.kernel,
            motion_state: motion.state,
            moving: motion.moving,
            structure_state: icedem::physics::structure_dynamics::StructureState {
                velocity: towed_velocity(&model.motion),
                ..Default::default()
            },
            force_log: integrate.force_log,
            probes: Vec::new(),
            wall: Duration::ZERO,
            profile: false,
            stage_wall: [Duration::ZERO; 5],
            integrate_params: integrate.params,
            water_law: integrate.water_law,
            break_log: bonds.break_log,
            log_capacity: bonds.log_capacity,
            water: model.water,
            local_damping: 0.0,
            dt: model.dt,
            step: 0,
            bond_pair: model.bonds.clone(),
            bond_intact: vec![true; model.bonds.len()],
            broken_bonds: vec![0; p.len()],
            broken_by_mode: [0; MODES],
            breaks: Vec::new(),
            held: bonds.held.into_iter().chain([motion.params]).collect(),
            contact_law: contacts.law,
            anchors: integrate.anchors,
            r_max,
            structure_reference: model.structure_reference,
            enlargements: 0,
            entry_enlargements: 0,
            crushing,
            crushing_pressure: model
                .crushing
                .map_or(f64::INFINITY, |k| k.law.pressure(k.thickness * 2.0 * r_max)),
            totals: CrushingTotals::default(),
            gpu,
        })
        .and_then(|e: GpuEngine| {
            // Out of memory while the model was uploaded, a shader the driver refused.
            e.gpu.check()?;
            Ok(e)
        })
    }

    /// Advances `steps` steps (in batches of at most [`BATCH`]), calling `after_batch` with
    /// the steps of each batch; stops early when it returns false.
    pub fn advance(
        &mut self,
        steps: u64,
        mut after_batch: impl FnMut(&mut Self, u32) -> bool,
    ) -> Result<u64, GpuEngineError> {
        let mut done = 0;
        while done < steps {
            let batch = (steps - done).min(BATCH as u64) as u32;
            self.run_batch(batch)?;
            done += batch as u64;
            if !after_batch(self, batch) {
                break;
            }
        }
        Ok(done)
    }

    /// Takes `batch` steps: submissions of the steps left until all are done (a submission
    /// stops short when the pair list must be enlarged).
    fn run_batch(&mut self, batch: u32) -> Result<(), GpuEngineError> {
        let t0 = Instant::now();
        let mut left = batch;
        while left > 0 {
            left -= self.submit_steps(left)?;
        }
        self.wall += t0.elapsed();
        Ok(())
    }

    /// Records and submits `steps` steps, then reads the logs and the status. Returns the
    /// steps taken: all of them, or those before a pair-list build that overflowed the list;
    /// then the list is enlarged and the last good one put back, so the step is taken
    /// again from the state it stopped at (every stage waited, unchanged).
    fn submit_steps(&mut self, steps: u32) -> Result<u32, GpuEngineError> {
        let g = &self.gpu;
        g.queue.write_buffer(
            &self.integrate_params,
            0,
            bytemuck::bytes_of(&IntegrateParams {
                n: self.state.n,
                base_step: self.step as u32,
                dt: self.dt as f32,
                l: self.state.l as f32,
                local_damping: self.local_damping as f32,
                crushing: self.crushing.on,
                pad: [0.0; 2],
            }),
        );
        g.queue.write_buffer(
            &self.water_law,
            0,
            bytemuck::bytes_of(&GpuWaterLaw::at(&self.water, self.step as f64 * self.dt)),
        );
        if let Some(p) = &mut self.panels {
            p.set_base_step(&self.gpu, self.step as u32);
        }
        let g = &self.gpu;
        if self.profile {
            self.profile_batch(steps)?;
        } else {
            let mut enc = g.device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("steps"),
                    timestamp_writes: None,
                });
                for _ in 0..steps {
                    for stage in 0..STAGES.len() {
                        self.record_stage(stage, &mut pass);
                    }
                }
            }
            g.queue.submit([enc.finish()]);
        }
        let g = &self.gpu;
        let words = kernel::read::<u32>(g, &self.state.status, status::WORDS)?;
        g.check()?;
        let done = (words[status::STEP] as u64 - self.step) as u32;
        let log = kernel::read::<GpuStructurePart>(g, &self.force_log, done as usize)?;
        let v3 = |v: [f32; 4]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        self.probes.extend(log.iter().map(|p| StepProbe {
            force: v3(p.force),
            moment: v3(p.moment),
            structure_contacts: p.count[0],
            breaks: 0,
            crushing_force: v3(p.crushing),
            crushing_contacts: p.count[3],
        }));
        // Step by step in f64, as the CPU adds each particle's share to its totals.
        for p in &log {
            self.totals.volume += p.crushing[3] as f64;
            self.totals.removed_volume += p.removed_volume as f64;
            self.totals.removed += p.removed as u64;
        }
        if self.moving {
            let m = kernel::read::<MotionState>(g, &self.motion_state, 1)?;
            let m = m[0];
            self.structure_state = icedem::physics::structure_dynamics::StructureState {
                displacement: v3(m.displacement),
                velocity: v3(m.velocity),
                velocity_half: v3(m.velocity_half),
                acceleration: v3(m.acceleration),
            };
        }
        if let Some(p) = &self.panels {
            self.panel_log
                .extend(p.read_log(g, done)?.into_iter().map(|f| f.panels));
        }
        let logged = words[status::BREAKS];
        if logged > self.log_capacity {
            self.scan_breaks()?;
        } else if logged > 0 {
            self.read_breaks(logged)?;
        }
        // The log starts again empty with the next submission.
        self.write_word(status::BREAKS, 0);
        self.step += done as u64;
        let pairs = words[status::PAIRS];
        if words[status::OVERFLOW] != 0 {
            // The pair list's build, or the structure's entry list's after it, overflowed.
            match self.structure.overflowed(&self.gpu)? {
                Some(needed) => self.enlarge_entries(needed)?,
                None => self.enlarge(pairs, true)?,
            }
        } else if pairs > self.neighbors.capacity / 4 * 3 {
            // Room for a third more pairs before the next read of the status; past that, the
            // build that overflows is taken again with a larger list.
            self.enlarge(pairs, false)?;
        }
        Ok(done)
    }

    /// Sets one status word.
    fn write_word(&self, word: usize, value: u32) {
        self.gpu.queue.write_buffer(
            &self.state.status,
            (word * 4) as u64,
            bytemuck::bytes_of(&value),
        );
    }

    /// Replaces the pair list by one of twice `pairs` entries (at least 1.5 times the
    /// present capacity; a list half full holds rubble's pairs at 160 bytes each), holding
    /// the last good list: the one saved at the start of the
    /// build that overflowed (`overflowed`), else the current one; the next step rebuilds
    /// from it, carrying the springs over.
    fn enlarge(&mut self, pairs: u32, overflowed: bool) -> Result<(), GpuError> {
        let old = &self.neighbors;
        let capacity = pairs
            .saturating_mul(2)
            .max(old.capacity.saturating_add(old.capacity / 2));
        let new = Neighbors::new(&self.gpu, &self.state, self.r_max, capacity)?;
        let n = self.state.n as u64;
        let cap = old.capacity as u64;
        let (start, j, spring) = if overflowed {
            (&old.old_start, &old.old_j, &old.old_spring)
        } else {
            (&old.pair_start, &old.pair_j, &old.pair_spring)
        };
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(start, 0, &new.pair_start, 0, 4 * (n + 1));
        enc.copy_buffer_to_buffer(j, 0, &new.pair_j, 0, 4 * cap);
        enc.copy_buffer_to_buffer(spring, 0, &new.pair_spring, 0, 16 * cap);
        self.gpu.queue.submit([enc.finish()]);
        self.neighbors = new;
        self.contacts.1 = contacts_group(
            &self.gpu,
            &self.contacts.0,
            &self.contact_law,
            &self.state,
            &self.neighbors,
        );
        self.rebind_integrate();
        self.write_word(status::OVERFLOW, 0);
        self.write_word(status::REBUILD, 1);
        self.enlargements += 1;
        Ok(())
    }

    /// Replaces the structure's entry list by one of twice the `needed` entries (at least
    /// twice the present capacity), holding the one saved at the start of the build that
    /// overflowed; the next step builds it again.
    fn enlarge_entries(&mut self, needed: u32) -> Result<(), GpuError> {
        self.structure.enlarge(&self.gpu, needed)?;
        self.rebind_entries()?;
        self.write_word(status::OVERFLOW, 0);
        self.entry_enlargements += 1;
        Ok(())
    }

    /// Binds the integration kernel again (after the pair list or the entry list was
    /// replaced).
    fn rebind_integrate(&mut self) {
        self.integrate.1 = integrate_group(
            &self.gpu,
            &self.integrate.0,
            [&self.integrate_params, &self.water_law, &self.anchors],
            &self.structure,
            &self.state,
            &self.neighbors,
        );
    }

    /// Binds the kernels that read the structure's entry list again (after it was replaced).
    fn rebind_entries(&mut self) -> Result<(), GpuError> {
        self.rebind_integrate();
        if self.panels.is_some() {
            self.panels = PanelStage::new(&self.gpu, &self.structure, &self.state.status, BATCH)?;
        }
        Ok(())
    }

    /// The breaks of a submission whose log overflowed, from the bonds' break codes (step
    /// and mode exact; the position is the pair's midpoint at the end of the submission,
    /// at most [`BATCH`] steps later).
    fn scan_breaks(&mut self) -> Result<(), GpuEngineError> {
        let codes = kernel::read::<u32>(&self.gpu, &self.state.bond_broken, self.bond_pair.len())?;
        let x = self.positions()?;
        let mut new: Vec<(u32, usize, u32)> = codes
            .iter()
            .enumerate()
            .filter(|(b, &c)| c != 0 && self.bond_intact[*b])
            .map(|(b, &c)| (c >> BREAK_MODE_BITS, b, c & ((1 << BREAK_MODE_BITS) - 1)))
            .collect();
        new.sort();
        for (step, b, code) in new {
            let Some(mode) = failure_mode(code) else {
                continue;
            };
            let [i, j] = self.bond_pair[b];
            self.record_break(b, step, mode, 0.5 * (x[i as usize] + x[j as usize]));
        }
        Ok(())
    }

    fn record_break(
        &mut self,
        b: usize,
        step: u32,
        mode: icedem::physics::bond::FailureMode,
        at: DVec3,
    ) {
        let [i, j] = self.bond_pair[b];
        self.bond_intact[b] = false;
        self.broken_bonds[i as usize] += 1;
        self.broken_bonds[j as usize] += 1;
        self.broken_by_mode[mode.index()] += 1;
        self.breaks.push(BondBreak {
            time: step as f64 * self.dt,
            position: at,
            mode,
            particles: [i, j],
        });
    }

    /// Records stage `stage` (an index into [`STAGES`]) of one step.
    fn record_stage(&self, stage: usize, pass: &mut wgpu::ComputePass<'_>) {
        let n = self.state.n;
        match stage {
            0 => {
                self.neighbors.record_decide(pass);
                self.neighbors.record(pass);
                self.structure.record_build(pass);
            }
            1 => self.contacts.0.dispatch(pass, &self.contacts.1, n),
            2 => self.bonds.0.dispatch(pass, &self.bonds.1, self.state.bonds),
            3 => {
                self.structure.record(pass);
                if let Some(p) = &self.panels {
                    p.record(pass);
                }
            }
            _ => {
                self.integrate.0.dispatch(pass, &self.integrate.1, n);
                self.log_step.0.dispatch_one(pass, &self.log_step.1);
                if let Some(p) = &self.panels {
                    p.record_log(pass);
                }
                if self.moving {
                    self.motion.0.dispatch_one(pass, &self.motion.1);
                }
                self.end_step.0.dispatch_one(pass, &self.end_step.1);
            }
        }
    }

    /// A batch with every stage in its own submission, each waited for and timed.
    fn profile_batch(&mut self, batch: u32) -> Result<(), GpuError> {
        for _ in 0..batch {
            for stage in 0..STAGES.len() {
                let t0 = Instant::now();
                let mut enc = self.gpu.device.create_command_encoder(&Default::default());
                {
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    self.record_stage(stage, &mut pass);
                }
                self.gpu.queue.submit([enc.finish()]);
                self.gpu
                    .device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .map_err(|e| GpuError::Readback(e.to_string()))?;
                self.stage_wall[stage] += t0.elapsed();
            }
        }
        Ok(())
    }

    /// The steps' probes since the last call, in step order.
    pub fn take_probes(&mut self) -> Vec<StepProbe> {
        std::mem::take(&mut self.probes)
    }

    /// The steps' panel forces since the last call, in step order (empty without panels):
    /// one vector of forces on the panels [N] per step, beside [`GpuEngine::take_probes`].
    pub fn take_panel_forces(&mut self) -> Vec<Vec<DVec3>> {
        std::mem::take(&mut self.panel_log)
    }

    /// Wall time per stage of the profiled steps ([`GpuEngine::profile`]); without
    /// profiling, the stages of a batch run as one submission and only their sum is known
    /// (one column, `gpu`).
    pub fn stage_times(&self) -> Vec<(&'static str, Duration)> {
        if self.stage_wall.iter().all(|d| d.is_zero()) {
            return vec![("gpu", self.wall)];
        }
        STAGES.iter().copied().zip(self.stage_wall).collect()
    }

    /// Cundall local damping α [-].
    pub fn set_local_damping(&mut self, alpha: f64) {
        self.local_damping = alpha;
    }

    /// Bytes held on the device [bytes]: the driver's count of every buffer when the backend
    /// keeps one ([`Gpu::buffer_bytes`]), else the sum of [`GpuEngine::memory_parts`].
    pub fn device_bytes(&self) -> u64 {
        self.memory_parts().iter().map(|p| p.1).sum()
    }

    /// Where the device's bytes go [bytes]: the particle columns, the bonds (their columns
    /// and the incidence), the structure contacts (the entry of each particle, the entries'
    /// history slots, loads and panel entries, the mesh), the pair list (what grows with its capacity: second particles, springs, loads,
    /// reverse slots, the copy a build carries the springs over from) and the rest (the
    /// neighbour grid, the per-particle starts and counts, scans, logs, uniforms), the last
    /// as the driver's total less the others where the driver counts.
    pub fn memory_parts(&self) -> Vec<(&'static str, u64)> {
        let s = &self.state;
        let nb = &self.neighbors;
        let st = &self.structure;
        let sum = |buffers: &[&wgpu::Buffer]| buffers.iter().map(|b| b.size()).sum::<u64>();
        let mut parts = vec![
            (
                "particles",
                sum(&[
                    &s.cell,
                    &s.offset,
                    &s.moved,
                    &s.velocity,
                    &s.velocity_half,
                    &s.omega,
                    &s.omega_half,
                    &s.info,
                    &s.remaining,
                ]),
            ),
            (
                "bonds",
                sum(&[
                    &s.bond_pair,
                    &s.bond_class,
                    &s.bond_state,
                    &s.bond_load,
                    &s.bond_broken,
                    &s.bond_inc_offsets,
                    &s.bond_inc,
                ]),
            ),
            (
                "structure",
                sum(&st.buffers()) + self.panels.as_ref().map_or(0, |p| p.device_bytes()),
            ),
            (
                "pairs",
                sum(&[
                    &nb.pair_j,
                    &nb.pair_spring,
                    &nb.pair_load,
                    &nb.rev_slot,
                    &nb.old_j,
                    &nb.old_spring,
                ]),
            ),
        ];
        let listed: u64 = parts.iter().map(|p| p.1).sum();
        let rest = match self.gpu.buffer_bytes() {
            Some(total) => total.saturating_sub(listed),
            None => {
                sum(&[
                    &s.status,
                    &nb.pair_start,
                    &nb.rev_start,
                    &nb.old_start,
                    &self.break_log,
                    &self.force_log,
                ]) + nb.private_bytes()
                    + self.held.iter().map(|b| b.size()).sum::<u64>()
            }
        };
        parts.push(("other", rest));
        parts
    }

    /// The state as the CPU engine holds it ([`EngineState`]): positions join exactly, the
    /// f32 columns widen exactly.
    pub fn engine_state(&self) -> Result<EngineState, GpuEngineError> {
        let g = &self.gpu;
        let n = self.state.n as usize;
        let position = self.positions()?;
        let velocity = self.read_vectors(&self.state.velocity)?;
        let velocity_half = self.read_vectors(&self.state.velocity_half)?;
        let omega = self.read_vectors(&self.state.omega)?;
        let omega_half = self.read_vectors(&self.state.omega_half)?;
        let moved = self.read_vectors(&self.state.moved)?;
        let bond_state: Vec<BondState> = kernel::read::<crate::physics::bond::GpuBondState>(
            g,
            &self.state.bond_state,
            self.bond_pair.len(),
        )?
        .iter()
        .map(BondState::from)
        .collect();
        // The entries' history, per particle (empty for a particle without an entry).
        let (particles, entry_slots, entry_springs) = self.structure.entries(g)?;
        let mut slots = vec![[NO_FEATURE; WALL_SLOTS]; n];
        let mut springs = vec![DVec3::ZERO; WALL_SLOTS * n];
        for (e, &i) in particles.iter().enumerate() {
            let i = i as usize;
            slots[i] = entry_slots[e];
            for k in 0..WALL_SLOTS {
                let v = entry_springs[WALL_SLOTS * e + k];
                springs[WALL_SLOTS * i + k] = DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
            }
        }
        let mut pairs: Vec<([u32; 2], DVec3)> = self
            .neighbors
            .pairs(g)?
            .into_iter()
            .zip(self.read_column(
                &self.neighbors.pair_spring,
                self.neighbors.capacity as usize,
            )?)
            .collect();
        pairs.sort_by_key(|p| p.0);
        let words = kernel::read::<u32>(g, &self.state.status, status::WORDS)?;
        let part = kernel::read::<GpuStructurePart>(g, &self.structure.total, 1)?;
        Ok(EngineState {
            reference: position.iter().zip(&moved).map(|(x, m)| *x - *m).collect(),
            position,
            velocity,
            velocity_half,
            omega,
            omega_half,
            broken_bonds: self.broken_bonds.clone(),
            flags: self.flags()?,
            external: Vec::new(),
            local_damping: self.local_damping,
            wall_slot: slots.iter().flatten().copied().collect(),
            wall_spring: springs,
            wall_slot_overflows: part.first().map_or(0, |p| p.count[1] as u64),
            bond_state,
            bond_intact: self.bond_intact.clone(),
            pair_spring: pairs.iter().map(|p| p.1).collect(),
            pairs: pairs.into_iter().map(|p| p.0).collect(),
            rebuild: words[status::REBUILD] != 0,
            structure_displacement: self.structure_state.displacement,
            structure_velocity: self.structure_state.velocity,
            structure_state: self.structure_state,
            dt: self.dt,
            time: self.step as f64 * self.dt,
            step: self.step,
            broken_by_mode: self.broken_by_mode,
            breaks: self.breaks.clone(),
            crushed: self.crushed_particles()?,
            crushing_pressure: self.crushing_pressure,
            crushed_volume: self.totals.volume,
            removed_volume: self.totals.removed_volume,
            removed_particles: self.totals.removed,
        })
    }

    /// Each particle's flags (the CPU's: REMOVED | FIXED of a particle crushed away, else 0).
    pub fn flags(&self) -> Result<Vec<u8>, GpuError> {
        let info = kernel::read::<[u32; 2]>(&self.gpu, &self.state.info, self.state.n as usize)?;
        Ok(info.iter().map(|i| (i[0] >> 8) as u8).collect())
    }

    /// The particles crushing changed (remaining fraction below 1), ascending, with their
    /// radius, mass, inertia, represented volume and remaining fraction (read back; empty
    /// without the crushing contact).
    pub fn crushed_particles(&self) -> Result<Vec<CrushedParticle>, GpuError> {
        if self.crushing.on == 0 {
            return Ok(Vec::new());
        }
        let g = &self.gpu;
        let n = self.state.n as usize;
        let remaining = kernel::read::<f32>(g, &self.state.remaining, n)?;
        if remaining.iter().all(|&f| f >= 1.0) {
            return Ok(Vec::new());
        }
        let w = |b: &wgpu::Buffer| -> Result<Vec<f64>, GpuError> {
            Ok(kernel::read::<[f32; 4]>(g, b, n)?
                .iter()
                .map(|v| v[3] as f64)
                .collect())
        };
        let (radius, mass) = (w(&self.state.offset)?, w(&self.state.velocity)?);
        let (volume, inertia) = (w(&self.state.velocity_half)?, w(&self.state.omega)?);
        Ok((0..n)
            .filter(|&i| remaining[i] < 1.0)
            .map(|i| CrushedParticle {
                particle: i as u32,
                radius: radius[i],
                mass: mass[i],
                inertia: inertia[i],
                volume: volume[i],
                remaining: remaining[i] as f64,
            })
            .collect())
    }

    /// What crushing at the structure removed so far (SPEC §2.4b), summed in f64 from the
    /// force log.
    pub fn crushing(&self) -> CrushingTotals {
        self.totals
    }

    /// The xyz of the first `count` vec4 of a column.
    fn read_column(&self, column: &wgpu::Buffer, count: usize) -> Result<Vec<DVec3>, GpuError> {
        let v = kernel::read::<[f32; 4]>(&self.gpu, column, count)?;
        Ok(v.iter()
            .map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
            .collect())
    }

    /// Takes the `logged` entries of the break log, in the CPU's order (step, then bond).
    fn read_breaks(&mut self, logged: u32) -> Result<(), GpuEngineError> {
        let mut new = kernel::read::<BreakEntry>(&self.gpu, &self.break_log, logged as usize)?;
        new.sort_by_key(|e| (e.what[1], e.what[0]));
        for e in new {
            let Some(mode) = failure_mode(e.what[2]) else {
                continue;
            };
            let at = position::join(e.cell, e.offset, self.state.l);
            self.record_break(e.what[0] as usize, e.what[1], mode, at);
        }
        Ok(())
    }

    /// Particle centres [m] (read back).
    pub fn positions(&self) -> Result<Vec<DVec3>, GpuError> {
        let c = kernel::read::<[i32; 4]>(&self.gpu, &self.state.cell, self.state.n as usize)?;
        let o = kernel::read::<[f32; 4]>(&self.gpu, &self.state.offset, self.state.n as usize)?;
        Ok(c.iter()
            .zip(&o)
            .map(|(c, o)| position::join(*c, *o, self.state.l))
            .collect())
    }

    /// A per-particle vec4 column's xyz (velocities, spins) read back.
    pub fn read_vectors(&self, column: &wgpu::Buffer) -> Result<Vec<DVec3>, GpuError> {
        self.read_column(column, self.state.n as usize)
    }

    /// Pair list capacity [-].
    pub fn pair_capacity(&self) -> u32 {
        self.neighbors.capacity
    }

    /// The bytes a step between pair-list builds must move at least [bytes]: every element
    /// of every buffer a kernel reads or writes, once per kernel (twice where it reads and
    /// writes), as if caches gave perfect reuse within a kernel and none between kernels;
    /// the pair list and the structure's entries count for the parts in use. A lower bound of
    /// the memory traffic, for the achieved bandwidth the bench reports (the rate times
    /// this).
    pub fn traffic_per_step(&self) -> Result<u64, GpuError> {
        let s = &self.state;
        let nb = &self.neighbors;
        let st = &self.structure;
        let size = |b: &wgpu::Buffer| b.size();
        let words = kernel::read::<u32>(&self.gpu, &s.status, status::WORDS)?;
        let pairs = words[status::PAIRS].min(nb.capacity) as u64;
        let entries = st.entries_in_use(&self.gpu)?.min(st.capacity()) as u64;
        // The used part of a buffer sized by the pair list's or the entry list's capacity.
        let of_pairs = |b: &wgpu::Buffer| b.size() * pairs / nb.capacity.max(1) as u64;
        let of_entries = |b: &wgpu::Buffer| b.size() * entries / st.capacity().max(1) as u64;
        let n = s.n.max(1) as u64;
        // One particle's row of the four columns the structure reads.
        let row = (size(&s.cell) + size(&s.offset) + size(&s.velocity) + size(&s.omega)) / n;
        let contacts = size(&s.cell)
            + size(&s.offset)
            + size(&s.velocity)
            + size(&s.omega)
            + size(&s.info)
            + size(&nb.pair_start)
            + of_pairs(&nb.pair_j)
            + 2 * of_pairs(&nb.pair_spring)
            + of_pairs(&nb.pair_load);
        let bonds = size(&s.cell)
            + size(&s.offset)
            + size(&s.velocity_half)
            + size(&s.omega_half)
            + size(&s.bond_pair)
            + size(&s.bond_class)
            + size(&s.bond_broken)
            + 2 * size(&s.bond_state)
            + size(&s.bond_load);
        // With crushing, the entries' crush records (written, then read by the sums and by
        // integrate) and the remaining volumes of their particles.
        let crushing = if self.crushing.on != 0 {
            2 * of_entries(st.crush_entry()) + entries * 4
        } else {
            0
        };
        let structure = entries * row
            + of_entries(st.entry_particle())
            + 2 * of_entries(st.wall_slot())
            + 2 * of_entries(st.wall_spring())
            + of_entries(st.load())
            + crushing;
        let integrate = 2
            * (size(&s.cell)
                + size(&s.offset)
                + size(&s.velocity)
                + size(&s.velocity_half)
                + size(&s.omega)
                + size(&s.omega_half)
                + size(&s.moved))
            + size(&s.info)
            + size(&nb.pair_start)
            + size(&nb.rev_start)
            + size(&s.bond_inc_offsets)
            + size(&s.bond_inc)
            + size(&s.bond_load)
            + size(&st.wall_entry)
            + of_pairs(&nb.pair_load)
            + of_pairs(&nb.rev_slot)
            + of_entries(st.load())
            + if self.crushing.on != 0 {
                of_entries(st.crush_entry())
            } else {
                0
            };
        Ok(contacts + bonds + structure + integrate)
    }
}

/// The contacts kernel's buffers (the pair list's change when it is enlarged).
fn contacts_group(
    gpu: &Gpu,
    k: &Kernel,
    law: &wgpu::Buffer,
    state: &DeviceState,
    nb: &Neighbors,
) -> wgpu::BindGroup {
    k.bind_at(
        gpu,
        &[
            (0, law),
            (1, &state.cell),
            (2, &state.offset),
            (3, &state.velocity),
            (4, &state.omega),
            (5, &state.info),
            (6, &nb.pair_start),
            (7, &nb.pair_j),
            (8, &nb.pair_spring),
            (9, &nb.pair_load),
            (10, &state.status),
        ],
    )
}

/// The integration kernel's buffers: `[params, water, anchors]`, the structure stage's
/// loads and entries, the state and the pair list.
fn integrate_group(
    gpu: &Gpu,
    k: &Kernel,
    [params, water, anchors]: [&wgpu::Buffer; 3],
    structure: &StructureStage,
    state: &DeviceState,
    nb: &Neighbors,
) -> wgpu::BindGroup {
    k.bind_at(
        gpu,
        &[
            (0, params),
            (1, water),
            (2, &state.cell),
            (3, &state.offset),
            (4, &state.velocity),
            (5, &state.velocity_half),
            (6, &state.omega),
            (7, &state.omega_half),
            (8, &state.info),
            (9, &state.moved),
            (10, &nb.pair_start),
            (11, &nb.pair_load),
            (12, &nb.rev_start),
            (13, &nb.rev_slot),
            (14, &state.bond_inc_offsets),
            (15, &state.bond_inc),
            (16, &state.bond_load),
            (17, anchors),
            (18, structure.load()),
            (19, &state.status),
            (22, &structure.wall_entry),
            (23, structure.crush_entry()),
            (24, &state.remaining),
        ],
    )
}

/// The structure's velocity from the start: the towing velocity, else 0 [m/s].
fn towed_velocity(motion: &StructureMotion) -> DVec3 {
    match motion {
        StructureMotion::Towed(v) => *v,
        _ => DVec3::ZERO,
    }
}
