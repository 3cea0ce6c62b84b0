//! Brash ice fields (SPEC §1.1): loose square pieces of truncated-normal size and thickness,
//! laid without overlap over a rectangle until the surface concentration is met, stacked in
//! columns where the layer is several pieces deep, each column at its hydrostatic draft; and
//! the particles of one piece ([`piece_particles`]).
//!
//! Everything is deterministic: the same field and seed give bit-identical pieces (one
//! `Pcg64` stream drawn in a fixed order, stable sorts).

use super::draws::truncated;
use super::floes::CONCENTRATION_TOLERANCE;
use crate::physics::water::prism_submerged_fraction;
use crate::scenario::validate::brash::pieces_deep;
use crate::scenario::{Bounded, BrashField};
use glam::DVec3;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_distr::Normal;
use rand_pcg::Pcg64;

/// Most pieces one field may hold [-]: beyond this the field would not fit in memory, so
/// [`generate`] refuses before drawing them all.
pub const MAX_PIECES: usize = 2_000_000;
/// Clearance between neighbouring pieces (side by side and one under the other), as a
/// fraction of the smallest particle diameter of the field [-]: pieces start apart, never
/// touching.
pub const CLEARANCE: f64 = 0.02;

/// Why a brash field cannot be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BrashError {
    /// A distribution almost never draws inside its limits.
    #[error("piece {what} ~ Normal(mean {mean} m, variance {variance} m²) almost never falls in {min}..={max} m: widen the limits or move the mean inside them")]
    OutsideLimits {
        /// `size` or `thickness`.
        what: &'static str,
        /// Mean [m].
        mean: f64,
        /// Variance [m²].
        variance: f64,
        /// Lower limit [m].
        min: f64,
        /// Upper limit [m].
        max: f64,
    },
    /// The field would hold more pieces than [`MAX_PIECES`].
    #[error("the field holds more than {MAX_PIECES} pieces: use larger pieces (size_mean), a smaller field (length, width) or a lower concentration")]
    TooManyPieces,
    /// The pieces do not fit the field at the concentration.
    #[error("{pieces} pieces covering concentration {target} need rows {needed:.3} m deep in all, more than the field's {width} m across the rows, and dropping pieces until they fit leaves less than {target} - 0.02: lower the concentration, narrow the size distribution or enlarge the field (more rows pack tighter)")]
    TooDense {
        /// Requested concentration [-].
        target: f64,
        /// Pieces drawn [-].
        pieces: usize,
        /// Depth the rows need across them [m].
        needed: f64,
        /// The field's side across the rows [m].
        width: f64,
    },
}

/// Particles across a piece of `size` and `thickness` [m], at most `max_across` [-]:
/// ⌈size/thickness⌉, so the particles are about as wide as the piece is thick.
pub fn particles_across(size: f64, thickness: f64, max_across: u32) -> u32 {
    let n = (size / thickness).ceil();
    if n.is_finite() && n >= 1.0 {
        (n as u32).min(max_across)
    } else {
        1
    }
}

/// One piece of a brash field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Centre of the piece, absolute [m].
    pub center: DVec3,
    /// Side of the square seen from above [m].
    pub size: f64,
    /// Thickness [m].
    pub thickness: f64,
    /// Particles across (the piece is n × n particles) [-].
    pub across: u32,
    /// The column it belongs to (pieces of a column are stacked, the top one first) [-].
    pub column: u32,
}

impl Piece {
    /// Diameter of the piece's particles, size/n [m].
    pub fn particle_diameter(&self) -> f64 {
        self.size / f64::from(self.across)
    }

    /// Ice volume of the piece, size²·thickness [m³].
    pub fn volume(&self) -> f64 {
        self.size * self.size * self.thickness
    }
}

