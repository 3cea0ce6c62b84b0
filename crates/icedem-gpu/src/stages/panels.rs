//! Stage `panels` on the GPU (`panels.wgsl`): the force on each structure panel (SPEC §1.2,
//! local ice pressures) and the force outside every panel, per step, summed in a fixed order
//! without float atomics. The twin of the CPU's `StructureSum::panels` and `uncovered`
//! (`icedem/src/engine/simulation/structure.rs`, summed in `integrate.rs` into
//! `Simulation::panel_forces` and `uncovered_force`).
//!
//! The structure stage leaves [`PANEL_SLOTS`] (panel, force) entries per structure entry (the
//! particles near the structure, in particle order)
//! ([`StructureStage::panel_entry`]); this stage counts them, scans the counts
//! ([`crate::stages::scan`]), compacts them in particle order and sums, for each panel id
//! (the panels, then the uncovered id = the panel count), the compact entries naming it in
//! list order: [`PanelStage::force`], `P + 1` `vec4<f32>` (xyz [N]). The integer counts
//! and the fixed list order make the sums the same on every run. The per-panel sum reads
//! the list in workgroup tiles: (P + 1)·E comparisons and (P + 1)·E / 64 reads for E
//! entries (E ≤ 2·particles in contact).
//!
//! Each sum is E_j f32 additions of shares each good to f32 (`structure.rs`, "Precision"),
//! so it is good to about 2⁻²⁴·E_j·Σ|share| beyond the shares' own errors; the CPU sums the
//! same shares in f64 by chunks of particles. The engine logs [`PanelStage::force`] every
//! step into [`PanelStage::log`] with [`PanelStage::record_log`].
//!
//! # In the engine
//!
//! Build the structure stage with `Some(StructurePanels { layout, leg_of_vertex })` from the
//! model's `panels` and `leg_of_vertex`, then `PanelStage::new(gpu, &structure, status,
//! BATCH)`, which is `None` without panels. Per step: [`PanelStage::record`] right after
//! `StructureStage::record`, and [`PanelStage::record_log`] beside the step log (before
//! `end_step` advances the clock); per submission, [`PanelStage::set_base_step`] with the
//! integration's `base_step`, and after it [`PanelStage::read_log`] for the steps done.
//! A step's panel overflows (contacts whose panel found no entry, credited nowhere) are
//! `count[2]` of its `GpuStructurePart` in the force log.

use crate::device::{Gpu, GpuError};
use crate::gpu_struct;
use crate::kernel::{self, Kernel};
use crate::stages::scan::{Scan, ScanKernels};
use crate::stages::structure::{GpuPanelEntry, StructureStage, PANEL_SLOTS};
use bytemuck::{Pod, Zeroable};
use glam::DVec3;

/// The WGSL source of the stage.
pub const WGSL: &str = include_str!("panels.wgsl");

gpu_struct! {
    /// `PanelStageParams` of `panels.wgsl`, the stage's uniform (16 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuPanelStageParams as "PanelStageParams" {
        /// Particles [-].
        pub n: u32,
        /// Panels P [-]; the sums have P + 1 entries, the last the uncovered force.
        pub panels: u32,
        /// Steps the log holds [-].
        pub log_steps: u32,
        /// The clock at the start of the batch [-]: step STEP is logged in row STEP − base_step.
        pub base_step: u32,
    }
}
const _: () = assert!(std::mem::size_of::<GpuPanelStageParams>() == 16);

/// This step's panel forces as read back: each panel's, and the uncovered force.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelForces {
    /// Force on each panel [N], in panel order.
    pub panels: Vec<DVec3>,
    /// Force on the structure outside every panel [N].
    pub uncovered: DVec3,
}

impl PanelForces {
    /// Splits `P + 1` sums (`[f32; 4]`, xyz [N]) into the panels' and the uncovered force.
    pub fn from_sums(sums: &[[f32; 4]]) -> PanelForces {
        let v = |s: &[f32; 4]| DVec3::new(s[0] as f64, s[1] as f64, s[2] as f64);
        let (uncovered, panels) = match sums.split_last() {
            Some((last, rest)) => (v(last), rest.iter().map(v).collect()),
            None => (DVec3::ZERO, Vec::new()),
        };
        PanelForces { panels, uncovered }
    }
}

