//! Rule pinned: a brash field (SPEC §1.1) covers its target surface concentration within
//! ±0.03 (measured on a raster of the built particles' footprints, 0.3–0.9), its pieces'
//! size and thickness statistics lie within 10 % of the inputs, no two pieces overlap and
//! every piece lies in the field, the same seed gives the same bits (another seed another
//! field), clusters are bonded inside a piece only, and a released field settles to the
//! hydrostatic draft ρi/ρw·h within 2 % (SPEC §2.3).

use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::model::{BodyKind, Model};
use icedem::scenario::{parse, templates, Dynamics, Scenario};

fn channel() -> Scenario {
    let t = templates::find("brash-channel").expect("template");
    parse(t.source, "brash-channel.toml").expect("valid")
}

/// Pieces of a model: per body, its particle indices.
fn pieces(m: &Model) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); m.bodies.len()];
    for (i, p) in m.particles.iter().enumerate() {
        out[p.body as usize].push(i);
    }
    out
}

/// Surface concentration measured on a raster of `cell` [m]: the share of cell centres of
/// the field that lie under the square footprint (side 2r) of some particle.
fn raster_concentration(m: &Model, s: &Scenario, cell: f64) -> f64 {
    let b = s.ice.brash.as_ref().unwrap();
    let (nx, ny) = (
        (b.length / cell).round() as usize,
        (b.width / cell).round() as usize,
    );
    let mut covered = vec![false; nx * ny];
    for p in &m.particles {
        let (x, y) = (p.position.x - b.position[0], p.position.y - b.position[1]);
        let r = p.radius;
        let i0 = ((x - r) / cell - 0.5).ceil().max(0.0) as usize;
        let i1 = (((x + r) / cell - 0.5).floor() as usize).min(nx - 1);
        let j0 = ((y - r) / cell - 0.5).ceil().max(0.0) as usize;
        let j1 = (((y + r) / cell - 0.5).floor() as usize).min(ny - 1);
        for j in j0..=j1 {
            for i in i0..=i1 {
                covered[j * nx + i] = true;
            }
        }
    }
    covered.iter().filter(|&&c| c).count() as f64 / (nx * ny) as f64
}

#[test]
fn concentration_lands_within_three_hundredths_of_the_target() {
    for target in [0.3, 0.5, 0.7, 0.8, 0.9] {
        let mut s = channel();
        s.ice.brash.as_mut().unwrap().concentration = target;
        let m = build(&s).expect("builds");
        let measured = raster_concentration(&m, &s, 0.01);
        eprintln!(
            "target {target}: measured {measured:.4}, {} pieces",
            m.bodies.len()
        );
        assert!(
            (measured - target).abs() <= 0.03,
            "target {target}, measured {measured}"
        );
    }
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (
        m,
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt(),
    )
}

#[test]
fn size_and_thickness_statistics_match_the_inputs() {
    // A larger field for the statistics (≈ 1,000 pieces), the limits at their ±3σ defaults.
    let mut s = channel();
    {
        let b = s.ice.brash.as_mut().unwrap();
        b.length = 30.0;
        b.width = 20.0;
        b.position = [-40.0, -10.0];
        b.concentration = 0.6;
        b.layer_thickness = b.thickness_mean;
        b.size_variance = 0.015;
        b.size_min = 0.6 - 3.0 * 0.015f64.sqrt();
        b.size_max = 0.6 + 3.0 * 0.015f64.sqrt();
        b.thickness_variance = 0.003;
        b.thickness_min = 0.3 - 3.0 * 0.003f64.sqrt();
        b.thickness_max = 0.3 + 3.0 * 0.003f64.sqrt();
    }
    let b = s.ice.brash.clone().unwrap();
    let m = build(&s).expect("builds");
    let mut sizes = Vec::new();
    let mut thick = Vec::new();
    for piece in pieces(&m) {
        // A piece is n × n particles of diameter size/n and height its thickness.
        let n = (piece.len() as f64).sqrt();
        assert_eq!(
            n.fract(),
            0.0,
            "a square cluster: {} particles",
            piece.len()
        );
        let p = &m.particles[piece[0]];
        sizes.push(n * 2.0 * p.radius);
        thick.push(p.height);
    }
    assert!(sizes.len() > 900, "{}", sizes.len());
    let (sm, ss) = mean_std(&sizes);
    let (tm, ts) = mean_std(&thick);
    eprintln!(
        "{} pieces: size {sm:.4} ± {ss:.4} m (input {} ± {:.4}), thickness {tm:.4} ± {ts:.4} m (input {} ± {:.4})",
        sizes.len(),
        b.size_mean,
        b.size_variance.sqrt(),
        b.thickness_mean,
        b.thickness_variance.sqrt()
    );
    let within = |x: f64, want: f64| (x - want).abs() <= 0.1 * want;
    assert!(within(sm, b.size_mean), "size mean {sm}");
    assert!(within(ss, b.size_variance.sqrt()), "size std {ss}");
    assert!(within(tm, b.thickness_mean), "thickness mean {tm}");
    assert!(
        within(ts, b.thickness_variance.sqrt()),
        "thickness std {ts}"
    );
    assert!(sizes
        .iter()
        .all(|&x| x >= b.size_min - 1e-12 && x <= b.size_max + 1e-12));
    assert!(thick
        .iter()
        .all(|&x| x >= b.thickness_min && x <= b.thickness_max));
}

