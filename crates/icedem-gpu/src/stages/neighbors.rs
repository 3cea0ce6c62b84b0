//! Stage `neighbors` on the GPU (`neighbors.wgsl`, whose header explains the algorithm): the
//! candidate pair list, built by a counting sort into a hashed grid, compact (CSR by the
//! first particle) with reverse lists for the second, rebuilt when the GPU finds it stale.
//!
//! The grid cell is m position cells wide, m = ⌈(2·r_max + skin)/L⌉. A particle's bin is
//! then ⌊cell/m⌋ in integers: its position is cell·L + offset with 0 ≤ offset < L, and
//! adding less than one position cell to an integer never crosses a multiple of m. So the
//! binning is exact wherever the particle is, like the position scheme itself.

use super::scan::{Scan, ScanKernels};
use crate::device::{Gpu, GpuError};
use crate::gpu_struct;
use crate::kernel::{self, Kernel};
use crate::state::{status, DeviceState};
use bytemuck::{Pod, Zeroable};

/// The WGSL source of the stage (the position scheme and the shared structs are composed in,
/// `crate::shader`).
pub const WGSL: &str = include_str!("neighbors.wgsl");

gpu_struct! {
    /// `neighbors.wgsl`'s uniform: the particles, the hashed grid, the list's capacity.
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct NeighborParams as "NeighborParams" {
        n: u32,
        table_mask: u32,
        m: i32,
        capacity: u32,
        l: f32,
        skin: f32,
        dispatches: u32,
        pad: u32,
    }
}
const _: () = assert!(std::mem::size_of::<NeighborParams>() == 32);

/// The pair list and the kernels that build it.
pub struct Neighbors {
    /// Pair list capacity [-].
    pub capacity: u32,
    /// First pair of each particle (n + 1 entries), `u32`.
    pub pair_start: wgpu::Buffer,
    /// Second particle of each pair, `u32`.
    pub pair_j: wgpu::Buffer,
    /// Tangential spring of each pair [m], `vec4<f32>`.
    pub pair_spring: wgpu::Buffer,
    /// Contact load slots (force on A, torque on A, torque on B), nine `f32` per pair.
    pub pair_load: wgpu::Buffer,
    /// First reverse entry of each particle (n + 1 entries), `u32`.
    pub rev_start: wgpu::Buffer,
    /// Pair slots where the particle is the second one, ascending, `u32`.
    pub rev_slot: wgpu::Buffer,
    /// The list before the last build (n + 1 starts, second particles, springs), from which
    /// the build carries the springs over.
    pub old_start: wgpu::Buffer,
    /// See `old_start`.
    pub old_j: wgpu::Buffer,
    /// See `old_start`.
    pub old_spring: wgpu::Buffer,
    n: u32,
    scan: ScanKernels,
    scans: [Scan; 3],
    kernels: Vec<(Kernel, wgpu::BindGroup)>,
    /// The build's dispatches in order, each with its slot in `build_args`.
    plan: Vec<Step>,
    build_args: wgpu::Buffer,
    _held: Vec<wgpu::Buffer>,
}

/// One dispatch of a build: a kernel of this stage, or one pass of a prefix sum.
#[derive(Clone, Copy)]
enum Step {
    Kernel(usize),
    Scan(usize, (usize, bool, u32)),
}

/// Pair list capacity for `n` particles to start with: one pair per eight particles, at
/// least 1,024. A pair costs 80 bytes (second particle, spring, nine load floats, reverse
/// slot, and the copy a build carries the springs over from). The engine enlarges the list
/// to twice the pairs found when a build finds it more than three quarters full (or full:
/// then the step is taken again with the larger list), so intact ice, which has no unbonded pairs
/// (the bench plate: none), does not pay for the rubble it may become, and rubble pays for
/// its pairs from its first build on.
pub fn initial_capacity(n: u32) -> u32 {
    (n / 8).max(1024)
}

