//! Structure meshes (SPEC §1.2): closed surfaces of revolution for the vertical cylinder and
//! the three ice-breaking cones.
//!
//! Cone geometry (z = 0 is the still water level; `position` is the centre of the shaft at its
//! lowest point; the axis is vertical through `position.x, position.y`; rw = waterline
//! diameter/2, rs = shaft diameter/2, α = cone angle from the horizontal):
//!
//! - **Upward** (narrows upward): the conical face r(z) = rw − z/tan α runs from its bottom
//!   z_b = z_top − cone_height up to z_top = (rw − rs)·tan α, where it meets the neck
//!   (r = rs), which rises `shaft_height` and is capped. Below z_b a flat annulus steps in to
//!   rs and the shaft runs down to `position.z`. If `position.z` is above z_b the cone is cut
//!   at `position.z` and capped there. Requires z_b ≤ 0 (the cone reaches the waterline).
//! - **Downward** (narrows downward; the mirror image of Upward about z = 0): the conical face
//!   r(z) = rw + z/tan α runs from its narrow end z_n = −(rw − rs)·tan α (r = rs, on the shaft
//!   coming up from `position.z`) up to its wide end z_w = z_n + cone_height. On the wide end a
//!   flat annulus steps in to rs and the neck rises `shaft_height` and is capped (with no neck
//!   the wide end is capped directly). If `position.z` is above z_n the cone is cut there.
//!   Requires z_w ≥ 0 (the cone reaches the waterline).
//! - **UpwardDownward**: widest (rw) at z = 0; above, r(z) = rw − z/tan α, below,
//!   r(z) = rw + z/tan α, each part ending at |z| = min(cone_height, (rw − rs)·tan α), i.e.
//!   where it reaches the shaft diameter or its cone height, whichever comes first. An annulus
//!   steps in to rs where a part ends wider than the shaft; the neck rises `shaft_height` above
//!   the upper part and the shaft runs down from the lower part to `position.z` (cut as above).
//!
//! Every cone also has a ring of vertices at z = 0 so the waterline diameter is represented
//! exactly, and every cone requires `position.z ≤ 0` (its waterline must exist).

use crate::model::mesh::{MeshError, TriMesh};
use crate::scenario::model::{ConeDirection, Part, Shape, Structure};
use glam::DVec3;

/// Most vertices a surface of revolution may have; guards memory against absurd segment counts.
const MAX_REVOLVE_VERTICES: usize = 50_000_000;

