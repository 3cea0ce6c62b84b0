// Test kernel: keep_in_slots of structure.wgsl over sequences of contacts
// (parity_structure.rs). Bindings from 20 on, clear of the stage's.

struct Sequence {
    // Up to 8 features, in arrival order; NO_FEATURE ends the sequence.
    features: array<vec4<u32>, 2>,
}

struct Kept {
    slots: vec4<u32>,
    // Each slot's spring, which carries its feature as (f, 2·f, 0) to show it moved along.
    springs: array<vec4<f32>, 4>,
    // (overflows, used, 0, 0).
    count: vec4<u32>,
}

@group(0) @binding(20) var<storage, read> sequences: array<Sequence>;
@group(0) @binding(21) var<storage, read_write> kept: array<Kept>;

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= arrayLength(&sequences) {
        return;
    }
    var slots = array<u32, 4>(NO_FEATURE, NO_FEATURE, NO_FEATURE, NO_FEATURE);
    var springs = array<vec3<f32>, 4>(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    var used = 0u;
    var overflows = 0u;
    for (var k = 0u; k < 8u; k = k + 1u) {
        let f = sequences[i].features[k / 4u][k % 4u];
        if f == NO_FEATURE {
            break;
        }
        if keep_in_slots(&slots, &springs, &used, f, vec3<f32>(f32(f), 2.0 * f32(f), 0.0)) {
            overflows = overflows + 1u;
        }
    }
    var out: Kept;
    out.slots = vec4<u32>(slots[0], slots[1], slots[2], slots[3]);
    for (var k = 0u; k < 4u; k = k + 1u) {
        out.springs[k] = vec4<f32>(springs[k], 0.0);
    }
    out.count = vec4<u32>(overflows, used, 0u, 0u);
    kept[i] = out;
}
