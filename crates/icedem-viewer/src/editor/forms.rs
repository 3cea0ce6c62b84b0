//! The editor's tabs as in the seed (Sea ice, Water, Structure, Element, Run): one field per
//! scenario key. A field's label, unit, tooltip, kind of widget and choices come from the
//! scenario format's doc comments ([`icedem::scenario::key_doc`]), its message from the
//! validator, so the forms hold no second copy of the file format: only which keys go on
//! which tab, in what order, and which template fills a table the user switches to.

use std::collections::HashMap;

use egui::{Color32, RichText};
use icedem::scenario::{key_doc, table_keys, KeyDoc, KeyKind};

use super::document::{Check, Document};

/// Width of a field's label [points].
const LABEL_WIDTH: f32 = 230.0;
/// Width of a number box [points].
const NUMBER_WIDTH: f32 = 110.0;
/// Colour of a message beside a field.
pub const ERROR: Color32 = Color32::from_rgb(190, 20, 20);

/// The editor's tabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    SeaIce,
    Water,
    Structure,
    Element,
    Run,
    Preview,
    Results,
}

impl Tab {
    /// Every tab, in order.
    pub const ALL: [Tab; 7] = [
        Tab::SeaIce,
        Tab::Water,
        Tab::Structure,
        Tab::Element,
        Tab::Run,
        Tab::Preview,
        Tab::Results,
    ];

    /// The tab's title.
    pub fn title(self) -> &'static str {
        match self {
            Tab::SeaIce => "Sea ice",
            Tab::Water => "Water",
            Tab::Structure => "Structure",
            Tab::Element => "Element",
            Tab::Run => "Run",
            Tab::Preview => "Preview",
            Tab::Results => "Results",
        }
    }
}

/// The ice bodies of the Sea ice tab, each with the template its table comes from when the
/// user switches to it.
pub const BODIES: [(&str, &str, &str); 4] = [
    ("Level", "ice.level", "level-cone"),
    ("Floe", "ice.floes", "floes-circle"),
    ("Ridge", "ice.ridge", "ridge"),
    ("Brash", "ice.brash", "brash-channel"),
];

/// Floe shapes and the template whose `[ice.floes]` fills the keys a shape needs.
pub const FLOE_KINDS: [(&str, &str); 3] = [
    ("polygon", "floes-polygon"),
    ("circle", "floes-circle"),
    ("rectangle", "floes-rectangle"),
];

/// The keys of `[ice.floes]` each shape uses beside the shared ones (the doc comments of
/// `raw::RawFloes` say "Polygon only", "Circle and rectangle only", "Rectangle only").
pub fn floe_keys(kind: &str) -> &'static [&'static str] {
    match kind {
        "polygon" => &["average_size", "thickness"],
        "circle" => &[
            "size_mean",
            "size_variance",
            "thickness_mean",
            "thickness_variance",
        ],
        _ => &[
            "size_mean",
            "size_variance",
            "thickness_mean",
            "thickness_variance",
            "aspect_ratio",
        ],
    }
}

/// Structure kinds and the template whose `[structure]` a switch to it starts from.
pub const STRUCTURE_KINDS: [(&str, &str); 4] = [
    ("cylinder", "level-cylinder"),
    ("cone", "level-cone"),
    ("mesh", "mesh"),
    ("composite", "jack-up"),
];

/// The first keys of a table, in the order an engineer reads them; the table's other keys
/// follow in the schema's order.
pub fn order(table: &str) -> &'static [&'static str] {
    match table {
        "ice.level" => &[
            "length",
            "width",
            "thickness",
            "particle_diameter",
            "packing",
            "position",
            "velocity",
            "kb_kn",
        ],
        "ice.floes" => &[
            "kind",
            "length",
            "width",
            "position",
            "concentration",
            "particle_diameter",
            "packing",
            "velocity",
        ],
        "element" => &[
            "youngs_modulus",
            "stiffness_ratio",
            "friction",
            "restitution",
            "structure_friction",
            "structure_restitution",
            "drag_coefficient",
            "added_mass_coefficient",
            "failure",
        ],
        "run" => &[
            "duration",
            "time_step",
            "output_interval",
            "frame_interval",
            "seed",
        ],
        "structure" => &["kind", "position"],
        "structure.parts" => &["kind", "name", "position"],
        _ => &[],
    }
}