#[test]
fn no_two_pieces_overlap_and_every_piece_lies_in_the_field() {
    for target in [0.5, 0.9] {
        let mut s = channel();
        s.ice.brash.as_mut().unwrap().concentration = target;
        let b = s.ice.brash.clone().unwrap();
        let m = build(&s).expect("builds");
        let n = m.particles.len();
        // Spheres of different pieces never overlap (brute force over all pairs).
        let mut closest = f64::INFINITY;
        for i in 0..n {
            for j in i + 1..n {
                let (p, q) = (&m.particles[i], &m.particles[j]);
                if p.body == q.body {
                    continue;
                }
                let gap = (p.position - q.position).length() - p.radius - q.radius;
                closest = closest.min(gap);
            }
        }
        assert!(
            closest > 0.0,
            "C = {target}: pieces overlap by {}",
            -closest
        );
        // Footprints (square of side 2r around each particle) inside the rectangle.
        for p in &m.particles {
            let (x, y) = (p.position.x - b.position[0], p.position.y - b.position[1]);
            assert!(
                x - p.radius >= -1e-9 && x + p.radius <= b.length + 1e-9,
                "{x}"
            );
            assert!(
                y - p.radius >= -1e-9 && y + p.radius <= b.width + 1e-9,
                "{y}"
            );
        }
        // Bonds only inside a piece, and every cluster of several particles bonded.
        assert!(m
            .bonds
            .iter()
            .all(|[a, c]| m.particles[*a as usize].body == m.particles[*c as usize].body));
        let mut bonded = vec![false; m.bodies.len()];
        for [a, _] in &m.bonds {
            bonded[m.particles[*a as usize].body as usize] = true;
        }
        for (k, piece) in pieces(&m).iter().enumerate() {
            assert_eq!(bonded[k], piece.len() > 1, "piece {k}");
        }
        assert!(m.bodies.iter().all(|b| b.kind == BodyKind::Brash));
    }
}

#[test]
fn the_same_seed_gives_the_same_field() {
    let bits = |s: &Scenario| -> Vec<u64> {
        build(s)
            .unwrap()
            .particles
            .iter()
            .flat_map(|p| {
                [p.position.x, p.position.y, p.position.z, p.radius, p.height].map(f64::to_bits)
            })
            .collect()
    };
    let s = channel();
    assert_eq!(bits(&s), bits(&s));
    let mut other = channel();
    other.run.seed += 1;
    assert_ne!(bits(&s), bits(&other));
}

#[test]
fn a_released_field_settles_to_its_hydrostatic_draft() {
    // A few pieces (2 m × 2 m at C = 0.5, one piece deep: ~30 particles) on a soft lattice
    // (E = 2 MPa: the draft does not depend on E, and the step is 20× longer), released at
    // rest with every piece's bottom at the waterline, averaged over the last 6 s of 24 s.
    let mut s = channel();
    {
        let b = s.ice.brash.as_mut().unwrap();
        b.length = 2.0;
        b.width = 2.0;
        b.position = [-8.0, -1.0];
        b.concentration = 0.5;
        b.size_mean = 0.5;
        b.size_variance = 0.0025;
        b.size_min = 0.4;
        b.size_max = 0.6;
        b.layer_thickness = b.thickness_mean;
    }
    s.element.youngs_modulus = 2e6;
    // The template's cone is towed through the field: here it stands still, far away.
    s.structure.dynamics = Dynamics::Fixed;
    let m = build(&s).expect("builds");
    let ratio = s.ice.density / s.water.density;
    let mut sim = Simulation::new(&m, 1).expect("starts");
    let bodies = m.bodies.len();
    let thickness: Vec<f64> = {
        let mut t = vec![0.0; bodies];
        for p in &m.particles {
            t[p.body as usize] = p.height;
        }
        t
    };
    // Mean bottom elevation of each piece: its particles' centres less half its thickness
    // (each particle stands for a prism of the piece's thickness).
    let bottoms = |sim: &Simulation| -> Vec<f64> {
        let mut sum = vec![0.0; bodies];
        let mut n = vec![0.0; bodies];
        for (p, &b) in sim.position.iter().zip(&sim.body) {
            sum[b as usize] += p.z;
            n[b as usize] += 1.0;
        }
        (0..bodies)
            .map(|k| sum[k] / n[k] - 0.5 * thickness[k])
            .collect()
    };
    let start = bottoms(&sim);
    for (k, z) in start.iter().enumerate() {
        // Built at the draft already (to the bisection's precision).
        assert!((-z - ratio * thickness[k]).abs() < 1e-9, "piece {k}: {z}");
    }
    // Release: every piece lifted so its bottom is at the waterline.
    for (p, &b) in sim.position.iter_mut().zip(&sim.body) {
        p.z -= start[b as usize];
    }
    // Heave rings for several seconds: drag is the only damping, and a piece of few large
    // particles has less drag per mass than a sheet of small ones.
    let (duration, tail) = (24.0, 6.0);
    let steps = (duration / m.dt) as u64;
    let from = steps - (tail / m.dt) as u64;
    let mut sum = vec![0.0; bodies];
    let mut count = 0.0;
    let mut k = 0u64;
    sim.run(steps, |sim, _| {
        k += 1;
        if k > from {
            for (acc, z) in sum.iter_mut().zip(bottoms(sim)) {
                *acc += z;
            }
            count += 1.0;
        }
    });
    eprintln!(
        "{bodies} pieces, {} particles, {steps} steps",
        m.particles.len()
    );
    assert!(bodies >= 5, "{bodies}");
    let mut worst = 0.0f64;
    for (piece, acc) in sum.iter().enumerate() {
        let draft = -acc / count;
        let expected = ratio * thickness[piece];
        let error = (draft - expected).abs() / expected;
        worst = worst.max(error);
        assert!(
            error < 0.02,
            "piece {piece}: draft {draft} m, expected {expected} m"
        );
    }
    eprintln!("largest draft error {:.3} %", 100.0 * worst);
}
