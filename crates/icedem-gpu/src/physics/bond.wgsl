// Parallel bond: the GPU twin of icedem/src/physics/bond.rs (SPEC §2.2, seed §2.3.1b–c,
// eqs. 8–11, 11a, 11b), the same names, in f32. An elastic disc of radius R̄ = λ·min(rA, rB)
// between two particles carries tension/compression, shear, bending and twist, integrated
// incrementally from the relative velocities, and breaks when its peak stress reaches the
// bond strength. Needs contact.wgsl (PairLoad) before it. A parity test
// (tests/parity_bond.rs) holds the two together.
//
// Two things differ from a line-by-line copy, both so that the result is the CPU's on any
// GPU: WGSL has no isNan and leaves max/min of a NaN undefined, so NaNs are found from
// their bits and max is Rust's f64::max (a NaN operand gives the other); and WGSL's
// division is only accurate to 2.5 ULP (x/x may be 1 − 2⁻²⁴), so whether a stress/strength
// ratio reached 1 is decided by the comparison stress ≥ strength itself (bond_ratio).

// BondLaw.failure: BondFailure::Seed, SPEC (10)–(11) only.
const BOND_SEED: u32 = 0u;
// BondLaw.failure: BondFailure::MohrCoulomb, SPEC (10), (11a), (11b).
const BOND_MOHR_COULOMB: u32 = 1u;

// Failure codes of failure_check and update_bond: FailureMode::index() + 1, 0 while it holds.
const BOND_HOLDS: u32 = 0u;
const BOND_TENSION: u32 = 1u;
const BOND_SHEAR: u32 = 2u;
const BOND_COMPRESSION: u32 = 3u;
// A particle of the bond was crushed away at the structure (FailureMode::Crushing, SPEC §2.4b;
// bonds.wgsl).
const BOND_CRUSHING: u32 = 4u;

// π [-], rounded to f32.
const BOND_PI: f32 = 3.14159265358979;
// The largest f32 below 1 [-].
const BOND_BELOW_ONE: f32 = 0.99999994;

// Material of the bonds of one ice body (BondLaw); the failure variant is a tag (BOND_SEED,
// BOND_MOHR_COULOMB) with the Mohr–Coulomb parameters beside it (unused by Seed).
struct BondLaw {
    youngs_modulus: f32,       // E [Pa]
    stiffness_ratio: f32,      // k̄s/k̄n [-]
    radius_multiplier: f32,    // λ [-]
    tensile_strength: f32,     // σb [Pa]
    shear_strength: f32,       // τb [Pa]
    damping_ratio: f32,        // ζb [-]
    failure: u32,              // BOND_SEED or BOND_MOHR_COULOMB
    friction: f32,             // tan φb [-] (Mohr–Coulomb)
    compressive_strength: f32, // σcb [Pa] (Mohr–Coulomb)
    pad_a: f32,
    pad_b: f32,
    pad_c: f32,
}

// Geometry of a bond disc (BondDisc).
struct BondDisc {
    radius: f32,  // R̄ [m]
    area: f32,    // A = π·R̄² [m²]
    inertia: f32, // I = π·R̄⁴/4 [m⁴]
    polar: f32,   // J = π·R̄⁴/2 [m⁴]
}

// Per-bond constants (BondConst): the disc, the stiffnesses per unit area and the dampings.
struct BondConst {
    disc: BondDisc,
    kn: f32, // k̄n = E/(rA + rB) [Pa/m]
    ks: f32, // k̄s [Pa/m]
    cn: f32, // normal damping [N·s/m]
    cs: f32, // shear damping [N·s/m]
    ct: f32, // twist damping [N·m·s]
    cb: f32, // bending damping [N·m·s]
    pad_a: f32,
    pad_b: f32,
}

// Accumulated elastic load of an intact bond in the current bond frame (BondState). Each
// vec3 is followed by an f32 that fills its 16-byte slot, so the struct is 32 bytes with no
// hidden padding: the bytes of two vec4 (xyz F̄s, w F̄n) and (xyz M̄s, w M̄n).
struct BondState {
    shear_force: vec3<f32>,    // F̄s on B [N], perpendicular to the bond axis
    normal_force: f32,         // F̄n [N], positive in compression
    bending_moment: vec3<f32>, // M̄s on B [N·m], perpendicular to the bond axis
    twist_moment: f32,         // M̄n on B [N·m], about the bond axis
}

