//! A specimen: a rectangular block of the level-ice lattice with given micro-parameters, in
//! vacuum (no water, no gravity: the virtual tests load it by rigid bodies only).

use glam::DVec3;
use rand::{Rng, SeedableRng};

use super::{CalibrateError, Micro};
use crate::assemble::build;
use crate::model::Model;
use crate::scenario::presets::free_sheet;
use crate::scenario::{Packing, Scenario};

/// A built specimen and its modelled dimensions.
#[derive(Debug, Clone)]
pub struct Specimen {
    /// The model (particles, bonds, laws, time step) with water and gravity removed.
    pub model: Model,
    /// Particle diameter d' as built [m]: the micro-parameters' d adjusted so that whole
    /// layers fill the thickness ([`crate::assemble::packing::layer_fit`]).
    pub diameter: f64,
    /// Modelled length along x: span of the centres + d' (particles per row × d' for cubic)
    /// [m].
    pub length: f64,
    /// Modelled width along y: represented volume / (length · thickness) [m].
    pub width: f64,
    /// Modelled thickness along z: layers × layer spacing [m].
    pub thickness: f64,
    /// Smallest corner of the particles' bounding box (centres) [m].
    pub lo: DVec3,
    /// Largest corner of the particles' bounding box (centres) [m].
    pub hi: DVec3,
}

/// Builds a block `length` × `width` × `thickness` [m] (rounded to whole lattice rows by the
/// level-ice builder) of the micro-parameters `m`. For the cubic lattice, each particle
/// centre is moved by a uniform random offset in [−a, a]³, a = `imperfection`·d' (seeded by
/// `seed`), except along x for the particles of the two end faces normal to x, which stay
/// plane (as machined specimen ends), and the radii become half the distance to the nearest
/// neighbour so that no pair overlaps. A perfect cubic prism compressed along its rows has no
/// bond in tension or shear, and once its bonds crush the columns of spheres still carry the
/// load by contact: without an imperfection it never fails. The hexagonal lattice needs none
/// (its inclined bonds fail in tension and shear; with an offset of ±0.05·d' its prism lost
/// bonds from 0.15 MPa on and peaked at 0.9 MPa, a tenth of the perfect prism's 8.7 MPa,
/// which is not the sheet's material), and the irregular packing is already perturbed by the
/// builder (seeded by `seed` too): those specimens are the sheet's material.
///
/// The bonds are found on the perfect lattice before the offsets, and bonds are incremental
/// (they start unloaded in whatever geometry they are created), so the imperfect specimen is
/// stress-free at the start. Offsets up to 0.1·d keep unbonded diagonal neighbours (√2·d
/// apart) from touching.
pub fn block(
    m: &Micro,
    length: f64,
    width: f64,
    thickness: f64,
    imperfection: f64,
    seed: u64,
) -> Result<Specimen, CalibrateError> {
    block_at(m, length, width, thickness, imperfection, seed, 0.0)
}