/// The keys of `table` shown as fields: [`order`] first, then the rest, without subtables
/// and lists of tables (their own sections show those) and without `skip`.
pub fn keys_of(table: &str, kinds: &[(&str, &str)], skip: &[&str]) -> Vec<String> {
    let all = table_keys(table, kinds);
    let mut out: Vec<String> = order(table)
        .iter()
        .filter(|k| all.iter().any(|a| a == *k))
        .map(|k| k.to_string())
        .collect();
    for k in all {
        if !out.contains(&k) && !skip.contains(&k.as_str()) {
            out.push(k);
        }
    }
    out.retain(|k| !skip.contains(&k.as_str()));
    out.retain(|k| {
        let path = format!("{table}.{k}");
        key_doc(&path, kinds).is_some_and(|d| d.kind != KeyKind::Other)
    });
    out
}

/// What the fields of one frame of the window work on.
pub struct Form<'a> {
    pub doc: &'a mut Document,
    pub check: &'a Check,
    /// The text of each field as typed, by key path (kept while it is not yet a value).
    pub buffers: &'a mut HashMap<String, String>,
    /// The selected variant of tables with variants (`structure` → its kind).
    pub kinds: Vec<(String, String)>,
    /// Set when the document changed.
    pub changed: bool,
}

/// A field's label, left-aligned in the label column.
pub fn label(ui: &mut egui::Ui, text: &str) -> egui::Response {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(LABEL_WIDTH, 18.0), egui::Sense::hover());
    let mut cell = ui.new_child(
        egui::UiBuilder::new()
            .max_rect(rect)
            .layout(egui::Layout::left_to_right(egui::Align::Center)),
    );
    cell.add(egui::Label::new(text).truncate())
}

/// Labels of keys whose doc comment opens with no name (`"upward", "downward" or …`) or
/// with one a comma cuts (`Rotations about x, then y, …`), by the key's last segment.
const NAMES: [(&str, &str); 2] = [
    ("direction", "Cone direction"),
    ("rotation_deg", "Rotations about x, y, z"),
];

/// The label of a key: the name its doc comment opens with (`Ice thickness h [m]. …` →
/// `Ice thickness h`), else its name in words. A doc that opens with a quoted choice names
/// the choices, not the key.
pub fn title(key: &str, doc: &str) -> String {
    let last = key.rsplit('.').next().unwrap_or(key);
    if let Some((_, name)) = NAMES.iter().find(|(k, _)| *k == last) {
        return name.to_string();
    }
    if doc.trim_start().starts_with('"') {
        return words(key);
    }
    let end = [
        doc.find(" ["),
        doc.find(". "),
        doc.find(", "),
        doc.find(':'),
    ]
    .into_iter()
    .flatten()
    .min()
    .unwrap_or(doc.len());
    let t = doc[..end].trim().trim_end_matches('.');
    if t.is_empty() || t.chars().count() > 38 {
        words(key)
    } else {
        t.to_string()
    }
}

/// The label of a key: its name in words (`particle_diameter` → `Particle diameter`).
pub fn words(key: &str) -> String {
    let last = key.rsplit('.').next().unwrap_or(key);
    let last = last
        .strip_suffix("_deg")
        .or_else(|| last.strip_suffix("_ppt"))
        .or_else(|| last.strip_suffix("_c"))
        .unwrap_or(last);
    let mut s = last.replace('_', " ");
    if let Some(f) = s.get(0..1) {
        s = f.to_uppercase() + &s[1..];
    }
    s
}

