//! Rule pinned: a bonded sheet drifting on the water under its anchors, stepped by the GPU
//! engine, follows the CPU engine within stated tolerances (positions, velocities, intact
//! bonds), and the same GPU run twice gives the same bits.

mod common;

use common::*;
use glam::DVec3;
use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::model::Model;
use icedem::scenario::{self, templates};
use icedem_gpu::engine::GpuEngine;

/// The level-cone template's sheet cut to 2 m × 1.5 m and moved 10 m back from the cone, so
/// that it meets nothing in the steps run.
fn sheet() -> Model {
    let t = templates::find("level-cone").expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let mut s = scenario::parse(&text, "level-cone.toml").expect("template validates");
    let level = s.ice.level.as_mut().expect("level ice");
    level.length = 2.0;
    level.width = 1.5;
    level.position[0] -= 10.0;
    build(&s).expect("builds")
}

fn run_gpu(m: &Model, steps: u64) -> (Vec<DVec3>, Vec<DVec3>, usize) {
    let gpu = gpu().expect("checked by the caller");
    let mut e = GpuEngine::new(gpu, m).unwrap();
    e.advance(steps, |_, _| true).unwrap();
    let x = e.positions().unwrap();
    let v = e.read_vectors(&e.state.velocity).unwrap();
    let intact = e.bond_intact.iter().filter(|&&b| b).count();
    (x, v, intact)
}

#[test]
fn gpu_sheet_follows_the_cpu() {
    if gpu().is_none() {
        return;
    }
    let m = sheet();
    let steps = 2000;
    let mut cpu = Simulation::new(&m, 1).unwrap();
    cpu.run(steps, |_, _| {});
    let (x, v, intact) = run_gpu(&m, steps);
    let dx = x
        .iter()
        .zip(&cpu.position)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    let dv = v
        .iter()
        .zip(&cpu.velocity)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    let vmax = cpu.velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
    eprintln!(
        "{} particles, {steps} steps: |Δx| ≤ {dx:.2e} m, |Δv| ≤ {dv:.2e} m/s (v up to {vmax:.3} m/s), intact {intact} / CPU {}",
        m.particles.len(),
        cpu.intact_bonds()
    );
    assert_eq!(intact, cpu.intact_bonds());
    // Tolerances: f32 forces in a stiff lattice (the bonds' vibration period is a few dozen
    // steps) drift from the f64 run at the level of the sheet's vibration as it settles on
    // the water. Measured on lavapipe: |Δx| ≤ 5.4·10⁻⁶ m and |Δv| ≤ 1.2·10⁻³ m/s at 1 m/s after
    // 2,000 steps; the bounds are twice that.
    assert!(dx < 1e-5, "positions differ by {dx} m");
    assert!(
        dv < 2.5e-3 * vmax.max(0.01),
        "velocities differ by {dv} m/s"
    );
}

#[test]
fn gpu_run_twice_gives_the_same_bits() {
    if gpu().is_none() {
        return;
    }
    let m = sheet();
    let a = run_gpu(&m, 300);
    let b = run_gpu(&m, 300);
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
}

/// The brash-channel template cut to a 3 m × 2 m field: a model without anchors (whose GPU
/// buffer is empty) of separate bonded clusters.
fn brash() -> Model {
    let t = templates::find("brash-channel").expect("shipped template");
    let mut s = scenario::parse(t.source, "brash-channel.toml").expect("template validates");
    let b = s.ice.brash.as_mut().expect("brash");
    b.length = 3.0;
    b.width = 2.0;
    b.position = [-8.0, -1.0];
    build(&s).expect("builds")
}

#[test]
fn gpu_brash_field_without_anchors_follows_the_cpu() {
    // Rule pinned too: a model with no anchors loads on the GPU (an empty array still binds
    // one element's size).
    if gpu().is_none() {
        return;
    }
    let m = brash();
    assert!(m.anchors.is_empty());
    let steps = 2000;
    let mut cpu = Simulation::new(&m, 1).unwrap();
    cpu.run(steps, |_, _| {});
    let (x, _, intact) = run_gpu(&m, steps);
    let dx = x
        .iter()
        .zip(&cpu.position)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    eprintln!(
        "{} particles, {steps} steps: |Δx| ≤ {dx:.2e} m",
        m.particles.len()
    );
    assert_eq!(intact, cpu.intact_bonds());
    assert!(dx < 1e-5, "positions differ by {dx} m");
}

#[test]
fn gpu_refuses_the_pressure_area_law_of_the_crushing_contact_with_the_way_out() {
    // Rule pinned: the crushing contact (SPEC §2.4b) runs on the GPU with a constant crushing
    // pressure; a pressure–area law (its pressure follows the width in contact of each step's
    // held contacts) has no WGSL twin, so a model with it is refused at load time naming
    // --backend cpu, never run without it.
    if gpu().is_none() {
        return;
    }
    let t = templates::find("level-cylinder").expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let constant = text.replace("[element]", "[element]\ncrushing = true");
    let s = scenario::parse(&constant, "level-cylinder.toml").expect("validates");
    let m = build(&s).expect("builds");
    assert!(m.crushing.is_some());
    assert!(
        GpuEngine::new(gpu().unwrap(), &m).is_ok(),
        "a constant pc runs"
    );
    let law = text.replace(
        "[element]",
        "[element]\ncrushing = true\npressure_area_exponent = -0.16",
    );
    let s = scenario::parse(&law, "level-cylinder.toml").expect("validates");
    let m = build(&s).expect("builds");
    let e = GpuEngine::new(gpu().unwrap(), &m)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("crushing contact")
            && e.contains("pressure–area law")
            && e.contains("--backend cpu"),
        "{e}"
    );
}

#[test]
fn gpu_refuses_a_composite_of_several_parts_and_runs_one_of_one() {
    // Rule pinned too: per-part loads exist on the CPU only, so a composite of several parts
    // is refused at load time with the way out (--backend cpu), never run with wrong part
    // loads; a composite of one part loads and follows the CPU.
    if gpu().is_none() {
        return;
    }
    let t = templates::find("jack-up").expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let s = scenario::parse(&text, "jack-up.toml").expect("template validates");
    let m = build(&s).expect("builds");
    let e = GpuEngine::new(gpu().unwrap(), &m)
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("composite of 4 parts (leg1, leg2, leg3, hull)")
            && e.ends_with("run it with --backend cpu"),
        "{e}"
    );
    // The jack-up with only its first leg: one part.
    let element = text.find("# Element (micro)").expect("element section");
    let element = text[..element].rfind("# ---").expect("its separator");
    let one = text.split("\n# Leg 2").next().unwrap().to_string() + "\n" + &text[element..];
    let mut s = scenario::parse(&one, "one-leg.toml").expect("one part validates");
    let level = s.ice.level.as_mut().unwrap();
    level.length = 2.0;
    level.width = 1.5;
    level.position = [-8.0, -2.25];
    let m = build(&s).expect("builds");
    assert_eq!(m.part_names, ["leg1"]);
    let steps = 500;
    let mut cpu = Simulation::new(&m, 1).unwrap();
    cpu.run(steps, |_, _| {});
    let (x, _, _) = run_gpu(&m, steps);
    let dx = x
        .iter()
        .zip(&cpu.position)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    assert!(dx < 1e-5, "positions differ by {dx} m");
}
