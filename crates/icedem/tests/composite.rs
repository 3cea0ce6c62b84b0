//! Rule pinned: a composite structure (SPEC §1.2) of one cylinder gives the same bits as the
//! plain cylinder; the loads on the parts add up to the total load in every step; a run of
//! the jack-up with ice on two of its parts gives the same bits on 1, 2 and 3 threads; and a
//! composite's parts are read, placed and checked (names, triangle counts, intersections).

use glam::DVec3;
use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::model::Model;
use icedem::scenario::{self, templates, Scenario, Shape};

/// A template's scenario text with its mesh paths absolute.
fn text(name: &str) -> String {
    let t = templates::find(name).expect("shipped template");
    t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR))
}

fn parse(src: &str) -> Scenario {
    scenario::parse(src, "t.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// The level-cylinder template's `[structure]` written as a composite of one cylinder part
/// with the same dimensions.
fn composite_cylinder() -> String {
    let src = text("level-cylinder");
    let plain = parse(&src);
    let Shape::Cylinder { radius, height } = plain.structure.shape else {
        panic!("a cylinder")
    };
    let p = plain.structure.position;
    let start = src.find("[structure]\n").expect("[structure]");
    let end = start
        + src[start..]
            .find("\n# ---")
            .expect("end of the structure section");
    let composite = format!(
        "[structure]\nkind = \"composite\"\nposition = [{}, {}, {}]\n\n[[structure.parts]]\nkind = \"cylinder\"\nname = \"pile\"\nposition = [{}, {}, {}]\nradius = {radius}\nheight = {height}\nsegments = {}\n",
        p.x, p.y, p.z, p.x, p.y, p.z, plain.structure.segments
    );
    format!("{}{}{}", &src[..start], composite, &src[end..])
}

/// `s` with its level sheet moved towards +x until it would touch the structure, then 5 mm
/// back, drifting at full speed from the start, so the first steps see contact.
fn against_the_structure(mut s: Scenario) -> Scenario {
    let level = s.ice.level.as_mut().expect("level ice");
    level.ramp_time = 0.0;
    for _ in 0..400 {
        let mut next = s.clone();
        next.ice.level.as_mut().unwrap().position[0] += 0.01;
        if build(&next).is_err() {
            s.ice.level.as_mut().unwrap().position[0] -= 0.005;
            break;
        }
        s = next;
    }
    s
}

/// Bits of every step's total and part forces and of the final positions.
fn run_bits(m: &Model, threads: usize, steps: u64) -> (Vec<u64>, Vec<DVec3>) {
    let mut sim = Simulation::new(m, threads).expect("starts");
    let mut bits = Vec::new();
    let mut parts_total = vec![DVec3::ZERO; m.part_names.len()];
    sim.run(steps, |sim, p| {
        for v in [p.force, p.moment].iter().chain(&sim.part_forces) {
            bits.extend(v.to_array().map(f64::to_bits));
        }
        for (t, f) in parts_total.iter_mut().zip(&sim.part_forces) {
            *t += *f;
        }
    });
    for x in &sim.position {
        bits.extend(x.to_array().map(f64::to_bits));
    }
    (bits, parts_total)
}

#[test]
fn a_composite_of_one_cylinder_is_the_plain_cylinder_bit_for_bit() {
    let plain = against_the_structure(parse(&text("level-cylinder")));
    let mut composite = parse(&composite_cylinder());
    composite.ice = plain.ice.clone();
    assert!(matches!(composite.structure.shape, Shape::Composite { .. }));
    let (a, b) = (build(&plain).unwrap(), build(&composite).unwrap());
    assert_eq!(a.mesh.vertices, b.mesh.vertices);
    assert_eq!(a.mesh.triangles, b.mesh.triangles);
    assert_eq!(b.part_names, ["pile"]);
    let steps = 3000;
    let (bits_a, parts_a) = run_bits(&a, 2, steps);
    let (bits_b, parts_b) = run_bits(&b, 2, steps);
    // The steps saw contact (the part's load is not zero), and every bit agrees.
    assert!(parts_b[0].x > 0.0, "no contact: {parts_b:?}");
    assert_eq!(parts_a[0], parts_b[0]);
    assert!(
        bits_a == bits_b,
        "the composite's run differs from the cylinder's"
    );
}

/// The jack-up with its sheet cut to 4 m wide in front of the two upstream legs and moved
/// up to them: contact on leg1 and leg2.
fn jack_up_in_contact() -> Model {
    let mut s = parse(&text("jack-up"));
    let level = s.ice.level.as_mut().unwrap();
    level.length = 1.5;
    level.position[0] += 5.0 - 1.5;
    build(&against_the_structure(s)).expect("builds")
}

#[test]
fn part_loads_add_up_to_the_total_in_every_step() {
    let m = jack_up_in_contact();
    assert_eq!(m.part_names, ["leg1", "leg2", "leg3", "hull"]);
    let mut sim = Simulation::new(&m, 2).unwrap();
    let mut worst = 0.0f64;
    let mut loaded = vec![0.0f64; m.part_names.len()];
    sim.run(3000, |sim, p| {
        let sum: DVec3 = sim.part_forces.iter().copied().sum();
        let scale = p.force.length().max(1.0);
        worst = worst.max((sum - p.force).length() / scale);
        for (l, f) in loaded.iter_mut().zip(&sim.part_forces) {
            *l = l.max(f.length());
        }
    });
    eprintln!("largest part-sum mismatch {worst:.2e} (relative); peak |F| per part {loaded:?} N");
    // Contact on both upstream legs, none on the leg behind them or on the hull above.
    assert!(loaded[0] > 0.0 && loaded[1] > 0.0, "{loaded:?}");
    assert_eq!(loaded[3], 0.0);
    assert!(worst < 1e-12, "parts add up to the total within {worst}");
}

#[test]
fn a_two_part_run_is_the_same_for_any_thread_count() {
    let m = jack_up_in_contact();
    let (one, parts) = run_bits(&m, 1, 2000);
    assert!(parts[0].x > 0.0 && parts[1].x > 0.0, "{parts:?}");
    for threads in [2, 3] {
        let (other, _) = run_bits(&m, threads, 2000);
        assert!(one == other, "{threads} threads differ from 1");
    }
}

#[test]
fn parts_are_placed_rotated_and_checked() {
    use icedem::assemble::structure::{part_mesh, parts_overlap, Overlap};
    let s = parse(&text("jack-up"));
    let Shape::Composite { parts } = &s.structure.shape else {
        panic!("a composite")
    };
    let meshes: Vec<_> = parts.iter().map(|p| part_mesh(p).unwrap()).collect();
    // Three cones of 48 facets and a box of 12 triangles; the legs reach into the hull.
    assert_eq!(meshes[3].triangles.len(), 12);
    assert_eq!(meshes[0].triangles.len(), meshes[1].triangles.len());
    assert_eq!(
        parts_overlap(&meshes[0], &meshes[3]),
        Some(Overlap::Intersect)
    );
    assert_eq!(parts_overlap(&meshes[0], &meshes[1]), None);
    // The model's mesh is the parts' meshes side by side, each vertex with its part.
    let m = build(&s).unwrap();
    let total: usize = meshes.iter().map(|x| x.triangles.len()).sum();
    assert_eq!(m.mesh.triangles.len(), total);
    for (k, mesh) in meshes.iter().enumerate() {
        let of_k = m.part_of_vertex.iter().filter(|&&p| p == k as u32).count();
        assert_eq!(of_k, mesh.vertices.len(), "part {k}");
    }
    // A part turned 90° about x through its base lies along −y from it.
    let src = composite_cylinder().replace(
        "name = \"pile\"\n",
        "name = \"pile\"\nrotation_deg = [90.0, 0.0, 0.0]\n",
    );
    let t = parse(&src);
    let Shape::Composite { parts } = &t.structure.shape else {
        panic!()
    };
    let mesh = part_mesh(&parts[0]).unwrap();
    let (lo, hi) = mesh.bounds();
    let base = parts[0].position;
    let Shape::Cylinder { radius, height } = parts[0].shape else {
        panic!()
    };
    assert!((lo.y - (base.y - height)).abs() < 1e-9, "{lo} {hi}");
    assert!((hi.z - (base.z + radius)).abs() < 1e-9, "{lo} {hi}");
}

#[test]
fn part_errors_name_the_part_key_and_its_unit() {
    let src = composite_cylinder()
        .replace("radius = 0.5\n", "radius = -0.5\n")
        .replace("name = \"pile\"", "name = \"pile one\"");
    let e = scenario::parse(&src, "t.toml").unwrap_err();
    let d = e.diagnostics();
    let r = d
        .iter()
        .find(|x| x.key_path == "structure.parts[0].radius")
        .unwrap_or_else(|| panic!("{e}"));
    assert_eq!(r.rule, "must be > 0");
    assert_eq!(r.unit.as_deref(), Some("m"));
    let line = src
        .lines()
        .position(|l| l.starts_with("radius = -0.5"))
        .unwrap()
        + 1;
    assert_eq!(r.line, line);
    let n = d
        .iter()
        .find(|x| x.key_path == "structure.parts[0].name")
        .unwrap_or_else(|| panic!("{e}"));
    assert!(n.rule.contains("letters, digits"), "{n}");
    // Resolved and read back, a composite is the same scenario.
    let s = parse(&text("jack-up"));
    let back = parse(&scenario::resolved_toml(&s));
    assert_eq!(back, s);
}
