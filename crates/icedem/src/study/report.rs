//! `report.md` and its plots: the load against each varied key with the standards' values
//! over it, and for a Monte Carlo study the exceedance curve of the peak loads with a fitted
//! Gumbel distribution and the load at the study's exceedance probability.

use super::folder::{Manifest, PointStatus, PLOTS};
use super::table::Row;
use crate::output::plots::{write_chart, Chart, Series, PALETTE_RGB};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Euler–Mascheroni constant γ [-] (the Gumbel mean is μ + γβ).
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// Most groups (values of the other keys) drawn as separate curves on one plot [-].
const MAX_GROUPS: usize = 6;

/// A Gumbel (type I extreme value) distribution of the largest value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gumbel {
    /// Location μ [the load's unit].
    pub mu: f64,
    /// Scale β > 0 [the load's unit].
    pub beta: f64,
}

impl Gumbel {
    /// Fit by the method of moments: β = s·√6/π, μ = mean − γβ; `None` for fewer than two
    /// values or none spread.
    pub fn fit(x: &[f64]) -> Option<Gumbel> {
        let n = x.len();
        if n < 2 {
            return None;
        }
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let beta = var.sqrt() * 6f64.sqrt() / std::f64::consts::PI;
        (beta > 0.0 && beta.is_finite()).then_some(Gumbel {
            mu: mean - EULER_GAMMA * beta,
            beta,
        })
    }

    /// P(X > x) = 1 − exp(−exp(−(x − μ)/β)) [-].
    pub fn exceedance(&self, x: f64) -> f64 {
        1.0 - (-(-(x - self.mu) / self.beta).exp()).exp()
    }

    /// The value exceeded with probability `p`: μ − β·ln(−ln(1 − p)).
    pub fn exceeded_with(&self, p: f64) -> f64 {
        self.mu - self.beta * (-(1.0 - p).ln()).ln()
    }
}

/// Empirical exceedance probabilities of sorted-ascending `x` (Weibull plotting positions:
/// the i-th largest of n is exceeded with probability i/(n + 1)).
pub fn empirical_exceedance(sorted: &[f64]) -> Vec<(f64, f64)> {
    let n = sorted.len();
    sorted
        .iter()
        .enumerate()
        .map(|(i, &x)| (x, (n - i) as f64 / (n + 1) as f64))
        .collect()
}

/// The number a TOML value's text stands for ([`super::value_number`]).
fn number(text: &str) -> Option<f64> {
    text.parse::<toml_edit::Value>()
        .ok()
        .as_ref()
        .and_then(super::value_number)
}

fn kn(x: Option<f64>) -> String {
    x.filter(|x| x.is_finite())
        .map_or_else(|| "–".to_string(), |x| format!("{:.2}", x / 1e3))
}

/// The plot of the loads against key `k`; `None` if its values are not numbers.
fn key_plot(manifest: &Manifest, rows: &[Row], k: usize) -> Option<Chart> {
    let key = &manifest.keys[k];
    let x: Vec<Option<f64>> = rows
        .iter()
        .map(|r| r.values.get(k).and_then(|v| number(v)))
        .collect();
    if x.iter().any(Option::is_none) {
        return None;
    }
    // Points that differ only in key k form a group: one curve per group.
    let group_of = |r: &Row| -> String {
        let others: Vec<String> = manifest
            .keys
            .iter()
            .zip(&r.values)
            .enumerate()
            .filter(|(i, _)| *i != k)
            .map(|(_, (k, v))| format!("{} = {v}", k.rsplit('.').next().unwrap_or(k)))
            .collect();
        others.join(", ")
    };
    let mut groups: Vec<String> = Vec::new();
    for r in rows {
        let g = group_of(r);
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let grouped = manifest.design == "grid" && groups.len() <= MAX_GROUPS;
    if !grouped {
        groups = vec![String::new()];
    }
    let mut series = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        let color = PALETTE_RGB[gi % PALETTE_RGB.len()];
        let member = |r: &Row| !grouped || group_of(r) == *g;
        let suffix = if g.is_empty() {
            String::new()
        } else {
            format!(" ({g})")
        };
        let pts = |f: &dyn Fn(&Row) -> Option<f64>| -> Vec<(f64, f64)> {
            let mut p: Vec<(f64, f64)> = rows
                .iter()
                .zip(&x)
                .filter(|(r, _)| member(r))
                .filter_map(|(r, x)| Some(((*x)?, f(r)? / 1e3)))
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            p
        };
        series.push(
            Series::markers(format!("DEM peak Fx{suffix}"), pts(&|r| r.peak())).colored(color),
        );
        if groups.len() == 1 {
            series.push(Series::markers("DEM mean Fx", pts(&|r| r.mean())).colored(PALETTE_RGB[1]));
        }
        for (si, name) in ["ISO 19906", "Korzhavin", "Croasdale", "Ralston"]
            .iter()
            .enumerate()
        {
            let p = pts(&|r| r.standards.named()[si].1);
            // With several groups, only the first method of each structure, to stay legible.
            let primary = si == 0 || si == 2;
            if p.is_empty() || (groups.len() > 1 && !primary) {
                continue;
            }
            let s = if manifest.design == "grid" {
                Series::line(format!("{name}{suffix}"), p)
            } else {
                Series::markers(name.to_string(), p)
            };
            let c = if groups.len() > 1 {
                color
            } else {
                PALETTE_RGB[2 + si % 4]
            };
            series.push(s.colored(c));
        }
    }
    Some(Chart {
        title: format!("Ice load against {key}"),
        x_label: format!("{key} (the key's unit; a list: its length)"),
        y_label: "Fx [kN]".into(),
        series,
    })
}

