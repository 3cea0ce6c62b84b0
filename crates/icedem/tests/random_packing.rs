//! Rule pinned: the random packing (SPEC §1.1, §2.4b) is a seeded polydisperse dense packing
//! without overlaps, radii in its band, a stated packing fraction and coordination, the mass
//! of its box, a count known before it is built, a floating draft of ρi/ρw·h, and no
//! preferred bond direction in the horizontal plane (where the lattices have one).

use icedem::assemble::packing::random::{RADIUS_BAND, TOLERANCE};
use icedem::assemble::{build, estimate};
use icedem::engine::Simulation;
use icedem::model::Model;
use icedem::scenario::presets::free_sheet;
use icedem::scenario::{parse, templates, Packing, Scenario};

/// The level-cone sheet (6 × 4 m, h = 0.25 m, d = 0.125 m: h/d = 2) in `packing`.
fn level_cone(packing: &str, seed: u64) -> Scenario {
    let t = templates::find("level-cone").unwrap();
    let src = t
        .source
        .replace("packing = \"cubic\"", &format!("packing = \"{packing}\""))
        .replace("seed = 1", &format!("seed = {seed}"));
    parse(&src, "level-cone.toml").unwrap()
}

fn coordination(m: &Model) -> Vec<usize> {
    let mut c = vec![0; m.particles.len()];
    for b in &m.bonds {
        c[b[0] as usize] += 1;
        c[b[1] as usize] += 1;
    }
    c
}

/// Whether particle `i` is at least `margin` [m] from the sheet's sides (x ∈ [−6.88, −0.88],
/// y ∈ [−2, 2] in the level-cone template).
fn interior(m: &Model, i: usize, margin: f64) -> bool {
    let p = m.particles[i].position;
    p.x > -6.88 + margin && p.x < -0.88 - margin && p.y > -2.0 + margin && p.y < 2.0 - margin
}

#[test]
fn random_sheet_has_no_overlap_and_radii_in_the_band() {
    let s = level_cone("random", 1);
    let m = build(&s).unwrap();
    let d = 0.125;
    let p = &m.particles;
    let positions: Vec<_> = p.iter().map(|q| q.position).collect();
    let radii: Vec<f64> = p.iter().map(|q| q.radius).collect();
    // Every pair closer than touching: none, to round-off.
    let overlapping =
        icedem::model::neighbors::pairs_within(&positions, &radii, -1e-12, |_, _| true);
    assert!(overlapping.is_empty(), "{} overlaps", overlapping.len());
    // The radii shrink by the packing's scale (1–2 %) and the final cut (≤ TOLERANCE).
    let scale = m.level_diameter / d;
    assert!(scale > 0.97 && scale <= 1.0, "scale {scale}");
    let (a, b) = RADIUS_BAND;
    for r in &radii {
        assert!(
            *r >= a * scale * (1.0 - TOLERANCE) * 0.5 * d - 1e-12
                && *r <= b * scale * 0.5 * d + 1e-12,
            "radius {r}"
        );
    }
    // Polydisperse: the band is used, not one size.
    let (lo, hi) = radii.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
        (lo.min(*r), hi.max(*r))
    });
    assert!(
        lo < 0.82 * 0.5 * d && hi > 1.18 * scale * 0.5 * d,
        "{lo} {hi}"
    );
    // Inside the declared box, bottom and top at the declared thickness.
    let bottom = p
        .iter()
        .map(|q| q.position.z - q.radius)
        .fold(f64::INFINITY, f64::min);
    let top = p
        .iter()
        .map(|q| q.position.z + q.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    let draft = 900.0 / 1025.0 * 0.25;
    assert!((bottom + draft).abs() < 0.02 * d, "bottom {bottom}");
    assert!((top - (0.25 - draft)).abs() < 0.02 * d, "top {top}");
}

#[test]
fn random_sheet_is_dense_and_bonded_to_six_to_eight_neighbours() {
    let m = build(&level_cone("random", 1)).unwrap();
    let solid: f64 = m
        .particles
        .iter()
        .map(|q| 4.0 / 3.0 * std::f64::consts::PI * q.radius.powi(3))
        .sum();
    let fraction = solid / (6.0 * 4.0 * 0.25);
    // Measured 0.550 (seed 1); a bulk random close packing is 0.64, the walls of a sheet two
    // diameters thick leave a looser layer along them.
    assert!(
        (0.53..0.58).contains(&fraction),
        "packing fraction {fraction}"
    );
    let c = coordination(&m);
    let inner: Vec<usize> = (0..c.len()).filter(|&i| interior(&m, i, 0.25)).collect();
    let mean = inner.iter().map(|&i| c[i]).sum::<usize>() as f64 / inner.len() as f64;
    // Measured 6.1 at h/d = 2 (7.3 at h/d = 4).
    assert!((5.5..7.5).contains(&mean), "mean coordination {mean}");
    // Every particle bonded: no loose spheres in the sheet.
    assert!(c.iter().all(|&k| k >= 1), "a particle without bonds");
}

#[test]
fn random_sheet_has_the_mass_of_its_box_and_the_counted_size() {
    let s = level_cone("random", 1);
    let m = build(&s).unwrap();
    let mass: f64 = m.particles.iter().map(|q| q.mass).sum();
    assert!(
        (mass / (900.0 * 6.0 * 4.0 * 0.25) - 1.0).abs() < 1e-12,
        "{mass} kg"
    );
    let e = estimate(&s).unwrap();
    assert_eq!(e.particles, m.particles.len() as f64);
    assert!(
        e.bonds >= m.bonds.len() as f64,
        "{} < {}",
        e.bonds,
        m.bonds.len()
    );
    assert!(
        e.bonds < 1.6 * m.bonds.len() as f64,
        "{} ≫ {}",
        e.bonds,
        m.bonds.len()
    );
}