// Whether `x` is a NaN, from its bits (WGSL has no isNan and may fold float tests of NaN).
fn bond_is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

// max(a, b) as Rust's f64::max: a NaN operand gives the other one.
fn bond_max(a: f32, b: f32) -> f32 {
    if bond_is_nan(a) {
        return b;
    }
    if bond_is_nan(b) {
        return a;
    }
    return max(a, b);
}

// The ratio stress/strength [-] of one criterion, kept on the side of 1 that the exact
// comparison stress ≥ strength says (a NaN ratio stays NaN).
fn bond_ratio(stress: f32, strength: f32) -> f32 {
    let r = stress / strength;
    if bond_is_nan(r) {
        return r;
    }
    if stress >= strength {
        return max(r, 1.0);
    }
    return min(r, BOND_BELOW_ONE);
}

// The disc between spheres of radii `ra`, `rb` [m] (BondDisc::new): R̄ = λ·min(rA, rB).
fn bond_disc(radius_multiplier: f32, ra: f32, rb: f32) -> BondDisc {
    let r = radius_multiplier * min(ra, rb);
    let r2 = r * r;
    return BondDisc(r, BOND_PI * r2, 0.25 * BOND_PI * r2 * r2, 0.5 * BOND_PI * r2 * r2);
}

// Peak stresses (σmax, τmax) [Pa] of a bond (peak_stresses), SPEC (10) and (11).
fn peak_stresses(disc: BondDisc, s: BondState) -> vec2<f32> {
    // SPEC (10): σmax = −F̄n/A + |M̄s|·R̄/I
    let sigma = -s.normal_force / disc.area + length(s.bending_moment) * disc.radius / disc.inertia;
    // SPEC (11): τmax = |F̄s|/A + |M̄n|·R̄/J
    let tau = length(s.shear_force) / disc.area + abs(s.twist_moment) * disc.radius / disc.polar;
    return vec2<f32>(sigma, tau);
}

// Peak compressive stress σmin [Pa] (peak_compressive_stress), SPEC (11b): the mean
// compressive stress plus the bending stress, positive in compression.
fn peak_compressive_stress(disc: BondDisc, s: BondState) -> f32 {
    // SPEC (11b): σmin = F̄n/A + |M̄s|·R̄/I
    return s.normal_force / disc.area + length(s.bending_moment) * disc.radius / disc.inertia;
}

// The failure code of a bond in state `s` (failure_check): BOND_HOLDS, or the criterion with
// the largest stress/strength ratio among those reached (ratio ≥ 1), ties going to tension,
// then shear, then compression. A NaN ratio never breaks a bond (nor stops another from
// breaking it, as in Rust's f64::max).
fn failure_check(law: BondLaw, disc: BondDisc, s: BondState) -> u32 {
    let st = peak_stresses(disc, s);
    let sigma = st.x;
    let tau = st.y;
    // SPEC (10)
    let tension = bond_ratio(sigma, law.tensile_strength);
    var shear: f32;
    var compression: f32;
    if law.failure == BOND_MOHR_COULOMB {
        // SPEC (11a): τb' = τb + tan φb·max(0, σn), σn = F̄n/A
        let sigma_n = bond_max(s.normal_force / disc.area, 0.0);
        shear = bond_ratio(tau, law.shear_strength + law.friction * sigma_n);
        // SPEC (11b): σmin ≥ σcb
        compression = bond_ratio(peak_compressive_stress(disc, s), law.compressive_strength);
    } else {
        // SPEC (11)
        shear = bond_ratio(tau, law.shear_strength);
        compression = 0.0;
    }
    let worst = bond_max(bond_max(tension, shear), compression);
    if bond_is_nan(worst) || worst < 1.0 {
        // NaN stresses never break a bond here; the engine's stability check reports them.
        return BOND_HOLDS;
    }
    if worst == tension {
        return BOND_TENSION;
    }
    if worst == shear {
        return BOND_SHEAR;
    }
    return BOND_COMPRESSION;
}

