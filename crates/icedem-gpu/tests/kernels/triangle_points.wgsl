// Test kernel: closest_point_on_triangle of triangle.wgsl over arrays of cases
// (parity_structure.rs).

struct Case {
    p: vec4<f32>,
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
}

struct Out {
    point: vec4<f32>,
    feature: vec4<u32>,
}

struct Globals {
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<storage, read> cases: array<Case>;
@group(0) @binding(1) var<storage, read_write> outs: array<Out>;
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = cases[i];
    let cp = closest_point_on_triangle(q.p.xyz, q.a.xyz, q.b.xyz, q.c.xyz);
    outs[i] = Out(vec4<f32>(cp.point, 0.0), vec4<u32>(cp.feature, 0u, 0u, 0u));
}
