// Stage `integrate` (pass 2): every particle sums its pair and bond slots in a fixed order
// (its pairs as the first particle, then as the second, then its bonds, each ascending), adds
// gravity and the water (water.wgsl), the structure contacts (the `structure` stage's
// per-particle force), its far-edge anchor, and advances (integrate.wgsl); the GPU twin of
// icedem/src/engine/simulation/integrate.rs with boundary.rs's anchor_force. No float
// atomics: the largest move since the last pair-list build goes to the status as f32 bits
// through an integer atomicMax, which is exact. With the crushing contact (SPEC §2.4b) each
// particle then takes what the `structure` stage decided its contacts crushed this step
// (crush_particle, the CPU's apply_crushing after its integration loop): a new radius, mass,
// volume and inertia, or its removal (held still with radius 0, flags REMOVED | FIXED).

// IntegrateParams, Anchor, StructurePart: declared once in Rust (layout.rs), put before every kernel by shader.rs.

// status[] word asking for a pair-list build before the next contacts pass (neighbors.wgsl).
const STATUS_REBUILD: u32 = 0u;
const STATUS_MAX_MOVE2: u32 = 1u;
// status[] word set while the pair list is being enlarged: the step waits (neighbors.wgsl).
const STATUS_OVERFLOW: u32 = 2u;
// status[] word holding the steps taken (the clock; end_step advances it).
const STATUS_STEP: u32 = 6u;
const FIXED: u32 = 1u;

@group(0) @binding(0) var<uniform> ip: IntegrateParams;
@group(0) @binding(1) var<uniform> water: WaterLaw;
@group(0) @binding(2) var<storage, read_write> cell: array<vec4<i32>>;
@group(0) @binding(3) var<storage, read_write> offset: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> velocity: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> velocity_half: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> omega: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> omega_half: array<vec4<f32>>;
// (material | flags << 8, anchor or 0xffffffff) per particle (state.rs); crush_particle sets
// the flags of a removed particle.
@group(0) @binding(8) var<storage, read_write> info: array<vec2<u32>>;
@group(0) @binding(9) var<storage, read_write> moved: array<vec4<f32>>;
@group(0) @binding(10) var<storage, read> pair_start: array<u32>;
// Pair and bond load slots, nine floats each (contacts.wgsl, bonds.wgsl).
@group(0) @binding(11) var<storage, read> pair_load: array<f32>;
@group(0) @binding(12) var<storage, read> rev_start: array<u32>;
@group(0) @binding(13) var<storage, read> rev_slot: array<u32>;
@group(0) @binding(14) var<storage, read> bond_inc_offsets: array<u32>;
@group(0) @binding(15) var<storage, read> bond_inc: array<u32>;
@group(0) @binding(16) var<storage, read> bond_load: array<f32>;
@group(0) @binding(17) var<storage, read> anchors: array<Anchor>;
// Force and torque of the structure contacts on each entry's particle [N], [N·m] (two vec4
// per entry: the structure stage's StructureLoad, counts in the w lanes).
@group(0) @binding(18) var<storage, read> wall_load: array<vec4<f32>>;
// The structure stage's entry of each particle (0xffffffff: none, no structure load).
@group(0) @binding(22) var<storage, read> wall_entry: array<u32>;
@group(0) @binding(19) var<storage, read_write> status: array<atomic<u32>>;
// What each structure entry's contacts crushed this step (the structure stage's; one element
// without crushing).
@group(0) @binding(23) var<storage, read> crush_entry: array<CrushEntry>;
// Remaining fraction of each particle's initial volume [-] (one element without crushing).
@group(0) @binding(24) var<storage, read_write> remaining: array<f32>;

// Part `part` (0: force on A, 1: torque on A, 2: torque on B) of pair slot k's load.
fn pair_part(k: u32, part: u32) -> vec3<f32> {
    let o = 9u * k + 3u * part;
    return vec3<f32>(pair_load[o], pair_load[o + 1u], pair_load[o + 2u]);
}

// The same of bond b's load.
fn bond_part(b: u32, part: u32) -> vec3<f32> {
    let o = 9u * b + 3u * part;
    return vec3<f32>(bond_load[o], bond_load[o + 1u], bond_load[o + 2u]);
}

// Anchor position travelled since t = 0 [m/s · s]: V·t²/(2T) during the ramp, V·(t − T/2)
// after it (Anchor::position), and the velocity factor min(1, t/T) (Anchor::velocity_at).
fn anchor_travel(t: f32, ramp_time: f32) -> vec2<f32> {
    if t < ramp_time {
        return vec2<f32>(0.5 * t * t / ramp_time, t / ramp_time);
    }
    return vec2<f32>(t - 0.5 * ramp_time, 1.0);
}

// Particle i takes what its structure contacts crushed this step, `k` (Simulation::
// crush_particle): removed, it is held still (REMOVED | FIXED, every velocity 0) with radius
// 0 and asks for a pair-list build (its pairs drop out; its bonds break in the next bonds
// pass); else its radius is k.radius, its mass and volume follow k.scale and its inertia
// k.scale·(R_new/R)². Its mass, volume and inertia stay as they were when removed, as there.
fn crush_particle(i: u32, k: CrushEntry) {
    let o = offset[i];
    if (k.contacts & CRUSH_REMOVED) != 0u {
        remaining[i] = 0.0;
        offset[i] = vec4<f32>(o.xyz, 0.0);
        velocity[i] = vec4<f32>(vec3<f32>(0.0), velocity[i].w);
        velocity_half[i] = vec4<f32>(vec3<f32>(0.0), velocity_half[i].w);
        omega[i] = vec4<f32>(vec3<f32>(0.0), omega[i].w);
        omega_half[i] = vec4<f32>(vec3<f32>(0.0), omega_half[i].w);
        info[i].x = info[i].x | ((REMOVED | FIXED) << 8u);
        atomicStore(&status[STATUS_REBUILD], 1u);
        return;
    }
    let ratio = k.radius / o.w;
    remaining[i] = k.remaining;
    offset[i] = vec4<f32>(o.xyz, k.radius);
    velocity[i].w = velocity[i].w * k.scale;
    velocity_half[i].w = velocity_half[i].w * k.scale;
    omega[i].w = omega[i].w * (k.scale * ratio * ratio);
}

