//! Local-force panels (SPEC §1.2): a grid of panels on each leg's surface, rows stacked up
//! from a bottom elevation, columns spanning equal central angles around the leg's vertical
//! axis. Every contact force on the structure is credited to the panel holding its contact
//! point ([`PanelLayout::panel_of`]), and pressure = panel normal force / panel area
//! ([`PanelLayout::pressures`]).
//!
//! Numbering: panel `(leg·rows + row)·columns + column`; rows count up from the bottom,
//! columns counter-clockwise seen from above, column 0 starting at +x. Row r holds
//! `bottom + r·h ≤ z < bottom + (r+1)·h`; column c holds the angles `c·w ≤ θ < (c+1)·w` about
//! the leg axis, with w = 2π / columns and columns = round(2π / angle) ≥ 1 (so the panels
//! close the circumference even when `angle` does not divide 2π).
//!
//! Areas are exact: each triangle of a leg is clipped (Sutherland–Hodgman) against the planes
//! of the row's z-slab and the two vertical half-planes bounding the column's wedge, and the
//! area of the clipped planar polygon is summed. The result is the true mesh area inside the
//! panel (facets, caps and annuli included) to rounding, so a pressure is force / true area.
//!
//! Sign: the pressure is the compressive normal stress, p = −F·n̂ / A with F the force *on the
//! structure* and n̂ the panel's outward (horizontal, radial) normal: ice pressing on the face
//! pushes the structure inward, so it gives p > 0; a pull (adhesion, never from contacts)
//! would be negative. On sloping faces (cones) p is thus the horizontal, radial pressure.

use glam::{DVec2, DVec3};
use std::f64::consts::TAU;

use crate::model::mesh::TriMesh;

/// Local-force panels on each leg (SPEC §1.2): rows of panels stacked from a bottom
/// elevation, each spanning a central angle around the leg's vertical axis.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelGrid {
    /// Height of one row [m].
    pub row_height: f64,
    /// Number of rows [-].
    pub rows: u32,
    /// Elevation of the bottom of the lowest row [m].
    pub bottom: f64,
    /// Central angle of one panel [rad]; columns = round(2π / angle), column 0 starts at +x
    /// and columns go counter-clockwise seen from above.
    pub angle: f64,
}

/// Most panels a layout holds; a larger request is cut to this many rows (memory guard).
const MAX_PANELS: usize = 10_000_000;

/// The panels of every leg, with their exact areas.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLayout {
    /// Each leg's vertical axis point (x, y) [m].
    axes: Vec<DVec2>,
    /// Rows per leg [-].
    rows: usize,
    /// Columns per leg [-].
    columns: usize,
    /// Height of one row h [m].
    row_height: f64,
    /// Elevation of the bottom of row 0 [m].
    bottom: f64,
    /// Central angle of one column w = 2π / columns [rad].
    angle: f64,
    /// Mesh area inside each panel [m²], in panel order.
    areas: Vec<f64>,
}

/// A polygon in 3D space (a clipped triangle).
type Polygon = Vec<DVec3>;

/// Keeps the part of `poly` where `dist(p) ≥ 0` (`strict`: `> 0`); `dist` must be affine.
fn clip(poly: &[DVec3], dist: impl Fn(DVec3) -> f64, strict: bool) -> Polygon {
    let inside = |d: f64| if strict { d > 0.0 } else { d >= 0.0 };
    let mut out = Vec::with_capacity(poly.len() + 2);
    for (i, &p) in poly.iter().enumerate() {
        let q = poly[(i + 1) % poly.len()];
        let (dp, dq) = (dist(p), dist(q));
        if inside(dp) {
            out.push(p);
        }
        if inside(dp) != inside(dq) {
            // dp ≠ dq here, since inside() depends on the distance alone.
            let t = dp / (dp - dq);
            out.push(p + (q - p) * t);
        }
    }
    out
}

/// Area of a planar polygon [m²]: ½·|Σ (vᵢ − v₀) × (vᵢ₊₁ − v₀)|.
fn polygon_area(poly: &[DVec3]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let v0 = poly[0];
    let sum: DVec3 = poly
        .windows(2)
        .skip(1)
        .map(|w| (w[0] - v0).cross(w[1] - v0))
        .sum();
    0.5 * sum.length()
}

/// The angle of `d` from +x, counter-clockwise, in [0, 2π) [rad].
fn angle_of(d: DVec2) -> f64 {
    let mut theta = d.y.atan2(d.x);
    if theta < 0.0 {
        theta += TAU;
    }
    // −tiny + 2π rounds to 2π, which belongs to column 0.
    if theta >= TAU {
        0.0
    } else {
        theta
    }
}

