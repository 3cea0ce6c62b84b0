// Test kernel: panel_of of structure.wgsl over points (parity_panels.rs). Bindings from 20
// on, clear of the stage's; the stage's uniform (0) and panel tables (17) are bound.

struct PanelPoint {
    // The centre c: position cell (w: the leg) and offset [m].
    cell: vec4<i32>,
    offset: vec4<f32>,
    // The point relative to c [m].
    q: vec4<f32>,
}

@group(0) @binding(20) var<storage, read> points: array<PanelPoint>;
@group(0) @binding(21) var<storage, read_write> panel_ids: array<u32>;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= arrayLength(&points) {
        return;
    }
    let p = points[i];
    panel_ids[i] = panel_of(u32(p.cell.w), Place(p.cell.xyz, p.offset.xyz), p.q.xyz);
}
