//! Breaking length of level ice on a cone, two ways: from the period of the flexural failure
//! peaks of the load (period × ice speed) and from the pieces the sheet broke into
//! (connected components of intact bonds).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::cone::{ConeOutcome, MIN_GAP_H, PEAK_DROP, PEAK_THRESHOLD, POISSON};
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
    let run = &cone.run;
    let h = cone.h;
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

    // Histogram of piece extents: they are whole numbers of particle diameters.
    let mut counts: Vec<(f64, f64)> = Vec::new();
    for &s in &sizes {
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
    let plot = write_plot(
        dir,
        "standards_cone_pieces.png",
        "Cone: sizes of the broken pieces along the drift (in the intact sheet)",
        "piece extent along x [h]",
        "pieces [-]",
        series,
    )?;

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
        band_word(&checks)
    );
    Ok(Section {
        title: TITLE.into(),
        body: b,
        checks,
        plots: vec![plot],
        wall_s: started.elapsed().as_secs_f64(),
    })
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{x:.digits$}"))
}

/// Failure peaks of a load history `f` sampled at `time`: interior local maxima of at least
/// `threshold`, two consecutive ones counting apart only when the load drops below
/// `drop`·(the smaller of the two) between them and they are at least `min_gap` apart in
/// time; maxima not so separated are one failure event, kept at its largest. Returns their
/// indices in time order.
pub(crate) fn failure_peaks(
    time: &[f64],
    f: &[f64],
    threshold: f64,
    drop: f64,
    min_gap: f64,
) -> Vec<usize> {
    let n = f.len().min(time.len());
    let mut peaks: Vec<usize> = Vec::new();
    for i in 1..n.saturating_sub(1) {
        // A plateau counts once, at its first sample.
        if !(f[i] >= threshold && f[i] > f[i - 1] && f[i] >= f[i + 1]) {
            continue;
        }
        match peaks.last().copied() {
            None => peaks.push(i),
            Some(p) => {
                let valley = f[p..=i].iter().cloned().fold(f64::INFINITY, f64::min);
                if valley < drop * f[p].min(f[i]) && time[i] - time[p] >= min_gap {
                    peaks.push(i);
                } else if f[i] > f[p] {
                    *peaks.last_mut().expect("non-empty") = i;
                }
            }
        }
    }
    peaks
}

/// Mean period between successive peaks [s] (`None` with fewer than two).
pub(crate) fn mean_period(time: &[f64], peaks: &[usize]) -> Option<f64> {
    match (peaks.first(), peaks.last()) {
        (Some(&a), Some(&b)) if peaks.len() >= 2 => {
            Some((time[b] - time[a]) / (peaks.len() - 1) as f64)
        }
        _ => None,
    }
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
    fn sawtooth_period() {
        // A sawtooth of period 0.4 s sampled every 5 ms: linear rise 0 → 1 over 0.36 s, drop
        // to 0 over 0.04 s; small ripple on the rise must not add peaks.
        let dt = 0.005;
        let period = 0.4;
        let time: Vec<f64> = (0..800).map(|k| (k + 1) as f64 * dt).collect();
        let f: Vec<f64> = (0..800)
            .map(|k| {
                let phase = (k % 80) as f64; // 80 samples a period
                let base = if phase < 72.0 {
                    phase / 72.0
                } else {
                    1.0 - (phase - 72.0) / 8.0
                };
                base + 0.02 * ((k % 4) as f64 - 1.5).signum()
            })
            .collect();
        let peaks = failure_peaks(&time, &f, 0.3, 0.5, 0.0);
        assert_eq!(peaks.len(), 10, "{peaks:?}");
        // Peaks at the top of each tooth (sample 71 or 72 of the period, ripple included).
        for (j, &p) in peaks.iter().enumerate() {
            assert!(p / 80 == j && (70..=72).contains(&(p % 80)), "{j}: {p}");
        }
        let t = mean_period(&time, &peaks).unwrap();
        // Every tooth peaks at the same phase, so the period is exact.
        assert!((t - period).abs() < 1e-9, "{t}");
    }

    #[test]
    fn exact_period_when_the_tops_are_sampled() {
        // Triangle peaks at exactly every 7th sample.
        let f: Vec<f64> = (0..50)
            .map(|k| match k % 7 {
                3 => 5.0,
                2 | 4 => 2.0,
                _ => 0.5,
            })
            .collect();
        let time: Vec<f64> = (0..50).map(|k| k as f64 * 0.01).collect();
        let peaks = failure_peaks(&time, &f, 1.0, 0.5, 0.0);
        assert_eq!(peaks, vec![3, 10, 17, 24, 31, 38, 45]);
        assert!((mean_period(&time, &peaks).unwrap() - 0.07).abs() < 1e-12);
        // Without deep enough drops (valleys at 0.5 of 5 but drop factor 0.05) they merge.
        assert_eq!(failure_peaks(&time, &f, 1.0, 0.05, 0.0).len(), 1);
        // Peaks closer than the minimum gap are one event: every other tooth counts.
        let far = failure_peaks(&time, &f, 1.0, 0.5, 0.1);
        assert_eq!(far, vec![3, 17, 31, 45]);
        assert!((mean_period(&time, &far).unwrap() - 0.14).abs() < 1e-12);
        assert_eq!(mean_period(&time, &[3]), None);
    }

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