impl PanelLayout {
    /// Lays out the panels of `p` on every leg and computes their areas from `mesh`.
    ///
    /// `leg_axes[l]` is leg l's vertical axis point (x, y) [m] (z is ignored);
    /// `leg_of_triangle[t]` is the leg triangle t belongs to (see [`nearest_leg`]); a triangle
    /// without an entry or with a leg number ≥ `leg_axes.len()` belongs to no panel.
    /// Columns = round(2π / angle), at least 1 (1 too for a non-finite or non-positive angle).
    /// A non-finite or non-positive row height gives no rows; more than 10⁷ panels are cut to
    /// fewer rows. Areas: see the module docs (exact clipping).
    pub fn new(
        p: &PanelGrid,
        leg_axes: &[DVec3],
        mesh: &TriMesh,
        leg_of_triangle: &[u32],
    ) -> PanelLayout {
        let columns = {
            let c = (TAU / p.angle).round();
            if c.is_finite() && c >= 1.0 {
                (c as usize).min(MAX_PANELS)
            } else {
                1
            }
        };
        let row_height_ok = p.row_height.is_finite() && p.row_height > 0.0 && p.bottom.is_finite();
        let legs = leg_axes.len();
        let max_rows = MAX_PANELS / (columns * legs.max(1));
        let rows = if row_height_ok {
            (p.rows as usize).min(max_rows)
        } else {
            0
        };
        let mut layout = PanelLayout {
            axes: leg_axes.iter().map(|a| a.truncate()).collect(),
            rows,
            columns,
            row_height: if row_height_ok { p.row_height } else { 1.0 },
            bottom: if row_height_ok { p.bottom } else { 0.0 },
            angle: TAU / columns as f64,
            areas: vec![0.0; legs * rows * columns],
        };
        layout.accumulate_areas(mesh, leg_of_triangle);
        layout
    }

