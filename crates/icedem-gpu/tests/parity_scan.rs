//! Rule pinned: the GPU prefix sum equals the CPU's for one, two and three levels of blocks,
//! and does nothing while its gate word is clear.

mod common;

use common::*;
use icedem_gpu::kernel;
use icedem_gpu::stages::scan::{Scan, ScanKernels};
use rand::Rng;

fn scan_on_gpu(gpu: &icedem_gpu::Gpu, counts: &[u32], gate: u32) -> Vec<u32> {
    let k = ScanKernels::new(gpu);
    let c = kernel::storage(gpu, "counts", counts).unwrap();
    let s = kernel::zeroed::<u32>(gpu, "starts", counts.len() + 1).unwrap();
    let g = kernel::storage(gpu, "gate", &[gate, 0, 0, 0]).unwrap();
    let scan = Scan::new(gpu, &k, &c, &s, counts.len() as u32, &g).unwrap();
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        scan.record(&k, &mut pass);
    }
    gpu.queue.submit([enc.finish()]);
    kernel::read::<u32>(gpu, &s, counts.len() + 1).unwrap()
}

#[test]
fn prefix_sum_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let mut r = rng(1);
    // 1 block, 2 levels, 3 levels (256² = 65,536 < 70,001).
    for n in [200usize, 5_000, 70_001] {
        let counts: Vec<u32> = (0..n).map(|_| r.random_range(0..20)).collect();
        let mut want = vec![0u32; n + 1];
        for k in 0..n {
            want[k + 1] = want[k] + counts[k];
        }
        assert_eq!(scan_on_gpu(&gpu, &counts, 1), want, "n = {n}");
    }
}

#[test]
fn prefix_sum_waits_for_its_gate() {
    let Some(gpu) = gpu() else { return };
    assert!(scan_on_gpu(&gpu, &[3; 1000], 0).iter().all(|&v| v == 0));
}
