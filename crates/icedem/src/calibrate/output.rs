//! The calibration table, `calibration.csv` and the PNG curves of a sweep.

use std::path::{Path, PathBuf};

use super::SweepPoint;
use crate::output::plots::{write_chart, Chart, Series};
use crate::output::{format_f64, OutputError};

/// Header of `calibration.csv`: each column's name ends with its unit (`_Pa`, `_m`, `_s`,
/// `_per_s`; `_-` is dimensionless; `compression_failed` is 1 when every realisation failed,
/// else 0). The compression columns are means over the realisations.
pub const CSV_HEADER: [&str; 20] = [
    "bond_tensile_strength_max_Pa",
    "thickness_ratio_-",
    "beam_thickness_m",
    "beam_width_m",
    "beam_span_m",
    "flexural_strength_Pa",
    "beam_peak_load_N",
    "bending_modulus_Pa",
    "flexural_strain_rate_per_s",
    "prism_length_m",
    "realisations_-",
    "compression_failed_-",
    "compressive_strength_Pa",
    "compressive_strength_sd_Pa",
    "first_break_stress_Pa",
    "youngs_modulus_Pa",
    "strength_ratio_-",
    "compressive_strain_rate_per_s",
    "bending_wall_s",
    "compression_wall_s",
];

/// The CSV text of a sweep: the header, then one row per point. Values that do not exist (no
/// prism, a prism that did not fail) are empty; `compressive_strength_Pa` of a prism that did
/// not fail is empty too, with its peak stress left out on purpose (it is only a bound).
pub fn csv(points: &[SweepPoint]) -> String {
    let mut out = CSV_HEADER.join(",");
    out.push('\n');
    let num = |x: f64| {
        if x.is_finite() {
            format_f64(x)
        } else {
            String::new()
        }
    };
    for p in points {
        let b = &p.bending;
        let mut row = vec![
            num(p.bond_strength_max),
            num(p.thickness_ratio),
            num(b.thickness),
            num(b.width),
            num(b.span),
            num(b.flexural_strength),
            num(b.peak_load),
            num(b.modulus),
            num(b.strain_rate),
        ];
        match &p.compression {
            Some(c) => row.extend([
                num(c.runs.first().map_or(f64::NAN, |r| r.length)),
                c.runs.len().to_string(),
                (c.strength().is_some() as u8).to_string(),
                c.strength().map_or(String::new(), num),
                num(c.strength_sd()),
                num(c.first_break_stress()),
                num(c.modulus()),
                p.strength_ratio().map_or(String::new(), num),
                num(c.runs.first().map_or(f64::NAN, |r| r.strain_rate)),
            ]),
            None => row.extend(std::iter::repeat_n(String::new(), 9)),
        }
        row.push(num(b.wall_s));
        row.push(
            p.compression
                .as_ref()
                .map_or(String::new(), |c| num(c.wall_s())),
        );
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// σc as the table shows it: the mean in MPa (± the spread over the realisations), or
/// `> X (not reached, ε = Y %)` when a prism did not fail before the strain limit.
pub fn compressive_text(p: &SweepPoint) -> String {
    let Some(c) = &p.compression else {
        return "-".into();
    };
    match (c.strength(), c.not_reached()) {
        (Some(s), _) => {
            let sd = c.strength_sd();
            if sd.is_finite() {
                format!("{:.3} ± {:.2}", s / 1e6, sd / 1e6)
            } else {
                format!("{:.3}", s / 1e6)
            }
        }
        (None, Some((bound, strain))) => format!(
            "> {:.2} (not reached, ε = {:.2} %)",
            bound / 1e6,
            strain * 100.0
        ),
        (None, None) => "-".into(),
    }
}

/// The sweep as a plain-text table.
pub fn table(points: &[SweepPoint]) -> String {
    let mut rows: Vec<[String; 7]> = vec![[
        "σb,max [MPa]".into(),
        "h/d".into(),
        "σf [MPa]".into(),
        "σc [MPa]".into(),
        "E [GPa]".into(),
        "σc/σf".into(),
        "wall [s]".into(),
    ]];
    for p in points {
        let c = p.compression.as_ref();
        rows.push([
            format!("{:.3}", p.bond_strength_max / 1e6),
            format!("{}", p.thickness_ratio),
            if p.bending.failed {
                format!("{:.3}", p.bending.flexural_strength / 1e6)
            } else {
                format!("> {:.3} (not reached)", p.bending.flexural_strength / 1e6)
            },
            compressive_text(p),
            c.map_or("-".into(), |c| format!("{:.3}", c.modulus() / 1e9)),
            p.strength_ratio().map_or("-".into(), |r| format!("{r:.2}")),
            format!("{:.1}", p.bending.wall_s + c.map_or(0.0, |c| c.wall_s())),
        ]);
    }
    let widths: Vec<usize> = (0..7)
        .map(|k| rows.iter().map(|r| r[k].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for (n, r) in rows.iter().enumerate() {
        let cells: Vec<String> = r
            .iter()
            .zip(&widths)
            .map(|(c, &w)| format!("{c:>w$}"))
            .collect();
        out.push_str(cells.join("  ").trim_end());
        out.push('\n');
        if n == 0 {
            let total = widths.iter().sum::<usize>() + 2 * (widths.len() - 1);
            out.push_str(&"-".repeat(total));
            out.push('\n');
        }
    }
    out
}

/// A number with up to 4 decimals and no trailing zeros, for file names.
fn short(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A file-name tag of a point, e.g. `sb1.2MPa_hd4` (σb,max in MPa to 4 decimals).
fn tag(p: &SweepPoint) -> String {
    format!(
        "sb{}MPa_hd{}",
        short(p.bond_strength_max / 1e6),
        short(p.thickness_ratio)
    )
}

/// Writes the PNGs of a sweep under `dir/plots/` (created): `bending_<tag>.png` (load against
/// deflection) and `compression_<tag>.png` (stress against strain) per point, and
/// `strength_vs_thickness.png` (σf and σc against h/d, one series per σb,max) when the sweep
/// has more than one h/d. Returns the paths written, relative to `dir`.
pub fn write_plots(points: &[SweepPoint], dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|source| OutputError::Io {
        path: plots.clone(),
        source,
    })?;
    let mut written = Vec::new();
    for p in points {
        let t = tag(p);
        let b = &p.bending;
        let rel = PathBuf::from("plots").join(format!("bending_{t}.png"));
        write_chart(
            &Chart {
                title: format!(
                    "Three-point bending, h/d = {}, σb,max = {:.3} MPa: σf = {:.3} MPa",
                    p.thickness_ratio,
                    p.bond_strength_max / 1e6,
                    b.flexural_strength / 1e6
                ),
                x_label: "mid-span deflection [mm]".into(),
                y_label: "indenter load [kN]".into(),
                series: vec![
                    Series::line(
                        "DEM",
                        b.curve.iter().map(|&(d, f)| (d * 1e3, f / 1e3)).collect(),
                    ),
                    Series::line(
                        "Euler–Bernoulli 48·E·I/L³, E = π/4·E (lattice)",
                        vec![
                            (0.0, 0.0),
                            (b.peak_load / b.slope_reference * 1e3, b.peak_load / 1e3),
                        ],
                    ),
                ],
            },
            &dir.join(&rel),
        )?;
        written.push(rel);
        if let Some(c) = &p.compression {
            let rel = PathBuf::from("plots").join(format!("compression_{t}.png"));
            write_chart(
                &Chart {
                    title: format!(
                        "Uniaxial compression, h/d = {}, σb,max = {:.3} MPa: σc = {} MPa",
                        p.thickness_ratio,
                        p.bond_strength_max / 1e6,
                        compressive_text(p)
                    ),
                    x_label: "strain [%]".into(),
                    y_label: "stress [MPa]".into(),
                    series: c
                        .runs
                        .iter()
                        .take(6)
                        .enumerate()
                        .map(|(k, r)| {
                            // One prism: a lattice without imperfection. Several: seeds of the
                            // cubic imperfection or of the irregular packing.
                            let label = if c.runs.len() == 1 {
                                "DEM".to_string()
                            } else {
                                format!("DEM, seed {}", k + 1)
                            };
                            Series::line(
                                label,
                                r.curve.iter().map(|&(e, s)| (e * 100.0, s / 1e6)).collect(),
                            )
                        })
                        .collect(),
                },
                &dir.join(&rel),
            )?;
            written.push(rel);
        }
    }
    let mut ratios: Vec<f64> = points.iter().map(|p| p.thickness_ratio).collect();
    ratios.sort_by(f64::total_cmp);
    ratios.dedup();
    if ratios.len() > 1 {
        let mut strengths: Vec<f64> = points.iter().map(|p| p.bond_strength_max).collect();
        strengths.sort_by(f64::total_cmp);
        strengths.dedup();
        let mut series = Vec::new();
        for &s in &strengths {
            let of = |p: &&SweepPoint| p.bond_strength_max == s;
            series.push(Series::markers(
                format!("σf, σb,max = {:.3} MPa", s / 1e6),
                points
                    .iter()
                    .filter(of)
                    .map(|p| (p.thickness_ratio, p.bending.flexural_strength / 1e6))
                    .collect(),
            ));
            series.push(Series::markers(
                format!("σc, σb,max = {:.3} MPa", s / 1e6),
                points
                    .iter()
                    .filter(of)
                    .filter_map(|p| {
                        let c = p.compression.as_ref()?.strength()?;
                        Some((p.thickness_ratio, c / 1e6))
                    })
                    .collect(),
            ));
        }
        let rel = PathBuf::from("plots").join("strength_vs_thickness.png");
        write_chart(
            &Chart {
                title: "Convergence of the strengths with the specimen size".into(),
                x_label: "thickness / particle diameter h/d [-]".into(),
                y_label: "strength [MPa]".into(),
                series,
            },
            &dir.join(&rel),
        )?;
        written.push(rel);
    }
    Ok(written)
}