/// The exceedance plot of a Monte Carlo study's peaks and its Gumbel fit.
fn exceedance_plot(peaks: &[f64], fit: Option<Gumbel>, p: f64) -> Chart {
    let emp = empirical_exceedance(peaks);
    let mut series = vec![Series::markers(
        "DEM peaks (i/(n+1))",
        emp.iter().map(|(x, q)| (x / 1e3, *q)).collect(),
    )];
    if let Some(g) = fit {
        let lo = peaks
            .first()
            .copied()
            .unwrap_or(0.0)
            .min(g.exceeded_with(0.999));
        let hi = g
            .exceeded_with(p.min(0.5) * 0.5)
            .max(peaks.last().copied().unwrap_or(0.0));
        let curve = (0..=100)
            .map(|i| lo + (hi - lo) * i as f64 / 100.0)
            .map(|x| (x / 1e3, g.exceedance(x)))
            .collect();
        series.push(Series::line("Gumbel (moments)", curve));
        series.push(Series::markers(
            format!("load at P = {p}"),
            vec![(g.exceeded_with(p) / 1e3, p)],
        ));
    }
    Chart {
        title: "Exceedance probability of the peak ice load".into(),
        x_label: "peak Fx [kN]".into(),
        y_label: "P(peak > Fx) [-]".into(),
        series,
    }
}

/// Writes `DIR/report.md` and `DIR/plots/*.png`; returns the files written.
pub fn write(dir: &Path, manifest: &Manifest, rows: &[Row]) -> Result<Vec<PathBuf>, String> {
    let plots = dir.join(PLOTS);
    std::fs::create_dir_all(&plots).map_err(|e| format!("creating {}: {e}", plots.display()))?;
    let mut written = Vec::new();
    let mut figures = Vec::new();
    let mut save = |name: String, chart: &Chart| -> Result<(), String> {
        let path = plots.join(&name);
        write_chart(chart, &path).map_err(|e| format!("writing {}: {e}", path.display()))?;
        figures.push((chart.title.clone(), format!("{PLOTS}/{name}")));
        written.push(path);
        Ok(())
    };
    for k in 0..manifest.keys.len() {
        if let Some(chart) = key_plot(manifest, rows, k) {
            let name = format!(
                "load_vs_{}.png",
                manifest.keys[k].replace(['.', '[', ']'], "_")
            );
            save(name, &chart)?;
        }
    }
    let mut peaks: Vec<f64> = rows.iter().filter_map(Row::peak).collect();
    peaks.sort_by(f64::total_cmp);
    let fit = Gumbel::fit(&peaks);
    let p = manifest.exceedance_probability;
    if manifest.design == "monte_carlo" && !peaks.is_empty() {
        save("exceedance.png".into(), &exceedance_plot(&peaks, fit, p))?;
    }
    let text = markdown(manifest, rows, &figures, &peaks, fit);
    let path = dir.join(super::folder::REPORT);
    crate::output::write_atomic(&path, text.as_bytes())
        .map_err(|e| format!("writing {}: {e}", path.display()))?;
    written.insert(0, path);
    Ok(written)
}

