//! `study.csv`: one row per point, its inputs, status, the loads of its `summary.json`, and
//! beside them the closed-form loads of the design standards for that point's ice and
//! structure, with the ratios DEM / standard.

use super::folder::{self, Manifest, PointState, PointStatus};
use crate::scenario::{ConeDirection, Scenario, Shape};
use crate::standards::{croasdale, iso_crushing, korzhavin, ralston};
use crate::standards::{CroasdaleInput, IsoCrushingInput, KorzhavinInput, RalstonInput};
use std::path::Path;

/// Korzhavin shape factor m for a circular face [-] (as `icedem validate`).
pub const KORZHAVIN_M: f64 = 0.9;
/// Korzhavin contact factor k [-] (as `icedem validate`: full contact in continuous crushing).
pub const KORZHAVIN_K: f64 = 0.5;
/// Poisson's ratio of the ice for Croasdale's characteristic length [-].
pub const POISSON: f64 = 0.3;
/// Rubble porosity for Croasdale [-] (ISO 19906 A.8.2.4.4: about 0.3).
pub const RUBBLE_POROSITY: f64 = 0.3;
/// Rubble slope angle θ for Croasdale [°].
pub const RUBBLE_ANGLE_DEG: f64 = 45.0;
/// Rubble friction angle φ for Croasdale [°].
pub const RUBBLE_FRICTION_DEG: f64 = 45.0;

/// The closed-form horizontal loads for one point [N]; `None` where the method does not
/// apply (no level ice, or another structure).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Standards {
    /// ISO 19906 A.8.2.4.3 global crushing (vertical cylinder) [N].
    pub iso: Option<f64>,
    /// Korzhavin (vertical cylinder) [N].
    pub korzhavin: Option<f64>,
    /// Croasdale 2D, ISO 19906 A.8.2.4.4 (upward cone) [N].
    pub croasdale: Option<f64>,
    /// Ralston (upward cone) [N].
    pub ralston: Option<f64>,
}

impl Standards {
    /// Each method's name with its load, in table order.
    pub fn named(&self) -> [(&'static str, Option<f64>); 4] {
        [
            ("iso", self.iso),
            ("korzhavin", self.korzhavin),
            ("croasdale", self.croasdale),
            ("ralston", self.ralston),
        ]
    }
}

/// The standards' loads for scenario `s`: level ice of thickness h against a vertical
/// cylinder (ISO crushing with C_R = `cr` [Pa], Korzhavin with σc of the ice) or an upward
/// cone (Croasdale with the cone's rubble height, Ralston), as `icedem validate` derives
/// them.
pub fn standards(s: &Scenario, cr: f64) -> Standards {
    let Some(level) = &s.ice.level else {
        return Standards::default();
    };
    let h = level.thickness;
    match &s.structure.shape {
        Shape::Cylinder { radius, .. } => {
            let d = 2.0 * radius;
            Standards {
                iso: iso_crushing(&IsoCrushingInput { h, w: d, cr })
                    .ok()
                    .map(|b| b.total),
                korzhavin: korzhavin(&KorzhavinInput {
                    h,
                    d,
                    sigma_c: s.ice.compressive_strength,
                    m: KORZHAVIN_M,
                    k: KORZHAVIN_K,
                })
                .ok()
                .map(|b| b.total),
                ..Standards::default()
            }
        }
        Shape::Cone {
            direction: ConeDirection::Upward,
            waterline_diameter,
            angle,
            shaft_diameter,
            ..
        } => {
            let top_above_water = 0.5 * (waterline_diameter - shaft_diameter) * angle.tan();
            let cro = croasdale(&CroasdaleInput {
                h,
                d: *waterline_diameter,
                sigma_f: s.ice.flexural_strength,
                e: s.element.youngs_modulus,
                nu: POISSON,
                rho_w: s.water.density,
                rho_i: s.ice.density,
                alpha_deg: angle.to_degrees(),
                mu: s.structure.friction,
                mu_i: s.element.friction,
                h_r: top_above_water,
                porosity: RUBBLE_POROSITY,
                theta_deg: RUBBLE_ANGLE_DEG,
                phi_deg: RUBBLE_FRICTION_DEG,
                cohesion: 0.0,
                g: s.water.gravity,
            });
            let ral = ralston(&RalstonInput {
                h,
                d: *waterline_diameter,
                d_top: *shaft_diameter,
                sigma_f: s.ice.flexural_strength,
                rho_i: s.ice.density,
                alpha_deg: angle.to_degrees(),
                mu: s.structure.friction,
                h_ride: h,
                g: s.water.gravity,
            });
            Standards {
                croasdale: cro.ok().map(|b| b.total),
                ralston: ral.ok().map(|b| b.total),
                ..Standards::default()
            }
        }
        _ => Standards::default(),
    }
}

/// One row of the table.
#[derive(Debug, Clone)]
pub struct Row {
    /// The point's id.
    pub id: String,
    /// Each varied key's value, as TOML text.
    pub values: Vec<String>,
    /// The point's state.
    pub state: PointState,
    /// The standards' loads.
    pub standards: Standards,
}

impl Row {
    /// A number of the point's summary.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.state.summary.as_ref()?.get(key)?.as_f64()
    }

