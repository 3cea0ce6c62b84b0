// Stage `neighbors`: the candidate pair list, rebuilt on the GPU when a particle has moved
// half the skin since the last build or a bond broke (the GPU twin of
// icedem/src/engine/neighbors.rs and simulation/contacts.rs's rebuild_pairs).
//
// Particles are binned into a hashed grid of cells of m position cells each (neighbors.rs
// explains why the bin of a particle is then exact integer arithmetic), bucketed by a
// counting sort (integer atomics for the counts; each particle then takes a place by
// counting its bucket's count back down to zero, ready for the next build; then each bucket
// is sorted by particle index, so the lists do not depend on thread timing), and each
// particle i lists the particles
// j > i within reach in the 27 cells around its own: |xi − xj| < ri + rj + skin, not held
// by an intact bond, neither crushed away at the structure (radius 0). The lists are
// compact (CSR by i, from a prefix sum of the counts), and
// the reverse lists (pairs where i is the second particle) are built the same way, so the
// integration pass sums each particle's pair loads in a fixed order without float atomics.
//
// Every kernel here returns at once unless status.rebuild is set: the decision is taken on
// the GPU, so a step needs no read-back. A build that finds more pairs than the list holds
// sets status.overflow; every stage then returns at once until the host has enlarged the
// list and put the last good one back, and the step is taken again (engine.rs).

// NeighborParams: declared once in Rust (layout.rs), put before every kernel by shader.rs.

// status[]: the words shared by the stages (engine.rs's STATUS_* constants).
const STATUS_REBUILD: u32 = 0u;
const STATUS_MAX_MOVE2: u32 = 1u;
const STATUS_OVERFLOW: u32 = 2u;
const STATUS_PAIRS: u32 = 3u;
const STATUS_REBUILDS: u32 = 4u;

fn floor_div(a: i32, m: i32) -> i32 {
    return select(a / m, (a + 1) / m - 1, a < 0);
}

fn grid_cell(cell: vec3<i32>, m: i32) -> vec3<i32> {
    return vec3<i32>(floor_div(cell.x, m), floor_div(cell.y, m), floor_div(cell.z, m));
}

fn bucket_of(g: vec3<i32>, mask: u32) -> u32 {
    let u = bitcast<vec3<u32>>(g);
    return ((u.x * 73856093u) ^ (u.y * 19349663u) ^ (u.z * 83492791u)) & mask;
}

@group(0) @binding(0) var<uniform> np: NeighborParams;
@group(0) @binding(1) var<storage, read> cell: array<vec4<i32>>;
@group(0) @binding(2) var<storage, read> offset: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> status: array<atomic<u32>>;
@group(0) @binding(5) var<storage, read_write> bucket_count: array<atomic<u32>>;
@group(0) @binding(7) var<storage, read> bucket_start: array<u32>;
@group(0) @binding(8) var<storage, read_write> bucket_particles: array<u32>;
@group(0) @binding(9) var<storage, read> bond_inc_offsets: array<u32>;
@group(0) @binding(10) var<storage, read> bond_inc: array<u32>;
// 0 while a bond is intact, else the step it broke at << 3 | its mode (bonds.wgsl).
@group(0) @binding(11) var<storage, read> bond_broken: array<u32>;
@group(0) @binding(12) var<storage, read_write> pair_count: array<u32>;
@group(0) @binding(13) var<storage, read> pair_start: array<u32>;
@group(0) @binding(14) var<storage, read_write> pair_j: array<u32>;
@group(0) @binding(15) var<storage, read_write> pair_spring: array<vec4<f32>>;
@group(0) @binding(16) var<storage, read_write> old_start: array<u32>;
@group(0) @binding(17) var<storage, read_write> old_j: array<u32>;
@group(0) @binding(18) var<storage, read_write> old_spring: array<vec4<f32>>;
@group(0) @binding(19) var<storage, read_write> rev_count: array<atomic<u32>>;
@group(0) @binding(20) var<storage, read> rev_start: array<u32>;
@group(0) @binding(22) var<storage, read_write> rev_slot: array<u32>;
@group(0) @binding(23) var<storage, read_write> moved: array<vec4<f32>>;
// The workgroups (x, y, z, 0) of each dispatch of a build, and the arguments the build's
// indirect dispatches read: those, or zeros when no build is due (decide writes them).
@group(0) @binding(24) var<storage, read> full_args: array<vec4<u32>>;
@group(0) @binding(25) var<storage, read_write> build_args: array<u32>;
// The two particles of each bond (state.rs).
@group(0) @binding(26) var<storage, read> bond_pair: array<vec2<u32>>;

