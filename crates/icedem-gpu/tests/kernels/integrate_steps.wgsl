// Test kernel: `steps` calls of advance of integrate.wgsl per particle under a constant
// acceleration, recording the range of the offsets and the cells crossed
// (parity_integrate.rs).

struct Particle {
    cell: vec4<i32>,
    offset: vec4<f32>,
    v_half: vec4<f32>,
    v: vec4<f32>,
    a: vec4<f32>,
}

struct Out {
    cell: vec4<i32>,
    offset: vec4<f32>,
    v_half: vec4<f32>,
    v: vec4<f32>,
    range: vec4<f32>, // smallest and largest offset component after any step [m], cells crossed
}

struct Globals {
    dt: f32,
    l: f32,
    steps: u32,
    count: u32,
}

@group(0) @binding(0) var<storage, read> particles: array<Particle>;
@group(0) @binding(1) var<storage, read_write> outs: array<Out>;
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = particles[i];
    var cell = q.cell.xyz;
    var offset = q.offset.xyz;
    var v_half = q.v_half.xyz;
    var v = q.v.xyz;
    var lo = min(offset.x, min(offset.y, offset.z));
    var hi = max(offset.x, max(offset.y, offset.z));
    var crossed = 0;
    for (var s = 0u; s < g.steps; s = s + 1u) {
        let before = cell;
        advance(&cell, &offset, &v_half, &v, q.a.xyz, g.dt, g.l);
        let moved = abs(cell - before);
        crossed = crossed + moved.x + moved.y + moved.z;
        lo = min(lo, min(offset.x, min(offset.y, offset.z)));
        hi = max(hi, max(offset.x, max(offset.y, offset.z)));
    }
    outs[i] = Out(vec4<i32>(cell, 0), vec4<f32>(offset, 0.0), vec4<f32>(v_half, 0.0), vec4<f32>(v, 0.0), vec4<f32>(lo, hi, f32(crossed), 0.0));
}
