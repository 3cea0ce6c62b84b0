// Test kernel: sphere_contact of contact.wgsl over arrays of pairs (parity_contact.rs).

struct Pair {
    cell_a: vec4<i32>,
    offset_a: vec4<f32>, // w: radius A
    cell_b: vec4<i32>,
    offset_b: vec4<f32>, // w: radius B
    va: vec4<f32>,
    vb: vec4<f32>,
    wa: vec4<f32>,
    wb: vec4<f32>,
    spring: vec4<f32>,
}

struct Out {
    force_a: vec4<f32>, // w: 1 when in contact
    torque_a: vec4<f32>,
    torque_b: vec4<f32>,
    spring: vec4<f32>,
}

struct Globals {
    params: ContactParams,
    dt: f32,
    l: f32,
    count: u32,
    pad: u32,
}

@group(0) @binding(0) var<storage, read> pairs: array<Pair>;
@group(0) @binding(1) var<storage, read_write> outs: array<Out>;
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = pairs[i];
    let d = relative(q.cell_a.xyz, q.offset_a.xyz, q.cell_b.xyz, q.offset_b.xyz, g.l);
    var spring = q.spring.xyz;
    var load = PairLoad(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    let touching = sphere_contact(g.params, d, q.offset_a.w, q.offset_b.w, q.va.xyz, q.vb.xyz, q.wa.xyz, q.wb.xyz, &spring, g.dt, &load);
    outs[i] = Out(vec4<f32>(load.force_a, select(0.0, 1.0, touching)), vec4<f32>(load.torque_a, 0.0), vec4<f32>(load.torque_b, 0.0), vec4<f32>(spring, 0.0));
}