/// [`block`] with its long axis (x) at `angle` [rad] to the x-axis of the sheet it is cut
/// from: the particles of a sheet that covers the turned block ([`cut`]), turned by −angle
/// about the block's centre, those whose spheres lie wholly inside the block kept with their
/// bonds. A random packing is always cut from a larger sheet, at 0 too: a block packed on
/// its own would have the layering of the packing against its side walls, which the sheet's
/// material has not. A lattice block at 0 is the lattice laid out in the block (as before
/// the angle existed).
pub fn block_at(
    m: &Micro,
    length: f64,
    width: f64,
    thickness: f64,
    imperfection: f64,
    seed: u64,
    angle: f64,
) -> Result<Specimen, CalibrateError> {
    let d = m.particle_diameter;
    check_parameters(d, imperfection, angle)?;
    // Close-packed rows are d'·√3/2 apart and a row fits only where its spheres lie inside the
    // block: at least three rows, so a thin specimen is not one row wide.
    let turned = angle != 0.0 || m.packing == Packing::Random;
    let width = if m.packing == Packing::Cubic || turned {
        width
    } else {
        let fit = crate::assemble::packing::layer_fit(thickness, d, m.packing);
        width.max(fit.diameter * (1.0 + 3f64.sqrt()) * (1.0 + 1e-9))
    };
    let s = sheet(m, [length, width, thickness], seed, turned.then_some(angle));
    check_size(&s, [length, width, thickness], d)?;
    let mut model = build(&s)?;
    if turned {
        cut(&mut model, length, width, angle);
    }
    let d = model.level_diameter;
    // The specimen in vacuum: no gravity, no buoyancy, no drag, no added mass.
    model.water.gravity = 0.0;
    model.water.density = 0.0;
    if imperfection > 0.0 && m.packing == Packing::Cubic {
        perturb(&mut model, imperfection * d, d, seed);
    }
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in &model.particles {
        lo = lo.min(p.position);
        hi = hi.max(p.position);
    }
    let thickness = model.modelled_thickness;
    let volume: f64 = model.particles.iter().map(|p| p.volume).sum();
    if model.particles.is_empty() {
        return Err(CalibrateError::BadParameter {
            name: "specimen width",
            value: width,
            rule: "holds no particle of the sheet: must be at least a particle diameter [m]",
        });
    }
    let length = hi.x - lo.x + d;
    Ok(Specimen {
        diameter: d,
        width: volume / (length * thickness),
        length,
        thickness,
        lo,
        hi,
        model,
    })
}

/// Refuses a non-finite orientation `angle` [rad], a diameter `d` [m] that is not positive
/// and an `imperfection` outside 0..=0.1.
fn check_parameters(d: f64, imperfection: f64, angle: f64) -> Result<(), CalibrateError> {
    if !angle.is_finite() {
        return Err(CalibrateError::BadParameter {
            name: "orientation",
            value: angle,
            rule: "must be a finite angle [rad]",
        });
    }
    super::positive("particle diameter", d)?;
    if !(0.0..=0.1).contains(&imperfection) {
        return Err(CalibrateError::BadParameter {
            name: "imperfection",
            value: imperfection,
            rule: "must be within 0..=0.1 [fraction of the particle diameter]",
        });
    }
    Ok(())
}

/// The scenario of the level-ice sheet the block of `[length, width, thickness]` [m] is
/// built from: the block itself, or for a block `turned` by an angle [rad] the block's box
/// turned by it and two diameters more, centred on the block.
fn sheet(
    m: &Micro,
    [length, width, thickness]: [f64; 3],
    seed: u64,
    turned: Option<f64>,
) -> Scenario {
    let d = m.particle_diameter;
    // The sheet to cut from: the block's box turned by the angle, and two diameters more.
    let (sheet_length, sheet_width) = match turned {
        Some(angle) => {
            let (sin, cos) = angle.sin_cos();
            (
                length * cos.abs() + width * sin.abs() + 4.0 * d,
                length * sin.abs() + width * cos.abs() + 4.0 * d,
            )
        }
        None => (length, width),
    };
    let mut s = free_sheet(sheet_length, sheet_width, thickness, d);
    if let Some(level) = s.ice.level.as_mut() {
        level.packing = m.packing;
        level.position = [0.5 * (length - sheet_length), 0.5 * (width - sheet_width)];
        level.velocity = DVec3::ZERO;
        level.kb_kn = 0.0;
    }
    s.ice.density = m.density;
    s.ice.beta = m.beta;
    s.element = m.element.clone();
    s.run.time_step_divisor = m.time_step_divisor;
    s.run.seed = seed;
    s
}