    /// Adds each triangle's clipped areas to the panels it overlaps.
    fn accumulate_areas(&mut self, mesh: &TriMesh, leg_of_triangle: &[u32]) {
        if self.rows == 0 {
            return;
        }
        for (t, &leg) in leg_of_triangle
            .iter()
            .enumerate()
            .take(mesh.triangles.len())
        {
            let leg = leg as usize;
            let Some(&axis) = self.axes.get(leg) else {
                continue;
            };
            let tri = mesh.triangle_vertices(t);
            let (zmin, zmax) = tri
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v.z), hi.max(v.z))
                });
            // Rows the triangle may touch (one extra each side against rounding).
            let r_lo = ((zmin - self.bottom) / self.row_height).floor() - 1.0;
            let r_hi = ((zmax - self.bottom) / self.row_height).floor() + 1.0;
            let r_lo = r_lo.max(0.0) as usize;
            let r_hi = (r_hi.min(self.rows as f64 - 1.0)).max(-1.0);
            if r_hi < 0.0 {
                continue;
            }
            for row in r_lo..=(r_hi as usize) {
                let z_lo = self.row_bottom(row);
                let z_hi = self.row_bottom(row + 1);
                let slab = clip(&tri, |v| v.z - z_lo, false);
                let slab = clip(&slab, |v| z_hi - v.z, true);
                if slab.len() < 3 {
                    continue;
                }
                for column in self.columns_touched(&slab, axis) {
                    let area = polygon_area(&self.clip_to_column(&slab, axis, column));
                    self.areas[(leg * self.rows + row) * self.columns + column] += area;
                }
            }
        }
    }

    /// Elevation of the bottom of `row` [m] (row = rows gives the top of the last row): the
    /// boundaries [`PanelLayout::panel_of`] settles a row with.
    pub fn row_bottom(&self, row: usize) -> f64 {
        self.bottom + row as f64 * self.row_height
    }

    /// The part of `poly` inside column `column`'s wedge about `axis`.
    fn clip_to_column(&self, poly: &[DVec3], axis: DVec2, column: usize) -> Polygon {
        if self.columns == 1 {
            return poly.to_vec();
        }
        let t0 = column as f64 * self.angle;
        let t1 = (column + 1) as f64 * self.angle;
        let d0 = DVec2::new(t0.cos(), t0.sin());
        let d1 = DVec2::new(t1.cos(), t1.sin());
        // Left of the ray at θ₀ (inclusive) and right of the ray at θ₁ (strict); for w ≤ π
        // the intersection of these two half-planes is exactly the wedge θ₀ ≤ θ < θ₁.
        let left = clip(poly, |v| d0.perp_dot(v.truncate() - axis), false);
        clip(&left, |v| -d1.perp_dot(v.truncate() - axis), true)
    }

    /// The columns a convex polygon may overlap: the range its vertices' angles span when it
    /// lies clear of the axis, every column otherwise.
    fn columns_touched(&self, poly: &[DVec3], axis: DVec2) -> Vec<usize> {
        let all = || (0..self.columns).collect();
        if self.columns == 1 {
            return vec![0];
        }
        let rel: Vec<DVec2> = poly.iter().map(|v| v.truncate() - axis).collect();
        let scale = rel.iter().map(|r| r.length()).fold(0.0, f64::max);
        if rel.iter().any(|r| r.length() <= 1e-9 * scale) || scale == 0.0 {
            return all();
        }
        // Signed angles from the first vertex; a convex polygon clear of the axis spans < π.
        let base = angle_of(rel[0]);
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for r in &rel[1..] {
            let d = rel[0].perp_dot(*r).atan2(rel[0].dot(*r));
            lo = lo.min(d);
            hi = hi.max(d);
        }
        if hi - lo >= std::f64::consts::PI - 1e-6 {
            return all();
        }
        let margin = 1e-9;
        let first = ((base + lo - margin) / self.angle).floor() as i64;
        let last = ((base + hi + margin) / self.angle).floor() as i64;
        let n = self.columns as i64;
        let count = (last - first + 1).min(n);
        (0..count)
            .map(|k| (first + k).rem_euclid(n) as usize)
            .collect()
    }

    /// Number of panels, all legs together [-].
    pub fn count(&self) -> usize {
        self.areas.len()
    }

    /// Number of legs [-].
    pub fn legs(&self) -> usize {
        self.axes.len()
    }

    /// Rows per leg [-].
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns per leg [-].
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Central angle of one column w = 2π / columns [rad].
    pub fn column_angle(&self) -> f64 {
        self.angle
    }

    /// Each leg's vertical axis point (x, y) [m], in leg order.
    pub fn axes(&self) -> &[DVec2] {
        &self.axes
    }

    /// Height of one row h [m] (1 when the layout has no rows).
    pub fn row_height(&self) -> f64 {
        self.row_height
    }

    /// Elevation of the bottom of row 0 [m] (0 when the layout has no rows).
    pub fn bottom(&self) -> f64 {
        self.bottom
    }

    /// The panel index of (`leg`, `row`, `column`), if all three exist.
    pub fn index(&self, leg: usize, row: usize, column: usize) -> Option<u32> {
        (leg < self.legs() && row < self.rows && column < self.columns)
            .then(|| ((leg * self.rows + row) * self.columns + column) as u32)
    }

    /// (leg, row, column) of `panel`, if it exists.
    pub fn location(&self, panel: u32) -> Option<(usize, usize, usize)> {
        let i = panel as usize;
        (i < self.count()).then(|| {
            let per_leg = self.rows * self.columns;
            (i / per_leg, (i % per_leg) / self.columns, i % self.columns)
        })
    }

    /// The panel of leg `leg` holding `point` [m], or `None` outside the rows (or for an
    /// unknown leg or a non-finite point).
    ///
    /// Row from z: `bottom + r·h ≤ z < bottom + (r+1)·h`; column from the angle
    /// θ = atan2(y − y_axis, x − x_axis) in [0, 2π), `c·w ≤ θ < (c+1)·w`. A point on the axis
    /// itself is in column 0.
    pub fn panel_of(&self, leg: u32, point: DVec3) -> Option<u32> {
        let leg = leg as usize;
        let axis = *self.axes.get(leg)?;
        if !point.is_finite() || self.rows == 0 {
            return None;
        }
        let guess = ((point.z - self.bottom) / self.row_height).floor();
        if !(-1.0..=self.rows as f64).contains(&guess) {
            return None;
        }
        // The division may round across a boundary; settle it with the boundaries themselves,
        // the same values the area clipping uses.
        let mut row = guess as i64;
        if row >= 0 && point.z < self.row_bottom(row as usize) {
            row -= 1;
        }
        if row < 0 {
            if point.z >= self.bottom {
                row = 0;
            } else {
                return None;
            }
        }
        let mut row = row as usize;
        if point.z >= self.row_bottom(row + 1) {
            row += 1;
        }
        if row >= self.rows {
            return None;
        }
        let theta = angle_of(point.truncate() - axis);
        let column = ((theta / self.angle).floor() as usize).min(self.columns - 1);
        self.index(leg, row, column)
    }

    /// The mesh area inside `panel` [m²] (exact, see the module docs); 0 for an unknown panel.
    pub fn area(&self, panel: u32) -> f64 {
        self.areas.get(panel as usize).copied().unwrap_or(0.0)
    }

    /// The panel's outward normal n̂ [-]: the horizontal unit vector at the column's central
    /// angle (c + ½)·w; zero for an unknown panel.
    pub fn outward_normal(&self, panel: u32) -> DVec3 {
        match self.location(panel) {
            Some((_, _, column)) => {
                let theta = (column as f64 + 0.5) * self.angle;
                DVec3::new(theta.cos(), theta.sin(), 0.0)
            }
            None => DVec3::ZERO,
        }
    }

    /// CSV column names in panel order: `p_r{row}_c{col}_Pa`, or `p_l{leg}_r{row}_c{col}_Pa`
    /// when there are several legs (legs, rows and columns counted from 0).
    pub fn column_names(&self) -> Vec<String> {
        let several = self.legs() > 1;
        (0..self.count() as u32)
            .filter_map(|panel| self.location(panel))
            .map(|(leg, row, column)| {
                if several {
                    format!("p_l{leg}_r{row}_c{column}_Pa")
                } else {
                    format!("p_r{row}_c{column}_Pa")
                }
            })
            .collect()
    }

    /// Compressive normal force of each panel [N]: −F·n̂ with F = `forces[panel]` the force
    /// on the structure (positive when the ice presses on the face); missing entries are 0.
    pub fn normal_forces(&self, forces: &[DVec3]) -> Vec<f64> {
        (0..self.count())
            .map(|i| {
                let f = forces.get(i).copied().unwrap_or(DVec3::ZERO);
                -f.dot(self.outward_normal(i as u32))
            })
            .collect()
    }

    /// Pressure of each panel [Pa]: p = −F·n̂ / A (SPEC §1.2: panel normal force / panel
    /// area), with F = `forces[panel]` the sum of the contact forces on the structure
    /// credited to that panel [N]; ice pressing on the face gives p > 0. Missing entries count
    /// as zero force; a panel without mesh area reports 0.
    pub fn pressures(&self, forces: &[DVec3]) -> Vec<f64> {
        self.normal_forces(forces)
            .into_iter()
            .zip(&self.areas)
            .map(|(f, &a)| if a > 0.0 { f / a } else { 0.0 })
            .collect()
    }
}