/// Builds a closed surface of revolution about the vertical axis through `center`.
///
/// `profile` holds (radius [m], z [m] relative to `center`) points ordered bottom to top
/// (counter-clockwise around the solid in the r–z half-plane, so the normals come out
/// outward). Each point with radius > 0 becomes a ring of `segments` vertices, the first at
/// angle 0 (the +x direction); an end point with radius 0 becomes a single apex; an end with
/// radius > 0 is closed by a flat cap (a fan around a centre vertex). The result is
/// watertight with outward normals.
///
/// Errors: fewer than 3 segments or 2 points, non-finite or negative radii, a zero radius
/// anywhere but at an end, repeated consecutive points, or a profile wound the wrong way.
pub fn revolve(profile: &[(f64, f64)], segments: u32, center: DVec3) -> Result<TriMesh, MeshError> {
    let bad = |why: String| Err(MeshError::InvalidGeometry(why));
    if segments < 3 {
        return bad(format!(
            "a surface of revolution needs at least 3 segments, got {segments}"
        ));
    }
    if profile.len() < 2 {
        return bad(format!(
            "a profile needs at least 2 points, got {}",
            profile.len()
        ));
    }
    if !center.is_finite() {
        return bad(format!("the axis point {center} is not finite"));
    }
    let last = profile.len() - 1;
    for (i, &(r, z)) in profile.iter().enumerate() {
        if !(r.is_finite() && z.is_finite()) {
            return bad(format!("profile point {i} ({r}, {z}) is not finite"));
        }
        if r < 0.0 {
            return bad(format!("profile point {i} has a negative radius {r} m"));
        }
        // A zero radius inside the profile would pinch the surface into a non-manifold point.
        if r == 0.0 && i != 0 && i != last {
            return bad(format!(
                "profile point {i} has radius 0 but is not an end point"
            ));
        }
        if i > 0 && profile[i - 1] == (r, z) {
            return bad(format!("profile points {} and {i} coincide", i - 1));
        }
    }
    if profile.iter().all(|&(r, _)| r == 0.0) {
        return bad("a profile needs a point with radius > 0".to_string());
    }
    let n = segments as usize;
    if n.saturating_mul(profile.len() + 2) > MAX_REVOLVE_VERTICES {
        return bad(format!(
            "{segments} segments × {} profile points is too many vertices",
            profile.len()
        ));
    }

    // Angles as i/n of a turn, so vertex 0 lies exactly on +x.
    let (sin, cos): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|j| (std::f64::consts::TAU * j as f64 / n as f64).sin_cos())
        .unzip();
    let mut vertices = Vec::new();
    let mut start = Vec::with_capacity(profile.len());
    for &(r, z) in profile {
        start.push(vertices.len() as u32);
        if r == 0.0 {
            vertices.push(center + DVec3::new(0.0, 0.0, z));
        } else {
            for j in 0..n {
                vertices.push(center + DVec3::new(r * cos[j], r * sin[j], z));
            }
        }
    }
    let apex = |i: usize| profile[i].0 == 0.0;
    let v = |i: usize, j: usize| {
        if apex(i) {
            start[i]
        } else {
            start[i] + (j % n) as u32
        }
    };

    let mut triangles = Vec::new();
    for i in 0..last {
        for j in 0..n {
            // Quad a(i,j) b(i,j+1) c(i+1,j+1) d(i+1,j): (b−a)×(d−a) = tangent_θ × profile
            // tangent points away from the axis for a bottom-to-top profile.
            let (a, b, c, d) = (v(i, j), v(i, j + 1), v(i + 1, j + 1), v(i + 1, j));
            if apex(i) {
                triangles.push([a, c, d]);
            } else if apex(i + 1) {
                triangles.push([a, b, c]);
            } else {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
    }
    if !apex(0) {
        let c0 = vertices.len() as u32;
        vertices.push(center + DVec3::new(0.0, 0.0, profile[0].1));
        for j in 0..n {
            triangles.push([c0, v(0, j + 1), v(0, j)]);
        }
    }
    if !apex(last) {
        let ct = vertices.len() as u32;
        vertices.push(center + DVec3::new(0.0, 0.0, profile[last].1));
        for j in 0..n {
            triangles.push([ct, v(last, j), v(last, j + 1)]);
        }
    }
    let mesh = TriMesh::new(vertices, triangles)?;
    let outward = mesh.volume() > 0.0;
    if !outward {
        return bad(
            "the profile must run bottom to top with the solid on the axis side".to_string(),
        );
    }
    Ok(mesh)
}

/// Builds the mesh of a validated structure (see the module docs for the cone geometry).
///
/// Errors on inconsistent dimensions: non-positive sizes, a shaft not narrower than the
/// waterline diameter, an angle outside (0, 90°), a cone too short to reach the waterline, or
/// a cone whose reference point lies above the waterline.
pub fn structure_mesh(s: &Structure) -> Result<TriMesh, MeshError> {
    structure_mesh_with_legs(s).map(|(mesh, _)| mesh)
}

/// The structure's mesh and the leg (index into `s.legs`) of each of its vertices. Several
/// legs make one mesh holding every leg's surface, vertex indices offset per leg.
pub fn structure_mesh_with_legs(s: &Structure) -> Result<(TriMesh, Vec<u32>), MeshError> {
    if let Shape::Composite { parts } = &s.shape {
        let meshes = parts.iter().map(part_mesh).collect::<Result<Vec<_>, _>>()?;
        return joined(meshes);
    }
    let offsets: Vec<DVec3> = if s.legs.is_empty() {
        vec![DVec3::ZERO]
    } else {
        s.legs.clone()
    };
    // A mesh file is read once, whatever the number of legs.
    let mut file = match &s.shape {
        Shape::Mesh { path, .. } => Some(read_file(path)?),
        _ => None,
    };
    let mut leg = |p: DVec3, last: bool| match &s.shape {
        Shape::Mesh {
            path,
            scale,
            rotation,
            translation,
        } => {
            // The last leg takes the mesh as read and places it in place: one leg, one copy.
            let read = if last { file.take() } else { file.clone() };
            let read =
                read.ok_or_else(|| MeshError::Import(format!("{} was not read", path.display())))?;
            placed(read, path, *scale, *rotation, *translation + p)
        }
        _ => leg_mesh(s, p),
    };
    if offsets.len() == 1 {
        let mesh = leg(s.position + offsets[0], true)?;
        let legs = vec![0; mesh.vertices.len()];
        return Ok((mesh, legs));
    }
    let (mut vertices, mut triangles, mut legs) = (Vec::new(), Vec::new(), Vec::new());
    for (k, offset) in offsets.iter().enumerate() {
        let leg = leg(s.position + *offset, k + 1 == offsets.len())?;
        let base = vertices.len() as u32;
        vertices.extend_from_slice(&leg.vertices);
        legs.extend(std::iter::repeat_n(k as u32, leg.vertices.len()));
        triangles.extend(leg.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    Ok((TriMesh::new(vertices, triangles)?, legs))
}

/// What a structure's mesh will hold, counted before it is built or its file read
/// ([`mesh_count`]), for the memory estimate ([`crate::model::memory::mesh_bytes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshCount {
    /// Triangles of the whole structure, every leg and part [-].
    pub triangles: f64,
    /// Its vertices, an upper bound where a file does not list them (STL) [-].
    pub vertices: f64,
    /// Where most of the triangles come from, for messages: the mesh file with its format
    /// and how they were counted, or the built shape.
    pub source: String,
}

/// Counts the triangles and vertices of a structure's mesh without building it: a mesh
/// file by [`crate::assemble::mesh_io::mesh_size`] (its header, or one pass over its statements), a
/// built shape from its profile and segments; times the legs, summed over a composite's
/// parts. A built shape whose dimensions cannot be built counts no triangles: building it
/// reports why.
///
/// Errors: a mesh file that cannot be opened, or whose extension names no format.
pub fn mesh_count(s: &Structure) -> Result<MeshCount, MeshError> {
    if let Shape::Composite { parts } = &s.shape {
        let mut total = MeshCount {
            triangles: 0.0,
            vertices: 0.0,
            source: String::new(),
        };
        let mut largest = -1.0;
        for part in parts {
            let (t, v, source) = shape_count(&part.shape, part.segments, part.position.z)?;
            if t > largest {
                largest = t;
                total.source = format!("part {:?}: {source}", part.name);
            }
            total.triangles += t;
            total.vertices += v;
        }
        return Ok(total);
    }
    let legs = s.legs.len().max(1) as f64;
    let (t, v, source) = shape_count(&s.shape, s.segments, s.position.z)?;
    Ok(MeshCount {
        triangles: legs * t,
        vertices: legs * v,
        source: if legs > 1.0 {
            format!("{source} on {legs} legs")
        } else {
            source
        },
    })
}

/// Triangles and vertices of one shape (one leg), and where they come from.
fn shape_count(
    shape: &Shape,
    segments: u32,
    bottom_z: f64,
) -> Result<(f64, f64, String), MeshError> {
    let built = |profile: &[(f64, f64)]| {
        let (t, v) = revolve_counts(profile, segments);
        Ok((
            t,
            v,
            format!("the structure built of {segments} segments around"),
        ))
    };
    match shape {
        Shape::Cylinder { radius, height } => built(&[(*radius, 0.0), (*radius, *height)]),
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            cone_height,
            shaft_diameter,
            shaft_height,
        } => {
            let profile = cone_profile(
                *direction,
                *waterline_diameter,
                *angle,
                *cone_height,
                *shaft_diameter,
                *shaft_height,
                bottom_z,
            )
            .unwrap_or_default();
            built(&profile)
        }
        Shape::Mesh { path, .. } => {
            let size = crate::assemble::mesh_io::mesh_size(path)
                .map_err(|e| MeshError::Import(e.to_string()))?;
            Ok((
                size.triangles as f64,
                size.vertices as f64,
                format!("{} ({}, {})", path.display(), size.format, size.how()),
            ))
        }
        // A composite's parts are counted one by one ([`mesh_count`]); one inside a part
        // is refused by the validator.
        Shape::Composite { .. } => Ok((0.0, 0.0, String::new())),
    }
}

/// Triangles and vertices [`revolve`] makes of `profile` with `segments` [-]: a ring of
/// `segments` vertices a point (one apex where the radius is 0), `segments` triangles
/// between a ring and an apex and twice that between two rings, and a capped end's fan.
fn revolve_counts(profile: &[(f64, f64)], segments: u32) -> (f64, f64) {
    if profile.len() < 2 {
        // Refused by `revolve`.
        return (0.0, 0.0);
    }
    let n = f64::from(segments);
    let apex = |i: usize| profile.get(i).is_some_and(|&(r, _)| r == 0.0);
    let mut vertices: f64 = (0..profile.len())
        .map(|i| if apex(i) { 1.0 } else { n })
        .sum();
    let mut triangles: f64 = (1..profile.len())
        .map(|i| if apex(i - 1) || apex(i) { n } else { 2.0 * n })
        .sum();
    for end in [0, profile.len() - 1] {
        if !apex(end) {
            vertices += 1.0;
            triangles += n;
        }
    }
    (triangles, vertices)
}

/// The mesh of a mesh file as read (not yet placed).
fn read_file(path: &std::path::Path) -> Result<TriMesh, MeshError> {
    crate::assemble::mesh_io::read_mesh(path)
        .map(|imported| imported.mesh)
        .map_err(|e| MeshError::Import(e.to_string()))
}

/// A mesh read from `path` placed by scale, rotation and translation (in place), an error
/// naming the file.
fn placed(
    mesh: TriMesh,
    path: &std::path::Path,
    scale: f64,
    rotation: DVec3,
    translation: DVec3,
) -> Result<TriMesh, MeshError> {
    crate::assemble::mesh_io::transform_owned(mesh, scale, rotation, translation).map_err(|cause| {
        MeshError::Import(
            crate::assemble::mesh_io::MeshIoError::Mesh {
                file: path.display().to_string(),
                cause,
            }
            .to_string(),
        )
    })
}

/// Several meshes as one, and the index of the mesh each vertex came from.
fn joined(mut meshes: Vec<TriMesh>) -> Result<(TriMesh, Vec<u32>), MeshError> {
    if meshes.len() == 1 {
        if let Some(one) = meshes.pop() {
            let owner = vec![0; one.vertices.len()];
            return Ok((one, owner));
        }
    }
    let (mut vertices, mut triangles, mut owner) = (Vec::new(), Vec::new(), Vec::new());
    for (k, m) in meshes.iter().enumerate() {
        let base = vertices.len() as u32;
        vertices.extend_from_slice(&m.vertices);
        owner.extend(std::iter::repeat_n(k as u32, m.vertices.len()));
        triangles.extend(m.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    Ok((TriMesh::new(vertices, triangles)?, owner))
}

/// The mesh of one part of a composite structure: its shape built on its position, then
/// turned about it (no turn leaves the built mesh's bits as they are).
pub fn part_mesh(part: &Part) -> Result<TriMesh, MeshError> {
    let single = Structure {
        position: part.position,
        shape: part.shape.clone(),
        segments: part.segments,
        friction: 0.0,
        legs: vec![DVec3::ZERO],
        dynamics: crate::scenario::Dynamics::Fixed,
        panels: None,
    };
    let mesh = leg_mesh(&single, part.position)?;
    if part.rotation == DVec3::ZERO {
        return Ok(mesh);
    }
    let centred = TriMesh::new(
        mesh.vertices.iter().map(|v| *v - part.position).collect(),
        mesh.triangles.clone(),
    )?;
    crate::assemble::mesh_io::transform(&centred, 1.0, part.rotation, part.position)
}

/// How two parts of a composite structure meet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overlap {
    /// A vertex of one lies inside the other's closed surface: the parts intersect.
    Intersect,
    /// Their bounding boxes overlap and one is an open surface, whose inside is unknown.
    BoxesOverlap,
}

/// Whether two part meshes intersect (see [`Overlap`]); `None` when they are apart.
pub fn parts_overlap(a: &TriMesh, b: &TriMesh) -> Option<Overlap> {
    let ((alo, ahi), (blo, bhi)) = (a.bounds(), b.bounds());
    if alo.cmpgt(bhi).any() || blo.cmpgt(ahi).any() {
        return None;
    }
    let inside = |m: &TriMesh, other: &TriMesh| {
        let test = crate::model::mesh::InsideTest::new(other);
        m.vertices.iter().any(|&v| test.contains(v))
    };
    if a.is_watertight() && b.is_watertight() {
        (inside(a, b) || inside(b, a)).then_some(Overlap::Intersect)
    } else {
        Some(Overlap::BoxesOverlap)
    }
}

/// The mesh of one leg standing on `p` [m].
fn leg_mesh(s: &Structure, p: DVec3) -> Result<TriMesh, MeshError> {
    if !p.is_finite() {
        return Err(MeshError::InvalidGeometry(format!(
            "structure position {p} is not finite"
        )));
    }
    match &s.shape {
        Shape::Cylinder { radius, height } => {
            positive("cylinder radius", *radius)?;
            positive("cylinder height", *height)?;
            revolve(&[(*radius, 0.0), (*radius, *height)], s.segments, p)
        }
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            cone_height,
            shaft_diameter,
            shaft_height,
        } => {
            let profile = cone_profile(
                *direction,
                *waterline_diameter,
                *angle,
                *cone_height,
                *shaft_diameter,
                *shaft_height,
                p.z,
            )?;
            // Profile z values are absolute elevations, so the axis point sits at z = 0.
            revolve(&profile, s.segments, DVec3::new(p.x, p.y, 0.0))
        }
        Shape::Mesh {
            path,
            scale,
            rotation,
            translation,
        } => {
            // The file's coordinates are placed by scale, rotation and translation, then
            // moved to the leg's position.
            placed(read_file(path)?, path, *scale, *rotation, *translation + p)
        }
        Shape::Composite { parts } => {
            let meshes = parts.iter().map(part_mesh).collect::<Result<Vec<_>, _>>()?;
            Ok(joined(meshes)?.0)
        }
    }
}

fn positive(name: &str, value: f64) -> Result<(), MeshError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MeshError::InvalidGeometry(format!(
            "{name} = {value} must be > 0 [m]"
        )))
    }
}

