//! The automatic time step (SPEC 7): Δt = Tbc / divisor, with Tbc the binary contact time of
//! the stiffest, lightest pair of the model.

use super::contact::{contact_time, damping_ratio};

/// Automatic time step Δt = Tbc/divisor [s] for a model whose stiffest particle has normal
/// stiffness `k_max` [N/m] and whose lightest has mass `m_min` [kg]. `extra_stiffness` [N/m]
/// is stiffness acting in parallel on one particle (Kb boundary springs). Taking the largest
/// stiffness with the smallest mass bounds every real pair, so the step is safe for all.
pub fn auto_time_step(
    k_max: f64,
    extra_stiffness: f64,
    m_min: f64,
    restitution: f64,
    divisor: f64,
) -> f64 {
    // Pair mass of two equal lightest particles is m_min (SPEC 5).
    contact_time(k_max + extra_stiffness, m_min, damping_ratio(restitution)) / divisor
}

#[cfg(test)]
mod tests {
    // Rule pinned: Δt = Tbc/50 with Tbc = π/√((2Kn/M)(1 − ζ²)), SPEC (7).
    use super::*;

    #[test]
    fn matches_the_closed_form() {
        let (k, m, e): (f64, f64, f64) = (1e8, 0.5, 1.0);
        let expected = std::f64::consts::PI / (2.0 * k / m).sqrt() / 50.0;
        assert!((auto_time_step(k, 0.0, m, e, 50.0) - expected).abs() < 1e-18);
        // Damping lengthens the contact: a smaller restitution gives a larger step.
        assert!(auto_time_step(k, 0.0, m, 0.1, 50.0) > expected);
        // A boundary spring in parallel shortens it.
        assert!(auto_time_step(k, k, m, e, 50.0) < expected);
    }
}