/// For each triangle of `mesh`, the leg whose axis point (x, y) is nearest (horizontally) to
/// the triangle's centroid; ties go to the lower leg number. All 0 without legs.
pub fn nearest_leg(mesh: &TriMesh, leg_axes: &[DVec3]) -> Vec<u32> {
    (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.triangle_vertices(t);
            let centroid = ((a + b + c) / 3.0).truncate();
            let mut best = (0u32, f64::INFINITY);
            for (l, axis) in leg_axes.iter().enumerate() {
                let d = centroid.distance_squared(axis.truncate());
                if d < best.1 {
                    best = (l as u32, d);
                }
            }
            best.0
        })
        .collect()
}

/// Window shape (columns, rows) of `k` merged panels: the squarest factorisation of `k` with
/// columns ≥ rows that fits `columns × rows`, widening along the row first; `None` if none fits.
fn window_shape(k: usize, columns: usize, rows: usize) -> Option<(usize, usize)> {
    // Candidates from the squarest (columns ≥ rows) outward: wider first, then taller.
    let mut best: Option<(usize, usize)> = None;
    for h in 1..=k {
        if k % h != 0 {
            continue;
        }
        let w = k / h;
        if w > columns || h > rows {
            continue;
        }
        let score = |(w, h): (usize, usize)| {
            let (big, small) = if w >= h { (w, h) } else { (h, w) };
            // Squarer first; at equal squareness prefer the wider window (columns first).
            (big / small, big % small, usize::from(w < h))
        };
        if best.is_none_or(|b| score((w, h)) < score(b)) {
            best = Some((w, h));
        }
    }
    best
}

