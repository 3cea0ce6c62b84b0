// Stage `panels`: the force on each structure panel and the uncovered force this step,
// summed in a fixed order without float atomics (panels.rs); the GPU twin of the panel sums
// of icedem/src/engine/simulation/structure.rs and integrate.rs (StructureSum::panels,
// uncovered). Reads the PANEL_SLOTS entries per structure entry (a particle near the
// structure, in particle order) that structure.wgsl leaves:
// 1. count_panel_entries: the entries of each particle (0 for one without contacts);
// 2. scan.wgsl: their exclusive prefix sum, the start of each particle's entries;
// 3. compact_panel_entries: the entries in particle order, then slot order;
// 4. sum_panels: one thread per panel id (the panels, then UNCOVERED = the panel count),
//    adding the compact entries that name it in list order, through workgroup tiles;
// 5. log_panels (the engine's step log): the sums into the batch's row of the log.

// (panel, force) entries a particle keeps [-] (structure.wgsl).
const PANEL_SLOTS: u32 = 2u;
// An empty panel entry.
const NO_PANEL: u32 = 0xffffffffu;
// The engine's status words (state.rs): a step redone after a pair-list overflow, the clock.
const STATUS_OVERFLOW: u32 = 2u;
const STATUS_STEP: u32 = 6u;

// PanelStageParams, StructureLoad, PanelEntry: declared once in Rust (layout.rs), put before every kernel by shader.rs.

@group(0) @binding(0) var<uniform> pp: PanelStageParams;
@group(0) @binding(1) var<storage, read> structure_load: array<StructureLoad>;
// PANEL_SLOTS entries per structure entry (NO_PANEL: empty), valid where it has contacts.
@group(0) @binding(2) var<storage, read> structure_panel: array<PanelEntry>;
// Entries of each particle [-].
@group(0) @binding(3) var<storage, read_write> panel_entry_count: array<u32>;
// Start of each particle's entries in panel_list, n + 1 entries [-].
@group(0) @binding(4) var<storage, read> panel_entry_start: array<u32>;
// The entries, compact, in particle order.
@group(0) @binding(5) var<storage, read_write> panel_list: array<PanelEntry>;
// Force on each panel, then the uncovered force [N] (w unused).
@group(0) @binding(6) var<storage, read_write> panel_force: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> engine_status: array<u32>;
// panel_force of each step of the batch, log_steps rows of P + 1 [N].
@group(0) @binding(8) var<storage, read_write> panel_log: array<vec4<f32>>;

// One item per structure entry: how many panel entries it has.
@compute @workgroup_size(WORKGROUP)
fn count_panel_entries(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= pp.n {
        return;
    }
    var count = 0u;
    if structure_load[i].contacts > 0u {
        for (var s = 0u; s < PANEL_SLOTS; s = s + 1u) {
            if structure_panel[PANEL_SLOTS * i + s].panel != NO_PANEL {
                count = count + 1u;
            }
        }
    }
    panel_entry_count[i] = count;
}

// One item per structure entry: its panel entries to the compact list, at its start.
@compute @workgroup_size(WORKGROUP)
fn compact_panel_entries(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= pp.n || panel_entry_count[i] == 0u {
        return;
    }
    var at = panel_entry_start[i];
    for (var s = 0u; s < PANEL_SLOTS; s = s + 1u) {
        let e = structure_panel[PANEL_SLOTS * i + s];
        if e.panel != NO_PANEL {
            panel_list[at] = e;
            at = at + 1u;
        }
    }
}

var<workgroup> tile: array<PanelEntry, WORKGROUP>;
var<workgroup> entries: u32;

// One item per panel id j (0..=P): the sum of the compact entries naming j, in list order
// (particle order), so the sums are the same on every run. The list is read in tiles of
// WORKGROUP entries shared by the workgroup: (P + 1)·E comparisons, (P + 1)·E / WORKGROUP
// reads, for E entries.
@compute @workgroup_size(WORKGROUP)
fn sum_panels(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let j = item(gid, groups);
    if lid == 0u {
        entries = panel_entry_start[pp.n];
    }
    let total = workgroupUniformLoad(&entries);
    var sum = vec3<f32>(0.0);
    for (var base = 0u; base < total; base = base + WORKGROUP) {
        if base + lid < total {
            tile[lid] = panel_list[base + lid];
        }
        workgroupBarrier();
        let count = min(WORKGROUP, total - base);
        for (var k = 0u; k < count; k = k + 1u) {
            if tile[k].panel == j {
                sum = sum + tile[k].force;
            }
        }
        workgroupBarrier();
    }
    if j <= pp.panels {
        panel_force[j] = vec4<f32>(sum, 0.0);
    }
}

// One item per panel id: this step's sums into its row of the log (skipped while the step
// is being redone after a pair-list overflow, as log_step in integrate.wgsl).
@compute @workgroup_size(WORKGROUP)
fn log_panels(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let j = item(gid, groups);
    if j > pp.panels || engine_status[STATUS_OVERFLOW] != 0u {
        return;
    }
    let k = engine_status[STATUS_STEP] - pp.base_step;
    if k >= pp.log_steps {
        return;
    }
    panel_log[k * (pp.panels + 1u) + j] = panel_force[j];
}
