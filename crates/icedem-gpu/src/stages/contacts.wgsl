// Stage `contacts` (pass 1a): every candidate pair evaluates its contact law once into the
// pair's slot; the GPU twin of icedem/src/engine/simulation/contacts.rs's compute_contacts,
// with the pair parameters of ContactLaw::pair (icedem/src/build/mod.rs). One item per
// particle i, over its pairs (i, j), j > i. A pair with a particle crushed away at the
// structure (flag REMOVED, crushing.wgsl) carries no load, as there, until the next build
// leaves it out.

// ContactLaw: declared once in Rust (layout.rs), put before every kernel by shader.rs.

@group(0) @binding(0) var<uniform> law: ContactLaw;
@group(0) @binding(1) var<storage, read> cell: array<vec4<i32>>;
@group(0) @binding(2) var<storage, read> offset: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> velocity: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> omega: array<vec4<f32>>;
// (material | flags << 8, anchor) per particle (state.rs).
@group(0) @binding(5) var<storage, read> info: array<vec2<u32>>;
@group(0) @binding(6) var<storage, read> pair_start: array<u32>;
@group(0) @binding(7) var<storage, read> pair_j: array<u32>;
@group(0) @binding(8) var<storage, read_write> pair_spring: array<vec4<f32>>;
// Load slots: force on A, torque on A, torque on B, nine floats per pair (packed: 36 bytes).
@group(0) @binding(9) var<storage, read_write> pair_load: array<f32>;
// The status words (state.rs); word 2 is set while the pair list is being enlarged.
@group(0) @binding(10) var<storage, read> status: array<u32>;

// Per-particle normal stiffness k = E·π·r/2 [N/m] (particle_stiffness).
fn particle_stiffness(youngs_modulus: f32, radius: f32) -> f32 {
    return 0.5 * 3.14159265358979 * youngs_modulus * radius;
}

// ContactLaw::pair: SPEC (4) Kn = 2·kA·kB/(kA + kB), (5) M = 2·mA·mB/(mA + mB),
// Cn = ζn·√(2·M·Kn); rubble on rubble slides with tan φ; rolling with I = 2/5·m·r².
fn pair_params(ra: f32, rb: f32, ma: f32, mb: f32, qa: u32, qb: u32) -> ContactParams {
    let ka = particle_stiffness(law.youngs_modulus, ra);
    let kb = particle_stiffness(law.youngs_modulus, rb);
    let kn = 2.0 * ka * kb / (ka + kb);
    let m = 2.0 * ma * mb / (ma + mb);
    var p: ContactParams;
    p.kn = kn;
    p.cn = law.zeta * sqrt(2.0 * m * kn);
    p.ks = law.stiffness_ratio * kn;
    p.cs = 0.0;
    // Material 1 is rubble (build::Material).
    p.friction = select(law.friction, law.rubble_friction, qa == 1u && qb == 1u);
    p.rolling = 0.0;
    p.rolling_inertia = 0.0;
    if law.rolling_friction != 0.0 {
        let ia = 0.4 * ma * ra * ra;
        let ib = 0.4 * mb * rb * rb;
        p.rolling = law.rolling_friction * ra * rb / (ra + rb);
        p.rolling_inertia = ia * ib / (ia + ib);
    }
    return p;
}

@compute @workgroup_size(WORKGROUP)
fn compute_contacts(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= law.n || status[2] != 0u {
        return;
    }
    let ci = cell[i].xyz;
    let oi = offset[i];
    let vi = velocity[i];
    let wi = omega[i].xyz;
    for (var k = pair_start[i]; k < pair_start[i + 1u]; k = k + 1u) {
        let j = pair_j[k];
        let oj = offset[j];
        let d = relative(ci, oi.xyz, cell[j].xyz, oj.xyz, law.l);
        let reach = oi.w + oj.w;
        var load = PairLoad(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
        var spring = vec3<f32>(0.0);
        // Most candidates are within the skin but not touching: no parameters for them.
        if dot(d, d) < reach * reach && ((info[i].x | info[j].x) & (REMOVED << 8u)) == 0u {
            let vj = velocity[j];
            let p = pair_params(oi.w, oj.w, vi.w, vj.w, info[i].x & 0xffu, info[j].x & 0xffu);
            spring = pair_spring[k].xyz;
            if !sphere_contact(p, d, oi.w, oj.w, vi.xyz, vj.xyz, wi, omega[j].xyz, &spring, law.dt, &load) {
                spring = vec3<f32>(0.0);
            }
        }
        pair_spring[k] = vec4<f32>(spring, 0.0);
        let packed = load_floats(load);
        for (var q = 0u; q < 9u; q = q + 1u) {
            pair_load[9u * k + q] = packed[q];
        }
    }
}
