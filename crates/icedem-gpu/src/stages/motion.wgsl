// Stage `motion`: the structure answers this step's ice load: fixed, towed at a constant
// velocity, or a rigid body on springs; the GPU twin of move_structure in
// icedem/src/engine/simulation/structure.rs and Oscillator::step in
// icedem/src/physics/structure_dynamics.rs (SPEC §1.2: M·ẍ + C·ẋ + K·x = F_ice). One item;
// after the structure's load has been summed and the particles have moved, as on the CPU.
// Needs position.wgsl and integrate.wgsl before it.

const MOTION_FIXED: u32 = 0u;
const MOTION_SPRINGS: u32 = 1u;
const MOTION_TOWED: u32 = 2u;

// MotionParams, MotionState, StructurePart, StructurePose: declared once in Rust (layout.rs), put before every kernel by shader.rs.

@group(0) @binding(0) var<uniform> mp: MotionParams;
@group(0) @binding(1) var<storage, read> structure_total: array<StructurePart>;
@group(0) @binding(2) var<storage, read_write> pose: array<StructurePose>;
@group(0) @binding(3) var<storage, read_write> motion: array<MotionState>;
@group(0) @binding(4) var<storage, read> engine_status: array<u32>;

// Whether each component of v is finite (NaN and ±inf are not), from the bits.
fn finite3(v: vec3<f32>) -> vec3<bool> {
    let e = (bitcast<vec3<u32>>(v) >> vec3<u32>(23u)) & vec3<u32>(0xffu);
    return e != vec3<u32>(0xffu);
}

@compute @workgroup_size(1)
fn move_structure() {
    // While the pair list is enlarged the step waits (neighbors.wgsl).
    if engine_status[2] != 0u || mp.mode == MOTION_FIXED {
        return;
    }
    var p = pose[0];
    var s = motion[0];
    if mp.mode == MOTION_TOWED {
        // u_s += v·Δt, in the pose's cell + offset (exact carries).
        var c = p.displacement_cell.xyz;
        var o = p.displacement_offset.xyz + mp.towed.xyz * mp.dt;
        carry(&c, &o, mp.l);
        carry(&c, &o, mp.l);
        p.displacement_cell = vec4<i32>(c, 0);
        p.displacement_offset = vec4<f32>(o, 0.0);
        p.velocity = vec4<f32>(mp.towed.xyz, 0.0);
        s.displacement = vec4<f32>(vec3<f32>(c) * mp.l + o, 0.0);
        s.velocity = p.velocity;
    } else {
        // Oscillator::step: a non-finite force component counts as 0; fixed directions stay 0.
        let free = mp.free.xyz != vec3<f32>(0.0);
        let f_raw = structure_total[0].force.xyz;
        let force = select(vec3<f32>(0.0), f_raw, finite3(f_raw));
        let a_all = (force - mp.damping.xyz * s.velocity.xyz - mp.stiffness.xyz * s.displacement.xyz) / mp.stiffness.w;
        let a = select(vec3<f32>(0.0), a_all, free);
        var vh = s.velocity_half.xyz;
        var v = s.velocity.xyz;
        advance_velocity(&vh, &v, a, mp.dt);
        let x = s.displacement.xyz + vh * mp.dt;
        s.acceleration = vec4<f32>(a, 0.0);
        s.displacement = vec4<f32>(select(vec3<f32>(0.0), x, free), 0.0);
        s.velocity = vec4<f32>(select(vec3<f32>(0.0), v, free), 0.0);
        s.velocity_half = vec4<f32>(select(vec3<f32>(0.0), vh, free), 0.0);
        // The pose: the displacement (small) as a cell and offset.
        var c = vec3<i32>(floor(s.displacement.xyz / mp.l));
        var o = s.displacement.xyz - vec3<f32>(c) * mp.l;
        carry(&c, &o, mp.l);
        p.displacement_cell = vec4<i32>(c, 0);
        p.displacement_offset = vec4<f32>(o, 0.0);
        p.velocity = s.velocity;
    }
    // The moment reference moves with the structure: reference + u_s.
    var rc = mp.reference_cell.xyz + p.displacement_cell.xyz;
    var ro = mp.reference_offset.xyz + p.displacement_offset.xyz;
    carry(&rc, &ro, mp.l);
    p.reference_cell = vec4<i32>(rc, 0);
    p.reference_offset = vec4<f32>(ro, 0.0);
    pose[0] = p;
    motion[0] = s;
}