impl Neighbors {
    /// The stage for the particles of `s`, holding `capacity` pairs: the counts and their
    /// scans ([`Counts`]), the build's plan of dispatches ([`build_plan`]), the pair list
    /// ([`PairLists`]) and the kernels over both ([`build_kernels`]).
    pub fn new(gpu: &Gpu, s: &DeviceState, r_max: f64, capacity: u32) -> Result<Self, GpuError> {
        let n = s.n;
        // About one bucket per particle: a bucket holds the few particles of a cell (and
        // those of the cells that hash alike), all of which are distance-checked anyway.
        let table = n.max(1024).next_power_of_two();
        let m = ((2.0 * r_max + s.skin) / s.l).ceil().max(1.0) as i32;
        // The scans' sizes fix their dispatch counts; the uniform needs the total first.
        let scan = ScanKernels::new(gpu);
        let counts = Counts::new(gpu, n, table)?;
        let gate = &s.status;
        let scans = [
            Scan::new(
                gpu,
                &scan,
                &counts.bucket_count,
                &counts.bucket_start,
                table,
                gate,
            )?,
            Scan::new(gpu, &scan, &counts.pair_count, &counts.pair_start, n, gate)?,
            Scan::new(gpu, &scan, &counts.rev_count, &counts.rev_start, n, gate)?,
        ];
        let plan = build_plan(&scans, n, table);
        let full: Vec<[u32; 4]> = plan
            .iter()
            .map(|&(_, g)| {
                let (x, y) = kernel::groups_grid(g);
                [x, y, 1, 0]
            })
            .collect();
        let full_args = kernel::storage(gpu, "build dispatch sizes", &full)?;
        let build_args = kernel::indirect_args(gpu, "build dispatch args", plan.len());
        let params = kernel::uniform(
            gpu,
            "neighbor params",
            &NeighborParams {
                n,
                table_mask: table - 1,
                m,
                capacity,
                l: s.l as f32,
                skin: s.skin as f32,
                dispatches: plan.len() as u32,
                pad: 0,
            },
        );
        let lists = PairLists::new(gpu, n, capacity)?;
        let args = [&params, &full_args, &build_args];
        let kernels = build_kernels(gpu, s, args, &counts, &lists);
        let Counts {
            bucket_count,
            bucket_start,
            pair_count,
            pair_start,
            rev_count,
            rev_start,
        } = counts;
        Ok(Neighbors {
            capacity,
            pair_start,
            pair_j: lists.pair_j,
            pair_spring: lists.pair_spring,
            pair_load: lists.pair_load,
            rev_start,
            rev_slot: lists.rev_slot,
            old_start: lists.old_start,
            old_j: lists.old_j,
            old_spring: lists.old_spring,
            n,
            scan,
            scans,
            kernels,
            plan: plan.into_iter().map(|(step, _)| step).collect(),
            build_args,
            _held: vec![
                params,
                bucket_count,
                bucket_start,
                lists.bucket_particles,
                pair_count,
                rev_count,
                full_args,
            ],
        })
    }

    /// Records the start-of-step decision: a rebuild when a particle has moved half the skin.
    pub fn record_decide(&self, pass: &mut wgpu::ComputePass<'_>) {
        let (kernel, group) = &self.kernels[10];
        kernel.dispatch_one(pass, group);
    }

    /// Records the build: every dispatch reads its workgroups from the arguments `decide`
    /// wrote (none when no build is due). Record [`Neighbors::record_decide`] before it.
    pub fn record(&self, pass: &mut wgpu::ComputePass<'_>) {
        for (k, step) in self.plan.iter().enumerate() {
            let offset = 12 * k as u64;
            match *step {
                Step::Kernel(i) => {
                    let (kernel, group) = &self.kernels[i];
                    kernel.dispatch_indirect(pass, group, &self.build_args, offset);
                }
                Step::Scan(i, d) => {
                    self.scans[i].record_indirect(&self.scan, pass, d, &self.build_args, offset)
                }
            }
        }
    }

