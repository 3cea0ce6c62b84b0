//! The time integration scheme, shared by the engine and the physics tests.
//!
//! Leapfrog (symplectic Euler) on positions and half-step velocities, plus a velocity
//! estimate at the full step for the velocity-dependent forces (dashpots, drag, friction
//! springs). Without that estimate a dashpot reads a velocity half a step old, and a head-on
//! impact at Δt = Tbc/50 returns e = 0.1 as 0.096 (−4 %); with it the error is below 0.3 %
//! for e = 0.1…0.9 (test `head_on_impact_returns_restitution_within_one_percent`).

use glam::DVec3;

/// Translational (or rotational) state of one degree-of-freedom vector.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kinematics {
    /// Position [m] (unused, zero, for rotations).
    pub x: DVec3,
    /// Half-step velocity v(t − Δt/2) [m/s] that moved the body to x.
    pub v_half: DVec3,
    /// Velocity estimate at the full step v(t) [m/s], read by the force laws.
    pub v: DVec3,
}

/// Advances by `dt` [s] under acceleration `a` [m/s²] evaluated at the current step:
/// v(t+Δt/2) = v(t−Δt/2) + a·Δt, x(t+Δt) = x(t) + v(t+Δt/2)·Δt, v(t+Δt) ≈ v(t+Δt/2) + a·Δt/2.
#[inline]
pub fn advance(x: &mut DVec3, v_half: &mut DVec3, v: &mut DVec3, a: DVec3, dt: f64) {
    *v_half += a * dt;
    *x += *v_half * dt;
    *v = *v_half + a * (0.5 * dt);
}