/// The (radius, absolute z) profile of a cone structure, bottom to top, cut at `bottom_z`.
fn cone_profile(
    direction: ConeDirection,
    waterline_diameter: f64,
    angle: f64,
    cone_height: f64,
    shaft_diameter: f64,
    shaft_height: f64,
    bottom_z: f64,
) -> Result<Vec<(f64, f64)>, MeshError> {
    let bad = |why: String| Err(MeshError::InvalidGeometry(why));
    positive("cone waterline_diameter", waterline_diameter)?;
    positive("cone cone_height", cone_height)?;
    positive("cone shaft_diameter", shaft_diameter)?;
    if !(shaft_height.is_finite() && shaft_height >= 0.0) {
        return bad(format!(
            "cone shaft_height = {shaft_height} must be ≥ 0 [m]"
        ));
    }
    if !(angle.is_finite() && angle > 0.0 && angle < std::f64::consts::FRAC_PI_2) {
        return bad(format!(
            "cone angle = {} must lie strictly between 0 and 90 [deg]",
            angle.to_degrees()
        ));
    }
    if shaft_diameter >= waterline_diameter {
        return bad(format!(
            "cone shaft_diameter = {shaft_diameter} must be smaller than waterline_diameter = {waterline_diameter} [m]"
        ));
    }
    if bottom_z > 0.0 {
        return bad(format!(
            "cone structure position z = {bottom_z} must be ≤ 0 [m]: the cone's lowest point must lie at or below the waterline"
        ));
    }
    let (rw, rs, tan) = (waterline_diameter / 2.0, shaft_diameter / 2.0, angle.tan());
    // Height over which the face runs from the waterline radius to the shaft radius.
    let run = (rw - rs) * tan;
    let mut pts: Vec<(f64, f64)> = Vec::new();
    match direction {
        ConeDirection::Upward => {
            let z_top = run;
            let z_b = z_top - cone_height;
            if z_b > 0.0 {
                return bad(format!(
                    "upward cone: cone_height = {cone_height} m is too short to reach the waterline; these diameters and angle need at least {run} m"
                ));
            }
            // SPEC §1.2 cone: r(z) = rw − z/tan α.
            let r_b = rw - z_b / tan;
            pts.push((rs, bottom_z.min(z_b)));
            pts.push((rs, z_b));
            pts.push((r_b, z_b));
            pts.push((rw, 0.0));
            pts.push((rs, z_top));
            pts.push((rs, z_top + shaft_height));
        }
        ConeDirection::Downward => {
            let z_n = -run;
            let z_w = z_n + cone_height;
            if z_w < 0.0 {
                return bad(format!(
                    "downward cone: cone_height = {cone_height} m is too short to reach the waterline; these diameters and angle need at least {run} m"
                ));
            }
            // Mirror of the upward cone: r(z) = rw + z/tan α.
            let r_w = rw + z_w / tan;
            pts.push((rs, bottom_z.min(z_n)));
            pts.push((rs, z_n));
            pts.push((rw, 0.0));
            pts.push((r_w, z_w));
            if shaft_height > 0.0 {
                pts.push((rs, z_w));
                pts.push((rs, z_w + shaft_height));
            }
        }
        ConeDirection::UpwardDownward => {
            // Each part stops at the shaft radius or its cone height, whichever comes first;
            // the end radius is set exactly to rs in the first case so no sliver annulus appears.
            let (h, r_end) = if cone_height >= run {
                (run, rs)
            } else {
                (cone_height, rw - cone_height / tan)
            };
            pts.push((rs, bottom_z.min(-h)));
            pts.push((rs, -h));
            pts.push((r_end, -h));
            pts.push((rw, 0.0));
            pts.push((r_end, h));
            if shaft_height > 0.0 {
                pts.push((rs, h));
                pts.push((rs, h + shaft_height));
            }
        }
    }
    let pts = clip_below(&dedup(pts), bottom_z);
    Ok(dedup(pts))
}

