// Test kernel: local_damping of integrate.wgsl over arrays of forces and velocities
// (parity_integrate.rs).

struct Case {
    f: vec4<f32>, // w: α [-]
    v: vec4<f32>,
}

struct Globals {
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<storage, read> cases: array<Case>;
@group(0) @binding(1) var<storage, read_write> outs: array<vec4<f32>>;
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = cases[i];
    outs[i] = vec4<f32>(local_damping(q.f.xyz, q.v.xyz, q.f.w), 0.0);
}
