//! Rule pinned: the GPU's pair list holds exactly the pairs the CPU's neighbour search finds
//! (|xi − xj| < ri + rj + skin, i < j, not held by an intact bond), for a bonded sheet whose
//! particles are jittered so that unbonded neighbours come within reach, near the origin and
//! 1 km from it; and the list is the same, in the same order, when built twice.

mod common;

use common::*;
use glam::DVec3;
use icedem::assemble::build;
use icedem::model::neighbors::pairs_within;
use icedem::model::Model;
use icedem::scenario::{self, templates};
use icedem_gpu::stages::neighbors::{read_status, Neighbors};
use icedem_gpu::state::{status, DeviceState};
use rand::Rng;
use std::collections::HashSet;

/// The level-cone template's sheet cut to 2 m × 1.5 m, its particles moved by `shift` [m] and
/// jittered by up to ±0.15·d, with a skin of 0.6·d (so that the diagonal neighbours of the
/// cubic lattice, which hold no bond, are within reach).
fn model(seed: u64, shift: DVec3) -> Model {
    let t = templates::find("level-cone").expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let mut s = scenario::parse(&text, "level-cone.toml").expect("template validates");
    let level = s.ice.level.as_mut().expect("level ice");
    level.length = 2.0;
    level.width = 1.5;
    let mut m = build(&s).expect("builds");
    m.skin = 0.6 * 2.0 * m.particles[0].radius;
    let mut r = rng(seed);
    for p in &mut m.particles {
        let d = 2.0 * p.radius;
        p.position += shift + vec(&mut r, 0.15 * d);
        p.radius *= r.random_range(0.9..1.0);
    }
    m
}

fn cpu_pairs(m: &Model) -> HashSet<[u32; 2]> {
    let x: Vec<DVec3> = m.particles.iter().map(|p| p.position).collect();
    let r: Vec<f64> = m.particles.iter().map(|p| p.radius).collect();
    let bonded: HashSet<[u32; 2]> = m.bonds.iter().cloned().collect();
    pairs_within(&x, &r, m.skin, |i, j| !bonded.contains(&[i, j]))
        .into_iter()
        .collect()
}

fn gpu_pairs(gpu: &icedem_gpu::Gpu, m: &Model) -> Vec<[u32; 2]> {
    let s = DeviceState::new(gpu, m, &vec![0; m.bonds.len()]).unwrap();
    let r_max = m.particles.iter().map(|p| p.radius).fold(0.0, f64::max);
    let nb = Neighbors::new(gpu, &s, r_max, 8 * s.n).unwrap();
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        nb.record_decide(&mut pass);
        nb.record(&mut pass);
    }
    gpu.queue.submit([enc.finish()]);
    let st = read_status(gpu, &s).unwrap();
    assert_eq!(st[status::OVERFLOW], 0);
    assert_eq!(st[status::REBUILD], 0, "the build clears its request");
    assert_eq!(st[status::REBUILDS], 1);
    let pairs = nb.pairs(gpu).unwrap();
    assert_eq!(st[status::PAIRS] as usize, pairs.len());
    pairs
}

#[test]
fn gpu_pair_list_equals_the_cpu_search() {
    let Some(gpu) = gpu() else { return };
    for shift in [DVec3::ZERO, DVec3::new(1000.0, -1000.0, 0.0)] {
        let m = model(3, shift);
        let cpu = cpu_pairs(&m);
        let list = gpu_pairs(&gpu, &m);
        let got: HashSet<[u32; 2]> = list.iter().cloned().collect();
        assert_eq!(got.len(), list.len(), "a pair listed twice");
        // Pairs within 10⁻⁶ m of the reach may fall either way in f32; none is expected here,
        // but they would not be an error.
        let x: Vec<DVec3> = m.particles.iter().map(|p| p.position).collect();
        let r: Vec<f64> = m.particles.iter().map(|p| p.radius).collect();
        let marginal = |p: &[u32; 2]| {
            let (i, j) = (p[0] as usize, p[1] as usize);
            ((x[j] - x[i]).length() - (r[i] + r[j] + m.skin)).abs() < 1e-6
        };
        let missing: Vec<_> = cpu.difference(&got).filter(|p| !marginal(p)).collect();
        let extra: Vec<_> = got.difference(&cpu).filter(|p| !marginal(p)).collect();
        assert!(
            missing.is_empty(),
            "GPU missed {} pairs, e.g. {:?}",
            missing.len(),
            missing.first()
        );
        assert!(
            extra.is_empty(),
            "GPU found {} extra pairs, e.g. {:?}",
            extra.len(),
            extra.first()
        );
        assert!(
            cpu.len() > 1000,
            "the jitter must bring unbonded pairs into reach: {}",
            cpu.len()
        );
        eprintln!(
            "shift {shift}: {} particles, {} bonds, {} pairs",
            m.particles.len(),
            m.bonds.len(),
            list.len()
        );
    }
}

#[test]
fn gpu_pair_list_is_the_same_built_twice() {
    let Some(gpu) = gpu() else { return };
    let m = model(5, DVec3::ZERO);
    assert_eq!(gpu_pairs(&gpu, &m), gpu_pairs(&gpu, &m));
}
