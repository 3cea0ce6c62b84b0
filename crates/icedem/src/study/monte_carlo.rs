//! The Monte Carlo design: `samples` points drawn from a seeded generator, one distribution
//! per key (rand_distr), each optionally bounded: a draw outside `[min, max]` is drawn again,
//! so a bounded distribution is the truncated one.

use super::design::{key, number, Design, Errors, MAX_POINTS};
pub use super::design::{Distribution, Shape};
use super::schema::{distribution_names, distributions};
use rand::SeedableRng;
use rand_distr::Distribution as _;
use toml_edit::Item;

/// Draws of one value tried before its bounds are called too narrow [-].
pub const MAX_TRIES: usize = 10_000;

/// Reads the `[monte_carlo]` table.
pub(crate) fn read(item: &Item, errs: &mut Errors) -> Option<Design> {
    let Some(t) = item.as_table_like() else {
        errs.item(
            item,
            "monte_carlo",
            "must be a table: samples, seed and a distribution per dotted key",
        );
        return None;
    };
    let before = errs.list.len();
    let mut samples = None;
    let mut seed = 0u64;
    let mut draws = Vec::new();
    for (k, v) in t.iter() {
        match k {
            "samples" => match v.as_integer() {
                Some(n) if n >= 1 && n as usize <= MAX_POINTS => samples = Some(n as usize),
                _ => errs.item(
                    v,
                    "monte_carlo.samples",
                    format!("must be a whole number in 1..={MAX_POINTS}"),
                ),
            },
            "seed" => match v.as_integer() {
                Some(n) if n >= 0 => seed = n as u64,
                _ => errs.item(v, "monte_carlo.seed", "must be a whole number ≥ 0"),
            },
            _ => {
                if let Some(d) = distribution(v, &format!("monte_carlo.{k}"), errs) {
                    draws.push((key(errs.source, k, v), d));
                }
            }
        }
    }
    if samples.is_none() && t.get("samples").is_none() {
        errs.item(
            item,
            "monte_carlo.samples",
            "is missing: how many points to draw",
        );
    }
    if draws.is_empty() && errs.list.len() == before {
        errs.item(
            item,
            "monte_carlo",
            "draws no key: give at least one \"dotted.key\" = { distribution = \"normal\", mean = …, std = … }",
        );
    }
    match samples {
        Some(samples) if errs.list.len() == before => Some(Design::MonteCarlo {
            samples,
            seed,
            draws,
        }),
        _ => None,
    }
}

/// One key's `{ distribution = …, … }` table: its name and parameters those the schema
/// declares ([`super::schema`]), each parameter within its declared range.
fn distribution(item: &Item, path: &str, errs: &mut Errors) -> Option<Distribution> {
    let names = distribution_names().join(", ");
    let Some(t) = item.as_table_like() else {
        errs.item(
            item,
            path,
            format!("must be a distribution table, e.g. {{ distribution = \"normal\", mean = 0.3, std = 0.05 }} (one of {names})"),
        );
        return None;
    };
    let before = errs.list.len();
    let Some(name_item) = t.get("distribution") else {
        errs.item(
            item,
            &format!("{path}.distribution"),
            format!("is missing: one of {names}"),
        );
        return None;
    };
    let name = name_item.as_str().unwrap_or("");
    let Some(decl) = distributions().iter().find(|d| d.name == name) else {
        errs.item(
            name_item,
            &format!("{path}.distribution"),
            format!("must be one of {names}"),
        );
        return None;
    };
    let mut params = std::collections::HashMap::new();
    for k in decl.needed.iter().chain(&decl.optional) {
        let Some(v) = t.get(k) else { continue };
        match number(v).filter(|x| x.is_finite()) {
            Some(x) => match decl.rule(k).broken_by(x) {
                Some(rule) => errs.item(v, &format!("{path}.{k}"), rule),
                None => {
                    params.insert(*k, x);
                }
            },
            None => errs.item(v, &format!("{path}.{k}"), "must be a finite number"),
        }
    }
    unknown_and_missing(
        t,
        item,
        path,
        name,
        (decl.needed.as_slice(), decl.optional.as_slice()),
        errs,
    );
    if errs.list.len() > before {
        return None;
    }
    let p = |k: &str| params.get(k).copied();
    let shape = match name {
        "normal" | "truncated-normal" => Shape::Normal {
            mean: p("mean")?,
            std: p("std")?,
        },
        "lognormal" => Shape::LogNormal {
            mean: p("mean")?,
            std: p("std")?,
        },
        "uniform" => Shape::Uniform,
        _ => Shape::Weibull {
            scale: p("scale")?,
            shape: p("shape")?,
            location: p("location").unwrap_or(0.0),
        },
    };
    let min = p("min").unwrap_or(f64::NEG_INFINITY);
    let max = p("max").unwrap_or(f64::INFINITY);
    let bounded = p("min").is_some() || p("max").is_some();
    if let Some((k, rule)) = broken_rule(name, (min, max), bounded) {
        let at = t.get(k).unwrap_or(item);
        errs.item(at, &format!("{path}.{k}"), rule);
        return None;
    }
    Some(Distribution { shape, min, max })
}