/// A draw of `b` [m], drawn again until it lies within its limits.
fn draw(
    rng: &mut Pcg64,
    normal: &Normal<f64>,
    b: &Bounded,
    what: &'static str,
) -> Result<f64, BrashError> {
    truncated(rng, normal, b.min, b.max).ok_or(BrashError::OutsideLimits {
        what,
        mean: b.mean,
        variance: b.variance,
        min: b.min,
        max: b.max,
    })
}

fn normal_of(b: &Bounded, what: &'static str) -> Result<Normal<f64>, BrashError> {
    Normal::new(b.mean, b.variance.sqrt()).map_err(|_| BrashError::OutsideLimits {
        what,
        mean: b.mean,
        variance: b.variance,
        min: b.min,
        max: b.max,
    })
}

/// `slack` [m] cut into `parts` random shares (uniform weights, normalised), in order.
fn random_shares(rng: &mut Pcg64, slack: f64, parts: usize) -> Vec<f64> {
    let w: Vec<f64> = (0..parts).map(|_| rng.random::<f64>()).collect();
    let sum: f64 = w.iter().sum();
    if sum > 0.0 {
        w.iter().map(|x| slack * x / sum).collect()
    } else {
        vec![slack / parts as f64; parts]
    }
}

/// Generates the pieces of a brash field from a seed (SPEC §1.1).
///
/// 1. Columns are drawn one by one: a size from its truncated normal, then
///    [`pieces_deep`] thicknesses from theirs; a column's pieces share its size. Drawing
///    stops when the next column would take the covered area Σ size² further from
///    C·L·W than leaving it out, so the concentration lands within half a piece's area of
///    the target.
/// 2. The columns are laid in rows, largest first, each into the first row with room (a
///    first-fit decreasing shelf packing: each row as deep as its first piece), [`CLEARANCE`]
///    apart; the rows run along x or along y, whichever needs the smaller share of the
///    field's other side. While the rows need more than that side, the fewest columns are
///    dropped, in a seeded random order (so the statistics keep their distributions), that
///    make them fit; a field that would fall more than [`CONCENTRATION_TOLERANCE`] below its
///    target that way is an error.
/// 3. The order of the rows and of the columns along each row is shuffled, the spare width
///    and length are cut into random gaps, and each column moves at random
///    within its row's depth: the field holds the drawn pieces, none overlapping, spread over
///    the whole rectangle.
/// 4. Each column is stacked top piece first, [`CLEARANCE`] apart (their particles too), and
///    lowered until its buoyancy (prism buoyancy of every piece, as the engine computes it)
///    equals its weight: it floats at its hydrostatic draft, a single piece at
///    `draft_ratio`·h.
///
/// `draft_ratio` is ρi/ρw.
pub fn generate(field: &BrashField, draft_ratio: f64, seed: u64) -> Result<Vec<Piece>, BrashError> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let deep = pieces_deep(field.layer_thickness, field.thickness_mean);
    let columns = draw_columns(&mut rng, field, deep)?;
    let smallest_d = columns
        .iter()
        .flat_map(|(s, hs)| {
            hs.iter()
                .map(move |&h| s / f64::from(particles_across(*s, h, field.max_particles_across)))
        })
        .fold(f64::INFINITY, f64::min);
    let gap = CLEARANCE * smallest_d;
    let mut packed = pack_shelves(&mut rng, field, &columns, deep, gap)?;
    let plan = spread_columns(&mut rng, field, &mut packed, &columns, gap);
    Ok(float_columns(field, &columns, &plan, gap, draft_ratio))
}

/// One column of the field: its side [m] and the thicknesses of its pieces, top first [m].
type Column = (f64, Vec<f64>);

