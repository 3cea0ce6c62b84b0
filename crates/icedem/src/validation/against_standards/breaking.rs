//! Breaking length of level ice on a cone, two ways: from the period of the flexural failure
//! peaks of the load (period × ice speed) and from the pieces the sheet broke into
//! (connected components of intact bonds).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::cone::{ConeOutcome, POISSON};
use super::peaks::{mean_period, MIN_GAP_H, PEAK_DROP, PEAK_THRESHOLD};
use super::{band_word, write_plot};
use crate::output::plots::Series;
use crate::validation::{Band, CaseError, Check, Kind, Section, SuiteOptions};

/// Centre of the reference band of breaking lengths on cones [h]: field data on Bohai cones
/// give about 3–10 ice thicknesses (STANDARDS.md; the JZ20-2 cone measurements of Yue, Bi
/// and co-workers), and model tests on narrow cones report a few h too.
const REFERENCE_H: f64 = 5.0;
/// The band 3–10 h around [`REFERENCE_H`].
const BREAKING_BAND: Band = Band::Range { lo: 3.0, hi: 10.0 };

const TITLE: &str = "Breaking length of level ice on the 60° cone";

/// Breaking lengths from the cone run; `wall_s` is the analysis only (the run is timed in
/// the cone's section).
pub(crate) fn section(
    opts: &SuiteOptions,
    cone: &ConeOutcome,
    dir: &Path,
) -> Result<Section, CaseError> {
    let started = Instant::now();
    let lengths = measure(cone);
    let checks = breaking_checks(cone.h, &lengths);
    let plot = pieces_plot(dir, cone, &lengths)?;
    let b = breaking_text(opts, cone, &lengths, &checks);
    Ok(Section {
        title: TITLE.into(),
        body: b,
        checks,
        plots: vec![plot],
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The breaking lengths of the cone run, both ways, with what they are measured from.
struct Lengths {
    /// Mean period of the failure peaks [s].
    period: Option<f64>,
    /// Breaking length from the period × V [m].
    lb_period: Option<f64>,
    /// Fewest particles of a piece [-].
    min_particles: usize,
    /// The broken pieces' particles.
    pieces: Vec<Vec<u32>>,
    /// Each piece's extent along x in the intact sheet [m].
    sizes: Vec<f64>,
    /// Breaking length from the median piece [m].
    lb_pieces: Option<f64>,
    /// Bonded components in all (sheet, pieces, fragments, loose particles) [-].
    fragments: usize,
}

/// Measures the breaking lengths of the cone run.
fn measure(cone: &ConeOutcome) -> Lengths {
    let run = &cone.run;
    let period = mean_period(&run.time, &cone.peaks);
    let lb_period = period.map(|t| t * cone.speed);
    // A piece must be at least a 2 × 2 × 2 block (h × h in plan with two layers) to count as
    // broken ice rather than crushed fragments.
    let min_particles = 4 * run.layers.max(1);
    let pieces = broken_pieces(run.initial.len(), &run.intact, &run.anchored, min_particles);
    let sizes: Vec<f64> = pieces
        .iter()
        .map(|p| extent_x(p, &run.initial, cone.d))
        .collect();
    let lb_pieces = median(&sizes);
    let fragments = components(run.initial.len(), &run.intact).len();

    Lengths {
        period,
        lb_period,
        min_particles,
        pieces,
        sizes,
        lb_pieces,
        fragments,
    }
}

/// Both breaking lengths, in ice thicknesses `h` [m], against the field data's band.
fn breaking_checks(h: f64, lengths: &Lengths) -> Vec<Check> {
    let (lb_period, lb_pieces) = (lengths.lb_period, lengths.lb_pieces);
    let mut checks = Vec::new();
    let source = "Bohai cone field data, about 3–10 h (STANDARDS.md)".to_string();
    if let Some(lb) = lb_period {
        checks.push(Check {
            name: "cone: breaking length from the load-peak period × V".into(),
            unit: "h".into(),
            measured: lb / h,
            reference: REFERENCE_H,
            source: source.clone(),
            band: BREAKING_BAND,
            kind: Kind::Comparison,
        });
    }
    if let Some(lb) = lb_pieces {
        checks.push(Check {
            name: "cone: breaking length from the broken pieces (median extent along x)".into(),
            unit: "h".into(),
            measured: lb / h,
            reference: REFERENCE_H,
            source,
            band: BREAKING_BAND,
            kind: Kind::Comparison,
        });
    }
    checks
}

/// Writes the histogram of the pieces' extents, with the period × V for comparison.
fn pieces_plot(dir: &Path, cone: &ConeOutcome, lengths: &Lengths) -> Result<PathBuf, CaseError> {
    let (h, sizes, lb_period) = (cone.h, &lengths.sizes, lengths.lb_period);
    // Histogram of piece extents: they are whole numbers of particle diameters.
    let mut counts: Vec<(f64, f64)> = Vec::new();
    for &s in sizes {
        let x = (s / cone.d).round() * cone.d / h;
        match counts.iter_mut().find(|(v, _)| (*v - x).abs() < 1e-9) {
            Some(c) => c.1 += 1.0,
            None => counts.push((x, 1.0)),
        }
    }
    counts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut series = vec![Series::markers("pieces", counts.clone())];
    if let Some(lb) = lb_period {
        let top = counts.iter().map(|c| c.1).fold(1.0, f64::max);
        series.push(Series::line(
            "period × V",
            vec![(lb / h, 0.0), (lb / h, top)],
        ));
    }
    write_plot(
        dir,
        "standards_cone_pieces.png",
        "Cone: sizes of the broken pieces along the drift (in the intact sheet)",
        "piece extent along x [h]",
        "pieces [-]",
        series,
    )
}

/// The section's Markdown: how the lengths are measured, their table and the outcome.
fn breaking_text(
    opts: &SuiteOptions,
    cone: &ConeOutcome,
    lengths: &Lengths,
    checks: &[Check],
) -> String {
    let h = cone.h;
    let Lengths {
        period,
        lb_period,
        min_particles,
        pieces,
        lb_pieces,
        fragments,
        ..
    } = lengths;
    let (period, lb_period, lb_pieces) = (*period, *lb_period, *lb_pieces);
    let lc = cone.lc;
    let mut b = String::new();
    if opts.quick {
        b.push_str("**Quick mode: a short run; the figures are indicative only.**\n\n");
    }
    let _ = writeln!(
        b,
        "From the cone run (h = {h} m, V = {} m/s). (a) Failure peaks: local maxima of the 5 ms \
         means of Fx above {:.0} % of the largest, two peaks counting apart only when the load \
         drops below {:.0} % of the smaller between them and they are at least {MIN_GAP_H} h \
         of drift apart (the impacts of the pieces of one failure come within milliseconds of \
         each other; a new flexural failure needs the ice to move on first); breaking length = mean peak period × V. (b) Pieces: connected components of the bonds intact at the end that no far-edge \
         anchor holds, of at least {min_particles} particles; the size of a piece is its \
         extent along the drift in the intact sheet (built positions plus one particle \
         diameter), so turning and sliding after the break do not change it; breaking length \
         = the median.\n",
        cone.speed,
        PEAK_THRESHOLD * 100.0,
        PEAK_DROP * 100.0
    );
    let _ = writeln!(
        b,
        "| quantity | value |\n|---|---|\n\
         | failure peaks | {} |\n\
         | mean period [s] | {} |\n\
         | breaking length, period × V [m] | {} |\n\
         | broken pieces (≥ {min_particles} particles) | {} |\n\
         | bonded components in all (sheet, pieces, fragments, loose particles) | {fragments} |\n\
         | breaking length, median piece [m] | {} |\n\
         | characteristic length l_c [m] | {lc:.3} |\n\
         | l_c / h | {:.2} |\n\
         | Lb / l_c, period × V | {} |\n\
         | Lb / l_c, median piece | {} |\n",
        cone.peaks.len(),
        opt(period, 3),
        opt(lb_period, 3),
        pieces.len(),
        opt(lb_pieces, 3),
        lc / h,
        opt(lb_period.map(|l| l / lc), 3),
        opt(lb_pieces.map(|l| l / lc), 3),
    );
    let _ = writeln!(
        b,
        "l_c = (E·h³/(12·ρw·g·(1−ν²)))^¼ with E = {:.2} GPa (the element modulus; the sheet's \
         emergent modulus may differ) and ν = {POISSON}. Accepted band: {} h (the range of \
         breaking lengths of level ice on cones in the field; the table's reference is its \
         representative {REFERENCE_H} h); for \
         l_c there is no single reference (a 2D beam on an elastic foundation breaks at about \
         1.1·l_c from the edge, narrow 3D cones at a fraction of it), so Lb/l_c is reported \
         only.{}\n",
        cone.youngs_modulus / 1e9,
        BREAKING_BAND.describe(),
        if lb_period.is_none() {
            " Fewer than two failure peaks: no period (the run is too short for two breaking \
             cycles)."
        } else {
            ""
        }
    );
    let inside = checks.iter().filter(|c| c.passed()).count();
    let _ = writeln!(
        b,
        "Outcome: {inside} of {} comparisons inside their band ({}).",
        checks.len(),
        band_word(checks)
    );
    b
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$}"))
}

/// Connected components of the particles `0..n` joined by `pairs`, each a list of particle
/// indices in ascending order; the components are ordered by their smallest particle.
pub(crate) fn components(n: usize, pairs: &[[u32; 2]]) -> Vec<Vec<u32>> {
    // Union–find with path halving and union by size.
    let mut parent: Vec<usize> = (0..n).collect();
    let mut size = vec![1usize; n];
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &[a, b] in pairs {
        let (a, b) = (a as usize, b as usize);
        if a >= n || b >= n {
            continue;
        }
        let (mut ra, mut rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra == rb {
            continue;
        }
        if size[ra] < size[rb] {
            std::mem::swap(&mut ra, &mut rb);
        }
        parent[rb] = ra;
        size[ra] += size[rb];
    }
    let mut index_of_root = vec![usize::MAX; n];
    let mut out: Vec<Vec<u32>> = Vec::new();
    for i in 0..n {
        let r = root(&mut parent, i);
        if index_of_root[r] == usize::MAX {
            index_of_root[r] = out.len();
            out.push(Vec::new());
        }
        out[index_of_root[r]].push(i as u32);
    }
    out
}

/// The pieces broken off the sheet: components of intact bonds holding no anchored particle
/// (the sheet is what the far-edge anchors still hold; without anchors, the largest
/// component) and at least `min_particles` particles. Returns each piece's particles.
pub(crate) fn broken_pieces(
    n: usize,
    intact: &[[u32; 2]],
    anchored: &[u32],
    min_particles: usize,
) -> Vec<Vec<u32>> {
    let comps = components(n, intact);
    let mut is_anchored = vec![false; n];
    for &a in anchored {
        if let Some(x) = is_anchored.get_mut(a as usize) {
            *x = true;
        }
    }
    let largest = comps
        .iter()
        .enumerate()
        .max_by_key(|(k, c)| (c.len(), std::cmp::Reverse(*k)))
        .map(|(k, _)| k);
    comps
        .into_iter()
        .enumerate()
        .filter(|(k, c)| {
            let sheet = if anchored.is_empty() {
                Some(*k) == largest
            } else {
                c.iter().any(|&i| is_anchored[i as usize])
            };
            !sheet && c.len() >= min_particles
        })
        .map(|(_, c)| c)
        .collect()
}

/// Extent of a piece along x in the intact sheet: the span of its particles' built centres
/// plus one particle diameter `d` [m].
pub(crate) fn extent_x(piece: &[u32], initial: &[glam::DVec3], d: f64) -> f64 {
    let (lo, hi) = piece
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |acc, &i| {
            let x = initial[i as usize].x;
            (acc.0.min(x), acc.1.max(x))
        });
    hi - lo + d
}

/// Median of `v` (`None` when empty).
pub(crate) fn median(v: &[f64]) -> Option<f64> {
    let mut s: Vec<f64> = v.iter().cloned().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(|a, b| a.total_cmp(b));
    let m = s.len() / 2;
    Some(if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn pieces_of_a_hand_made_graph() {
        // 0-1-2 anchored sheet (0 anchored); 3-4-5-6 a loose piece; 7-8 a small fragment;
        // 9 alone (a crushed particle).
        let pairs = [[0, 1], [1, 2], [3, 4], [4, 5], [5, 6], [3, 6], [7, 8]];
        let comps = components(10, &pairs);
        assert_eq!(
            comps,
            vec![vec![0, 1, 2], vec![3, 4, 5, 6], vec![7, 8], vec![9]]
        );
        let pieces = broken_pieces(10, &pairs, &[0], 2);
        assert_eq!(pieces, vec![vec![3, 4, 5, 6], vec![7, 8]]);
        assert_eq!(broken_pieces(10, &pairs, &[0], 3), vec![vec![3, 4, 5, 6]]);
        // No anchors: the largest component is the sheet.
        assert_eq!(
            broken_pieces(10, &pairs, &[], 2),
            vec![vec![0, 1, 2], vec![7, 8]]
        );
        // Extent along x of the piece 3..=6 laid out at x = 1.0, 1.5, 1.5, 1.0 with d = 0.5.
        let mut initial = vec![DVec3::ZERO; 10];
        for (i, x) in [(3, 1.0), (4, 1.5), (5, 1.5), (6, 1.0)] {
            initial[i].x = x;
        }
        assert!((extent_x(&[3, 4, 5, 6], &initial, 0.5) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn median_odd_even() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }
}
