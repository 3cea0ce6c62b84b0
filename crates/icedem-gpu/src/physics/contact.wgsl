// Linear spring–dashpot contact with Coulomb friction and rolling resistance: the GPU twin of
// icedem/src/physics/contact.rs (SPEC §2.1, eqs. 1–7), the same names, in f32. A parity test
// (tests/parity_contact.rs) holds the two together.

// Parameters of one contact (ContactParams).
struct ContactParams {
    kn: f32,
    cn: f32,
    ks: f32,
    cs: f32,
    friction: f32,
    rolling: f32,
    rolling_inertia: f32,
    pad: f32,
}

// Load of a pair on both bodies: force on A (B gets −force_a), torques on A and B (PairLoad).
struct PairLoad {
    force_a: vec3<f32>,
    torque_a: vec3<f32>,
    torque_b: vec3<f32>,
}

// The largest f32 [N]: the cap of a contact without one (contact_force's, an infinite one on
// the CPU; no finite force exceeds it).
const CONTACT_NO_CAP: f32 = 0x1.fffffep+127f;

// Force on body A [N] (contact_force): SPEC (1) Fn = Kn·xn + Cn·ẋn; SPEC (2)
// Fs* = −Ks·xs − Cs·ẋs; SPEC (3) |Fs| ≤ μ·max(Fn, 0), the spring reset to the slip value
// when the cap acts. `spring` is the tangential history [m], updated in place.
fn contact_force(p: ContactParams, n: vec3<f32>, overlap: f32, v_rel: vec3<f32>, spring: ptr<function, vec3<f32>>, dt: f32) -> vec3<f32> {
    return contact_force_capped(p, n, overlap, v_rel, spring, dt, CONTACT_NO_CAP).force;
}

// A contact's force on body A [N] and whether its normal part was held at the cap.
struct CappedForce {
    force: vec3<f32>,
    capped: bool,
}

// contact_force with the normal force held at most `cap` [N] (contact_force_capped, SPEC
// §2.4b: the crushing limit pc·A): Fn = min(Kn·xn + Cn·ẋn, cap), friction capped by μ·Fn of
// the held force.
fn contact_force_capped(p: ContactParams, n: vec3<f32>, overlap: f32, v_rel: vec3<f32>, spring: ptr<function, vec3<f32>>, dt: f32, cap: f32) -> CappedForce {
    let vn = dot(v_rel, n);
    let elastic = p.kn * overlap + p.cn * vn;
    let capped = elastic > cap;
    let fn_mag = select(elastic, cap, capped);
    let vt = v_rel - vn * n;
    // Rotate the stored spring into the current tangent plane, keeping its length.
    let old_len = length(*spring);
    var s = *spring - dot(*spring, n) * n;
    let new_len = length(s);
    if new_len > 0.0 {
        s = s * (old_len / new_len);
    }
    s = s + vt * dt;
    var fs = -p.ks * s - p.cs * vt;
    let slip = p.friction * max(fn_mag, 0.0);
    let fs_len = length(fs);
    if fs_len > slip {
        fs = fs * select(0.0, slip / fs_len, fs_len > 0.0);
        s = select(vec3<f32>(0.0), -(fs + p.cs * vt) / p.ks, p.ks > 0.0);
    }
    *spring = s;
    return CappedForce(-fn_mag * n + fs, capped);
}

// Rolling resistance torque on body A [N·m] (rolling_torque): Mr = −μr·R*·Fn·ω̂r, capped at
// I*·|ωr|/Δt.
fn rolling_torque(p: ContactParams, n: vec3<f32>, normal_force: f32, w_rel: vec3<f32>, dt: f32) -> vec3<f32> {
    if p.rolling <= 0.0 || normal_force <= 0.0 {
        return vec3<f32>(0.0);
    }
    let wr = w_rel - dot(w_rel, n) * n;
    let speed = length(wr);
    if speed == 0.0 {
        return vec3<f32>(0.0);
    }
    let size = min(p.rolling * normal_force, p.rolling_inertia * speed / dt);
    return -size / speed * wr;
}

// Sphere–sphere contact load (sphere_contact), for spheres of radii ra, rb at separation
// d = xb − xa [m] (position.wgsl's relative()), velocities va0, vb0 and spins wa, wb.
// Returns false, leaving `load` alone, when they do not overlap.
fn sphere_contact(p: ContactParams, d: vec3<f32>, ra: f32, rb: f32, va0: vec3<f32>, vb0: vec3<f32>, wa: vec3<f32>, wb: vec3<f32>, spring: ptr<function, vec3<f32>>, dt: f32, load: ptr<function, PairLoad>) -> bool {
    let dist = length(d);
    let overlap = ra + rb - dist;
    if overlap <= 0.0 || dist <= 0.0 {
        return false;
    }
    let n = d / dist;
    // Lever arms from each centre to the contact point, in the middle of the overlap.
    let la = ra - 0.5 * overlap;
    let lb = rb - 0.5 * overlap;
    let va = va0 + cross(wa, la * n);
    let vb = vb0 + cross(wb, -lb * n);
    let f = contact_force(p, n, overlap, va - vb, spring, dt);
    let roll = rolling_torque(p, n, -dot(f, n), wa - wb, dt);
    (*load).force_a = f;
    (*load).torque_a = cross(la * n, f) + roll;
    (*load).torque_b = cross(-lb * n, -f) - roll;
    return true;
}

// A pair load as the nine floats of its slot in a load buffer (force on A, torque on A,
// torque on B): the stages store loads packed, 36 bytes a slot.
fn load_floats(l: PairLoad) -> array<f32, 9> {
    return array<f32, 9>(
        l.force_a.x, l.force_a.y, l.force_a.z,
        l.torque_a.x, l.torque_a.y, l.torque_a.z,
        l.torque_b.x, l.torque_b.y, l.torque_b.z,
    );
}
