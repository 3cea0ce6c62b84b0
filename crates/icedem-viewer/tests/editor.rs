//! Rule: the editor window checks what is typed with the validator of `icedem check` and
//! shows its message beside the field, updates the derived quantities, changes its fields
//! with the floe type, saves files `icedem check` accepts, and runs a scenario whose results
//! open in the player; its labels, hints and messages are whole and readable, a model of an
//! earlier state is marked out of date, composite parts are edited in the tab, and results
//! folders open from the Results tab.
#[path = "../../icedem-render/tests/common/mod.rs"]
mod common;

use common::*;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use icedem_viewer::editor::document::Document;
use icedem_viewer::editor::forms::Tab;
use icedem_viewer::editor::Editor;

fn harness(doc: Document) -> Harness<'static, Editor> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .wgpu()
        .build_eframe(move |cc| {
            cc.egui_ctx.set_theme(egui::Theme::Light);
            Editor::new(
                cc.wgpu_render_state.clone().unwrap(),
                doc,
                vec![("cpu", None)],
            )
        })
}

/// Replaces the text of the field labelled `label` by `text`, as a user types it.
fn type_into(h: &mut Harness<'_, Editor>, label: &str, text: &str) {
    h.get_by_label(label).click();
    h.run_steps(1);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_label(label).type_text(text);
    h.run_steps(2);
}

/// Saves the window to `$ICEDEM_SCREENSHOT_DIR/<name>.png` when that is set (to look at it).
fn shot(h: &mut Harness<'_, Editor>, name: &str) {
    if let Some(d) = std::env::var_os("ICEDEM_SCREENSHOT_DIR") {
        let img = h.render().unwrap();
        img.save(std::path::Path::new(&d).join(format!("{name}.png")))
            .unwrap();
    }
}

#[test]
fn a_bad_thickness_is_named_beside_its_field_and_blocks_the_run() {
    if device().is_none() {
        return;
    }
    let mut h = harness(Document::template("level-cone").unwrap());
    h.run_steps(2);
    shot(&mut h, "sea-ice");
    assert!(h.state().check().scenario.is_some());
    type_into(&mut h, "Ice thickness h", "-0.25");
    assert_eq!(
        h.state()
            .document()
            .value_text("ice.level.thickness")
            .as_deref(),
        Some("-0.25")
    );
    // The validator's rule, under the field (and in the list of the side panel).
    let field = h.get_by_label("Ice thickness h").rect();
    let beside = h
        .query_all_by_label_contains("must be > 0")
        .map(|n| n.rect())
        .filter(|r| r.min.y >= field.max.y - 1.0 && r.min.y < field.max.y + 30.0)
        .count();
    assert_eq!(beside, 1, "the message stands under the field");
    assert!(h.state().check().scenario.is_none());
    // Run is refused.
    h.get_by_label("Start run").click();
    h.run_steps(2);
    assert!(!h.state().is_running());
    shot(&mut h, "bad-thickness");
    // A good value clears it.
    type_into(&mut h, "Ice thickness h", "0.25");
    assert!(h.query_by_label_contains("must be > 0").is_none());
    assert!(h.state().check().scenario.is_some());
}

#[test]
fn temperature_changes_strength_and_beta() {
    if device().is_none() {
        return;
    }
    let mut h = harness(Document::template("level-cone").unwrap());
    h.run_steps(2);
    let before = h.state().derived().join("\n");
    type_into(&mut h, "Ice temperature T", "-2.0");
    let after = h.state().derived().join("\n");
    assert!(
        h.state().check().scenario.is_some(),
        "{:?}",
        h.state().check().all
    );
    let beta = |t: &str| -> f64 {
        let i = t.find("β = exp(-4.29·√νb) = ").unwrap() + "β = exp(-4.29·√νb) = ".len();
        t[i..].split_whitespace().next().unwrap().parse().unwrap()
    };
    let sf = |t: &str| -> f64 {
        let i = t.find("σf = ").unwrap() + "σf = ".len();
        t[i..].split_whitespace().next().unwrap().parse().unwrap()
    };
    // Warmer ice holds more brine: β and σf fall.
    assert!(beta(&after) < beta(&before), "{before}\n→\n{after}");
    assert!(sf(&after) < sf(&before), "{before}\n→\n{after}");
    // The same figures are on the tab.
    let shown = format!("σf = {:.3} MPa", sf(&after));
    assert!(h.query_all_by_label_contains(&shown).count() >= 1);
}

