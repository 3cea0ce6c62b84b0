// Test kernel: wave_elevation, wave_velocity and wave_acceleration of wave.wgsl at points
// given as cell + offset, through water.wgsl's water_position (parity_water.rs).

struct Point {
    cell: vec4<i32>,
    offset: vec4<f32>,
}

struct Out {
    elevation: vec4<f32>, // x: η [m]
    velocity: vec4<f32>,
    acceleration: vec4<f32>,
}

struct Globals {
    wave: WaveKinematics,
    l: f32,
    t: f32,
    count: u32,
    pad: u32,
}

@group(0) @binding(0) var<storage, read> points: array<Point>;
@group(0) @binding(1) var<storage, read_write> outs: array<Out>;
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = points[i];
    let p = water_position(q.cell.xyz, q.offset.xyz, g.l);
    let eta = wave_elevation(g.wave, p.x, p.y, g.t);
    outs[i] = Out(vec4<f32>(eta, 0.0, 0.0, 0.0), vec4<f32>(wave_velocity(g.wave, p, g.t), 0.0), vec4<f32>(wave_acceleration(g.wave, p, g.t), 0.0));
}
