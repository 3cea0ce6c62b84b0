// Crushing at the ice–structure interface (SPEC §2.4b): the GPU twin of
// icedem/src/physics/crushing.rs (patch_area, crushed_volume, shrink), the same names, in
// f32, and the record of what one particle's structure contacts crushed in a step
// (CrushEntry), which the `structure` stage writes and `integrate` applies
// (Simulation::crush_particle). tests/parity_crushing.rs holds the two together.

// π [-], rounded to f32.
const CRUSHING_PI: f32 = 3.14159265358979;
// The particle flag of a particle crushed away at the structure (simulation.rs's REMOVED),
// in the flags byte of info.x >> 8 (state.rs): held still with radius 0, in no contact, its
// bonds broken in mode crushing.
const REMOVED: u32 = 4u;
// CrushEntry.contacts: the particle lost volume this step, or a held contact reached its
// centre (the CPU's `lost > 0 || through`): integrate applies the entry.
const CRUSH_CHANGED: u32 = 0x40000000u;
// CrushEntry.contacts: the particle is removed this step.
const CRUSH_REMOVED: u32 = 0x80000000u;
// CrushEntry.contacts: the count of contacts held at the crushing limit.
const CRUSH_COUNT: u32 = 0xffffu;

// The crushing law of the model (CrushingLaw with a constant pc; a pressure–area law stays
// on the CPU backend).
struct CrushingParams {
    // 1 with the crushing contact, 0 without (the cap never acts, no entry is written) [-].
    on: u32,
    // Crushing pressure pc [Pa].
    pressure: f32,
    // Fraction of its initial volume below which a crushed particle is removed [-].
    removal_fraction: f32,
    pad: u32,
}

// What one particle's structure contacts crushed this step (32 bytes per entry of the
// structure's entry list): the ice force on the structure carried by its contacts held at
// pc·A [N]; those contacts (CRUSH_COUNT) with CRUSH_CHANGED and CRUSH_REMOVED; and, when
// changed, the particle's radius [m], the factor of its mass and represented volume [-] and
// its remaining fraction of the initial volume [-] after the step (Shrunk), and the sphere
// volume crushed away, min(ΔV, V) [m³].
struct CrushEntry {
    force: vec3<f32>,
    contacts: u32,
    radius: f32,
    scale: f32,
    remaining: f32,
    crushed: f32,
}

// Contact patch A = π·(2Rδ − δ²) of a sphere of radius r [m] with overlap δ [m] against a
// plane [m²] (patch_area): 0 apart, πR² once the plane reaches the centre. Written
// δ·(2R − δ), one rounding fewer.
fn patch_area(r: f32, overlap: f32) -> f32 {
    if overlap <= 0.0 {
        return 0.0;
    }
    let d = min(overlap, r);
    return CRUSHING_PI * (d * (2.0 * r - d));
}

// Volume the wall crushes from a capped contact in one step, ΔV = A·max(δ̇, 0)·Δt [m³]
// (crushed_volume).
fn crushed_volume(area: f32, overlap_rate: f32, dt: f32) -> f32 {
    return area * max(overlap_rate, 0.0) * dt;
}

// Sphere volume 4/3·π·r³ [m³] (shrink's V).
fn sphere_volume(r: f32) -> f32 {
    return 4.0 / 3.0 * CRUSHING_PI * r * r * r;
}

// A particle after losing volume (Shrunk): radius [m], the factor V_new/V_old its mass and
// volume follow [-], its remaining fraction [-], and whether it is removed.
struct Shrunk {
    radius: f32,
    scale: f32,
    remaining: f32,
    removed: bool,
}

// The particle of radius r [m] holding `remaining` [-] of its initial volume after it lost
// `lost` [m³] (shrink): R_new = (3·V_new/4π)^⅓, removed below `removal_fraction` [-]. The
// radius is R·(V_new/V)^⅓ with the cube root of 1 − x, x = ΔV/V, from its series while x is
// below 10⁻² (a step takes ~10⁻⁵ of a particle): the decrement then keeps its own 2⁻²⁴, and
// the radius, carried over thousands of crushed steps, takes one rounding a step instead of
// pow's error (loose in WGSL) a step.
fn shrink(r: f32, remaining: f32, lost: f32, removal_fraction: f32) -> Shrunk {
    let v = sphere_volume(r);
    let v_new = max(v - lost, 0.0);
    let scale = select(0.0, v_new / v, v > 0.0);
    let left = remaining * scale;
    var radius = 0.0;
    if v_new > 0.0 {
        let x = lost / v;
        if x < 1e-2 {
            // (1 − x)^⅓ = 1 − x/3 − x²/9 − 5x³/81 − 10x⁴/243 − … (next term < 10⁻¹¹).
            radius = r - r * x * (1.0 / 3.0 + x * (1.0 / 9.0 + x * (5.0 / 81.0 + x * (10.0 / 243.0))));
        } else {
            radius = r * pow(scale, 1.0 / 3.0);
        }
    }
    return Shrunk(radius, scale, left, left < removal_fraction || v_new <= 0.0);
}