    /// Bytes of the buffers only this stage uses [bytes].
    pub fn private_bytes(&self) -> u64 {
        self._held.iter().map(|b| b.size()).sum()
    }

    /// The pairs (i, j), i < j, in list order (tests and diagnostics).
    pub fn pairs(&self, gpu: &Gpu) -> Result<Vec<[u32; 2]>, GpuError> {
        let start = kernel::read::<u32>(gpu, &self.pair_start, self.n as usize + 1)?;
        let total = start[self.n as usize] as usize;
        let j = kernel::read::<u32>(gpu, &self.pair_j, total.min(self.capacity as usize))?;
        let mut out = Vec::with_capacity(total);
        for i in 0..self.n as usize {
            for &jk in &j[start[i] as usize..start[i + 1] as usize] {
                out.push([i as u32, jk]);
            }
        }
        Ok(out)
    }
}

/// The counts a build scans and the starts the scans write: per bucket of the hashed grid
/// (`table` of them), and per particle for the pairs and the reverse lists (n + 1 starts).
struct Counts {
    bucket_count: wgpu::Buffer,
    bucket_start: wgpu::Buffer,
    pair_count: wgpu::Buffer,
    pair_start: wgpu::Buffer,
    rev_count: wgpu::Buffer,
    rev_start: wgpu::Buffer,
}

impl Counts {
    fn new(gpu: &Gpu, n: u32, table: u32) -> Result<Counts, GpuError> {
        let nu_ = n as usize;
        Ok(Counts {
            bucket_count: kernel::zeroed::<u32>(gpu, "bucket_count", table as usize)?,
            bucket_start: kernel::zeroed::<u32>(gpu, "bucket_start", table as usize + 1)?,
            pair_count: kernel::zeroed::<u32>(gpu, "pair_count", nu_)?,
            pair_start: kernel::zeroed::<u32>(gpu, "pair_start", nu_ + 1)?,
            rev_count: kernel::zeroed::<u32>(gpu, "rev_count", nu_)?,
            rev_start: kernel::zeroed::<u32>(gpu, "rev_start", nu_ + 1)?,
        })
    }
}

/// The buffers sized by the pair list's capacity (second particles, springs, loads, reverse
/// slots and the copy a build carries the springs over from), with the particles sorted by
/// bucket: all a build writes besides the counts.
struct PairLists {
    bucket_particles: wgpu::Buffer,
    pair_j: wgpu::Buffer,
    pair_spring: wgpu::Buffer,
    pair_load: wgpu::Buffer,
    old_start: wgpu::Buffer,
    old_j: wgpu::Buffer,
    old_spring: wgpu::Buffer,
    rev_slot: wgpu::Buffer,
}

impl PairLists {
    fn new(gpu: &Gpu, n: u32, capacity: u32) -> Result<PairLists, GpuError> {
        let nu = n as usize;
        let cap = capacity as usize;
        Ok(PairLists {
            bucket_particles: kernel::zeroed::<u32>(gpu, "bucket_particles", nu)?,
            pair_j: kernel::zeroed::<u32>(gpu, "pair_j", cap)?,
            pair_spring: kernel::zeroed::<[f32; 4]>(gpu, "pair_spring", cap)?,
            pair_load: kernel::zeroed::<f32>(gpu, "pair_load", 9 * cap)?,
            old_start: kernel::zeroed::<u32>(gpu, "old_start", nu + 1)?,
            old_j: kernel::zeroed::<u32>(gpu, "old_j", cap)?,
            old_spring: kernel::zeroed::<[f32; 4]>(gpu, "old_spring", cap)?,
            rev_slot: kernel::zeroed::<u32>(gpu, "rev_slot", cap)?,
        })
    }
}