/// The pressure–area curve: for k = 1, 2, 4, … merged panels (while a window of k fits a
/// leg), the peak over time and over window position of (merged compressive normal force /
/// merged area), as (area [m²], peak pressure [Pa]) pairs, k ascending.
///
/// `peak_forces_per_time[i]` holds the per-panel forces on the structure [N] of one time
/// sample (e.g. every output step, or only the frames of the largest global loads). A window
/// of k panels is `w` adjacent columns × `h` adjacent rows of one leg, as square as k allows
/// (widening along the row first: 1×1, 2×1, 2×2, 4×2, …); windows wrap around the
/// circumference but not over the top or bottom row. The merged normal force is Σ −Fᵢ·n̂ᵢ
/// and the merged area Σ Aᵢ over the window; the area reported with a peak is that of the
/// window where it occurred. Windows without area and non-finite values are skipped; a
/// level with no usable window is left out, so the curve is empty without data.
pub fn pressure_area_curve(
    layout: &PanelLayout,
    peak_forces_per_time: &[Vec<DVec3>],
) -> Vec<(f64, f64)> {
    let (rows, columns, legs) = (layout.rows, layout.columns, layout.legs());
    // Window levels: (w, h) for k = 1, 2, 4, … while k panels fit a leg.
    let mut shapes = Vec::new();
    let mut k = 1usize;
    while k <= rows * columns {
        if let Some(shape) = window_shape(k, columns, rows) {
            shapes.push(shape);
        }
        k *= 2;
    }
    // Window positions of each level: (leg, first row, first column, area).
    let windows: Vec<Vec<(usize, usize, usize, f64)>> = shapes
        .iter()
        .map(|&(w, h)| {
            // Every column as a start, or a single one when the window closes the ring.
            let starts = if w == columns { 1 } else { columns };
            let mut list = Vec::new();
            for leg in 0..legs {
                for row0 in 0..=(rows - h) {
                    for col0 in 0..starts {
                        let area: f64 = (0..h)
                            .flat_map(|dr| (0..w).map(move |dc| (dr, dc)))
                            .map(|(dr, dc)| {
                                layout.areas
                                    [(leg * rows + row0 + dr) * columns + (col0 + dc) % columns]
                            })
                            .sum();
                        if area > 0.0 && area.is_finite() {
                            list.push((leg, row0, col0, area));
                        }
                    }
                }
            }
            list
        })
        .collect();
    // best[level] = (pressure, area) of the peak so far.
    let mut best: Vec<Option<(f64, f64)>> = vec![None; shapes.len()];
    // Summed-area table of one sample, per leg, over the columns twice (so windows wrap):
    // table[leg][r][c] = Σ of normal forces over rows < r, columns < c (mod columns).
    let stride = 2 * columns + 1;
    let per_leg = (rows + 1) * stride;
    let mut table = vec![0.0f64; legs * per_leg];
    for forces in peak_forces_per_time {
        let normal = layout.normal_forces(forces);
        for leg in 0..legs {
            let t = &mut table[leg * per_leg..(leg + 1) * per_leg];
            for r in 0..rows {
                let mut run = 0.0;
                for c in 0..2 * columns {
                    let v = normal[(leg * rows + r) * columns + c % columns];
                    // A non-finite force would poison every window; it counts as none.
                    run += if v.is_finite() { v } else { 0.0 };
                    t[(r + 1) * stride + c + 1] = t[r * stride + c + 1] + run;
                }
            }
        }
        for ((&(w, h), list), best) in shapes.iter().zip(&windows).zip(best.iter_mut()) {
            for &(leg, r0, c0, area) in list {
                let t = &table[leg * per_leg..(leg + 1) * per_leg];
                let at = |r: usize, c: usize| t[r * stride + c];
                let force = at(r0 + h, c0 + w) - at(r0, c0 + w) - at(r0 + h, c0) + at(r0, c0);
                let p = force / area;
                if p.is_finite() && best.is_none_or(|(bp, _)| p > bp) {
                    *best = Some((p, area));
                }
            }
        }
    }
    best.into_iter()
        .flatten()
        .map(|(p, area)| (area, p))
        .collect()
}

#[cfg(test)]
mod tests {
    // Rule: contact points fall in the panel whose z-slab and angular wedge hold them, panel areas are the exact mesh area inside each panel, and pressure is the compressive normal force over that area.
    use super::*;
    use crate::assemble::structure::revolve;
    use std::f64::consts::{FRAC_PI_2, PI};
    use PanelGrid as Panels;

    fn panels(row_height: f64, rows: u32, bottom: f64, angle: f64) -> Panels {
        Panels {
            row_height,
            rows,
            bottom,
            angle,
        }
    }

    /// A closed cylinder of radius `r` from z = 0 to `height`, `segments` facets, axis at `c`.
    fn cylinder(r: f64, height: f64, segments: u32, c: DVec3) -> TriMesh {
        revolve(&[(r, 0.0), (r, height)], segments, c).unwrap()
    }

    fn single_leg(p: &PanelGrid, mesh: &TriMesh) -> PanelLayout {
        PanelLayout::new(p, &[DVec3::ZERO], mesh, &vec![0; mesh.triangles.len()])
    }

    /// The mesh area between z0 and z1, clipped directly.
    fn area_between(mesh: &TriMesh, z0: f64, z1: f64) -> f64 {
        (0..mesh.triangles.len())
            .map(|t| {
                let tri = mesh.triangle_vertices(t);
                let a = clip(&tri, |v| v.z - z0, false);
                polygon_area(&clip(&a, |v| z1 - v.z, true))
            })
            .sum()
    }

