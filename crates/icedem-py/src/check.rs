//! `Scenario.check()`: the figures `icedem check` prints, from the same function of the
//! library (`icedem::run::derived`: its lines and [`derived::ModelFigures`]), so that the dict
//! and the command cannot disagree: every number a line states, under its topic, named by
//! its key and unit, and the lines themselves as `icedem check` words them. Left out, as
//! `derived` leaves them to its callers: the lattice strengths of the quick virtual tests
//! (seconds to minutes; `icedem calibrate`), the parts of a composite structure and the GPU
//! estimate (the package steps on the CPU).

use icedem::assemble::first_contact::FirstContact;
use icedem::run::derived::{self, Line, ModelFigures, Topic};
use icedem::scenario::Scenario;
use serde_json::{json, Map, Value};

/// The figures of `icedem check` for `s`; `file` names it in errors. `timing` times a few
/// steps (about a second) for the memory, checkpoint and wall-time figures.
pub fn derived(file: &str, s: &Scenario, threads: usize, timing: bool) -> Result<Value, String> {
    let at = |e: &dyn std::fmt::Display| format!("{file}: {e}");
    let estimate = icedem::assemble::estimate(s).map_err(|e| at(&e))?;
    estimate
        .check(icedem::model::memory::limit())
        .map_err(|e| at(&e))?;
    let model = icedem::assemble::build(s).map_err(|e| at(&e))?;
    let mut sim = icedem::engine::backend::cpu(&model, threads).map_err(|e| at(&e))?;
    // In `icedem check`'s order: the estimate, the ice, the water, the structure, the model.
    let mut lines = vec![derived::estimate(&estimate)];
    lines.extend(derived::ice(s));
    lines.push(derived::crushing(s, &model));
    lines.extend(derived::level_ice(s, &model));
    lines.extend(derived::floes(s).map_err(|e| at(&e))?);
    lines.extend(derived::brash(s).map_err(|e| at(&e))?);
    lines.extend(derived::ridge(s).map_err(|e| at(&e))?);
    lines.extend(derived::wave(s));
    lines.extend(derived::structure(s, sim.as_ref()));
    let figures = if timing {
        ModelFigures::measure(s, &model, sim.as_mut())
    } else {
        let (p, b) = (sim.particle_count(), sim.bond_count());
        ModelFigures::counted(s, &model, p, b)
    };
    lines.extend(figures.lines());

    let mut out = Map::new();
    out.insert("file".into(), json!(file));
    out.insert("title".into(), json!(s.title));
    for topic in [
        Topic::Ice,
        Topic::Bonds,
        Topic::Water,
        Topic::Structure,
        Topic::Model,
    ] {
        out.insert(topic_name(topic).into(), Value::Object(Map::new()));
    }
    for line in &lines {
        if let Some(Value::Object(m)) = out.get_mut(topic_name(line.topic)) {
            for v in &line.values {
                m.insert(name(v.key, v.unit), number(v.value, v.unit));
            }
        }
    }
    if let Some(Value::Object(m)) = out.get_mut("model") {
        m.insert("time_step_fixed".into(), json!(figures.time_step_fixed));
        m.insert("duration_s".into(), json!(figures.duration));
        if figures.first_contact == FirstContact::Never {
            m.insert("first_contact_time_s".into(), Value::Null);
        }
        if let Some(measured) = &figures.measured {
            m.insert("threads".into(), json!(measured.threads));
        }
    }
    out.insert(
        "lines".into(),
        json!(lines.iter().map(line_text).collect::<Vec<_>>()),
    );
    Ok(Value::Object(out))
}

/// The dict a topic's numbers go under.
fn topic_name(t: Topic) -> &'static str {
    match t {
        Topic::Ice => "ice",
        Topic::Bonds => "bonds",
        Topic::Structure => "structure",
        Topic::Water => "water",
        Topic::Model => "model",
    }
}

/// A value's name in the dict: its key with its unit as a suffix, as the package names
/// columns (`time_step_s`, `flexural_strength_Pa`, `wave_phase_speed_m_s`; a ratio or a
/// count (`-`) has none).
fn name(key: &str, unit: &str) -> String {
    let suffix = match unit {
        "-" | "" => String::new(),
        "1/s" if key.ends_with("_per_s") => String::new(),
        "1/s" => "_per_s".into(),
        u => format!(
            "_{}",
            u.replace('/', "_").replace('³', "3").replace('·', "_")
        ),
    };
    format!("{key}{suffix}")
}

/// A value as the dict holds it: a whole number without a unit (a count: particles, steps,
/// layers) as an int, the others as floats.
fn number(x: f64, unit: &str) -> Value {
    if unit == "-" && x.fract() == 0.0 && x.abs() < 9.0e15 {
        json!(x as i64)
    } else {
        json!(x)
    }
}

/// A line as `icedem check` prints it, without the indent of its depth 1.
fn line_text(l: &Line) -> String {
    format!("{:w$}{}", "", l.text, w = 2 * l.depth.saturating_sub(1))
}
