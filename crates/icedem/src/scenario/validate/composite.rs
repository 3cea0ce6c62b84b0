//! Validation of a composite structure's `[[structure.parts]]`: each part's shape under its
//! own key path (`structure.parts[i].radius`), its name and its rotation.

use std::collections::HashSet;
use std::path::Path;

use glam::DVec3;

use super::{segments, shape, Checker};
use crate::scenario::model::{Part, Shape, DEFAULT_PART_ROTATION};
use crate::scenario::raw::RawPart;

/// Most parts a composite structure may have [-].
pub const MAX_PARTS: usize = 16;
/// Longest part name [characters].
pub const MAX_PART_NAME: usize = 40;

/// The parts of a composite, checked; `Shape::Composite` with every part that could be read
/// (the errors say what is wrong with the others).
pub(super) fn parts(c: &mut Checker<'_, '_>, raw: &[RawPart], base: &Path) -> Shape {
    if raw.is_empty() || raw.len() > MAX_PARTS {
        c.err_bare(
            "structure.parts",
            format!(
                "must hold 1 to {MAX_PARTS} parts ([[structure.parts]] tables; found {})",
                raw.len()
            ),
        );
    }
    let mut names = HashSet::new();
    let mut parts = Vec::with_capacity(raw.len());
    for (i, p) in raw.iter().enumerate() {
        let pre = format!("structure.parts[{i}]");
        let k = |x: &str| format!("{pre}.{x}");
        let (name, position, rotation, segs) = match p {
            RawPart::Cylinder {
                name,
                position,
                rotation_deg,
                segments,
                ..
            }
            | RawPart::Cone {
                name,
                position,
                rotation_deg,
                segments,
                ..
            } => (name, position, *rotation_deg, Some(segments)),
            RawPart::Mesh { name, position, .. } => (name, position, None, None),
        };
        let valid_name = !name.is_empty()
            && name.chars().count() <= MAX_PART_NAME
            && name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_');
        if !valid_name {
            c.err(
                &k("name"),
                format!(
                    "must be 1 to {MAX_PART_NAME} characters of letters, digits, '-' and '_' \
                     (it names the part's columns in ice_force_parts.csv)"
                ),
            );
        } else if !names.insert(name.clone()) {
            c.err(&k("name"), "must differ from the other parts' names");
        }
        let position = c.vec3(&k("position"), *position);
        for j in 0..3 {
            c.in_domain(&format!("{pre}.position[{j}]"), position[j]);
        }
        let rotation = match segs {
            Some(_) => {
                if rotation.is_none() {
                    c.defaults.insert(k("rotation_deg"), "[0, 0, 0]".into());
                }
                let r = c.vec3(
                    &k("rotation_deg"),
                    rotation.unwrap_or(DEFAULT_PART_ROTATION),
                );
                DVec3::new(r.x.to_radians(), r.y.to_radians(), r.z.to_radians())
            }
            None => DVec3::ZERO,
        };
        let segments = match segs {
            Some(n) => segments(c, &k("segments"), *n),
            None => super::DEFAULT_SEGMENTS,
        };
        let as_structure = p.as_structure();
        let shape = shape(c, &pre, &as_structure, position, base);
        parts.push(Part {
            name: name.clone(),
            position,
            rotation,
            shape,
            segments,
        });
    }
    Shape::Composite { parts }
}