/// Parameters the `name` distribution does not take, and those it needs but lacks, each
/// reported at its key (`needed` and `optional`: the names it takes).
fn unknown_and_missing(
    t: &dyn toml_edit::TableLike,
    item: &Item,
    path: &str,
    name: &str,
    (needed, optional): (&[&str], &[&str]),
    errs: &mut Errors,
) {
    for (k, v) in t.iter() {
        if k != "distribution" && !needed.contains(&k) && !optional.contains(&k) {
            errs.item(
                v,
                &format!("{path}.{k}"),
                format!(
                    "is not a parameter of the {name} distribution (it takes {})",
                    needed
                        .iter()
                        .chain(optional)
                        .copied()
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
    }
    for k in needed {
        if t.get(k).is_none() {
            errs.item(
                item,
                &format!("{path}.{k}"),
                format!(
                    "is missing: the {name} distribution needs {}",
                    needed.join(" and ")
                ),
            );
        }
    }
}

/// The first rule between a distribution's parameters it breaks, as (its key, the rule):
/// min < max, and a truncated normal with a bound (`bounded`: min or max given). Each
/// parameter's own range is the schema's, checked as it is read.
fn broken_rule(
    name: &str,
    (min, max): (f64, f64),
    bounded: bool,
) -> Option<(&'static str, &'static str)> {
    if min >= max {
        Some(("max", "must be > min"))
    } else if name == "truncated-normal" && !bounded {
        Some((
            "min",
            "is missing: a truncated normal needs min, max or both",
        ))
    } else {
        None
    }
}

impl Distribution {
    /// One draw within the bounds, or `None` when [`MAX_TRIES`] draws all fell outside.
    pub fn draw(&self, rng: &mut rand_pcg::Pcg64) -> Option<f64> {
        for _ in 0..MAX_TRIES {
            let x = match self.shape {
                Shape::Normal { mean, std } => rand_distr::Normal::new(mean, std).ok()?.sample(rng),
                Shape::LogNormal { mean, std } => {
                    let s2 = (1.0 + (std / mean).powi(2)).ln();
                    rand_distr::LogNormal::new(mean.ln() - 0.5 * s2, s2.sqrt())
                        .ok()?
                        .sample(rng)
                }
                Shape::Uniform => rand_distr::Uniform::new_inclusive(self.min, self.max)
                    .ok()?
                    .sample(rng),
                Shape::Weibull {
                    scale,
                    shape,
                    location,
                } => location + rand_distr::Weibull::new(scale, shape).ok()?.sample(rng),
            };
            if x >= self.min && x <= self.max {
                return Some(x);
            }
        }
        None
    }
}

/// The sample: `samples` rows of one value per distribution, drawn in row order from one
/// generator seeded with `seed` (the same study file gives the same points). `Err(k)`: the
/// bounds of distribution `k` hold (almost) none of it.
pub fn sample(draws: &[Distribution], samples: usize, seed: u64) -> Result<Vec<Vec<f64>>, usize> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    (0..samples)
        .map(|_| {
            draws
                .iter()
                .enumerate()
                .map(|(k, d)| d.draw(&mut rng).ok_or(k))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    // Rule: a seeded sample is reproducible, stays within its bounds, and has the moments its
    // parameters say (lognormal: of the value itself).
    use super::*;

    fn moments(v: &[f64]) -> (f64, f64) {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        (
            m,
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
        )
    }

    #[test]
    fn bounded_reproducible_and_with_its_moments() {
        let normal = Distribution {
            shape: Shape::Normal {
                mean: 0.3,
                std: 0.05,
            },
            min: 0.25,
            max: f64::INFINITY,
        };
        let logn = Distribution {
            shape: Shape::LogNormal {
                mean: 1.0,
                std: 0.2,
            },
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
        };
        let a = sample(&[normal, logn], 4000, 7).unwrap();
        assert_eq!(a, sample(&[normal, logn], 4000, 7).unwrap());
        assert!(a.iter().all(|r| r[0] >= 0.25));
        let (m, s) = moments(&a.iter().map(|r| r[1]).collect::<Vec<_>>());
        assert!((m - 1.0).abs() < 0.02 && (s - 0.2).abs() < 0.02, "{m} {s}");
        let weib = Distribution {
            shape: Shape::Weibull {
                scale: 1.0,
                shape: 1.0,
                location: 2.0,
            },
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
        };
        let w: Vec<f64> = sample(&[weib], 4000, 1)
            .unwrap()
            .iter()
            .map(|r| r[0])
            .collect();
        // Exponential(1) shifted by 2: mean 3.
        assert!((moments(&w).0 - 3.0).abs() < 0.1);
        let none = Distribution {
            shape: Shape::Normal {
                mean: 0.0,
                std: 1.0,
            },
            min: 50.0,
            max: 51.0,
        };
        assert_eq!(sample(&[normal, none], 1, 1), Err(1));
    }
}