/// Drops consecutive repeated points (zero-length segments of the profile).
fn dedup(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.dedup();
    pts
}

/// Cuts a bottom-to-top profile (z non-decreasing) at height `zc`: points below it are
/// removed and the profile starts where it crosses `zc`.
fn clip_below(pts: &[(f64, f64)], zc: f64) -> Vec<(f64, f64)> {
    let Some(k) = pts.iter().position(|&(_, z)| z > zc) else {
        return pts.to_vec();
    };
    if k == 0 {
        return pts.to_vec();
    }
    let ((r0, z0), (r1, z1)) = (pts[k - 1], pts[k]);
    let first = if z0 == zc {
        (r0, z0)
    } else {
        (r0 + (r1 - r0) * (zc - z0) / (z1 - z0), zc)
    };
    std::iter::once(first)
        .chain(pts[k..].iter().copied())
        .collect()
}

#[cfg(test)]
mod tests {
    // Rule: structure meshes are watertight, outward, and their vertices, volumes and bounds
    // match the closed-form polygonal geometry of the cylinder and of each cone direction.
    use super::*;
    use std::f64::consts::{FRAC_PI_4, PI, TAU};

    /// Volume of the revolved polygonal solid of a monotone profile: a stack of regular
    /// n-gon frusta, each (n/2)·sin(2π/n)·Δz/3·(r1² + r1·r2 + r2²).
    fn polygon_solid_volume(profile: &[(f64, f64)], n: u32) -> f64 {
        let k = n as f64 / 2.0 * (TAU / n as f64).sin();
        profile
            .windows(2)
            .map(|w| {
                let ((r1, z1), (r2, z2)) = (w[0], w[1]);
                k * (z2 - z1) / 3.0 * (r1 * r1 + r1 * r2 + r2 * r2)
            })
            .sum()
    }