// A build is asked for, and no build of this batch has overflowed the list (then every
// stage waits, unchanged, for the host to enlarge it: engine.rs).
fn rebuilding() -> bool {
    return atomicLoad(&status[STATUS_REBUILD]) != 0u && atomicLoad(&status[STATUS_OVERFLOW]) == 0u;
}

// Keeps the last list (for carrying the tangential springs over) and clears the counters.
// One item per hash bucket (there are at least as many buckets as particles).
@compute @workgroup_size(WORKGROUP)
fn save_old(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = item(gid, groups);
    if b > np.table_mask || !rebuilding() {
        return;
    }
    atomicStore(&bucket_count[b], 0u);
    if b <= np.n {
        old_start[b] = pair_start[b];
    }
    if b < np.n {
        atomicStore(&rev_count[b], 0u);
        for (var k = pair_start[b]; k < pair_start[b + 1u]; k = k + 1u) {
            old_j[k] = pair_j[k];
            old_spring[k] = pair_spring[k];
        }
    }
}

// Each particle's bucket, counted.
@compute @workgroup_size(WORKGROUP)
fn bin(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= np.n || !rebuilding() {
        return;
    }
    let b = bucket_of(grid_cell(cell[i].xyz, np.m), np.table_mask);
    atomicAdd(&bucket_count[b], 1u);
}

// Each particle into its bucket, at the place its bucket's count down gives (in arrival
// order; sort_buckets fixes the order). The bucket is found again from the cell, which
// costs less than a column of buckets.
@compute @workgroup_size(WORKGROUP)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= np.n || !rebuilding() {
        return;
    }
    let b = bucket_of(grid_cell(cell[i].xyz, np.m), np.table_mask);
    let k = atomicSub(&bucket_count[b], 1u) - 1u;
    bucket_particles[bucket_start[b] + k] = i;
}

// Each bucket's particles in ascending order (insertion sort: buckets hold a few).
@compute @workgroup_size(WORKGROUP)
fn sort_buckets(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let b = item(gid, groups);
    if b > np.table_mask || !rebuilding() {
        return;
    }
    let s = bucket_start[b];
    let e = bucket_start[b + 1u];
    for (var k = s + 1u; k < e; k = k + 1u) {
        let v = bucket_particles[k];
        var q = k;
        while q > s && bucket_particles[q - 1u] > v {
            bucket_particles[q] = bucket_particles[q - 1u];
            q = q - 1u;
        }
        bucket_particles[q] = v;
    }
}

// Whether an intact bond holds i and j (such pairs interact through the bond only).
fn bonded(i: u32, j: u32) -> bool {
    for (var k = bond_inc_offsets[i]; k < bond_inc_offsets[i + 1u]; k = k + 1u) {
        let e = bond_inc[k];
        let b = e >> 1u;
        if bond_pair[b][1u - (e & 1u)] == j && bond_broken[b] == 0u {
            return true;
        }
    }
    return false;
}

// Visits the candidates j > i of particle i; writes them from `base` when `write` is set.
// Returns how many there are.
fn visit(i: u32, write: bool, base: u32) -> u32 {
    let ci = cell[i].xyz;
    let oi = offset[i];
    let g = grid_cell(ci, np.m);
    var seen: array<u32, 27>;
    var n_seen = 0u;
    var found = 0u;
    for (var dz = -1; dz <= 1; dz = dz + 1) {
        for (var dy = -1; dy <= 1; dy = dy + 1) {
            for (var dx = -1; dx <= 1; dx = dx + 1) {
                let b = bucket_of(g + vec3<i32>(dx, dy, dz), np.table_mask);
                // Two cells may share a bucket: visit each bucket once.
                var dup = false;
                for (var q = 0u; q < n_seen; q = q + 1u) {
                    if seen[q] == b {
                        dup = true;
                    }
                }
                if dup {
                    continue;
                }
                seen[n_seen] = b;
                n_seen = n_seen + 1u;
                for (var k = bucket_start[b]; k < bucket_start[b + 1u]; k = k + 1u) {
                    let j = bucket_particles[k];
                    if j <= i {
                        continue;
                    }
                    let oj = offset[j];
                    let d = relative(ci, oi.xyz, cell[j].xyz, oj.xyz, np.l);
                    let reach = oi.w + oj.w + np.skin;
                    // A particle crushed away at the structure (radius 0: only those) has no
                    // contacts (contacts.rs's filter on its REMOVED flag).
                    if dot(d, d) < reach * reach && oi.w > 0.0 && oj.w > 0.0 && !bonded(i, j) {
                        if write {
                            pair_j[base + found] = j;
                        }
                        found = found + 1u;
                    }
                }
            }
        }
    }
    return found;
}

