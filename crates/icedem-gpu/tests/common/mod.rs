//! Shared by the parity tests: opening the GPU, seeded random vectors, tolerances.
#![allow(dead_code)]

use glam::DVec3;
use icedem_gpu::Gpu;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The GPU, or `None` with a note on stderr when the machine has none.
///
/// CI installs lavapipe, and `ICEDEM_REQUIRE_GPU=1` (set by `.ci/run`) turns a missing
/// adapter into a failure, so the parity tests cannot pass there by skipping.
pub fn gpu() -> Option<Gpu> {
    // Never fall back to OpenGL silently (DESIGN.md).
    match Gpu::open_backends(wgpu::Backends::VULKAN) {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("ICEDEM_REQUIRE_GPU").is_none() => {
            eprintln!("skipped: {e}");
            None
        }
        Err(e) => panic!("ICEDEM_REQUIRE_GPU is set but: {e}"),
    }
}

/// A seeded generator.
pub fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

/// A vector with components uniform in [−s, s].
pub fn vec(r: &mut Pcg64, s: f64) -> DVec3 {
    DVec3::new(
        r.random_range(-s..=s),
        r.random_range(-s..=s),
        r.random_range(-s..=s),
    )
}

/// A unit vector, uniform on the sphere.
pub fn unit(r: &mut Pcg64) -> DVec3 {
    loop {
        let v = vec(r, 1.0);
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

/// `[x, y, z, w]` of a vector, in f32.
pub fn v4(v: DVec3, w: f32) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w]
}

/// The vector of `[x, y, z, _]`.
pub fn dv(v: [f32; 4]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

/// A `[f32; 3]` as a DVec3.
pub fn dv3(v: [f32; 3]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

/// The spacing of f32 numbers at |x| [unit of x]: 2^(⌊log₂|x|⌋ − 23), the smallest normal's
/// for |x| below it. Half of it bounds the rounding of one f32 operation with result x.
pub fn ulp32(x: f64) -> f64 {
    let x = x.abs().max(f32::MIN_POSITIVE as f64);
    2f64.powi(x.log2().floor() as i32 - 23)
}

/// Runs the entry point `main` of the test kernel `kernel` (composed with the WGSL library,
/// `icedem_gpu::shader`) over `inputs`: the inputs at binding 0, one `O` per input at binding 1 (returned),
/// the uniform `globals` at binding 2.
pub fn run_kernel<I: bytemuck::Pod, O: bytemuck::Pod, G: bytemuck::Pod>(
    gpu: &Gpu,
    label: &str,
    kernel: &str,
    inputs: &[I],
    globals: &G,
) -> Vec<O> {
    use icedem_gpu::kernel::{self, Access, Kernel};
    let k = Kernel::new(
        gpu,
        label,
        kernel,
        "main",
        &[Access::Read, Access::ReadWrite, Access::Uniform],
    );
    let input = kernel::storage(gpu, label, inputs).unwrap();
    let output = kernel::zeroed::<O>(gpu, label, inputs.len()).unwrap();
    let u = kernel::uniform(gpu, label, globals);
    let group = k.bind(gpu, &[&input, &output, &u]);
    k.run(gpu, &group, inputs.len() as u32);
    kernel::read::<O>(gpu, &output, inputs.len()).unwrap()
}

/// The level-cone template's sheet cut to 1.5 m × 1.5 m in front of the cone, drifting at
/// full speed from the start, 5 mm from touching it (as the CPU golden test cuts it), with
/// the elastic contact (`crushing = false`): its sheet breaks within the tests' few thousand
/// steps; the crushing contact has its own parity tests (parity_crushing.rs).
pub fn level_cone_case() -> icedem::model::Model {
    use icedem::assemble::build;
    use icedem::scenario::{self, templates};
    let t = templates::find("level-cone").expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let mut s = scenario::parse(&text, "level-cone.toml").expect("template validates");
    s.element.crushing = None;
    build(&touching(s)).expect("builds")
}

/// A template's level sheet cut to 1.5 m × 1.5 m (front edge and centre kept), drifting at
/// full speed from the start, and moved towards the structure until it would overlap it,
/// then 5 mm back.
pub fn touching(mut s: icedem::scenario::Scenario) -> icedem::scenario::Scenario {
    use icedem::assemble::build;
    let level = s.ice.level.as_mut().expect("level ice");
    let front = level.position[0] + level.length;
    let centre = level.position[1] + 0.5 * level.width;
    level.ramp_time = 0.0;
    level.length = 1.5;
    level.width = 1.5;
    level.position = [front - 1.5, centre - 0.75];
    for _ in 0..400 {
        let mut next = s.clone();
        next.ice.level.as_mut().unwrap().position[0] += 0.01;
        if build(&next).is_err() {
            s.ice.level.as_mut().unwrap().position[0] -= 0.005;
            break;
        }
        s = next;
    }
    s
}

/// How far a centre is moved to probe whether its CPU contacts are a near tie [m].
pub const TIE_PROBE: f64 = 2e-6;

/// The features the CPU finds for a sphere at `c` in the mesh frame.
pub fn features(
    mesh: &icedem::model::mesh::TriMesh,
    grid: &icedem::model::mesh_grid::MeshGrid,
    c: DVec3,
    r: f64,
    found: &mut Vec<icedem::model::mesh_grid::MeshContact>,
) -> Vec<u32> {
    icedem::model::mesh_grid::sphere_mesh_contacts(mesh, grid, c, r, found);
    found.iter().map(|k| k.feature).collect()
}

/// Whether the CPU's contacts of a sphere at `c` change when it moves by [`TIE_PROBE`].
pub fn near_tie(
    mesh: &icedem::model::mesh::TriMesh,
    grid: &icedem::model::mesh_grid::MeshGrid,
    c: DVec3,
    r: f64,
    found: &mut Vec<icedem::model::mesh_grid::MeshContact>,
) -> bool {
    let base = features(mesh, grid, c, r, found);
    [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        -DVec3::X,
        -DVec3::Y,
        -DVec3::Z,
    ]
    .iter()
    .any(|d| features(mesh, grid, c + TIE_PROBE * *d, r, found) != base)
}

/// A mesh query's contact as the wall contact law takes it.
pub fn wall_touch(
    mc: &icedem::model::mesh_grid::MeshContact,
) -> icedem::physics::wall_contact::WallTouch {
    icedem::physics::wall_contact::WallTouch {
        feature: mc.feature,
        point: mc.point,
        normal: mc.normal,
        overlap: mc.overlap,
    }
}