    fn cylinder(position: DVec3, radius: f64, height: f64, segments: u32) -> Structure {
        Structure {
            position,
            shape: Shape::Cylinder { radius, height },
            segments,
            friction: 0.1,
            legs: vec![DVec3::ZERO],
            dynamics: crate::scenario::Dynamics::Fixed,
            panels: None,
        }
    }

    fn cone(direction: ConeDirection, z0: f64, cone_height: f64, shaft_height: f64) -> Structure {
        Structure {
            position: DVec3::new(3.0, -2.0, z0),
            shape: Shape::Cone {
                direction,
                waterline_diameter: 8.0,
                angle: FRAC_PI_4 + 0.1,
                cone_height,
                shaft_diameter: 3.0,
                shaft_height,
            },
            segments: 24,
            friction: 0.1,
            legs: vec![DVec3::ZERO],
            dynamics: crate::scenario::Dynamics::Fixed,
            panels: None,
        }
    }

    #[test]
    fn the_count_before_building_is_the_built_mesh() {
        // Built shapes: the count of the profile is what `revolve` makes, on every leg.
        let mut shapes = vec![cylinder(DVec3::new(1.0, 2.0, -3.0), 0.5, 5.0, 48)];
        shapes.push(cone(ConeDirection::Upward, -10.0, 5.0, 2.0));
        shapes.push(cone(ConeDirection::Upward, -0.5, 5.0, 0.0));
        shapes.push(cone(ConeDirection::Downward, -12.0, 5.0, 2.0));
        shapes.push(cone(ConeDirection::UpwardDownward, -9.0, 1.0, 2.0));
        shapes.push(cone(ConeDirection::UpwardDownward, -9.0, 10.0, 0.0));
        for mut s in shapes {
            s.legs = vec![
                DVec3::ZERO,
                DVec3::new(20.0, 0.0, 0.0),
                DVec3::new(0.0, 20.0, 0.0),
            ];
            let m = structure_mesh(&s).expect("built");
            let n = mesh_count(&s).expect("counted");
            assert_eq!(
                (n.triangles, n.vertices),
                (m.triangles.len() as f64, m.vertices.len() as f64),
                "{:?}",
                s.shape
            );
            assert!(n.source.ends_with(" on 3 legs"), "{}", n.source);
        }
    }