#[test]
fn the_floe_type_changes_the_fields() {
    if device().is_none() {
        return;
    }
    let mut h = harness(Document::template("level-cone").unwrap());
    h.run_steps(2);
    h.get_by_label("Floe").click();
    h.run_steps(2);
    assert!(h.state().document().has("ice.floes"));
    assert!(!h.state().document().has("ice.level"));
    h.get_by_label("polygon").click();
    h.run_steps(2);
    assert!(h.query_by_label_contains("Average floe size").is_some());
    assert!(h.query_by_label_contains("Mean floe size").is_none());
    shot(&mut h, "floes-polygon");
    h.get_by_label("rectangle").click();
    h.run_steps(2);
    assert!(h.query_by_label_contains("Average floe size").is_none());
    assert!(h.query_by_label_contains("Mean floe size").is_some());
    assert!(h.query_by_label("Aspect ratio").is_some());
    assert!(
        h.state().check().scenario.is_some(),
        "{:?}",
        h.state().check().all
    );
    // Saved, the file is one `icedem check` accepts as it stands.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("floes.toml");
    h.state_mut().save_as(&path).unwrap();
    let s = icedem::scenario::load(&path).unwrap();
    assert!(s.ice.floes.is_some() && s.ice.level.is_none());
}

#[test]
fn each_tab_opens() {
    if device().is_none() {
        return;
    }
    let mut h = harness(Document::template("monopile-vibration").unwrap());
    for t in Tab::ALL {
        h.state_mut().set_tab(t);
        h.run_steps(3);
        shot(&mut h, t.title());
    }
    // The springs' natural frequency on the Structure tab.
    h.state_mut().set_tab(Tab::Structure);
    h.run_steps(2);
    assert!(h.query_all_by_label_contains("natural frequency").count() >= 1);
}

#[test]
fn a_run_from_the_window_finishes_and_its_results_open() {
    if device().is_none() {
        return;
    }
    let mut doc = Document::template("level-cone").unwrap();
    for (k, v) in [
        ("ice.level.length", "1.0"),
        ("ice.level.width", "1.0"),
        ("run.duration", "0.004"),
        ("run.output_interval", "0.001"),
        ("run.frame_interval", "0.002"),
    ] {
        doc.set_text(k, v).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(doc);
    h.state_mut().set_results_dir(&dir.path().join("r"));
    h.run_steps(2);
    h.get_by_label("Start run").click();
    h.run_steps(2);
    let t0 = std::time::Instant::now();
    while h.state().is_running() && t0.elapsed().as_secs() < 300 {
        std::thread::sleep(std::time::Duration::from_millis(50));
        h.run_steps(1);
    }
    h.run_steps(3);
    let msg = h.state().run_message().to_string();
    assert!(msg.contains("finished"), "{msg}");
    assert!(
        h.state().results().is_some(),
        "the results open in the player"
    );
    assert_eq!(h.state().tab(), Tab::Results);
    assert!(dir.path().join("r/summary.json").is_file());
    shot(&mut h, "results");

    // A new window opens that results folder from its Results tab, by the typed path.
    let mut h = harness(Document::template("level-cone").unwrap());
    h.state_mut().set_tab(Tab::Results);
    h.run_steps(2);
    assert!(h.state().results().is_none());
    shot(&mut h, "results-open");
    let r = dir.path().join("r");
    type_into(&mut h, "Results folder to open", r.to_str().unwrap());
    h.get_by_label("Open folder").click();
    h.run_steps(3);
    assert!(h.state().results().is_some(), "the typed folder opens");
    // Its dialog, where none can open (no display, or no portal and no zenity), says so.
    let zenity = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("zenity").is_file()));
    if zenity || std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some() {
        eprintln!("skipped the dialog: one may open here");
        return;
    }
    h.get_by_label("Open results folder…").click();
    let t0 = std::time::Instant::now();
    while h
        .query_by_label_contains("no file dialog can open here")
        .is_none()
        && t0.elapsed().as_secs() < 10
    {
        std::thread::sleep(std::time::Duration::from_millis(50));
        h.run_steps(1);
    }
    assert!(h
        .query_by_label_contains("no file dialog can open here")
        .is_some());
    assert!(h.state().results().is_some(), "the open folder stays open");
    shot(&mut h, "results-opened-no-dialog");
}

/// Steps the window until `done` holds or `secs` have passed.
fn step_until(h: &mut Harness<'_, Editor>, secs: u64, done: impl Fn(&Editor) -> bool) {
    let t0 = std::time::Instant::now();
    while !done(h.state()) && t0.elapsed().as_secs() < secs {
        std::thread::sleep(std::time::Duration::from_millis(50));
        h.run_steps(1);
    }
}

/// The width of `text` in the body font [points].
fn body_width(h: &Harness<'_, Editor>, text: &str) -> f32 {
    let font = egui::TextStyle::Body.resolve(&h.ctx.global_style());
    h.ctx
        .fonts_mut(|f| f.layout_no_wrap(text.into(), font, egui::Color32::BLACK))
        .size()
        .x
}

