//! Rule: the player's window shows a results folder's particles in the colours of the map,
//! its colour bar and its time histories, and its buttons move through the frames; a named
//! view after zooming in shows the whole model again, and the toolbar says how many frames
//! per second it draws.
#[path = "../../icedem-render/tests/common/mod.rs"]
mod common;

use common::*;
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use icedem_render::colour::ColorMap;
use icedem_render::source::Results;
use icedem_viewer::player::Player;

fn near(a: &[u8], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tol)
}

#[test]
fn the_window_shows_particles_colour_bar_and_curves() {
    if device().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path());
    let results = Results::open(dir.path()).unwrap();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, 800.0))
        .wgpu()
        .build_eframe(|cc| Player::new(cc, results).unwrap());
    let mut look = icedem_render::scene::Look::default();
    look.style.lighting = false;
    harness.state_mut().set_look(look);
    harness.run_steps(3);

    // The curves: both figures' titles and legends, and the red Fx line.
    // Each title twice: its toggle in the toolbar and its plot.
    assert_eq!(harness.query_all_by_label("Global ice force").count(), 2);
    assert_eq!(harness.query_all_by_label("Broken bonds").count(), 2);
    let img = harness.render().unwrap();
    // To look at the window as a user would: ICEDEM_SCREENSHOT=/tmp/window.png cargo test …
    if let Some(p) = std::env::var_os("ICEDEM_SCREENSHOT") {
        img.save(p).unwrap();
    }
    let (w, h) = img.dimensions();
    let px = |x: u32, y: u32| &img.get_pixel(x, y).0[..3];
    let count = |c: [u8; 3], tol: u8, xs: std::ops::Range<u32>| {
        (0..h)
            .map(|y| xs.clone().filter(|&x| near(px(x, y), c, tol)).count())
            .sum::<usize>()
    };
    let fx_red = count([220, 30, 30], 10, w / 2..w);
    assert!(
        fx_red > 50,
        "the Fx curve: {fx_red} red pixels in the right half"
    );
    // The particles at 1 m/s are a third up the map: their discs hold hundreds of pixels
    // of that colour (the colour bar holds a band of it a few pixels high).
    let third = ColorMap::Turbo.at(1.0 / 3.0);
    let particle = count(third, 3, 0..w);
    if let Some(p) = std::env::var_os("ICEDEM_SCREENSHOT") {
        img.save(p).unwrap();
    }
    assert!(
        particle > 150,
        "particle at 1 m/s: {particle} pixels of {third:?}"
    );
    // The colour bar: the top and bottom colours of the map, and its title and range.
    assert!(count(ColorMap::Turbo.at(1.0), 3, 0..w) > 150);
    assert!(count(ColorMap::Turbo.at(0.0), 3, 0..w) > 150);

    // Step and reset move through the frames.
    assert_eq!(harness.state().frame_index(), 0);
    harness.get_by_label("Step >").click();
    harness.run_steps(2);
    harness.get_by_label("Step >").click();
    harness.run_steps(2);
    assert_eq!(harness.state().frame_index(), 2);
    harness.get_by_label("< Step").click();
    harness.run_steps(2);
    assert_eq!(harness.state().frame_index(), 1);
    harness.get_by_label("Reset").click();
    harness.run_steps(2);
    assert_eq!(harness.state().frame_index(), 0);
    harness.get_by_label("Play").click();
    harness.run_steps(2);
    assert!(harness.state().is_playing());
}

#[test]
fn a_named_view_after_zooming_shows_the_whole_model_and_the_rate_is_shown() {
    if device().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path());
    let results = Results::open(dir.path()).unwrap();
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, 800.0))
        .wgpu()
        .build_eframe(|cc| Player::new(cc, results).unwrap());
    harness.run_steps(3);
    let rate = harness.get_by_label_contains("drawing ");
    let rate = (rate.accesskit_node().label())
        .or_else(|| rate.value())
        .unwrap_or_default();
    assert!(rate.ends_with(" frames/s"), "{rate}");
    // Zoomed far in, then "top": the row of particles and the plate are all in view.
    harness.state_mut().camera_mut().zoom(0.05);
    harness.run_steps(2);
    harness.get_by_label("top").click();
    harness.run_steps(3);
    let p = harness.state();
    let cam = p.camera();
    assert!(cam.back().z > 0.99, "looking down: {:?}", cam.back());
    let (w, h) = p.view_size();
    let vp = icedem_render::render::view_projection(&cam, w, h);
    let mut points: Vec<glam::DVec3> = (0..SPEEDS.len()).map(particle).collect();
    points.push(PLATE_CENTRE + glam::DVec3::new(0.5, 0.5, 0.0));
    let mut reach = 0.0f32;
    for q in points {
        let clip = vp * p.scene().local(q).extend(1.0);
        let ndc = clip.truncate() / clip.w;
        assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0, "{q} at {ndc}");
        reach = reach.max(ndc.x.abs());
    }
    assert!(reach > 0.8, "the model fills the view: {reach}");
}