    #[test]
    fn a_mesh_file_is_read_once_for_all_its_legs() {
        use crate::assemble::mesh_io::load_shape;
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/cylinder_r0.6_h5.stl");
        let (scale, rotation, translation) = (2.0, DVec3::new(0.1, 0.2, 0.3), DVec3::Z);
        let s = Structure {
            shape: Shape::Mesh {
                path: path.clone(),
                scale,
                rotation,
                translation,
            },
            legs: vec![
                DVec3::ZERO,
                DVec3::new(10.0, 0.0, 0.0),
                DVec3::new(0.0, -10.0, 0.0),
            ],
            ..cylinder(DVec3::new(1.0, 2.0, -3.0), 1.0, 1.0, 8)
        };
        // What reading and placing the file once per leg gives, bit for bit.
        let (mut vertices, mut triangles, mut legs) = (Vec::new(), Vec::new(), Vec::new());
        for (k, o) in s.legs.iter().enumerate() {
            let leg = load_shape(&path, scale, rotation, translation + s.position + *o)
                .expect("read")
                .mesh;
            let base = vertices.len() as u32;
            vertices.extend_from_slice(&leg.vertices);
            legs.extend(std::iter::repeat_n(k as u32, leg.vertices.len()));
            triangles.extend(leg.triangles.iter().map(|t| t.map(|v| v + base)));
        }
        let want = (TriMesh::new(vertices, triangles).expect("valid"), legs);
        assert_eq!(structure_mesh_with_legs(&s).expect("built"), want);
        // The count: the file's facets (three corners each, an STL's bound), on 3 legs.
        let n = mesh_count(&s).expect("counted");
        let facets = want.0.triangles.len() as f64;
        assert_eq!((n.triangles, n.vertices), (facets, 3.0 * facets));
        assert_eq!(
            n.source,
            format!(
                "{} (ASCII STL, counted in the file) on 3 legs",
                path.display()
            )
        );
    }

    /// Normals point away from the axis on the sides and straight up/down on the caps.
    fn assert_outward(m: &TriMesh, axis: DVec3) {
        for t in 0..m.triangles.len() {
            let [a, b, c] = m.triangle_vertices(t);
            let centroid = (a + b + c) / 3.0;
            let radial = DVec3::new(centroid.x - axis.x, centroid.y - axis.y, 0.0);
            let n = m.normals[t];
            let horizontal = (a.z == b.z) && (b.z == c.z);
            if horizontal {
                assert!(
                    (n.z.abs() - 1.0).abs() < 1e-12,
                    "cap normal {n} not vertical"
                );
            } else {
                assert!(
                    n.dot(radial) > 0.0,
                    "side normal {n} of triangle {t} points to the axis"
                );
            }
        }
    }

    /// (radius, z) of the vertices lying on the angle-0 generator (y = axis.y, x > axis.x), in
    /// vertex order, which is profile order (rings are built bottom to top).
    fn generator(m: &TriMesh, axis: DVec3) -> Vec<(f64, f64)> {
        let g: Vec<(f64, f64)> = m
            .vertices
            .iter()
            .filter(|v| v.y == axis.y && v.x > axis.x)
            .map(|v| (v.x - axis.x, v.z))
            .collect();
        assert!(
            g.windows(2).all(|w| w[0].1 <= w[1].1),
            "generator not bottom to top: {g:?}"
        );
        g
    }

    /// Radius of the mesh's angle-0 generator at height z, interpolated along its edges.
    fn radius_at(g: &[(f64, f64)], z: f64) -> f64 {
        let w = g
            .windows(2)
            .find(|w| w[0].1 < z && z < w[1].1)
            .expect("z inside a band");
        let ((r0, z0), (r1, z1)) = (w[0], w[1]);
        r0 + (r1 - r0) * (z - z0) / (z1 - z0)
    }

    #[test]
    fn cylinder_is_a_closed_regular_prism() {
        let (r, h, n) = (2.5, 12.0, 16);
        let p = DVec3::new(1.0, -4.0, -8.0);
        let m = structure_mesh(&cylinder(p, r, h, n)).expect("valid cylinder");
        assert!(m.is_watertight());
        assert!(m.is_consistently_oriented());
        let exact = n as f64 / 2.0 * r * r * (TAU / n as f64).sin() * h;
        assert!(
            (m.volume() - exact).abs() <= 1e-9 * exact,
            "volume {} vs {exact}",
            m.volume()
        );
        // Side area of the prism plus two polygon caps.
        let side = n as f64 * 2.0 * r * (PI / n as f64).sin() * h;
        let cap = n as f64 / 2.0 * r * r * (TAU / n as f64).sin();
        assert!((m.area() - (side + 2.0 * cap)).abs() <= 1e-9 * side);
        assert_outward(&m, p);
        // n = 16 puts vertices on ±x and ±y, so the bounds are the full circle's.
        let (lo, hi) = m.bounds();
        assert!((lo - (p - DVec3::new(r, r, 0.0))).abs().max_element() < 1e-12);
        assert!((hi - (p + DVec3::new(r, r, h))).abs().max_element() < 1e-12);
        // Ring of n per end plus the two cap centres; 2n side + 2n cap triangles.
        assert_eq!(m.vertices.len(), 2 * n as usize + 2);
        assert_eq!(m.triangles.len(), 4 * n as usize);
    }