// Constants of a bond (BondConst::new) between particles of radii `ra`, `rb` [m], masses
// `ma`, `mb` [kg] and moments of inertia `ia`, `ib` [kg·m²].
fn bond_const(law: BondLaw, ra: f32, rb: f32, ma: f32, mb: f32, ia: f32, ib: f32) -> BondConst {
    let disc = bond_disc(law.radius_multiplier, ra, rb);
    let kn = law.youngs_modulus / (ra + rb);
    let ks = law.stiffness_ratio * kn;
    let m = ma * mb / (ma + mb);
    let i = ia * ib / (ia + ib);
    // Viscous damping of ratio ζ on each of the four springs: c = 2ζ·√(m_red·k).
    let z2 = 2.0 * law.damping_ratio;
    return BondConst(
        disc,
        kn,
        ks,
        z2 * sqrt(m * kn * disc.area),
        z2 * sqrt(m * ks * disc.area),
        z2 * sqrt(i * ks * disc.polar),
        z2 * sqrt(i * kn * disc.inertia),
        0.0,
        0.0,
    );
}

// `v` turned into the plane of the disc of axis `n`, keeping its length (update_bond's
// rotate).
fn bond_rotate(v: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let len = length(v);
    let p = v - dot(v, n) * n;
    let pl = length(p);
    if pl > 0.0 {
        return p * (len / pl);
    }
    return p;
}

// Advances a bond by one step (update_bond) between spheres of radii ra, rb [m] at
// separation d = xb − xa [m] (position.wgsl's relative()), velocities va, vb [m/s] and spins
// wa, wb [rad/s] at the start of the step, over `dt` [s]. The state is updated in place.
// Returns BOND_HOLDS and the load on both particles in `load`, or the failure code if the
// elastic load reaches the strength, leaving `load` alone (the bond then carries nothing).
fn update_bond(law: BondLaw, k: BondConst, state: ptr<function, BondState>, d: vec3<f32>, ra: f32, rb: f32, va: vec3<f32>, vb: vec3<f32>, wa: vec3<f32>, wb: vec3<f32>, dt: f32, load: ptr<function, PairLoad>) -> u32 {
    let dist = length(d);
    var n = vec3<f32>(0.0, 0.0, 1.0);
    if dist > 0.0 {
        n = d / dist;
    }
    let disc = k.disc;

    // Contact point on the axis, splitting the gap in proportion to the radii.
    let la = dist * ra / (ra + rb);
    let lb = dist - la;
    // Velocity of B's material point at the disc relative to A's.
    let v_rel = (vb + cross(wb, -lb * n)) - (va + cross(wa, la * n));
    let vn = dot(v_rel, n); // > 0 while separating
    let vt = v_rel - vn * n;
    let w_rel = wb - wa;
    let wn = dot(w_rel, n);
    let wt = w_rel - wn * n;

    // Keep the stored shear and bending vectors in the plane of the disc as it turns.
    var s = *state;
    s.shear_force = bond_rotate(s.shear_force, n);
    s.bending_moment = bond_rotate(s.bending_moment, n);

    // Incremental elastic update (seed §2.3.1b): ΔF̄n = −k̄n·A·Δun, ΔF̄s = −k̄s·A·Δus,
    // ΔM̄n = −k̄s·J·Δθn, ΔM̄s = −k̄n·I·Δθs (loads on B).
    s.normal_force = s.normal_force - k.kn * disc.area * vn * dt;
    s.shear_force = s.shear_force - k.ks * disc.area * vt * dt;
    s.twist_moment = s.twist_moment - k.ks * disc.polar * wn * dt;
    s.bending_moment = s.bending_moment - k.kn * disc.inertia * wt * dt;
    *state = s;

    let mode = failure_check(law, disc, s);
    if mode != BOND_HOLDS {
        return mode;
    }

    // Load on B: F̄n pushes B away from A along +n when positive (compression).
    let force_b = s.normal_force * n + s.shear_force - k.cn * vn * n - k.cs * vt;
    let moment_b = s.twist_moment * n + s.bending_moment - k.ct * wn * n - k.cb * wt;
    (*load).force_a = -force_b;
    (*load).torque_a = -moment_b + cross(la * n, -force_b);
    (*load).torque_b = moment_b + cross(-lb * n, force_b);
    return BOND_HOLDS;
}
