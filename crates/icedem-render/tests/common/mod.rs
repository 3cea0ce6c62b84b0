//! A small results folder whose picture is known, and the GPU-or-skip rule of the GPU tests.
#![allow(dead_code)]

use std::path::Path;

use glam::DVec3;
use icedem::output::frame_store::FrameRef;
use icedem::output::{AnimationWriter, FrameStoreWriter};

/// A drawing device, or `None` (the test skips) when there is none and
/// `ICEDEM_REQUIRE_GPU` is unset; with it set, a missing device fails the test.
pub fn device() -> Option<(wgpu::Device, wgpu::Queue, String)> {
    match icedem_render::headless::device() {
        Ok(d) => Some(d),
        Err(e) if std::env::var_os("ICEDEM_REQUIRE_GPU").is_none() => {
            eprintln!("skipped: {e}");
            None
        }
        Err(e) => panic!("ICEDEM_REQUIRE_GPU is set but: {e}"),
    }
}

/// Particle speeds of the fixture, particle k moving at `SPEEDS[k]` m/s along x.
pub const SPEEDS: [f64; 4] = [0.0, 1.0, 2.0, 3.0];
/// Particle diameter of the fixture [m].
pub const DIAMETER: f64 = 0.6;
/// The particles' centres: a row along x at y = 0, z = 0.1.
pub fn particle(k: usize) -> DVec3 {
    DVec3::new(-3.0 + k as f64, 0.0, 0.1)
}
/// The structure: a square plate 1 m × 1 m at z = −0.2 (under the still water), centred here.
pub const PLATE_CENTRE: DVec3 = DVec3::new(2.0, 0.0, -0.2);
/// Frames of the fixture, 0.1 s apart.
pub const FRAMES: usize = 5;

/// Writes the fixture folder: a frame store of four particles in a row (speeds [`SPEEDS`]),
/// the plate in `ANIMATION_3D.DAT`'s header, and small time histories.
pub fn write_folder(dir: &Path) {
    let c = PLATE_CENTRE;
    let vertices = [
        c + DVec3::new(-0.5, -0.5, 0.0),
        c + DVec3::new(0.5, -0.5, 0.0),
        c + DVec3::new(0.5, 0.5, 0.0),
        c + DVec3::new(-0.5, 0.5, 0.0),
    ];
    let triangles = [[0, 1, 2], [0, 2, 3]];
    AnimationWriter::create(&dir.join("ANIMATION_3D.DAT"), &vertices, &triangles)
        .unwrap()
        .finish()
        .unwrap();
    let n = SPEEDS.len();
    let mut w = FrameStoreWriter::create(&dir.join("frames.bin"), n).unwrap();
    for f in 0..FRAMES {
        let t = f as f64 * 0.1;
        let positions: Vec<DVec3> = (0..n).map(particle).collect();
        let velocities: Vec<DVec3> = SPEEDS.iter().map(|&s| DVec3::new(s, 0.0, 0.0)).collect();
        w.write_frame(&FrameRef {
            time: t,
            step: f as u64 * 100,
            structure_displacement: DVec3::ZERO,
            positions: &positions,
            velocities: &velocities,
            angular_velocities: &vec![DVec3::ZERO; n],
            diameters: &vec![DIAMETER; n],
            bodies: &vec![0; n],
            broken_bonds: &vec![0; n],
        })
        .unwrap();
    }
    w.finish().unwrap();
    let mut force = String::from("time_s,fx_N,fy_N,fz_N,mx_Nm,my_Nm,mz_Nm\n");
    let mut bonds =
        String::from("time_s,intact,broken,broken_tension,broken_shear,broken_compression\n");
    for i in 0..50 {
        let t = i as f64 * 0.01;
        force.push_str(&format!(
            "{t},{},0,{},0,0,0\n",
            1e5 * (t * 20.0).sin().abs(),
            1e4 * t
        ));
        bonds.push_str(&format!(
            "{t},{},{},{},{},0\n",
            100 - i,
            i,
            i / 2,
            i - i / 2
        ));
    }
    std::fs::write(dir.join("ice_force.csv"), force).unwrap();
    std::fs::write(dir.join("bonds.csv"), bonds).unwrap();
    std::fs::write(
        dir.join("bond_breaks.csv"),
        "time_s,x_m,y_m,z_m,mode,particle_a,particle_b\n0.05,-2.5,0,0.1,tension,0,1\n0.25,-1.5,0,0.1,shear,1,2\n",
    )
    .unwrap();
}
