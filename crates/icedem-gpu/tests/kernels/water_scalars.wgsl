// Test kernel: ramp, sphere_submerged_fraction and prism_submerged_fraction of water.wgsl
// on scalar inputs (parity_water.rs).

struct Globals {
    duration: f32,
    count: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<storage, read> inputs: array<vec4<f32>>; // z [m], r [m], h [m], t [s]
@group(0) @binding(1) var<storage, read_write> outs: array<vec4<f32>>; // sphere, prism, ramp
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = inputs[i];
    outs[i] = vec4<f32>(sphere_submerged_fraction(q.x, q.y), prism_submerged_fraction(q.x, q.z), ramp(q.w, g.duration), 0.0);
}