@compute @workgroup_size(WORKGROUP)
fn count_pairs(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= np.n || !rebuilding() {
        return;
    }
    pair_count[i] = visit(i, false, 0u);
}

// The list, if it fits; the reverse counts; the moves since the build start again at zero.
@compute @workgroup_size(WORKGROUP)
fn write_pairs(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= np.n || !rebuilding() {
        return;
    }
    let total = pair_start[np.n];
    if i == 0u {
        atomicStore(&status[STATUS_PAIRS], total);
    }
    moved[i] = vec4<f32>(0.0);
    if total > np.capacity {
        atomicStore(&status[STATUS_OVERFLOW], 1u);
        return;
    }
    let base = pair_start[i];
    let found = visit(i, true, base);
    for (var k = base; k < base + found; k = k + 1u) {
        atomicAdd(&rev_count[pair_j[k]], 1u);
    }
}

// Each surviving pair keeps its tangential spring; a new pair starts from zero.
@compute @workgroup_size(WORKGROUP)
fn carry_springs(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= np.n || !rebuilding() || pair_start[np.n] > np.capacity {
        return;
    }
    for (var k = pair_start[i]; k < pair_start[i + 1u]; k = k + 1u) {
        let j = pair_j[k];
        var s = vec4<f32>(0.0);
        for (var q = old_start[i]; q < old_start[i + 1u]; q = q + 1u) {
            if old_j[q] == j {
                s = old_spring[q];
            }
        }
        pair_spring[k] = s;
    }
}

// The reverse lists: for particle j, the slots of the pairs (i, j), i < j.
@compute @workgroup_size(WORKGROUP)
fn scatter_rev(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= np.n || !rebuilding() || pair_start[np.n] > np.capacity {
        return;
    }
    for (var k = pair_start[i]; k < pair_start[i + 1u]; k = k + 1u) {
        let j = pair_j[k];
        // Counted back down (the scan has read the counts; sort_rev fixes the order).
        let q = atomicSub(&rev_count[j], 1u) - 1u;
        rev_slot[rev_start[j] + q] = k;
    }
}

@compute @workgroup_size(WORKGROUP)
fn sort_rev(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= np.n || !rebuilding() || pair_start[np.n] > np.capacity {
        return;
    }
    let s = rev_start[i];
    let e = rev_start[i + 1u];
    for (var k = s + 1u; k < e; k = k + 1u) {
        let v = rev_slot[k];
        var q = k;
        while q > s && rev_slot[q - 1u] > v {
            rev_slot[q] = rev_slot[q - 1u];
            q = q - 1u;
        }
        rev_slot[q] = v;
    }
}

// The build is done: clear the request and count it (one item).
@compute @workgroup_size(1)
fn finish_build() {
    if rebuilding() {
        atomicStore(&status[STATUS_REBUILD], 0u);
        atomicAdd(&status[STATUS_REBUILDS], 1u);
    }
}

// Start of a step: rebuild when a particle has moved half the skin since the last build
// (the integration pass left the largest squared move in STATUS_MAX_MOVE2, as f32 bits:
// non-negative floats order like their bits, so an integer atomicMax finds it exactly).
// It also writes the build's dispatch arguments: its workgroups when a build is due, else
// none, so a step without a build launches no work for it.
@compute @workgroup_size(1)
fn decide() {
    var build = false;
    if atomicLoad(&status[STATUS_OVERFLOW]) == 0u {
        let moved2 = bitcast<f32>(atomicLoad(&status[STATUS_MAX_MOVE2]));
        if moved2 > 0.25 * np.skin * np.skin {
            atomicStore(&status[STATUS_REBUILD], 1u);
        }
        atomicStore(&status[STATUS_MAX_MOVE2], 0u);
        build = atomicLoad(&status[STATUS_REBUILD]) != 0u;
    }
    for (var k = 0u; k < np.dispatches; k = k + 1u) {
        let a = select(vec4<u32>(0u), full_args[k], build);
        build_args[3u * k] = a.x;
        build_args[3u * k + 1u] = a.y;
        build_args[3u * k + 2u] = a.z;
    }
}
