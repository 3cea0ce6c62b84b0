// Stage `bonds` (pass 1b): every intact bond advances its parallel-bond law (bond.wgsl,
// SPEC §2.2, §2.2b) from the half-step velocities into its slot; the GPU twin of
// icedem/src/engine/simulation/bonds.rs. A bond with a particle crushed away at the structure
// (flag REMOVED, crushing.wgsl) breaks in mode crushing without its law being evaluated, as
// there. A failure marks the bond broken (bond_broken = the step << BREAK_MODE_BITS | the
// mode), asks for a pair-list rebuild (its pair becomes a contact) and is
// appended to the break log with its position; the log's order depends on thread timing,
// so the host sorts each step's breaks by bond (the CPU's order). A batch whose breaks
// overflow the log is read from bond_broken instead (engine.rs).

// BondClass, BondsParams, BreakEntry: declared once in Rust (layout.rs), put before every kernel by shader.rs.

const STATUS_REBUILD: u32 = 0u;
const STATUS_OVERFLOW: u32 = 2u;
// status[] words counting the breaks logged and the steps taken (state.rs's status module).
const STATUS_BREAKS: u32 = 5u;
const STATUS_STEP: u32 = 6u;
// Low bits of bond_broken holding the failure code (state.rs's BREAK_MODE_BITS) [-].
const BREAK_MODE_BITS: u32 = 3u;

@group(0) @binding(0) var<uniform> bp: BondsParams;
@group(0) @binding(1) var<storage, read> cell: array<vec4<i32>>;
@group(0) @binding(2) var<storage, read> offset: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> velocity_half: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> omega_half: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> bond_pair: array<vec2<u32>>;
@group(0) @binding(6) var<storage, read> bond_class: array<u32>;
@group(0) @binding(7) var<storage, read> classes: array<BondClass>;
@group(0) @binding(8) var<storage, read> laws: array<BondLaw>;
@group(0) @binding(9) var<storage, read_write> bond_broken: array<u32>;
@group(0) @binding(10) var<storage, read_write> bond_state: array<BondState>;
// Load slots: force on A, torque on A, torque on B, nine floats per bond (packed: 36 bytes).
@group(0) @binding(11) var<storage, read_write> bond_load: array<f32>;
@group(0) @binding(12) var<storage, read_write> status: array<atomic<u32>>;
@group(0) @binding(13) var<storage, read_write> break_log: array<BreakEntry>;
// (material | flags << 8, anchor) per particle (state.rs).
@group(0) @binding(14) var<storage, read> info: array<vec2<u32>>;

@compute @workgroup_size(WORKGROUP)
fn compute_bonds(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = item(gid, groups);
    if b >= bp.bonds || bond_broken[b] != 0u || atomicLoad(&status[STATUS_OVERFLOW]) != 0u {
        return;
    }
    let pair = bond_pair[b];
    let i = pair.x;
    let j = pair.y;
    let bc = classes[bond_class[b]];
    let oi = offset[i];
    let oj = offset[j];
    let d = relative(cell[i].xyz, oi.xyz, cell[j].xyz, oj.xyz, bp.l);
    var load = PairLoad(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    var mode = BOND_CRUSHING;
    // A particle crushed away at the structure takes its bonds with it (no load).
    if ((info[i].x | info[j].x) & (REMOVED << 8u)) == 0u {
        var state = bond_state[b];
        mode = update_bond(laws[bc.law], bc.konst, &state, d, oi.w, oj.w, velocity_half[i].xyz, velocity_half[j].xyz, omega_half[i].xyz, omega_half[j].xyz, bp.dt, &load);
        bond_state[b] = state;
    }
    let packed = load_floats(load);
    for (var q = 0u; q < 9u; q = q + 1u) {
        bond_load[9u * b + q] = packed[q];
    }
    if mode != BOND_HOLDS {
        let step = atomicLoad(&status[STATUS_STEP]);
        bond_broken[b] = (step << BREAK_MODE_BITS) | mode;
        atomicStore(&status[STATUS_REBUILD], 1u);
        let k = atomicAdd(&status[STATUS_BREAKS], 1u);
        if k < bp.log_capacity {
            break_log[k] = BreakEntry(vec4<u32>(b, step, mode, 0u), cell[i], vec4<f32>(oi.xyz + 0.5 * d, 0.0));
        }
    }
}