#[test]
fn random_sheet_is_seeded() {
    let a = build(&level_cone("random", 1)).unwrap();
    let b = build(&level_cone("random", 1)).unwrap();
    let c = build(&level_cone("random", 2)).unwrap();
    let bits = |m: &Model| -> Vec<u64> {
        m.particles
            .iter()
            .flat_map(|q| {
                [
                    q.position.x,
                    q.position.y,
                    q.position.z,
                    q.radius,
                    q.mass,
                    q.height,
                ]
                .map(f64::to_bits)
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.bonds, b.bonds);
    assert_ne!(bits(&a), bits(&c));
}

/// Amplitudes |⟨cos kθ, sin kθ⟩| of the azimuths θ of the bonds between interior particles,
/// each weighted by its horizontal share (a vertical bond has no azimuth), for k = 2, 4, 6.
fn azimuth_harmonics(m: &Model) -> [f64; 3] {
    let mut sums = [(0.0f64, 0.0f64); 3];
    let mut weight = 0.0;
    for b in &m.bonds {
        let (i, j) = (b[0] as usize, b[1] as usize);
        if !(interior(m, i, 0.5) && interior(m, j, 0.5)) {
            continue;
        }
        let g = m.particles[j].position - m.particles[i].position;
        let w = g.x.hypot(g.y) / g.length();
        let theta = g.y.atan2(g.x);
        for (k, s) in sums.iter_mut().enumerate() {
            let n = 2.0 * (k + 1) as f64;
            s.0 += w * (n * theta).cos();
            s.1 += w * (n * theta).sin();
        }
        weight += w;
    }
    sums.map(|(c, s)| c.hypot(s) / weight)
}

#[test]
fn random_bonds_have_no_preferred_horizontal_direction() {
    // A bond direction spread evenly over the circle has zero harmonics; N bonds drawn at
    // random give about 1/√N (here ~0.013). The lattices have large ones: cubic 1 in k = 4,
    // hexagonal (and the irregular packing, which keeps its bond graph) 0.55 in k = 6 (its
    // bonds between layers point 30° off those in a layer, which cancels part). Measured
    // for the random packing at h/d = 2, seeds 1, 2, 3: k = 2: 0.004, 0.007, 0.004; k = 4:
    // 0.022, 0.013, 0.003; k = 6: 0.054, 0.008, 0.023 (a sheet two spheres thick forms
    // close-packed patches, each in its own direction; at h/d = 4 all ≤ 0.012).
    let bound = 0.08;
    let random = azimuth_harmonics(&build(&level_cone("random", 1)).unwrap());
    assert!(random.iter().all(|&a| a < bound), "random {random:?}");
    let cubic = azimuth_harmonics(&build(&level_cone("cubic", 1)).unwrap());
    assert!(cubic[1] > 0.9, "cubic {cubic:?}");
    let hexagonal = azimuth_harmonics(&build(&level_cone("hexagonal", 1)).unwrap());
    assert!(hexagonal[2] > 0.4, "hexagonal {hexagonal:?}");
}

#[test]
fn released_random_sheet_floats_at_its_draft() {
    // As tests/floating_draft.rs: a 1 × 1 m sheet of 0.3 m, d = 0.1 m (h/d = 3), E = 2 MPa,
    // released with its bottom at the waterline, the draft averaged over the last 4 s of 12 s.
    let mut s = free_sheet(1.0, 1.0, 0.3, 0.1);
    s.ice.level.as_mut().unwrap().packing = Packing::Random;
    s.element.youngs_modulus = 2e6;
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    let bottom = |sim: &Simulation| {
        sim.position
            .iter()
            .zip(&sim.radius)
            .map(|(p, r)| p.z - r)
            .fold(f64::INFINITY, f64::min)
    };
    let lift = -bottom(&sim);
    for p in sim.position.iter_mut() {
        p.z += lift;
    }
    let steps = (12.0 / model.dt) as u64;
    let tail = (4.0 / model.dt) as u64;
    let (mut sum, mut count, mut k) = (0.0, 0u64, 0u64);
    sim.run(steps, |sim, _| {
        k += 1;
        if k > steps - tail {
            sum += bottom(sim);
            count += 1;
        }
    });
    let draft = -sum / count as f64;
    let expected = 900.0 / 1025.0 * 0.3;
    eprintln!("random: draft {draft:.5} m, expected {expected:.5} m, lift {lift:.4} m");
    assert!(
        lift > 0.9 * expected,
        "started at its draft already: {lift}"
    );
    assert!(
        (draft - expected).abs() / expected < 0.02,
        "draft {draft} m, expected {expected} m"
    );
}

#[test]
fn floes_fill_with_the_random_packing() {
    let t = templates::find("floes-circle").unwrap();
    let src = t
        .source
        .replace("packing = \"cubic\"", "packing = \"random\"");
    let s = parse(&src, "floes-circle.toml").unwrap();
    let m = build(&s).unwrap();
    assert!(m.particles.len() > 1000);
    // The count bounds the build.
    assert!(estimate(&s).unwrap().particles >= m.particles.len() as f64);
    let c = coordination(&m);
    let mean = c.iter().sum::<usize>() as f64 / c.len() as f64;
    assert!(mean > 4.0, "mean coordination {mean}");
    // No two spheres overlap, within a floe or between floes.
    let positions: Vec<_> = m.particles.iter().map(|q| q.position).collect();
    let radii: Vec<f64> = m.particles.iter().map(|q| q.radius).collect();
    let overlapping =
        icedem::model::neighbors::pairs_within(&positions, &radii, -1e-12, |_, _| true);
    assert!(overlapping.is_empty(), "{} overlaps", overlapping.len());
}