/// The stage: the counts, the compact list, the sums and the log.
pub struct PanelStage {
    /// The uniform ([`GpuPanelStageParams`]).
    pub params_buffer: wgpu::Buffer,
    /// The uniform's contents as last written.
    pub params: GpuPanelStageParams,
    /// Entries of each particle [-], `u32`.
    pub entry_count: wgpu::Buffer,
    /// Start of each particle's entries in [`PanelStage::list`], n + 1 `u32` [-].
    pub entry_start: wgpu::Buffer,
    /// The entries in particle order ([`GpuPanelEntry`], room for [`PANEL_SLOTS`] per
    /// particle).
    pub list: wgpu::Buffer,
    /// Force on each panel, then the uncovered force [N], P + 1 `vec4<f32>` (w unused).
    pub force: wgpu::Buffer,
    /// [`PanelStage::force`] of each step of a batch, `log_steps` rows of P + 1
    /// `vec4<f32>` [N].
    pub log: wgpu::Buffer,
    /// The scan's gate, always open ([1, 0, 0, 0]).
    gate: wgpu::Buffer,
    scan_kernels: ScanKernels,
    scan: Scan,
    count: (Kernel, wgpu::BindGroup),
    compact: (Kernel, wgpu::BindGroup),
    sum: (Kernel, wgpu::BindGroup),
    log_step: (Kernel, wgpu::BindGroup),
}