    /// |peak Fx| of a finished point [N].
    pub fn peak(&self) -> Option<f64> {
        (self.state.status == PointStatus::Finished)
            .then(|| self.get("peak_fx_N").map(f64::abs))
            .flatten()
    }

    /// |mean Fx| of a finished point [N].
    pub fn mean(&self) -> Option<f64> {
        (self.state.status == PointStatus::Finished)
            .then(|| self.get("mean_fx_N").map(f64::abs))
            .flatten()
    }
}

/// The summary figures of the table, with their column names (units in the suffix).
pub const SUMMARY_COLUMNS: [&str; 16] = [
    "particles",
    "steps",
    "duration_s",
    "wall_time_s",
    "peak_fx_N",
    "mean_fx_N",
    "std_fx_N",
    "peak_fy_N",
    "peak_fz_N",
    "mean_fz_N",
    "broken_bonds",
    "broken_tension",
    "broken_shear",
    "broken_compression",
    "broken_crushing",
    "particle_steps_per_s",
];

/// The rows of the study in `dir`, read from its folders and point scenarios.
pub fn rows(dir: &Path, manifest: &Manifest) -> Vec<Row> {
    manifest
        .points
        .iter()
        .map(|p| {
            let standards = crate::scenario::load(&folder::scenario_path(dir, &p.id))
                .map(|s| standards(&s, manifest.cr))
                .unwrap_or_default();
            Row {
                id: p.id.clone(),
                values: p.values.clone(),
                state: folder::point_state(dir, &p.id),
                standards,
            }
        })
        .collect()
}

/// A CSV field, quoted where it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn num(x: Option<f64>) -> String {
    x.filter(|x| x.is_finite())
        .map_or_else(String::new, |x| format!("{x}"))
}

/// The table's text: a header naming each column (units in the suffix), one line per row.
pub fn csv(keys: &[String], rows: &[Row]) -> String {
    let mut header: Vec<String> = vec!["id".into()];
    header.extend(keys.iter().cloned());
    header.extend(["status".into(), "diagnosis".into()]);
    header.extend(SUMMARY_COLUMNS.iter().map(|c| c.to_string()));
    for (name, _) in Standards::default().named() {
        header.push(format!("{name}_N"));
    }
    for (name, _) in Standards::default().named() {
        header.push(format!("peak_over_{name}"));
        header.push(format!("mean_over_{name}"));
    }
    let mut out = header
        .iter()
        .map(|h| field(h))
        .collect::<Vec<_>>()
        .join(",");
    out.push('\n');
    for r in rows {
        let mut line: Vec<String> = vec![field(&r.id)];
        line.extend(r.values.iter().map(|v| field(v)));
        line.push(r.state.status.word().to_string());
        line.push(field(r.state.diagnosis.as_deref().unwrap_or("")));
        line.extend(SUMMARY_COLUMNS.iter().map(|c| num(r.get(c))));
        let named = r.standards.named();
        line.extend(named.iter().map(|(_, v)| num(*v)));
        for (_, v) in named {
            line.push(num(r.peak().zip(v).map(|(p, s)| p / s)));
            line.push(num(r.mean().zip(v).map(|(m, s)| m / s)));
        }
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    // Rule: the standards apply by structure (cylinder: ISO and Korzhavin; upward cone:
    // Croasdale and Ralston), and a CSV field with a comma is quoted.
    use super::*;

    #[test]
    fn standards_by_structure_and_quoting() {
        let base = crate::scenario::templates::TEMPLATES_DIR;
        let cyl = crate::scenario::load(&Path::new(base).join("level-cylinder.toml")).unwrap();
        let s = standards(&cyl, 1.8e6);
        assert!(s.iso.unwrap() > 0.0 && s.korzhavin.unwrap() > 0.0 && s.croasdale.is_none());
        // ISO at h = 0.25 m, w = 1 m: p_G = 1.8 MPa·0.25^(-0.45)·4^(-0.16) ≈ 2.69 MPa.
        assert!(
            (s.iso.unwrap() / (0.25 * 1.0) / 2.69e6 - 1.0).abs() < 0.01,
            "{s:?}"
        );
        let cone = crate::scenario::load(&Path::new(base).join("level-cone.toml")).unwrap();
        let c = standards(&cone, 1.8e6);
        assert!(c.croasdale.unwrap() > 0.0 && c.ralston.unwrap() > 0.0 && c.iso.is_none());
        assert_eq!(field("[1.0, 0.0]"), "\"[1.0, 0.0]\"");
    }
}