    #[test]
    fn revolve_volume_matches_frusta_and_apexes_close() {
        let profile = [(0.0, -1.0), (2.0, 0.0), (1.0, 3.0), (0.0, 4.0)];
        let m = revolve(&profile, 10, DVec3::ZERO).expect("valid profile");
        assert!(m.is_watertight() && m.is_consistently_oriented());
        let exact = polygon_solid_volume(&profile, 10);
        assert!((m.volume() - exact).abs() <= 1e-12 * exact);
        // Two apexes, two rings, no cap centres.
        assert_eq!(m.vertices.len(), 2 + 20);
    }

    #[test]
    fn revolve_rejects_bad_profiles() {
        let c = DVec3::ZERO;
        assert!(revolve(&[(1.0, 0.0), (1.0, 1.0)], 2, c).is_err());
        assert!(revolve(&[(1.0, 0.0)], 8, c).is_err());
        assert!(revolve(&[(1.0, 0.0), (0.0, 1.0), (1.0, 2.0)], 8, c).is_err());
        assert!(revolve(&[(1.0, 0.0), (1.0, 0.0), (1.0, 2.0)], 8, c).is_err());
        assert!(revolve(&[(-1.0, 0.0), (1.0, 2.0)], 8, c).is_err());
        assert!(revolve(&[(f64::NAN, 0.0), (1.0, 2.0)], 8, c).is_err());
        assert!(revolve(&[(0.0, 0.0), (0.0, 2.0)], 8, c).is_err());
        // Top to bottom would turn the normals inward.
        assert!(revolve(&[(1.0, 2.0), (1.0, 0.0)], 8, c).is_err());
    }

    #[test]
    fn upward_cone_follows_its_formula() {
        let s = cone(ConeDirection::Upward, -10.0, 5.0, 2.0);
        let Shape::Cone { angle, .. } = s.shape else {
            unreachable!()
        };
        let (rw, rs, tan) = (4.0, 1.5, angle.tan());
        let z_top = (rw - rs) * tan;
        let z_b = z_top - 5.0;
        let m = structure_mesh(&s).expect("valid cone");
        assert!(m.is_watertight() && m.is_consistently_oriented());
        assert_outward(&m, s.position);
        let g = generator(&m, s.position);
        // Vertices on the conical face sit on r = rw − z/tan α, and one ring is the waterline.
        let on_face: Vec<_> = g
            .iter()
            .filter(|&&(_, z)| z >= z_b && z <= z_top)
            .filter(|&&(r, _)| r > rs)
            .collect();
        assert!(on_face
            .iter()
            .any(|&&(r, z)| z == 0.0 && (r - rw).abs() < 1e-12));
        for &&(r, z) in &on_face {
            assert!(
                (r - (rw - z / tan)).abs() < 1e-12,
                "vertex ({r}, {z}) off the cone"
            );
        }
        for f in [0.05, 0.3, 0.5, 0.9] {
            let z = z_b + f * (z_top - z_b);
            assert!(
                (radius_at(&g, z) - (rw - z / tan)).abs() < 1e-12,
                "radius at z = {z}"
            );
        }
        // Shaft below and neck above have the shaft radius.
        assert!((radius_at(&g, -9.0) - rs).abs() < 1e-12);
        assert!((radius_at(&g, z_top + 1.0) - rs).abs() < 1e-12);
        let (lo, hi) = m.bounds();
        assert_eq!(lo.z, -10.0);
        assert!((hi.z - (z_top + 2.0)).abs() < 1e-12);
        let r_b = rw - z_b / tan;
        assert!((hi.x - (3.0 + r_b)).abs() < 1e-12);
        let profile = [
            (rs, -10.0),
            (rs, z_b),
            (r_b, z_b),
            (rw, 0.0),
            (rs, z_top),
            (rs, z_top + 2.0),
        ];
        let exact = polygon_solid_volume(&profile, 24);
        assert!((m.volume() - exact).abs() <= 1e-9 * exact);
    }

    #[test]
    fn upward_cone_is_cut_at_a_high_reference_point() {
        let s = cone(ConeDirection::Upward, -0.5, 5.0, 0.0);
        let Shape::Cone { angle, .. } = s.shape else {
            unreachable!()
        };
        let m = structure_mesh(&s).expect("valid cone");
        assert!(m.is_watertight());
        let g = generator(&m, s.position);
        assert_eq!(g[0].1, -0.5);
        assert!((g[0].0 - (4.0 + 0.5 / angle.tan())).abs() < 1e-12);
        // No neck: the top is capped at the shaft radius where the face ends.
        let (_, hi) = m.bounds();
        assert!((hi.z - 2.5 * angle.tan()).abs() < 1e-12);
    }

