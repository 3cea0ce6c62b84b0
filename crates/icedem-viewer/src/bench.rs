//! The viewer's benchmark (`icedem bench --viewer`): frames per second of drawing N
//! particles, of playing them (each frame read from the store, coloured, uploaded and
//! drawn), and the time from opening a results folder of a given size to its first frame
//! drawn. The frames are synthetic (a plate of spheres in a grid, moving), written to a
//! temporary folder with the run's own frame-store writer.

use std::path::Path;
use std::time::Instant;

use glam::DVec3;
use icedem::output::frame_store::{frame_bytes, Frame, FrameRef};
use icedem::output::FrameStoreWriter;

use icedem_render::headless::{device, RenderError};
use icedem_render::render::{Renderer, Target};
use icedem_render::scene::{structure_offset, Look, Scene, Staged};
use icedem_render::source::Results;

/// One measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Particles per frame [-].
    pub particles: usize,
    /// Picture size [pixels].
    pub size: (u32, u32),
    /// Frames per second drawing the same frame from a moving camera [1/s].
    pub draw_fps: f64,
    /// Frames per second playing frame after frame from the store [1/s].
    pub play_fps: f64,
}

/// Writes `frames` frames of a plate of `n` spheres (0.1 m apart, two layers) to `dir`.
pub fn write_plate(dir: &Path, n: usize, frames: usize) -> Result<(), RenderError> {
    let fail = |e: std::io::Error| RenderError::Write {
        path: dir.join("frames.bin"),
        why: e.to_string(),
    };
    let side = ((n as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let positions: Vec<DVec3> = (0..n)
        .map(|i| {
            let layer = i / (side * side);
            let j = i % (side * side);
            DVec3::new(
                (j % side) as f64 * 0.1,
                (j / side) as f64 * 0.1,
                layer as f64 * 0.1,
            )
        })
        .collect();
    let mut w = FrameStoreWriter::create(&dir.join("frames.bin"), n).map_err(fail)?;
    for f in 0..frames {
        let shift = DVec3::new(0.01 * f as f64, 0.0, 0.0);
        let p: Vec<DVec3> = positions.iter().map(|&q| q + shift).collect();
        let v: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new(1.0 + (i % 7) as f64 * 0.1, 0.0, 0.0))
            .collect();
        w.write_frame(&FrameRef {
            time: f as f64 * 0.1,
            step: f as u64,
            structure_displacement: DVec3::ZERO,
            positions: &p,
            velocities: &v,
            angular_velocities: &v,
            diameters: &vec![0.1; n],
            bodies: &vec![0; n],
            broken_bonds: &vec![0; n],
        })
        .map_err(fail)?;
    }
    w.finish().map_err(fail)
}

fn finish(device: &wgpu::Device) -> Result<(), RenderError> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| RenderError::Draw(e.to_string()))
}

/// Measures drawing and playing `n` particles at `size` for `frames` frames each.
pub fn measure(n: usize, size: (u32, u32), frames: usize) -> Result<Row, RenderError> {
    let dir = tempfile_dir()?;
    let play_frames = 4.min(frames.max(2));
    write_plate(dir.path(), n, play_frames)?;
    let (device, queue, _) = device()?;
    let mut results = Results::open(dir.path())?;
    let mut frame = Frame::default();
    results.read_frame(0, &mut frame)?;
    let scene = Scene::new(&results, &frame);
    let mut renderer = Renderer::new(&device, &queue);
    scene.upload_static(&results, &mut renderer);
    let target = Target::new(&device, size.0, size.1);
    let look = Look::default();
    let mut staged = Some(Staged::stage(
        &scene,
        &results,
        0,
        &frame,
        &look,
        &mut renderer,
        None,
    ));
    let mut camera = scene.camera(icedem_render::camera::View::Iso, aspect(&target));
    // Warm-up: pipelines compiled, buffers allocated.
    renderer.render(&target, &camera, &look.style, structure_offset(&frame), 0);
    finish(&device)?;
    let t0 = Instant::now();
    for _ in 0..frames {
        camera.orbit(0.01, 0.0);
        renderer.render(&target, &camera, &look.style, structure_offset(&frame), 0);
        finish(&device)?;
    }
    let draw_fps = frames as f64 / t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    for k in 0..frames {
        results.read_frame(k % play_frames, &mut frame)?;
        staged = Some(Staged::stage(
            &scene,
            &results,
            k % play_frames,
            &frame,
            &look,
            &mut renderer,
            staged.take(),
        ));
        renderer.render(&target, &camera, &look.style, structure_offset(&frame), 0);
        finish(&device)?;
    }
    let play_fps = frames as f64 / t0.elapsed().as_secs_f64();
    Ok(Row {
        particles: n,
        size,
        draw_fps,
        play_fps,
    })
}

/// The time to the first frame of a results folder of about `bytes` bytes of frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Opening {
    /// Size of `frames.bin` [bytes].
    pub bytes: u64,
    /// Particles per frame [-].
    pub particles: usize,
    /// Frames in the store [-].
    pub frames: usize,
    /// Opening the folder: header, index, structure, time histories [s].
    pub open_s: f64,
    /// Then reading, colouring and drawing the first frame [s].
    pub first_frame_s: f64,
    /// Creating the GPU device, before either (the window does it once at start) [s].
    pub device_s: f64,
}

/// Writes a store of about `bytes` bytes of `n`-particle frames and times opening it.
pub fn opening(bytes: u64, n: usize, size: (u32, u32)) -> Result<Opening, RenderError> {
    let per = frame_bytes(n as u64).unwrap_or(u64::MAX).max(1);
    let frames = (bytes / per).max(1) as usize;
    let dir = tempfile_dir()?;
    write_plate(dir.path(), n, frames)?;
    let t = Instant::now();
    let (device, queue, _) = device()?;
    let device_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut results = Results::open(dir.path())?;
    let open_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut frame = Frame::default();
    results.read_frame(0, &mut frame)?;
    let scene = Scene::new(&results, &frame);
    let mut renderer = Renderer::new(&device, &queue);
    scene.upload_static(&results, &mut renderer);
    let look = Look::default();
    let _staged = Staged::stage(&scene, &results, 0, &frame, &look, &mut renderer, None);
    let target = Target::new(&device, size.0, size.1);
    renderer.render(
        &target,
        &scene.camera(icedem_render::camera::View::Iso, aspect(&target)),
        &look.style,
        structure_offset(&frame),
        0,
    );
    finish(&device)?;
    let first_frame_s = t.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(dir.path().join("frames.bin"))
        .map(|m| m.len())
        .unwrap_or(0);
    Ok(Opening {
        bytes,
        particles: n,
        frames,
        open_s,
        first_frame_s,
        device_s,
    })
}

/// A temporary folder for the benchmark's frames (removed when dropped).
fn tempfile_dir() -> Result<tempfile::TempDir, RenderError> {
    tempfile::Builder::new()
        .prefix("icedem-viewer-bench-")
        .tempdir()
        .map_err(|e| RenderError::Write {
            path: std::env::temp_dir(),
            why: e.to_string(),
        })
}

/// Width / height of `target`, for a camera fitted to it.
fn aspect(target: &Target) -> f32 {
    let (w, h) = target.size();
    w as f32 / h.max(1) as f32
}
