//! Rule: the editor window checks what is typed with the validator of `icedem check` and
//! shows its message beside the field, updates the derived quantities, changes its fields
//! with the floe type, saves files `icedem check` accepts, and runs a scenario whose results
//! open in the player.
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
}
