// Test kernel: water_load and water_submerged_fraction of water.wgsl over arrays of particles
// given as cell + offset (parity_water.rs).

struct Particle {
    cell: vec4<i32>,
    offset: vec4<f32>,
    v: vec4<f32>,
    w: vec4<f32>,
    props: vec4<f32>, // radius [m], volume [m³], height [m], mass [kg]
}

struct Out {
    force: vec4<f32>,  // w: added mass [kg]
    torque: vec4<f32>, // w: submerged fraction [-]
}

struct Globals {
    law: WaterLaw,
    l: f32,
    t: f32,
    count: u32,
    pad: u32,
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
    let law = g.law;
    let p = Floater(water_position(q.cell.xyz, q.offset.xyz, g.l), q.props.x, q.props.y, q.props.z, q.props.w);
    let load = water_load(law, p, q.v.xyz, q.w.xyz, g.t);
    var level = 0.0;
    if law.has_wave != 0u {
        level = ramp(law.time + g.t, law.wave_ramp) * wave_elevation(law.wave, p.position.x, p.position.y, g.t);
    }
    let fraction = water_submerged_fraction(law, p, level);
    outs[i] = Out(vec4<f32>(load.force, load.added_mass), vec4<f32>(load.torque, fraction));
}
