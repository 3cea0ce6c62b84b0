// Exclusive prefix sum of u32 counts, in blocks of SCAN_BLOCK (scan.rs drives the levels):
// `starts[0] = 0, starts[k + 1] = counts[0] + … + counts[k]`. Integer sums, so the result
// does not depend on the order the GPU runs the threads in.

const SCAN_BLOCK: u32 = 256u;

struct ScanParams {
    // Counts to scan [-].
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<storage, read> counts: array<u32>;
@group(0) @binding(1) var<storage, read_write> starts: array<u32>;
@group(0) @binding(2) var<storage, read_write> block_sums: array<u32>;
@group(0) @binding(3) var<uniform> sp: ScanParams;
// The engine's status words: a scan runs only while status[0] (a rebuild) is set.
@group(0) @binding(4) var<storage, read> gate: array<u32>;

var<workgroup> tile: array<u32, SCAN_BLOCK>;

fn block_of(wid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return wid.x + wid.y * groups.x;
}

// Level pass: each block's inclusive scan into starts[k + 1], and the block's total.
@compute @workgroup_size(SCAN_BLOCK)
fn scan_blocks(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    if gate[0] == 0u {
        return;
    }
    let b = block_of(wid, groups);
    let k = b * SCAN_BLOCK + lid;
    var v = 0u;
    if k < sp.count {
        v = counts[k];
    }
    tile[lid] = v;
    workgroupBarrier();
    // Hillis–Steele inclusive scan in the tile.
    for (var off = 1u; off < SCAN_BLOCK; off = off * 2u) {
        var add = 0u;
        if lid >= off {
            add = tile[lid - off];
        }
        workgroupBarrier();
        tile[lid] = tile[lid] + add;
        workgroupBarrier();
    }
    if k < sp.count {
        starts[k + 1u] = tile[lid];
    }
    if lid == SCAN_BLOCK - 1u {
        block_sums[b] = tile[lid];
    }
    if k == 0u {
        starts[0] = 0u;
    }
}

// Adds each block's start (the scanned block totals, bound as `counts`) to its entries.
@compute @workgroup_size(SCAN_BLOCK)
fn add_offsets(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    if gate[0] == 0u {
        return;
    }
    let b = block_of(wid, groups);
    let k = b * SCAN_BLOCK + lid;
    if k < sp.count && b > 0u {
        starts[k + 1u] = starts[k + 1u] + counts[b];
    }
}
