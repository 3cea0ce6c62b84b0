//! When the drifting ice first touches the structure: the distance the ice's spheres travel
//! along the relative drift before one of them touches the structure's surface, and the time
//! that takes with the level sheet's start-up ramp. `icedem check` prints it so that a short
//! trial (`--duration`) can be chosen to reach the contact.
//!
//! A sphere of radius r swept along a ray touches a triangle where the ray enters the
//! triangle's Minkowski sum with the ball of radius r: the triangle offset by ±r along its
//! normal, the capsules of radius r round its edges (which hold the prism's side walls) and
//! the balls at its corners (the capsules' ends). The entry is the earliest of those surfaces'
//! hits, each a plane or a quadratic; no stepping, so no tolerance to choose.

use crate::model::{travel_time, Model};
use crate::scenario::{Dynamics, Scenario};
use glam::DVec3;

/// When the ice meets the structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FirstContact {
    /// Some ice already touches (or overlaps) the structure at t = 0.
    AtStart,
    /// The ice's leading sphere touches the structure after drifting `gap` [m] at `time` [s].
    At { time: f64, gap: f64 },
    /// The relative drift carries no sphere onto the structure (no drift, or drift past it).
    Never,
}

/// The first contact of a built model: the ice spheres drift with the scenario's ice
/// velocity (the level sheet's, else the floes', the brash's or a lone ridge's), ramped up
/// over the level sheet's `ramp_time`, relative to a towed structure's velocity. A structure
/// on springs is taken as standing still until the ice meets it.
pub fn first_contact(s: &Scenario, model: &Model) -> FirstContact {
    let ice = &s.ice;
    let (velocity, ramp) = if let Some(l) = &ice.level {
        (l.velocity, l.ramp_time)
    } else if let Some(f) = &ice.floes {
        (f.velocity, 0.0)
    } else if let Some(b) = &ice.brash {
        (b.velocity, 0.0)
    } else if let Some(r) = &ice.ridge {
        (r.velocity, 0.0)
    } else {
        (DVec3::ZERO, 0.0)
    };
    let towed = match &s.structure.dynamics {
        Dynamics::Towed { velocity } => *velocity,
        _ => DVec3::ZERO,
    };
    let triangles: Vec<[DVec3; 3]> = model
        .mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| model.mesh.vertices[i as usize]))
        .collect();
    let spheres = model.particles.iter().map(|p| (p.position, p.radius));
    // A towed structure moves from t = 0 at full speed while the sheet ramps: the relative
    // travel is then no longer the ramp's closed form, and the ramp is left out (a towed
    // structure's template has no ramp).
    let (relative, ramp) = if towed == DVec3::ZERO {
        (velocity, ramp)
    } else {
        (velocity - towed, 0.0)
    };
    let speed = relative.length();
    if let Some(0.0) = sweep_distance(spheres.clone(), &triangles, DVec3::X, 0.0) {
        return FirstContact::AtStart;
    }
    if speed.is_nan() || speed <= 0.0 {
        return FirstContact::Never;
    }
    match sweep_distance(spheres, &triangles, relative / speed, f64::INFINITY) {
        Some(0.0) => FirstContact::AtStart,
        Some(gap) => FirstContact::At {
            time: travel_time(gap, speed, ramp),
            gap,
        },
        None => FirstContact::Never,
    }
}

/// The least distance [m] ≥ 0 that any of the `spheres` (centre [m], radius [m]) travels
/// along the unit vector `direction` before it touches one of the `triangles` [m]: 0 for a
/// sphere that touches or overlaps one at the start, `None` when none is met within
/// `max_distance` [m].
pub fn sweep_distance(
    spheres: impl Iterator<Item = (DVec3, f64)>,
    triangles: &[[DVec3; 3]],
    direction: DVec3,
    max_distance: f64,
) -> Option<f64> {
    let u = direction;
    // Two axes across the drift: a triangle whose extent across it misses a sphere's disc
    // by more than r cannot be met, which leaves few pairs to test exactly.
    let e1 = u.any_orthonormal_vector();
    let e2 = u.cross(e1);
    let across: Vec<[f64; 4]> = triangles
        .iter()
        .map(|t| {
            let (a, b) = (t.map(|v| v.dot(e1)), t.map(|v| v.dot(e2)));
            [
                a[0].min(a[1]).min(a[2]),
                a[0].max(a[1]).max(a[2]),
                b[0].min(b[1]).min(b[2]),
                b[0].max(b[1]).max(b[2]),
            ]
        })
        .collect();
    let mut best = max_distance;
    let mut found = false;
    for (c, r) in spheres {
        let (c1, c2) = (c.dot(e1), c.dot(e2));
        for (t, b) in triangles.iter().zip(&across) {
            if c1 + r < b[0] || c1 - r > b[1] || c2 + r < b[2] || c2 - r > b[3] {
                continue;
            }
            if let Some(s) = sweep_triangle(c, r, u, t) {
                if s <= best {
                    best = s;
                    found = true;
                    if s == 0.0 {
                        return Some(0.0);
                    }
                }
            }
        }
    }
    found.then_some(best)
}

