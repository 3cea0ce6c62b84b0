//! Rule pinned: a GPU run's checkpoint (the CPU engine's EngineState) holds the GPU state
//! exactly (positions, velocities, bond states, pairs and their springs, wall history), a
//! GPU resume from it repeats itself bit for bit, and the CPU engine resumes it too.

mod common;

use common::*;
use icedem::engine::Simulation;
use icedem::model::state::EngineState;
use icedem::model::Model;
use icedem_gpu::engine::GpuEngine;

use common::level_cone_case as case;

fn resumed(m: &Model, state: &EngineState, steps: u64) -> (Vec<f64>, EngineState) {
    let mut e = GpuEngine::new(gpu().unwrap(), m).unwrap();
    e.restore_state(state).unwrap();
    e.advance(steps, |_, _| true).unwrap();
    let fx = e.take_probes().iter().map(|p| p.force.x).collect();
    (fx, e.engine_state().unwrap())
}

#[test]
fn gpu_checkpoint_round_trip_and_resume() {
    if gpu().is_none() {
        return;
    }
    let m = case();
    // Into contact, with bonds broken and contact pairs in the list.
    let mut e = GpuEngine::new(gpu().unwrap(), &m).unwrap();
    e.advance(2600, |_, _| true).unwrap();
    let saved = e.engine_state().unwrap();
    assert!(
        saved.bond_intact.iter().any(|b| !b),
        "the case must have broken bonds"
    );
    assert!(!saved.pairs.is_empty(), "the case must have contact pairs");
    assert!(
        saved.wall_slot.iter().any(|&f| f != u32::MAX),
        "and structure contacts"
    );

    // Restored and read back at once: the same state, but for the Verlet reference (kept as
    // an f32 move on the device) and the rebuild a restore asks for.
    let mut f = GpuEngine::new(gpu().unwrap(), &m).unwrap();
    f.restore_state(&saved).unwrap();
    let back = f.engine_state().unwrap();
    let strip = |s: &EngineState| EngineState {
        reference: Vec::new(),
        rebuild: false,
        ..s.clone()
    };
    assert!(
        strip(&back) == strip(&saved),
        "the state changed through the checkpoint"
    );
    let dref = back
        .reference
        .iter()
        .zip(&saved.reference)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    assert!(dref < 1e-9, "reference moved by {dref} m");

    // Two GPU resumes from it: the same bits.
    let (fx_a, a) = resumed(&m, &saved, 800);
    let (fx_b, b) = resumed(&m, &saved, 800);
    assert_eq!(fx_a, fx_b);
    assert!(a == b, "two resumes from one checkpoint differ");

    // The CPU resumes it too, to the same loads within the parity tolerance of
    // parity_level_cone.rs.
    let mut cpu = Simulation::new(&m, 1).unwrap();
    cpu.restore_state(saved.clone()).unwrap();
    let mut fx_c = Vec::new();
    cpu.run(800, |_, p| fx_c.push(p.force.x));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (ga, ca) = (mean(&fx_a), mean(&fx_c));
    eprintln!("mean Fx after the resume: GPU {ga:.1} N, CPU {ca:.1} N");
    assert!((ga - ca).abs() < 0.05 * ca.abs().max(1.0), "{ga} vs {ca}");
}