/// The default a doc text states (`Default 0; must …` → `0`), for the hint of an empty
/// field.
fn default_of(doc: &str) -> Option<String> {
    let (i, n) = [
        ("Defaults to ", 12),
        ("defaults to ", 12),
        ("Default: ", 9),
        ("Default ", 8),
        ("default ", 8),
    ]
    .into_iter()
    .find_map(|(p, n)| doc.find(p).map(|i| (i, n)))?;
    let rest = &doc[i + n..];
    let end = if rest.starts_with('[') {
        rest.find(']').map_or(rest.len(), |e| e + 1)
    } else {
        [
            rest.find("; "),
            rest.find(", "),
            rest.find(". "),
            rest.find(';'),
        ]
        .into_iter()
        .flatten()
        .min()
        .unwrap_or(rest.len())
    };
    let d = rest[..end].trim().trim_end_matches('.');
    (!d.is_empty() && d.len() < 40).then(|| d.to_string())
}

impl Form<'_> {
    fn kinds(&self) -> Vec<(&str, &str)> {
        self.kinds
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect()
    }

    /// The fields of every key of `table` but `skip`.
    pub fn table(&mut self, ui: &mut egui::Ui, table: &str, skip: &[&str]) {
        let kinds = self.kinds();
        for k in keys_of(table, &kinds, skip) {
            self.field(ui, &format!("{table}.{k}"));
        }
    }

    /// One field: label, widget, unit; below it the validator's messages for the key.
    pub fn field(&mut self, ui: &mut egui::Ui, key: &str) {
        self.field_at(ui, key, key);
    }

    /// The field of the key `key` of the document (`structure.parts[0].radius`), whose doc
    /// is the schema's `schema_key` (`structure.parts.radius`).
    pub fn field_at(&mut self, ui: &mut egui::Ui, schema_key: &str, key: &str) {
        let kinds = self.kinds();
        let Some(doc) = key_doc(schema_key, &kinds) else {
            return;
        };
        ui.horizontal(|ui| {
            let label = label(ui, &title(schema_key, &doc.description))
                .on_hover_text(format!("{key}\n\n{}", doc.description));
            self.widget(ui, key, &doc, label.id);
            if let Some(u) = doc.unit.as_deref().filter(|u| *u != "-") {
                ui.label(u);
            }
        });
        for m in self.check.of(key) {
            ui.horizontal(|ui| {
                ui.add_space(LABEL_WIDTH + 8.0);
                ui.label(RichText::new(m).color(ERROR));
            });
        }
    }

    /// The input of `key` by its kind, labelled by `label`; an edit is written to the
    /// document.
    fn widget(&mut self, ui: &mut egui::Ui, key: &str, doc: &KeyDoc, label: egui::Id) {
        match &doc.kind {
            KeyKind::Choice(choices) => self.choice(ui, key, doc, choices, label),
            KeyKind::Bool => self.checkbox(ui, key),
            KeyKind::Vector(n) => self.vector(ui, key, doc, *n, label),
            KeyKind::Number | KeyKind::Integer | KeyKind::Text => {
                self.text_box(ui, key, doc, label)
            }
            KeyKind::Other => {
                ui.label(RichText::new(self.doc.value_text(key).unwrap_or_default()).monospace());
            }
        }
    }

    /// A menu of `choices` (each with its description on hover) for `key`.
    fn choice(
        &mut self,
        ui: &mut egui::Ui,
        key: &str,
        doc: &KeyDoc,
        choices: &[(String, String)],
        label: egui::Id,
    ) {
        let current = self.doc.string(key);
        let shown = current
            .clone()
            .unwrap_or_else(|| default_of(&doc.description).unwrap_or("(default)".into()));
        let r = egui::ComboBox::from_id_salt(key)
            .selected_text(shown.trim_matches('"').to_string())
            .width(NUMBER_WIDTH + 40.0)
            .show_ui(ui, |ui| {
                for (c, d) in choices {
                    let r = ui
                        .selectable_label(current.as_deref() == Some(c.as_str()), c)
                        .on_hover_text(d);
                    if r.clicked() {
                        let _ = self.doc.set_text(key, &format!("\"{c}\""));
                        self.changed = true;
                    }
                }
            });
        r.response.labelled_by(label);
    }

    /// A checkbox for the boolean `key`.
    fn checkbox(&mut self, ui: &mut egui::Ui, key: &str) {
        let mut b = self
            .doc
            .get(key)
            .and_then(|i| i.as_value())
            .and_then(|v| v.as_bool())
            .unwrap_or(false);
        if ui.checkbox(&mut b, "").changed() {
            let _ = self.doc.set_text(key, if b { "true" } else { "false" });
            self.changed = true;
        }
    }

    /// A box for each of the `n` components of the vector `key`; the vector is written when
    /// every box holds a number (or removed when all are empty and it is optional).
    fn vector(&mut self, ui: &mut egui::Ui, key: &str, doc: &KeyDoc, n: usize, label: egui::Id) {
        let current: Vec<String> = self
            .doc
            .get(key)
            .and_then(|i| i.as_value())
            .and_then(|v| v.as_array())
            .map(|a| a.iter().map(|x| x.to_string().trim().to_string()).collect())
            .unwrap_or_default();
        let mut parts: Vec<String> = (0..n)
            .map(|i| {
                self.buffers
                    .get(&format!("{key}[{i}]"))
                    .cloned()
                    .unwrap_or_else(|| current.get(i).cloned().unwrap_or_default())
            })
            .collect();
        let mut edited = false;
        for (i, p) in parts.iter_mut().enumerate() {
            let r = ui
                .add(
                    egui::TextEdit::singleline(p)
                        .desired_width(NUMBER_WIDTH * 0.6)
                        .hint_text(if current.is_empty() { "0" } else { "" }),
                )
                .labelled_by(label);
            if r.changed() {
                edited = true;
                self.buffers.insert(format!("{key}[{i}]"), p.clone());
            }
        }
        if edited {
            if parts.iter().all(|p| p.trim().is_empty()) && !doc.required {
                self.doc.remove(key);
                self.changed = true;
            } else if parts.iter().all(|p| p.trim().parse::<f64>().is_ok()) {
                let text = format!(
                    "[{}]",
                    parts
                        .iter()
                        .map(|p| p.trim())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                if self.doc.set_text(key, &text).is_ok() {
                    self.changed = true;
                }
            }
        }
        if parts
            .iter()
            .any(|p| !p.trim().is_empty() && p.trim().parse::<f64>().is_err())
        {
            ui.label(RichText::new("not a number").color(ERROR));
        }
    }

    /// A text box for a number, integer or text `key`, as wide as its hint (the default),
    /// and "not a number" below one that does not parse.
    fn text_box(&mut self, ui: &mut egui::Ui, key: &str, doc: &KeyDoc, label: egui::Id) {
        let is_text = doc.kind == KeyKind::Text;
        let current = if is_text {
            self.doc.string(key).unwrap_or_default()
        } else {
            self.doc.value_text(key).unwrap_or_default()
        };
        let mut text = self.buffers.get(key).cloned().unwrap_or(current);
        // An optional key without a stated default (a fixed Δt, a friction that
        // defaults to another key) says so, so an empty box does not look missing.
        let hint = default_of(&doc.description).unwrap_or_else(|| {
            if doc.required {
                String::new()
            } else {
                "optional".into()
            }
        });
        let width = if is_text {
            NUMBER_WIDTH * 3.0
        } else {
            NUMBER_WIDTH
        };
        // The box is as wide as its hint (a default that names another key,
        // `element.structure_friction`, would be cut to `element.struc…`), and the
        // hint is in its tooltip too.
        let hint_width = egui::WidgetText::from(hint.as_str())
            .into_galley(
                ui,
                Some(egui::TextWrapMode::Extend),
                f32::INFINITY,
                egui::TextStyle::Body,
            )
            .size()
            .x;
        let width = width.max(hint_width + 2.0 * ui.spacing().button_padding.x + 4.0);
        let tip = if hint.is_empty() || hint == "optional" {
            String::new()
        } else {
            format!("left empty, the default: {hint}")
        };
        let r = ui
            .add(
                egui::TextEdit::singleline(&mut text)
                    .desired_width(width)
                    .hint_text(hint),
            )
            .labelled_by(label);
        let r = if tip.is_empty() {
            r
        } else {
            r.on_hover_text(tip)
        };
        if r.changed() {
            self.buffers.insert(key.to_string(), text.clone());
            self.store_text(key, doc, text.trim(), is_text);
        }
        if !is_text && !text.trim().is_empty() && text.trim().parse::<f64>().is_err() {
            ui.label(RichText::new("not a number").color(ERROR));
        }
    }

    /// Writes the trimmed text `t` of a box to `key`: empty removes an optional key, text is
    /// quoted, a number is written as typed; what does not parse is left in the box only.
    fn store_text(&mut self, key: &str, doc: &KeyDoc, t: &str, is_text: bool) {
        if t.is_empty() && !doc.required {
            self.doc.remove(key);
            self.changed = true;
        } else if is_text {
            let quoted = toml_edit::Value::from(t).to_string();
            let _ = self.doc.set_text(key, &quoted);
            self.changed = true;
        } else if t.parse::<f64>().is_ok() || t.is_empty() {
            // An empty required value is written as nothing: the validator
            // then says the key is missing.
            if t.is_empty() {
                self.doc.remove(key);
            } else {
                let _ = self.doc.set_text(key, t);
            }
            self.changed = true;
        }
    }
}

