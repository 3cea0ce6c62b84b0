//! Rule pinned: rolling resistance against the structure (SPEC §2.4b, "rubble that resists"),
//! by the closed form of `icedem validate`'s slope case
//! ([`icedem::validation::analytic::rolling`]): a sphere rests on a slope while tan θ ≤ μr
//! and rolls down above it at a = g·(sin θ − μr·cos θ)/1.4 without slipping.

#[test]
fn a_sphere_rests_on_a_slope_below_the_rolling_angle_and_rolls_above_it() {
    use icedem::validation::analytic::rolling::{on_slope, MU_R, SLOPES_DEG};
    for theta in SLOPES_DEG {
        let s = on_slope(theta, MU_R, 1).unwrap();
        if theta.to_radians().tan() > MU_R {
            assert!(
                (s.travel / s.expected - 1.0).abs() < 0.02,
                "{s:?} should roll as the closed form"
            );
            assert!(s.slip.abs() < 1e-3 * s.travel, "{s:?} slides");
        } else {
            // At rest: a creep far below free rolling (the capped constant torque stops the
            // rolling each step, after one step of friction torque).
            assert!(s.travel.abs() < 1e-3 * s.free, "{s:?} should rest");
        }
    }
    // Without rolling resistance it rolls down even the gentlest slope.
    let free = on_slope(SLOPES_DEG[0], 0.0, 1).unwrap();
    assert!((free.travel / free.expected - 1.0).abs() < 0.02, "{free:?}");
}
