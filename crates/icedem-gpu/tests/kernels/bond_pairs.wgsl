// Test kernels of bond.wgsl (parity_bond.rs): `main` runs bond_const and update_bond over
// arrays of bonded pairs; `check` runs the stresses and failure_check over bond states.

struct Bond {
    cell_a: vec4<i32>,
    offset_a: vec4<f32>, // w: radius A [m]
    cell_b: vec4<i32>,
    offset_b: vec4<f32>, // w: radius B [m]
    va: vec4<f32>,       // w: mass A [kg]
    vb: vec4<f32>,       // w: mass B [kg]
    wa: vec4<f32>,       // w: moment of inertia A [kg·m²]
    wb: vec4<f32>,       // w: moment of inertia B [kg·m²]
    konst: BondConst,    // the CPU's constants, rounded to f32
    state: BondState,    // at the start of the step
}

struct Out {
    force_a: vec4<f32>,
    torque_a: vec4<f32>,
    torque_b: vec4<f32>,
    mode: vec4<u32>,     // x: update_bond's failure code
    state: BondState,    // after the step
    konst: BondConst,    // bond_const of the radii, masses and inertias
}

struct Globals {
    law: BondLaw,
    dt: f32,
    l: f32,
    count: u32,
    pad: u32,
}

@group(0) @binding(0) var<storage, read> bonds: array<Bond>;
@group(0) @binding(1) var<storage, read_write> outs: array<Out>;
@group(0) @binding(2) var<uniform> g: Globals;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= g.count {
        return;
    }
    let q = bonds[i];
    let d = relative(q.cell_a.xyz, q.offset_a.xyz, q.cell_b.xyz, q.offset_b.xyz, g.l);
    var state = q.state;
    var load = PairLoad(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    let mode = update_bond(g.law, q.konst, &state, d, q.offset_a.w, q.offset_b.w, q.va.xyz, q.vb.xyz, q.wa.xyz, q.wb.xyz, g.dt, &load);
    let konst = bond_const(g.law, q.offset_a.w, q.offset_b.w, q.va.w, q.vb.w, q.wa.w, q.wb.w);
    outs[i] = Out(vec4<f32>(load.force_a, 0.0), vec4<f32>(load.torque_a, 0.0), vec4<f32>(load.torque_b, 0.0), vec4<u32>(mode, 0u, 0u, 0u), state, konst);
}

struct Check {
    law: BondLaw,
    disc: BondDisc,
    state: BondState,
}

struct Checked {
    stresses: vec4<f32>, // σmax, τmax, σmin [Pa], w unused
    mode: vec4<u32>,     // x: failure_check's failure code
}

@group(0) @binding(0) var<storage, read> checks: array<Check>;
@group(0) @binding(1) var<storage, read_write> checked: array<Checked>;

@compute @workgroup_size(WORKGROUP)
fn check(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= arrayLength(&checks) {
        return;
    }
    let c = checks[i];
    let st = peak_stresses(c.disc, c.state);
    let mode = failure_check(c.law, c.disc, c.state);
    checked[i] = Checked(vec4<f32>(st, peak_compressive_stress(c.disc, c.state), 0.0), vec4<u32>(mode, 0u, 0u, 0u));
}