/// Step 1 of [`generate`]: columns of `deep` pieces, drawn (side, then the thicknesses) until
/// the next one would overshoot the target cover by more than half of it.
fn draw_columns(
    rng: &mut Pcg64,
    field: &BrashField,
    deep: usize,
) -> Result<Vec<Column>, BrashError> {
    let (size, thickness) = (field.size(), field.thickness());
    let size_normal = normal_of(&size, "size")?;
    let thickness_normal = normal_of(&thickness, "thickness")?;
    let target = field.concentration * field.length * field.width;
    let mut columns: Vec<Column> = Vec::new();
    let mut covered = 0.0;
    loop {
        let s = draw(rng, &size_normal, &size, "size")?;
        if covered + 0.5 * s * s > target {
            return Ok(columns);
        }
        let h = (0..deep)
            .map(|_| draw(rng, &thickness_normal, &thickness, "thickness"))
            .collect::<Result<Vec<f64>, _>>()?;
        covered += s * s;
        columns.push((s, h));
        if columns.len() * deep > MAX_PIECES {
            return Err(BrashError::TooManyPieces);
        }
    }
}

/// The columns as shelves (indices into the columns), what [`pack_shelves`] gives.
struct Packed {
    /// Each shelf's columns, largest first.
    shelves: Vec<Vec<usize>>,
    /// The depth the shelves need across the rows, gaps included [m].
    needed: f64,
    /// Rows run along x (else along y).
    along_x: bool,
}

impl Packed {
    /// (Length along the rows, width across them) [m].
    fn row_and_across(&self, field: &BrashField) -> (f64, f64) {
        if self.along_x {
            (field.length, field.width)
        } else {
            (field.width, field.length)
        }
    }
}

/// Step 2 of [`generate`]: shelves of columns, largest first, along whichever side packs them
/// in less depth; columns dropped in a random order (the fewest, found by bisection) while
/// they do not fit. An error when dropping would cost more than the concentration tolerance.
fn pack_shelves(
    rng: &mut Pcg64,
    field: &BrashField,
    columns: &[Column],
    deep: usize,
    gap: f64,
) -> Result<Packed, BrashError> {
    let mut order: Vec<usize> = (0..columns.len()).collect();
    order.sort_by(|&a, &b| columns[b].0.total_cmp(&columns[a].0));
    let mut drop_order: Vec<usize> = (0..columns.len()).collect();
    drop_order.shuffle(rng);
    let sizes: Vec<f64> = columns.iter().map(|c| c.0).collect();
    // The shelves without the first `dropped` columns of `drop_order`, rows along x or y,
    // and the depth they need over the depth there is (≤ 1 fits).
    let pack = |dropped: usize, along_x: bool| {
        let mut keep = vec![true; sizes.len()];
        for &k in &drop_order[..dropped] {
            keep[k] = false;
        }
        let kept: Vec<usize> = order.iter().copied().filter(|&k| keep[k]).collect();
        let (row, across) = if along_x {
            (field.length, field.width)
        } else {
            (field.width, field.length)
        };
        let shelves = shelves_of(&kept, &sizes, row, gap);
        let needed: f64 = shelves.iter().map(|sh| sizes[sh[0]] + gap).sum();
        (shelves, needed / across, needed)
    };
    let along_x = pack(0, true).1 <= pack(0, false).1;
    let dropped = fewest_dropped(sizes.len(), |n| pack(n, along_x).1 > 1.0);
    let (shelves, _, needed) = pack(dropped, along_x);
    let reached = shelves
        .iter()
        .flatten()
        .map(|&k| sizes[k] * sizes[k])
        .sum::<f64>()
        / (field.length * field.width);
    // Drawing alone lands within half a piece of the target; dropping may cost no more than
    // the tolerance.
    if shelves.is_empty()
        || (dropped > 0 && reached < field.concentration - CONCENTRATION_TOLERANCE)
    {
        let (_, _, full) = pack(0, along_x);
        return Err(BrashError::TooDense {
            target: field.concentration,
            pieces: columns.len() * deep,
            needed: full,
            width: if along_x { field.width } else { field.length },
        });
    }
    Ok(Packed {
        shelves,
        needed,
        along_x,
    })
}