@compute @workgroup_size(WORKGROUP)
fn integrate(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= ip.n || atomicLoad(&status[STATUS_OVERFLOW]) != 0u {
        return;
    }
    var f = vec3<f32>(0.0);
    var t = vec3<f32>(0.0);
    for (var k = pair_start[i]; k < pair_start[i + 1u]; k = k + 1u) {
        f = f + pair_part(k, 0u);
        t = t + pair_part(k, 1u);
    }
    for (var q = rev_start[i]; q < rev_start[i + 1u]; q = q + 1u) {
        let k = rev_slot[q];
        f = f - pair_part(k, 0u);
        t = t + pair_part(k, 2u);
    }
    for (var q = bond_inc_offsets[i]; q < bond_inc_offsets[i + 1u]; q = q + 1u) {
        let e = bond_inc[q];
        let b = e >> 1u;
        if (e & 1u) == 0u {
            f = f + bond_part(b, 0u);
            t = t + bond_part(b, 1u);
        } else {
            f = f - bond_part(b, 0u);
            t = t + bond_part(b, 2u);
        }
    }
    var c = cell[i].xyz;
    var o = offset[i];
    let vw = velocity[i];
    let vhw = velocity_half[i];
    let ww = omega[i];
    let whw = omega_half[i];
    var v = vw.xyz;
    var vh = vhw.xyz;
    var w = ww.xyz;
    var wh = whw.xyz;
    let step = atomicLoad(&status[STATUS_STEP]);
    let t_batch = f32(step - ip.base_step) * ip.dt;
    let time = f32(step) * ip.dt;

    var p: Floater;
    p.position = water_position(c, o.xyz, ip.l);
    p.radius = o.w;
    p.volume = vhw.w;
    p.height = whw.w;
    p.mass = vw.w;
    let wl = water_load(water, p, v, w, t_batch);
    f = f + wl.force;
    t = t + wl.torque;
    let e = wall_entry[i];
    if e != 0xffffffffu {
        f = f + wall_load[2u * e].xyz;
        t = t + wall_load[2u * e + 1u].xyz;
    }
    let inf = info[i];
    if inf.y != 0xffffffffu {
        let an = anchors[inf.y];
        let tr = anchor_travel(time, an.ramp.x);
        var d = relative(an.origin_cell.xyz, an.origin_offset.xyz, c, o.xyz, ip.l) - an.velocity.xyz * tr.x;
        var dv = v - an.velocity.xyz * tr.y;
        d.z = 0.0;
        dv.z = 0.0;
        f = f - an.origin_offset.w * d - an.velocity.w * dv;
    }
    if ((inf.x >> 8u) & FIXED) == 0u {
        if ip.local_damping > 0.0 {
            f = local_damping(f, vh, ip.local_damping);
            t = local_damping(t, wh, ip.local_damping);
        }
        var x = o.xyz;
        let x0 = x;
        let c0 = c;
        advance(&c, &x, &vh, &v, f / (p.mass + wl.added_mass), ip.dt, ip.l);
        advance_velocity(&wh, &w, t / ww.w, ip.dt);
        // The move of this step, exact from the cells and offsets.
        let dx = relative(c0, x0, c, x, ip.l);
        let m = moved[i].xyz + dx;
        moved[i] = vec4<f32>(m, 0.0);
        atomicMax(&status[STATUS_MAX_MOVE2], bitcast<u32>(dot(m, m)));
        cell[i] = vec4<i32>(c, 0);
        offset[i] = vec4<f32>(x, o.w);
        velocity[i] = vec4<f32>(v, vw.w);
        velocity_half[i] = vec4<f32>(vh, vhw.w);
        omega[i] = vec4<f32>(w, ww.w);
        omega_half[i] = vec4<f32>(wh, whw.w);
    } else {
        let m = moved[i].xyz;
        atomicMax(&status[STATUS_MAX_MOVE2], bitcast<u32>(dot(m, m)));
    }
    if ip.crushing != 0u && e != 0xffffffffu {
        let k = crush_entry[e];
        if (k.contacts & CRUSH_CHANGED) != 0u {
            crush_particle(i, k);
        }
    }
}

// End of a step: the clock advances (one item).
@compute @workgroup_size(1)
fn end_step() {
    if atomicLoad(&status[STATUS_OVERFLOW]) != 0u {
        return;
    }
    atomicAdd(&status[STATUS_STEP], 1u);
}

// The structure force log: this step's load on the structure (the `structure` stage's total)
// into the batch's row of the log, which the host sums in f64 (one item).
@group(0) @binding(20) var<storage, read> structure_total: array<StructurePart>;
@group(0) @binding(21) var<storage, read_write> force_log: array<StructurePart>;

@compute @workgroup_size(1)
fn log_step() {
    if atomicLoad(&status[STATUS_OVERFLOW]) != 0u {
        return;
    }
    let k = atomicLoad(&status[STATUS_STEP]) - ip.base_step;
    force_log[k] = structure_total[0];
}