    #[test]
    fn downward_cone_is_the_mirror_image() {
        let s = cone(ConeDirection::Downward, -12.0, 5.0, 2.0);
        let Shape::Cone { angle, .. } = s.shape else {
            unreachable!()
        };
        let (rw, rs, tan) = (4.0, 1.5, angle.tan());
        let z_n = -(rw - rs) * tan;
        let z_w = z_n + 5.0;
        let m = structure_mesh(&s).expect("valid cone");
        assert!(m.is_watertight() && m.is_consistently_oriented());
        assert_outward(&m, s.position);
        let g = generator(&m, s.position);
        assert!(g.iter().any(|&(r, z)| z == 0.0 && (r - rw).abs() < 1e-12));
        for f in [0.05, 0.3, 0.5, 0.9] {
            let z = z_n + f * (z_w - z_n);
            assert!(
                (radius_at(&g, z) - (rw + z / tan)).abs() < 1e-12,
                "radius at z = {z}"
            );
        }
        assert!((radius_at(&g, z_w + 1.0) - rs).abs() < 1e-12);
        assert!((radius_at(&g, -11.0) - rs).abs() < 1e-12);
        let (lo, hi) = m.bounds();
        assert_eq!(lo.z, -12.0);
        assert!((hi.z - (z_w + 2.0)).abs() < 1e-12);
        let r_w = rw + z_w / tan;
        let profile = [
            (rs, -12.0),
            (rs, z_n),
            (rw, 0.0),
            (r_w, z_w),
            (rs, z_w),
            (rs, z_w + 2.0),
        ];
        let exact = polygon_solid_volume(&profile, 24);
        assert!((m.volume() - exact).abs() <= 1e-9 * exact);
    }

    #[test]
    fn upward_downward_cone_is_widest_at_the_waterline() {
        // Short parts (1 m) stop at their cone height, wider than the shaft.
        let s = cone(ConeDirection::UpwardDownward, -9.0, 1.0, 2.0);
        let Shape::Cone { angle, .. } = s.shape else {
            unreachable!()
        };
        let (rw, rs, tan) = (4.0, 1.5, angle.tan());
        let m = structure_mesh(&s).expect("valid cone");
        assert!(m.is_watertight() && m.is_consistently_oriented());
        assert_outward(&m, s.position);
        let g = generator(&m, s.position);
        assert!(g.iter().any(|&(r, z)| z == 0.0 && (r - rw).abs() < 1e-12));
        for z in [-0.8, -0.3, 0.2, 0.7] {
            assert!(
                (radius_at(&g, z) - (rw - z.abs() / tan)).abs() < 1e-12,
                "radius at z = {z}"
            );
        }
        let r_end = rw - 1.0 / tan;
        let profile = [
            (rs, -9.0),
            (rs, -1.0),
            (r_end, -1.0),
            (rw, 0.0),
            (r_end, 1.0),
            (rs, 1.0),
            (rs, 3.0),
        ];
        let exact = polygon_solid_volume(&profile, 24);
        assert!((m.volume() - exact).abs() <= 1e-9 * exact);
        assert!((m.bounds().1.x - (3.0 + rw)).abs() < 1e-12);

        // Long parts (10 m) stop where they reach the shaft diameter.
        let s = cone(ConeDirection::UpwardDownward, -9.0, 10.0, 0.0);
        let m = structure_mesh(&s).expect("valid cone");
        assert!(m.is_watertight());
        let run = (rw - rs) * tan;
        let (lo, hi) = m.bounds();
        assert_eq!(lo.z, -9.0);
        assert!((hi.z - run).abs() < 1e-12);
        let profile = [(rs, -9.0), (rs, -run), (rw, 0.0), (rs, run)];
        let exact = polygon_solid_volume(&profile, 24);
        assert!((m.volume() - exact).abs() <= 1e-9 * exact);
    }

    #[test]
    fn inconsistent_structures_are_errors() {
        let too_short = cone(ConeDirection::Upward, -5.0, 0.5, 2.0);
        assert!(matches!(
            structure_mesh(&too_short),
            Err(MeshError::InvalidGeometry(_))
        ));
        let too_short = cone(ConeDirection::Downward, -5.0, 0.5, 2.0);
        assert!(structure_mesh(&too_short).is_err());
        let above_water = cone(ConeDirection::Upward, 0.5, 5.0, 2.0);
        assert!(structure_mesh(&above_water).is_err());
        let mut wide_shaft = cone(ConeDirection::UpwardDownward, -5.0, 5.0, 2.0);
        if let Shape::Cone { shaft_diameter, .. } = &mut wide_shaft.shape {
            *shaft_diameter = 8.0;
        }
        assert!(structure_mesh(&wide_shaft).is_err());
        let mut steep = cone(ConeDirection::Upward, -5.0, 5.0, 2.0);
        if let Shape::Cone { angle, .. } = &mut steep.shape {
            *angle = PI / 2.0;
        }
        assert!(structure_mesh(&steep).is_err());
        assert!(structure_mesh(&cylinder(DVec3::ZERO, -1.0, 2.0, 8)).is_err());
        assert!(structure_mesh(&cylinder(DVec3::ZERO, 1.0, 2.0, 2)).is_err());
        assert!(structure_mesh(&cylinder(DVec3::new(f64::NAN, 0.0, 0.0), 1.0, 2.0, 8)).is_err());
    }
}
