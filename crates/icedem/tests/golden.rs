//! Rule pinned: the CPU engine's results do not change by accident. Small cuts of the
//! templates (every structure kind and motion, bonds, contacts, water, waves, panels) are
//! stepped and the bits of their final state and of every step's force are digested; the
//! digests must equal `tests/golden/engine.txt` with the crushing contact off (SPEC §2.4b;
//! the elastic contact's bits from before it existed) and `tests/golden/engine_crushing.txt`
//! with it on at pc = σc. A change of results re-mints the files
//! (`ICEDEM_BLESS=1 cargo test -p icedem --test golden`) in a commit that says why.

use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::scenario::{self, templates};
use std::fmt::Write;

/// The template `name` with its level sheet cut to 1.5 m × 1.5 m (front edge kept, centred on
/// the first leg), drifting at full speed from the start, and moved towards the structure until it would overlap it, then 5 mm back, so the
/// steps see contact.
fn case(name: &str) -> scenario::Scenario {
    let t = templates::find(name).expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let mut s = scenario::parse(&text, &format!("{name}.toml")).expect("template validates");
    let Some(level) = s.ice.level.as_mut() else {
        return s;
    };
    let front = level.position[0] + level.length;
    // On the first leg's line (a jacket's legs stand either side of the sheet's centre).
    let centre = s
        .structure
        .legs
        .first()
        .map_or(level.position[1] + 0.5 * level.width, |leg| {
            leg.y + s.structure.position.y
        });
    // The drift at full speed from the first step.
    level.ramp_time = 0.0;
    level.length = level.length.min(1.5);
    level.width = level.width.min(1.5);
    level.position = [front - level.length, centre - 0.5 * level.width];
    for _ in 0..200 {
        let mut next = s.clone();
        if let Some(l) = next.ice.level.as_mut() {
            l.position[0] += 0.01;
        }
        if build(&next).is_err() {
            if let Some(l) = s.ice.level.as_mut() {
                l.position[0] -= 0.005;
            }
            break;
        }
        s = next;
    }
    s
}

/// Digest of a run: CRC-32 of the bits of every step's force and moment and of the final
/// positions, velocities and angular velocities, with the counts beside it.
fn digest(name: &str, steps: u64, crushing: bool) -> String {
    let mut s = case(name);
    s.element.crushing = crushing.then_some(scenario::Crushing {
        pressure: None,
        pressure_area_exponent: 0.0,
        removal_fraction: scenario::validate::DEFAULT_CRUSHING_REMOVAL_FRACTION,
    });
    let model = build(&s).expect("builds");
    let mut sim = Simulation::new(&model, 2).expect("starts");
    let mut crc = crc32fast::Hasher::new();
    let mut fx = 0.0;
    sim.run(steps, |_, p| {
        for v in [p.force, p.moment] {
            for c in v.to_array() {
                crc.update(&c.to_bits().to_le_bytes());
            }
        }
        fx += p.force.x;
    });
    for field in [&sim.position, &sim.velocity, &sim.omega] {
        for v in field.iter() {
            for c in v.to_array() {
                crc.update(&c.to_bits().to_le_bytes());
            }
        }
    }
    for c in sim.structure_displacement.to_array() {
        crc.update(&c.to_bits().to_le_bytes());
    }
    let [t, sh, c, cr] = sim.broken_by_mode;
    // Without crushing the line is the one minted before the crushing contact existed.
    let crushed = if crushing {
        format!(
            " crushing={}/{}/{:.6e}",
            cr, sim.removed_particles, sim.crushed_volume
        )
    } else {
        assert_eq!(cr, 0);
        String::new()
    };
    format!(
        "{name} particles={} bonds={} broken={t}/{sh}/{c} mean_fx={:.6e} crc={:08x}{crushed}",
        sim.particle_count(),
        sim.bond_count(),
        fx / steps as f64,
        crc.finalize()
    )
}

#[test]
fn engine_results_equal_the_golden_digests() {
    check_golden(false, "engine.txt");
}

#[test]
fn engine_results_with_crushing_equal_the_golden_digests() {
    check_golden(true, "engine_crushing.txt");
}

fn check_golden(crushing: bool, file: &str) {
    let mut fresh = String::new();
    // (template, steps): the ridge (27,000 particles) and the floes (5,000) get fewer.
    for (name, steps) in [
        ("level-cone", 8000),
        ("level-cylinder", 8000),
        ("monopile-vibration", 8000),
        ("towed-cone", 8000),
        ("jacket", 8000),
        ("mesh", 8000),
        ("ridge", 200),
        ("floes-waves", 500),
    ] {
        writeln!(fresh, "{}", digest(name, steps, crushing)).unwrap();
    }
    let path = format!("{}/tests/golden/{file}", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("ICEDEM_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
        return;
    }
    let golden = std::fs::read_to_string(&path).unwrap_or_default();
    for (g, f) in golden.lines().zip(fresh.lines()) {
        assert_eq!(
            g, f,
            "engine results changed (re-mint only in a commit saying why)"
        );
    }
    assert_eq!(golden.lines().count(), fresh.lines().count());
}