    #[test]
    fn panel_of_picks_the_row_and_column() {
        let mesh = cylinder(1.0, 10.0, 32, DVec3::ZERO);
        // 4 rows of 0.5 m from z = −1, 12 columns of 30°.
        let layout = single_leg(&panels(0.5, 4, -1.0, PI / 6.0), &mesh);
        assert_eq!(
            (layout.rows(), layout.columns(), layout.count()),
            (4, 12, 48)
        );
        let at = |theta: f64, z: f64| DVec3::new(theta.cos(), theta.sin(), z);
        assert_eq!(layout.panel_of(0, at(0.0, -1.0)), Some(0)); // bottom edge is inside
        assert_eq!(layout.panel_of(0, at(0.0, -1.0 - 1e-12)), None);
        assert_eq!(layout.panel_of(0, at(0.0, 1.0 - 1e-12)), Some(3 * 12));
        assert_eq!(layout.panel_of(0, at(0.0, 1.0)), None); // top edge is outside
        assert_eq!(layout.panel_of(0, at(0.0, -0.5)), Some(12)); // row boundary goes up
        assert_eq!(layout.panel_of(0, at(1e-12, 0.2)), Some(2 * 12));
        assert_eq!(layout.panel_of(0, at(-1e-12, 0.2)), Some(2 * 12 + 11)); // just below 2π
        assert_eq!(layout.panel_of(0, at(TAU - 1e-17, 0.2)), Some(2 * 12)); // rounds to 2π
        assert_eq!(
            layout.panel_of(0, at(FRAC_PI_2 + 0.01, 0.2)),
            Some(2 * 12 + 3)
        );
        assert_eq!(layout.panel_of(0, at(PI + 0.01, 0.2)), Some(2 * 12 + 6));
        assert_eq!(layout.panel_of(0, DVec3::new(0.0, 0.0, 0.2)), Some(2 * 12)); // on the axis
        assert_eq!(layout.panel_of(1, at(0.0, 0.2)), None); // no leg 1
        assert_eq!(layout.panel_of(0, DVec3::new(f64::NAN, 0.0, 0.2)), None);
        assert_eq!(layout.panel_of(0, at(0.0, 1e300)), None);
        assert_eq!(layout.location(2 * 12 + 3), Some((0, 2, 3)));
    }

    #[test]
    fn columns_round_the_full_turn() {
        let mesh = cylinder(1.0, 1.0, 16, DVec3::ZERO);
        let columns = |angle: f64| single_leg(&panels(1.0, 1, 0.0, angle), &mesh).columns();
        assert_eq!(columns(PI / 4.0), 8);
        assert_eq!(columns(50f64.to_radians()), 7); // 7.2 → 7 columns of 51.4°
        assert_eq!(columns(5.0), 1);
        assert_eq!(columns(0.0), 1);
        assert_eq!(columns(f64::NAN), 1);
        assert_eq!(columns(-1.0), 1);
    }

    #[test]
    fn four_facet_prism_panels_have_the_hand_clipped_areas() {
        // A square prism (4 facets, corners at radius R on the axes): facet k runs from
        // angle k·90° to (k+1)·90°, side s = R·√2. With 8 columns of 45° the ray at 45° cuts
        // each facet at its midpoint, so every panel holds half a facet: (s/2)·h per row.
        let r = 2.0;
        let mesh = cylinder(r, 3.0, 4, DVec3::ZERO);
        let h = 0.5;
        let layout = single_leg(&panels(h, 4, 0.5, PI / 4.0), &mesh);
        let half_facet = 0.5 * r * 2f64.sqrt() * h;
        for panel in 0..layout.count() as u32 {
            let a = layout.area(panel);
            assert!(
                (a - half_facet).abs() < 1e-12,
                "panel {panel}: {a} vs {half_facet}"
            );
        }
        // With 3 columns of 120°: column 0 holds facet 0 (0–90°) and the part of facet 1
        // (90°–180°, from (0,R) to (−R,0)) up to the ray at 120°. On the line x + ... the
        // facet is y = R + x for x ∈ [−R, 0]; the ray y = −√3·x meets it at
        // x = −R/(1 + √3), so that part is |x|·√2 long.
        let layout = single_leg(&panels(h, 1, 0.5, TAU / 3.0), &mesh);
        let s = r * 2f64.sqrt();
        let part = r / (1.0 + 3f64.sqrt()) * 2f64.sqrt();
        let expected = (s + part) * h;
        assert!(
            (layout.area(0) - expected).abs() < 1e-12,
            "{} vs {expected}",
            layout.area(0)
        );
        // The three columns hold the whole lateral area of the row: 4·s·h.
        let total: f64 = (0..3).map(|p| layout.area(p)).sum();
        assert!((total - 4.0 * s * h).abs() < 1e-12);
    }

    #[test]
    fn cylinder_panels_match_row_height_times_arc_within_the_faceting_error() {
        let (r, segments) = (5.0, 64);
        let mesh = cylinder(r, 4.0, segments, DVec3::new(3.0, -2.0, -2.0));
        let p = panels(0.4, 5, -1.0, PI / 8.0);
        let layout = PanelLayout::new(
            &p,
            &[DVec3::new(3.0, -2.0, 0.0)],
            &mesh,
            &vec![0; mesh.triangles.len()],
        );
        // 16 columns on 64 facets: each panel holds 4 whole facets of chord 2R·sin(π/64), i.e.
        // exactly h·R·w·sin(π/n)/(π/n) — the arc times the faceting factor.
        let n = f64::from(segments);
        let factor = (PI / n).sin() / (PI / n);
        for panel in 0..layout.count() as u32 {
            let exact = p.row_height * r * layout.column_angle() * factor;
            let a = layout.area(panel);
            assert!(
                (a - exact).abs() < 1e-12 * exact,
                "panel {panel}: {a} vs {exact}"
            );
            let arc = p.row_height * r * layout.column_angle();
            assert!((a - arc).abs() < (1.0 - factor) * arc + 1e-12);
        }
        // All panels sum to the mesh area inside the rows (z from −1 to 1).
        let total: f64 = (0..layout.count() as u32).map(|i| layout.area(i)).sum();
        let inside = area_between(&mesh, -1.0, 1.0);
        assert!(
            (total - inside).abs() < 1e-12 * inside,
            "{total} vs {inside}"
        );
    }