/// The fewest columns, out of `count`, to drop so that the rest are no longer `too_deep`: 0
/// when all fit, else found by doubling and then bisection (`lo` is too deep, `hi` is not;
/// `count` when nothing short of dropping them all fits).
fn fewest_dropped(count: usize, too_deep: impl Fn(usize) -> bool) -> usize {
    if !too_deep(0) {
        return 0;
    }
    let (mut lo, mut hi) = (0, 1);
    while hi < count && too_deep(hi) {
        lo = hi;
        hi = (2 * hi).min(count);
    }
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if too_deep(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Step 3 of [`generate`]: the shelves spread across the field in a random order with random
/// gaps, the columns shuffled along their shelf with random gaps and each moved at random
/// within its shelf's depth. Each kept column's centre relative to the field's corner
/// (x, y) [m]; `None` for a dropped one.
fn spread_columns(
    rng: &mut Pcg64,
    field: &BrashField,
    packed: &mut Packed,
    columns: &[Column],
    gap: f64,
) -> Vec<Option<[f64; 2]>> {
    let (row_length, across) = packed.row_and_across(field);
    let size = |k: usize| columns[k].0;
    // (u, v) is (along the rows, across them).
    let shelves = &mut packed.shelves;
    shelves.shuffle(rng);
    let v_gaps = random_shares(rng, across - packed.needed, shelves.len() + 1);
    let mut plan: Vec<Option<[f64; 2]>> = vec![None; columns.len()];
    let mut v = 0.0;
    for (shelf, v_gap) in shelves.iter_mut().zip(&v_gaps) {
        v += v_gap;
        let shelf_depth = size(shelf[0]) + gap;
        shelf.shuffle(rng);
        let length: f64 = shelf.iter().map(|&k| size(k) + gap).sum();
        let u_gaps = random_shares(rng, (row_length - length).max(0.0), shelf.len() + 1);
        let mut u = 0.0;
        for (&k, u_gap) in shelf.iter().zip(&u_gaps) {
            u += u_gap;
            let s = size(k);
            let dv = (shelf_depth - gap - s).max(0.0) * rng.random::<f64>();
            let (cu, cv) = (u + 0.5 * (gap + s), v + dv + 0.5 * (gap + s));
            plan[k] = Some(if packed.along_x { [cu, cv] } else { [cv, cu] });
            u += s + gap;
        }
        v += shelf_depth;
    }
    plan
}

/// Step 4 of [`generate`]: each kept column stacked and floated at the centre `plan` gives
/// it, its pieces in drawing order (columns numbered in drawing order, dropped ones skipped).
fn float_columns(
    field: &BrashField,
    columns: &[Column],
    plan: &[Option<[f64; 2]>],
    gap: f64,
    draft_ratio: f64,
) -> Vec<Piece> {
    let mut pieces = Vec::with_capacity(columns.iter().map(|c| c.1.len()).sum());
    let kept = columns
        .iter()
        .zip(plan)
        .filter_map(|(c, at)| at.map(|at| (c, at)));
    for (k, ((s, hs), at)) in kept.enumerate() {
        let stack = stacked(*s, hs, gap, field.max_particles_across, draft_ratio);
        for (h, z) in hs.iter().zip(stack) {
            pieces.push(Piece {
                center: DVec3::new(field.position[0] + at[0], field.position[1] + at[1], z),
                size: *s,
                thickness: *h,
                across: particles_across(*s, *h, field.max_particles_across),
                column: k as u32,
            });
        }
    }
    pieces
}

/// First-fit decreasing shelves: each column of `order` (indices into `sizes` [m], largest
/// first) goes into the first shelf with room left along `length` [m], each taking its size
/// plus `gap` [m]; a shelf is as deep as its first (largest) column.
fn shelves_of(order: &[usize], sizes: &[f64], length: f64, gap: f64) -> Vec<Vec<usize>> {
    let mut shelves: Vec<Vec<usize>> = Vec::new();
    let mut used: Vec<f64> = Vec::new();
    // Shelves with room for the smallest column (the last of `order`).
    let smallest = order.last().map_or(0.0, |&k| sizes[k]) + gap;
    let mut open: Vec<usize> = Vec::new();
    for &k in order {
        let pitch = sizes[k] + gap;
        match open.iter().position(|&i| used[i] + pitch <= length) {
            Some(at) => {
                let i = open[at];
                shelves[i].push(k);
                used[i] += pitch;
            }
            None => {
                open.push(shelves.len());
                shelves.push(vec![k]);
                used.push(pitch);
            }
        }
        open.retain(|&i| used[i] + smallest <= length);
    }
    shelves
}

/// Centre elevations [m] of a column of pieces of `size` and thicknesses `hs` (top first),
/// stacked `gap` apart (prisms and particles alike) and floating at the draft where the
/// prism buoyancy of all of them equals their weight (`draft_ratio` = ρi/ρw).
fn stacked(size: f64, hs: &[f64], gap: f64, max_across: u32, draft_ratio: f64) -> Vec<f64> {
    let d = |h: f64| size / f64::from(particles_across(size, h, max_across));
    let mut offsets = Vec::with_capacity(hs.len());
    let mut z = 0.0;
    for (j, &h) in hs.iter().enumerate() {
        if j > 0 {
            let above = hs[j - 1];
            z -= (0.5 * (above + h)).max(0.5 * (d(above) + d(h))) + gap;
        }
        offsets.push(z);
    }
    // Every piece has the same footprint: the volumes weigh by thickness alone.
    let weight: f64 = hs.iter().map(|h| draft_ratio * h).sum();
    let buoyancy = |shift: f64| -> f64 {
        hs.iter()
            .zip(&offsets)
            .map(|(&h, &o)| h * prism_submerged_fraction(o + shift, h))
            .sum()
    };
    // Net upward force, decreasing in the shift: positive with the column under water,
    // negative with it above.
    let top = hs.iter().cloned().fold(0.0, f64::max);
    // Shifted by −top every piece is under water, by top − (lowest offset) every one above.
    let mut lo = -top;
    let mut hi = top - offsets.last().copied().unwrap_or(0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if buoyancy(mid) > weight {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * top {
            break;
        }
    }
    let shift = 0.5 * (lo + hi);
    offsets.iter().map(|o| o + shift).collect()
}

/// The particles of one piece: n × n centres [m] in one layer at the piece's elevation,
/// spaced size/n, each standing for a prism (size/n)² × thickness.
pub fn piece_particles(p: &Piece) -> Vec<DVec3> {
    let n = p.across;
    let d = p.particle_diameter();
    let half = 0.5 * p.size;
    let mut out = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            out.push(DVec3::new(
                p.center.x - half + (f64::from(i) + 0.5) * d,
                p.center.y - half + (f64::from(j) + 0.5) * d,
                p.center.z,
            ));
        }
    }
    out
}

/// Particles of a field's pieces [-].
pub fn count(pieces: &[Piece]) -> f64 {
    pieces.iter().map(|p| f64::from(p.across * p.across)).sum()
}

/// What `icedem check` reports of a brash field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrashStats {
    /// Pieces [-].
    pub pieces: usize,
    /// Columns (pieces seen from above) [-].
    pub columns: usize,
    /// Pieces that are one particle [-].
    pub single: usize,
    /// Surface concentration: area covered seen from above / field area [-].
    pub concentration: f64,
    /// Mean piece size [m].
    pub size_mean: f64,
    /// Standard deviation of the piece size [m].
    pub size_std: f64,
    /// Mean piece thickness [m].
    pub thickness_mean: f64,
    /// Standard deviation of the piece thickness [m].
    pub thickness_std: f64,
    /// Mean layer thickness: from the top of a column's top piece to the bottom of its
    /// lowest, over the columns [m].
    pub layer_thickness: f64,
    /// Porosity of the layer: 1 − ice volume / (field area × layer thickness), the share of
    /// the layer's volume that is water (between the pieces and where the surface is open)
    /// [-].
    pub porosity: f64,
}