/// The report's text.
fn markdown(
    manifest: &Manifest,
    rows: &[Row],
    figures: &[(String, String)],
    peaks: &[f64],
    fit: Option<Gumbel>,
) -> String {
    let mut s = String::new();
    let title = if manifest.title.is_empty() {
        "Study"
    } else {
        &manifest.title
    };
    let count = |st: PointStatus| rows.iter().filter(|r| r.state.status == st).count();
    let _ = writeln!(s, "# {title}\n");
    let _ = writeln!(
        s,
        "Study file `{}`: a {} of {} points over {}; {} finished, {} failed, {} stopped, {} running, {} pending. \
         Loads are the horizontal ice force Fx of each point's `summary.json` (peak: the output row of largest |Fx|) [kN]; \
         the standards are computed for each point's ice and structure (ISO 19906 A.8.2.4.3 with C_R = {} MPa and Korzhavin \
         for a vertical cylinder, Croasdale 2D and Ralston for an upward cone).\n",
        manifest.study_file,
        if manifest.design == "grid" { "grid" } else { "Monte Carlo sample" },
        rows.len(),
        manifest.keys.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", "),
        count(PointStatus::Finished),
        count(PointStatus::Failed),
        count(PointStatus::Stopped),
        count(PointStatus::Running),
        count(PointStatus::Pending),
        manifest.cr / 1e6,
    );
    if manifest.design == "monte_carlo" {
        match fit {
            Some(g) => {
                let p = manifest.exceedance_probability;
                let _ = writeln!(
                    s,
                    "Peak loads of {} finished points: largest {} kN; Gumbel fit by moments μ = {} kN, β = {} kN; \
                     the load exceeded with probability {p} is **{} kN** (of a peak of one such run).\n",
                    peaks.len(),
                    kn(peaks.last().copied()),
                    kn(Some(g.mu)),
                    kn(Some(g.beta)),
                    kn(Some(g.exceeded_with(p)))
                );
            }
            None => {
                let _ = writeln!(s, "Too few finished points with spread peaks ({}) to fit a Gumbel distribution.\n", peaks.len());
            }
        }
    }
    for (title, path) in figures {
        let _ = writeln!(s, "![{title}]({path})\n");
    }
    let mut head = vec!["point".to_string()];
    head.extend(manifest.keys.iter().map(|k| format!("`{k}`")));
    head.extend(
        [
            "status",
            "peak Fx [kN]",
            "mean Fx [kN]",
            "ISO [kN]",
            "Korzhavin [kN]",
            "Croasdale [kN]",
            "Ralston [kN]",
            "peak / standard",
            "wall [s]",
        ]
        .map(String::from),
    );
    let _ = writeln!(s, "| {} |", head.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(head.len()));
    for r in rows {
        let st = r.standards;
        let primary = st.iso.or(st.croasdale);
        let ratio = r
            .peak()
            .zip(primary)
            .map_or("–".to_string(), |(p, q)| format!("{:.2}", p / q));
        let mut cells = vec![r.id.clone()];
        cells.extend(r.values.iter().cloned());
        cells.push(r.state.status.word().to_string());
        cells.extend([
            kn(r.peak()),
            kn(r.mean()),
            kn(st.iso),
            kn(st.korzhavin),
            kn(st.croasdale),
            kn(st.ralston),
            ratio,
        ]);
        cells.push(
            r.get("wall_time_s")
                .map_or("–".into(), |w| format!("{w:.1}")),
        );
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    let failed: Vec<&Row> = rows
        .iter()
        .filter(|r| r.state.status == PointStatus::Failed)
        .collect();
    if !failed.is_empty() {
        let _ = writeln!(s, "\n## Failed points\n");
        for r in failed {
            let d = r.state.diagnosis.as_deref().unwrap_or("(no diagnosis)");
            let _ = writeln!(s, "- point {}: {}", r.id, d.replace('\n', " "));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    // Rule: the Gumbel fit by moments recovers its parameters from its own quantiles, and its
    // exceedance and quantile functions are inverse.
    use super::*;

    #[test]
    fn gumbel_moments_and_quantiles() {
        let g = Gumbel {
            mu: 100.0,
            beta: 10.0,
        };
        // 999 quantiles of the distribution itself.
        let x: Vec<f64> = (1..1000)
            .map(|i| g.exceeded_with(i as f64 / 1000.0))
            .collect();
        let f = Gumbel::fit(&x).unwrap();
        assert!(
            (f.mu - 100.0).abs() < 0.5 && (f.beta - 10.0).abs() < 0.5,
            "{f:?}"
        );
        assert!((g.exceedance(g.exceeded_with(0.01)) - 0.01).abs() < 1e-12);
        assert!(Gumbel::fit(&[1.0]).is_none());
        let e = empirical_exceedance(&[1.0, 2.0, 3.0]);
        assert_eq!(e, vec![(1.0, 0.75), (2.0, 0.5), (3.0, 0.25)]);
    }
}