/// The distance [m] ≥ 0 a sphere of centre `c` and radius `r` travels along unit `u` before
/// it touches triangle `t`; 0 when it touches at the start.
fn sweep_triangle(c: DVec3, r: f64, u: DVec3, t: &[DVec3; 3]) -> Option<f64> {
    if (closest_point(c, t) - c).length() <= r {
        return Some(0.0);
    }
    let mut best: Option<f64> = None;
    let mut take = |s: f64| {
        if s >= 0.0 && best.is_none_or(|b| s < b) {
            best = Some(s);
        }
    };
    // The two faces of the slab: planes n·x = n·a ± r, hit inside the triangle.
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    if n.length_squared() > 0.0 {
        let n = n.normalize();
        let nu = n.dot(u);
        if nu != 0.0 {
            for side in [r, -r] {
                let s = (n.dot(t[0]) + side - n.dot(c)) / nu;
                if inside(c + s * u - side * n, t, n) {
                    take(s);
                }
            }
        }
    }
    // The capsules round the edges: the cylinder part, then the balls at the ends.
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let d = b - a;
        let len2 = d.length_squared();
        if len2 > 0.0 {
            // |m + s·u|² − ((m + s·u)·d)²/|d|² = r², m = c − a.
            let m = c - a;
            let (md, ud) = (m.dot(d), u.dot(d));
            let qa = len2 - ud * ud;
            let qb = len2 * m.dot(u) - md * ud;
            let qc = len2 * (m.length_squared() - r * r) - md * md;
            if let Some(s) = first_root(qa, qb, qc) {
                let along = md + s * ud;
                if (0.0..=len2).contains(&along) {
                    take(s);
                }
            }
        }
        if let Some(s) = first_root(1.0, (c - a).dot(u), (c - a).length_squared() - r * r) {
            take(s);
        }
    }
    best
}

/// The smaller root of a·s² + 2·b·s + c = 0 (a > 0), if real.
fn first_root(a: f64, b: f64, c: f64) -> Option<f64> {
    if a.is_nan() || a <= 1e-300 {
        return None;
    }
    let disc = b * b - a * c;
    (disc >= 0.0).then(|| (-b - disc.sqrt()) / a)
}

/// Whether point `p` in the plane of triangle `t` (unit normal `n`) lies inside it.
fn inside(p: DVec3, t: &[DVec3; 3], n: DVec3) -> bool {
    (0..3).all(|k| (t[(k + 1) % 3] - t[k]).cross(p - t[k]).dot(n) >= 0.0)
}

/// The point of triangle `t` nearest `p` (Ericson, Real-Time Collision Detection §5.1.5).
fn closest_point(p: DVec3, t: &[DVec3; 3]) -> DVec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

#[cfg(test)]
mod tests {
    // Rule: a swept sphere meets a triangle where a hand calculation says (face, edge,
    // corner), at 0 when it already touches, and never when it passes beside it.
    use super::*;

    /// A triangle in the plane x = 1 spanning y, z in 0..=1.
    fn wall() -> [DVec3; 3] {
        [
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(1.0, 0.0, 1.0),
        ]
    }

    fn sweep(c: DVec3, r: f64) -> Option<f64> {
        sweep_distance([(c, r)].into_iter(), &[wall()], DVec3::X, f64::INFINITY)
    }

    #[test]
    fn a_sphere_meets_the_face_edge_and_corner_where_geometry_says() {
        let eq = |a: Option<f64>, b: f64| (a.expect("a contact") - b).abs() < 1e-12;
        // Face: the centre 0.9 m from the plane, radius 0.1 m: 0.8 m.
        assert!(eq(sweep(DVec3::new(0.1, 0.2, 0.2), 0.1), 0.8));
        // Edge z = 0, the centre 0.06 m below it: it touches when (1 − x)² + 0.06² = 0.1²,
        // after 1 − √(0.01 − 0.0036) = 0.92 m.
        let s = 1.0 - (0.01f64 - 0.0036).sqrt();
        assert!(eq(sweep(DVec3::new(0.0, 0.5, -0.06), 0.1), s));
        // Corner (1, 0, 0), the centre offset (−0.05, −0.05) across: 1 − √(0.01 − 0.005).
        let s = 1.0 - (0.01f64 - 0.005).sqrt();
        assert!(eq(sweep(DVec3::new(0.0, -0.05, -0.05), 0.1), s));
        // Touching at the start, and overlapping.
        assert_eq!(sweep(DVec3::new(0.9, 0.2, 0.2), 0.1), Some(0.0));
        assert_eq!(sweep(DVec3::new(1.05, 0.2, 0.2), 0.1), Some(0.0));
        // Beside it, and behind it (drifting away).
        assert_eq!(sweep(DVec3::new(0.0, 2.0, 0.2), 0.1), None);
        assert_eq!(sweep(DVec3::new(1.5, 0.2, 0.2), 0.1), None);
        // The nearest of several spheres wins; beyond max_distance none is reported.
        let spheres = [
            (DVec3::new(0.0, 0.2, 0.2), 0.1),
            (DVec3::new(0.5, 0.3, 0.3), 0.1),
        ];
        let s = sweep_distance(spheres.into_iter(), &[wall()], DVec3::X, f64::INFINITY);
        assert!(eq(s, 0.4));
        assert_eq!(
            sweep_distance(spheres.into_iter(), &[wall()], DVec3::X, 0.3),
            None
        );
    }
}
