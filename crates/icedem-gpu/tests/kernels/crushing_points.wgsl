// Test kernel: patch_area and shrink of crushing.wgsl over arrays of particles
// (parity_crushing.rs).

struct Out {
    // (patch area [m²], radius [m], scale [-], remaining [-]).
    a: vec4<f32>,
    // (removed 0/1, 0, 0, 0).
    b: vec4<u32>,
}

struct Globals {
    count: u32,
    removal_fraction: f32,
    pad0: u32,
    pad1: u32,
}

// (r [m], overlap [m], remaining [-], lost [m³]).
@group(0) @binding(0) var<storage, read> cases: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> outs: array<Out>;
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = cases[i];
    let s = shrink(q.x, q.z, q.w, g.removal_fraction);
    outs[i] = Out(vec4<f32>(patch_area(q.x, q.y), s.radius, s.scale, s.remaining), vec4<u32>(select(0u, 1u, s.removed), 0u, 0u, 0u));
}