#[cfg(test)]
mod tests {
    // Rule: every key a tab shows has a label, and the stated defaults are read whole.
    use super::*;

    #[test]
    fn defaults_and_labels() {
        assert_eq!(
            default_of("Boundary stiffness ratio Kb/Kn [-]. Default 0; must lie in 0..=1."),
            Some("0".into())
        );
        assert_eq!(
            default_of(
                "Short side over long side [-]. Rectangle only; default 0.5, must lie in 0.1..=1."
            ),
            Some("0.5".into())
        );
        assert_eq!(
            default_of("Friction [-]. Defaults to element.structure_friction; must lie in 0..=2."),
            Some("element.structure_friction".into())
        );
        assert_eq!(
            default_of("Drift velocity [m/s]. Default [0, 0, 0]."),
            Some("[0, 0, 0]".into())
        );
        assert_eq!(words("ice.level.particle_diameter"), "Particle diameter");
        assert_eq!(
            title("ice.level.thickness", "Ice thickness h [m]. Must be > 0."),
            "Ice thickness h"
        );
        assert_eq!(
            title(
                "ice.level.kb_kn",
                "Boundary stiffness ratio Kb/Kn [-]: 0 is a finite sheet"
            ),
            "Boundary stiffness ratio Kb/Kn"
        );
        assert_eq!(words("ice.temperature_c"), "Temperature");
        let keys = keys_of("ice.level", &[], &[]);
        assert_eq!(&keys[..3], ["length", "width", "thickness"]);
    }

    #[test]
    fn a_doc_that_opens_with_its_choices_gives_a_name() {
        let doc = key_doc("structure.direction", &[("structure", "cone")]).unwrap();
        assert_eq!(
            title("structure.direction", &doc.description),
            "Cone direction"
        );
        let part = [("structure", "composite"), ("structure.parts", "cone")];
        let doc = key_doc("structure.parts.direction", &part).unwrap();
        assert_eq!(
            title("structure.parts.direction", &doc.description),
            "Cone direction"
        );
        // No label keeps a quote.
        for (table, kinds) in [
            ("structure", vec![("structure", "cone")]),
            ("structure.parts", part.to_vec()),
        ] {
            for k in keys_of(table, &kinds, &[]) {
                let key = format!("{table}.{k}");
                let d = key_doc(&key, &kinds).unwrap();
                assert!(!title(&key, &d.description).contains('"'), "{key}");
            }
        }
    }
}