#[test]
fn the_cone_direction_is_named_and_a_default_naming_a_key_is_shown_whole() {
    if device().is_none() {
        return;
    }
    let mut h = harness(Document::template("level-cone").unwrap());
    h.state_mut().set_tab(Tab::Structure);
    h.run_steps(3);
    shot(&mut h, "structure-cone");
    // Issue 23: the label was `"upward"`, quotes and all (the first words of the key's doc).
    assert!(h.query_by_label("Cone direction").is_some());
    assert!(h.query_by_label_contains("\"upward\"").is_none());
    // The friction's default names another key; its box is wide enough for the whole name
    // (it showed `element.struc…`), and its tooltip says it.
    let hint = "element.structure_friction";
    let field = h.get_by_label("Friction").rect();
    assert!(
        field.width() >= body_width(&h, hint),
        "{} < {}",
        field.width(),
        body_width(&h, hint)
    );
    h.get_by_label("Friction").hover();
    h.run_steps(40);
    assert!(h
        .query_by_label_contains(&format!("left empty, the default: {hint}"))
        .is_some());
}

#[test]
fn the_check_panel_errors_are_body_sized_and_an_old_model_is_out_of_date() {
    if device().is_none() {
        return;
    }
    let mut doc = Document::template("level-cone").unwrap();
    doc.set_text("ice.level.length", "1.0").unwrap();
    doc.set_text("ice.level.width", "1.0").unwrap();
    let mut h = harness(doc);
    h.run_steps(2);
    step_until(&mut h, 120, |e| {
        e.model_is_current() && !e.model_lines().is_empty()
    });
    assert!(h.state().model_is_current(), "the model was built");
    assert!(h.query_by_label_contains("(out of date)").is_none());
    type_into(&mut h, "Ice thickness h", "-0.25");
    h.run_steps(2);
    shot(&mut h, "check-error-model-out-of-date");
    // The model is kept, greyed and said to be of the last valid scenario.
    assert!(!h.state().model_is_current());
    assert!(h
        .query_by_label("model of the last valid scenario (out of date)")
        .is_some());
    // The error of the Check panel is as tall, line for line, as the body text beside it
    // (it was the small style, about 7 px).
    let all = h.state().check().all.clone();
    assert_eq!(all.len(), 1, "{all:?}");
    let lines = all[0].lines().count() as f32;
    let first = all[0].lines().next().unwrap().to_string();
    let error = h
        .query_all_by_label_contains(&first)
        .map(|n| n.rect())
        .max_by(|a, b| a.min.x.total_cmp(&b.min.x))
        .expect("the error in the Check panel");
    let body = h.get_by_label("1 error").rect();
    assert!(
        error.height() / lines >= body.height() - 0.5,
        "error line {} px, body line {} px",
        error.height() / lines,
        body.height()
    );
    // Valid again and rebuilt: current again.
    type_into(&mut h, "Ice thickness h", "0.25");
    step_until(&mut h, 120, Editor::model_is_current);
    assert!(h.state().model_is_current());
}

#[test]
fn composite_parts_are_edited_in_the_tab() {
    if device().is_none() {
        return;
    }
    let mut h = harness(Document::template("jack-up").unwrap());
    h.state_mut().set_tab(Tab::Structure);
    h.run_steps(3);
    // Each part has a section; open leg1's and change its waterline diameter.
    h.get_by_label("leg1 (cone)").click();
    h.run_steps(3);
    shot(&mut h, "structure-composite");
    type_into(&mut h, "Waterline diameter", "1.4");
    assert_eq!(
        h.state()
            .document()
            .value_text("structure.parts[0].waterline_diameter")
            .as_deref(),
        Some("1.4")
    );
    // Its kind: a cylinder now, with a cylinder's keys and none of a cone's.
    h.get_by_label("Part kind").click();
    h.run_steps(2);
    let option = h
        .query_all_by_label("cylinder")
        .max_by(|a, b| a.rect().min.y.total_cmp(&b.rect().min.y))
        .unwrap();
    option.click();
    h.run_steps(3);
    let d = h.state().document();
    assert_eq!(
        d.string("structure.parts[0].kind").as_deref(),
        Some("cylinder")
    );
    assert!(d.has("structure.parts[0].radius"));
    assert!(!d.has("structure.parts[0].waterline_diameter"));
    assert_eq!(d.string("structure.parts[0].name").as_deref(), Some("leg1"));
    // Remove leg3, add a cone.
    h.get_by_label("leg3 (cone)").click();
    h.run_steps(2);
    h.get_by_label("Remove leg3").click();
    h.run_steps(2);
    h.get_by_label("+ cone").click();
    h.run_steps(3);
    assert!(
        h.state().check().scenario.is_some(),
        "{:?}\n{}",
        h.state().check().all,
        h.state().document().text()
    );
    // The written TOML is the edited one, and `icedem check` reads it.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("jack-up.toml");
    h.state_mut().save_as(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let headers = text
        .lines()
        .filter(|l| l.trim() == "[[structure.parts]]")
        .count();
    assert_eq!(headers, 4, "{text}");
    assert!(!text.contains("\"leg3\""), "{text}");
    assert!(text.contains("name = \"part4\""), "{text}");
    let s = icedem::scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let icedem::scenario::Shape::Composite { parts } = &s.structure.shape else {
        panic!("not a composite");
    };
    let names: Vec<&str> = parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["leg1", "leg2", "hull", "part4"]);
    assert!(matches!(
        parts[0].shape,
        icedem::scenario::Shape::Cylinder { .. }
    ));
}