/// The dispatches of a build in order, each with its workgroups for `n` particles and a
/// `table` of buckets: save_old, bin, scan, scatter, sort_buckets, count_pairs, scan,
/// write_pairs, carry_springs, scan, scatter_rev, sort_rev, finish_build (`Step::Kernel(i)`
/// is entry `i` of [`build_kernels`]).
fn build_plan(scans: &[Scan; 3], n: u32, table: u32) -> Vec<(Step, u32)> {
    let groups = |items: u32| items.div_ceil(kernel::WORKGROUP);
    let (pg, bg) = (groups(n), groups(table));
    let scan = |i: usize| {
        scans[i]
            .dispatches()
            .into_iter()
            .map(move |d| (Step::Scan(i, d), d.2))
    };
    let mut plan: Vec<(Step, u32)> = vec![(Step::Kernel(0), bg), (Step::Kernel(1), pg)];
    plan.extend(scan(0));
    plan.extend([
        (Step::Kernel(2), pg),
        (Step::Kernel(3), bg),
        (Step::Kernel(4), pg),
    ]);
    plan.extend(scan(1));
    plan.extend([(Step::Kernel(5), pg), (Step::Kernel(6), pg)]);
    plan.extend(scan(2));
    plan.extend([
        (Step::Kernel(7), pg),
        (Step::Kernel(8), pg),
        (Step::Kernel(9), 1),
    ]);
    plan
}

/// The stage's kernels, each bound to the buffers its entry point uses out of one binding
/// table (`neighbors.wgsl`'s numbers): `[params, full_args, build_args]`, the state's
/// columns, the counts and the lists. The order is [`build_plan`]'s, then `decide`.
fn build_kernels(
    gpu: &Gpu,
    s: &DeviceState,
    [params, full_args, build_args]: [&wgpu::Buffer; 3],
    c: &Counts,
    p: &PairLists,
) -> Vec<(Kernel, wgpu::BindGroup)> {
    let buffers: [(u32, &wgpu::Buffer); 24] = [
        (0, params),
        (1, &s.cell),
        (2, &s.offset),
        (3, &s.status),
        (5, &c.bucket_count),
        (7, &c.bucket_start),
        (8, &p.bucket_particles),
        (9, &s.bond_inc_offsets),
        (10, &s.bond_inc),
        (11, &s.bond_broken),
        (26, &s.bond_pair),
        (12, &c.pair_count),
        (13, &c.pair_start),
        (14, &p.pair_j),
        (15, &p.pair_spring),
        (16, &p.old_start),
        (17, &p.old_j),
        (18, &p.old_spring),
        (19, &c.rev_count),
        (20, &c.rev_start),
        (22, &p.rev_slot),
        (23, &s.moved),
        (24, full_args),
        (25, build_args),
    ];
    let make = |entry: &str, uses: &[u32]| {
        let k = Kernel::auto(gpu, "neighbors", WGSL, entry);
        let g = k.bind_used(gpu, &buffers, uses);
        (k, g)
    };
    vec![
        make("save_old", &[0, 3, 5, 13, 14, 15, 16, 17, 18, 19]),
        make("bin", &[0, 1, 3, 5]),
        // scan: bucket counts → bucket starts
        make("scatter", &[0, 1, 3, 5, 7, 8]),
        make("sort_buckets", &[0, 3, 7, 8]),
        make("count_pairs", &[0, 1, 2, 3, 7, 8, 9, 10, 11, 12, 14, 26]),
        // scan: pair counts → pair starts
        make(
            "write_pairs",
            &[0, 1, 2, 3, 7, 8, 9, 10, 11, 13, 14, 19, 23, 26],
        ),
        make("carry_springs", &[0, 3, 13, 14, 15, 16, 17, 18]),
        // scan: reverse counts → reverse starts
        make("scatter_rev", &[0, 3, 13, 14, 19, 20, 22]),
        make("sort_rev", &[0, 3, 13, 20, 22]),
        make("finish_build", &[3]),
        make("decide", &[0, 3, 24, 25]),
    ]
}

/// Reads the status words.
pub fn read_status(gpu: &Gpu, s: &DeviceState) -> Result<Vec<u32>, GpuError> {
    kernel::read::<u32>(gpu, &s.status, status::WORDS)
}
