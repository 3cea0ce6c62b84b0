// The time integration scheme: leapfrog (symplectic Euler) on positions and half-step
// velocities plus the full-step velocity estimate, the GPU twin of
// icedem/src/physics/integrate.rs, on the cell + offset positions of position.wgsl (SPEC
// §2.5), and the Cundall local damping of icedem/src/engine/simulation/integrate.rs (its
// `damp` closure); the same names, in f32. A parity test (tests/parity_integrate.rs) holds
// them together.
//
// The position moves by adding to its offset, a number below L, so a step loses at most half
// an f32 ulp of L (7.5·10⁻⁹ m for L = 0.125 m) wherever the particle is; the carry then moves
// whole cells into the index. Velocities are plain f32: each increment a·Δt is rounded to
// half an ulp of v, the same way step after step while a and the binade of v stay, so over
// many steps this is the larger error (the parity test's bound is reached). An increment
// below half an ulp of v is lost altogether: at 1 m/s (half an ulp 6·10⁻⁸ m/s) and the ice
// template's Δt = Tbc/50 ≈ 4.6·10⁻⁶ s, an acceleration below 0.013 m/s² leaves v as it is.

// Advances a velocity by Δt = dt [s] under acceleration a [m/s²] evaluated at the current
// step: v(t+Δt/2) = v(t−Δt/2) + a·Δt, v(t+Δt) ≈ v(t+Δt/2) + a·Δt/2. The spin's update (the
// CPU calls advance on a zero position for it) and the velocity half of advance.
fn advance_velocity(v_half: ptr<function, vec3<f32>>, v: ptr<function, vec3<f32>>, a: vec3<f32>, dt: f32) {
    *v_half = *v_half + a * dt;
    *v = *v_half + a * (0.5 * dt);
}

// Advances a particle at `cell`, `offset` [m] (cells of size l [m]) by dt [s] under
// acceleration a [m/s²] (advance): v(t+Δt/2) = v(t−Δt/2) + a·Δt, x(t+Δt) = x(t) +
// v(t+Δt/2)·Δt, v(t+Δt) ≈ v(t+Δt/2) + a·Δt/2. The offset stays in [0, l).
fn advance(cell: ptr<function, vec3<i32>>, offset: ptr<function, vec3<f32>>, v_half: ptr<function, vec3<f32>>, v: ptr<function, vec3<f32>>, a: vec3<f32>, dt: f32, l: f32) {
    advance_velocity(v_half, v, a, dt);
    *offset = *offset + *v_half * dt;
    carry(cell, offset, l);
    // Carry twice: a tiny negative offset −ε plus l rounds to l itself when ε is below half an
    // ulp of l, and the second carry turns that into offset 0 of the next cell.
    carry(cell, offset, l);
}

// Cundall local damping of a force or torque f [N or N·m] on a body moving at the half-step
// velocity or spin v [m/s or rad/s] with coefficient alpha α [-] (the `damp` closure):
// f − α·|f|·sign(v) per component, sign(0) = 0.
fn local_damping(f: vec3<f32>, v: vec3<f32>, alpha: f32) -> vec3<f32> {
    return f - alpha * abs(f) * sign(v);
}