    #[test]
    fn panels_that_do_not_align_with_facets_and_caps_sum_to_the_mesh_area() {
        // 7 columns on 13 facets, rows crossing the top cap at z = 2 and the bottom at 0:
        // the caps are horizontal and lie within a row, so they count in full.
        let mesh = cylinder(1.5, 2.0, 13, DVec3::ZERO);
        let layout = single_leg(&panels(0.3, 10, -0.2, 50f64.to_radians()), &mesh);
        let total: f64 = (0..layout.count() as u32).map(|i| layout.area(i)).sum();
        let inside = area_between(&mesh, -0.2, 2.8);
        assert!((inside - mesh.area()).abs() < 1e-12 * inside);
        assert!(
            (total - inside).abs() < 1e-12 * inside,
            "{total} vs {inside}"
        );
        // A cone apex on the axis (every column) is split without loss too.
        let cone = revolve(&[(2.0, 0.0), (0.0, 3.0)], 9, DVec3::ZERO).unwrap();
        let layout = single_leg(&panels(0.25, 12, 0.0, PI / 5.0), &cone);
        let total: f64 = (0..layout.count() as u32).map(|i| layout.area(i)).sum();
        assert!(
            (total - cone.area()).abs() < 1e-12 * cone.area(),
            "{total} vs {}",
            cone.area()
        );
    }

    #[test]
    fn pressure_of_a_known_force() {
        let mesh = cylinder(1.0, 2.0, 4, DVec3::ZERO);
        let layout = single_leg(&panels(1.0, 1, 0.5, PI / 2.0), &mesh);
        // Column 0 (0–90°) holds one facet of √2 × 1 m²; its outward normal is at 45°.
        let n = layout.outward_normal(0);
        assert!((n - DVec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-15);
        let area = layout.area(0);
        assert!((area - 2f64.sqrt()).abs() < 1e-12);
        // Ice pressing on the face pushes the structure inward (−n̂): positive pressure.
        let push = -3.0e6 * n + DVec3::new(0.0, 0.0, 5.0e5); // a vertical part does not count
        let p = layout.pressures(&[push, DVec3::ZERO]);
        assert_eq!(p.len(), 4);
        assert!((p[0] - 3.0e6 / area).abs() < 1e-6, "{}", p[0]);
        assert_eq!(&p[1..], &[0.0, 0.0, 0.0]);
        // A pull is negative; an unknown panel has no area and no normal.
        assert!(layout.pressures(&[3.0e6 * n])[0] < 0.0);
        assert_eq!(layout.area(99), 0.0);
        assert_eq!(layout.outward_normal(99), DVec3::ZERO);
    }

    #[test]
    fn several_legs_name_their_columns_with_the_leg() {
        let axes = [DVec3::ZERO, DVec3::new(20.0, 0.0, 0.0)];
        // 1.5 m tall: both caps lie inside the two 1 m rows.
        let a = cylinder(1.0, 1.5, 8, axes[0]);
        let b = cylinder(1.0, 1.5, 8, axes[1]);
        let mut vertices = a.vertices.clone();
        vertices.extend_from_slice(&b.vertices);
        let base = a.vertices.len() as u32;
        let mut triangles = a.triangles.clone();
        triangles.extend(b.triangles.iter().map(|t| t.map(|v| v + base)));
        let mesh = TriMesh::new(vertices, triangles).unwrap();
        let legs = nearest_leg(&mesh, &axes);
        assert_eq!(legs.iter().filter(|&&l| l == 1).count(), b.triangles.len());
        let p = panels(1.0, 2, 0.0, PI);
        let layout = PanelLayout::new(&p, &axes, &mesh, &legs);
        assert_eq!(
            layout.column_names(),
            [
                "p_l0_r0_c0_Pa",
                "p_l0_r0_c1_Pa",
                "p_l0_r1_c0_Pa",
                "p_l0_r1_c1_Pa",
                "p_l1_r0_c0_Pa",
                "p_l1_r0_c1_Pa",
                "p_l1_r1_c0_Pa",
                "p_l1_r1_c1_Pa",
            ]
        );
        // Each leg's panels hold that leg's surface only, and the point (21, 0.5, 1.2) is
        // on leg 1, row 1, column 0 about leg 1's axis.
        for leg in 0..2 {
            let sum: f64 = (0..4).map(|i| layout.area(leg * 4 + i)).sum();
            assert!((sum - a.area()).abs() < 1e-12 * sum);
        }
        assert_eq!(layout.panel_of(1, DVec3::new(21.0, 0.5, 1.2)), Some(6));
        let one = single_leg(&p, &a);
        assert_eq!(
            one.column_names(),
            ["p_r0_c0_Pa", "p_r0_c1_Pa", "p_r1_c0_Pa", "p_r1_c1_Pa"]
        );
    }

    #[test]
    fn bad_panel_parameters_give_no_panels_rather_than_a_panic() {
        let mesh = cylinder(1.0, 2.0, 8, DVec3::ZERO);
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let layout = single_leg(&panels(h, 3, 0.0, 1.0), &mesh);
            assert_eq!(layout.count(), 0);
            assert_eq!(layout.panel_of(0, DVec3::new(1.0, 0.0, 0.5)), None);
            assert!(layout.pressures(&[DVec3::X]).is_empty());
            assert!(pressure_area_curve(&layout, &[vec![DVec3::X]]).is_empty());
        }
        let huge = single_leg(&panels(1e-9, u32::MAX, 0.0, 1e-3), &mesh);
        assert!(huge.count() <= MAX_PANELS);
        // Short leg lists cover only the triangles they name.
        let layout = PanelLayout::new(&panels(1.0, 2, 0.0, 1.0), &[DVec3::ZERO], &mesh, &[0]);
        let total: f64 = (0..layout.count() as u32).map(|i| layout.area(i)).sum();
        assert!((total - mesh.triangle_area(0)).abs() < 1e-12);
    }