fn mean_std(x: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = x.clone().count().max(1) as f64;
    let mean = x.clone().sum::<f64>() / n;
    let var = x.map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// The statistics of generated pieces over their field.
pub fn stats(pieces: &[Piece], field: &BrashField) -> BrashStats {
    let area = field.length * field.width;
    let columns = pieces
        .iter()
        .map(|p| p.column as usize + 1)
        .max()
        .unwrap_or(0);
    let mut top = vec![f64::NEG_INFINITY; columns];
    let mut bottom = vec![f64::INFINITY; columns];
    let mut footprint = vec![0.0; columns];
    for p in pieces {
        let c = p.column as usize;
        top[c] = top[c].max(p.center.z + 0.5 * p.thickness);
        bottom[c] = bottom[c].min(p.center.z - 0.5 * p.thickness);
        footprint[c] = p.size * p.size;
    }
    let layer = if columns > 0 {
        top.iter().zip(&bottom).map(|(t, b)| t - b).sum::<f64>() / columns as f64
    } else {
        0.0
    };
    let volume: f64 = pieces.iter().map(Piece::volume).sum();
    let (size_mean, size_std) = mean_std(pieces.iter().map(|p| p.size));
    let (thickness_mean, thickness_std) = mean_std(pieces.iter().map(|p| p.thickness));
    BrashStats {
        pieces: pieces.len(),
        columns,
        single: pieces.iter().filter(|p| p.across == 1).count(),
        concentration: footprint.iter().sum::<f64>() / area,
        size_mean,
        size_std,
        thickness_mean,
        thickness_std,
        layer_thickness: layer,
        porosity: if layer > 0.0 {
            1.0 - volume / (area * layer)
        } else {
            1.0
        },
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: the column stack floats at its hydrostatic draft (buoyancy = weight, a
    // single piece at ρi/ρw·h), pieces of a column do not overlap, and a cluster's particles
    // tile the piece.
    use super::*;

    #[test]
    fn a_single_piece_floats_at_rho_ratio_times_h() {
        let r = 900.0 / 1025.0;
        let z = stacked(1.0, &[0.4], 0.001, 3, r);
        let bottom = z[0] - 0.2;
        assert!((-bottom - r * 0.4).abs() < 1e-12, "{bottom}");
    }

    #[test]
    fn a_column_floats_with_buoyancy_equal_to_weight() {
        let r = 900.0 / 1025.0;
        let hs = [0.3, 0.5, 0.25, 0.4];
        let z = stacked(0.8, &hs, 0.002, 3, r);
        let buoy: f64 = hs
            .iter()
            .zip(&z)
            .map(|(h, z)| h * ((0.5 * h - z) / h).clamp(0.0, 1.0))
            .sum();
        let weight: f64 = hs.iter().map(|h| r * h).sum();
        assert!((buoy - weight).abs() < 1e-9, "{buoy} vs {weight}");
        for j in 1..hs.len() {
            // Prisms one under the other, a clearance apart.
            let between = (z[j - 1] - 0.5 * hs[j - 1]) - (z[j] + 0.5 * hs[j]);
            assert!(between >= 0.002 - 1e-12, "{j}: {between}");
        }
    }

    #[test]
    fn cluster_particles_tile_the_piece() {
        let p = Piece {
            center: DVec3::new(1.0, 2.0, -0.1),
            size: 0.9,
            thickness: 0.3,
            across: particles_across(0.9, 0.3, 3),
            column: 0,
        };
        assert_eq!(p.across, 3);
        let xs = piece_particles(&p);
        assert_eq!(xs.len(), 9);
        let (lo, hi) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                (a.min(q.x), b.max(q.x))
            });
        assert!((lo - 0.3 * 0.5 - 0.55).abs() < 1e-12 && (hi + 0.15 - 1.45).abs() < 1e-12);
        assert_eq!(particles_across(2.0, 0.3, 3), 3);
        assert_eq!(particles_across(0.2, 0.3, 3), 1);
        assert_eq!(particles_across(0.61, 0.3, 4), 3);
    }
}