/// Refuses a sheet `s` whose model would not fit the memory limit, counted before anything
/// is built, so a huge h/d is refused with the flag to change rather than the sheet keys the
/// specimen's scenario has internally.
fn check_size(
    s: &Scenario,
    [length, width, thickness]: [f64; 3],
    d: f64,
) -> Result<(), CalibrateError> {
    let estimate = crate::assemble::estimate(s)?;
    let limit = crate::model::memory::limit();
    if let Err(e) = estimate.check(limit) {
        return Err(CalibrateError::SpecimenTooLarge {
            thickness_ratio: thickness / d,
            length,
            width,
            thickness,
            limit: matches!(e, crate::assemble::BuildError::TooMuchMemory { .. }).then_some(limit),
            estimate: Box::new(estimate),
        });
    }
    Ok(())
}

/// Moves each particle centre of a cubic-lattice `model` by a uniform random offset in
/// [−a, a]³ [m] (seeded by `seed`), but not along x on the two end faces, and sets the
/// radii to half the distance to the nearest neighbour (`d` [m] the lattice diameter).
fn perturb(model: &mut Model, a: f64, d: f64, seed: u64) {
    let (x_lo, x_hi) = model
        .particles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.position.x), hi.max(p.position.x))
        });
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    for p in &mut model.particles {
        let offset = DVec3::new(
            rng.random_range(-a..=a),
            rng.random_range(-a..=a),
            rng.random_range(-a..=a),
        );
        // The end faces normal to x stay plane (as machined specimen ends): otherwise a
        // platen would first touch the most protruding particle alone and crush it.
        let end = p.position.x < x_lo + 0.25 * d || p.position.x > x_hi - 0.25 * d;
        p.position += if end {
            offset * DVec3::new(0.0, 1.0, 1.0)
        } else {
            offset
        };
    }
    // Moved neighbours may overlap; a bond that breaks would leave the overlap to the
    // full contact stiffness at once (an explosive push). Radii of half the distance to
    // the nearest neighbour keep every pair apart, as in the irregular packing.
    let positions: Vec<DVec3> = model.particles.iter().map(|p| p.position).collect();
    let radii = crate::assemble::packing::nearest_neighbour_radii(&positions, d);
    for (p, r) in model.particles.iter_mut().zip(radii) {
        p.radius = r;
    }
}

/// Turns the particles of `model` by −`angle` [rad] about the centre of the block
/// [0, `length`] × [0, `width`] [m] and keeps those whose spheres lie wholly inside it (to
/// 1e-9 of a radius), with the bonds between kept particles. The sheet is in vacuum with no
/// anchors (`kb_kn` = 0), so particles and bonds are all there is to cut.
fn cut(model: &mut Model, length: f64, width: f64, angle: f64) {
    let centre = DVec3::new(0.5 * length, 0.5 * width, 0.0);
    let (sin, cos) = (-angle).sin_cos();
    let mut index = vec![u32::MAX; model.particles.len()];
    let mut kept = Vec::new();
    for (i, p) in model.particles.iter().enumerate() {
        let q = p.position - centre;
        let q = centre + DVec3::new(cos * q.x - sin * q.y, sin * q.x + cos * q.y, q.z);
        let r = p.radius * (1.0 - 1e-9);
        if q.x - r >= 0.0 && q.x + r <= length && q.y - r >= 0.0 && q.y + r <= width {
            index[i] = kept.len() as u32;
            let mut p = *p;
            p.position = q;
            p.velocity = DVec3::ZERO;
            kept.push(p);
        }
    }
    let (bonds, material): (Vec<[u32; 2]>, Vec<u8>) = model
        .bonds
        .iter()
        .zip(&model.bond_material)
        .filter_map(|(&[a, b], &k)| {
            let (a, b) = (index[a as usize], index[b as usize]);
            // Kept in the order of the sheet, so a < b and the list stays sorted.
            (a != u32::MAX && b != u32::MAX).then_some(([a, b], k))
        })
        .unzip();
    model.particles = kept;
    model.bonds = bonds;
    model.bond_material = material;
}