    #[test]
    fn window_shapes_are_square_ish_and_widen_along_the_row_first() {
        assert_eq!(window_shape(1, 8, 4), Some((1, 1)));
        assert_eq!(window_shape(2, 8, 4), Some((2, 1)));
        assert_eq!(window_shape(4, 8, 4), Some((2, 2)));
        assert_eq!(window_shape(8, 8, 4), Some((4, 2)));
        assert_eq!(window_shape(16, 8, 4), Some((4, 4)));
        assert_eq!(window_shape(32, 8, 4), Some((8, 4)));
        assert_eq!(window_shape(4, 8, 1), Some((4, 1))); // one row: widen only
        assert_eq!(window_shape(4, 1, 8), Some((1, 4))); // one column: stack only
        assert_eq!(window_shape(64, 8, 4), None);
    }

    #[test]
    fn one_loaded_panel_gives_a_curve_falling_as_one_over_area() {
        // 16 facets, 8 columns, 4 rows clear of the caps: every panel has the same area A.
        let mesh = cylinder(2.0, 6.0, 16, DVec3::new(0.0, 0.0, -1.0));
        let layout = single_leg(&panels(1.0, 4, 0.0, PI / 4.0), &mesh);
        let a = layout.area(0);
        let loaded = layout.index(0, 2, 7).unwrap();
        let f = 4.0e5;
        let mut forces = vec![DVec3::ZERO; layout.count()];
        forces[loaded as usize] = -f * layout.outward_normal(loaded);
        // A second, smaller time sample must not win.
        let quiet: Vec<DVec3> = forces.iter().map(|&v| v * 0.5).collect();
        let curve = pressure_area_curve(&layout, &[quiet, forces]);
        let expected_k = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0];
        assert_eq!(curve.len(), expected_k.len(), "{curve:?}");
        for ((area, p), k) in curve.iter().zip(expected_k) {
            assert!((area - k * a).abs() < 1e-9 * a, "k {k}: area {area}");
            assert!(
                (p - f / (k * a)).abs() < 1e-9 * p,
                "k {k}: {p} vs {}",
                f / (k * a)
            );
        }
        // Two loaded neighbours in a row: the 2-panel window holds both, at the same pressure
        // as each panel alone; windows wrap around the circumference (columns 7 and 0).
        let mut forces = vec![DVec3::ZERO; layout.count()];
        for c in [7, 0] {
            let i = layout.index(0, 1, c).unwrap();
            forces[i as usize] = -f * layout.outward_normal(i);
        }
        let curve = pressure_area_curve(&layout, &[forces]);
        assert!((curve[0].1 - f / a).abs() < 1e-9 * curve[0].1);
        assert!((curve[1].1 - f / a).abs() < 1e-9 * curve[1].1);
        assert!((curve[2].1 - f / (2.0 * a)).abs() < 1e-9 * curve[2].1);
        assert!(pressure_area_curve(&layout, &[]).is_empty());
    }
}