impl PanelStage {
    /// The stage summing the panel entries of `structure`, with a log of `log_steps` steps
    /// read against the engine's `status` words (the clock, and the overflow word that
    /// marks a step being redone); `None` when `structure` has no panels.
    pub fn new(
        gpu: &Gpu,
        structure: &StructureStage,
        status: &wgpu::Buffer,
        log_steps: u32,
    ) -> Result<Option<PanelStage>, GpuError> {
        let sp = &structure.params;
        if sp.panels.on == 0 {
            return Ok(None);
        }
        // One item per entry of the structure stage (in particle order).
        let entries = structure.capacity();
        let params = GpuPanelStageParams {
            n: entries,
            panels: sp.panels.count,
            log_steps,
            base_step: 0,
        };
        let n = entries as usize;
        let sums = sp.panels.count as usize + 1;
        let params_buffer = kernel::uniform(gpu, "panel params", &params);
        let entry_count = kernel::zeroed::<u32>(gpu, "panel_entry_count", n)?;
        let entry_start = kernel::zeroed::<u32>(gpu, "panel_entry_start", n + 1)?;
        let list = kernel::zeroed::<GpuPanelEntry>(gpu, "panel_list", PANEL_SLOTS * n)?;
        let force = kernel::zeroed::<[f32; 4]>(gpu, "panel_force", sums)?;
        let log = kernel::zeroed::<[f32; 4]>(gpu, "panel_log", log_steps as usize * sums)?;
        let gate = kernel::storage(gpu, "panel scan gate", &[1u32, 0, 0, 0])?;
        let scan_kernels = ScanKernels::new(gpu);
        let scan = Scan::new(
            gpu,
            &scan_kernels,
            &entry_count,
            &entry_start,
            entries,
            &gate,
        )?;
        let k = Kernel::auto(gpu, "panels", WGSL, "count_panel_entries");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params_buffer),
                (1, structure.load()),
                (2, structure.panel_entry()),
                (3, &entry_count),
            ],
        );
        let count = (k, g);
        let k = Kernel::auto(gpu, "panels", WGSL, "compact_panel_entries");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params_buffer),
                (2, structure.panel_entry()),
                (3, &entry_count),
                (4, &entry_start),
                (5, &list),
            ],
        );
        let compact = (k, g);
        let k = Kernel::auto(gpu, "panels", WGSL, "sum_panels");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params_buffer),
                (4, &entry_start),
                (5, &list),
                (6, &force),
            ],
        );
        let sum = (k, g);
        let k = Kernel::auto(gpu, "panels", WGSL, "log_panels");
        let g = k.bind_at(
            gpu,
            &[(0, &params_buffer), (6, &force), (7, status), (8, &log)],
        );
        let log_step = (k, g);
        Ok(Some(PanelStage {
            params_buffer,
            params,
            entry_count,
            entry_start,
            list,
            force,
            log,
            gate,
            scan_kernels,
            scan,
            count,
            compact,
            sum,
            log_step,
        }))
    }

    /// Panels P [-] (the sums hold P + 1: the last is the uncovered force).
    pub fn panels(&self) -> u32 {
        self.params.panels
    }

    /// Records the stage (after the structure stage of the same step): the counts, their
    /// scan, the compact list and the sums into [`PanelStage::force`].
    pub fn record(&self, pass: &mut wgpu::ComputePass<'_>) {
        let n = self.params.n;
        self.count.0.dispatch(pass, &self.count.1, n);
        self.scan.record(&self.scan_kernels, pass);
        self.compact.0.dispatch(pass, &self.compact.1, n);
        self.sum
            .0
            .dispatch(pass, &self.sum.1, self.params.panels + 1);
    }

    /// Records the copy of this step's sums into row `STEP − base_step` of
    /// [`PanelStage::log`] (before the clock advances; nothing while the step is redone).
    pub fn record_log(&self, pass: &mut wgpu::ComputePass<'_>) {
        self.log_step
            .0
            .dispatch(pass, &self.log_step.1, self.params.panels + 1);
    }

    /// Sets the clock at the start of the coming batch (the integration's `base_step`) [-].
    pub fn set_base_step(&mut self, gpu: &Gpu, base_step: u32) {
        self.params.base_step = base_step;
        gpu.queue
            .write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
    }

    /// Runs the stage now (tests, one-off passes).
    pub fn run(&self, gpu: &Gpu) {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("panels"),
                timestamp_writes: None,
            });
            self.record(&mut pass);
        }
        gpu.queue.submit([encoder.finish()]);
    }

    /// This step's sums (waits for the queue).
    pub fn read(&self, gpu: &Gpu) -> Result<PanelForces, GpuError> {
        let sums = kernel::read::<[f32; 4]>(gpu, &self.force, self.params.panels as usize + 1)?;
        Ok(PanelForces::from_sums(&sums))
    }

    /// The first `steps` rows of the log (at most `log_steps`), one per step (waits for the
    /// queue).
    pub fn read_log(&self, gpu: &Gpu, steps: u32) -> Result<Vec<PanelForces>, GpuError> {
        let sums = self.params.panels as usize + 1;
        let steps = steps.min(self.params.log_steps) as usize;
        let rows = kernel::read::<[f32; 4]>(gpu, &self.log, steps * sums)?;
        Ok(rows.chunks(sums).map(PanelForces::from_sums).collect())
    }

    /// Bytes held on the device by the stage's buffers [bytes].
    pub fn device_bytes(&self) -> u64 {
        [
            &self.entry_count,
            &self.entry_start,
            &self.list,
            &self.force,
            &self.log,
            &self.gate,
        ]
        .iter()
        .map(|b| b.size())
        .sum()
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: the host's constants are the WGSL's, and sums split into panels and the
    // uncovered force.
    use super::*;

    #[test]
    fn constants_match_the_wgsl() {
        assert!(WGSL.contains(&format!("const PANEL_SLOTS: u32 = {PANEL_SLOTS}u;")));
        assert!(WGSL.contains("const NO_PANEL: u32 = 0xffffffffu;"));
        use crate::state::status;
        assert!(WGSL.contains(&format!(
            "const STATUS_OVERFLOW: u32 = {}u;",
            status::OVERFLOW
        )));
        assert!(WGSL.contains(&format!("const STATUS_STEP: u32 = {}u;", status::STEP)));
    }

    #[test]
    fn sums_split_into_panels_and_uncovered() {
        let f = PanelForces::from_sums(&[[1.0, 2.0, 3.0, 0.0], [4.0, 5.0, 6.0, 0.0]]);
        assert_eq!(f.panels, vec![DVec3::new(1.0, 2.0, 3.0)]);
        assert_eq!(f.uncovered, DVec3::new(4.0, 5.0, 6.0));
        let none = PanelForces::from_sums(&[]);
        assert!(none.panels.is_empty() && none.uncovered == DVec3::ZERO);
    }
}
