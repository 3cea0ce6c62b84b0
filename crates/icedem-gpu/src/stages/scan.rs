//! Exclusive prefix sums on the GPU (`scan.wgsl`): the offsets of the compact lists the
//! neighbour search builds. A scan of n counts runs in ⌈log₂₅₆ n⌉ levels: each block of 256
//! scans itself and leaves its total, the totals are scanned the same way, and the block
//! starts are added back.

use crate::device::{Gpu, GpuError};
use crate::kernel::{self, Kernel};
use bytemuck::{Pod, Zeroable};

/// Counts one workgroup of `scan.wgsl` scans [-].
const SCAN_BLOCK: u32 = 256;
/// The WGSL source.
pub const WGSL: &str = include_str!("scan.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ScanParams {
    count: u32,
    pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<ScanParams>() == 16);

/// The two kernels, compiled once and shared by every scan.
pub struct ScanKernels {
    scan_blocks: Kernel,
    add_offsets: Kernel,
}

impl ScanKernels {
    /// Compiles them.
    pub fn new(gpu: &Gpu) -> Self {
        ScanKernels {
            scan_blocks: Kernel::auto(gpu, "scan", WGSL, "scan_blocks"),
            add_offsets: Kernel::auto(gpu, "scan", WGSL, "add_offsets"),
        }
    }
}

struct Level {
    blocks: u32,
    scan: wgpu::BindGroup,
    add: Option<wgpu::BindGroup>,
    // Held for the bind groups.
    _buffers: Vec<wgpu::Buffer>,
}

/// A scan of one `counts` buffer (n entries) into one `starts` buffer (n + 1 entries).
pub struct Scan {
    levels: Vec<Level>,
}

impl Scan {
    /// Prepares the scan of `n` counts, gated on `gate[0]` (the engine's rebuild word).
    pub fn new(
        gpu: &Gpu,
        k: &ScanKernels,
        counts: &wgpu::Buffer,
        starts: &wgpu::Buffer,
        n: u32,
        gate: &wgpu::Buffer,
    ) -> Result<Scan, GpuError> {
        let mut levels = Vec::new();
        let mut count = n;
        let mut input: Option<wgpu::Buffer> = None;
        let mut output: Option<wgpu::Buffer> = None;
        loop {
            let blocks = count.div_ceil(SCAN_BLOCK).max(1);
            let params = kernel::uniform(gpu, "scan params", &ScanParams { count, pad: [0; 3] });
            let sums = kernel::zeroed::<u32>(gpu, "scan block sums", blocks as usize)?;
            let block_starts =
                kernel::zeroed::<u32>(gpu, "scan block starts", blocks as usize + 1)?;
            let (cin, cout) = (
                input.as_ref().unwrap_or(counts),
                output.as_ref().unwrap_or(starts),
            );
            let scan = k.scan_blocks.bind_at(
                gpu,
                &[(0, cin), (1, cout), (2, &sums), (3, &params), (4, gate)],
            );
            let add = (blocks > 1).then(|| {
                k.add_offsets.bind_at(
                    gpu,
                    &[(0, &block_starts), (1, cout), (3, &params), (4, gate)],
                )
            });
            let mut held = vec![params];
            if let Some(b) = input.take() {
                held.push(b);
            }
            if let Some(b) = output.take() {
                held.push(b);
            }
            let done = blocks == 1;
            levels.push(Level {
                blocks,
                scan,
                add,
                _buffers: held,
            });
            if done {
                break;
            }
            // The next level scans this level's block totals into its block starts.
            input = Some(sums);
            output = Some(block_starts);
            count = blocks;
        }
        Ok(Scan { levels })
    }

    /// The scan's dispatches in order: (level, whether it is the add pass, workgroups).
    pub fn dispatches(&self) -> Vec<(usize, bool, u32)> {
        let mut out: Vec<(usize, bool, u32)> = (0..self.levels.len())
            .map(|i| (i, false, self.levels[i].blocks))
            .collect();
        for (i, l) in self.levels.iter().enumerate().rev() {
            if l.add.is_some() {
                out.push((i, true, l.blocks));
            }
        }
        out
    }

    /// Records one of [`Scan::dispatches`] with its workgroup counts read from `args` at
    /// byte `offset`.
    pub fn record_indirect(
        &self,
        k: &ScanKernels,
        pass: &mut wgpu::ComputePass<'_>,
        (level, add, _): (usize, bool, u32),
        args: &wgpu::Buffer,
        offset: u64,
    ) {
        let l = &self.levels[level];
        match (&l.add, add) {
            (Some(g), true) => k.add_offsets.dispatch_indirect(pass, g, args, offset),
            (_, false) => k.scan_blocks.dispatch_indirect(pass, &l.scan, args, offset),
            (None, true) => {}
        }
    }

    /// Records the scan.
    pub fn record(&self, k: &ScanKernels, pass: &mut wgpu::ComputePass<'_>) {
        for l in &self.levels {
            k.scan_blocks.dispatch_groups(pass, &l.scan, l.blocks);
        }
        for l in self.levels.iter().rev() {
            if let Some(add) = &l.add {
                k.add_offsets.dispatch_groups(pass, add, l.blocks);
            }
        }
    }
}
